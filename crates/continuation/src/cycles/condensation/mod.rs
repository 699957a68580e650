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
//! reduced along with every pivot: their entries in a block's columns are gathered below the
//! block's rows, eliminated with them (never chosen as pivots) and scattered back, so that one
//! contiguous loop updates all rows of a pivot. Cost and memory are linear in NTST.

use crate::core::error::ContinuationError;
use crate::core::linalg::Lu;

mod back_substitution;

/// Smallest admissible pivot (relative to the largest entry of its block) in the condensation.
const BLOCK_PIVOT_MIN: f64 = 1e-14;

/// Dense rows a block can carry below its own rows (the phase condition and the border).
const MAX_DENSE_ROWS: usize = 2;

/// Rows (dense rows included) up to which [`Block::forward`] gathers the right-hand side on the
/// stack.
const FORWARD_STACK: usize = 16;

/// One eliminated block of the condensation: a dense `rows × (cols + 1)` array (last column is the
/// right-hand side) whose first `k` columns have been eliminated; `glob` maps columns to unknowns.
/// Below the `rows` rows the array has room for [`MAX_DENSE_ROWS`] dense rows, gathered there
/// during an elimination. After the elimination the array holds the factors `P A = L U` in
/// LAPACK's layout: the multipliers of pivot c in column c below the pivot row (rows swapped
/// whole, multipliers included), so that [`Block::forward`] can reduce a new right-hand side.
#[derive(Debug, Clone)]
pub(crate) struct Block {
    /// Number of rows.
    pub(crate) rows: usize,
    /// Number of leading columns to eliminate.
    pub(crate) k: usize,
    /// The unknown of each column.
    pub(crate) glob: Vec<usize>,
    /// The row-major entries, `(rows + MAX_DENSE_ROWS) × (glob.len() + 1)`.
    pub(crate) a: Vec<f64>,
    /// The row swapped with row c at pivot c (`k` entries).
    piv: Vec<usize>,
}

/// The shape of a block elimination: rows, row width (columns plus the right-hand side) and the
/// number of leading columns eliminated.
#[derive(Debug, Clone, Copy)]
struct Shape {
    rows: usize,
    width: usize,
    k: usize,
}

impl Block {
    /// A zero block of `rows` rows over the unknowns `glob`, eliminating its first `k` columns.
    pub(crate) fn zeros(rows: usize, k: usize, glob: Vec<usize>) -> Self {
        let a = vec![0.0; (rows + MAX_DENSE_ROWS) * (glob.len() + 1)];
        Block {
            rows,
            k,
            glob,
            a,
            piv: vec![0; k],
        }
    }

    fn width(&self) -> usize {
        self.glob.len() + 1
    }

    /// Gaussian elimination with partial pivoting of the first k columns; every pivot is also
    /// applied to the dense rows (full-length rows indexed by unknown) and their right-hand sides:
    /// their entries in the block's columns are gathered below the block's rows, updated with
    /// them (the same operations in the same order as on the full-length rows) and the entries of
    /// the columns left (k and on, and the right-hand side) scattered back.
    ///
    /// The blocks of a 3-dimensional system at NCOL 4 (12 × 18 interval blocks, 6 × 12 chain
    /// blocks) run through copies of the kernel with their sizes as constants (unrolled loops
    /// with known trip counts); every other size through the general one; each in AVX2 code
    /// where the processor has it. The arithmetic is the same in every copy.
    pub(crate) fn eliminate(
        &mut self,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
        what: &'static str,
    ) -> Result<(), ContinuationError> {
        let shape = Shape {
            rows: self.rows,
            width: self.width(),
            k: self.k,
        };
        let nd = dense.len();
        if nd > MAX_DENSE_ROWS || drhs.len() != nd {
            return Err(ContinuationError::InvalidInput(format!(
                "{nd} dense rows with {} right-hand sides in a condensation (at most \
                 {MAX_DENSE_ROWS})",
                drhs.len()
            )));
        }
        let (w, nc) = (shape.width, shape.width - 1);
        let below = &mut self.a[shape.rows * w..(shape.rows + nd) * w];
        for ((row, d), &r) in below.chunks_exact_mut(w).zip(dense.iter()).zip(drhs.iter()) {
            for (x, &g) in row.iter_mut().zip(&self.glob) {
                *x = d[g];
            }
            row[nc] = r;
        }
        let (a, glob) = (&mut self.a[..], &self.glob[..]);
        eliminate_fastest(a, &mut self.piv, shape, nd, what)?;
        let below = &self.a[shape.rows * w..(shape.rows + nd) * w];
        for ((row, d), r) in below
            .chunks_exact(w)
            .zip(dense.iter_mut())
            .zip(drhs.iter_mut())
        {
            for (&x, &g) in row[shape.k..nc].iter().zip(&glob[shape.k..]) {
                d[g] = x;
            }
            *r = row[nc];
        }
        Ok(())
    }

