//! Characteristic roots of textbook delay equations against closed forms: the Lambert-W roots of
//! `x' = −a x(t − τ)` and the root chain of a renewal equation coupled to an ODE.

use num_complex::Complex64 as C;
use prv_continuation::delay::roots::{characteristic_roots, LinearDelaySystem, RootOptions};
use prv_model::{DelayAlgebraicSystem, Delays, Parameterised};
use prv_zoo::{lambert_w, LinearDelay};
use std::f64::consts::PI;

#[test]
fn lambert_w_satisfies_its_equation() {
    for (z, k) in [
        (C::new(-1.0, 0.0), 0),
        (C::new(-2.5, 0.0), 3),
        (C::new(0.3, 0.1), -2),
    ] {
        let w = lambert_w(z, k);
        assert!((w * w.exp() - z).norm() < 1e-14 * z.norm());
    }
}

#[test]
fn roots_of_the_scalar_delay_equation_are_lambert_w_values() {
    // λ = −a e^{−λτ}  ⇔  λτ e^{λτ} = −aτ  ⇔  λ = W_k(−aτ)/τ
    for (a, tau) in [(1.0, 1.0), (2.0, 0.5), (0.2, 1.0), (3.0, 1.5)] {
        let lin = LinearDelaySystem::from_dde(&LinearDelay, &[0.0], &[a, tau]).unwrap();
        let opts = RootOptions {
            nodes: 60,
            ..RootOptions::default()
        };
        let spec = characteristic_roots(&lin, &opts).unwrap();
        let exact: Vec<C> = (-30..=30)
            .map(|k| lambert_w(C::new(-a * tau, 0.0), k) / tau)
            .collect();
        // every computed root is a Lambert-W root to 1e-10
        let mut worst = 0.0_f64;
        for r in &spec.roots {
            let best = exact
                .iter()
                .map(|e| (e - r.lambda).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                best < 1e-10 * r.lambda.norm().max(1.0),
                "a={a} tau={tau} root {} off by {best}",
                r.lambda
            );
            worst = worst.max(best / r.lambda.norm().max(1.0));
        }
        eprintln!(
            "a={a} tau={tau}: {} roots, worst relative error {worst:.2e}",
            spec.roots.len()
        );
        // every Lambert-W root well inside the trusted region is found
        let mut found = 0;
        for e in &exact {
            if e.norm() < 0.5 * spec.trust_radius {
                let ok = spec
                    .roots
                    .iter()
                    .any(|r| (r.lambda - e).norm() < 1e-10 * e.norm().max(1.0));
                assert!(ok, "a={a} tau={tau}: root {e} missed");
                found += 1;
            }
        }
        assert!(found >= 8, "a={a} tau={tau}: only {found} roots checked");
        // stability: aτ < π/2 ⇔ all roots in the left half-plane
        let expected = if a * tau < PI / 2.0 { 0 } else { 2 };
        assert_eq!(spec.unstable_count, Some(expected), "a={a} tau={tau}");
        assert!(spec.neutral.is_none());
    }
}

/// x' = −b x + z(t) + z(t − τ),  0 = z(t) − c z(t − τ): det Δ = (λ + b)(1 − c e^{−λτ}).
struct Renewal {
    b: f64,
    c: f64,
    tau: f64,
}
impl Parameterised for Renewal {
    fn parameter_names(&self) -> &[&'static str] {
        &[]
    }
}
impl Delays for Renewal {
    fn n_delays(&self) -> usize {
        1
    }
    fn delays(&self, _p: &[f64], out: &mut [f64]) {
        out[0] = self.tau;
    }
}
impl DelayAlgebraicSystem for Renewal {
    fn dim_differential(&self) -> usize {
        1
    }
    fn dim_algebraic(&self) -> usize {
        1
    }
    fn differential(&self, w: &[f64], wd: &[f64], _p: &[f64], dx: &mut [f64]) {
        dx[0] = -self.b * w[0] + w[1] + wd[1];
    }
    fn algebraic(&self, w: &[f64], wd: &[f64], _p: &[f64], res: &mut [f64]) {
        res[0] = w[1] - self.c * wd[1];
    }
}

#[test]
fn renewal_chain_matches_its_closed_form() {
    for (b, c, tau) in [(0.7, -0.5, 1.0), (2.0, 0.3, 0.4), (0.5, -0.9, 2.0)] {
        let sys = Renewal { b, c, tau };
        let lin = LinearDelaySystem::from_ddae(&sys, &[0.0, 0.0], &[]).unwrap();
        let spec = characteristic_roots(&lin, &RootOptions::default()).unwrap();
        let chain = spec.neutral.as_ref().expect("delayed renewal part");
        let re = (c.abs()).ln() / tau;
        assert!(
            (chain.abscissa - re).abs() < 1e-14,
            "{} vs {re}",
            chain.abscissa
        );
        let argc = if c < 0.0 { PI } else { 0.0 };
        // closed form: λ = −b and λ_k = (ln|c| + i(2πk + arg c))/τ
        let mut exact = vec![C::new(-b, 0.0)];
        for k in -40..=40 {
            exact.push(C::new(re, (2.0 * PI * k as f64 + argc) / tau));
        }
        for r in &spec.roots {
            let best = exact
                .iter()
                .map(|e| (e - r.lambda).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                best < 1e-10 * r.lambda.norm().max(1.0),
                "root {} off by {best}",
                r.lambda
            );
        }
        let mut checked = 0;
        for e in &exact {
            if e.norm() < 0.5 * spec.trust_radius {
                let ok = spec
                    .roots
                    .iter()
                    .any(|r| (r.lambda - e).norm() < 1e-10 * e.norm().max(1.0));
                assert!(ok, "b={b} c={c}: root {e} missed");
                checked += 1;
            }
        }
        assert!(checked >= 5);
        // the chain's own parametrisation agrees too
        let r1 = chain.root(0, 1).unwrap();
        assert!(exact.iter().any(|e| (e - r1).norm() < 1e-12 * r1.norm()));
        assert_eq!(spec.unstable_count, Some(0));
    }
    // |c| > 1: the chain lies in the right half-plane, infinitely many unstable roots
    let sys = Renewal {
        b: 1.0,
        c: 1.5,
        tau: 1.0,
    };
    let lin = LinearDelaySystem::from_ddae(&sys, &[0.0, 0.0], &[]).unwrap();
    let spec = characteristic_roots(&lin, &RootOptions::default()).unwrap();
    assert_eq!(spec.unstable_count, None);
    assert!((spec.neutral.unwrap().abscissa - 1.5_f64.ln()).abs() < 1e-14);
}
