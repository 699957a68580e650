//! placeholder

/// Limit-cycle branches from the Hopf points (the data of `prv cycles`).
pub mod cycles;