    /// Back-substitution for the eliminated unknowns, given the others in `sol`.
    /// The blocks of [`Block::eliminate`]'s kernels of constant sizes run through copies with
    /// these sizes too.
    pub(crate) fn back_substitute(&self, sol: &mut [f64]) {
        match (self.rows, self.width(), self.k) {
            (12, 18, 9) => self.back_substitute_gathered::<18>(INTERVAL_N3_M4, sol),
            (6, 12, 3) => self.back_substitute_gathered::<12>(CHAIN_N3, sol),
            (rows, width, k) => self.back_substitute_shape(Shape { rows, width, k }, sol),
        }
    }

    /// [`Block::back_substitute`] for a block of `shape` (at most `W` entries a row) on its
    /// unknowns gathered into an array on the stack: the known ones read from `sol` once, the
    /// eliminated ones written there once, so that the substitution itself reads two contiguous
    /// rows. The same operations in the same order as [`Block::back_substitute_shape`].
    #[inline(always)]
    fn back_substitute_gathered<const W: usize>(&self, shape: Shape, sol: &mut [f64]) {
        let Shape { width: w, k, .. } = shape;
        let nc = w - 1;
        let mut y = [0.0; W];
        for (x, &g) in y[k..nc].iter_mut().zip(&self.glob[k..nc]) {
            *x = sol[g];
        }
        let a = &self.a[..k * w];
        for i in (0..k).rev() {
            let row = &a[i * w..(i + 1) * w];
            let mut s = row[nc];
            for (a, y) in row[i + 1..nc].iter().zip(&y[i + 1..nc]) {
                s -= a * y;
            }
            y[i] = s / row[i];
        }
        for (&x, &g) in y[..k].iter().zip(&self.glob[..k]) {
            sol[g] = x;
        }
    }

    /// [`Block::back_substitute`] for a block of `shape`.
    #[inline(always)]
    fn back_substitute_shape(&self, shape: Shape, sol: &mut [f64]) {
        let Shape { width: w, k, .. } = shape;
        let nc = w - 1;
        let (a, glob) = (&self.a[..k * w], &self.glob[..nc]);
        for i in (0..k).rev() {
            let row = &a[i * w..(i + 1) * w];
            let mut s = row[nc];
            for (a, &g) in row[i + 1..nc].iter().zip(&glob[i + 1..]) {
                s -= a * sol[g];
            }
            sol[glob[i]] = s / row[i];
        }
    }

    /// Reduces a new right-hand side with the factors of the last [`Block::eliminate`] (a chord
    /// step: the same matrix, another right-hand side): `rhs` holds the values of the block's
    /// rows in their order before pivoting and `drhs` those of the `drhs.len()` dense rows
    /// eliminated with the block. The row swaps `P`, then forward substitution with the unit
    /// lower factor `L`, in the order of the elimination: the block's right-hand-side column
    /// and `drhs` become bit for bit what [`Block::eliminate`] gives with this right-hand side.
    pub(crate) fn forward(&mut self, rhs: &[f64], drhs: &mut [f64]) {
        let total = self.rows + drhs.len();
        let mut small = [0.0; FORWARD_STACK];
        let mut large = Vec::new();
        let col = if total <= FORWARD_STACK {
            &mut small[..total]
        } else {
            large.resize(total, 0.0);
            &mut large[..]
        };
        match (self.rows, self.width(), self.k) {
            (12, 18, 9) => self.forward_shape(INTERVAL_N3_M4, rhs, drhs, col),
            (6, 12, 3) => self.forward_shape(CHAIN_N3, rhs, drhs, col),
            (rows, width, k) => self.forward_shape(Shape { rows, width, k }, rhs, drhs, col),
        }
    }

