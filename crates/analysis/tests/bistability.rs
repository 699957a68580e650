//! The bistable ranges of `prv_analysis::bistability` at ζ = 0.39, δ = 3 against independent
//! evidence: the brute-force up/down sweeps of `prv_analysis::sweep` (step 0.2), direct
//! simulation on either side of each boundary crisis, the collocation branch's Floquet
//! multipliers, and the seed independence of the one-dimensional return map.

use prv_analysis::bistability::*;
use prv_analysis::cycles::{valve_cycles, CyclesOptions};
use prv_analysis::{sweep, NoProgress, SteadyClass, SweepOptions};
use prv_model::closed_form::vessel_valve::equilibrium;
use prv_model::ValvePoint;

const ZETA: f64 = 0.39;
const DELTA: f64 = 3.0;
const STEP: f64 = 0.2;
const EPS: f64 = 1e-9;

fn report(beta: f64) -> BistabilityReport {
    bistability(
        &ValvePoint::from_vector([ZETA, DELTA, beta, 1.0]).unwrap(),
        &BistabilityOptions::default(),
    )
    .unwrap()
}

fn sweep_range(beta: f64, lo: f64, hi: f64, perturbation: f64) -> (f64, f64) {
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, beta, 1.0]).unwrap(),
        &SweepOptions {
            q_min: lo,
            q_max: hi,
            dq: STEP,
            perturbation,
            ..Default::default()
        },
        &NoProgress,
    )
    .unwrap();
    assert_eq!(s.failures, 0);
    assert_eq!(s.bistable.len(), 1, "{:?}", s.bistable);
    (s.bistable[0].q_min, s.bistable[0].q_max)
}

/// The sweep's ends are the first and last disagreeing grid points, so a true end lies within
/// one step outside them.
fn within_step_below(q: f64, grid_end: f64) -> bool {
    q <= grid_end + EPS && q >= grid_end - STEP - EPS
}
fn within_step_above(q: f64, grid_end: f64) -> bool {
    q >= grid_end - EPS && q <= grid_end + STEP + EPS
}

#[test]
fn beta_12_range_runs_from_the_subcritical_hopf_point_to_the_boundary_crisis_as_the_sweeps_show() {
    let r = report(12.0);
    assert!(r.failures.is_empty(), "{:?}", r.failures);
    assert_eq!(r.ranges.len(), 1, "{:?}", r.ranges);
    let g = &r.ranges[0];
    eprintln!("beta 12: {:?}", (g.q_min, g.q_max, g.lower, g.upper));
    assert_eq!(g.lower, Mechanism::Hopf);
    assert_eq!(g.upper, Mechanism::BoundaryCrisis);
    assert!((g.q_min - r.hopf_q[0]).abs() < 1e-8);
    let kinds: Vec<_> = g.attractors.iter().map(|a| a.kind).collect();
    assert_eq!(
        kinds,
        [
            AttractorKind::StableEquilibrium,
            AttractorKind::ImpactingAttractor
        ]
    );
    // the crisis lies before the unstable cycle grazes the seat (6.2011, no fold)
    assert!(r.folds_of_cycles.is_empty());
    assert!(g.q_max < r.grazing_of_cycles[0]);
    let (lo, hi) = sweep_range(12.0, 4.0, 6.4, 0.15);
    eprintln!("beta 12 sweep: [{lo}, {hi}]");
    assert!(within_step_below(g.q_min, lo), "{} vs {lo}", g.q_min);
    assert!(within_step_above(g.q_max, hi), "{} vs {hi}", g.q_max);
}

#[test]
fn beta_6_range_runs_from_the_fold_of_cycles_to_the_boundary_crisis() {
    let r = report(6.0);
    assert!(r.failures.is_empty(), "{:?}", r.failures);
    assert_eq!(r.ranges.len(), 1, "{:?}", r.ranges);
    let g = &r.ranges[0];
    eprintln!("beta 6: {:?}", (g.q_min, g.q_max, g.lower, g.upper));
    assert_eq!(g.lower, Mechanism::FoldOfCycles);
    assert_eq!(g.upper, Mechanism::BoundaryCrisis);
    assert!((g.q_min - r.folds_of_cycles[0]).abs() < 1e-12);
    // partner of the impacting attractor: the small stable cycle up to the (supercritical) Hopf
    // point, then the stable equilibrium
    let kinds: Vec<_> = g.attractors.iter().map(|a| a.kind).collect();
    assert!(kinds.contains(&AttractorKind::StableSmoothCycle));
    assert!(kinds.contains(&AttractorKind::StableEquilibrium));
    assert!(kinds.contains(&AttractorKind::ImpactingAttractor));
    assert!(g.q_max < r.grazing_of_cycles[0]);
    // lower end against the paper's sweep (15 % kicks)
    let (lo15, hi15) = sweep_range(6.0, 7.4, 9.2, 0.15);
    // upper end against a sweep whose kick (1 %) stays inside the attractor's basin: the 15 %
    // kick is larger than the attractor's distance Φ from the unstable cycle near the crisis
    // (see the next test), so that sweep loses the attractor one step early
    let (_, hi1) = sweep_range(6.0, 7.4, 9.2, 0.01);
    eprintln!("beta 6 sweeps: 15 %: [{lo15}, {hi15}]; 1 %: upper {hi1}");
    assert!(within_step_below(g.q_min, lo15), "{} vs {lo15}", g.q_min);
    assert!(within_step_above(g.q_max, hi1), "{} vs {hi1}", g.q_max);
    assert!(hi15 < hi1);
}

