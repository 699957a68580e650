//! A tiny dense solver for the small systems inside models (algebraic parts of a few unknowns).
//! The engines use faer; this keeps `prv-model` free of solver dependencies.

/// Solves `A x = b` in place by Gaussian elimination with partial pivoting (A is n × n,
/// row-major, overwritten; b becomes x). Returns `None` when a pivot vanishes.
pub fn solve_dense(a: &mut [f64], b: &mut [f64], n: usize) -> Option<()> {
    let scale = a.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for col in 0..n {
        let piv =
            (col..n).max_by(|&i, &j| a[i * n + col].abs().total_cmp(&a[j * n + col].abs()))?;
        if a[piv * n + col].abs() <= f64::EPSILON * scale * n as f64
            || !a[piv * n + col].is_finite()
        {
            return None;
        }
        if piv != col {
            for j in 0..n {
                a.swap(piv * n + j, col * n + j);
            }
            b.swap(piv, col);
        }
        for i in col + 1..n {
            let factor = a[i * n + col] / a[col * n + col];
            for j in col..n {
                a[i * n + j] -= factor * a[col * n + j];
            }
            b[i] -= factor * b[col];
        }
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i * n + j] * b[j]).sum();
        b[i] = (b[i] - s) / a[i * n + i];
    }
    Some(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn solves_and_detects_singular() {
        let mut a = [2.0, 1.0, 1.0, 3.0];
        let mut b = [3.0, 5.0];
        super::solve_dense(&mut a, &mut b, 2).unwrap();
        assert!((b[0] - 0.8).abs() < 1e-15 && (b[1] - 1.4).abs() < 1e-15);
        let mut s = [1.0, 2.0, 2.0, 4.0];
        let mut c = [1.0, 1.0];
        assert!(super::solve_dense(&mut s, &mut c, 2).is_none());
    }
}
