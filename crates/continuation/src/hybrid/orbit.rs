//! Periodic orbits of hybrid systems (impacting / chatter orbits) as multi-segment boundary-value
//! problems, their continuation in one parameter, and their stability by saltation matrices.
//!
//! # Formulation (Dankowicz & Schilder, *Recipes for Continuation*, ch. 19 "hybrid toolbox")
//!
//! A family is fixed by its *signature*: a cyclic list of [`SegmentSpec`]s `(mode_i, event_i)`.
//! Segment `i` starts at `x_i`, follows the vector field `f_{mode_i}` of
//! [`HybridVectorField::mode_rhs`] for an unknown duration `T_i` and ends on the event surface
//! `h_i = 0` of `event_i`; the reset `R_i` of that event maps its end point to the start of the
//! next segment. The unknowns are `u = (x_0, T_0, …, x_{N−1}, T_{N−1}, α)` and the equations
//!
//! ```text
//! R_i(φ_i(x_i, T_i)) − x_{i+1 mod N} = 0       (n per segment: reset and periodicity)
//! h_i(φ_i(x_i, T_i))                 = 0       (1 per segment: event condition)
//! ```
//!
//! `N(n + 1)` equations in `N(n + 1) + 1` unknowns: a curve for [`crate::core::palc`]. No phase
//! condition is needed: the event conditions fix the phase. A seated (sliding-free, rest) phase is
//! a segment in its own mode with its own vector field and its exit event (the valve: seated mode
//! `y1' = y2' = 0`, `y3' = βq`, ending when `y3 = δ`).
//!
//! **Discretisation**: each segment is integrated by the classical fourth-order Runge–Kutta
//! method of prv-integrate ([`prv_integrate::FixedRk4`]) with a fixed number of steps
//! ([`HybridOrbitOptions::steps`]) together with its
//! variational equation `Φ' = f_x Φ` (multiple shooting; the flow is smooth in `x_i`, `T_i` and α,
//! so Newton converges quadratically). The truncation error is `O((T_i/steps)^4)`; it is the
//! same discrete flow in the residual, the Jacobian and the monodromy. A stiff segment gets
//! `steps · 2^k` steps, the least k ≤ 6 with `h·max‖f_x‖∞ ≤` [`HybridOrbitOptions::stiffness_bound`]
//! (RK4's real stability interval ends at `h|λ| = 2.785`).
//!
//! # Stability (di Bernardo, Budd, Champneys, Kowalczyk, *Piecewise-smooth Dynamical Systems*,
//! §2.5 and §6.1)
//!
//! At a transversal event with pre-event state `y`, `f⁻ = f_{mode_i}(y)`, post-event state
//! `R(y)`, `f⁺ = f_{mode_{i+1}}(R(y))`, the saltation matrix is
//!
//! ```text
//! S = R_x + (f⁺ − R_x f⁻) h_x / (h_x f⁻)
//! ```
//!
//! and the monodromy of the orbit at `x_0` is `M = S_{N−1} Φ_{N−1} ⋯ S_0 Φ_0`. `S f⁻ = f⁺`, so
//! `f(x_0)` is an eigenvector with the trivial multiplier 1; its distance from 1 is reported as a
//! check ([`HybridOrbitPoint::trivial_multiplier_error`]).
//!
//! # Test functions on a branch
//!
//! * fold: the parameter component of the unit tangent;
//! * period doubling: `Π (1 + μ_k)` over the nontrivial multipliers (changes sign when a real
//!   multiplier crosses −1; complex pairs contribute `|1 + μ|² > 0`);
//! * grazing (a new impact is born): the smallest interior local minimum of the event function
//!   `h_i` along each segment (refined by a parabola through three samples); it crosses zero
//!   where the segment's interior touches the event surface;
//! * zero impact velocity: `max_i σ_i (h_x f⁻)_i`, σ_i = +1 for a falling event and −1 for a
//!   rising one (negative while every segment ends transversally);
//! * zero duration: `min_i T_i` (a phase shrinks away: the valve's seated phase ends when the
//!   impact happens at the re-opening pressure).
//!
//! # Rest phases and rank-deficient monodromies
//!
//! A signature may mix modes: a segment in a rest mode (the valve's seated mode, `f = (0, 0, βq)`)
//! is entered by an event whose reset changes the mode (an impact that sticks) and left by its own
//! exit event. The saltation formula covers both ends with `f⁻`, `f⁺` of the two modes. A reset
//! that forgets state components (sticking: `R(y) = (0, 0, y3)`, `R_x = diag(0, 0, 1)`) makes S,
//! hence M, rank-deficient; the structural rank deficiency d (the largest `n − rank S_i`) is
//! reported and exactly d multipliers are 0 ([`HybridOrbitProblem::floquet`]); the trivial
//! multiplier is sought among the others. Whether each reset's mode agrees with the signature
//! (does the impact stick?) is checked per point ([`HybridOrbitPoint::signature_violation`]).

// `!(a > b)` is deliberate: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::core::error::ContinuationError;
use crate::core::linalg::{eigenvalues, norm_inf};
use crate::core::palc::{
    continue_curve_observed, initial_point, keep_going, ContinuationLog, ContinuationObserver,
    ContinuationProblem, ContinuationSettings, CurvePoint,
};
use crate::cycles::test_functions::period_doubling_test;
use num_complex::Complex64;
use prv_integrate::{EventRecord, FixedRk4, Rk4Field};
use prv_model::{Crossing, HybridVectorField};

/// One segment of a signature: flow in `mode` until `event` of that mode fires.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SegmentSpec {
    /// The mode the segment flows in.
    pub mode: usize,
    /// The event (index into [`prv_model::Hybrid::events`] of `mode`) that ends the segment.
    pub event: usize,
}

/// A hybrid periodic orbit: the signature, the segments' start states and durations.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridOrbit {
    /// The signature (cyclic).
    pub segments: Vec<SegmentSpec>,
    /// Start states `x_i` of the segments, flattened (N × n).
    pub starts: Vec<f64>,
    /// Durations `T_i`.
    pub durations: Vec<f64>,
}

