//! Smooth oscillators and linear ODEs with exact solutions.

mod linear;
mod van_der_pol;

pub use linear::{HarmonicOscillator, Parabola, ProtheroRobinson, TriangularLinear};
pub use van_der_pol::VanDerPol;
