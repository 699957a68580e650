//! Section 4.3's cases at ζ = 0.39, δ = 3, checked against independent facts: the closed-form
//! equilibrium and eigenvalues (Eqs 15–18), the closed-form Hopf point (Eq 19), and rerunning
//! at a tighter tolerance. Sweeps use short q windows around the features (the physics is local)
//! and the paper's ΔT = 1000 per step.

use prv_analysis::*;
use prv_model::closed_form::vessel_valve::{beta_boundaries, equilibrium, linear_stability};
use prv_model::valve::point::PipeValues;
use prv_model::PipePoint;
use prv_model::ValvePoint;
use prv_model::VesselValve;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;

fn fig5_beta() -> f64 {
    beta_boundaries(&ValvePoint::from_vector([ZETA, DELTA, 1.0, 5.0]).unwrap())
        .unwrap()
        .unwrap()
        .0
}

fn opts(q_min: f64, q_max: f64) -> SweepOptions {
    SweepOptions {
        q_min,
        q_max,
        ..SweepOptions::default()
    }
}

#[test]
fn stable_equilibrium_is_reached_and_the_decay_rate_is_the_closed_form_eigenvalue() {
    let beta = fig5_beta();
    let m = VesselValve::default();
    // a 1 % perturbation: the amplitude-dependent (cubic, Eq 21's Δ) part of the decay rate is
    // then ~1e-4 of the linear rate, so the fit must give Re λ of the linearisation
    for q in [1.0, 3.0, 4.8] {
        let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap();
        let x0 = [1.01 * e.y1, 0.0, e.y3];
        let s = steady_state(&m, &[ZETA, DELTA, beta, q], x0, &SteadyOptions::default()).unwrap();
        assert_eq!(s.class, SteadyClass::Equilibrium, "q = {q}: {s:?}");
        assert_eq!(s.impacts_in_window, 0);
        // the slowest eigenvalue (closed form, Eq 18) sets the decay of the returns
        let lin =
            linear_stability(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap();
        let slowest = lin
            .eigenvalues
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        match s.trend {
            Trend::Decaying { rate } => {
                assert!(
                    (rate - slowest).abs() < 0.01 * slowest.abs(),
                    "q = {q}: fitted {rate}, closed form {slowest}"
                );
                // the state is really on its way: far smaller than the 15 % start
                assert!(s.final_distance < 0.01 * e.y1);
            }
            Trend::Steady => {
                // at rest: the final state is the closed-form equilibrium
                assert!((s.final_state[0] - e.y1).abs() < 1e-6, "{s:?}");
                assert!((s.final_state[2] - e.y3).abs() < 1e-6, "{s:?}");
            }
            t => panic!("q = {q}: unexpected trend {t:?}"),
        }
    }
    // fast decay far from the boundary: settled at rest on the closed-form equilibrium
    let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, 1.0]).unwrap()).unwrap();
    let s = steady_state(
        &m,
        &[ZETA, DELTA, 0.05, 1.0],
        [1.15 * e.y1, 0.0, e.y3],
        &SteadyOptions::default(),
    )
    .unwrap();
    assert!(s.settled && s.class == SteadyClass::Equilibrium, "{s:?}");
    assert!((s.final_state[0] - e.y1).abs() < 1e-6);
}

