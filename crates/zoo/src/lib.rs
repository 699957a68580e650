//! # prv-zoo
//!
//! Textbook systems implementing prv-model's traits, each with its closed-form answers as
//! functions or constants, shared by the integration tests and benchmarks of every crate (a
//! dev-dependency only: the unit tests inside a library cannot use it, since the zoo depends on
//! that library).
//!
//! * [`normal_forms`] — the fold `x' = α − x²`, the transcritical point, the Hopf, Bautin,
//!   Bogdanov–Takens and zero-Hopf normal forms, a neutral saddle and a planar Hopf point with
//!   quadratic and cubic terms (Guckenheimer–Holmes);
//! * [`oscillators`] — Van der Pol, the harmonic oscillator, other linear ODEs with exact
//!   solutions and the stiff Prothero–Robinson problem;
//! * [`impacts`] — hybrid systems: the bouncing ball (on a floor, and on a vibrating table), the
//!   forced linear oscillator against a rigid stop, and a stop with a sticking phase;
//! * [`delays`] — Wright's equation (as a DDE, a DDAE and its relaxation) and `x' = −a x(t − τ)`
//!   with its Lambert-W roots;
//! * [`FdOnly`] — a wrapper hiding every analytic derivative of a model.

pub mod delays;
pub mod impacts;
pub mod normal_forms;
pub mod oscillators;
mod wrappers;

pub use delays::{lambert_w, Growth, LinearDelay, Wright, WrightDdae, WrightRelaxed};
pub use impacts::{BouncingBall, ImpactOscillator, StickingStop, VibratingTableBall};
pub use normal_forms::{
    Bautin, BogdanovTakens, FoldNormalForm, HopfNormalFormField, NeutralSaddle, Quadratic,
    Transcritical, ZeroHopf,
};
pub use oscillators::{
    HarmonicOscillator, Parabola, ProtheroRobinson, TriangularLinear, VanDerPol,
};
pub use wrappers::FdOnly;

#[cfg(test)]
mod tests;
