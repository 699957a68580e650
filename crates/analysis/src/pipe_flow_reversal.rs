//! Verification of the Fig 10 cycles on which the valve flow reverses (issue 16 item 3).
//!
//! Where the pressure drop `u = y3 − f(T) + f(T − τ)` of Eq 37 changes sign, the implicit form
//! `0 = f + f_τ − φ y1 s(u)` has an infinite slope `∂/∂f = 1 + φ y1 / (2√|u|)`, and Newton's
//! method on the collocation equations stalls there (residual 1e0 after 30 iterations on
//! uniform meshes of 100 and 400 intervals). Solved for the valve flow, Eq 37 reads
//! `0 = f + f_τ − G(φ y1, y3 + 2 f_τ)` ([`pipe_valve_flow`]) with bounded derivatives
//! (`r = √|u|`):
//!
//! ```text
//! ∂G/∂c = a / (2r + a),   ∂G/∂a = 2u / (2r + a),   a = φ y1,  c = y3 + 2 f_τ
//! ```
//!
//! — the implicit row divided by `1 + a s'(u)`, so at a solution the discretised monodromy
//! operator is the same. The solution is only piecewise smooth: `G = c − sign(c) c²/a² + …`
//! jumps in its second derivative at `u = 0`, and the renewal equation `f(T) = G − f(T − τ)`
//! copies the jump to `t0 + kτ` for every k. Collocation polynomials across such a jump
//! converge at low order whatever their degree; on a mesh with a boundary at every zero of u and
//! at its delay copies, graded geometrically towards each of them, they converge again
//! ([`refine_flow_reversal_cycle`]).

use crate::error::AnalysisError;
use prv_continuation::{
    correct_with_moving_breaks_reusing, BreakJacobian, BreakNewtonOptions, CollocationNodes,
    ContinuationError, ContinuationProblem, CyclePoint, Ddae, DelayCycleProblem, DelayedSystem,
    DominantMultipliers, Mesh, MovingBreaks, PeriodicOrbit, SubspaceIteration,
};
use prv_model::valve::pipe_valve_flow;
use prv_model::{Parameterised, VesselValvePipe};

/// Index of φ in the pipe parameter vector `[ζ, δ, β, q, τ, φ]`.
const PHI: usize = 5;

/// The pipe DDAE (Eqs 34–37) with Eq 37 in its solved form (see the module documentation).
#[derive(Debug, Clone, Copy, Default)]
pub struct SolvedFlowPipe(pub VesselValvePipe);

/// `(G, ∂G/∂c, ∂G/∂a)` of the valve flow at `(w, w_τ)`.
fn valve_flow(w: &[f64], wd: &[f64], p: &[f64]) -> (f64, f64, f64) {
    let a = p[PHI] * w[0];
    let c = w[2] + 2.0 * wd[3];
    let g = pipe_valve_flow(a, c);
    let u = c - g;
    let den = 2.0 * u.abs().sqrt() + a;
    if den > 0.0 {
        (g, a / den, 2.0 * u / den)
    } else {
        (g, 1.0, 0.0)
    }
}

impl DelayedSystem for SolvedFlowPipe {
    fn dim(&self) -> usize {
        4
    }
    fn differential_dim(&self) -> usize {
        3
    }
    fn n_delays(&self) -> usize {
        Ddae(&self.0).n_delays()
    }
    fn delays(&self, p: &[f64], out: &mut [f64]) {
        Ddae(&self.0).delays(p, out)
    }
    fn parameter_names(&self) -> &[&'static str] {
        Parameterised::parameter_names(&self.0)
    }
    fn eval(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        Ddae(&self.0).eval(w, wd, p, out);
        out[3] = w[3] + wd[3] - valve_flow(w, wd, p).0;
    }
    fn jacobians(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        Ddae(&self.0).jacobians(w, wd, p, out);
        let (_, gc, ga) = valve_flow(w, wd, p);
        out[12..16].copy_from_slice(&[-p[PHI] * ga, 0.0, -gc, 1.0]);
        out[28..32].copy_from_slice(&[0.0, 0.0, 0.0, 1.0 - 2.0 * gc]);
    }
    fn param_jacobian(&self, w: &[f64], wd: &[f64], p: &[f64], out: &mut [f64]) {
        Ddae(&self.0).param_jacobian(w, wd, p, out);
        let np = p.len();
        let (_, _, ga) = valve_flow(w, wd, p);
        out[3 * np..4 * np].iter_mut().for_each(|x| *x = 0.0);
        out[3 * np + PHI] = -w[0] * ga;
    }
}