#[test]
fn fig5_supercritical_no_hysteresis_and_square_root_growth() {
    let beta = fig5_beta();
    assert!((beta - 0.40785).abs() < 1e-4);
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, beta, 1.0]).unwrap(),
        &opts(4.0, 7.0),
        &NoProgress,
    )
    .unwrap();
    assert_eq!(s.failures, 0);
    assert!(s.bistable.is_empty(), "{:?}", s.bistable);
    assert_eq!(s.hopf.len(), 1);
    let q_cr = s.hopf[0].q;
    assert!((q_cr - 5.0).abs() < 1e-3);
    // below q_cr: the equilibrium; above: impact-free oscillations growing from q_cr
    let mut amp2 = Vec::new();
    for (i, p) in s.up.iter().enumerate() {
        let st = p.steady.as_ref().unwrap();
        if p.q < q_cr - 0.1 {
            assert_eq!(st.class, SteadyClass::Equilibrium, "q = {}", p.q);
        }
        if p.q > q_cr + 0.5 && st.settled && st.impacts_in_window == 0 {
            assert_eq!(st.class, SteadyClass::Oscillation, "q = {}", p.q);
            assert!(st.y1_min > 0.0);
            let a = 0.5 * (st.y1_max - st.y1_min);
            amp2.push((p.q, a * a));
            // the down sweep found the same orbit
            let d = s.down[i].steady.as_ref().unwrap();
            assert!((d.y1_max - st.y1_max).abs() < 1e-5);
        }
    }
    assert!(amp2.len() >= 3, "{amp2:?}");
    // A² linear in q: extrapolating the first settled amplitudes to zero gives q_cr within Δq/2
    let (q1, a1) = amp2[0];
    let (q2, a2) = amp2[1];
    let q0 = q1 - a1 * (q2 - q1) / (a2 - a1);
    eprintln!("A^2 extrapolates to {q0}, closed-form Hopf point {q_cr}; {amp2:?}");
    assert!((q0 - q_cr).abs() < 0.1, "{q0} vs {q_cr}");
    // growth continues to grazing (onset of impacts), found on the up sweep
    let g = s.grazing_up.expect("grazing");
    eprintln!("grazing estimate {g:?}");
    assert!(g.q > 6.4 && g.q < 7.0);
}

#[test]
fn fig5_slow_decay_near_the_hopf_point_is_not_taken_for_an_attractor() {
    // At q = 4.9 the decay rate is ~2e-4: after ΔT = 1000 the 15 % perturbation has shrunk only
    // to ~80 %, which a plain "last half of the run" rule would report as an oscillation.
    let beta = fig5_beta();
    let q = 4.9;
    let e = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap();
    let s = steady_state(
        &VesselValve::default(),
        &[ZETA, DELTA, beta, q],
        [1.15 * e.y1, 0.0, e.y3],
        &SteadyOptions::default(),
    )
    .unwrap();
    assert_eq!(s.class, SteadyClass::Equilibrium, "{s:?}");
    assert!(
        s.final_distance > 0.05 * e.y1,
        "the transient is still large"
    );
    let lin = linear_stability(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap()).unwrap();
    let slowest = lin
        .eigenvalues
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    // at this amplitude the supercritical cubic term speeds the decay up (|rate| > |Re λ|);
    // the linear rate is approached from above as the amplitude shrinks
    match s.trend {
        Trend::Decaying { rate } => {
            eprintln!("q = 4.9: fitted {rate}, Re λ {slowest}");
            assert!(
                rate < slowest && rate > 1.5 * slowest,
                "{rate} vs {slowest}"
            );
        }
        t => panic!("{t:?}"),
    }
}

#[test]
fn fig6a_subcritical_beta_12_chatter_coexists_with_the_stable_equilibrium() {
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &opts(4.0, 6.4),
        &NoProgress,
    )
    .unwrap();
    assert_eq!(s.failures, 0);
    assert_eq!(s.hopf.len(), 1);
    let h = s.hopf[0];
    assert!(!h.stable_below, "stable above the Hopf point (S_V0 domain)");
    eprintln!("beta 12: Hopf {h:?}; bistable {:?}", s.bistable);
    assert_eq!(s.bistable.len(), 1, "{:?}", s.bistable);
    let b = &s.bistable[0];
    // the lower end is the Hopf point, within the sweep step
    assert!(
        (b.q_min - h.q).abs() <= 0.2 + 1e-9,
        "{} vs {}",
        b.q_min,
        h.q
    );
    assert!(b.q_max >= b.q_min + 0.6, "a wide bistable range: {b:?}");
    // over it the up sweep keeps chattering while the other attractor is the equilibrium
    for (cu, cd) in b.up_classes.iter().zip(&b.down_classes) {
        assert!(matches!(cu, SteadyClass::Chatter | SteadyClass::Irregular));
        assert_eq!(*cd, SteadyClass::Equilibrium);
    }
    for (i, &q) in s.q.iter().enumerate() {
        if q >= b.q_min && q <= b.q_max {
            assert!(s.stable[i], "the equilibrium is linearly stable at q = {q}");
        }
    }
}

