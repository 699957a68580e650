//! # prv — nonlinear dynamics and safety of direct spring operated pressure relief valves
//!
//! This root crate re-exports the layered workspace crates so that a user (and the top-level
//! `tests/` and `benches/`) can reach every layer through one dependency:
//!
//! | layer | crate | scope |
//! |---|---|---|
//! | [`model`] | `prv-model` | system traits, valve models, closed forms, physical units |
//! | [`integrate`] | `prv-integrate` | time integration (explicit, stiff, delay), events |
//! | [`continuation`] | `prv-continuation` | numerical continuation and bifurcation analysis |
//! | [`analysis`] | `prv-analysis` | valve answers: charts, sweeps, maps, verdicts |
//!
//! The reference is Kadar & Stepan, "Nonlinear dynamics and safety aspects of pressure relief
//! valves"; equation numbers in the documentation refer to that paper.

pub use prv_analysis as analysis;
pub use prv_continuation as continuation;
pub use prv_integrate as integrate;
pub use prv_model as model;
