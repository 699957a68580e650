//! Delay equations with closed-form Hopf points, amplitudes, roots or solutions.

mod linear;
mod wright;

pub use linear::{lambert_w, Growth, LinearDelay};
pub use wright::{Wright, WrightDdae, WrightRelaxed};