impl HybridOrbit {
    /// The orbit between consecutive event records of a simulation (e.g. from
    /// [`prv_integrate::solve_hybrid`]): `events[k..=k+N]` spans one period with N segments.
    /// Segment `i` starts at `events[i].x_after` in `events[i].mode_after` and ends at
    /// `events[i+1]` (which must fire in that mode).
    pub fn from_events(events: &[EventRecord]) -> Result<Self, ContinuationError> {
        if events.len() < 2 {
            return Err(ContinuationError::InvalidInput(
                "a hybrid orbit needs at least two consecutive events".into(),
            ));
        }
        let mut segments = Vec::new();
        let mut starts = Vec::new();
        let mut durations = Vec::new();
        for w in events.windows(2) {
            if w[1].mode_before != w[0].mode_after {
                return Err(ContinuationError::InvalidInput(format!(
                    "event at t = {} fires in mode {} but the previous event left mode {}",
                    w[1].t, w[1].mode_before, w[0].mode_after
                )));
            }
            segments.push(SegmentSpec {
                mode: w[0].mode_after,
                event: w[1].event,
            });
            starts.extend_from_slice(&w[0].x_after);
            durations.push(w[1].t - w[0].t);
        }
        Ok(HybridOrbit {
            segments,
            starts,
            durations,
        })
    }

    /// The same orbit started at segment `k` (the signature, starts and durations rotated
    /// cyclically so that segment `k` becomes segment 0).
    pub fn rotated(&self, k: usize) -> Self {
        let nseg = self.segments.len();
        if nseg == 0 {
            return self.clone();
        }
        let k = k % nseg;
        let n = self.starts.len() / nseg;
        let mut segments = self.segments.clone();
        let mut durations = self.durations.clone();
        let mut starts = self.starts.clone();
        segments.rotate_left(k);
        durations.rotate_left(k);
        starts.rotate_left(k * n);
        HybridOrbit {
            segments,
            starts,
            durations,
        }
    }

    /// The period `Σ T_i`.
    pub fn period(&self) -> f64 {
        self.durations.iter().sum()
    }

    /// The one-event orbit at a grazing point of a smooth cycle branch (engine II): the smooth
    /// orbit `point` touches the event surface of `segment` where the grazing function `g`
    /// (the event function of that segment) is smallest, with zero approach rate, so it is a
    /// one-event orbit of signature `[segment]` with zero event velocity: it starts at the
    /// touching state `x(t_min)` (a fixed point of the reset there, to the approach rate) and
    /// lasts one period. It starts the one-impact family ([`continue_hybrid_orbits`]).
    pub fn from_grazing(
        point: &crate::cycles::branch::CyclePoint,
        g: &dyn Fn(&[f64]) -> f64,
        segment: SegmentSpec,
    ) -> Self {
        let (_, t_min) = point.orbit.minimum(g);
        let mut x = vec![0.0; point.orbit.dim];
        point.orbit.eval(t_min, &mut x);
        HybridOrbit {
            segments: vec![segment],
            starts: x,
            durations: vec![point.period],
        }
    }
}

/// Options of the hybrid-orbit discretisation and analysis. Every default is on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridOrbitOptions {
    /// RK4 steps per segment (at least; see `stiffness_bound`). Default 2000.
    pub steps: usize,
    /// Largest `h·‖f_x‖∞` allowed along a segment: the step count is doubled (up to 64 ×
    /// `steps`) until it holds, since near RK4's real stability limit (`h|λ| = 2.785`) a stiff
    /// direction (the valve's `∂y3'/∂y3 = −βy1/(2√y3)` as `y3 → 0`) spoils the flow and its
    /// variational equation. Default 1.
    pub stiffness_bound: f64,
    /// A multiplier counts as unstable if `|μ| > 1 + stability_tol`. Default 1e-6.
    pub stability_tol: f64,
    /// Relative step of the central difference for the parameter column of the Jacobian and for
    /// event gradients. Default 1e-6.
    pub fd_step: f64,
}

impl Default for HybridOrbitOptions {
    fn default() -> Self {
        HybridOrbitOptions {
            steps: 2000,
            stiffness_bound: 1.0,
            stability_tol: 1e-6,
            fd_step: 1e-6,
        }
    }
}

/// The multi-segment BVP of a hybrid periodic orbit with one free parameter, as a
/// [`ContinuationProblem`].
pub struct HybridOrbitProblem<'a, M: ?Sized> {
    model: &'a M,
    params: Vec<f64>,
    index: usize,
    segments: Vec<SegmentSpec>,
    opts: HybridOrbitOptions,
}

/// The end of one integrated segment.
struct SegmentEnd {
    /// End state φ_i(x_i, T_i).
    y: Vec<f64>,
    /// Φ_i (row-major n × n), if requested.
    phi: Vec<f64>,
}

/// The vector field of one mode as the fixed-step RK4 of prv-integrate sees it.
struct ModeField<'m, M: ?Sized> {
    model: &'m M,
    mode: usize,
    p: &'m [f64],
}

impl<M: HybridVectorField + ?Sized> Rk4Field for ModeField<'_, M> {
    fn dim(&self) -> usize {
        HybridVectorField::dim(self.model)
    }
    fn rhs(&self, x: &[f64], dx: &mut [f64]) {
        self.model.mode_rhs(self.mode, x, self.p, dx);
    }
    fn jacobian(&self, x: &[f64], jac: &mut [f64]) {
        self.model.mode_jacobian(self.mode, x, self.p, jac);
    }
}

