//! What `prv report` computes, as plain data: the paper's reference cases (Figs 5, 6a, 6b), the
//! Fig 10 pipe-DDAE cases and their collocation mesh, the paper's Figs 2a, 4, 7, 8 and 9, the chart and map grids and the sweep
//! settings. The report command builds [`ReportPlan::default`] (overriding the run time and the
//! map size from its flags), then only calls the analyses and presents their results.

use crate::steady::SteadyOptions;
use crate::sweep_refined::Refinement;

/// The flow-rate step Δq of the report's sweeps near every Hopf point and bistable range: half
/// of [`crate::sweep::SweepOptions::default`]'s 0.2 (at most 0.1 there, as issue 16 asks of the
/// paper's figures).
pub const PAPER_RESOLUTION_DQ: f64 = 0.1;

/// The coarse flow-rate step of the report's refined sweeps, away from the Hopf points and
/// the changes of the diagram: the paper's Δq = 0.2 (the refined sweeps find the bistable ranges
/// of the uniform Δq = 0.1 sweep on the paper's cases, `tests/refined_sweeps.rs`; a coarse 0.4
/// misses the narrow range at the period doubling of Fig 6a's chatter).
pub const PAPER_COARSE_DQ: f64 = 0.2;

/// A uniform grid `min..=max` with `points` values along one parameter axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpan {
    /// The first grid value.
    pub min: f64,
    /// The last grid value.
    pub max: f64,
    /// How many values (ends included).
    pub points: usize,
}

/// A closed interval `min..=max` of one parameter (its grid size is chosen elsewhere).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValueRange {
    /// The lower end.
    pub min: f64,
    /// The upper end.
    pub max: f64,
}

/// How a paper case's system stiffness β is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PaperStiffness {
    /// A fixed β (Figs 6a, 6b).
    Fixed(f64),
    /// The lower linear stability boundary β_cr at the flow rate `q` (Eq 19 solved for β; Fig 5
    /// puts its supercritical Hopf point there), or `fallback` if the boundary has no root.
    LowerBoundaryAt {
        /// The flow rate whose boundary stiffness is used [-].
        q: f64,
        /// The stiffness used if the boundary cannot be solved [-].
        fallback: f64,
    },
}

/// One of the paper's reference bifurcation diagrams in q at ζ = [`ReportPlan::paper_zeta`].
#[derive(Debug, Clone, PartialEq)]
pub struct PaperCase {
    /// The figure's name on the page and in the JSON (`"Fig 5 (supercritical)"`, …).
    pub label: String,
    /// The figure's id on the page (`"fig5"`, `"fig6a"`, `"fig6b"`).
    pub id: String,
    /// The case's system stiffness β.
    pub stiffness: PaperStiffness,
    /// The sweep's first flow rate [-].
    pub q_min: f64,
    /// The sweep's last flow rate [-].
    pub q_max: f64,
}

