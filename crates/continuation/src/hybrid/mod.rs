//! Hybrid (impacting) systems: periodic orbits as multi-segment boundary-value problems, their
//! continuation and saltation-matrix stability ([`orbit`]).

pub mod orbit;
