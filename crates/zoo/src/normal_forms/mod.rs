//! Normal forms of local bifurcations, each with its closed-form equilibria, Hopf points,
//! Lyapunov coefficients or cycles (Kuznetsov, *Elements of Applied Bifurcation Theory*,
//! Chapters 3 and 8).

mod bautin;
mod codim_one;
mod codim_two;
mod hopf;

pub use bautin::Bautin;
pub use codim_one::{FoldNormalForm, NeutralSaddle, Transcritical};
pub use codim_two::{BogdanovTakens, ZeroHopf};
pub use hopf::{HopfNormalFormField, Quadratic};
