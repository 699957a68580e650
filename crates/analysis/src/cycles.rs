//! Limit-cycle branches of the vessel–valve system (Section 4.1, Figs 5, 6 and 10): the smooth
//! periodic orbits born at a Hopf point in q, with Floquet stability, folds of cycles (the
//! bistable ranges) and the grazing point where `min_t y1(t) = 0` — where impacts with the seat
//! begin. Beyond grazing the smooth orbit penetrates the seat (y1 < 0) and is no longer a motion of
//! the valve; the impacting orbits are the hybrid-orbit computation's business.
//!
//! Composition only: equilibria and the Hopf normal form from `prv-continuation`'s engine I, the
//! cycle branch from its collocation engine ([`prv_continuation::cycles_from_hopf_observed`]).

use crate::orbit_stability::{nontrivial_moduli, orbit_stability, Stability};
use crate::progress::{NoProgress, Progress, StepWatch};
use prv_continuation::{
    continue_equilibria, cycles_from_hopf_observed, ContinuationError, ContinuationSettings,
    CycleSettings, CycleSpecialKind, Mesh,
};
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::{ValvePoint, VesselValve};
use serde::Serialize;

/// What to compute. Every default is documented on its field.
#[derive(Debug, Clone, PartialEq)]
pub struct CyclesOptions {
    /// Damping ratio ζ. Default 0.39.
    pub zeta: f64,
    /// Precompression δ. Default 3.
    pub delta: f64,
    /// Stiffness ratio β. Default 12.
    pub beta: f64,
    /// Lower end of the q range (equilibria are continued from here). Default 0.5.
    pub q_min: f64,
    /// Upper end of the q range (the cycle branch stops there). Default 12.
    pub q_max: f64,
    /// Start at the Hopf point nearest to this q (default: the Hopf point of smallest q).
    pub hopf_near: Option<f64>,
    /// Collocation intervals NTST. Default 50.
    pub ntst: usize,
    /// Collocation points per interval NCOL. Default 4.
    pub ncol: usize,
    /// Maximum number of cycle-branch steps. Default 2000.
    pub max_steps: usize,
    /// Maximum pseudo-arclength step (in `(∫|Δx|²dt + ΔT² + Δq²)^{1/2}`). Default 0.2.
    pub ds_max: f64,
    /// Time budget in seconds: the cycle branch stops at the first step after it and the branch
    /// so far is reported (with `termination: "max_seconds"`). Default: none.
    pub max_seconds: Option<f64>,
    /// Measure the arclength in AUTO's norm, the quadrature of `∫|Δx|² dt` over the
    /// representation points, instead of the mean over them
    /// ([`prv_continuation::CycleSettings::integral_arclength`]): AUTO-07p's step count on the
    /// valve's adapted meshes. Default true (false: the mean, the norm before the sixth session).
    pub integral_arclength: bool,
    /// Locate the grazing point again on the mesh equidistributed for its own orbit, the orbit
    /// started at its minimum so that the minimum is a mesh point
    /// ([`prv_continuation::CycleSettings::relocate_grazing`]): the grazing q independent of the
    /// step history and superconvergent (within 1e-10 of the NTST 400 value at NTST 50, against
    /// ≈ 4e-8 where it was located). Default true.
    pub relocate_grazing: bool,
}

impl Default for CyclesOptions {
    fn default() -> Self {
        CyclesOptions {
            zeta: 0.39,
            delta: 3.0,
            beta: 12.0,
            q_min: 0.5,
            q_max: 12.0,
            hopf_near: None,
            ntst: 50,
            ncol: 4,
            max_steps: 2000,
            ds_max: 0.2,
            max_seconds: None,
            integral_arclength: true,
            relocate_grazing: true,
        }
    }
}

/// The Hopf point the branch starts from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HopfOrigin {
    /// Critical flow rate q_cr.
    pub q: f64,
    /// Critical frequency ω.
    pub omega: f64,
    /// First Lyapunov coefficient (> 0 subcritical, < 0 supercritical).
    pub l1: f64,
}

/// A Floquet multiplier.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// One cycle of the branch.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleRecord {
    /// Flow rate q.
    pub q: f64,
    /// Period (dimensionless time).
    pub period: f64,
    /// min over the orbit of y1 (valve lift).
    pub y1_min: f64,
    /// max over the orbit of y1.
    pub y1_max: f64,
    /// Orbitally stable (all non-trivial multipliers inside the unit circle, beyond the trivial
    /// multiplier's error): true only when `stability` is stable.
    pub stable: bool,
    /// Stable, unstable or undetermined ([`crate::orbit_stability`]).
    pub stability: crate::orbit_stability::Stability,
    /// `|μ_trivial − 1|`: the accuracy check of the multipliers.
    pub trivial_multiplier_error: f64,
    /// Floquet multipliers by decreasing modulus (the trivial one included).
    pub multipliers: Vec<Multiplier>,
}