    /// [`Block::forward`] for a block of `shape`, with the right-hand-side column gathered in
    /// `col` (one entry per row, dense rows included).
    #[inline(always)]
    fn forward_shape(&mut self, shape: Shape, rhs: &[f64], drhs: &mut [f64], col: &mut [f64]) {
        let Shape { rows, width: w, k } = shape;
        let nc = w - 1;
        for (x, &v) in col.iter_mut().zip(rhs.iter().chain(drhs.iter())) {
            *x = v;
        }
        for (c, &p) in self.piv[..k].iter().enumerate() {
            col.swap(c, p);
        }
        // row r less its multipliers times the (final) right-hand sides of the pivot rows above
        for r in 1..col.len() {
            let factors = &self.a[r * w..r * w + r.min(k)];
            let mut s = col[r];
            for (l, y) in factors.iter().zip(&col[..r]) {
                s -= l * y;
            }
            col[r] = s;
        }
        let a = &mut self.a[..col.len() * w];
        for (row, &x) in a.chunks_exact_mut(w).zip(col.iter()) {
            row[nc] = x;
        }
        for (d, &x) in drhs.iter_mut().zip(&col[rows..]) {
            *d = x;
        }
    }

    /// The right-hand sides of the remaining (non-pivot) rows, written into `out` (cleared
    /// first).
    pub(crate) fn remaining_rhs_into(&self, out: &mut Vec<f64>) {
        let w = self.width();
        out.clear();
        out.extend((self.k..self.rows).map(|r| self.a[r * w + w - 1]));
    }

    /// Remaining (non-pivot) row `r` (0 the first after the pivot rows) from column `k` on,
    /// including the right-hand side: for an interval block its condensed row
    /// `[Â_j | B̂_j | Ĉ_j | r̂_j]`.
    pub(crate) fn remaining_row(&self, r: usize) -> &[f64] {
        let (w, row) = (self.width(), self.k + r);
        &self.a[row * w + self.k..(row + 1) * w]
    }

    /// The remaining (non-pivot) rows from column `from` on, including the right-hand side,
    /// written into `out` (cleared first).
    pub(crate) fn remaining_into(&self, from: usize, out: &mut Vec<f64>) {
        let w = self.width();
        out.clear();
        for r in self.k..self.rows {
            out.extend_from_slice(&self.a[r * w + from..(r + 1) * w]);
        }
    }
}

/// The interval blocks of a 3-dimensional system at NCOL 4: 12 rows, 17 columns and the
/// right-hand side, 9 interior unknowns.
const INTERVAL_N3_M4: Shape = Shape {
    rows: 12,
    width: 18,
    k: 9,
};

/// The chain blocks of a 3-dimensional system: 6 rows, 11 columns and the right-hand side,
/// 3 unknowns eliminated.
const CHAIN_N3: Shape = Shape {
    rows: 6,
    width: 12,
    k: 3,
};

/// [`eliminate_shape`] in the widest vector code the processor runs: compiled for AVX2 where
/// the processor has it (4-wide instead of SSE2's 2-wide vectors). Both copies do the same
/// operations on every entry (a multiplication, then a subtraction: AVX2 without FMA rounds as
/// SSE2 does), so the result does not depend on the copy.
fn eliminate_fastest(
    a: &mut [f64],
    piv: &mut [usize],
    shape: Shape,
    nd: usize,
    what: &'static str,
) -> Result<(), ContinuationError> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor supports AVX2, checked just above.
        return unsafe { eliminate_shape_avx2(a, piv, shape, nd, what) };
    }
    eliminate_shape(a, piv, shape, nd, what)
}

