//! Helpers shared by the crate's unit tests.

/// A deterministic sequence in [−1, 1) (Knuth's 64-bit linear congruential generator, the top
/// 53 bits of the state).
pub(crate) fn lcg(state: &mut u64) -> f64 {
    *state = state
        .wrapping_mul(6_364_136_223_846_793_005)
        .wrapping_add(1_442_695_040_888_963_407);
    ((*state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}
