//! The λ stream of a sweep: numpy's uniform draws of one block, reproduced bit for bit.
//!
//! A sweep's block `b` of polygon `k` draws (docs/determinism.md, "The stream"):
//!
//! ```text
//! ss = numpy.random.SeedSequence(root.entropy, spawn_key=(*root.spawn_key, k, b),
//!                                pool_size=root.pool_size)
//! u  = numpy.random.Generator(numpy.random.PCG64(ss)).random((n, 6))
//! λ  = clip(low + u[:, 0:3] · (high − low), low⁺, high⁻);  λ* the same from u[:, 3:6]
//! ```
//!
//! with low⁺/high⁻ one ulp inside the box. This module computes the same bits without Python:
//! - [`SeedSequence`]: numpy's entropy pool (its `hashmix`/`mix` of 32-bit words) and
//!   `generate_state`. No crate implements it; it is a few dozen lines of integer mixing.
//! - PCG64 is `rand_pcg::Lcg128Xsl64` (the rust-random project's PCG XSL-RR 128/64): the same
//!   multiplier, the same seeding (state ← (seed + inc)·M + inc with inc = 2·stream + 1) and the
//!   same output function as numpy's `PCG64`, so numpy's (seed, stream) = the first and last two
//!   64-bit words of `generate_state(4, uint64)`, high word first.
//! - `Generator.random()` is `(next_u64 >> 11) · 2⁻⁵³`.
//!
//! The Python tests compare every step with numpy itself over many seeds, spawn keys, pool
//! sizes and block sizes.

use crate::error::{Error, Result};
use rand_pcg::rand_core::RngCore;
use rand_pcg::Lcg128Xsl64;

const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;

/// numpy's default `pool_size`.
pub const DEFAULT_POOL_SIZE: usize = 4;

/// The words numpy makes of a non-negative integer: 32 bits at a time, least significant first;
/// 0 is one word 0 (numpy's `_int_to_uint32_array`).
pub fn int_words(mut n: u64) -> Vec<u32> {
    if n == 0 {
        return vec![0];
    }
    let mut out = Vec::new();
    while n > 0 {
        out.push(n as u32);
        n >>= 32;
    }
    out
}

fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut v = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    v = v.wrapping_mul(*hash_const);
    v ^ (v >> XSHIFT)
}

fn mix(x: u32, y: u32) -> u32 {
    let r = MIX_MULT_L.wrapping_mul(x).wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    r ^ (r >> XSHIFT)
}

/// numpy's `SeedSequence`: the mixed entropy pool of (entropy, spawn key).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SeedSequence {
    pub pool: Vec<u32>,
}

impl SeedSequence {
    /// The pool of `SeedSequence(entropy, spawn_key=spawn_key, pool_size=pool_size)`, given
    /// `entropy` and `spawn_key` already as numpy's 32-bit words (a spawn key of integers is the
    /// concatenation of each one's [`int_words`]). numpy asks `pool_size` ≥ 4, and so does this.
    pub fn new(entropy: &[u32], spawn_key: &[u32], pool_size: usize) -> Result<Self> {
        if pool_size < DEFAULT_POOL_SIZE {
            return Err(Error::invalid("pool_size", format!("must be at least 4, got {pool_size}")));
        }
        // numpy's get_assembled_entropy: the run entropy is zero-padded to the pool size when a
        // spawn key follows, so that (entropy, key) and a longer entropy never collide.
        let mut words = entropy.to_vec();
        if !spawn_key.is_empty() && words.len() < pool_size {
            words.resize(pool_size, 0);
        }
        words.extend_from_slice(spawn_key);
        let mut pool = vec![0u32; pool_size];
        let mut h = INIT_A;
        for (i, slot) in pool.iter_mut().enumerate() {
            *slot = hashmix(words.get(i).copied().unwrap_or(0), &mut h);
        }
        for src in 0..pool_size {
            for dst in 0..pool_size {
                if src != dst {
                    let v = hashmix(pool[src], &mut h);
                    pool[dst] = mix(pool[dst], v);
                }
            }
        }
        for &w in words.iter().skip(pool_size) {
            for slot in pool.iter_mut() {
                let v = hashmix(w, &mut h);
                *slot = mix(*slot, v);
            }
        }
        Ok(SeedSequence { pool })
    }