impl<'a, M: HybridVectorField + ?Sized> HybridOrbitProblem<'a, M> {
    /// The problem for the signature of `orbit` with the parameter `name` free (the other
    /// parameters taken from `params`).
    pub fn new(
        model: &'a M,
        params: &[f64],
        name: &str,
        segments: &[SegmentSpec],
        opts: HybridOrbitOptions,
    ) -> Result<Self, ContinuationError> {
        let names = model.parameter_names();
        if params.len() != names.len() {
            return Err(ContinuationError::InvalidInput(format!(
                "{} parameters given, the model has {}",
                params.len(),
                names.len()
            )));
        }
        let index = names.iter().position(|n| *n == name).ok_or_else(|| {
            ContinuationError::InvalidInput(format!("unknown parameter name {name:?}"))
        })?;
        if segments.is_empty() {
            return Err(ContinuationError::InvalidInput("empty signature".into()));
        }
        for s in segments {
            if s.mode >= model.modes().len() || s.event >= model.events(s.mode).len() {
                return Err(ContinuationError::InvalidInput(format!(
                    "segment {s:?} is not a (mode, event) of the model"
                )));
            }
        }
        if opts.steps == 0 || !(opts.fd_step > 0.0) || !(opts.stiffness_bound > 0.0) {
            return Err(ContinuationError::InvalidInput(
                "steps must be positive, fd_step > 0 and stiffness_bound > 0".into(),
            ));
        }
        Ok(HybridOrbitProblem {
            model,
            params: params.to_vec(),
            index,
            segments: segments.to_vec(),
            opts,
        })
    }

    fn n(&self) -> usize {
        self.model.dim()
    }