#[test]
fn the_paper_sweeps_15_percent_kick_throws_the_beta_6_attractor_into_the_equilibriums_basin() {
    // the up sweep's state at q = 8.4, kicked y1 → 1.15 y1, restarted at q = 8.6 where the
    // impacting attractor still exists (Φ > 0): its next lift maximum is inside the unstable
    // cycle (below a*), so the orbit decays to the equilibrium
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 6.0, 1.0]).unwrap(),
        &SweepOptions {
            q_min: 7.4,
            q_max: 8.6,
            dq: STEP,
            ..Default::default()
        },
        &NoProgress,
    )
    .unwrap();
    let i = s.q.iter().position(|q| (q - 8.4).abs() < 1e-9).unwrap();
    let st = s.up[i].steady.as_ref().unwrap();
    assert_eq!(st.class, SteadyClass::Irregular);
    let next = s.up[i + 1].steady.as_ref().unwrap();
    assert_eq!(next.class, SteadyClass::Equilibrium);
    let x = st.final_state;
    let probe = crisis_probe(
        &ValvePoint::from_vector([ZETA, DELTA, 6.0, 8.6]).unwrap(),
        11.13,
        &BistabilityOptions::default(),
    )
    .unwrap();
    assert!(probe.margin > 0.2, "{probe:?}");
    let map = ReturnMap::new(
        &ValvePoint::from_vector([ZETA, DELTA, 6.0, 8.6]).unwrap(),
        1e-10,
    )
    .unwrap();
    let kicked = map.returns(&[1.15 * x[0], x[1], x[2]], 2).unwrap();
    eprintln!(
        "kicked returns {:?}, a* {}",
        kicked.iter().map(|r| r.x[0]).collect::<Vec<_>>(),
        probe.a_star
    );
    assert!(kicked[1].x[0] < probe.a_star);
    // and the 1 % kick stays on the attractor
    let soft = map.returns(&[1.01 * x[0], x[1], x[2]], 200).unwrap();
    assert!(soft[1..].iter().all(|r| r.x[0] > probe.a_star));
}

/// From the peak state of the critical orbit: below the crisis the orbit stays beyond the
/// unstable cycle for 1000 returns (impacting in bursts); above it falls inside and decays to the
/// equilibrium.
fn confirm_crisis(beta: f64, q_crisis: f64, a_guess: f64) {
    let o = BistabilityOptions::default();
    for (dq, persists) in [(-0.02, true), (0.02, false)] {
        let q = q_crisis + dq;
        let p = crisis_probe(
            &ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap(),
            a_guess,
            &o,
        )
        .unwrap();
        assert_eq!(p.margin > 0.0, persists, "{p:?}");
        // a tighter, independent integration than the probe's
        let mut map = ReturnMap::new(
            &ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap(),
            1e-12,
        )
        .unwrap();
        map.max_return_time = 10.0;
        let r = map.returns(&p.peak_state, 1000).unwrap();
        let below = r.iter().position(|x| x.x[0] < p.a_star);
        let impacts: usize = r.iter().map(|x| x.impacts).sum();
        let last = r.last().unwrap().x[0];
        eprintln!(
            "beta {beta} q {q}: first return below a* = {:?}, impacts {impacts}, last lift {last}, t {}",
            below,
            r.last().unwrap().t
        );
        if persists {
            assert!(below.is_none());
            assert!(impacts > 20);
            assert!(r.last().unwrap().t > 3000.0);
        } else {
            assert!(below.is_some());
            let eq = equilibrium(&ValvePoint::from_vector([ZETA, DELTA, beta, q]).unwrap())
                .unwrap()
                .y1;
            assert!((last - eq).abs() < 1e-6, "{last} vs {eq}");
        }
    }
}

#[test]
fn crises_are_confirmed_by_direct_simulation_on_either_side() {
    for beta in [12.0, 6.0] {
        let r = report(beta);
        let c = r.crises.last().unwrap();
        assert!(c.margin.abs() < 1e-3, "{c:?}");
        confirm_crisis(beta, c.q, c.a_star);
    }
}

