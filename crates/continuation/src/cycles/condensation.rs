//! Block condensation of the bordered collocation Newton matrix (Doedel's "condensation of
//! parameters").
//!
//! The bordered Newton matrix `[G_u; dense rows]` has, for each interval, an `mn × ((m+1)n + 2)`
//! block coupling `x_{j,0}`, the `(m−1)n` interior unknowns, `x_{j+1,0}`, T and α. Gaussian
//! elimination with partial pivoting inside each block eliminates the interior unknowns and
//! leaves n condensed rows `Â_j x_j + B̂_j x_{j+1} + Ĉ_j (T, α) = r̂_j`. These are then eliminated
//! one mesh point after another (pivoting over the stacked 2n rows, as AUTO's `reduce`), leaving
//! `P x_0 + Q x_N + R (T, α) = s`, which with periodicity and the two dense rows (phase condition,
//! arclength) is a `(2n + 2)`-square system solved by a checked faer LU. The dense rows are
//! reduced along with every pivot. Cost and memory are linear in NTST.

use crate::core::error::ContinuationError;

/// Smallest admissible pivot (relative to the largest entry of its block) in the condensation.
const BLOCK_PIVOT_MIN: f64 = 1e-14;

/// One eliminated block of the condensation: a dense `rows × (cols + 1)` array (last column is the
/// right-hand side) whose first `k` columns have been eliminated; `glob` maps columns to unknowns.
#[derive(Debug, Clone)]
pub(crate) struct Block {
    /// Number of rows.
    pub(crate) rows: usize,
    /// Number of leading columns to eliminate.
    pub(crate) k: usize,
    /// The unknown of each column.
    pub(crate) glob: Vec<usize>,
    /// The row-major entries, `rows × (glob.len() + 1)`.
    pub(crate) a: Vec<f64>,
}

impl Block {
    fn width(&self) -> usize {
        self.glob.len() + 1
    }

    /// Gaussian elimination with partial pivoting of the first k columns; every pivot is also
    /// applied to the dense rows (full-length rows indexed by unknown) and their right-hand sides.
    pub(crate) fn eliminate(
        &mut self,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
        what: &'static str,
    ) -> Result<(), ContinuationError> {
        let w = self.width();
        let nc = self.glob.len();
        // largest pivot so far: a pivot below BLOCK_PIVOT_MIN times it is singular (the pivot
        // ratio test of `linalg::Lu`)
        let mut scale = 0.0_f64;
        for c in 0..self.k {
            let (mut piv, mut best) = (c, 0.0);
            for r in c..self.rows {
                let v = self.a[r * w + c].abs();
                if v > best {
                    best = v;
                    piv = r;
                }
            }
            if !best.is_finite() {
                return Err(ContinuationError::NonFinite {
                    quantity: "collocation Jacobian",
                    at: Vec::new(),
                });
            }
            scale = scale.max(best);
            if best.partial_cmp(&(BLOCK_PIVOT_MIN * scale)) != Some(std::cmp::Ordering::Greater) {
                return Err(ContinuationError::SingularMatrix {
                    what,
                    size: self.rows,
                    pivot_ratio: if scale > 0.0 { best / scale } else { 0.0 },
                });
            }
            if piv != c {
                for cc in 0..w {
                    self.a.swap(c * w + cc, piv * w + cc);
                }
            }
            let (top, rest) = self.a.split_at_mut((c + 1) * w);
            let prow = &top[c * w + c..(c + 1) * w];
            let pc = prow[0];
            for row in rest.chunks_exact_mut(w) {
                let f = row[c] / pc;
                if f != 0.0 {
                    for (x, p) in row[c..].iter_mut().zip(prow) {
                        *x -= f * p;
                    }
                }
            }
            let gl = &self.glob[c..];
            for (d, dr) in dense.iter_mut().zip(drhs.iter_mut()) {
                let f = d[gl[0]] / pc;
                if f != 0.0 {
                    for (&g, p) in gl.iter().zip(prow) {
                        d[g] -= f * p;
                    }
                    *dr -= f * prow[nc - c];
                }
            }
        }
        Ok(())
    }