    /// The unknowns of `orbit` at parameter value `alpha`.
    pub fn pack(&self, orbit: &HybridOrbit, alpha: f64) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n();
        let nseg = self.segments.len();
        if orbit.segments != self.segments
            || orbit.starts.len() != nseg * n
            || orbit.durations.len() != nseg
        {
            return Err(ContinuationError::InvalidInput(
                "orbit does not match the problem's signature or dimension".into(),
            ));
        }
        let mut u = Vec::with_capacity(nseg * (n + 1) + 1);
        for i in 0..nseg {
            u.extend_from_slice(&orbit.starts[i * n..(i + 1) * n]);
            u.push(orbit.durations[i]);
        }
        u.push(alpha);
        Ok(u)
    }

    /// The orbit stored in `u`.
    pub fn unpack(&self, u: &[f64]) -> HybridOrbit {
        let n = self.n();
        let nseg = self.segments.len();
        let mut starts = Vec::with_capacity(nseg * n);
        let mut durations = Vec::with_capacity(nseg);
        for i in 0..nseg {
            let b = i * (n + 1);
            starts.extend_from_slice(&u[b..b + n]);
            durations.push(u[b + n]);
        }
        HybridOrbit {
            segments: self.segments.clone(),
            starts,
            durations,
        }
    }

    /// The full parameter vector at `u`.
    pub fn params_at(&self, u: &[f64]) -> Vec<f64> {
        let mut p = self.params.clone();
        p[self.index] = u[u.len() - 1];
        p
    }

    /// The RK4 step count of a segment: `opts.steps`, doubled (at most six times) until
    /// `h·max_k ‖f_x(z_k)‖∞ ≤ opts.stiffness_bound` on a pass without the variational equation.
    /// Powers of two keep the count constant over Newton iterations unless the bound is crossed.
    fn steps_for(&self, seg: SegmentSpec, x: &[f64], t: f64, p: &[f64]) -> usize {
        let n = self.n();
        let field = ModeField {
            model: self.model,
            mode: seg.mode,
            p,
        };
        let mut steps = self.opts.steps;
        let mut jac = vec![0.0; n * n];
        for _ in 0..6 {
            let h = t / steps as f64;
            let mut stiff = 0.0f64;
            let rk4 = FixedRk4 {
                steps,
                variational: false,
            };
            rk4.flow(&field, x, t, |k, z| {
                if k < steps {
                    self.model.mode_jacobian(seg.mode, z, p, &mut jac);
                    let norm = (0..n)
                        .map(|r| jac[r * n..(r + 1) * n].iter().map(|v| v.abs()).sum::<f64>())
                        .fold(0.0, f64::max);
                    stiff = stiff.max(h.abs() * norm);
                }
            });
            if !(stiff > self.opts.stiffness_bound) {
                break;
            }
            steps *= 2;
        }
        steps
    }

    /// Integrates segment `i` from `x` for time `t` (RK4, fixed steps), with the variational
    /// equation if `variational`; `samples` receives the event function at every step.
    fn integrate(
        &self,
        seg: SegmentSpec,
        x: &[f64],
        t: f64,
        p: &[f64],
        variational: bool,
        mut samples: Option<&mut Vec<f64>>,
    ) -> SegmentEnd {
        let field = ModeField {
            model: self.model,
            mode: seg.mode,
            p,
        };
        let rk4 = FixedRk4 {
            steps: self.steps_for(seg, x, t, p),
            variational,
        };
        if let Some(s) = samples.as_deref_mut() {
            s.clear();
        }
        let end = rk4.flow(&field, x, t, |_, z| {
            if let Some(s) = samples.as_deref_mut() {
                s.push(self.model.event_value(seg.mode, seg.event, z, &[], p));
            }
        });
        SegmentEnd {
            y: end.x,
            phi: end.phi,
        }
    }

    /// The gradient `h_x` of the event function (central differences).
    fn event_gradient(&self, seg: SegmentSpec, y: &[f64], p: &[f64]) -> Vec<f64> {
        let n = self.n();
        let mut g = vec![0.0; n];
        let mut z = y.to_vec();
        for k in 0..n {
            let d = self.opts.fd_step * (1.0 + y[k].abs());
            z[k] = y[k] + d;
            let a = self.model.event_value(seg.mode, seg.event, &z, &[], p);
            z[k] = y[k] - d;
            let b = self.model.event_value(seg.mode, seg.event, &z, &[], p);
            z[k] = y[k];
            g[k] = (a - b) / (2.0 * d);
        }
        g
    }

    fn check(&self, u: &[f64]) -> Result<(), ContinuationError> {
        if u.len() != self.equations() + 1 {
            return Err(ContinuationError::InvalidInput(format!(
                "unknowns have length {}, expected {}",
                u.len(),
                self.equations() + 1
            )));
        }
        if u.iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "hybrid orbit unknowns",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok(())
    }

    fn residual_at(&self, u: &[f64], p: &[f64], out: &mut [f64]) {
        let n = self.n();
        let nseg = self.segments.len();
        for (i, seg) in self.segments.iter().enumerate() {
            let b = i * (n + 1);
            let end = self.integrate(*seg, &u[b..b + n], u[b + n], p, false, None);
            let mut r = end.y.clone();
            self.model.reset(seg.mode, seg.event, &mut r, &[], p);
            let nb = ((i + 1) % nseg) * (n + 1);
            for k in 0..n {
                out[b + k] = r[k] - u[nb + k];
            }
            out[b + n] = self.model.event_value(seg.mode, seg.event, &end.y, &[], p);
        }
    }

    /// The monodromy matrix `M = S_{N−1}Φ_{N−1}⋯S_0Φ_0` at `x_0` (row-major n × n).
    pub fn monodromy(&self, u: &[f64]) -> Result<Vec<f64>, ContinuationError> {
        Ok(self.monodromy_with_deficiency(u)?.0)
    }

    /// The monodromy and its structural rank deficiency `d = n − min_i rank S_i` (the flows Φ_i
    /// are invertible, so `rank M ≤ n − d` and M has at least d zero multipliers). A reset that
    /// forgets part of the state — an impact that sticks into a rest mode, where the state on
    /// entry is `(0, 0, y3)` and on exit always the same point — gives `d > 0` (the valve's
    /// seated orbits: `d = n − 1`, the multipliers are the trivial 1 and zeros). Ranks are
    /// counted by Gaussian elimination with full pivoting, a pivot counting when it exceeds
    /// `1e-10 · max|S_ij|`.
    pub fn monodromy_with_deficiency(
        &self,
        u: &[f64],
    ) -> Result<(Vec<f64>, usize), ContinuationError> {
        self.check(u)?;
        let n = self.n();
        let p = self.params_at(u);
        let mut m = vec![0.0; n * n];
        for k in 0..n {
            m[k * n + k] = 1.0;
        }
        let mut deficiency = 0;
        for (i, seg) in self.segments.iter().enumerate() {
            let b = i * (n + 1);
            let end = self.integrate(*seg, &u[b..b + n], u[b + n], &p, true, None);
            let s = self.saltation(*seg, &end.y, &p)?;
            deficiency = deficiency.max(n - rank(&s, n));
            let sp = matmul(&s, &end.phi, n);
            m = matmul(&sp, &m, n);
        }
        if m.iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "monodromy",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok((m, deficiency))
    }

    /// The saltation matrix `S = R_x + (f⁺ − R_x f⁻) h_x / (h_x f⁻)` at the pre-event state `y`.
    pub fn saltation(
        &self,
        seg: SegmentSpec,
        y: &[f64],
        p: &[f64],
    ) -> Result<Vec<f64>, ContinuationError> {
        let n = self.n();
        let mut rx = vec![0.0; n * n];
        self.model
            .reset_jacobian(seg.mode, seg.event, y, &[], p, &mut rx);
        let mut fm = vec![0.0; n];
        self.model.mode_rhs(seg.mode, y, p, &mut fm);
        let mut yp = y.to_vec();
        let next = self.model.reset(seg.mode, seg.event, &mut yp, &[], p);
        let mut fp = vec![0.0; n];
        self.model.mode_rhs(next, &yp, p, &mut fp);
        let hx = self.event_gradient(seg, y, p);
        let hf: f64 = hx.iter().zip(&fm).map(|(a, b)| a * b).sum();
        let scale = norm_inf(&hx) * norm_inf(&fm);
        if !(hf.abs() > 1e-12 * scale.max(1e-300)) {
            return Err(ContinuationError::SingularMatrix {
                what: "saltation (grazing event: h_x f⁻ = 0)",
                size: n,
                pivot_ratio: hf.abs() / scale.max(1e-300),
            });
        }
        let mut s = rx.clone();
        for r in 0..n {
            let rf: f64 = (0..n).map(|k| rx[r * n + k] * fm[k]).sum();
            let c = (fp[r] - rf) / hf;
            for k in 0..n {
                s[r * n + k] += c * hx[k];
            }
        }
        Ok(s)
    }

    /// Floquet multipliers at `u`: all n eigenvalues of the monodromy (sorted by decreasing
    /// modulus), the index of the trivial one (closest to 1) and its distance from 1.
    pub fn multipliers(
        &self,
        u: &[f64],
    ) -> Result<(Vec<Complex64>, usize, f64), ContinuationError> {
        let f = self.floquet(u)?;
        Ok((f.multipliers, f.trivial, f.trivial_error))
    }

    /// The Floquet multipliers with the structural zeros of a rank-deficient monodromy
    /// ([`HybridOrbitProblem::monodromy_with_deficiency`]): the d eigenvalues of smallest
    /// modulus are set to exactly 0 (their computed moduli, rounding noise, are returned as
    /// `zero_error`), and the trivial multiplier is the one closest to 1 among the other n − d.
    pub fn floquet(&self, u: &[f64]) -> Result<Floquet, ContinuationError> {
        let n = self.n();
        let (m, d) = self.monodromy_with_deficiency(u)?;
        let mut mu = eigenvalues(&m, n)?;
        mu.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
        let zero_error = mu[n - d..].iter().map(|z| z.norm()).fold(0.0, f64::max);
        mu[n - d..]
            .iter_mut()
            .for_each(|z| *z = Complex64::new(0.0, 0.0));
        let (trivial, trivial_error) = mu[..n - d]
            .iter()
            .enumerate()
            .map(|(k, z)| (k, (z - Complex64::new(1.0, 0.0)).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY));
        Ok(Floquet {
            multipliers: mu,
            trivial,
            trivial_error,
            structural_zeros: d,
            zero_error,
        })
    }

    /// Whether each event's reset leads into the mode of the next segment of the signature
    /// (the model decides the mode at the end state, e.g. whether an impact sticks): the index
    /// of the first segment whose reset leaves the signature, if any.
    pub fn signature_violation(&self, u: &[f64]) -> Result<Option<usize>, ContinuationError> {
        self.check(u)?;
        let n = self.n();
        let nseg = self.segments.len();
        let p = self.params_at(u);
        for (i, seg) in self.segments.iter().enumerate() {
            let b = i * (n + 1);
            let mut y = self
                .integrate(*seg, &u[b..b + n], u[b + n], &p, false, None)
                .y;
            let next = self.model.reset(seg.mode, seg.event, &mut y, &[], &p);
            if next != self.segments[(i + 1) % nseg].mode {
                return Ok(Some(i));
            }
        }
        Ok(None)
    }

    /// Per segment: the interior minimum of the event function (grazing test; `+∞` when the
    /// event function has no interior local minimum) and the approach rate `h_x f⁻` at the end.
    pub fn event_geometry(&self, u: &[f64]) -> Result<(Vec<f64>, Vec<f64>), ContinuationError> {
        let (mins, rates, _) = self.event_extrema(u)?;
        Ok((mins, rates))
    }

    /// Per segment: the interior minimum of the event function, the approach rate `h_x f⁻` at
    /// the end, and the maximum of the event function (parabola-refined; for an impact on
    /// `y1 = 0`, the largest lift of the segment).
    #[allow(clippy::type_complexity)]
    pub fn event_extrema(
        &self,
        u: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>), ContinuationError> {
        self.check(u)?;
        let n = self.n();
        let p = self.params_at(u);
        let mut mins = Vec::new();
        let mut rates = Vec::new();
        let mut maxs = Vec::new();
        let mut s = Vec::new();
        for (i, seg) in self.segments.iter().enumerate() {
            let b = i * (n + 1);
            let end = self.integrate(*seg, &u[b..b + n], u[b + n], &p, false, Some(&mut s));
            mins.push(interior_minimum(&s));
            let neg: Vec<f64> = s.iter().map(|v| -v).collect();
            let smax = s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            maxs.push((-interior_minimum(&neg)).max(smax));
            let hx = self.event_gradient(*seg, &end.y, &p);
            let mut fm = vec![0.0; n];
            self.model.mode_rhs(seg.mode, &end.y, &p, &mut fm);
            rates.push(hx.iter().zip(&fm).map(|(a, b)| a * b).sum());
        }
        Ok((mins, rates, maxs))
    }

    fn nontrivial(&self, u: &[f64]) -> Result<Vec<Complex64>, ContinuationError> {
        let (mu, k, _) = self.multipliers(u)?;
        Ok(mu
            .into_iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .map(|(_, z)| z)
            .collect())
    }
}