/// How a flow-reversal cycle is recomputed. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowReversalRefinement {
    /// Intervals of the uniform base mesh. Default 200.
    pub base_ntst: usize,
    /// Collocation points per interval. Default 7 (the largest supported).
    pub ncol: usize,
    /// The delay copies `t0 + kτ` of each zero of u are added for `kτ ≤` this many periods.
    /// Default 3.
    pub copy_periods: f64,
    /// A boundary is added at every break and at `± h/2^i`, i = 1 … grading, around it (h the
    /// base interval; 0: none, the uniform mesh). Default 3.
    pub grading: usize,
    /// Rounds of (locate the zeros, build the mesh, correct the cycle). Default 3.
    pub rounds: usize,
    /// Samples per mesh interval of the zero search. Default 16.
    pub samples: usize,
    /// The copies of a zero stop once the product of the moduli of the reflection factors
    /// `2∂G/∂c − 1` at the copies so far (the factor by which the renewal equation carries the
    /// jump on, [`reflection_factor`]) falls below this (0: all copies up to `copy_periods`).
    /// Default 0.
    pub copy_decay: f64,
    /// Correct the cycle on the uniform base mesh before the first zero search (the zeros are
    /// then those of a cycle of degree `ncol`, not of the input cycle). Default false.
    pub uniform_start: bool,
    /// After the first zero search, correct the cycle once with the zeros of the pressure drop
    /// as unknowns and the mesh following them and their copies
    /// ([`prv_continuation::correct_with_moving_breaks`], [`BreakMeshLayout`]) instead of
    /// `rounds` rounds on fixed meshes: every break is then a mesh point. Default false.
    pub zeros_as_unknowns: bool,
    /// The stability of each corrected cycle from its verified discretisation: the dominant
    /// non-trivial multipliers by subspace iteration on its monodromy operator
    /// ([`prv_continuation::DelayCycleProblem::dominant_multipliers`]; None: the eigen-residual
    /// alone). Default None.
    pub stability: Option<SubspaceIteration>,
    /// The check of a cycle corrected on a mesh layout kept from its neighbour
    /// ([`FlowReversalSequence`]): above this eigen-residual it is corrected again on a layout
    /// of its own. Default 1e-6 (the report's check).
    pub kept_layout_check: f64,
}

impl Default for FlowReversalRefinement {
    fn default() -> Self {
        FlowReversalRefinement {
            base_ntst: 200,
            ncol: 7,
            copy_periods: 3.0,
            grading: 3,
            rounds: 3,
            samples: 16,
            copy_decay: 0.0,
            uniform_start: false,
            zeros_as_unknowns: false,
            stability: None,
            kept_layout_check: 1e-6,
        }
    }
}

/// A flow-reversal cycle recomputed on its break-aligned mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowReversalCycle {
    /// The corrected orbit (β fixed at the input cycle's).
    pub orbit: PeriodicOrbit,
    /// The eigen-residual `‖Mv − v‖/‖v‖` of its trivial mode on its mesh.
    pub eigen_residual: f64,
    /// The zeros of the pressure drop on the orbit (phases in [0, 1)).
    pub zeros: Vec<f64>,
    /// The correction with the zeros as unknowns (its steps and Jacobians;
    /// [`FlowReversalRefinement::zeros_as_unknowns`]), `None` for the rounds on fixed meshes.
    pub correction: Option<prv_continuation::AlignedOrbit>,
    /// The dominant non-trivial multipliers of its discretisation
    /// ([`FlowReversalRefinement::stability`]; None without it).
    pub multipliers: Option<DominantMultipliers>,
    /// `‖G‖∞` of its collocation system (computed with the multipliers; None without them).
    pub collocation_residual: Option<f64>,
}

/// The pressure drop `u(t) = y3(t) − f(t) + f(t − τ/T)` on `orbit`.
fn pressure_drop(orbit: &PeriodicOrbit, tau: f64, t: f64) -> f64 {
    let (mut w, mut wd) = ([0.0; 4], [0.0; 4]);
    orbit.eval(t, &mut w);
    orbit.eval(t - tau / orbit.period, &mut wd);
    w[2] - w[3] + wd[3]
}

/// The argument `c(t) = y3(t) + 2 f(t − τ/T)` of the solved valve flow on `orbit`: on a solution
/// of Eq 37 the pressure drop is `u = c − G(a, c) = sign(c) c²/a² + O(c³)`, so u and c vanish
/// together, but c has simple zeros where u has zeros of slope 0 (the condition followed by
/// [`FlowReversalRefinement::zeros_as_unknowns`]; Newton's method on `u(t_b) = 0` would converge
/// only linearly, halving its step).
fn valve_flow_argument(orbit: &PeriodicOrbit, tau: f64, t: f64) -> f64 {
    let mut wd = [0.0; 4];
    orbit.eval(t - tau / orbit.period, &mut wd);
    let mut w = [0.0; 4];
    orbit.eval(t, &mut w);
    w[2] + 2.0 * wd[3]
}

/// The zeros of the pressure drop on `orbit`: its sign changes at `samples` points per mesh
/// interval, each located by bisection to rounding.
pub fn pressure_drop_zeros(orbit: &PeriodicOrbit, tau: f64, samples: usize) -> Vec<f64> {
    let u = |t: f64| pressure_drop(orbit, tau, t);
    let mesh = &orbit.mesh;
    let grid: Vec<f64> = (0..mesh.ntst)
        .flat_map(|j| (0..samples).map(move |i| mesh.t[j] + mesh.h(j) * i as f64 / samples as f64))
        .chain([1.0])
        .collect();
    let mut zeros = Vec::new();
    for pair in grid.windows(2) {
        let (mut a, mut b) = (pair[0], pair[1]);
        let ua = u(a);
        if ua * u(b) >= 0.0 {
            continue;
        }
        while b - a > 4.0 * f64::EPSILON {
            let m = 0.5 * (a + b);
            if u(m) * ua > 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        zeros.push(0.5 * (a + b));
    }
    zeros
}

/// A boundary of a break-aligned mesh: a fixed phase, break `index` shifted by `offset`, or the
/// point at `fraction` of the way between two boundaries of the other kinds (`left`, `right`:
/// their places in the layout), so that it moves with them and the intervals between
/// consecutive breaks keep their number.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Boundary {
    Fixed(f64),
    Follows {
        index: usize,
        offset: f64,
    },
    Between {
        left: usize,
        right: usize,
        fraction: f64,
    },
}

