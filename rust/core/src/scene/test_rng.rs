//! The tests' one pseudo-random source: a 64-bit LCG, so that their cases are fixed by a seed.

/// The next value in [0, 1) of the LCG with state `seed` (Knuth's MMIX constants).
pub(crate) fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}