/// The Floquet multipliers of a hybrid orbit ([`HybridOrbitProblem::floquet`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// All n multipliers by decreasing modulus; the last `structural_zeros` are exactly 0.
    pub multipliers: Vec<Complex64>,
    /// Index of the trivial multiplier.
    pub trivial: usize,
    /// Its distance from 1.
    pub trivial_error: f64,
    /// The structural rank deficiency d of the monodromy (zero multipliers).
    pub structural_zeros: usize,
    /// Largest computed modulus among the d multipliers set to 0 (rounding noise).
    pub zero_error: f64,
}

/// The rank of the n × n matrix `a` by Gaussian elimination with full pivoting; a pivot counts
/// when it exceeds `1e-10 · max|a_ij|`.
fn rank(a: &[f64], n: usize) -> usize {
    let mut m = a.to_vec();
    let scale = m.iter().fold(0.0f64, |s, v| s.max(v.abs()));
    if !(scale > 0.0) {
        return 0;
    }
    let mut r = 0;
    let mut rows: Vec<usize> = (0..n).collect();
    let mut cols: Vec<usize> = (0..n).collect();
    while r < n {
        let (mut pi, mut pj, mut best) = (r, r, 0.0);
        for i in r..n {
            for j in r..n {
                let v = m[rows[i] * n + cols[j]].abs();
                if v > best {
                    (pi, pj, best) = (i, j, v);
                }
            }
        }
        if !(best > 1e-10 * scale) {
            break;
        }
        rows.swap(r, pi);
        cols.swap(r, pj);
        let piv = m[rows[r] * n + cols[r]];
        for i in r + 1..n {
            let f = m[rows[i] * n + cols[r]] / piv;
            for j in r..n {
                m[rows[i] * n + cols[j]] -= f * m[rows[r] * n + cols[j]];
            }
        }
        r += 1;
    }
    r
}

/// The sign σ that makes the approach rate `σ h_x f⁻` of a transversal event negative: +1 for
/// a falling event, −1 for a rising one, and for either direction `−|h_x f⁻|` is used.
fn transversality(direction: Crossing, rate: f64) -> f64 {
    match direction {
        Crossing::Falling => rate,
        Crossing::Rising => -rate,
        Crossing::Either => -rate.abs(),
    }
}

/// The smallest interior local minimum of equally spaced samples, refined by a parabola.
fn interior_minimum(s: &[f64]) -> f64 {
    let mut best = f64::INFINITY;
    for k in 1..s.len().saturating_sub(1) {
        let (a, b, c) = (s[k - 1], s[k], s[k + 1]);
        if b <= a && b < c {
            let den = a - 2.0 * b + c;
            let v = if den > 0.0 {
                b - (a - c) * (a - c) / (8.0 * den)
            } else {
                b
            };
            best = best.min(v);
        }
    }
    best
}

fn matmul(a: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * n];
    for r in 0..n {
        for k in 0..n {
            let x = a[r * n + k];
            for j in 0..n {
                c[r * n + j] += x * b[k * n + j];
            }
        }
    }
    c
}

