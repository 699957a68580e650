//! # prv-continuation
//!
//! Numerical continuation generic over the system traits of `prv-model`. It knows nothing about
//! valves.
//!
//! One folder per family:
//!
//! * [`core`] — the family-independent core:
//!   * [`core::palc`] — the pseudo-arclength driver for any curve `G(u) = 0`,
//!     `G: R^{m+1} → R^m`: tangent predictor, Newton on the bordered system (faer LU with a pivot
//!     check), adaptive steps with back-off, bounds (the last point lands on the bound), a step
//!     budget, a [`ContinuationObserver`] per accepted step that can stop the run
//!     ([`ContinuationTermination::Stopped`]), and one detection-and-location engine (Illinois on the
//!     arclength) for test functions;
//!   * [`core::linalg`] — the crate's one dense LU (faer, with a singularity check, real and
//!     complex), eigenvalues, complex solves;
//!   * [`core::error`] — [`ContinuationError`];
//! * [`equilibria`] — equilibria and their bifurcations:
//!   * [`equilibria::equilibrium`] — equilibria `F(x, α) = 0` in one named parameter: [`Branch`]
//!     of points with eigenvalues and stability, folds (LP), Hopf points (HB, with l1 and the
//!     amplitude coefficient) and branch points (BP) located on the branch, and a log;
//!   * [`equilibria::normal_form`] — the first and second Lyapunov coefficients by Kuznetsov's
//!     invariant formulas, the eigenvalue derivative and the cycle amplitude near a Hopf point;
//!   * [`equilibria::hopf_curve`] — two-parameter continuation of Hopf points with the standard
//!     extended system, with Bautin (GH, l1 = 0), Bogdanov–Takens and zero-Hopf test functions,
//!     and the continuation of Bautin points in three parameters;
//! * [`cycles`] — periodic orbits of ODEs by orthogonal collocation:
//!   * [`cycles::tables`] — Gauss–Legendre nodes and weights, the Lagrange basis;
//!   * [`cycles::orbit`] — the [`Mesh`] and the [`PeriodicOrbit`] on it, mesh equidistribution;
//!   * `cycles::condensation` (crate-internal) — block condensation of the Newton matrix;
//!   * [`cycles::problem`] — the [`CycleProblem`] and its Floquet multipliers;
//!   * [`cycles::test_functions`] — LPC, PD, NS and grazing, and the shared cycle trait
//!     [`CycleCollocation`] (ODE and delay cycles) whose default methods make a discretisation a
//!     [`ContinuationProblem`];
//!   * [`cycles::branch`] — cycle branches: the segmented driver with mesh adaptation, LPC, PD,
//!     NS, grazing, the start at a Hopf point;
//! * [`delay`] — constant-delay DDEs and DDAEs:
//!   * [`delay::roots`] — characteristic roots of linearised DDEs and DDAEs (pseudospectral
//!     generator refined by Newton on det Δ, the neutral root chain, unstable-root counts);
//!   * [`delay::hopf`] — Hopf points of delayed systems in a parameter by root tracking, and their
//!     first Lyapunov coefficients (characteristic-matrix formulation); its functions are used
//!     through the module (`delay::hopf::first_lyapunov`) as they mirror the ODE ones;
//!   * [`delay::collocation`] — periodic orbits of constant-delay DDEs and DDAEs by collocation
//!     (the delayed state read from the orbit's piecewise polynomial, the renewal equation
//!     imposed at the nodes), sparse bordered solves, Floquet multipliers from the discretised
//!     monodromy operator on the history segment;
//!   * [`delay::branch`] — their branches: PALC, mesh adaptation, LPC/PD/NS/grazing, the start
//!     at a delayed Hopf point with the amplitude from l1;
//! * [`hybrid`] — impacting (hybrid) periodic orbits as multi-segment BVPs (signature of modes
//!   and events, resets, periodicity), their continuation, saltation-matrix monodromy, folds,
//!   period doubling, grazing and zero impact velocity ([`hybrid::orbit`]).
//!
//! The main types and entry points are re-exported at the crate root. Every `continue_*` entry
//! point has an observed variant taking a [`ContinuationObserver`] (progress, cancellation).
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

pub mod core;
pub mod cycles;
pub mod delay;
pub mod equilibria;
pub mod hybrid;

pub use crate::core::error::ContinuationError;
pub use crate::core::palc::{
    ContinuationLog, ContinuationObserver, ContinuationProblem, ContinuationSettings,
    ContinuationTermination, Curve, CurvePoint, StepRecord,
};
pub use cycles::branch::{
    continue_cycles, continue_cycles_observed, cycles_from_hopf, cycles_from_hopf_observed,
    CycleBranch, CyclePoint, CycleSettings, CycleSpecialKind, CycleSpecialPoint,
};
pub use cycles::refine::{MeshRefinement, RefinedCycle, VerificationCheck};
pub use cycles::{CycleCollocation, CycleProblem, GrazingFn, Mesh, PeriodicOrbit};
pub use delay::branch::{
    continue_delay_cycles, continue_delay_cycles_observed, delay_cycle_floquet,
    delay_cycles_from_hopf, delay_cycles_from_hopf_observed, refine_delay_cycle,
    relocate_delay_fold, DelayCycleBranch, DelayCycleSettings, DelayHopfStart,
};
pub use delay::collocation::moving_breaks::{
    correct_with_moving_breaks, correct_with_moving_breaks_reusing, AlignedOrbit, BreakJacobian,
    BreakMeshFn, BreakNewtonOptions, MovingBreaks,
};
pub use delay::collocation::{
    CollocationNodes, Ddae, Dde, DeflatedFloquet, DelayCycleProblem, DelayedSystem,
    DominantMultipliers, MonodromyFactors, SubspaceIteration,
};
pub use delay::linearised::{
    integrated_trivial_mode_residual, IntegratedCheck, IntegratedCheckOptions, LinearisedAlongOrbit,
};
pub use delay::roots::{
    characteristic_roots, DelayError, LinearDelaySystem, NeutralChain, Root, RootOptions, Spectrum,
};
pub use equilibria::equilibrium::{
    continue_equilibria, continue_equilibria_observed, Branch, EquilibriumPoint,
    EquilibriumProblem, FoldPoint, HopfPoint, SpecialPoint,
};
pub use equilibria::hopf_curve::{
    continue_bautin_curve, continue_bautin_curve_observed, continue_hopf_curve,
    continue_hopf_curve_observed, continue_hopf_curve_with, BautinCurve, BautinCurvePoint,
    BautinPoint, Codim2Point, HopfCurve, HopfCurvePoint,
};
pub use equilibria::normal_form::{
    first_lyapunov, hopf_analysis, second_lyapunov, FiniteDifferenceHigher, HigherDerivatives,
    HopfAnalysis, HopfKind, HopfNormalForm, SecondLyapunov,
};
pub use hybrid::orbit::{
    continue_from_period_doubling, continue_from_period_doubling_observed, continue_hybrid_orbits,
    continue_hybrid_orbits_observed, Floquet, HybridBranch, HybridOrbit, HybridOrbitOptions,
    HybridOrbitPoint, HybridOrbitProblem, HybridSpecialKind, HybridSpecialPoint, SegmentSpec,
};