#[test]
fn fig6b_beta_6_hysteresis_around_the_hopf_point() {
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 6.0, 1.0]).unwrap(),
        &opts(7.4, 9.2),
        &NoProgress,
    )
    .unwrap();
    assert_eq!(s.failures, 0);
    let h = s.hopf[0];
    eprintln!("beta 6: Hopf {h:?}; bistable {:?}", s.bistable);
    let b = s
        .bistable
        .iter()
        .find(|b| b.q_min <= h.q + 0.2 && b.q_max >= h.q - 0.2)
        .expect("a bistable range at the Hopf point");
    assert!(
        b.q_max > h.q,
        "chatter persists above the Hopf point: {b:?}"
    );
    assert!(b
        .up_classes
        .iter()
        .all(|c| matches!(c, SteadyClass::Chatter | SteadyClass::Irregular)));
}

#[test]
fn emergency_map_classes_agree_with_a_direct_simulation_at_rtol_1e_11() {
    // a 5 × 5 grid across the behaviours at ζ = 0.39 (β = 0.4: equilibrium below q = 5,
    // oscillation above; β = 12: chatter below the Hopf point, equilibrium above 6; period-2
    // chatter and irregular motion in between). The map runs with its own options
    // (`SteadyOptions::emergency_map`: DOP853 at rtol 3e-8, early ends once a period is confirmed
    // or rest is certified); the direct simulation with the full rule (Dopri5 at rtol 1e-11,
    // whole window)
    let q = Axis::new("q", 2.0, 8.0, 5, false).unwrap();
    let b = Axis::new("beta", 0.4, 12.0, 5, true).unwrap();
    let map = emergency_map(
        &ValvePoint::from_vector([ZETA, DELTA, 1.0, 1.0]).unwrap(),
        &q,
        &b,
        &MapOptions::default(),
        &NoProgress,
    )
    .unwrap();
    assert_eq!(MapOptions::default().steady, SteadyOptions::emergency_map());
    let tight = MapOptions {
        steady: SteadyOptions {
            rtol: 1e-11,
            atol: 1e-13,
            ..SteadyOptions::default()
        },
        pipe: None,
    };
    assert_eq!(tight.steady.confirm_window, None);
    let mut classes = std::collections::HashSet::new();
    let mut early = 0;
    for p in &map.points {
        let d = prv_analysis::safety::emergency_point(
            &ValvePoint::from_vector([ZETA, DELTA, p.beta, p.q]).unwrap(),
            &tight,
        )
        .unwrap();
        let s = p.steady.as_ref().unwrap();
        eprintln!(
            "q {} beta {}: {:?} (window {}) / {:?}",
            p.q, p.beta, p.class, s.window, d.class
        );
        assert_eq!(p.class, d.class, "q = {}, beta = {}", p.q, p.beta);
        assert_eq!(p.safe, d.safe);
        if let (Some(a), Some(b)) = (s.period, d.steady.as_ref().unwrap().period) {
            assert!((a - b).abs() < 1e-5 * b, "period {a} vs {b}");
        }
        classes.insert(p.class.unwrap());
        if s.window < 500.0 {
            early += 1;
        }
    }
    assert!(classes.len() >= 4, "{classes:?}");
    // the early end is exercised
    assert!(early >= 3, "{early} early ends");
    let sm = map.summary();
    assert_eq!(sm.failed, 0);
    assert_eq!(
        sm.equilibrium + sm.oscillation + sm.chatter + sm.irregular,
        25
    );
}