impl<M: HybridVectorField + ?Sized> ContinuationProblem for HybridOrbitProblem<'_, M> {
    fn equations(&self) -> usize {
        self.segments.len() * (self.n() + 1)
    }

    fn residual(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        self.check(u)?;
        let p = self.params_at(u);
        self.residual_at(u, &p, out);
        if out.iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "hybrid orbit residual",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok(())
    }

    fn jacobian(&self, u: &[f64], out: &mut [f64]) -> Result<(), ContinuationError> {
        self.check(u)?;
        let n = self.n();
        let nseg = self.segments.len();
        let m = self.equations();
        let w = m + 1;
        let p = self.params_at(u);
        out[..m * w].iter_mut().for_each(|v| *v = 0.0);
        let mut rx = vec![0.0; n * n];
        let mut f = vec![0.0; n];
        for (i, seg) in self.segments.iter().enumerate() {
            let b = i * (n + 1);
            let end = self.integrate(*seg, &u[b..b + n], u[b + n], &p, true, None);
            self.model
                .reset_jacobian(seg.mode, seg.event, &end.y, &[], &p, &mut rx);
            self.model.mode_rhs(seg.mode, &end.y, &p, &mut f);
            let hx = self.event_gradient(*seg, &end.y, &p);
            let rphi = matmul(&rx, &end.phi, n);
            let nb = ((i + 1) % nseg) * (n + 1);
            for r in 0..n {
                let row = (b + r) * w;
                for c in 0..n {
                    out[row + b + c] = rphi[r * n + c];
                }
                out[row + b + n] = (0..n).map(|k| rx[r * n + k] * f[k]).sum();
                out[row + nb + r] -= 1.0;
            }
            let row = (b + n) * w;
            for c in 0..n {
                out[row + b + c] = (0..n).map(|k| hx[k] * end.phi[k * n + c]).sum();
            }
            out[row + b + n] = hx.iter().zip(&f).map(|(a, b)| a * b).sum();
        }
        // parameter column by central differences of the residual
        let a = u[m];
        let d = self.opts.fd_step * (1.0 + a.abs());
        let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
        let mut pp = p.clone();
        pp[self.index] = a + d;
        self.residual_at(u, &pp, &mut gp);
        pp[self.index] = a - d;
        self.residual_at(u, &pp, &mut gm);
        for r in 0..m {
            out[r * w + m] = (gp[r] - gm[r]) / (2.0 * d);
        }
        if out[..m * w].iter().any(|v| !v.is_finite()) {
            return Err(ContinuationError::NonFinite {
                quantity: "hybrid orbit Jacobian",
                at: u.iter().take(8).copied().collect(),
            });
        }
        Ok(())
    }

    fn parameter_components(&self) -> Vec<usize> {
        vec![self.equations()]
    }

    fn test_names(&self) -> Vec<&'static str> {
        vec![
            "fold",
            "period doubling",
            "grazing",
            "zero impact velocity",
            "zero duration",
        ]
    }

    fn test_functions(
        &self,
        u: &[f64],
        t: &[f64],
        out: &mut [f64],
    ) -> Result<(), ContinuationError> {
        out[0] = t[self.equations()];
        // at a zero impact velocity the saltation matrix does not exist: the period-doubling
        // test is then undefined (NaN, skipped by the detector) while the others locate it
        out[1] = match self.nontrivial(u) {
            Ok(mu) => period_doubling_test(&mu),
            Err(ContinuationError::SingularMatrix { .. }) => f64::NAN,
            Err(e) => return Err(e),
        };
        let (mins, rates) = self.event_geometry(u)?;
        let gmin = mins.iter().copied().fold(f64::INFINITY, f64::min);
        // a finite stand-in where no segment has an interior minimum (no sign change possible)
        out[2] = if gmin.is_finite() { gmin } else { 1.0 };
        out[3] = self
            .segments
            .iter()
            .zip(&rates)
            .map(|(s, r)| transversality(self.model.events(s.mode)[s.event].direction, *r))
            .fold(f64::NEG_INFINITY, f64::max);
        let n = self.n();
        out[4] = (0..self.segments.len())
            .map(|i| u[i * (n + 1) + n])
            .fold(f64::INFINITY, f64::min);
        Ok(())
    }
}

/// A point of a hybrid-orbit branch with its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridOrbitPoint {
    /// The free parameter.
    pub parameter: f64,
    /// The orbit.
    pub orbit: HybridOrbit,
    /// The period `Σ T_i`.
    pub period: f64,
    /// Number of events (impacts) per period: the length of the signature.
    pub events_per_period: usize,
    /// Per segment, the approach rate `h_x f⁻` at its end event (for an impact on `y1 = 0`, the
    /// impact velocity).
    pub event_rates: Vec<f64>,
    /// Per segment, the interior minimum of its event function (`+∞`: none).
    pub interior_minima: Vec<f64>,
    /// Per segment, the maximum of its event function along the segment.
    pub event_maxima: Vec<f64>,
    /// All Floquet multipliers, by decreasing modulus (including the trivial one); empty at a
    /// zero impact velocity (grazing), where the saltation matrix does not exist.
    pub multipliers: Vec<Complex64>,
    /// |μ_trivial − 1| (NaN without multipliers).
    pub trivial_multiplier_error: f64,
    /// Nontrivial multipliers outside the unit circle (by `stability_tol`).
    pub unstable: usize,
    /// ‖G‖∞ at the point (includes the event-condition residuals).
    pub residual: f64,
    /// max_i |h_i(φ_i)|: the event-condition residual.
    pub event_residual: f64,
    /// Newton iterations of the corrector.
    pub newton_iterations: usize,
    /// Structural zero multipliers (rank deficiency of the monodromy, e.g. a rest phase whose
    /// exit state is fixed); 0 without multipliers.
    pub structural_zeros: usize,
    /// Largest computed modulus of the multipliers reported as structural zeros.
    pub zero_multiplier_error: f64,
    /// The first segment whose event's reset (as the model decides it at this point) leads
    /// into a mode other than the next segment's: the orbit then leaves this signature.
    pub signature_violation: Option<usize>,
}

impl HybridOrbitPoint {
    /// Whether the orbit is asymptotically stable (false without multipliers).
    pub fn stable(&self) -> bool {
        self.unstable == 0 && !self.multipliers.is_empty()
    }
}

/// Kinds of special points on a hybrid-orbit branch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum HybridSpecialKind {
    /// Fold (saddle-node) of impacting orbits.
    Fold,
    /// Period doubling (a multiplier through −1).
    PeriodDoubling,
    /// A segment's interior touches the event surface (a new impact is born).
    Grazing,
    /// An impact velocity goes to zero (an impact disappears / chatter accumulation begins).
    ZeroImpactVelocity,
    /// A segment's duration goes to zero (a rest phase disappears).
    ZeroDuration,
}

impl HybridSpecialKind {
    /// The kind of the test function with index `test` of [`HybridOrbitProblem`].
    fn of_test(test: usize) -> Self {
        match test {
            0 => HybridSpecialKind::Fold,
            1 => HybridSpecialKind::PeriodDoubling,
            2 => HybridSpecialKind::Grazing,
            3 => HybridSpecialKind::ZeroImpactVelocity,
            _ => HybridSpecialKind::ZeroDuration,
        }
    }
}