/// [`eliminate_shape`] compiled with AVX2 enabled (and not FMA).
///
/// # Safety
/// The processor must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn eliminate_shape_avx2(
    a: &mut [f64],
    piv: &mut [usize],
    shape: Shape,
    nd: usize,
    what: &'static str,
) -> Result<(), ContinuationError> {
    eliminate_shape(a, piv, shape, nd, what)
}

/// [`eliminate_columns`] through copies of the kernel with the sizes of a 3-dimensional system
/// at NCOL 4 as constants (12 × 18 interval blocks, 6 × 12 chain blocks: unrolled loops with
/// known trip counts), every other size through the general one.
#[inline(always)]
fn eliminate_shape(
    a: &mut [f64],
    piv: &mut [usize],
    shape: Shape,
    nd: usize,
    what: &'static str,
) -> Result<(), ContinuationError> {
    match (shape.rows, shape.width, shape.k) {
        (12, 18, 9) => eliminate_columns(a, piv, INTERVAL_N3_M4, nd, what),
        (6, 12, 3) => eliminate_columns(a, piv, CHAIN_N3, nd, what),
        _ => eliminate_columns(a, piv, shape, nd, what),
    }
}

/// The elimination of [`Block::eliminate`] on the row-major array `a` of `shape` with `nd`
/// gathered dense rows below its rows (updated by every pivot, never pivots themselves). The
/// multiplier of every row below pivot c is kept in its column c, the row swapped in at pivot c
/// in `piv[c]`.
#[inline(always)]
fn eliminate_columns(
    a: &mut [f64],
    piv: &mut [usize],
    shape: Shape,
    nd: usize,
    what: &'static str,
) -> Result<(), ContinuationError> {
    let Shape { rows, width: w, k } = shape;
    let a = &mut a[..(rows + nd) * w];
    // largest pivot so far: a pivot below BLOCK_PIVOT_MIN times it is singular (the pivot
    // ratio test of `linalg::Lu`)
    let mut scale = 0.0_f64;
    for c in 0..k {
        let (mut pivot, mut best) = (c, 0.0);
        for r in c..rows {
            let v = a[r * w + c].abs();
            if v > best {
                best = v;
                pivot = r;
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
                size: rows,
                pivot_ratio: if scale > 0.0 { best / scale } else { 0.0 },
            });
        }
        piv[c] = pivot;
        if pivot != c {
            let (top, bottom) = a.split_at_mut(pivot * w);
            top[c * w..(c + 1) * w].swap_with_slice(&mut bottom[..w]);
        }
        let (top, rest) = a.split_at_mut((c + 1) * w);
        let prow = &top[c * w + c + 1..(c + 1) * w];
        let pc = top[c * w + c];
        for row in rest.chunks_exact_mut(w) {
            let f = row[c] / pc;
            row[c] = f;
            if f != 0.0 {
                for (x, p) in row[c + 1..].iter_mut().zip(prow) {
                    *x -= f * p;
                }
            }
        }
    }
    Ok(())
}

/// Where the chain's unknowns are: the state dimension n, the points per interval (NCOL), and
/// the index of T in u (α follows it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct ChainLayout {
    /// State dimension n.
    pub(crate) n: usize,
    /// Collocation points per interval m (mesh point j is unknown block `j·m`).
    pub(crate) ncol: usize,
    /// Index of T in u.
    pub(crate) period: usize,
}