/// A fold of cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FoldRecord {
    /// Flow rate q at the fold.
    pub q: f64,
    /// min y1 of the fold cycle.
    pub y1_min: f64,
    /// max y1 of the fold cycle.
    pub y1_max: f64,
}

/// A grazing point (min y1 = 0).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GrazingRecord {
    /// Flow rate q at grazing.
    pub q: f64,
    /// Period of the grazing cycle.
    pub period: f64,
}

/// Diagnostics of the computation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CyclesDiagnostics {
    /// NTST.
    pub ntst: usize,
    /// NCOL.
    pub ncol: usize,
    /// Newton iterations of the cycle branch.
    pub newton_iterations: usize,
    /// Condensations of the collocation Jacobian.
    pub condensations: usize,
    /// Mesh re-equidistributions.
    pub mesh_adaptations: usize,
    /// Largest |μ_trivial − 1| over the branch.
    pub max_trivial_multiplier_error: f64,
    /// Largest mesh error estimate over the branch.
    pub max_mesh_error: f64,
    /// Why the branch ended.
    pub termination: String,
}

/// The answer of `prv cycles`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CyclesReport {
    /// The Hopf point of origin.
    pub hopf: HopfOrigin,
    /// The cycles, in order of arclength from the Hopf point.
    pub points: Vec<CycleRecord>,
    /// Folds of cycles.
    pub folds: Vec<FoldRecord>,
    /// Grazing points.
    pub grazing: Vec<GrazingRecord>,
    /// Discretisation and solver diagnostics.
    pub diagnostics: CyclesDiagnostics,
    /// `"max_seconds"` when the time budget stopped the branch ([`CyclesOptions::max_seconds`]);
    /// absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub termination: Option<&'static str>,
}

fn y1(x: &[f64]) -> f64 {
    x[0]
}

/// The cycle branch of the valve from its Hopf point in q (see [`CyclesOptions`]).
pub fn valve_cycles(o: &CyclesOptions) -> Result<CyclesReport, ContinuationError> {
    valve_cycles_watched(o, &NoProgress)
}

/// [`valve_cycles`] reporting one unit of `progress` per accepted step of the cycle branch
/// (announced: [`CyclesOptions::max_steps`]).
pub fn valve_cycles_watched(
    o: &CyclesOptions,
    progress: &dyn Progress,
) -> Result<CyclesReport, ContinuationError> {
    let watch = StepWatch::new(progress, o.max_seconds)?;
    let (br, hopf) = cycle_branch(o, &watch)?;
    let mut r = report(&br, hopf, o);
    r.termination = watch.termination();
    Ok(r)
}

/// The collocation branch itself (its grazing point starts the one-impact family, see
/// [`crate::impacting::one_impact_family_from_grazing`]) and its Hopf point of origin.
pub fn valve_cycle_branch(
    o: &CyclesOptions,
) -> Result<(prv_continuation::CycleBranch, HopfOrigin), ContinuationError> {
    cycle_branch(o, &StepWatch::new(&NoProgress, o.max_seconds)?)
}