/// The boundaries of [`break_mesh`] chosen for one list of breaks and kept while the breaks
/// move (the mesh of [`FlowReversalRefinement::zeros_as_unknowns`]: the same number of
/// intervals whatever the breaks, the added boundaries following them).
#[derive(Debug, Clone, PartialEq)]
pub struct BreakMeshLayout {
    boundaries: Vec<Boundary>,
    ncol: usize,
    /// The finest grading step `h/2^(grading+1)`.
    finest: f64,
}

impl BreakMeshLayout {
    /// The layout of [`break_mesh`] at the breaks `breaks`.
    pub fn new(breaks: &[f64], o: &FlowReversalRefinement) -> Self {
        let h = 1.0 / o.base_ntst as f64;
        let finest = 0.5 * h * 0.5_f64.powi(o.grading as i32);
        let mut added: Vec<(f64, Boundary)> = breaks
            .iter()
            .enumerate()
            .flat_map(|(index, &b)| {
                (1..=o.grading).flat_map(move |i| {
                    let d = 0.5 * h * 0.5_f64.powi(i as i32);
                    [-d, 0.0, d].map(|offset| {
                        (
                            (b + offset).rem_euclid(1.0),
                            Boundary::Follows { index, offset },
                        )
                    })
                })
            })
            .collect();
        added.sort_by(|a, b| a.0.total_cmp(&b.0));
        let far = |t: f64| added.iter().all(|&(a, _)| (t - a).abs() >= 0.5 * finest);
        let mut t: Vec<(f64, Boundary)> = (1..o.base_ntst)
            .map(|j| j as f64 * h)
            .filter(|&t| far(t))
            .map(|t| (t, Boundary::Fixed(t)))
            .chain(
                added
                    .iter()
                    .copied()
                    .filter(|&(t, _)| t > finest && t < 1.0 - finest),
            )
            .chain([0.0, 1.0].map(|t| (t, Boundary::Fixed(t))))
            .collect();
        t.sort_by(|a, b| a.0.total_cmp(&b.0));
        // breaks closer than a quarter of the finest step (a zero and a copy) share one boundary
        t.dedup_by(|later, earlier| later.0 - earlier.0 < 0.25 * finest);
        BreakMeshLayout {
            boundaries: t.into_iter().map(|(_, b)| b).collect(),
            ncol: o.ncol,
            finest,
        }
    }

    /// The layout with each fixed boundary inside (not 0 or 1) made to move with the breaks
    /// next to it: a [`Boundary::Between`] of the nearest boundaries on either side that follow
    /// a break or are the ends, at its place at the breaks `breaks` (the layout kept from cycle
    /// to cycle by [`FlowReversalSequence`]: the intervals between consecutive breaks keep their
    /// number however the breaks move).
    fn anchored(&self, breaks: &[f64]) -> Self {
        let t: Vec<(f64, Boundary)> = self
            .phases(breaks)
            .into_iter()
            .zip(self.boundaries.iter().copied())
            .collect();
        BreakMeshLayout {
            boundaries: between_anchors(&t),
            ..self.clone()
        }
    }

    /// The boundaries' phases in the order of the layout (unsorted) at the breaks `breaks`.
    fn phases(&self, breaks: &[f64]) -> Vec<f64> {
        let anchor = |b: &Boundary| match *b {
            Boundary::Fixed(t) => t,
            Boundary::Follows { index, offset } => (breaks[index] + offset).rem_euclid(1.0),
            Boundary::Between { .. } => f64::NAN,
        };
        let mut t: Vec<f64> = self.boundaries.iter().map(anchor).collect();
        for (i, b) in self.boundaries.iter().enumerate() {
            if let Boundary::Between {
                left,
                right,
                fraction,
            } = *b
            {
                t[i] = t[left] + fraction * (t[right] - t[left]);
            }
        }
        t
    }

    /// The mesh at the breaks `breaks` if none of its intervals is shorter than a fifth of the
    /// finest grading step (a layout kept from other breaks, [`FlowReversalSequence`]: a
    /// following boundary that came close to a fixed one, or crossed phase 0, needs a new
    /// layout).
    pub fn fitting_mesh(&self, breaks: &[f64]) -> Option<Mesh> {
        let t = self.phases(breaks);
        t.windows(2)
            .all(|p| p[1] - p[0] >= 0.2 * self.finest)
            .then(|| Mesh::new(t, self.ncol).ok())
            .flatten()
    }