#[test]
fn chatter_period_from_poincare_returns_equals_the_impact_interval_of_a_tight_run() {
    // β = 3, q = 5: the emergency opening settles on a period-1 chatter orbit (one impact per
    // period). The classifier's period (Poincaré returns at rtol 1e-9) is checked against the
    // interval between the last impacts of an independent solve at rtol 1e-11.
    use prv_integrate::{
        solve_hybrid, EventOptions, Ivp, Method, NoObserver, SolverOptions, Storage,
    };
    let m = VesselValve::default();
    let p = [ZETA, DELTA, 3.0, 5.0];
    let x0 = VesselValve::emergency_opening(DELTA);
    let s = steady_state(&m, &p, x0, &SteadyOptions::default()).unwrap();
    assert_eq!(s.class, SteadyClass::Chatter);
    assert!(s.settled);
    assert_eq!(s.returns_per_period, Some(1));
    assert_eq!(s.impacts, 1);
    let opts = SolverOptions {
        storage: Storage::None,
        ..SolverOptions::with(Method::Dop853, 1e-11, 1e-13)
    };
    let tr = solve_hybrid(
        &Ivp::new(&m, &p, &x0, (0.0, 1000.0)),
        &opts,
        &EventOptions::default(),
        &mut NoObserver,
    )
    .unwrap();
    let imp: Vec<f64> = tr
        .events
        .iter()
        .filter(|e| e.name == "impact")
        .map(|e| e.t)
        .collect();
    let k = imp.len();
    let t_imp = imp[k - 1] - imp[k - 2];
    let period = s.period.unwrap();
    eprintln!("period {period}, impact interval {t_imp}");
    assert!((period - t_imp).abs() < 1e-6 * t_imp, "{period} vs {t_imp}");
}

/// Counts the progress a sweep reports.
#[derive(Default)]
struct Count {
    total: std::sync::atomic::AtomicU64,
    done: std::sync::atomic::AtomicU64,
}

impl Progress for Count {
    fn add_total(&self, n: u64) {
        self.total
            .fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    }
    fn advance(&self, n: u64) {
        self.done.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
    }
}

#[test]
fn failed_points_are_recorded_with_their_error_and_progress_is_complete() {
    // a step budget far too small for ΔT = 1000: every point fails, none is dropped
    let o = SweepOptions {
        q_min: 4.0,
        q_max: 5.0,
        steady: SteadyOptions {
            max_steps: 50,
            ..SteadyOptions::default()
        },
        ..SweepOptions::default()
    };
    let c = Count::default();
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &o,
        &c,
    )
    .unwrap();
    assert_eq!(s.up.len(), 6);
    assert_eq!(s.failures, 12);
    for p in s.up.iter().chain(&s.down) {
        assert!(p.steady.is_none());
        assert!(p
            .error
            .as_deref()
            .unwrap()
            .contains("maximum number of steps"));
    }
    assert!(s.bistable.is_empty(), "failures establish nothing");
    let (t, d) = (
        c.total.load(std::sync::atomic::Ordering::Relaxed),
        c.done.load(std::sync::atomic::Ordering::Relaxed),
    );
    assert_eq!((t, d), (12, 12));
    // invalid options are typed errors
    let bad = SweepOptions {
        dq: 0.0,
        ..SweepOptions::default()
    };
    assert!(matches!(
        sweep(
            &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
            &bad,
            &NoProgress
        ),
        Err(AnalysisError::InvalidOption { .. })
    ));
    // a negative stiffness is refused when the point is built, naming the field
    assert!(matches!(
        ValvePoint::from_vector([ZETA, DELTA, -1.0, 1.0]),
        Err(prv_model::ModelError::InvalidParameter { ref name, .. }) if name == "beta"
    ));
}

