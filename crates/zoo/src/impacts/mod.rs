//! Hybrid systems with impacts, each with its closed-form orbits.

mod ball;
mod stop;

pub use ball::{BouncingBall, VibratingTableBall};
pub use stop::{ImpactOscillator, StickingStop};