    /// The mesh with the following boundaries at the (moved) breaks `breaks`, in the order of
    /// the list the layout was made from.
    pub fn mesh(&self, breaks: &[f64]) -> Result<Mesh, ContinuationError> {
        let mut t = self.phases(breaks);
        t.sort_by(f64::total_cmp);
        Mesh::new(t, self.ncol)
    }
}

/// The boundaries of the sorted list `t`, each fixed one inside (not 0 or 1) made a
/// [`Boundary::Between`] of the nearest boundaries on either side that follow a break or are
/// the ends.
fn between_anchors(t: &[(f64, Boundary)]) -> Vec<Boundary> {
    let last = t.len() - 1;
    let is_anchor = |i: usize| i == 0 || i == last || matches!(t[i].1, Boundary::Follows { .. });
    let anchors: Vec<usize> = (0..t.len()).filter(|&i| is_anchor(i)).collect();
    let mut next = 0;
    (0..t.len())
        .map(|i| {
            if is_anchor(i) {
                next += 1;
                return t[i].1;
            }
            let (left, right) = (anchors[next - 1], anchors[next]);
            Boundary::Between {
                left,
                right,
                fraction: (t[i].0 - t[left].0) / (t[right].0 - t[left].0),
            }
        })
        .collect()
}

/// The uniform mesh of `o.base_ntst` intervals with a boundary at every break (mod 1) and at
/// `± h/2^i` around it (i = 1 … `o.grading`; none for grading 0); uniform boundaries closer than
/// the finest grading step to an added one are dropped, and added ones closer than a quarter of
/// it merged ([`BreakMeshLayout`]).
pub fn break_mesh(breaks: &[f64], o: &FlowReversalRefinement) -> Result<Mesh, ContinuationError> {
    BreakMeshLayout::new(breaks, o).mesh(breaks)
}

/// The reflection factor `∂f/∂f_τ = 2∂G/∂c − 1` of the renewal equation at phase t of `orbit`
/// (parameters `params`, τ = `params[4]`): the solved row `f = G(φ y1, y3 + 2 f_τ) − f_τ`
/// carries a perturbation (or a jump) of `f(t − τ)` to `f(t)` multiplied by it.
pub fn reflection_factor(orbit: &PeriodicOrbit, params: &[f64], t: f64) -> f64 {
    let (mut w, mut wd) = ([0.0; 4], [0.0; 4]);
    orbit.eval(t, &mut w);
    orbit.eval(t - params[4] / orbit.period, &mut wd);
    2.0 * valve_flow(&w, &wd, params).1 - 1.0
}

/// The breaks of `orbit` as pairs (zero i, copy k): every zero of the pressure drop (k = 0)
/// and its delay copies `t_i + kτ/T` for `kτ ≤ o.copy_periods · T`, while the product of the
/// reflection factors at the copies stays at least `o.copy_decay`.
fn break_copies(
    zeros: &[f64],
    orbit: &PeriodicOrbit,
    params: &[f64],
    o: &FlowReversalRefinement,
) -> Vec<(usize, usize)> {
    let theta = params[4] / orbit.period;
    let copies = (o.copy_periods / theta).floor() as usize;
    let mut breaks = Vec::new();
    for (i, &t0) in zeros.iter().enumerate() {
        breaks.push((i, 0));
        let mut carried = 1.0;
        for k in 1..=copies {
            carried *= reflection_factor(orbit, params, t0 + k as f64 * theta).abs();
            if carried < o.copy_decay {
                break;
            }
            breaks.push((i, k));
        }
    }
    breaks
}

/// The phases `z_i + kτ/T` of the breaks `copies` ([`break_copies`]) for the zeros z, with
/// `theta = τ/T`.
fn break_phases(copies: &[(usize, usize)], z: &[f64], theta: f64) -> Vec<f64> {
    copies
        .iter()
        .map(|&(i, k)| z[i] + k as f64 * theta)
        .collect()
}

/// The eigen-residual of the cycle u of `pr` and, with [`FlowReversalRefinement::stability`],
/// its dominant multipliers (the same eigen-residual to the last bit) and `‖G‖∞`.
fn checked_cycle(
    pr: &DelayCycleProblem<'_, SolvedFlowPipe>,
    u: &[f64],
    o: &FlowReversalRefinement,
) -> Result<(f64, Option<(DominantMultipliers, f64)>), ContinuationError> {
    let Some(iteration) = &o.stability else {
        return Ok((pr.trivial_mode_residual(u)?, None));
    };
    let m = pr.dominant_multipliers(u, iteration)?;
    let mut g = vec![0.0; pr.equations()];
    pr.residual(u, &mut g)?;
    let residual = g.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    Ok((m.eigen_residual, Some((m, residual))))
}