/// A located special point.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridSpecialPoint {
    /// What it is.
    pub kind: HybridSpecialKind,
    /// The point.
    pub point: HybridOrbitPoint,
    /// Index in [`HybridBranch::points`] of the point before it.
    pub after: usize,
}

/// A branch of hybrid periodic orbits.
#[derive(Debug, Clone, PartialEq)]
pub struct HybridBranch {
    /// The parameter name.
    pub parameter: String,
    /// The accepted points.
    pub points: Vec<HybridOrbitPoint>,
    /// Located special points, in order of arclength.
    pub special: Vec<HybridSpecialPoint>,
    /// The PALC log.
    pub log: ContinuationLog,
}

impl<M: HybridVectorField + ?Sized> HybridOrbitProblem<'_, M> {
    /// The diagnostics of a curve point.
    pub fn point(&self, c: &CurvePoint) -> Result<HybridOrbitPoint, ContinuationError> {
        let u = &c.u;
        let orbit = self.unpack(u);
        // none at a zero impact velocity, where the saltation matrix does not exist
        let fl = match self.floquet(u) {
            Ok(f) => f,
            Err(ContinuationError::SingularMatrix { .. }) => Floquet {
                multipliers: Vec::new(),
                trivial: 0,
                trivial_error: f64::NAN,
                structural_zeros: 0,
                zero_error: 0.0,
            },
            Err(e) => return Err(e),
        };
        let (multipliers, k, trivial_multiplier_error) =
            (fl.multipliers, fl.trivial, fl.trivial_error);
        let unstable = multipliers
            .iter()
            .enumerate()
            .filter(|(j, z)| *j != k && z.norm() > 1.0 + self.opts.stability_tol)
            .count();
        let (interior_minima, event_rates, event_maxima) = self.event_extrema(u)?;
        let mut g = vec![0.0; self.equations()];
        self.residual(u, &mut g)?;
        let n = self.n();
        let event_residual = (0..self.segments.len())
            .map(|i| g[i * (n + 1) + n].abs())
            .fold(0.0, f64::max);
        Ok(HybridOrbitPoint {
            parameter: u[u.len() - 1],
            period: orbit.period(),
            events_per_period: orbit.segments.len(),
            orbit,
            event_rates,
            interior_minima,
            event_maxima,
            multipliers,
            trivial_multiplier_error,
            unstable,
            residual: norm_inf(&g),
            event_residual,
            newton_iterations: c.newton_iterations,
            structural_zeros: fl.structural_zeros,
            zero_multiplier_error: fl.zero_error,
            signature_violation: self.signature_violation(u)?,
        })
    }

    /// Corrects `orbit` at the fixed parameter value `alpha` (Newton on the BVP).
    pub fn correct(
        &self,
        orbit: &HybridOrbit,
        alpha: f64,
        settings: &ContinuationSettings,
    ) -> Result<(CurvePoint, HybridOrbitPoint), ContinuationError> {
        let u = self.pack(orbit, alpha)?;
        let c = initial_point(self, &u, settings)?;
        let pt = self.point(&c)?;
        Ok((c, pt))
    }
}

/// Continues the hybrid periodic orbit `orbit` (of the model at `params`) in the parameter `name`:
/// corrects it at `params[name]`, then runs PALC ([`crate::core::palc::continue_curve`]) with fold, period-doubling,
/// grazing and zero-impact-velocity detection. The sign of `settings.ds` picks the direction.
pub fn continue_hybrid_orbits<M: HybridVectorField + ?Sized>(
    model: &M,
    params: &[f64],
    orbit: &HybridOrbit,
    name: &str,
    settings: &ContinuationSettings,
    opts: &HybridOrbitOptions,
) -> Result<HybridBranch, ContinuationError> {
    continue_hybrid_orbits_observed(model, params, orbit, name, settings, opts, &mut keep_going)
}

/// [`continue_hybrid_orbits`] with an observer called after every accepted step; `Break` ends
/// the branch there (its log's termination is [`ContinuationTermination::Stopped`](crate::ContinuationTermination)).
pub fn continue_hybrid_orbits_observed<M: HybridVectorField + ?Sized>(
    model: &M,
    params: &[f64],
    orbit: &HybridOrbit,
    name: &str,
    settings: &ContinuationSettings,
    opts: &HybridOrbitOptions,
    observer: &mut dyn ContinuationObserver,
) -> Result<HybridBranch, ContinuationError> {
    let problem = HybridOrbitProblem::new(model, params, name, &orbit.segments, opts.clone())?;
    let alpha = params[problem.index];
    let u = problem.pack(orbit, alpha)?;
    let start = initial_point(&problem, &u, settings)?;
    let curve = continue_curve_observed(&problem, start, settings, observer)?;
    let points = curve
        .points
        .iter()
        .map(|c| problem.point(c))
        .collect::<Result<Vec<_>, _>>()?;
    let mut special = Vec::new();
    for z in &curve.zeros {
        let kind = HybridSpecialKind::of_test(z.test);
        special.push(HybridSpecialPoint {
            kind,
            point: problem.point(&z.point)?,
            after: z.after,
        });
    }
    Ok(HybridBranch {
        parameter: name.to_string(),
        points,
        special,
        log: curve.log,
    })
}

/// Starts the branch of period-doubled orbits at a period-doubling point `pd` of a branch in the
/// parameter `name` (Kuznetsov, *Elements*, §10.3.2, in the hybrid setting): the orbit is
/// traversed twice (the signature repeated) and, with `v` the eigenvector of the monodromy for
/// μ = −1 at `x_0`, propagated to the segment starts by `v_{i+1} = S_i Φ_i v_i` with the
/// duration changes `δT_i = −h_x Φ_i v_i / (h_x f⁻)` that keep the event conditions, the
/// direction `w = (v, δT; −v, −δT; 0)` is a null vector of the doubled BVP orthogonal to the
/// doubled branch. PALC is started at the PD point along `w` (sign of `settings.ds`), which
/// leaves it on the doubled branch.
pub fn continue_from_period_doubling<M: HybridVectorField + ?Sized>(
    model: &M,
    params: &[f64],
    name: &str,
    pd: &HybridOrbitPoint,
    settings: &ContinuationSettings,
    opts: &HybridOrbitOptions,
) -> Result<HybridBranch, ContinuationError> {
    continue_from_period_doubling_observed(model, params, name, pd, settings, opts, &mut keep_going)
}

