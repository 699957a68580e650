//! The bordered collocation system of a delayed cycle by a forward sweep (block elimination),
//! factored once and solved for any number of right-hand sides.
//!
//! With `θ = max τ/T < 1`, the unknowns at the points 1 … p_b − 1 before the first interval read
//! by a wrapped delayed time (`p_b = m j_b`, `t_{j_b} ≤ 1 + z_first − θ`) and their collocation
//! rows form a block lower triangular matrix K (each delayed time lies before its collocation
//! point), solved interval by interval as an initial-value problem; the remaining unknowns
//! (point 0, the points from p_b on, T, α) and rows (the late collocation rows, periodicity,
//! phase, border) form a dense Schur complement `S = D − C K⁻¹ B` (Golub & Van Loan, *Matrix
//! Computations*, 4th ed., §3.2.11 block elimination). The factorisation keeps the interval
//! blocks' LU factors, the columns of `K⁻¹ B` that are not zero (the border columns the rows of K
//! read: point 0, T, α and the delayed components of the last delay interval, [`BorderColumns`])
//! and the LU factors of S; a solve is then one sweep per right-hand side, so a Newton corrector
//! may keep the factorisation of an earlier iterate (the chord method).

use super::{BlockLu, DelayCycleProblem, DelayedSystem};
use crate::core::linalg::Lu;
use faer::sparse::Triplet;

/// One coefficient (row, column, value) of the Jacobian.
type Coefficient = (usize, usize, f64);

/// The border columns of the forward sweep that its rows read: point 0, T, α and the delayed
/// components of the last delay interval that a wrapped delayed time reads (for the pipe only
/// f). The other border columns of `K⁻¹B` are zero and are not carried; the arithmetic of the
/// carried ones (in increasing order) is that of carrying all of them.
struct BorderColumns {
    /// The border positions read, in increasing order.
    columns: Vec<usize>,
    /// The place in `columns` of each border position (`usize::MAX` for one not read).
    slot: Vec<usize>,
}

impl BorderColumns {
    /// The border positions (`bpos` of a column) with a nonzero entry in the sweep rows
    /// `by_block`, of `nb` border positions.
    fn read_by(
        by_block: &[Vec<Coefficient>],
        nb: usize,
        bpos: impl Fn(usize) -> Option<usize>,
    ) -> Self {
        let mut is_read = vec![false; nb];
        for &(_, col, v) in by_block.iter().flatten() {
            if v != 0.0 {
                if let Some(bp) = bpos(col) {
                    is_read[bp] = true;
                }
            }
        }
        let columns: Vec<usize> = (0..nb).filter(|&bp| is_read[bp]).collect();
        let mut slot = vec![usize::MAX; nb];
        for (i, &bp) in columns.iter().enumerate() {
            slot[bp] = i;
        }
        BorderColumns { columns, slot }
    }
}

/// The factored forward sweep of one bordered collocation Jacobian (see the module
/// documentation).
pub(crate) struct SweepFactors {
    /// State dimension d.
    d: usize,
    /// The first point of the border block, p_b.
    pb: usize,
    /// Unknowns of K, `(p_b − 1) d`.
    nk: usize,
    /// All unknowns.
    nu: usize,
    /// Unknowns of a full interval block, m d.
    bs: usize,
    /// The coefficients of the rows of K, by interval block (their order kept).
    by_block: Vec<Vec<Coefficient>>,
    /// The LU factors of the interval blocks of K.
    blocks: Vec<BlockLu>,
    /// The coefficients of the border rows (row counted from `nk`).
    lower: Vec<Coefficient>,
    /// The border columns carried in `kb`.
    read: BorderColumns,
    /// `K⁻¹ B` in the columns `read` (row-major, `nk × read.columns.len()`).
    kb: Vec<f64>,
    /// The LU factors of the Schur complement S.
    schur: Lu<f64>,
}

impl SweepFactors {
    /// The border position of unknown `col` (point 0, then points ≥ p_b, T, α).
    fn bpos(&self, col: usize) -> Option<usize> {
        border_position(col, self.d, self.pb)
    }