/// Newton's method at fixed β (the last unknown) for the cycle `orbit` of `pr`; returns the
/// unknowns.
fn correct_at_fixed_beta(
    pr: &DelayCycleProblem<'_, SolvedFlowPipe>,
    orbit: &PeriodicOrbit,
    beta: f64,
) -> Result<Vec<f64>, ContinuationError> {
    let mut u = pr.pack(orbit, beta)?;
    let m = pr.equations();
    let mut border = vec![0.0; m + 1];
    border[pr.period_component() + 1] = 1.0;
    let mut g = vec![0.0; m];
    let (mut step, iterations) = (f64::INFINITY, 30);
    for _ in 0..iterations {
        pr.residual(&u, &mut g)?;
        let rhs: Vec<f64> = g.iter().map(|x| -x).chain([0.0]).collect();
        let du = match pr.solve_bordered(&u, &border, &rhs) {
            Some(r) => r?,
            None => return Err(ContinuationError::InvalidInput("no bordered solve".into())),
        };
        u.iter_mut().zip(&du).for_each(|(x, d)| *x += d);
        step = du.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if step < 1e-11 * (1.0 + u.iter().fold(0.0_f64, |a, x| a.max(x.abs()))) {
            return Ok(u);
        }
    }
    pr.residual(&u, &mut g)?;
    Err(ContinuationError::NewtonFailed {
        iterations,
        residual: g.iter().fold(0.0_f64, |a, x| a.max(x.abs())),
        step,
    })
}

/// The trivial-mode eigen-residual `‖Mv − v‖/‖v‖` of `orbit` as it is (not corrected), on its
/// own mesh, at parameters `params` with β = `beta` ([`DelayCycleProblem::trivial_mode_residual`]).
pub fn orbit_eigen_residual(
    orbit: &PeriodicOrbit,
    beta: f64,
    params: &[f64],
) -> Result<f64, AnalysisError> {
    let sys = SolvedFlowPipe::default();
    let index = sys.parameter_index("beta")?;
    let pr = DelayCycleProblem::new(&sys, params, index, orbit, None, CollocationNodes::Radau)?;
    Ok(pr.trivial_mode_residual(&pr.pack(orbit, beta)?)?)
}

/// Recomputes the flow-reversal cycle `c` (a cycle of the pipe DDAE at parameters `params`,
/// β = `c.parameter`) on break-aligned meshes: each round locates the zeros of the pressure drop
/// on the current orbit, builds [`break_mesh`] from them and their delay copies, interpolates
/// the orbit onto it and corrects it by Newton at fixed β with Eq 37 in solved form
/// ([`SolvedFlowPipe`]). Returns the last cycle with its eigen-residual.
pub fn refine_flow_reversal_cycle(
    c: &CyclePoint,
    params: &[f64],
    o: &FlowReversalRefinement,
) -> Result<FlowReversalCycle, AnalysisError> {
    refine_keeping_jacobian(c, params, o, &mut KeptCorrection::default())
}

/// The flow-reversal cycles of one branch recomputed in turn with the zeros as unknowns
/// ([`FlowReversalRefinement::zeros_as_unknowns`]), each started from its neighbours on the
/// branch: the secant through the last two aligned cycles and their zeros at the new β (the
/// last one alone after a restart), so the mesh built from the predicted zeros is nearly
/// aligned already, and the previous Jacobian kept while the chord steps contract
/// ([`prv_continuation::correct_with_moving_breaks_reusing`]). A cycle whose correction from its
/// neighbours fails or ends with another number of zeros of the pressure drop than it followed,
/// the first, and one after a cycle without zeros, are recomputed as by
/// [`refine_flow_reversal_cycle`], and if that fails on fixed meshes (its `rounds`).
pub struct FlowReversalSequence {
    params: Vec<f64>,
    refinement: FlowReversalRefinement,
    /// The last two aligned cycles with their β, the latest last.
    neighbours: Vec<(f64, FlowReversalCycle)>,
    kept: KeptCorrection,
}

/// The breaks followed by a moving-zeros correction (pairs (zero, copy), [`break_copies`]) and
/// the mesh layout made for them, kept from cycle to cycle by [`FlowReversalSequence`] so that
/// the mesh keeps its intervals between consecutive breaks and the kept Jacobian fits.
#[derive(Debug, Clone)]
struct KeptLayout {
    zeros: usize,
    copies: Vec<(usize, usize)>,
    layout: BreakMeshLayout,
}

/// What a moving-zeros correction keeps for the next one: its last Jacobian and its layout.
#[derive(Default)]
struct KeptCorrection {
    jacobian: Option<BreakJacobian>,
    layout: Option<KeptLayout>,
}

impl FlowReversalSequence {
    /// A sequence of cycles of the pipe DDAE at parameters `params` (β taken from each cycle).
    pub fn new(params: &[f64], refinement: &FlowReversalRefinement) -> Self {
        FlowReversalSequence {
            params: params.to_vec(),
            refinement: refinement.clone(),
            neighbours: Vec::new(),
            kept: KeptCorrection::default(),
        }
    }