#[test]
fn fig6a_in_the_papers_sequential_order_gives_the_same_bistable_range() {
    let o = SweepOptions {
        down_start: DownStart::UpSweepEnd,
        ..opts(4.0, 6.4)
    };
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &o,
        &NoProgress,
    )
    .unwrap();
    let p = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &opts(4.0, 6.4),
        &NoProgress,
    )
    .unwrap();
    eprintln!("sequential {:?}", s.bistable);
    assert_eq!(s.bistable.len(), 1);
    assert!((s.bistable[0].q_min - p.bistable[0].q_min).abs() < 1e-9);
    assert!((s.bistable[0].q_max - p.bistable[0].q_max).abs() < 1e-9);
}

#[test]
fn pipe_ddae_decay_rate_is_a_root_of_the_closed_form_characteristic_function() {
    // The vessel–valve–pipe DDAE (Eqs 34–37) near its equilibrium, 1 % lift perturbation at
    // T = 0: the decay rate fitted from the returns must be the real part of the rightmost root
    // of the closed-form characteristic function χ(λ) of the linearised DDAE.
    use num_complex::Complex64;
    use prv_model::closed_form::pipe::{pipe_equilibrium, PipeLinearisation};
    use prv_model::VesselValvePipe;
    let (beta, q, tau, phi) = (7.0, 3.0, 0.25, 48.2);
    let e = pipe_equilibrium(
        &PipePoint::new(
            ValvePoint::from_vector([0.0, DELTA, 1.0, q]).unwrap(),
            PipeValues {
                tau: 0.0,
                phi,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    let hist = move |t: f64, out: &mut [f64]| {
        let y1 = if t < 0.0 {
            e.valve.y1
        } else {
            1.01 * e.valve.y1
        };
        out[..4].copy_from_slice(&[y1, 0.0, e.valve.y3, e.f]);
    };
    let p = VesselValvePipe::parameters(
        &PipePoint::new(
            ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap(),
            PipeValues {
                tau,
                phi,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    let s = steady_state_pipe(
        &VesselValvePipe::default(),
        &p,
        &hist,
        &SteadyOptions::default(),
    )
    .unwrap();
    assert_eq!(s.class, SteadyClass::Equilibrium, "{s:?}");
    let Trend::Decaying { rate } = s.trend else {
        panic!("{:?}", s.trend)
    };
    let lin = PipeLinearisation::new(
        &PipePoint::new(
            ValvePoint::from_vector([ZETA, DELTA, 1.0, q]).unwrap(),
            PipeValues {
                tau: 0.0,
                phi,
                stiffness: None,
            },
        )
        .unwrap(),
    )
    .unwrap();
    let chi = |l: Complex64| lin.characteristic_function(l, beta, tau, None);
    let mut roots: Vec<Complex64> = Vec::new();
    for k in 0..24 {
        let mut l = Complex64::new(-0.01, 0.25 + 0.125 * k as f64);
        for _ in 0..60 {
            let h = Complex64::new(1e-7, 0.0);
            let d = (chi(l + h) - chi(l - h)) / (2.0 * h);
            let step = chi(l) / d;
            l -= step;
            if step.norm() < 1e-13 {
                break;
            }
        }
        if chi(l).norm() < 1e-9 && l.im > 0.0 && l.re > -1.0 {
            roots.push(l);
        }
    }
    let right = roots
        .iter()
        .copied()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .expect("a root");
    eprintln!("pipe: fitted {rate}, rightmost root {right}");
    assert!(
        (rate - right.re).abs() < 0.01 * right.re.abs(),
        "{rate} vs {right}"
    );
}

#[test]
fn verdicts_of_a_large_vessel_and_of_the_beta_12_bistable_zone() {
    // the sweep of the verdict is limited to q ≤ 7 here (the features lie below)
    let o = VerdictOptions {
        sweep: SweepOptions {
            q_max: 7.0,
            ..SweepOptions::default()
        },
        ..VerdictOptions::default()
    };
    // a large vessel (β = 0.2, the S_V∞ domain) at q = 3: stable, reached, no second attractor
    let v = verdict(
        &ValvePoint::from_vector([ZETA, DELTA, 0.2, 3.0]).unwrap(),
        &o,
        &NoProgress,
    )
    .unwrap();
    assert!(v.safe, "{:?}", v.reasons);
    assert!(v.linearly_stable && !v.bistable_at_q);
    // β = 12, q = 5: linearly stable (above the Hopf point 4.52) but the emergency opening ends
    // in chatter (irregular: no period found) and chatter coexists with the equilibrium in the
    // sweep (Section 4.3)
    let v = verdict(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 5.0]).unwrap(),
        &o,
        &NoProgress,
    )
    .unwrap();
    assert!(v.linearly_stable);
    assert!(!v.safe);
    assert_eq!(
        v.emergency.as_ref().map(|s| s.class),
        Some(SteadyClass::Irregular)
    );
    assert!(v.reasons.contains(&Reason::Irregular), "{:?}", v.reasons);
    assert!(v.reasons.contains(&Reason::Bistable), "{:?}", v.reasons);
    assert!(!v.reasons.contains(&Reason::Unstable));
    // an unstable point is unsafe for that reason first
    let v = verdict(
        &ValvePoint::from_vector([ZETA, DELTA, 2.0, 5.0]).unwrap(),
        &o,
        &NoProgress,
    )
    .unwrap();
    assert!(!v.linearly_stable && v.reasons[0] == Reason::Unstable);
}

#[test]
fn si_margins_follow_the_reference_scales() {
    // V = K Q_ref / (β ω_n p0) (Eq 14) and c = 2 m ω_n ζ (Eq 1), computed here from the scales
    use prv_analysis::verdict::{large_vessel_check, si_margins};
    use prv_model::PhysicalValve;
    let valve = PhysicalValve::example();
    let d = valve.dimensionless().unwrap();
    let sc = valve.scales().unwrap();
    let m = si_margins(&valve).unwrap();
    let (b1, b2) = beta_boundaries(&ValvePoint::from_vector([d.zeta, d.delta, 1.0, d.q]).unwrap())
        .unwrap()
        .unwrap();
    let vol = |beta: f64| valve.bulk_modulus * sc.q_ref / (beta * sc.omega_n * sc.p_ref);
    assert!((m.volume_stable_above.unwrap() - vol(b1)).abs() < 1e-12 * vol(b1));
    assert!((m.volume_stable_below.unwrap() - vol(b2)).abs() < 1e-12 * vol(b2));
    let c_min = 2.0 * valve.mass * sc.omega_n * m.zeta_min;
    assert!((m.damping_min - c_min).abs() < 1e-12 * c_min);
    // the vessel 25 % larger than the boundary's: stable and reached by the emergency opening
    let c = large_vessel_check(&valve, 0.8, &MapOptions::default())
        .unwrap()
        .unwrap();
    assert!((c.vessel_volume - vol(0.8 * b1)).abs() < 1e-12 * c.vessel_volume);
    assert!(c.linearly_stable && c.opening_reaches_equilibrium, "{c:?}");
}

#[test]
fn bistability_is_found_when_both_sweeps_land_on_the_chatter() {
    // With q_max = 5 inside the chatter range, the down sweep starts on the chatter too; the
    // linearly stable equilibrium (closed form) is the second attractor, so [4.6, 5.0] is still
    // reported.
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &opts(4.2, 5.0),
        &NoProgress,
    )
    .unwrap();
    assert!(s
        .down
        .iter()
        .all(|p| p.steady.as_ref().unwrap().class != SteadyClass::Equilibrium));
    assert_eq!(s.bistable.len(), 1, "{:?}", s.bistable);
    assert!((s.bistable[0].q_min - 4.6).abs() < 1e-9 && (s.bistable[0].q_max - 5.0).abs() < 1e-9);
}
