//! A model the engines have never seen, defined in this file alone: the Duffing–Van der Pol
//! oscillator `x'' − (μ − x²)x' + x + x³ = 0`. Through public APIs only it gets its equilibria,
//! its Hopf point with the first Lyapunov coefficient, the cycle branch born there and the
//! cycles' Floquet multipliers, each checked against closed forms derived here.
//!
//! With y = x': `x' = y`, `y' = (μ − x²)y − x − x³`. Closed forms:
//! * equilibria: x + x³ = 0 has the one real root x = 0, so the origin for every μ; its
//!   Jacobian `[[0, 1], [−1, μ]]` has λ = μ/2 ± i√(1 − μ²/4): a Hopf point at μ_H = 0 with
//!   ω = 1, stable for μ < 0 and with two unstable eigenvalues for 0 < μ < 2;
//! * l1: in (u, v) = (x, −y) the system at μ = 0 is `u' = −v + f`, `v' = u + g` with f = 0,
//!   g = u³ − u²v, and the Guckenheimer–Holmes coefficient is
//!   16a = f_uuu + f_uvv + g_uuv + g_vvv + [second-derivative terms, all zero]/ω = −2, so
//!   a = −1/8 and l1 = 2a/ω = −1/4 (the normalisation ⟨q, q⟩ = 1 of prv, for which the Bautin
//!   normal form has l1 = 2β₂/ω; the reflection (x, y) → (x, −y) is orthogonal and leaves l1
//!   unchanged): supercritical;
//! * the cycles (averaging of `x'' + x = (μ − x²)x' − x³` with x = r cos θ): the radius obeys
//!   r' = μr/2 − r³/8, so r² = 4μ + O(μ²), and the Duffing term shifts the frequency to
//!   1 + 3r²/8 = 1 + 3μ/2, so T = 2π/(1 + 3μ/2) + O(μ²) → 2π at the Hopf point; the radial
//!   Floquet exponent is d(μr/2 − r³/8)/dr = μ/2 − 3r²/8 = −μ, so the non-trivial multiplier is
//!   exp(−μT) (up to O(μ²) in the exponent) and the trivial one is 1.
//!
//! The O(μ²) remainders are bounded with room, not fitted: the period's second-order term
//! collects the Duffing frequency's −21A⁴/256 (Lindstedt), Van der Pol's −μ²/16 and the O(μ²)
//! radius correction, together about 1.7 · 2πμ²; the test allows 2 · 2πμ², and 2μ² for the
//! radius² and for the multiplier's exponent per period.

use prv_continuation::{
    continue_equilibria, cycles_from_hopf, ContinuationSettings, CycleSettings, HopfKind, Mesh,
};
use prv_model::{Parameterised, VectorField};
use std::f64::consts::PI;

/// `x'' − (μ − x²)x' + x + x³ = 0` as (x, y = x'), parameter `[mu]`: the right-hand side and
/// its Jacobian; every higher derivative comes from the traits' finite-difference defaults.
struct DuffingVanDerPol;

impl Parameterised for DuffingVanDerPol {
    fn parameter_names(&self) -> &[&'static str] {
        &["mu"]
    }
}

impl VectorField for DuffingVanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, x: &[f64], p: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = (p[0] - x[0] * x[0]) * x[1] - x[0] - x[0] * x[0] * x[0];
    }
    fn jacobian(&self, x: &[f64], p: &[f64], j: &mut [f64]) {
        j[0] = 0.0;
        j[1] = 1.0;
        j[2] = -2.0 * x[0] * x[1] - 1.0 - 3.0 * x[0] * x[0];
        j[3] = p[0] - x[0] * x[0];
    }
}

/// The closed-form first Lyapunov coefficient at μ_H = 0 (module docs).
const L1: f64 = -0.25;