    /// Recomputes the cycle `c`, the next of the sequence (nearest the previous one on the
    /// branch).
    pub fn refine(&mut self, c: &CyclePoint) -> Result<FlowReversalCycle, AnalysisError> {
        let o = self.refinement.clone();
        let mut params = self.params.clone();
        params[2] = c.parameter;
        let from_neighbours = match self.predicted(c.parameter) {
            Some((start, zeros)) if o.zeros_as_unknowns => {
                let sys = SolvedFlowPipe::default();
                let index = sys.parameter_index("beta")?;
                let at = (c.parameter, params.as_slice());
                aligned_by_moving_zeros(&sys, index, &start, zeros, at, &o, &mut self.kept)
                    .ok()
                    // the followed zeros must still be all the zeros of the pressure drop
                    .filter(|f| {
                        pressure_drop_zeros(&f.orbit, params[4], o.samples).len() == f.zeros.len()
                    })
            }
            _ => None,
        };
        let cycle = match from_neighbours {
            Some(cycle) => cycle,
            None => {
                self.neighbours.clear();
                self.kept.layout = None;
                refine_keeping_jacobian(c, &params, &o, &mut self.kept).or_else(|_| {
                    let fixed = FlowReversalRefinement {
                        zeros_as_unknowns: false,
                        ..o.clone()
                    };
                    refine_flow_reversal_cycle(c, &params, &fixed)
                })?
            }
        };
        if cycle.correction.is_some() && !cycle.zeros.is_empty() {
            self.neighbours.push((c.parameter, cycle.clone()));
            if self.neighbours.len() > 2 {
                self.neighbours.remove(0);
            }
        } else {
            self.neighbours.clear();
            self.kept.layout = None;
        }
        Ok(cycle)
    }

    /// The start orbit and zeros at β = `beta` from the last aligned cycles: the secant
    /// `w₁ + s (w₁ − w₀)`, `s = (β − β₁)/(β₁ − β₀)`, in the values (on the last cycle's mesh),
    /// the period and the zeros when the last two have the same number of zeros, the last
    /// cycle itself otherwise; `None` without an aligned cycle with zeros.
    fn predicted(&self, beta: f64) -> Option<(PeriodicOrbit, Vec<f64>)> {
        match self.neighbours.as_slice() {
            [(b0, c0), (b1, c1)] if c0.zeros.len() == c1.zeros.len() && b1 != b0 => {
                let s = (beta - b1) / (b1 - b0);
                let (o0, o1) = (&c0.orbit, &c1.orbit);
                let mut w0 = vec![0.0; o0.dim];
                let mut start = o1.clone();
                start.period = o1.period + s * (o1.period - o0.period);
                let n = o1.dim;
                for k in 0..o1.mesh.points() {
                    o0.eval(o1.mesh.time(k), &mut w0);
                    for (v, w) in start.values[k * n..(k + 1) * n].iter_mut().zip(&w0) {
                        *v += s * (*v - w);
                    }
                }
                let zeros = c1
                    .zeros
                    .iter()
                    .zip(&c0.zeros)
                    .map(|(z1, z0)| z1 + s * (z1 - z0))
                    .collect();
                Some((start, zeros))
            }
            [.., (_, last)] => Some((last.orbit.clone(), last.zeros.clone())),
            [] => None,
        }
    }
}

/// [`refine_flow_reversal_cycle`] with the Jacobian and layout `kept` of the moving-zeros
/// correction kept from an earlier cycle and left for a later one.
fn refine_keeping_jacobian(
    c: &CyclePoint,
    params: &[f64],
    o: &FlowReversalRefinement,
    kept: &mut KeptCorrection,
) -> Result<FlowReversalCycle, AnalysisError> {
    let sys = SolvedFlowPipe::default();
    let index = sys.parameter_index("beta")?;
    let tau = params[4];
    let mut orbit = c.orbit.remesh(Mesh::uniform(o.base_ntst, o.ncol)?);
    if o.uniform_start {
        let pr =
            DelayCycleProblem::new(&sys, params, index, &orbit, None, CollocationNodes::Radau)?;
        orbit = pr.unpack(&correct_at_fixed_beta(&pr, &orbit, c.parameter)?);
    }
    let mut zeros = pressure_drop_zeros(&orbit, tau, o.samples);
    if o.zeros_as_unknowns {
        let at = (c.parameter, params);
        return aligned_by_moving_zeros(&sys, index, &orbit, zeros, at, o, kept);
    }
    let (mut eigen_residual, mut checked) = (f64::INFINITY, None);
    let rounds = o.rounds.max(1);
    for round in 0..rounds {
        let copies = break_copies(&zeros, &orbit, params, o);
        let theta = tau / orbit.period;
        let mesh = break_mesh(&break_phases(&copies, &zeros, theta), o)?;
        let start = orbit.remesh(mesh);
        let pr =
            DelayCycleProblem::new(&sys, params, index, &start, None, CollocationNodes::Radau)?;
        let u = correct_at_fixed_beta(&pr, &start, c.parameter)?;
        if round + 1 == rounds {
            (eigen_residual, checked) = checked_cycle(&pr, &u, o)?;
        }
        orbit = pr.unpack(&u);
        zeros = pressure_drop_zeros(&orbit, tau, o.samples);
    }
    Ok(FlowReversalCycle {
        orbit,
        eigen_residual,
        zeros,
        correction: None,
        collocation_residual: checked.as_ref().map(|m| m.1),
        multipliers: checked.map(|m| m.0),
    })
}