/// The paper's Fig 10: limit-cycle branches in β of the pipe DDAE (Eqs 34–37) by collocation.
#[derive(Debug, Clone, PartialEq)]
pub struct Fig10Plan {
    /// The flow rates of the branches: the supercritical Hopf point at q = 3 and the subcritical
    /// one at q = 10 (with its fold of cycles close to the Hopf point).
    pub q_values: Vec<f64>,
    /// The damping ratio ζ of the cases.
    pub zeta: f64,
    /// The pipe's dimensionless delay τ = 2 l ω_n / a.
    pub tau: f64,
    /// The pipe's dimensionless parameter φ (Eq 37).
    pub phi: f64,
    /// Collocation intervals (NTST): the trivial-multiplier check near the seat needs a finer
    /// mesh than `prv pipe-cycles`' default (|μ₁ − 1| ≈ 1e-2 at NTST 50, 1e-5 at 100, 1e-6 at
    /// 200 on the q = 3 branch's last points).
    pub ntst: usize,
    /// The tolerance of a point's Floquet check, the eigen-residual ‖Mv − v‖/‖v‖ of its trivial
    /// mode ([`prv_continuation::DeflatedFloquet`]; the |μ₁ − 1| of the eigenvalue nearest 1 is
    /// reported beside it), above which its stability is flagged as not verified.
    pub trivial_multiplier_check: f64,
    /// Refinement rounds of a cycle that fails the check (0: none; the folds are located again
    /// on doubled meshes in any case): the first raises the degree to
    /// [`crate::pipe_cycles::REFINED_DEGREE`] on the same intervals, the others split the
    /// intervals of largest error density. Cycles on which the valve flow reverses are not
    /// refined (the check does not converge there). 4 rounds verify every other cycle of the
    /// q = 3 and q = 10 branches.
    pub refinement_rounds: usize,
    /// The most intervals of a relocated fold's mesh ([`prv_continuation::MeshRefinement`]'s
    /// `fold_max_ntst`): NTST 100 doubled twice; the q = 10 folds then move by at most 6e-7 in
    /// the last doubling and agree with the 800-interval ones to 3e-8.
    pub fold_max_ntst: usize,
    /// Verify the cycles on which the valve flow reverses (the last 48 of the q = 10 branch):
    /// recomputed in turn with the zeros of the pressure drop as unknowns on meshes aligned to
    /// them ([`crate::pipe_cycles::PipeCycleOptions::flow_reversal`]), their stability from
    /// the dominant multipliers of that discretisation. Default false: it costs ≈ 60 s of CPU
    /// on one thread, more than the report's budget (`prv report --verify-flow-reversal`).
    pub verify_flow_reversal: bool,
}

/// The downstream-pipe stability boundaries of Eq 56 (Figs 8–9) drawn over τ.
#[derive(Debug, Clone, PartialEq)]
pub struct PipeBoundaryPlan {
    /// The flow rates whose boundaries are drawn; the valve's q is added when it is more than
    /// [`PipeBoundaryPlan::distinct_rtol`] (relative) away from all of them.
    pub q_values: Vec<f64>,
    /// The relative distance from every listed q above which the valve's q is drawn too.
    pub distinct_rtol: f64,
    /// Grid points along τ from 0 to max(2 τ_valve, [`PipeBoundaryPlan::tau_max_floor`]).
    pub tau_points: usize,
    /// The least upper end of the τ axis.
    pub tau_max_floor: f64,
    /// Boundary values β above this are not drawn.
    pub beta_max: f64,
    /// A jump in β larger than this between neighbouring τ starts a new curve segment.
    pub beta_jump: f64,
}

/// The paper's figures that do not depend on the valve: the Hopf boundary surface (Fig 2a), the
/// Hopf-type map (Fig 4), the critical frequencies (Fig 7) and the pipe charts (Figs 8, 9), at
/// the paper's ζ and φ.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperFigurePlan {
    /// The damping ratio ζ of Figs 4 (its contour), 7, 8 and 9.
    pub zeta: f64,
    /// The pipe parameter φ of Figs 8 and 9 (Eq 38).
    pub phi: f64,
    /// The q mesh of the surface ζ_min(q, β) of Fig 2a.
    pub surface_q: GridSpan,
    /// The β mesh of the surface of Fig 2a.
    pub surface_beta: GridSpan,
    /// The damping planes cut through the surface in Fig 2a (their contours are Fig 2b's
    /// boundaries).
    pub zeta_planes: Vec<f64>,
    /// The q mesh of the Hopf-type map (Fig 4).
    pub hopf_type_q: GridSpan,
    /// The β mesh of the Hopf-type map (Fig 4).
    pub hopf_type_beta: GridSpan,
    /// The q axis of the critical frequencies (Fig 7).
    pub frequencies_q: GridSpan,
    /// The flow rates of the (τ, β) panels of Fig 8.
    pub fig8_q_values: Vec<f64>,
    /// The τ axis of each Fig 8 panel.
    pub fig8_tau: GridSpan,
    /// The β axis of each Fig 8 panel.
    pub fig8_beta: GridSpan,
    /// The delays of the (q, β) panels of Fig 9.
    pub fig9_taus: Vec<f64>,
    /// The q axis of Fig 9.
    pub fig9_q: GridSpan,
    /// The β window and root-tracking grid of Fig 9 (logarithmic).
    pub fig9_beta: GridSpan,
    /// Chebyshev intervals of the pipe spectra of Figs 8 and 9 (default
    /// [`crate::pipe::PIPE_SPECTRUM_NODES`], as `prv pipe-chart` and `prv pipe-boundaries`: the
    /// root counts on the figures' grids are those of 40 intervals, at a quarter of the cost).
    pub spectrum_nodes: usize,
}