/// A condensation and its workspace, sized once per mesh and reused by every Newton step: the
/// interval blocks (interior unknowns eliminated, their condensed rows left in them), the chain blocks (mesh
/// points x_1 … x_{N−1} eliminated), the final relation `P x_0 + Q x_N + R (T, α) = s`
/// (n rows, columns `[P | Q | R | s]`, width 2n + 3), the dense rows reduced along and the
/// buffers of a chord step's reduction: no solve allocates in them.
#[derive(Debug, Clone)]
pub(crate) struct Condensation {
    layout: ChainLayout,
    /// The interval blocks: `mn` rows over (interior points 1..m−1, x_{j,0}, x_{j+1,0}, T, α).
    pub(crate) intervals: Vec<Block>,
    /// The chain blocks: 2n rows over (x_j, x_0, x_{j+1}, T, α).
    pub(crate) chain: Vec<Block>,
    /// `[P | Q | R | s]`.
    pub(crate) relation: Vec<f64>,
    /// The dense rows (phase condition, border; full-length, indexed by unknown) of the system
    /// being condensed, reduced along.
    pub(crate) dense: Vec<Vec<f64>>,
    /// A chord step's reduced right-hand sides: the chain's relation (the final relation's `s`
    /// when [`Condensation::forward`] returns) and one interval's condensed rows.
    pub(crate) chain_rhs: Vec<f64>,
    condensed_rhs: Vec<f64>,
    /// Where the factors now in the blocks were computed (if `factors.complete`).
    pub(crate) factors: FactorsAt,
}

/// The system whose factors a [`Condensation`] holds: the point u, the border row and the final
/// `(2n + 2)`-square matrix (row-major) of the bordered Newton system at u with its LU
/// factorisation; `complete` once the factors of that system are all in the blocks (buffers
/// kept between solves).
#[derive(Debug, Clone, Default)]
pub(crate) struct FactorsAt {
    /// The factors in the blocks are those of `(u, border)`.
    pub(crate) complete: bool,
    /// The point of the Jacobian.
    pub(crate) u: Vec<f64>,
    /// The border row.
    pub(crate) border: Vec<f64>,
    /// The final system in `[x_0, x_N, T, α]`.
    pub(crate) last: Vec<f64>,
    /// The LU factorisation of `last`.
    pub(crate) last_lu: Option<Lu<f64>>,
}

impl FactorsAt {
    /// Whether the factors kept are complete and those of the system at `(u, border)`.
    pub(crate) fn are_at(&self, u: &[f64], border: &[f64]) -> bool {
        self.complete && self.last_lu.is_some() && self.u == u && self.border == border
    }
}

impl Condensation {
    /// The workspace of `ntst` intervals of the layout (blocks zero, unknown maps set).
    pub(crate) fn new(layout: ChainLayout, ntst: usize) -> Self {
        let ChainLayout {
            n,
            ncol: m,
            period: it,
        } = layout;
        let ip = it + 1;
        let intervals = (0..ntst)
            .map(|j| {
                let mut glob = Vec::with_capacity((m + 1) * n + 2);
                glob.extend((j * m + 1) * n..(j + 1) * m * n);
                glob.extend(j * m * n..j * m * n + n);
                glob.extend((j + 1) * m * n..(j + 1) * m * n + n);
                glob.extend([it, ip]);
                Block::zeros(m * n, (m - 1) * n, glob)
            })
            .collect();
        let chain = (1..ntst)
            .map(|j| {
                let mut glob = Vec::with_capacity(3 * n + 2);
                glob.extend(j * m * n..j * m * n + n);
                glob.extend(0..n);
                glob.extend((j + 1) * m * n..(j + 1) * m * n + n);
                glob.extend([it, ip]);
                Block::zeros(2 * n, n, glob)
            })
            .collect();
        let unknowns = it + 2;
        Condensation {
            layout,
            intervals,
            chain,
            relation: Vec::with_capacity(n * (2 * n + 3)),
            dense: vec![vec![0.0; unknowns]; MAX_DENSE_ROWS],
            chain_rhs: Vec::with_capacity(2 * n),
            condensed_rhs: Vec::with_capacity(n),
            factors: FactorsAt {
                complete: false,
                u: Vec::with_capacity(unknowns),
                border: Vec::with_capacity(unknowns),
                last: Vec::with_capacity((2 * n + 2) * (2 * n + 2)),
                last_lu: None,
            },
        }
    }