/// One correction of `start` with its pressure-drop zeros (initially `zeros`) as unknowns and
/// the mesh of [`BreakMeshLayout`] following them and their delay copies, at `(β, params)`: on
/// the layout kept in `kept` when it has as many zeros and its mesh fits them, else on one made
/// for them (the copies chosen on `start`, [`break_copies`]); a cycle on a kept layout whose
/// eigen-residual exceeds [`FlowReversalRefinement::kept_layout_check`] is corrected again on
/// its own. The chord iterations start from the kept Jacobian when it fits; the last Jacobian
/// and the layout are left in `kept`.
fn aligned_by_moving_zeros(
    sys: &SolvedFlowPipe,
    index: usize,
    start: &PeriodicOrbit,
    zeros: Vec<f64>,
    (beta, params): (f64, &[f64]),
    o: &FlowReversalRefinement,
    kept: &mut KeptCorrection,
) -> Result<FlowReversalCycle, AnalysisError> {
    let tau = params[4];
    let mut at_beta = params.to_vec();
    at_beta[index] = beta;
    let theta = tau / start.period;
    let reusable = kept.layout.take().filter(|l| {
        l.zeros == zeros.len()
            && l.layout
                .fitting_mesh(&break_phases(&l.copies, &zeros, theta))
                .is_some()
    });
    let fresh = || {
        let copies = break_copies(&zeros, start, &at_beta, o);
        let layout = BreakMeshLayout::new(&break_phases(&copies, &zeros, theta), o);
        KeptLayout {
            zeros: zeros.len(),
            copies,
            layout,
        }
    };
    let reused = reusable.is_some();
    let layout = reusable.unwrap_or_else(fresh);
    let cycle = correct_on_layout(sys, start, &zeros, (beta, &at_beta), o, &layout, kept);
    let cycle = match cycle {
        Ok(c) if !reused || c.eigen_residual <= o.kept_layout_check => Ok((c, layout)),
        _ if reused => {
            let layout = fresh();
            correct_on_layout(sys, start, &zeros, (beta, &at_beta), o, &layout, kept)
                .map(|c| (c, layout))
        }
        failed => failed.map(|c| (c, layout)),
    };
    let (cycle, layout) = cycle?;
    let z = cycle.correction.as_ref().map_or(&cycle.zeros, |a| &a.zeros);
    let breaks = break_phases(&layout.copies, z, tau / cycle.orbit.period);
    kept.layout = Some(KeptLayout {
        layout: layout.layout.anchored(&breaks),
        ..layout
    });
    Ok(cycle)
}

