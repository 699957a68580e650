//! The back-substitution of a condensation: one pass down the mesh, chain block j − 1 giving the
//! mesh point `x_j`, then interval block j its interior unknowns. The interval blocks of a
//! 3-dimensional system at NCOL 4 go two at a time through a kernel that interleaves their
//! (independent) substitutions, so that two chains of dependent operations are in flight, on
//! their known unknowns copied from the contiguous places the layout gives them (no unknown
//! map read).

use super::{Condensation, Shape, INTERVAL_N3_M4};

/// Entries of an interval block's row at n = 3, NCOL 4 (17 columns and the right-hand side).
const INTERVAL_WIDTH: usize = 18;

impl Condensation {
    /// Back-substitution through the chain and the intervals, given the final system's unknowns
    /// `[x_0, x_N, T, α]` in `sol`. Each block's substitution does the operations of
    /// [`super::Block::back_substitute`] in its order; an interval block writes only its own
    /// interior unknowns, which no other block reads, so the result does not depend on the
    /// order of the interval blocks or on their interleaving.
    pub(crate) fn back_substitute(&self, sol: &mut [f64]) {
        let l = self.layout;
        if (l.n, l.ncol) == (3, 4) {
            self.back_substitute_n3_m4(sol);
            return;
        }
        for (iv, ch) in self.intervals[1..].iter().zip(&self.chain).rev() {
            ch.back_substitute(sol);
            iv.back_substitute(sol);
        }
        if let Some(first) = self.intervals.first() {
            first.back_substitute(sol);
        }
    }

    /// [`Condensation::back_substitute`] at n = 3, NCOL 4: chain blocks j − 1 and j − 2, then
    /// interval blocks j and j − 1 interleaved ([`back_substitute_two`]).
    fn back_substitute_n3_m4(&self, sol: &mut [f64]) {
        let (iv, ch) = (&self.intervals, &self.chain);
        let period = self.layout.period;
        let mut j = iv.len() - 1;
        while j >= 2 {
            ch[j - 1].back_substitute(sol);
            ch[j - 2].back_substitute(sol);
            let mut ya = known_n3_m4(sol, j, period);
            let mut yb = known_n3_m4(sol, j - 1, period);
            back_substitute_two(&iv[j].a, &mut ya, &iv[j - 1].a, &mut yb);
            sol[j * 12 + 3..j * 12 + 12].copy_from_slice(&ya[..9]);
            sol[(j - 1) * 12 + 3..(j - 1) * 12 + 12].copy_from_slice(&yb[..9]);
            j -= 2;
        }
        if j == 1 {
            ch[0].back_substitute(sol);
            iv[1].back_substitute(sol);
        }
        iv[0].back_substitute(sol);
    }
}

/// The unknowns of interval block j at n = 3, NCOL 4 in the order of its columns with the known
/// ones filled in: `x_j`, `x_{j+1}`, T and α after the 9 interior unknowns (mesh point j is
/// unknown block `4j`, T at `period`).
#[inline(always)]
fn known_n3_m4(sol: &[f64], j: usize, period: usize) -> [f64; INTERVAL_WIDTH] {
    let mut y = [0.0; INTERVAL_WIDTH];
    y[9..12].copy_from_slice(&sol[j * 12..j * 12 + 3]);
    y[12..15].copy_from_slice(&sol[(j + 1) * 12..(j + 1) * 12 + 3]);
    y[15] = sol[period];
    y[16] = sol[period + 1];
    y
}

/// The back-substitution of two interval blocks (`a`, `b`: their factors) at n = 3, NCOL 4 on
/// their unknowns `ya`, `yb` (known ones filled in, eliminated ones written): row by row, each
/// block's row the operations of [`super::Block::back_substitute`] in its order.
#[inline(always)]
fn back_substitute_two(
    a: &[f64],
    ya: &mut [f64; INTERVAL_WIDTH],
    b: &[f64],
    yb: &mut [f64; INTERVAL_WIDTH],
) {
    let Shape { width: w, k, .. } = INTERVAL_N3_M4;
    let nc = w - 1;
    let (a, b) = (&a[..k * w], &b[..k * w]);
    for i in (0..k).rev() {
        let (ra, rb) = (&a[i * w..(i + 1) * w], &b[i * w..(i + 1) * w]);
        let (mut sa, mut sb) = (ra[nc], rb[nc]);
        for c in i + 1..nc {
            sa -= ra[c] * ya[c];
            sb -= rb[c] * yb[c];
        }
        ya[i] = sa / ra[i];
        yb[i] = sb / rb[i];
    }
}

#[cfg(test)]
mod tests {
    use super::super::ChainLayout;
    use super::*;

    /// A condensation of `ntst` intervals of a 3-dimensional system at NCOL `ncol` whose blocks
    /// hold deterministic factors (nonzero pivots).
    fn filled(ncol: usize, ntst: usize) -> Condensation {
        let layout = ChainLayout {
            n: 3,
            ncol,
            period: (ntst * ncol + 1) * 3,
        };
        let mut c = Condensation::new(layout, ntst);
        for (b, blk) in c.intervals.iter_mut().chain(c.chain.iter_mut()).enumerate() {
            let w = blk.glob.len() + 1;
            for (i, x) in blk.a.iter_mut().enumerate() {
                let (r, col) = (i / w, i % w);
                *x = ((i * 7919 + b * 104_729) % 1013) as f64 / 1013.0 - 0.5;
                if r == col {
                    *x += 2.0;
                }
            }
        }
        c
    }

    /// The back-substitution (the interleaved kernel at NCOL 4, the general one otherwise)
    /// gives bit for bit the blocks' own substitutions in the order chain (down the mesh),
    /// then intervals (up), for even and odd numbers of intervals.
    #[test]
    fn the_pass_down_the_mesh_matches_the_blocks_one_by_one() {
        for (ncol, ntst) in [(4, 4), (4, 5), (4, 1), (3, 4)] {
            let c = filled(ncol, ntst);
            let nu = c.layout.period + 2;
            let start: Vec<f64> = (0..nu).map(|i| (i as f64 * 0.61).sin()).collect();
            let mut expected = start.clone();
            for blk in c.chain.iter().rev() {
                blk.back_substitute(&mut expected);
            }
            for blk in &c.intervals {
                blk.back_substitute(&mut expected);
            }
            let mut sol = start.clone();
            c.back_substitute(&mut sol);
            assert!(expected.iter().zip(&start).any(|(x, y)| x != y));
            for (i, (x, y)) in sol.iter().zip(&expected).enumerate() {
                assert_eq!(
                    x.to_bits(),
                    y.to_bits(),
                    "NCOL {ncol}, NTST {ntst}: unknown {i}"
                );
            }
        }
    }
}
