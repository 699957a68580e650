//! The classical Runge–Kutta method of order 4 with a fixed step (Hairer–Nørsett–Wanner I,
//! Sec. II.1, Table 1.2, left), optionally with the variational equation:
//!
//! ```text
//! k1 = f(z),  k2 = f(z + h/2 k1),  k3 = f(z + h/2 k2),  k4 = f(z + h k3),
//! z ← z + h/6 (k1 + 2 k2 + 2 k3 + k4),
//! ```
//!
//! applied to `z = x` or to the augmented state `z = (x, Φ)` with `Φ' = f_x(x) Φ`, `Φ(0) = I`
//! (HNW I, Sec. I.14). The same stages carry both, so `Φ` is the exact derivative of the
//! discrete flow map (internal differentiation), as multiple shooting needs.

/// An autonomous smooth vector field as [`FixedRk4`] sees it.
pub trait Rk4Field {
    /// Dimension n.
    fn dim(&self) -> usize;
    /// `dx = f(x)`.
    fn rhs(&self, x: &[f64], dx: &mut [f64]);
    /// The Jacobian `f_x(x)`, row-major n × n (needed with the variational equation only).
    fn jacobian(&self, x: &[f64], jac: &mut [f64]);
}

/// Classical RK4 over a given time in a given number of equal steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FixedRk4 {
    /// Number of steps.
    pub steps: usize,
    /// Whether to integrate the variational equation `Φ' = f_x Φ` along.
    pub variational: bool,
}

/// The end of a [`FixedRk4`] flow.
#[derive(Debug, Clone, PartialEq)]
pub struct Rk4End {
    /// The state `x(t)`.
    pub x: Vec<f64>,
    /// The fundamental matrix `Φ(t) = ∂x(t)/∂x(0)`, row-major n × n (empty without the
    /// variational equation).
    pub phi: Vec<f64>,
}

impl FixedRk4 {
    /// Integrates `field` from `x0` over time `t` (negative `t` integrates backwards).
    /// `observe(k, x)` sees the state at every grid point `k = 0, …, steps` (before step k+1).
    pub fn flow<F, O>(&self, field: &F, x0: &[f64], t: f64, observe: O) -> Rk4End
    where
        F: Rk4Field + ?Sized,
        O: FnMut(usize, &[f64]),
    {
        // one copy of the loop per case, so the plain pass carries no variational branch
        if self.variational {
            Self::run::<true, F, O>(self.steps, field, x0, t, observe)
        } else {
            Self::run::<false, F, O>(self.steps, field, x0, t, observe)
        }
    }

    #[inline(always)]
    fn run<const VARIATIONAL: bool, F, O>(
        steps: usize,
        field: &F,
        x0: &[f64],
        t: f64,
        mut observe: O,
    ) -> Rk4End
    where
        F: Rk4Field + ?Sized,
        O: FnMut(usize, &[f64]),
    {
        let n = field.dim();
        let variational = VARIATIONAL;
        let w = if variational { n + n * n } else { n };
        let mut z = vec![0.0; w];
        z[..n].copy_from_slice(&x0[..n]);
        if variational {
            for k in 0..n {
                z[n + k * n + k] = 1.0;
            }
        }
        let h = t / steps as f64;
        let mut jac = vec![0.0; if variational { n * n } else { 0 }];
        let mut rhs = |z: &[f64], dz: &mut [f64]| {
            field.rhs(&z[..n], &mut dz[..n]);
            if variational {
                field.jacobian(&z[..n], &mut jac);
                for r in 0..n {
                    for c in 0..n {
                        let mut s = 0.0;
                        for k in 0..n {
                            s += jac[r * n + k] * z[n + k * n + c];
                        }
                        dz[n + r * n + c] = s;
                    }
                }
            }
        };
        let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
            vec![0.0; w],
            vec![0.0; w],
            vec![0.0; w],
            vec![0.0; w],
            vec![0.0; w],
        );
        for step in 0..steps {
            observe(step, &z[..n]);
            rhs(&z, &mut k1);
            for j in 0..w {
                tmp[j] = z[j] + 0.5 * h * k1[j];
            }
            rhs(&tmp, &mut k2);
            for j in 0..w {
                tmp[j] = z[j] + 0.5 * h * k2[j];
            }
            rhs(&tmp, &mut k3);
            for j in 0..w {
                tmp[j] = z[j] + h * k3[j];
            }
            rhs(&tmp, &mut k4);
            for j in 0..w {
                z[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        observe(steps, &z[..n]);
        Rk4End {
            x: z[..n].to_vec(),
            phi: if variational {
                z[n..].to_vec()
            } else {
                Vec::new()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = A x with A = [[0, 1], [−1, 0]]: Φ(t) is the rotation, and RK4's Φ equals the
    /// discrete flow's derivative, i.e. the flow map applied to the unit vectors.
    struct Rotation;

    impl Rk4Field for Rotation {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&self, x: &[f64], dx: &mut [f64]) {
            dx[0] = x[1];
            dx[1] = -x[0];
        }
        fn jacobian(&self, _x: &[f64], jac: &mut [f64]) {
            jac.copy_from_slice(&[0.0, 1.0, -1.0, 0.0]);
        }
    }

    #[test]
    fn fundamental_matrix_of_a_linear_field_is_the_flow_of_the_unit_vectors() {
        let rk = FixedRk4 {
            steps: 100,
            variational: true,
        };
        let mut seen = 0;
        let end = rk.flow(&Rotation, &[1.0, 0.0], 1.0, |_, _| seen += 1);
        assert_eq!(seen, 101);
        assert!((end.x[0] - 1.0_f64.cos()).abs() < 1e-9);
        assert!((end.x[1] + 1.0_f64.sin()).abs() < 1e-9);
        let plain = FixedRk4 {
            steps: 100,
            variational: false,
        };
        for c in 0..2 {
            let mut e = [0.0; 2];
            e[c] = 1.0;
            let col = plain.flow(&Rotation, &e, 1.0, |_, _| {});
            assert!(col.phi.is_empty());
            for r in 0..2 {
                assert!((end.phi[r * 2 + c] - col.x[r]).abs() < 1e-15);
            }
        }
    }
}