impl Default for PaperFigurePlan {
    fn default() -> Self {
        PaperFigurePlan {
            zeta: 0.39,
            phi: 48.2,
            surface_q: GridSpan {
                min: 0.1,
                max: 20.0,
                points: 40,
            },
            surface_beta: GridSpan {
                min: 0.1,
                max: 15.0,
                points: 40,
            },
            zeta_planes: vec![0.2, 0.6],
            hopf_type_q: GridSpan {
                min: 0.5,
                max: 20.0,
                points: 200,
            },
            hopf_type_beta: GridSpan {
                min: 0.1,
                max: 15.0,
                points: 200,
            },
            frequencies_q: GridSpan {
                min: 0.25,
                max: 20.0,
                points: 80,
            },
            fig8_q_values: vec![3.0, 5.0, 10.0],
            fig8_tau: GridSpan {
                min: 0.02,
                max: 2.0,
                points: 24,
            },
            fig8_beta: GridSpan {
                min: 0.5,
                max: 60.0,
                points: 24,
            },
            fig9_taus: vec![0.0, 0.1, 0.25, 0.5],
            fig9_q: GridSpan {
                min: 1.0,
                max: 10.0,
                points: 19,
            },
            fig9_beta: GridSpan {
                min: 0.2,
                max: 100.0,
                points: 60,
            },
            spectrum_nodes: crate::pipe::PIPE_SPECTRUM_NODES,
        }
    }
}

/// Everything `prv report` decides about what to compute, with the report's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportPlan {
    /// Simulation time per sweep step and map point (dimensionless; the paper's 1000): the
    /// sweeps of the verdict and of Figs 5–6 and the emergency-opening maps.
    pub t_run: f64,
    /// The coarse flow-rate step Δq of the sweep at the valve's parameters (verdict section,
    /// and the verdicts that check its remedies), refined by [`ReportPlan::sweep_refinement`]
    /// (default [`PAPER_COARSE_DQ`]).
    pub valve_sweep_dq: f64,
    /// The coarse flow-rate step Δq of the paper's reference sweeps (Figs 5, 6a, 6b), refined
    /// by [`ReportPlan::sweep_refinement`] (default [`PAPER_COARSE_DQ`]).
    pub paper_sweep_dq: f64,
    /// Where the sweeps (the valve's and the paper's) are refined to the fine step
    /// ([`PAPER_RESOLUTION_DQ`]): around every Hopf point and wherever the coarse pass sees a
    /// change (a disagreement of the sweeps, a jump of either branch), so that every Hopf point
    /// and bistable range is resolved to the fine step ([`crate::sweep_refined`]).
    pub sweep_refinement: Refinement,
    /// The q axis of the linear charts: ζ_min (Eq 20, Fig 3) and the stability map (Fig 2b).
    pub chart_q: GridSpan,
    /// The β axis of the linear charts (Figs 2b, 3).
    pub chart_beta: GridSpan,
    /// The ζ contours drawn on the ζ_min chart (Fig 3); the valve's ζ is added to them.
    pub zeta_contours: Vec<f64>,
    /// The damping ratio ζ of the paper's reference sweeps (Figs 5, 6a, 6b).
    pub paper_zeta: f64,
    /// The paper's reference sweeps: Fig 5 (supercritical), Fig 6a (subcritical), Fig 6b (fold
    /// near a supercritical Hopf point).
    pub paper_cases: Vec<PaperCase>,
    /// The least first flow rate of the collocation branch and of the continuation bistability
    /// search overlaid on Figs 5–6 (the cases' q_min is raised to it).
    pub continuation_q_floor: f64,
    /// The pipe-DDAE cycle branches of Fig 10.
    pub fig10: Fig10Plan,
    /// Points per axis of the emergency-opening map (at least 2 are used).
    pub map_points: usize,
    /// The flow-rate range of the emergency-opening maps (valve and pipe), gridded with
    /// [`ReportPlan::map_size`] and [`ReportPlan::pipe_map_size`] points.
    pub map_q: ValueRange,
    /// The stiffness range of the emergency-opening maps (valve and pipe).
    pub map_beta: ValueRange,
    /// The downstream-pipe boundaries of Eq 56 (Figs 8–9).
    pub pipe_boundaries: PipeBoundaryPlan,
    /// The paper's Figs 2a, 4, 7, 8 and 9.
    pub paper_figures: PaperFigurePlan,
}