    /// `generate_state(n, uint32)`.
    pub fn generate_state_u32(&self, n: usize) -> Vec<u32> {
        let mut h = INIT_B;
        (0..n)
            .map(|i| {
                let mut v = self.pool[i % self.pool.len()] ^ h;
                h = h.wrapping_mul(MULT_B);
                v = v.wrapping_mul(h);
                v ^ (v >> XSHIFT)
            })
            .collect()
    }

    /// `generate_state(n, uint64)`: pairs of 32-bit words, the first one low (little-endian).
    pub fn generate_state_u64(&self, n: usize) -> Vec<u64> {
        self.generate_state_u32(2 * n).chunks_exact(2).map(|w| w[0] as u64 | (w[1] as u64) << 32).collect()
    }

    /// `numpy.random.PCG64(self)`.
    pub fn pcg64(&self) -> Pcg64 {
        let s = self.generate_state_u64(4);
        let state = (s[0] as u128) << 64 | s[1] as u128;
        let stream = (s[2] as u128) << 64 | s[3] as u128;
        Pcg64(Lcg128Xsl64::new(state, stream))
    }
}

/// numpy's `PCG64` bit generator.
#[derive(Debug, Clone)]
pub struct Pcg64(Lcg128Xsl64);

impl Pcg64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// `Generator.random()`: a double in [0, 1) from the top 53 bits.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// An axis-aligned λ box, as `opah.ShapeBox`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitMap {
    low: [f64; 3],
    span: [f64; 3],
    lo_in: [f64; 3],
    hi_in: [f64; 3],
}

fn next_toward(x: f64, y: f64) -> f64 {
    if x < y {
        x.next_up()
    } else if x > y {
        x.next_down()
    } else {
        y
    }
}

impl UnitMap {
    /// The map of `ShapeBox(low, high).from_unit`; every low < high, finite.
    pub fn new(low: [f64; 3], high: [f64; 3]) -> Self {
        let f = |g: &dyn Fn(usize) -> f64| [g(0), g(1), g(2)];
        UnitMap {
            low,
            span: f(&|i| high[i] - low[i]),
            lo_in: f(&|i| next_toward(low[i], high[i])),
            hi_in: f(&|i| next_toward(high[i], low[i])),
        }
    }

    /// low + u · (high − low), clipped one ulp inside the box (numpy's `clip`: max, then min).
    pub fn map(&self, u: [f64; 3]) -> [f64; 3] {
        let f = |i: usize| (self.low[i] + u[i] * self.span[i]).max(self.lo_in[i]).min(self.hi_in[i]);
        [f(0), f(1), f(2)]
    }
}

/// The uniform draws of one block: `u = Generator(PCG64(ss)).random((n, 6))`, row-major.
pub fn block_unit(ss: &SeedSequence, n: usize) -> Vec<[f64; 6]> {
    let mut g = ss.pcg64();
    (0..n).map(|_| std::array::from_fn(|_| g.next_f64())).collect()
}

/// The (λ, λ*) of one block, as `Stream.shapes`: `out[0]` the n rows λ, `out[1]` the n rows λ*.
pub fn block_shapes(ss: &SeedSequence, n: usize, map: &UnitMap) -> [Vec<[f64; 3]>; 2] {
    let mut g = ss.pcg64();
    let mut a = Vec::with_capacity(n);
    let mut b = Vec::with_capacity(n);
    for _ in 0..n {
        let u: [f64; 6] = std::array::from_fn(|_| g.next_f64());
        a.push(map.map([u[0], u[1], u[2]]));
        b.push(map.map([u[3], u[4], u[5]]));
    }
    [a, b]
}

