//! Constant-delay DDEs and DDAEs: characteristic [`roots`] of the linearisation, delayed Hopf
//! points and their Lyapunov coefficients ([`hopf`]), periodic orbits by [`collocation`] with
//! Floquet multipliers from the discretised monodromy operator, the trivial Floquet mode checked
//! by integrating the system linearised along the orbit ([`linearised`]), and their [`branch`]es.

pub mod branch;
pub mod collocation;
pub mod hopf;
pub mod linearised;
pub mod roots;