impl ReportPlan {
    /// Points per axis of the valve's emergency-opening map: [`ReportPlan::map_points`], at
    /// least 2.
    pub fn map_size(&self) -> usize {
        self.map_points.max(2)
    }

    /// Points per axis of the pipe's emergency-opening map (the DDAE is slower): half of
    /// [`ReportPlan::map_size`], at least 2 (25 × 25 at the default 50 × 50).
    pub fn pipe_map_size(&self) -> usize {
        (self.map_size() / 2).max(2)
    }
}

impl Default for ReportPlan {
    fn default() -> Self {
        ReportPlan {
            t_run: SteadyOptions::default().t_run,
            valve_sweep_dq: PAPER_COARSE_DQ,
            paper_sweep_dq: PAPER_COARSE_DQ,
            sweep_refinement: Refinement {
                fine_dq: PAPER_RESOLUTION_DQ,
                ..Refinement::default()
            },
            chart_q: GridSpan {
                min: 0.1,
                max: 20.0,
                points: 200,
            },
            chart_beta: GridSpan {
                min: 0.1,
                max: 15.0,
                points: 150,
            },
            zeta_contours: vec![0.3, 0.39],
            paper_zeta: 0.39,
            paper_cases: vec![
                PaperCase {
                    label: "Fig 5 (supercritical)".into(),
                    id: "fig5".into(),
                    stiffness: PaperStiffness::LowerBoundaryAt {
                        q: 5.0,
                        fallback: 0.40785,
                    },
                    q_min: 3.0,
                    q_max: 8.0,
                },
                PaperCase {
                    label: "Fig 6a (subcritical)".into(),
                    id: "fig6a".into(),
                    stiffness: PaperStiffness::Fixed(12.0),
                    q_min: 0.2,
                    q_max: 12.0,
                },
                PaperCase {
                    label: "Fig 6b (fold near a supercritical Hopf point)".into(),
                    id: "fig6b".into(),
                    stiffness: PaperStiffness::Fixed(6.0),
                    q_min: 0.2,
                    q_max: 12.0,
                },
            ],
            continuation_q_floor: 0.5,
            fig10: Fig10Plan {
                q_values: vec![3.0, 10.0],
                zeta: 0.39,
                tau: 0.25,
                phi: 48.2,
                ntst: 100,
                trivial_multiplier_check: 1e-6,
                refinement_rounds: 4,
                fold_max_ntst: 400,
                verify_flow_reversal: false,
            },
            map_points: 50,
            map_q: ValueRange {
                min: 0.5,
                max: 12.0,
            },
            map_beta: ValueRange {
                min: 0.1,
                max: 15.0,
            },
            pipe_boundaries: PipeBoundaryPlan {
                q_values: vec![3.0, 5.0, 10.0],
                distinct_rtol: 0.05,
                tau_points: 400,
                tau_max_floor: 1.0,
                beta_max: 20.0,
                beta_jump: 2.0,
            },
            paper_figures: PaperFigurePlan::default(),
        }
    }
}
