//! The engineer's verdict: every listed remedy is applied to the physical valve and the whole
//! verdict recomputed from the changed valve (it must come out safe in the remedy's scope, or
//! the remedy must say what is still wrong); the words follow the computed classes; a part that
//! does not apply (no real frequency of Eq 39) is marked so instead of failing the verdict.

use prv_analysis::pipe::{pipe_spectrum, PipeCase};
use prv_analysis::verdict::remedies::apply;
use prv_analysis::{
    valve_verdict, Change, NoProgress, PartStatus, Scope, SteadyClass, ValveVerdict, VerdictOptions,
};
use prv_continuation::delay::hopf::HopfOptions;
use prv_model::{Dimensionless, PhysicalValve};

fn verdict_of(valve: &PhysicalValve) -> ValveVerdict {
    valve_verdict(valve, &VerdictOptions::for_valve(valve), &NoProgress).unwrap()
}

/// Applies every remedy of `r` to `valve` and recomputes the verdict of the changed valve.
fn check_remedies(valve: &PhysicalValve, r: &ValveVerdict) {
    let a = &r.assessment;
    let scope = a.remedies_for.expect("a valve to make safe");
    assert!(!a.remedies.is_empty(), "{a:?}");
    for rem in &a.remedies {
        assert_eq!(rem.check.scope, scope);
        assert!((rem.current - current(valve, rem.change)).abs() < 1e-12);
        let changed = apply(valve, rem.change, rem.needed).unwrap();
        let again = verdict_of(&changed);
        let safe_again = match scope {
            Scope::ValveAlone => again.verdict.safe,
            Scope::WithPipe => again.with_pipe.as_ref().unwrap().safe,
        };
        assert_eq!(safe_again, rem.check.safe, "{rem:?}");
        if rem.check.safe {
            assert!(rem.check.remaining.is_empty());
        } else {
            assert!(!rem.check.remaining.is_empty(), "{rem:?}");
        }
        // a damping or vessel remedy is at least the closed-form bound of linear stability
        if let Some(bound) = rem.linear_bound {
            assert!(rem.needed > bound, "{rem:?}");
            if scope == Scope::ValveAlone && rem.check.safe {
                assert!(again.verdict.linearly_stable);
            }
        }
        if let Some((lo, hi)) = rem.stable_range {
            assert!(lo < rem.needed && rem.needed < hi);
        }
    }
}

fn current(valve: &PhysicalValve, change: Change) -> f64 {
    match change {
        Change::Damping => valve.damping,
        Change::VesselVolume => valve.vessel_volume,
        Change::PipeLength => valve.pipe.unwrap().length,
    }
}

/// The reasons say "irregular" (not "chatter") for an irregular opening, and "unstable" of the
/// valve with its pipe only when its DDAE has unstable roots.
fn check_words(r: &ValveVerdict) {
    let a = &r.assessment;
    let with_pipe = |s: &&String| s.starts_with("with its pipe");
    if r.verdict.emergency.as_ref().map(|s| s.class) == Some(SteadyClass::Irregular) {
        assert!(a.reasons.iter().any(|s| s.contains("irregular")));
        assert!(a.reasons.iter().all(|s| !s.contains("chatter")), "{a:?}");
    }
    if let Some(pc) = &r.with_pipe {
        let unstable_said = a
            .reasons
            .iter()
            .filter(with_pipe)
            .any(|s| s.contains("linearly unstable"));
        assert_eq!(unstable_said, !pc.linearly_stable, "{a:?}");
        assert_eq!(a.scope, Scope::WithPipe);
        assert_eq!(a.safe, pc.safe);
    } else {
        assert_eq!(a.safe, r.verdict.safe);
    }
    assert!(!a.sentence.contains('[') && !a.sentence.is_empty());
    let word = if a.safe {
        "opens safely"
    } else {
        "does not open safely"
    };
    assert!(a.sentence.contains(word), "{}", a.sentence);
}

#[test]
fn the_built_in_valve_is_safe_only_with_its_pipe_and_each_remedy_makes_it_safe_alone() {
    let valve = PhysicalValve::example();
    let r = verdict_of(&valve);
    check_words(&r);
    // with its 0.5 m pipe: no unstable root and the opening settles; alone: ζ < ζ_min
    assert!(r.assessment.safe && !r.verdict.safe && !r.verdict.linearly_stable);
    assert!(r.assessment.sentence.contains("only because of the pipe"));
    assert_eq!(r.assessment.remedies_for, Some(Scope::ValveAlone));
    check_remedies(&valve, &r);
    let d = r
        .assessment
        .definitions
        .iter()
        .map(|d| d.key)
        .collect::<Vec<_>>();
    assert_eq!(d, ["zeta", "delta", "beta", "q", "tau", "phi"]);
}

#[test]
fn the_example_valve_without_its_pipe_is_unsafe_and_each_remedy_is_checked() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/valve.toml");
    let mut valve = PhysicalValve::from_file(std::path::Path::new(example)).unwrap();
    valve.pipe = None;
    let r = verdict_of(&valve);
    check_words(&r);
    assert!(!r.assessment.safe && r.assessment.scope == Scope::ValveAlone);
    assert!(r
        .assessment
        .sentence
        .starts_with("The valve does not open safely"));
    check_remedies(&valve, &r);
}

#[test]
fn a_pipe_outside_its_stable_lengths_gets_a_checked_length_remedy() {
    let mut valve = PhysicalValve::example();
    // 6 m lies above the stable range 0.026–5.2 m of the built-in valve
    valve.pipe.as_mut().unwrap().length = 6.0;
    let r = verdict_of(&valve);
    check_words(&r);
    let pc = r.with_pipe.as_ref().unwrap();
    assert!(!pc.linearly_stable && !r.assessment.safe);
    assert_eq!(r.assessment.remedies_for, Some(Scope::WithPipe));
    assert!(r
        .assessment
        .remedies
        .iter()
        .any(|m| m.change == Change::PipeLength && m.check.safe));
    check_remedies(&valve, &r);
}

#[test]
fn without_a_real_frequency_of_eq_39_the_length_search_is_not_applicable() {
    let valve = PhysicalValve::example();
    let d = valve.dimensionless().unwrap();
    // a set pressure of 1 kPa: δ = 0.01, Eq 39 has no real frequency
    let low = valve
        .with_dimensionless(&Dimensionless { delta: 0.01, ..d })
        .unwrap();
    let r = verdict_of(&low);
    let p = r.pipe.as_ref().unwrap();
    assert!(matches!(p.length_search, PartStatus::NotApplicable { .. }));
    assert!(p.critical_lengths.is_empty() && p.delays.is_none());
    assert!(r
        .assessment
        .not_applicable
        .iter()
        .any(|s| s.starts_with("stable pipe lengths: not applicable")));
    // no root crosses as τ changes: the computed root count is the same at other delays
    let dl = low.dimensionless().unwrap();
    let case = PipeCase {
        q: dl.q,
        zeta: dl.zeta,
        phi: dl.phi.unwrap(),
        delta: dl.delta,
    };
    for tau in [0.05, 1.0, 3.0] {
        let n = pipe_spectrum(&case, dl.beta, tau, None, &HopfOptions::default())
            .unwrap()
            .unstable_count;
        assert_eq!(n, p.unstable_count_at_length, "τ = {tau}");
    }
    assert_eq!(p.stable_ranges.is_empty(), !p.stable_at_length);
    check_words(&r);
}