/// The (λ, λ*) of many blocks, one after another: block (k, b, n) of `keys` draws from the
/// SeedSequence of `entropy` with spawn key `prefix` + words(k) + words(b), as
/// [`block_shapes`] does for it alone. Blocks are drawn in parallel.
pub fn batch_shapes(
    entropy: &[u32],
    prefix: &[u32],
    pool_size: usize,
    keys: &[(u64, u64, usize)],
    map: &UnitMap,
) -> Result<[Vec<[f64; 3]>; 2]> {
    use rayon::prelude::*;
    let parts: Vec<[Vec<[f64; 3]>; 2]> = keys
        .par_iter()
        .map(|&(k, b, n)| {
            let mut spawn = prefix.to_vec();
            spawn.extend(int_words(k));
            spawn.extend(int_words(b));
            Ok(block_shapes(&SeedSequence::new(entropy, &spawn, pool_size)?, n, map))
        })
        .collect::<Result<_>>()?;
    let mut out: [Vec<[f64; 3]>; 2] = Default::default();
    for [a, b] in parts {
        out[0].extend(a);
        out[1].extend(b);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batch_shapes_are_each_blocks_own() {
        let map = UnitMap::new([0.0; 3], [1.0; 3]);
        let keys = [(0, 0, 5), (7, 1, 3), (1 << 40, 2, 4)];
        let got = batch_shapes(&[42], &[], 4, &keys, &map).unwrap();
        let mut want: [Vec<[f64; 3]>; 2] = Default::default();
        for &(k, b, n) in &keys {
            let spawn = [int_words(k), int_words(b)].concat();
            let [x, y] = block_shapes(&SeedSequence::new(&[42], &spawn, 4).unwrap(), n, &map);
            want[0].extend(x);
            want[1].extend(y);
        }
        assert_eq!(got, want);
        assert_eq!(int_words(0), vec![0]);
        assert_eq!(int_words(1 << 40), vec![0, 256]);
    }

    // Values printed by numpy 2 (`SeedSequence(0).pool`, `.generate_state(4, np.uint64)`,
    // `PCG64(SeedSequence(0)).random_raw(2)`, `default_rng(0).random(2)`); the Python tests
    // compare against numpy itself on many more inputs.
    #[test]
    fn seed_zero_matches_numpy() {
        let ss = SeedSequence::new(&int_words(0), &[], DEFAULT_POOL_SIZE).unwrap();
        assert_eq!(ss.pool, vec![0xfe40_eb07, 0x4f36_3a36, 0x4eb2_009d, 0xc89a_7aa7]);
        let mut g = ss.pcg64();
        let u0 = g.next_f64();
        let u1 = g.next_f64();
        assert_eq!(u0, 0.636_961_687_321_454_3);
        assert_eq!(u1, 0.269_786_713_763_870_3);
    }

    #[test]
    fn small_pools_are_refused() {
        let e = SeedSequence::new(&[1], &[], 3).unwrap_err();
        assert!(e.to_string().contains("pool_size"), "{e}");
    }

    #[test]
    fn words_of_integers() {
        assert_eq!(int_words(0), vec![0]);
        assert_eq!(int_words(5), vec![5]);
        assert_eq!(int_words(1 << 32 | 7), vec![7, 1]);
    }

    #[test]
    fn map_stays_inside_and_is_affine() {
        let m = UnitMap::new([-2.0, -1.0, -1.0], [1.0, 2.0, 3.0]);
        assert_eq!(m.map([0.0, 0.0, 0.0]), [(-2.0f64).next_up(), (-1.0f64).next_up(), (-1.0f64).next_up()]);
        assert_eq!(m.map([0.5, 0.5, 0.25]), [-0.5, 0.5, 0.0]);
        let top = 1.0 - f64::EPSILON / 2.0;
        assert!(m.map([top, top, top]).iter().zip([1.0, 2.0, 3.0]).all(|(&x, h)| x < h));
    }
}