    /// Whether this workspace is the one [`Condensation::new`] makes for `layout` and `ntst`
    /// intervals (the blocks' unknown maps depend on nothing else), so that a problem on
    /// another mesh of the same sizes can reuse it.
    pub(crate) fn fits(&self, layout: ChainLayout, ntst: usize) -> bool {
        self.layout == layout && self.intervals.len() == ntst
    }

    /// Reduces the new right-hand side `rhs` of the collocation rows (and `drhs` of the dense
    /// rows) with the factors of the last condensation, intervals then chain in the order of
    /// the elimination ([`Block::forward`]); returns the right-hand side `s` of the final
    /// relation `P x_0 + Q x_N + R (T, α) = s`, left in [`Condensation::chain_rhs`]. The
    /// blocks' right-hand-side columns are then those of a condensation with `rhs`, ready for
    /// the back-substitution.
    pub(crate) fn forward(&mut self, rhs: &[f64], drhs: &mut [f64]) {
        let rows = self.layout.ncol * self.layout.n;
        for (b, r) in self.intervals.iter_mut().zip(rhs.chunks_exact(rows)) {
            b.forward(r, drhs);
        }
        let (relation, condensed) = (&mut self.chain_rhs, &mut self.condensed_rhs);
        self.intervals[0].remaining_rhs_into(relation);
        for (b, iv) in self.chain.iter_mut().zip(&self.intervals[1..]) {
            iv.remaining_rhs_into(condensed);
            relation.extend_from_slice(condensed);
            b.forward(relation, drhs);
            b.remaining_rhs_into(relation);
        }
    }

    /// Eliminates the interior unknowns of interval block j (assembled in `intervals[j]`),
    /// reducing `dense` along; its condensed rows stay in the block
    /// ([`Block::remaining_row`]).
    pub(crate) fn eliminate_interval(
        &mut self,
        j: usize,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
    ) -> Result<(), ContinuationError> {
        self.intervals[j].eliminate(dense, drhs, "collocation block")
    }

    /// Eliminates the mesh points one after another from the condensed interval rows
    /// `Â_j x_j + B̂_j x_{j+1} + Ĉ_j (T, α) = r̂_j` (read from the interval blocks): the relation
    /// `[x_0 | x_j | T α | rhs]` is stacked on the rows of interval j and `x_j` is eliminated
    /// with pivoting over the 2n rows (AUTO's `reduce`), reducing the dense rows along. Leaves
    /// the final relation `P x_0 + Q x_N + R (T, α) = s` in [`Condensation::relation`]. A
    /// 3-dimensional system runs through a copy with n = 3 as a constant (its row copies
    /// inlined).
    pub(crate) fn reduce_chain(
        &mut self,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
    ) -> Result<(), ContinuationError> {
        match self.layout.n {
            3 => self.reduce_chain_n(3, dense, drhs),
            n => self.reduce_chain_n(n, dense, drhs),
        }
    }

