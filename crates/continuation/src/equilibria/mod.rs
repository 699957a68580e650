//! Equilibria and their codimension-one and -two points: equilibrium branches with folds, Hopf
//! and branch points ([`equilibrium`]), Hopf normal forms ([`normal_form`]) and two-parameter
//! Hopf and three-parameter Bautin curves ([`hopf_curve`]).

pub mod equilibrium;
pub mod hopf_curve;
pub mod normal_form;