/// [`valve_cycle_branch`] watched by `watch`.
fn cycle_branch(
    o: &CyclesOptions,
    watch: &StepWatch<'_>,
) -> Result<(prv_continuation::CycleBranch, HopfOrigin), ContinuationError> {
    if !(o.q_min > 0.0 && o.q_max > o.q_min) {
        return Err(ContinuationError::InvalidInput(format!(
            "need 0 < q_min < q_max (got {}, {})",
            o.q_min, o.q_max
        )));
    }
    let valve = VesselValve::default();
    let start = ValvePoint::from_vector([o.zeta, o.delta, o.beta, o.q_min])?;
    let p = VesselValve::parameters(&start);
    let e = equilibrium(&start)?;
    let eq = continue_equilibria(
        &valve,
        &[e.y1, 0.0, e.y3],
        &p,
        "q",
        &ContinuationSettings {
            ds: 0.05,
            ds_max: ((o.q_max - o.q_min) / 50.0).max(1e-3),
            max_steps: 5000,
            bounds: vec![(o.q_min, o.q_max)],
            ..Default::default()
        },
    )?;
    let no_hopf = || ContinuationError::NoSpecialPoint {
        kind: "Hopf",
        parameter: "q".into(),
        from: o.q_min,
        to: o.q_max,
    };
    let hopf = match o.hopf_near {
        Some(q) => eq.hopf_points().min_by(|a, b| {
            (a.point.parameter - q)
                .abs()
                .total_cmp(&(b.point.parameter - q).abs())
        }),
        None => eq
            .hopf_points()
            .min_by(|a, b| a.point.parameter.total_cmp(&b.point.parameter)),
    }
    .ok_or_else(no_hopf)?;
    let l1 = hopf.l1().ok_or_else(|| match &hopf.analysis {
        Err(e) => e.clone(),
        Ok(_) => no_hopf(),
    })?;
    let settings = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.01,
            ds_max: o.ds_max,
            max_steps: o.max_steps,
            bounds: vec![(o.q_min, o.q_max)],
            ..CycleSettings::default().continuation
        },
        integral_arclength: o.integral_arclength,
        relocate_grazing: o.relocate_grazing,
        ..Default::default()
    };
    watch.expect(o.max_steps);
    let br = cycles_from_hopf_observed(
        &valve,
        &eq,
        hopf,
        Mesh::uniform(o.ntst, o.ncol)?,
        Some(&y1),
        &settings,
        &mut watch.observer(),
    )?;
    let origin = HopfOrigin {
        q: hopf.point.parameter,
        omega: hopf.omega,
        l1,
    };
    Ok((br, origin))
}

fn report(br: &prv_continuation::CycleBranch, hopf: HopfOrigin, o: &CyclesOptions) -> CyclesReport {
    let points = br
        .points
        .iter()
        .map(|c| {
            let (y1_min, y1_max) = c.component_range(0);
            let stability =
                orbit_stability(c.stable, nontrivial_moduli(c), c.trivial_multiplier_error);
            CycleRecord {
                q: c.parameter,
                period: c.period,
                y1_min,
                y1_max,
                stable: stability == Stability::Stable,
                stability,
                trivial_multiplier_error: c.trivial_multiplier_error,
                multipliers: c
                    .multipliers
                    .iter()
                    .map(|z| Multiplier { re: z.re, im: z.im })
                    .collect(),
            }
        })
        .collect();
    let folds = br
        .of_kind(CycleSpecialKind::Fold)
        .map(|s| {
            let (y1_min, y1_max) = s.point.component_range(0);
            FoldRecord {
                q: s.point.parameter,
                y1_min,
                y1_max,
            }
        })
        .collect();
    let grazing = br
        .of_kind(CycleSpecialKind::Grazing)
        .map(|s| GrazingRecord {
            q: s.point.parameter,
            period: s.point.period,
        })
        .collect();
    let fold_max = |f: fn(&prv_continuation::CyclePoint) -> f64| {
        br.points.iter().map(f).fold(0.0_f64, f64::max)
    };
    let diagnostics = CyclesDiagnostics {
        ntst: o.ntst,
        ncol: o.ncol,
        newton_iterations: br.newton_iterations(),
        condensations: br.condensations,
        mesh_adaptations: br.mesh_adaptations,
        max_trivial_multiplier_error: fold_max(|c| c.trivial_multiplier_error),
        max_mesh_error: fold_max(|c| c.mesh_error),
        termination: format!("{:?}", br.termination),
    };
    CyclesReport {
        hopf,
        points,
        folds,
        grazing,
        diagnostics,
        termination: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_6_report_has_the_fold_and_the_grazing_point() {
        let r = valve_cycles(&CyclesOptions {
            beta: 6.0,
            hopf_near: Some(8.11),
            ..Default::default()
        })
        .unwrap();
        assert!((r.hopf.q - 8.114_001_477).abs() < 1e-8 && r.hopf.l1 < 0.0);
        assert_eq!(r.folds.len(), 1);
        assert!((r.folds[0].q - 7.946_485_586).abs() < 1e-8);
        assert_eq!(r.grazing.len(), 1);
        assert!((r.grazing[0].q - 8.786_229_9).abs() < 1e-6);
        assert!(r.points.first().unwrap().y1_max > r.points.first().unwrap().y1_min);
        assert!(r.diagnostics.max_trivial_multiplier_error < 1e-8);
    }

    #[test]
    fn no_hopf_point_is_a_typed_error() {
        let e = valve_cycles(&CyclesOptions {
            beta: 12.0,
            q_min: 0.5,
            q_max: 2.0,
            ..Default::default()
        });
        assert!(
            matches!(e, Err(ContinuationError::NoSpecialPoint { .. })),
            "{e:?}"
        );
    }
}