    /// [`Condensation::reduce_chain`] for the state dimension `n`.
    #[inline(always)]
    fn reduce_chain_n(
        &mut self,
        n: usize,
        dense: &mut [Vec<f64>],
        drhs: &mut [f64],
    ) -> Result<(), ContinuationError> {
        // chain: relation [x_0 | x_j | T α | rhs], n rows of width 2n + 3
        let cw = 2 * n + 3;
        let bw = 3 * n + 3;
        self.relation.clear();
        for r in 0..n {
            self.relation
                .extend_from_slice(self.intervals[0].remaining_row(r));
        }
        for (b, iv) in self.chain.iter_mut().zip(&self.intervals[1..]) {
            for r in 0..n {
                let rel = &self.relation[r * cw..(r + 1) * cw];
                let row = &mut b.a[r * bw..(r + 1) * bw];
                row[..n].copy_from_slice(&rel[n..2 * n]);
                row[n..2 * n].copy_from_slice(&rel[..n]);
                row[2 * n..3 * n].iter_mut().for_each(|x| *x = 0.0);
                row[3 * n..].copy_from_slice(&rel[2 * n..]);
                let c = iv.remaining_row(r);
                let row = &mut b.a[(n + r) * bw..(n + r + 1) * bw];
                row[..n].copy_from_slice(&c[..n]);
                row[n..2 * n].iter_mut().for_each(|x| *x = 0.0);
                row[2 * n..3 * n].copy_from_slice(&c[n..2 * n]);
                row[3 * n..].copy_from_slice(&c[2 * n..]);
            }
            b.eliminate(dense, drhs, "condensed collocation chain")?;
            b.remaining_into(n, &mut self.relation);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block of `shape` with deterministic entries (a strong diagonal in the eliminated
    /// columns, so that every pivot is admissible) and `nd` dense rows below it.
    fn block(shape: Shape, nd: usize) -> Vec<f64> {
        let w = shape.width;
        (0..(shape.rows + nd) * w)
            .map(|i| {
                let (r, c) = (i / w, i % w);
                let x = ((i * 7919 % 1009) as f64 / 1009.0 - 0.5) * (1.0 + (c as f64).sin());
                if r == c && r < shape.k {
                    x + 0.3
                } else {
                    x
                }
            })
            .collect()
    }

    /// The kernel copies for constant sizes, the general one and the AVX2 copies give the same
    /// bits (the same operations on every entry), with and without dense rows.
    #[test]
    fn every_copy_of_the_elimination_gives_the_same_bits() {
        let odd = Shape {
            rows: 8,
            width: 15,
            k: 5,
        };
        for shape in [INTERVAL_N3_M4, CHAIN_N3, odd] {
            for nd in [0, MAX_DENSE_ROWS] {
                let reference = {
                    let mut a = block(shape, nd);
                    eliminate_columns(&mut a, &mut vec![0; shape.k], shape, nd, "test").unwrap();
                    a
                };
                let mut fastest = block(shape, nd);
                eliminate_fastest(&mut fastest, &mut vec![0; shape.k], shape, nd, "test").unwrap();
                let mut by_shape = block(shape, nd);
                eliminate_shape(&mut by_shape, &mut vec![0; shape.k], shape, nd, "test").unwrap();
                for (copy, name) in [(&fastest, "fastest"), (&by_shape, "by shape")] {
                    let same = copy
                        .iter()
                        .zip(&reference)
                        .all(|(x, y)| x.to_bits() == y.to_bits());
                    assert!(same, "{name} copy at {shape:?} with {nd} dense rows");
                }
                // the elimination did something: the pivot rows are upper triangular in value
                let w = shape.width;
                assert!(reference[w] != block(shape, nd)[w]);
            }
        }
    }

    /// A block with its dense rows eliminates to the same values as the full-length dense rows
    /// updated pivot by pivot (the scattered form of the reduction).
    #[test]
    fn gathered_dense_rows_match_the_full_length_reduction() {
        let shape = INTERVAL_N3_M4;
        let (w, nc) = (shape.width, shape.width - 1);
        let entries = block(shape, 0);
        // the block's columns are the unknowns 10, 12, 14, … of full-length rows of 60
        let glob: Vec<usize> = (0..nc).map(|c| 10 + 2 * c).collect();
        let dense0: Vec<Vec<f64>> = (0..2)
            .map(|q| {
                (0..60)
                    .map(|g| ((g * 31 + q * 17) % 23) as f64 / 23.0 - 0.4)
                    .collect()
            })
            .collect();
        let drhs0 = [0.25, -0.75];
        let mut b = Block::zeros(shape.rows, shape.k, glob.clone());
        b.a[..shape.rows * w].copy_from_slice(&entries);
        let (mut dense, mut drhs) = (dense0.clone(), drhs0);
        b.eliminate(&mut dense, &mut drhs, "test").unwrap();
        // the scattered reduction of the full-length rows with the eliminated block's pivot rows
        let (mut expected, mut erhs) = (dense0, drhs0);
        let mut a = entries;
        eliminate_columns(&mut a, &mut vec![0; shape.k], shape, 0, "test").unwrap();
        for (d, dr) in expected.iter_mut().zip(erhs.iter_mut()) {
            // pivot row c of the eliminated block is the pivot row of step c
            for c in 0..shape.k {
                let prow = &a[c * w + c..(c + 1) * w];
                let f = d[glob[c]] / prow[0];
                for (&g, p) in glob[c..].iter().zip(prow) {
                    d[g] -= f * p;
                }
                *dr -= f * prow[nc - c];
            }
        }
        for (q, (d, e)) in dense.iter().zip(&expected).enumerate() {
            for &g in &glob[shape.k..] {
                assert_eq!(d[g].to_bits(), e[g].to_bits(), "dense row {q}, unknown {g}");
            }
            assert_eq!(drhs[q].to_bits(), erhs[q].to_bits());
        }
        // the unknowns outside the block are untouched
        assert_eq!(dense[0][0], expected[0][0]);
        assert!(dense[0][glob[nc - 1]] != 0.0);
    }

    /// A chord step's reduction of a new right-hand side with the kept factors gives bit for bit
    /// the right-hand-side column (and the dense rows' right-hand sides) of a full elimination
    /// with that right-hand side, for blocks whose pivots swap rows.
    #[test]
    fn forward_reduction_matches_the_elimination_bit_for_bit() {
        let odd = Shape {
            rows: 8,
            width: 15,
            k: 5,
        };
        for shape in [INTERVAL_N3_M4, CHAIN_N3, odd] {
            let (w, nc) = (shape.width, shape.width - 1);
            let glob: Vec<usize> = (0..nc).collect();
            // a weak diagonal: the pivots swap rows
            let entries: Vec<f64> = block(shape, 0)
                .iter()
                .enumerate()
                .map(|(i, x)| if i / w == i % w { 0.01 * x } else { *x })
                .collect();
            let dense0: Vec<Vec<f64>> = (0..2)
                .map(|q| {
                    (0..nc)
                        .map(|g| ((g * 13 + q * 5) % 11) as f64 / 11.0 - 0.3)
                        .collect()
                })
                .collect();
            let rhs1: Vec<f64> = (0..shape.rows).map(|r| (r as f64 * 0.37).cos()).collect();
            let rhs2: Vec<f64> = (0..shape.rows)
                .map(|r| (r as f64 * 1.3).sin() - 0.2)
                .collect();
            let (d1, d2) = ([0.5, -0.25], [-1.5, 0.75]);
            let eliminated = |rhs: &[f64], dr: [f64; 2]| {
                let mut b = Block::zeros(shape.rows, shape.k, glob.clone());
                b.a[..shape.rows * w].copy_from_slice(&entries);
                for (r, v) in rhs.iter().enumerate() {
                    b.a[r * w + nc] = *v;
                }
                let (mut dense, mut drhs) = (dense0.clone(), dr);
                b.eliminate(&mut dense, &mut drhs, "test").unwrap();
                (b, drhs)
            };
            let (mut chord, _) = eliminated(&rhs1, d1);
            assert!(chord.piv.iter().enumerate().any(|(c, &p)| p != c));
            let (full, full_drhs) = eliminated(&rhs2, d2);
            let mut drhs = d2;
            chord.forward(&rhs2, &mut drhs);
            for r in 0..shape.rows {
                let (x, y) = (chord.a[r * w + nc], full.a[r * w + nc]);
                assert_eq!(x.to_bits(), y.to_bits(), "{shape:?}: row {r}");
            }
            for (x, y) in drhs.iter().zip(&full_drhs) {
                assert_eq!(x.to_bits(), y.to_bits(), "{shape:?}: dense rows");
            }
            let mut sol = vec![0.25; nc];
            let mut sol_full = vec![0.25; nc];
            chord.back_substitute(&mut sol);
            full.back_substitute(&mut sol_full);
            assert_eq!(sol[..shape.k], sol_full[..shape.k]);
        }
    }
}
