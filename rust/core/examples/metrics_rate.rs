//! Times `batch_metrics` on one thread and prints the core clock and the cycles per sample.
//!
//! `cargo run --release -p opah-core --example metrics_rate -- [samples] [runs] [default|fast]`
//! (defaults 200000, 7, default). The samples are λ uniform in the paper's box on Example 1's
//! polygon r_4, as in `benches/curve.rs`. With `runs` = 0 it makes one batch and times
//! nothing but prints a hash of every result's bits (to check that a change is bitwise
//! neutral); that is the run `benches/port_pressure.py` counts under valgrind.
//!
//! The clock is measured, not read: a chain of dependent integer adds takes one cycle each on
//! any x86-64 core, so its rate is the core's clock at that moment (turbo included).

use opah_core::curve::{batch_metrics_with, AccuracyTier, Domain, Polygon};
use opah_core::Cancel;
use rand::{rngs::StdRng, Rng, SeedableRng};
use std::time::Instant;

/// The core clock in GHz: the best of 5 runs of 1.6·10⁹ dependent adds.
#[cfg(target_arch = "x86_64")]
fn clock_ghz() -> f64 {
    let n: u64 = 200_000_000;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let (mut x, mut k) = (0u64, n);
        let t = Instant::now();
        // SAFETY: register arithmetic and a loop on its own counter; no memory is touched.
        unsafe {
            std::arch::asm!(
                "2:", "add {x}, 1", "add {x}, 1", "add {x}, 1", "add {x}, 1",
                "add {x}, 1", "add {x}, 1", "add {x}, 1", "add {x}, 1", "dec {k}", "jnz 2b",
                x = inout(reg) x, k = inout(reg) k,
            );
        }
        std::hint::black_box((x, k));
        best = best.min(t.elapsed().as_secs_f64());
    }
    8.0 * n as f64 / best / 1e9
}

#[cfg(not(target_arch = "x86_64"))]
fn clock_ghz() -> f64 {
    f64::NAN
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(200_000, |s| s.parse().expect("samples: an integer"));
    let runs: usize = args.get(2).map_or(7, |s| s.parse().expect("runs: an integer"));
    let tier = match args.get(3).map(String::as_str) {
        None | Some("default") => AccuracyTier::Default,
        Some("fast") => AccuracyTier::Fast,
        Some(other) => panic!("tier: expected default or fast, got {other:?}"),
    };
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().expect("thread pool");
    let polygon = Polygon::new(&[27.25, 9., 14., 22., 15., 12., 22., 14., 22., 37.25, 29., 29.], 3)
        .expect("Example 1's r_4");
    let mut rng = StdRng::seed_from_u64(11);
    let shapes: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)])
        .filter(|l| l[0] > -2.0 && l[1] > -1.0 && l[2] > -1.0)
        .collect();
    let batch = || batch_metrics_with(&polygon, &shapes, Domain::Paper, tier, &Cancel::new()).expect("batch");
    if runs == 0 {
        // FNV-1a over the bits of every metric of every sample, in order.
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for m in batch() {
            for v in m.values() {
                for byte in v.to_bits().to_le_bytes() {
                    hash = (hash ^ u64::from(byte)).wrapping_mul(0x100_0000_01b3);
                }
            }
        }
        println!("{tier:?}: {} samples, hash of the results' bits {hash:016x}", shapes.len());
        return;
    }
    let ghz = clock_ghz();
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(batch());
            t.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let us = times[runs / 2] / shapes.len() as f64 * 1e6;
    println!(
        "{tier:?}: {} samples, median of {runs}: {us:.3} µs/sample ({:.3} M/s) on 1 thread; \
         clock {ghz:.2} GHz; {:.0} cycles/sample",
        shapes.len(),
        1.0 / us,
        us * ghz * 1e3
    );
}