    /// Back-substitution for the eliminated unknowns, given the others in `sol`.
    pub(crate) fn back_substitute(&self, sol: &mut [f64]) {
        let w = self.width();
        let nc = self.glob.len();
        for i in (0..self.k).rev() {
            let mut s = self.a[i * w + nc];
            for cc in i + 1..nc {
                s -= self.a[i * w + cc] * sol[self.glob[cc]];
            }
            sol[self.glob[i]] = s / self.a[i * w + i];
        }
    }

    /// The remaining (non-pivot) rows from column `from` on, including the right-hand side.
    pub(crate) fn remaining(&self, from: usize) -> Vec<f64> {
        let w = self.width();
        let mut out = Vec::with_capacity((self.rows - self.k) * (w - from));
        for r in self.k..self.rows {
            out.extend_from_slice(&self.a[r * w + from..(r + 1) * w]);
        }
        out
    }
}

/// The result of a condensation: the eliminated blocks and the final relation
/// `P x_0 + Q x_N + R (T, α) = s` (n rows, columns `[P | Q | R | s]`).
pub(crate) struct Condensed {
    /// The interval blocks (interior unknowns eliminated).
    pub(crate) intervals: Vec<Block>,
    /// The chain blocks (mesh points x_1 … x_{N−1} eliminated).
    pub(crate) chain: Vec<Block>,
    /// `[P | Q | R | s]`, n rows of width 2n + 3.
    pub(crate) relation: Vec<f64>,
}

/// Where the chain's unknowns are: the state dimension n, the points per interval (NCOL), and
/// the index of T in u (α follows it).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChainLayout {
    /// State dimension n.
    pub(crate) n: usize,
    /// Collocation points per interval m (mesh point j is unknown block `j·m`).
    pub(crate) ncol: usize,
    /// Index of T in u.
    pub(crate) period: usize,
}

/// Eliminates the mesh points one after another from the condensed interval rows
/// `Â_j x_j + B̂_j x_{j+1} + Ĉ_j (T, α) = r̂_j` (n rows of width 2n + 3 each, `condensed[j]`):
/// the relation `[x_0 | x_j | T α | rhs]` is stacked on the rows of interval j and `x_j` is
/// eliminated with pivoting over the 2n rows (AUTO's `reduce`), reducing the dense rows along.
/// Returns the chain blocks and the final relation `P x_0 + Q x_N + R (T, α) = s`.
pub(crate) fn reduce_chain(
    condensed: &[Vec<f64>],
    layout: ChainLayout,
    dense: &mut [Vec<f64>],
    drhs: &mut [f64],
) -> Result<(Vec<Block>, Vec<f64>), ContinuationError> {
    let ChainLayout {
        n,
        ncol: m,
        period: it,
    } = layout;
    let ip = it + 1;
    let nt = condensed.len();
    // chain: relation [x_0 | x_j | T α | rhs], n rows of width 2n + 3
    let cw = 2 * n + 3;
    let mut relation = condensed[0].clone();
    let mut chain = Vec::with_capacity(nt.saturating_sub(1));
    for (j, cj) in condensed.iter().enumerate().skip(1) {
        let mut glob = Vec::with_capacity(3 * n + 2);
        glob.extend((0..n).map(|i| j * m * n + i));
        glob.extend(0..n);
        glob.extend((0..n).map(|i| (j + 1) * m * n + i));
        glob.push(it);
        glob.push(ip);
        let bw = 3 * n + 3;
        let mut blk = vec![0.0; 2 * n * bw];
        for r in 0..n {
            let rel = &relation[r * cw..(r + 1) * cw];
            let row = &mut blk[r * bw..(r + 1) * bw];
            row[..n].copy_from_slice(&rel[n..2 * n]);
            row[n..2 * n].copy_from_slice(&rel[..n]);
            row[3 * n..].copy_from_slice(&rel[2 * n..]);
            let c = &cj[r * cw..(r + 1) * cw];
            let row = &mut blk[(n + r) * bw..(n + r + 1) * bw];
            row[..n].copy_from_slice(&c[..n]);
            row[2 * n..3 * n].copy_from_slice(&c[n..2 * n]);
            row[3 * n..].copy_from_slice(&c[2 * n..]);
        }
        let mut b = Block {
            rows: 2 * n,
            k: n,
            glob,
            a: blk,
        };
        b.eliminate(dense, drhs, "condensed collocation chain")?;
        relation = b.remaining(n);
        chain.push(b);
    }
    Ok((chain, relation))
}