    /// Solves the bordered system for every right-hand side (each of `nu` entries); `None` if
    /// a solution is not finite.
    pub(crate) fn solve(&self, rhs: &[&[f64]]) -> Option<Vec<Vec<f64>>> {
        let (d, nk, nr, bs) = (self.d, self.nk, rhs.len(), self.bs);
        let mut y = vec![0.0; nk * nr];
        for r in 0..nk {
            for (c, b) in rhs.iter().enumerate() {
                y[r * nr + c] = b[r];
            }
        }
        for (b, list) in self.by_block.iter().enumerate() {
            let lo = b * bs;
            for &(r, col, v) in list {
                if self.bpos(col).is_none() {
                    let kc = col - d;
                    if kc < lo {
                        let (head, tail) = y.split_at_mut(r * nr);
                        let src = &head[kc * nr..(kc + 1) * nr];
                        for (o, x) in tail[..nr].iter_mut().zip(src) {
                            *o -= v * x;
                        }
                    }
                }
            }
            let size = self.blocks[b].n;
            self.blocks[b].solve_many(&mut y[lo * nr..(lo + size) * nr], nr);
        }
        let mut sv: Vec<Vec<f64>> = rhs.iter().map(|b| b[nk..].to_vec()).collect();
        for &(r, col, v) in &self.lower {
            if self.bpos(col).is_none() {
                let kc = col - d;
                for (c, s) in sv.iter_mut().enumerate() {
                    s[r] -= v * y[kc * nr + c];
                }
            }
        }
        let na = self.read.columns.len();
        let mut sols = Vec::with_capacity(nr);
        for (c, s) in sv.iter().enumerate() {
            let xb = self.schur.solve(s);
            let mut sol = vec![0.0; self.nu];
            sol[..d].copy_from_slice(&xb[..d]);
            sol[self.pb * d..].copy_from_slice(&xb[d..]);
            for r in 0..nk {
                let kr = &self.kb[r * na..(r + 1) * na];
                sol[d + r] = y[r * nr + c]
                    - kr.iter()
                        .zip(&self.read.columns)
                        .map(|(a, &bp)| a * xb[bp])
                        .sum::<f64>();
            }
            sols.push(sol);
        }
        sols.iter()
            .all(|sol| sol.iter().all(|v| v.is_finite()))
            .then_some(sols)
    }
}

impl SweepFactors {
    /// The forward sweep `K⁻¹ (b_K − B x_b)` for one right-hand side `b_k` (the `nk` rows of K),
    /// with the border unknowns `x_b` (none: zero), interval block by interval block.
    fn sweep(&self, b_k: &[f64], border: Option<&[f64]>) -> Vec<f64> {
        let (d, bs) = (self.d, self.bs);
        let mut y = b_k.to_vec();
        for (b, list) in self.by_block.iter().enumerate() {
            let lo = b * bs;
            for &(r, col, v) in list {
                match (self.bpos(col), border) {
                    (Some(bp), Some(xb)) => y[r] -= v * xb[bp],
                    (Some(_), None) => {}
                    (None, _) => {
                        let kc = col - d;
                        if kc < lo {
                            y[r] -= v * y[kc];
                        }
                    }
                }
            }
            let size = self.blocks[b].n;
            self.blocks[b].solve_many(&mut y[lo..lo + size], 1);
        }
        y
    }

    /// Solves the bordered system for one right-hand side by two forward sweeps instead of the
    /// kept `K⁻¹ B` (the chord iterations of a kept factorisation: `nk · |read|` products fewer a
    /// solve, two sweeps of the blocks' couplings more): `y = K⁻¹ b_K`, the Schur complement's
    /// `S x_b = b_b − C y`, then `x_K = K⁻¹ (b_K − B x_b)`. The same solution as
    /// [`SweepFactors::solve`] up to rounding; `None` if it is not finite.
    pub(crate) fn solve_by_sweeps(&self, rhs: &[f64]) -> Option<Vec<f64>> {
        let (d, nk) = (self.d, self.nk);
        let y = self.sweep(&rhs[..nk], None);
        let mut sv = rhs[nk..].to_vec();
        for &(r, col, v) in &self.lower {
            if self.bpos(col).is_none() {
                sv[r] -= v * y[col - d];
            }
        }
        let xb = self.schur.solve(&sv);
        let xk = self.sweep(&rhs[..nk], Some(&xb));
        let mut sol = vec![0.0; self.nu];
        sol[..d].copy_from_slice(&xb[..d]);
        sol[self.pb * d..].copy_from_slice(&xb[d..]);
        sol[d..d + nk].copy_from_slice(&xk);
        sol.iter().all(|v| v.is_finite()).then_some(sol)
    }
}