#[test]
fn the_map_is_one_dimensional_and_its_fixed_point_is_the_collocation_cycle() {
    let cyc = valve_cycles(&CyclesOptions {
        beta: 12.0,
        ..Default::default()
    })
    .unwrap();
    let o = BistabilityOptions::default();
    for target in [5.0, 5.6] {
        let c = cyc
            .points
            .iter()
            .min_by(|a, b| (a.q - target).abs().total_cmp(&(b.q - target).abs()))
            .unwrap();
        let p = crisis_probe(
            &ValvePoint::from_vector([ZETA, DELTA, 12.0, c.q]).unwrap(),
            c.y1_max,
            &o,
        )
        .unwrap();
        let mu = c
            .multipliers
            .iter()
            .map(|m| m.re.hypot(m.im))
            .fold(0.0, f64::max);
        eprintln!(
            "q {}: a* {} vs collocation {}; F'(a*) {} vs multiplier {mu}; |det DP| {:e}",
            c.q, p.a_star, c.y1_max, p.slope_at_fixed_point, p.area_contraction
        );
        assert!((p.a_star - c.y1_max).abs() < 1e-5);
        assert!((p.slope_at_fixed_point - mu).abs() < 1e-4);
        assert!(p.area_contraction < 1e-12);
    }
    // seed independence: seeds with two different pressures give the same F at the same lift
    let map = ReturnMap::new(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 5.0]).unwrap(),
        1e-11,
    )
    .unwrap();
    let a = map.returns(&[7.5, 0.0, 2.0], 2).unwrap();
    let (target, fa) = (a[0].x[0], a[1].x[0]);
    let r1 = |s: f64| map.returns(&[s, 0.0, 6.0], 2).unwrap();
    let (mut s0, mut s1) = (7.5, 7.6);
    let (mut g0, mut g1) = (r1(s0)[0].x[0] - target, r1(s1)[0].x[0] - target);
    for _ in 0..30 {
        if g1.abs() < 1e-12 {
            break;
        }
        let s2 = s1 - g1 * (s1 - s0) / (g1 - g0);
        (s0, g0) = (s1, g1);
        s1 = s2;
        g1 = r1(s1)[0].x[0] - target;
    }
    let b = r1(s1);
    eprintln!(
        "F({target}) = {fa} (seed y3 = 2) vs {} (seed y3 = 6)",
        b[1].x[0]
    );
    assert!((b[0].x[0] - target).abs() < 1e-11);
    assert!((b[1].x[0] - fa).abs() < 1e-8);
    assert!(
        (b[0].x[2] - a[0].x[2]).abs() < 1e-8,
        "the same point of the slow curve"
    );
}

#[test]
fn the_sweeps_chatter_lies_in_the_maps_invariant_interval() {
    // β = 12 up sweep over the range: every lift maximum in its analysis window lies in the
    // return map's invariant interval [m, M]
    let s = sweep(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &SweepOptions {
            q_min: 4.0,
            q_max: 5.8,
            dq: STEP,
            ..Default::default()
        },
        &NoProgress,
    )
    .unwrap();
    let cyc = valve_cycles(&CyclesOptions {
        beta: 12.0,
        ..Default::default()
    })
    .unwrap();
    for pt in s.up.iter().filter(|p| p.q > 4.6 - EPS) {
        let st = pt.steady.as_ref().unwrap();
        assert!(matches!(
            st.class,
            SteadyClass::Irregular | SteadyClass::Chatter
        ));
        let c = cyc
            .points
            .iter()
            .min_by(|a, b| (a.q - pt.q).abs().total_cmp(&(b.q - pt.q).abs()))
            .unwrap();
        let p = crisis_probe(
            &ValvePoint::from_vector([ZETA, DELTA, 12.0, pt.q]).unwrap(),
            c.y1_max,
            &BistabilityOptions::default(),
        )
        .unwrap();
        let (lo, hi) = st
            .maxima
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(*v), h.max(*v))
            });
        eprintln!(
            "q {}: sweep maxima [{lo}, {hi}] vs [m, M] = [{}, {}]",
            pt.q, p.minimum, p.peak
        );
        assert!(lo >= p.minimum - 1e-4 && hi <= p.peak + 1e-4);
        // and the simulated attractor fills the interval (its ends to 1 % of its width)
        let w = p.peak - p.minimum;
        assert!(lo <= p.minimum + 0.01 * w && hi >= p.peak - 0.01 * w);
    }
}

#[test]
fn beta_12_period_one_impacting_family_enters_as_an_attractor_without_a_new_range() {
    // the stable physical period-1 family lies between its grazing (3.096) and its period
    // doubling (4.302), below the Hopf point: it coexists with no other attractor found here
    let r = bistability(
        &ValvePoint::from_vector([ZETA, DELTA, 12.0, 1.0]).unwrap(),
        &BistabilityOptions {
            impacting_q_start: Some(4.0),
            ..Default::default()
        },
    )
    .unwrap();
    assert!(r.failures.is_empty(), "{:?}", r.failures);
    let p1: Vec<_> = r
        .attractors
        .iter()
        .filter(|a| a.kind == AttractorKind::StableImpactingOrbit)
        .collect();
    eprintln!("{p1:?}");
    assert_eq!(p1.len(), 1);
    assert_eq!(p1[0].impacts, Some(1));
    assert_eq!(p1[0].lower, Mechanism::ImpactGrazing);
    assert_eq!(p1[0].upper, Mechanism::PeriodDoubling);
    assert!((p1[0].q_min - 3.0963).abs() < 1e-3 && (p1[0].q_max - 4.3022).abs() < 1e-3);
    assert_eq!(r.ranges.len(), 1);
    assert_eq!(r.ranges[0].lower, Mechanism::Hopf);
}
