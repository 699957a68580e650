//! Periodic orbits of ODEs by orthogonal collocation and their branches: the Gauss/Lagrange
//! [`tables`], the [`orbit`] on its mesh, block `condensation` of the Newton matrix, the
//! [`problem`] with its Floquet multipliers, the shared cycle trait and [`test_functions`]
//! (ODE and delay cycles), the [`branch`] driver (mesh adaptation, LPC/PD/NS/grazing, the
//! start at a Hopf point) and the verification of computed cycles by local mesh refinement
//! ([`refine`]).

pub mod branch;
pub(crate) mod condensation;
pub mod orbit;
pub mod problem;
pub mod refine;
pub(crate) mod relocate;
pub mod tables;
pub mod test_functions;

pub use orbit::{Mesh, PeriodicOrbit};
pub use problem::{CycleProblem, GrazingFn};
pub use test_functions::CycleCollocation;
