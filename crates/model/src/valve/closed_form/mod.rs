//! Closed forms of the paper: equilibria, linearisations, characteristic functions and
//! stability boundaries, each with the equation number it implements.
//!
//! * [`vessel_valve`] — Eqs 15–20: the equilibrium, the Jacobian, the characteristic polynomial,
//!   the second Hurwitz determinant, the minimal damping ratio and the critical frequency.
//! * [`pipe`] — the vessel–valve–pipe system: its equilibrium, the characteristic function of the
//!   linearised DDAE (Eqs 34–37) and of the artificial-stiffness DDE (Eqs 40–43), the critical
//!   frequencies of Eq 39 and the boundary β_cr(τ; ω) of Eq 56.
//! * [`cubic`] — the roots of a real cubic, for the eigenvalues of Eq 18.

pub mod cubic;
pub mod pipe;
pub mod vessel_valve;
