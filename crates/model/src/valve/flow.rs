//! The orifice law: Bernoulli flow through the valve, Eq 6, and the choice for a negative
//! pressure drop.
//!
//! Under the square root of Eqs 6, 13, 27, 37 and 43 stands the pressure drop across the valve.
//! It can become negative (in the pipe models the pipe-inlet pressure can exceed the vessel
//! pressure). prv uses the **signed root** `s(u) = sign(u)·√|u|`: Bernoulli's law applied in the
//! direction of the pressure drop, i.e. backflow through the open orifice. It is the physical
//! law of an orifice, it is continuous and monotone, and it makes the renewal equation (37) have a
//! real solution for every state, given in closed form by [`pipe_valve_flow`]. The derivatives
//! below are those of `s`; they are infinite at `u = 0`, which the equilibria (u = y3* > 0) never
//! reach.

/// The signed root `s(u) = sign(u)·√|u|`.
#[inline]
pub fn signed_sqrt(u: f64) -> f64 {
    if u >= 0.0 {
        u.sqrt()
    } else {
        -(-u).sqrt()
    }
}

/// `s'(u) = 1 / (2√|u|)`.
#[inline]
pub fn signed_sqrt_d1(u: f64) -> f64 {
    0.5 / u.abs().sqrt()
}

/// `s''(u) = −sign(u) / (4 |u|^{3/2})`.
#[inline]
pub fn signed_sqrt_d2(u: f64) -> f64 {
    let a = u.abs();
    -u.signum() * 0.25 / (a * a.sqrt())
}

/// `s'''(u) = 3 / (8 |u|^{5/2})`.
#[inline]
pub fn signed_sqrt_d3(u: f64) -> f64 {
    let a = u.abs();
    0.375 / (a * a * a.sqrt())
}

/// The valve flow term `G = f(T) + f(T − τ)` of the pipe models, the solution of Eq 37 written
/// as `G = a·s(w − G)` with `a = φ·y1` and `w = y3 + 2 f(T − τ)`.
///
/// With `r = √|w − G|` the equation becomes a quadratic in r: for `w ≥ 0`, `r² + a r − w = 0`
/// and `G = a r`; for `w < 0`, `r² + a r + w = 0` and `G = −a r`. The root taken is the one that
/// is continuous through `a = 0` (where `G = 0`), written without cancellation. For `a ≥ 0`
/// (the valve open or on its seat) the solution is unique, because `G − a·s(w − G)` is strictly
/// increasing in G. So Eq 37 always has a real solution: `f(T) = G − f(T − τ)`.
#[inline]
pub fn pipe_valve_flow(a: f64, w: f64) -> f64 {
    if w >= 0.0 {
        let root = (a * a + 4.0 * w).sqrt();
        let r = if a >= 0.0 {
            if a + root == 0.0 {
                0.0
            } else {
                2.0 * w / (a + root)
            }
        } else {
            0.5 * (root - a)
        };
        a * r
    } else {
        let root = (a * a - 4.0 * w).sqrt();
        let r = if a >= 0.0 {
            -2.0 * w / (a + root)
        } else {
            0.5 * (root - a)
        };
        -a * r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_root_is_odd_and_its_derivatives_match_differences() {
        for u in [-3.0, -0.2, 0.5, 7.0] {
            assert_eq!(signed_sqrt(-u), -signed_sqrt(u));
            let h = 1e-6;
            let d1 = (signed_sqrt(u + h) - signed_sqrt(u - h)) / (2.0 * h);
            let d2 = (signed_sqrt_d1(u + h) - signed_sqrt_d1(u - h)) / (2.0 * h);
            let d3 = (signed_sqrt_d2(u + h) - signed_sqrt_d2(u - h)) / (2.0 * h);
            assert!((d1 - signed_sqrt_d1(u)).abs() < 1e-7 * signed_sqrt_d1(u).abs().max(1.0));
            assert!((d2 - signed_sqrt_d2(u)).abs() < 1e-6 * signed_sqrt_d2(u).abs().max(1.0));
            assert!((d3 - signed_sqrt_d3(u)).abs() < 1e-5 * signed_sqrt_d3(u).abs().max(1.0));
        }
    }

    /// Root of the increasing `h(g) = g − a s(w − g)` (a ≥ 0) by bisection, an independent method.
    fn bisect(a: f64, w: f64) -> f64 {
        let (mut lo, mut hi) = (-(w.abs() + a * a + 1.0), w.abs() + a * a + 1.0);
        for _ in 0..2000 {
            let mid = 0.5 * (lo + hi);
            if mid == lo || mid == hi {
                break;
            }
            if mid - a * signed_sqrt(w - mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn pipe_flow_solves_the_renewal_equation_for_every_sign() {
        for a in [-5.0, -0.3, 0.0, 1e-9, 0.7, 40.0, 1e6] {
            for w in [-50.0, -1.0, -1e-12, 0.0, 1e-12, 2.0, 1e4] {
                let g = pipe_valve_flow(a, w);
                assert!(g.is_finite());
                if a >= 0.0 {
                    let reference = bisect(a, w);
                    assert!(
                        (g - reference).abs() <= 1e-13 * (1.0 + reference.abs()),
                        "a={a} w={w} g={g} ref={reference}"
                    );
                } else {
                    // the quadratic for r = √|w − g| holds (backward-stable check)
                    let r = (w - g).abs().sqrt();
                    let quad = if w >= 0.0 {
                        r * r + a * r - w
                    } else {
                        r * r + a * r + w
                    };
                    assert!(
                        quad.abs() <= 1e-13 * (1.0 + w.abs() + (a * r).abs()),
                        "a={a} w={w} g={g} q={quad}"
                    );
                }
            }
        }
    }
}