#[test]
fn a_new_model_gets_equilibria_a_hopf_point_a_cycle_branch_and_its_multipliers() {
    // equilibria: the origin from μ = −0.5 up through the Hopf point to μ = 0.5
    let eq = continue_equilibria(
        &DuffingVanDerPol,
        &[0.0, 0.0],
        &[-0.5],
        "mu",
        &ContinuationSettings {
            ds: 0.05,
            max_steps: 100,
            bounds: vec![(-0.6, 0.6)],
            ..Default::default()
        },
    )
    .unwrap();
    assert!(eq.points.len() > 5);
    for pt in &eq.points {
        assert!(pt.state.iter().all(|x| x.abs() < 1e-12), "{:?}", pt.state);
        if pt.parameter < -1e-9 {
            assert!(pt.stable, "μ = {}", pt.parameter);
        } else if pt.parameter > 1e-9 {
            assert_eq!(pt.unstable, 2, "μ = {}", pt.parameter);
        }
    }
    // the Hopf point: μ_H = 0, ω = 1, l1 = −1/4 (supercritical)
    let hopf: Vec<_> = eq.hopf_points().collect();
    assert_eq!(hopf.len(), 1);
    let h = hopf[0];
    assert!(
        h.point.parameter.abs() < 1e-10,
        "μ_H = {}",
        h.point.parameter
    );
    assert!((h.omega - 1.0).abs() < 1e-10, "ω = {}", h.omega);
    let l1 = h.l1().unwrap();
    assert!((l1 - L1).abs() < 1e-5, "l1 = {l1} vs {L1}");
    assert_eq!(h.kind(), Some(HopfKind::Supercritical));
    // the cycle branch from the Hopf point, on the supercritical side μ > 0
    let settings = CycleSettings {
        continuation: ContinuationSettings {
            ds: 0.005,
            ds_max: 0.01,
            max_steps: 200,
            bounds: vec![(-0.1, 0.1)],
            newton_tol: 1e-12,
            ..CycleSettings::default().continuation
        },
        hopf_amplitude: Some(0.02),
        ..Default::default()
    };
    let br = cycles_from_hopf(
        &DuffingVanDerPol,
        &eq,
        h,
        Mesh::uniform(20, 4).unwrap(),
        None,
        &settings,
    )
    .unwrap();
    assert!(br.points.len() > 5, "{} points", br.points.len());
    let last = br.points.last().unwrap();
    assert!(
        (last.parameter - 0.1).abs() < 1e-12,
        "ended at μ = {}",
        last.parameter
    );
    for pt in &br.points {
        let mu = pt.parameter;
        assert!(mu > 0.0, "a cycle at μ = {mu}");
        // the trivial multiplier is 1
        let trivial = pt.multipliers[pt.trivial];
        assert!((trivial - 1.0).norm() < 1e-8, "μ = {mu}: trivial {trivial}");
        assert!(pt.trivial_multiplier_error < 1e-8);
        // the radius: r² = 4μ + O(μ²) (x = r cos θ + O(r³) harmonics)
        let (lo, hi) = pt.component_range(0);
        let r2 = ((hi - lo) / 2.0).powi(2);
        assert!((r2 - 4.0 * mu).abs() < 2.0 * mu * mu, "μ = {mu}: r² = {r2}");
        // the period: 2π/(1 + 3μ/2) + O(μ²), → 2π at the Hopf point
        let period = 2.0 * PI / (1.0 + 1.5 * mu);
        assert!(
            (pt.period - period).abs() < 2.0 * 2.0 * PI * mu * mu,
            "μ = {mu}: T = {} vs {period}",
            pt.period
        );
        // the non-trivial multiplier: exp(−μT) up to O(μ²) in the exponent; a stable cycle
        let other = pt.multipliers[1 - pt.trivial];
        assert!(other.im.abs() < 1e-10 && other.re > 0.0, "{other}");
        let exponent = other.re.ln();
        assert!(
            (exponent + mu * pt.period).abs() < 2.0 * mu * mu * pt.period,
            "μ = {mu}: ln m = {exponent} vs {}",
            -mu * pt.period
        );
        assert!(pt.stable && pt.unstable == 0);
    }
}
