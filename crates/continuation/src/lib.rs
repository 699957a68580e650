//! # prv-continuation
//!
//! Numerical continuation generic over the system traits of `prv-model`. It knows nothing about
//! valves.
//!
//! * [`palc`] — the pseudo-arclength driver for any curve `G(u) = 0`, `G: R^{m+1} → R^m`: tangent
//!   predictor, Newton on the bordered system (faer LU with a pivot check), adaptive steps with
//!   back-off, bounds (the last point lands on the bound), a step budget, observers, and one
//!   detection-and-location engine (Illinois on the arclength) for test functions;
//! * [`equilibrium`] — equilibria `F(x, α) = 0` in one named parameter: [`Branch`] of points with
//!   eigenvalues and stability, folds (LP), Hopf points (HB, with l1 and the amplitude
//!   coefficient) and branch points (BP) located on the branch, and a log;
//! * [`normal_form`] — the first and second Lyapunov coefficients by Kuznetsov's invariant
//!   formulas, the eigenvalue derivative and the cycle amplitude near a Hopf point;
//! * [`hopf_curve`] — two-parameter continuation of Hopf points with the standard extended
//!   system, with Bautin (GH, l1 = 0), Bogdanov–Takens and zero-Hopf test functions, and the
//!   continuation of Bautin points in three parameters;
//! * [`collocation`] — periodic orbits by orthogonal collocation with condensation, Floquet
//!   multipliers, mesh equidistribution;
//! * [`periodic`] — cycle branches: LPC, PD, NS, grazing, start at a Hopf point;
//! * [`hybrid_orbit`] — impacting (hybrid) periodic orbits as multi-segment BVPs (signature of
//!   modes and events, resets, periodicity), their continuation, saltation-matrix monodromy,
//!   folds, period doubling, grazing and zero impact velocity;
//! * [`linalg`] — faer LU with a singularity check, eigenvalues, complex solves;
//! * [`delay_roots`] — characteristic roots of linearised DDEs and DDAEs (pseudospectral
//!   generator refined by Newton on det Δ, the neutral root chain, unstable-root counts);
//! * [`delay_hopf`] — Hopf points of delayed systems in a parameter by root tracking, and their
//!   first Lyapunov coefficients (characteristic-matrix formulation); its names are used through
//!   the module (`delay_hopf::first_lyapunov`) as they mirror the ODE ones;
//! * [`delay_collocation`] — periodic orbits of constant-delay DDEs and DDAEs by collocation
//!   (the delayed state read from the orbit's piecewise polynomial, the renewal equation imposed
//!   at the nodes), sparse bordered solves, Floquet multipliers from the discretised monodromy
//!   operator on the history segment;
//! * [`delay_periodic`] — their branches: PALC, mesh adaptation, LPC/PD/NS/grazing, the start
//!   at a delayed Hopf point with the amplitude from l1.
//!
//! Verified (tests in `tests/`): the fold of `x' = α − x²` to 1e-10; l1 and l2 of the Hopf and
//! Bautin normal forms to 1e-8 (analytic derivatives) and 1e-5 (finite differences), also after a
//! nonlinear change of coordinates in 2D and 3D (exact derivatives by hyper-dual numbers); l1
//! against the Guckenheimer–Holmes formula; the predicted cycle amplitude against simulation; on
//! the valve, Hopf points and Hopf curves against the closed forms of Eqs 15–20 to 1e-9.
//! Cycles (`tests/cycles.rs`, `tests/valve_cycles.rs`): Hopf normal form circles (radius and period
//! to 1e-10 at NCOL = 4, NTST = 20; multiplier exp(−2αT)), superconvergence h^{2m} at mesh points,
//! branch switching at sub- and supercritical Hopf points, Van der Pol's period at μ = 1 to 1e-8 and
//! its multiplier against an RK4 monodromy to 1e-6, PD and NS at closed-form locations, the mesh
//! equidistribution at μ = 5, and the valve's cycle branches (fold, grazing, NTST convergence,
//! RK4 simulation across the fold).
//! Hybrid orbits (`tests/hybrid_orbits.rs`): the bouncing ball on a vibrating table against its
//! closed-form period-1 orbit (1e-10) and the finite-difference Jacobian of its exact impact map
//! (1e-7); a harmonically forced linear oscillator against a rigid stop against its closed-form
//! one-impact orbit and closed-form Floquet multipliers (1e-11 and 4e-12, RK4 fourth order
//! checked); the valve's one-impact chatter orbit at β = 3, q = 5 against a long `solve_hybrid`
//! run (period, impact velocity and y1max to 1e-6) and its saltation multipliers against a
//! finite-difference Poincaré map of `solve_hybrid` (1e-6); grazing and period doubling on the
//! β = 6 branch confirmed by simulation on both sides; the period-2 branch from PD branch
//! switching reproduced by simulation (impact times to 1e-6).
//!
//! ```
//! use prv_continuation::{continue_equilibria, ContinuationSettings};
//! use prv_model::{Parameterised, VectorField};
//!
//! /// x' = α − x², a fold at α = 0.
//! struct Fold;
//! impl Parameterised for Fold {
//!     fn parameter_names(&self) -> &[&'static str] { &["alpha"] }
//! }
//! impl VectorField for Fold {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) { dx[0] = p[0] - x[0] * x[0]; }
//! }
//!
//! let settings = ContinuationSettings { ds: -0.05, max_steps: 60, ..Default::default() };
//! let branch = continue_equilibria(&Fold, &[1.0], &[1.0], "alpha", &settings).unwrap();
//! let fold = branch.folds().next().unwrap();
//! assert!(fold.point.parameter.abs() < 1e-10);
//! ```

