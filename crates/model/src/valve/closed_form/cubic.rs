//! Roots of the monic real cubic `λ³ + a₂λ² + a₁λ + a₀`.
//!
//! The real root is bracketed within Cauchy's bound `1 + max|a_i|` and found by safeguarded
//! Newton iteration; the quadratic factor is deflated and solved without cancellation, and every
//! root is polished by Newton steps on the original cubic.

use num_complex::Complex64;

fn eval(a: [f64; 3], x: f64) -> (f64, f64) {
    let [a2, a1, a0] = a;
    let p = ((x + a2) * x + a1) * x + a0;
    let dp = (3.0 * x + 2.0 * a2) * x + a1;
    (p, dp)
}

fn polish(a: [f64; 3], mut z: Complex64) -> Complex64 {
    let [a2, a1, a0] = a;
    for _ in 0..3 {
        let p = ((z + a2) * z + a1) * z + a0;
        let dp = (3.0 * z + 2.0 * a2) * z + a1;
        if dp.norm() == 0.0 {
            break;
        }
        let step = p / dp;
        if !step.re.is_finite() || !step.im.is_finite() {
            break;
        }
        z -= step;
        if step.norm() <= 4.0 * f64::EPSILON * z.norm() {
            break;
        }
    }
    z
}

/// A real root of the cubic `λ³ + a₂λ² + a₁λ + a₀` (coefficients `[a₂, a₁, a₀]`).
pub fn real_root(a: [f64; 3]) -> f64 {
    let bound = 1.0 + a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let (mut lo, mut hi) = (-bound, bound);
    let mut x = 0.0;
    for _ in 0..300 {
        let (p, dp) = eval(a, x);
        if p == 0.0 {
            return x;
        }
        if p < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - p / dp;
        let next = if dp != 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 2.0 * f64::EPSILON * next.abs().max(f64::MIN_POSITIVE) {
            return next;
        }
        x = next;
    }
    x
}

/// All three roots of `λ³ + a₂λ² + a₁λ + a₀`: the real root found by [`real_root`] first, then
/// the two roots of the deflated quadratic (a complex pair, or two real roots by decreasing
/// real part).
pub fn roots(a: [f64; 3]) -> [Complex64; 3] {
    let r = real_root(a);
    let [a2, a1, a0] = a;
    // Deflation: λ³ + a₂λ² + a₁λ + a₀ = (λ − r)(λ² + c₁λ + c₀).
    let c1 = a2 + r;
    let c0 = if r.abs() > 1.0 { -a0 / r } else { a1 + r * c1 };
    let disc = c1 * c1 - 4.0 * c0;
    let (z1, z2) = if disc >= 0.0 {
        // q = −(c₁ + sign(c₁)·√disc)/2; the roots are q and c₀/q (no cancellation).
        let s = disc.sqrt();
        let qv = -0.5 * (c1 + if c1 >= 0.0 { s } else { -s });
        let (u, v) = if qv != 0.0 { (qv, c0 / qv) } else { (0.0, 0.0) };
        (Complex64::new(u, 0.0), Complex64::new(v, 0.0))
    } else {
        let im = 0.5 * (-disc).sqrt();
        (
            Complex64::new(-0.5 * c1, im),
            Complex64::new(-0.5 * c1, -im),
        )
    };
    let mut out = [Complex64::new(r, 0.0), polish(a, z1), polish(a, z2)];
    if disc < 0.0 {
        // Keep the pair exactly conjugate after polishing.
        out[2] = out[1].conj();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_known_roots() {
        // (λ + 2)(λ² + 2λ + 5): roots −2, −1 ± 2i
        let r = roots([4.0, 9.0, 10.0]);
        assert!((r[0].re + 2.0).abs() < 1e-14);
        assert!(
            (r[1] - Complex64::new(-1.0, 2.0)).norm() < 1e-14
                || (r[1] - Complex64::new(-1.0, -2.0)).norm() < 1e-14
        );
        // (λ − 1)(λ − 2)(λ − 3) = λ³ − 6λ² + 11λ − 6
        let mut r = roots([-6.0, 11.0, -6.0]).map(|z| z.re);
        r.sort_by(f64::total_cmp);
        for (x, e) in r.iter().zip([1.0, 2.0, 3.0]) {
            assert!((x - e).abs() < 1e-12, "{r:?}");
        }
        // widely separated scales: (λ + 1e6)(λ² + 1e-6)
        let r = roots([1e6, 1e-6, 1.0]);
        assert!((r[0].re + 1e6).abs() < 1e-6);
        assert!((r[1].im.abs() - 1e-3).abs() < 1e-15, "{r:?}");
    }
}