/// The moving-zeros correction of `start` (zeros `zeros`) on the layout `layout` at `(β,
/// params)` (β in `params`), with its check and, if asked, its multipliers
/// ([`FlowReversalRefinement::stability`]); the Jacobian kept in `kept`.
fn correct_on_layout(
    sys: &SolvedFlowPipe,
    start: &PeriodicOrbit,
    zeros: &[f64],
    (beta, params): (f64, &[f64]),
    o: &FlowReversalRefinement,
    layout: &KeptLayout,
    kept: &mut KeptCorrection,
) -> Result<FlowReversalCycle, AnalysisError> {
    let tau = params[4];
    let index = sys.parameter_index("beta")?;
    let condition = |orbit: &PeriodicOrbit, t: f64| valve_flow_argument(orbit, tau, t);
    let copies = &layout.copies;
    let mesh = |z: &[f64], period: f64| layout.layout.mesh(&break_phases(copies, z, tau / period));
    let breaks = MovingBreaks {
        zeros: zeros.to_vec(),
        condition: &condition,
        mesh: &mesh,
    };
    let newton = BreakNewtonOptions::default();
    let aligned = correct_with_moving_breaks_reusing(
        sys,
        params,
        index,
        start,
        &breaks,
        &newton,
        &mut kept.jacobian,
    )?;
    let pr = DelayCycleProblem::new(
        sys,
        params,
        index,
        &aligned.orbit,
        None,
        CollocationNodes::Radau,
    )?;
    let (eigen_residual, multipliers) = checked_cycle(&pr, &pr.pack(&aligned.orbit, beta)?, o)?;
    Ok(FlowReversalCycle {
        eigen_residual,
        orbit: aligned.orbit.clone(),
        zeros: aligned.zeros.iter().map(|z| z.rem_euclid(1.0)).collect(),
        correction: Some(aligned),
        collocation_residual: multipliers.as_ref().map(|m| m.1),
        multipliers: multipliers.map(|m| m.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: [f64; 6] = [0.39, 3.0, 8.15, 10.0, 0.25, 48.2];

    /// States with the pressure drop u of both signs, small and large.
    fn states() -> Vec<([f64; 4], [f64; 4])> {
        let mut out = Vec::new();
        for (y1, y3, fd) in [
            (0.3, 5.0, 1.0),
            (0.05, -0.2, 0.09),
            (0.2, 0.01, -0.004),
            (1.0, -3.0, 0.5),
        ] {
            let wd = [0.1, 0.0, 0.0, fd];
            let mut w = [y1, 0.2, y3, 0.0];
            w[3] = pipe_valve_flow(P[PHI] * y1, y3 + 2.0 * fd) - fd;
            out.push((w, wd));
        }
        out
    }

    #[test]
    fn the_solved_row_vanishes_where_eq_37_holds_and_its_jacobians_are_its_derivatives() {
        let sys = SolvedFlowPipe::default();
        let (mut f, mut jac) = ([0.0; 4], [0.0; 32]);
        for (w, wd) in states() {
            sys.eval(&w, &wd, &P, &mut f);
            let mut implicit = [0.0; 4];
            Ddae(&sys.0).eval(&w, &wd, &P, &mut implicit);
            assert!(
                f[3].abs() < 1e-12 && implicit[3].abs() < 1e-9,
                "{f:?} {implicit:?}"
            );
            assert_eq!(f[..3], implicit[..3]);
            sys.jacobians(&w, &wd, &P, &mut jac);
            for (block, base) in [(0, w), (1, wd)] {
                for col in 0..4 {
                    let h = 1e-7 * (1.0 + base[col].abs());
                    let (mut plus, mut minus) = ([0.0; 4], [0.0; 4]);
                    let (mut wp, mut wm) = ((w, wd), (w, wd));
                    if block == 0 {
                        (wp.0[col], wm.0[col]) = (w[col] + h, w[col] - h);
                    } else {
                        (wp.1[col], wm.1[col]) = (wd[col] + h, wd[col] - h);
                    }
                    sys.eval(&wp.0, &wp.1, &P, &mut plus);
                    sys.eval(&wm.0, &wm.1, &P, &mut minus);
                    let fd = (plus[3] - minus[3]) / (2.0 * h);
                    let exact = jac[16 * block + 12 + col];
                    assert!(
                        (fd - exact).abs() < 1e-5 * (1.0 + exact.abs()),
                        "{w:?} {wd:?} block {block} col {col}: {fd} vs {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn the_solved_row_is_the_implicit_row_divided_by_its_slope_in_f() {
        let sys = SolvedFlowPipe::default();
        let (mut solved, mut implicit) = ([0.0; 32], [0.0; 32]);
        for (w, wd) in states() {
            sys.jacobians(&w, &wd, &P, &mut solved);
            Ddae(&sys.0).jacobians(&w, &wd, &P, &mut implicit);
            let slope = implicit[15];
            for i in [12, 13, 14, 15, 28, 29, 30, 31] {
                let scaled = implicit[i] / slope;
                assert!(
                    (solved[i] - scaled).abs() < 1e-9 * (1.0 + scaled.abs()),
                    "{i}: {} vs {scaled}",
                    solved[i]
                );
            }
        }
    }

    #[test]
    fn the_reflection_factor_is_the_derivative_of_the_solved_flow_in_the_delayed_flow() {
        // f = G(φ y1, y3 + 2 f_τ) − f_τ differentiated in f_τ by central differences, on
        // constant orbits with u of both signs
        for (y1, y3, fd) in [(0.3, 5.0, 1.0), (0.05, -0.2, 0.09), (0.2, 0.01, -0.004)] {
            let orbit = PeriodicOrbit::from_fn(Mesh::uniform(4, 4).unwrap(), 4, 5.0, |_, w| {
                w.copy_from_slice(&[y1, 0.0, y3, fd]);
            });
            let flow = |x: f64| pipe_valve_flow(P[PHI] * y1, y3 + 2.0 * x) - x;
            let h = 1e-7;
            let fd_slope = (flow(fd + h) - flow(fd - h)) / (2.0 * h);
            let r = reflection_factor(&orbit, &P, 0.3);
            assert!((r - fd_slope).abs() < 1e-6, "{r} vs {fd_slope}");
        }
    }

    #[test]
    fn the_break_mesh_has_a_boundary_at_every_break_and_its_grading() {
        let o = FlowReversalRefinement {
            base_ntst: 10,
            ncol: 4,
            grading: 2,
            ..Default::default()
        };
        let mesh = break_mesh(&[0.337, 1.52], &o).unwrap();
        for b in [
            0.337,
            0.337 - 0.025,
            0.337 + 0.0125,
            0.52,
            0.52 + 0.025,
            0.52 - 0.0125,
        ] {
            assert!(
                mesh.t.iter().any(|&t| (t - b).abs() < 1e-15),
                "{b}: {:?}",
                mesh.t
            );
        }
        // the uniform boundary 0.5 is within half the finest step of 0.495 and dropped
        assert!(!mesh.t.iter().any(|&t| (t - 0.5).abs() < 1e-15));
        assert!(
            mesh.t
                .windows(2)
                .all(|p| p[1] - p[0] >= 0.5 * 0.0125 - 1e-15),
            "{:?}",
            mesh.t
        );
    }

    #[test]
    fn the_zeros_of_the_pressure_drop_are_located_to_rounding() {
        // an orbit with u(t) = y3 − f + f(t − θ) = sin 2πt − 0.3 (f ≡ 0): zeros at asin(0.3)/2π
        // and 1/2 − asin(0.3)/2π
        let mesh = Mesh::uniform(40, 7).unwrap();
        let orbit = PeriodicOrbit::from_fn(mesh, 4, 2.0, |t, w| {
            w.copy_from_slice(&[0.1, 0.0, (2.0 * std::f64::consts::PI * t).sin() - 0.3, 0.0]);
        });
        let z = pressure_drop_zeros(&orbit, 0.25, 16);
        let t0 = 0.3_f64.asin() / (2.0 * std::f64::consts::PI);
        assert_eq!(z.len(), 2, "{z:?}");
        assert!(
            (z[0] - t0).abs() < 1e-9 && (z[1] - (0.5 - t0)).abs() < 1e-9,
            "{z:?}"
        );
    }
}