/// The border position of unknown `col` (point 0, then the points from `pb` on, T, α; `None`
/// for an unknown of K).
fn border_position(col: usize, d: usize, pb: usize) -> Option<usize> {
    if col < d {
        Some(col)
    } else if col >= pb * d {
        Some(d + col - pb * d)
    } else {
        None
    }
}

impl<S: DelayedSystem + ?Sized> DelayCycleProblem<'_, S> {
    /// The first point p_b of the border block at u (see the module documentation); `None` when
    /// there is no split (τ ≥ T/2 or the block K has fewer than two intervals).
    fn sweep_split(&self, u: &[f64]) -> Option<usize> {
        let m = self.mesh.ncol;
        let nx = self.period_component();
        let p = self.params_at(u);
        let mut tau = vec![0.0; self.sys.n_delays()];
        self.sys.delays(&p, &mut tau);
        let theta = tau.iter().fold(0.0_f64, |a, b| a.max(*b)) / u[nx];
        let first = self.mesh.h(0) * self.cnodes[0].min(1.0 / m as f64);
        let s = 1.0 + first - theta;
        if s.is_nan() || s <= 0.5 {
            return None;
        }
        let jb = self.locate(s.min(1.0)).0;
        (jb >= 2).then_some(jb * m)
    }

    /// Factors the bordered Jacobian given by its coefficients `trip` at u by the forward sweep;
    /// `None` when there is no split, a row of K reads a later unknown, or a block or the Schur
    /// complement is singular.
    pub(crate) fn sweep_factor(
        &self,
        u: &[f64],
        trip: &[Triplet<usize, usize, f64>],
    ) -> Option<SweepFactors> {
        let (m, d) = (self.mesh.ncol, self.d);
        let nu = self.period_component() + 2;
        let pb = self.sweep_split(u)?;
        let nk = (pb - 1) * d;
        let nb = nu - nk;
        let bpos = |col: usize| border_position(col, d, pb);
        let bs = m * d;
        let mut by_block: Vec<Vec<Coefficient>> = vec![Vec::new(); nk.div_ceil(bs)];
        let mut lower: Vec<Coefficient> = Vec::new();
        for t in trip {
            if t.row < nk {
                by_block[t.row / bs].push((t.row, t.col, t.val));
            } else {
                lower.push((t.row - nk, t.col, t.val));
            }
        }
        let read = BorderColumns::read_by(&by_block, nb, bpos);
        let w = read.columns.len();
        // K⁻¹ B in the columns read, interval by interval
        let mut y = vec![0.0; nk * w];
        let mut blocks = Vec::with_capacity(by_block.len());
        for (b, list) in by_block.iter().enumerate() {
            let lo = b * bs;
            let size = bs.min(nk - lo);
            let mut a = vec![0.0; size * size];
            for &(r, col, v) in list {
                match bpos(col) {
                    Some(_) if v == 0.0 => {}
                    Some(bp) => y[r * w + read.slot[bp]] += v,
                    None => {
                        let kc = col - d;
                        if kc >= lo {
                            if kc >= lo + size {
                                return None;
                            }
                            a[(r - lo) * size + kc - lo] += v;
                        } else {
                            let (head, tail) = y.split_at_mut(r * w);
                            let src = &head[kc * w..(kc + 1) * w];
                            for (o, x) in tail[..w].iter_mut().zip(src) {
                                *o -= v * x;
                            }
                        }
                    }
                }
            }
            let lu = BlockLu::new(a, size)?;
            lu.solve_many(&mut y[lo * w..(lo + size) * w], w);
            blocks.push(lu);
        }
        // the Schur complement S = D − C K⁻¹ B
        let mut sm = vec![0.0; nb * nb];
        for &(r, col, v) in &lower {
            match bpos(col) {
                Some(bp) => sm[r * nb + bp] += v,
                None => {
                    let kc = col - d;
                    let yr = &y[kc * w..(kc + 1) * w];
                    let row = &mut sm[r * nb..(r + 1) * nb];
                    for (&bp, x) in read.columns.iter().zip(yr) {
                        row[bp] -= v * x;
                    }
                }
            }
        }
        let schur = Lu::new(&sm, nb, "collocation sweep Schur complement").ok()?;
        Some(SweepFactors {
            d,
            pb,
            nk,
            nu,
            bs,
            by_block,
            blocks,
            lower,
            read,
            kb: y,
            schur,
        })
    }
}
