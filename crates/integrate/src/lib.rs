//! # prv-integrate
//!
//! Time integration generic over the system traits of `prv-model`: explicit adaptive
//! Runge–Kutta pairs with dense output, event location with reset maps (impacts, the seated
//! mode), a stiff solver, and delay solvers for DDEs and DDAEs. It knows nothing about valves.
//!
//! This crate is filled by the integrators issue; it holds no solver yet.
