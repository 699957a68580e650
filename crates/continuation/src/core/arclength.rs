//! The inner product in which a PALC run measures its arclength: Euclidean, or weighted by the
//! problem's [`ContinuationProblem::arclength_weights`] `w` as `⟨a, b⟩ = Σ wᵢ aᵢ bᵢ`.
//!
//! It enters the pseudo-arclength equation `⟨t₀, v − u₀⟩ = ds` (whose row in the bordered
//! Newton matrix is `W t₀`), the unit length of the tangent and the tangent-turn test. A
//! discretised function space chooses weights that make `⟨·,·⟩` a quadrature of the function
//! space's inner product (AUTO-07p's `∫₀¹ Δx · ẋ₀ dt` for periodic orbits, Doedel's notes §4), so
//! that `ds` does not depend on where the mesh clusters its nodes.

use crate::core::linalg::dot;
use crate::core::palc::ContinuationProblem;
use std::borrow::Cow;

/// `⟨a, b⟩` of the problem's arclength inner product.
pub fn arclength_dot<P: ContinuationProblem + ?Sized>(problem: &P, a: &[f64], b: &[f64]) -> f64 {
    match problem.arclength_weights() {
        Some(w) => a.iter().zip(b).zip(w).map(|((x, y), w)| w * x * y).sum(),
        None => dot(a, b),
    }
}

/// `‖a‖ = ⟨a, a⟩^{1/2}` of the problem's arclength inner product.
pub fn arclength_norm<P: ContinuationProblem + ?Sized>(problem: &P, a: &[f64]) -> f64 {
    arclength_dot(problem, a, a).sqrt()
}

/// The row `W t` of the functional `⟨t, ·⟩` (`t` itself for the Euclidean product): the border
/// of the bordered Newton and tangent systems.
pub fn arclength_row<'a, P: ContinuationProblem + ?Sized>(
    problem: &P,
    t: &'a [f64],
) -> Cow<'a, [f64]> {
    match problem.arclength_weights() {
        Some(w) => Cow::Owned(t.iter().zip(w).map(|(t, w)| w * t).collect()),
        None => Cow::Borrowed(t),
    }
}