/// [`continue_from_period_doubling`] with an observer called after every accepted step.
pub fn continue_from_period_doubling_observed<M: HybridVectorField + ?Sized>(
    model: &M,
    params: &[f64],
    name: &str,
    pd: &HybridOrbitPoint,
    settings: &ContinuationSettings,
    opts: &HybridOrbitOptions,
    observer: &mut dyn ContinuationObserver,
) -> Result<HybridBranch, ContinuationError> {
    let single = HybridOrbitProblem::new(model, params, name, &pd.orbit.segments, opts.clone())?;
    let n = single.n();
    let u1 = single.pack(&pd.orbit, pd.parameter)?;
    let p = single.params_at(&u1);
    let m1 = single.monodromy(&u1)?;
    let (vals, vecs) = crate::core::linalg::eigen(&m1, n)?;
    let (k, _) = vals
        .iter()
        .enumerate()
        .map(|(k, z)| (k, (z + 1.0).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| ContinuationError::InvalidInput("empty monodromy".into()))?;
    if (vals[k] + 1.0).norm() > 1e-4 {
        return Err(ContinuationError::NoSpecialPoint {
            kind: "period doubling (no multiplier near −1)",
            parameter: name.to_string(),
            from: pd.parameter,
            to: pd.parameter,
        });
    }
    // a real eigenvector (the eigenvalue is real); normalise by its largest component
    let mut v: Vec<f64> = vecs[k].iter().map(|z| z.re).collect();
    let scale = norm_inf(&v);
    if !(scale > 0.0) {
        return Err(ContinuationError::NonFinite {
            quantity: "period-doubling eigenvector",
            at: v,
        });
    }
    v.iter_mut().for_each(|x| *x /= scale);
    let nseg = pd.orbit.segments.len();
    let mut w1 = Vec::with_capacity(nseg * (n + 1));
    for (i, seg) in pd.orbit.segments.iter().enumerate() {
        let b = i * (n + 1);
        let end = single.integrate(*seg, &u1[b..b + n], u1[b + n], &p, true, None);
        let hx = single.event_gradient(*seg, &end.y, &p);
        let mut f = vec![0.0; n];
        model.mode_rhs(seg.mode, &end.y, &p, &mut f);
        let phiv: Vec<f64> = (0..n)
            .map(|r| (0..n).map(|c| end.phi[r * n + c] * v[c]).sum())
            .collect();
        let hf: f64 = hx.iter().zip(&f).map(|(a, b)| a * b).sum();
        let dt = -hx.iter().zip(&phiv).map(|(a, b)| a * b).sum::<f64>() / hf;
        w1.extend_from_slice(&v);
        w1.push(dt);
        let s = single.saltation(*seg, &end.y, &p)?;
        v = (0..n)
            .map(|r| (0..n).map(|c| s[r * n + c] * phiv[c]).sum())
            .collect();
    }
    let mut segments = pd.orbit.segments.clone();
    segments.extend_from_slice(&pd.orbit.segments);
    let doubled = HybridOrbit {
        segments: segments.clone(),
        starts: [pd.orbit.starts.clone(), pd.orbit.starts.clone()].concat(),
        durations: [pd.orbit.durations.clone(), pd.orbit.durations.clone()].concat(),
    };
    let problem = HybridOrbitProblem::new(model, params, name, &segments, opts.clone())?;
    let u = problem.pack(&doubled, pd.parameter)?;
    let mut w: Vec<f64> = w1.iter().copied().chain(w1.iter().map(|x| -x)).collect();
    w.push(0.0);
    let norm = crate::core::linalg::norm2(&w);
    let sign = if settings.ds < 0.0 { -1.0 } else { 1.0 };
    w.iter_mut().for_each(|x| *x *= sign / norm);
    let mut g = vec![0.0; problem.equations()];
    problem.residual(&u, &mut g)?;
    let mut tests = vec![0.0; problem.test_names().len()];
    problem.test_functions(&u, &w, &mut tests)?;
    let start = CurvePoint {
        u,
        tangent: w,
        residual: norm_inf(&g),
        newton_iterations: 0,
        tests,
    };
    let s = ContinuationSettings {
        ds: settings.ds.abs(),
        ..settings.clone()
    };
    let curve = continue_curve_observed(&problem, start, &s, observer)?;
    let points = curve
        .points
        .iter()
        .skip(1)
        .map(|c| problem.point(c))
        .collect::<Result<Vec<_>, _>>()?;
    let mut special = Vec::new();
    for z in curve.zeros.iter().filter(|z| z.after > 0) {
        let kind = HybridSpecialKind::of_test(z.test);
        special.push(HybridSpecialPoint {
            kind,
            point: problem.point(&z.point)?,
            after: z.after - 1,
        });
    }
    Ok(HybridBranch {
        parameter: name.to_string(),
        points,
        special,
        log: curve.log,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interior_minimum_is_exact_for_a_parabola_and_ignores_monotone_ends() {
        // samples of (t − 0.537)² + 0.25 at t = 0, 0.1, …, 1: the refined minimum is exact
        let s: Vec<f64> = (0..=10)
            .map(|k| (k as f64 * 0.1 - 0.537).powi(2) + 0.25)
            .collect();
        assert!((interior_minimum(&s) - 0.25).abs() < 1e-14);
        // monotone samples have no interior minimum
        let m: Vec<f64> = (0..10).map(|k| k as f64).collect();
        assert_eq!(interior_minimum(&m), f64::INFINITY);
    }

    #[test]
    fn public_types_are_send_and_sync() {
        fn check<T: Send + Sync>() {}
        check::<HybridOrbit>();
        check::<HybridOrbitOptions>();
        check::<HybridBranch>();
        check::<HybridOrbitPoint>();
        check::<HybridSpecialPoint>();
        check::<HybridOrbitProblem<'_, prv_model::VesselValve>>();
    }
}
