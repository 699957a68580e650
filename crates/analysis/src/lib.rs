//! # prv-analysis
//!
//! Valve answers composed from the model's closed forms, the integrators and (as they land) the
//! continuation engines:
//!
//! * [`charts`] — the stability charts and minimal-damping maps of the paper's Figs 2–3;
//! * [`steady`] — steady states by long simulation with impacts, and their classification;
//! * [`mod@sweep`] — brute-force bifurcation diagrams in q (Section 4.3, Figs 5–6), and
//!   [`sweep_refined`] the same on a grid refined near the Hopf points and bistable ranges;
//! * [`bistability`] — bistable ranges from continuation: Hopf points, folds of cycles and the
//!   boundary crisis of the impacting attractor on the one-dimensional return map (`prv bistability`);
//! * [`cycles`] — limit-cycle branches from the Hopf points by collocation (`prv cycles`);
//! * [`hopf_continuation`] — Hopf points with their normal forms, Bautin points and line, and
//!   the Hopf-type map of Fig 4, by continuation;
//! * [`frequencies`] — the critical frequencies ω₁, ω₂ of Eq 39 against q with those of the
//!   ODE's Hopf points on the ζ contour (Fig 7, `prv frequencies`);
//! * [`hopf_closed_form`] — closed-form Hopf points in q and the Eq 21 amplitude prediction;
//! * [`cycle_series`] — a periodic-orbit branch as a diagram draws it;
//! * [`safety`] — emergency-opening maps over (q, β) (Section 4.3, last paragraphs);
//! * [`mod@verdict`] — the safe / unsafe verdict with SI margins (damping, vessel volumes, pipe
//!   lengths), the valve with its pipe, and the engineer's assessment: one sentence, reasons in
//!   words, remedies checked by recomputation;
//! * [`glossary`] — the dimensionless quantities in physical terms;
//! * [`orbit_stability`] — a periodic orbit's stability: stable, unstable or undetermined;
//! * [`mod@pipe_boundaries`] — the pipe DDAE's stability boundaries in (q, β) for several delays
//!   (Fig 9), from the closed form and from the computed roots, with the unstable-root counts;
//! * [`pipe_chart_regions`] — the pipe DDAE's (τ, β) chart (Fig 8) with one spectrum per end of
//!   each stretch between the closed-form boundaries, the stretch filled when the ends agree;
//! * [`report_plan`] — what `prv report` computes (cases, meshes, grids) as plain data;
//! * [`runs`] — checkpointed grid runs: the append-only checkpoint format, its reader and writer,
//!   the schedulers (resume, shards, deadline) and the merge of shards.
//!
//! Long computations report to a [`Progress`]; nothing here prints.

// `!(a > b)` is deliberate: it is true for NaN, which must be rejected.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod axis;
pub mod bistability;
pub mod charts;
pub mod cycle_series;
pub mod cycles;
pub mod error;
pub mod frequencies;
pub mod glossary;
pub mod hopf_closed_form;
pub mod hopf_continuation;
pub mod impacting;
pub mod json;
pub mod orbit_stability;
pub mod pipe;
pub mod pipe_boundaries;
pub mod pipe_chart_regions;
pub mod pipe_cycles;
pub mod pipe_flow_reversal;
pub mod pipe_flow_reversal_branch;
pub mod progress;
pub mod report_plan;
pub mod runs;
pub mod safety;
pub mod steady;
pub mod sweep;
pub mod sweep_family;
mod sweep_record;
pub mod sweep_refined;
pub mod verdict;

pub use axis::Axis;
pub use charts::{
    pipe_boundaries, stability_boundary, stability_map, zeta_min_map, BoundaryPoint, Map2D,
    PipeBoundaryPoint,
};
pub use cycle_series::{CycleSeries, CycleSeriesPoint};
pub use error::AnalysisError;
pub use hopf_closed_form::{hopf_points_in_q, ClosedFormHopfPoint, HopfPrediction};
pub use impacting::{
    impacting_orbits, BistableRange, ImpactingFamily, ImpactingOptions, ImpactingPoint,
    ImpactingReport, ImpactingSpecial,
};
pub use progress::{NoProgress, Progress};
pub use report_plan::{
    Fig10Plan, GridSpan, PaperCase, PaperFigurePlan, PaperStiffness, PipeBoundaryPlan, ReportPlan,
    ValueRange,
};
pub use safety::{
    emergency_map, emergency_map_at, emergency_map_checkpointed, EmergencyMap, MapGrid, MapOptions,
    MapPoint, MapRun,
};
pub use steady::{
    pipe_emergency_history, steady_state, steady_state_pipe, time_series, time_series_pipe,
    RunStats, SeatImpact, SteadyClass, SteadyOptions, SteadyState, Trend,
};
pub use sweep::{
    sweep, sweep_checkpointed, Bistable, DownStart, Grazing, Sweep, SweepOptions, SweepPoint,
    SweepRun,
};
pub use sweep_family::{
    family_sweeps, sweep_family_checkpointed, sweep_family_header, FamilySweeps, SweepFamilyGrid,
};
pub use sweep_record::sweep_json;
pub use sweep_refined::{refined_sweep, Refinement};
pub use verdict::{
    large_vessel_check, pipe_check, pipe_length_margins, si_margins, valve_verdict, verdict,
    Assessment, Change, PartStatus, PipeCheck, PipeLengths, Reason, Remedy, RemedyCheck, Scope,
    SiMargins, ValveVerdict, Verdict, VerdictOptions, VolumeCheck,
};