pub mod collocation;
pub mod equilibrium;
pub mod error;
pub mod hopf_curve;
pub mod hybrid_orbit;
pub mod linalg;
pub mod normal_form;
pub mod palc;
pub mod periodic;

pub mod delay_collocation;
pub mod delay_hopf;
pub mod delay_periodic;
pub mod delay_roots;

pub use collocation::{CycleProblem, GrazingFn, Mesh, PeriodicOrbit};
pub use delay_collocation::{CollocationNodes, Ddae, Dde, DelayCycleProblem, DelayedSystem};
pub use delay_periodic::{
    continue_delay_cycles, delay_cycles_from_hopf, DelayCycleBranch, DelayCycleSettings,
};
pub use delay_roots::{
    characteristic_roots, DelayError, LinearDelaySystem, NeutralChain, Root, RootOptions, Spectrum,
};
pub use equilibrium::{
    continue_equilibria, Branch, EquilibriumPoint, EquilibriumProblem, FoldPoint, HopfPoint,
    SpecialPoint,
};
pub use error::ContinuationError;
pub use hopf_curve::{
    continue_bautin_curve, continue_hopf_curve, continue_hopf_curve_with, BautinCurve,
    BautinCurvePoint, BautinPoint, Codim2Point, HopfCurve, HopfCurvePoint,
};
pub use hybrid_orbit::{
    continue_from_period_doubling, continue_hybrid_orbits, Floquet, HybridBranch, HybridOrbit,
    HybridOrbitOptions, HybridOrbitPoint, HybridOrbitProblem, HybridSpecialKind,
    HybridSpecialPoint, SegmentSpec,
};
pub use normal_form::{
    first_lyapunov, hopf_analysis, second_lyapunov, FiniteDifferenceHigher, HigherDerivatives,
    HopfAnalysis, HopfKind, HopfNormalForm, SecondLyapunov,
};
pub use palc::{
    ContinuationLog, ContinuationProblem, ContinuationSettings, Curve, CurvePoint, Observer,
    StepRecord, Termination,
};
pub use periodic::{
    continue_cycles, cycles_from_hopf, CycleBranch, CyclePoint, CycleSettings, CycleSpecialKind,
    CycleSpecialPoint,
};
