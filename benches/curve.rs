//! Criterion benches of the curve core: one curve, and batch metrics over many λ samples, then
//! a roofline line.
//!
//! Inputs are seeded and fixed (the paper's Example 1 polygon r_4 and uniform λ in the paper's
//! box), so runs are comparable. `cargo bench --bench curve`; `cargo bench --bench curve -- batch_metrics`
//! for the batch groups only (all threads, and one thread; the default and the fast tier).
//!
//! The roofline line (printed last, whatever the filter): the square roots and divisions of the
//! integrands are the kernel's slowest operations, so this run measures the machine's own
//! vectorised sqrt and div throughput on one core (the same instruction sets as the kernel),
//! counts the kernel's sqrt and div per sample, and prints the rate they alone would allow and
//! the fraction of it the kernel reaches. It is an upper bound: where the divider shares a pipe
//! with the multiplies (AMD Zen 3), `benches/port_pressure.py` gives the tighter one.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use multiversion::multiversion;
use opah_core::cancel::Cancel;
use opah_core::curve::{batch_metrics_with, batch_work, AccuracyTier, Curve, Domain, Polygon};
use rand::{rngs::StdRng, Rng, SeedableRng};
use std::hint::black_box;
use std::time::Instant;

fn example1_r4() -> Polygon {
    Polygon::new(&[27.25, 9., 14., 22., 15., 12., 22., 14., 22., 37.25, 29., 29.], 3).expect("valid polygon")
}

fn paper_box_samples(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)])
        .collect()
}

fn run(polygon: &Polygon, shapes: &[[f64; 3]], tier: AccuracyTier) -> usize {
    batch_metrics_with(polygon, shapes, Domain::Nonnegative, tier, &Cancel::new()).expect("valid").len()
}

fn one_curve(c: &mut Criterion) {
    let curve = Curve::new(example1_r4(), [-1.2258, 0.2262, 0.3796], Domain::Nonnegative).expect("valid");
    let mut g = c.benchmark_group("one_curve");
    g.bench_function("point", |b| b.iter(|| curve.point(black_box(0.37))));
    g.bench_function("curvature", |b| b.iter(|| curve.curvature(black_box(0.37))));
    g.bench_function("length", |b| b.iter(|| black_box(&curve).length()));
    g.bench_function("metrics", |b| b.iter(|| black_box(&curve).metrics()));
    g.finish();
}

fn batch(c: &mut Criterion) {
    let polygon = example1_r4();
    let mut g = c.benchmark_group("batch_metrics");
    g.sample_size(10);
    for &n in &[10_000usize, 100_000] {
        let shapes = paper_box_samples(n, 7);
        g.throughput(Throughput::Elements(n as u64));
        g.bench_with_input(BenchmarkId::from_parameter(n), &shapes, |b, s| {
            b.iter(|| run(&polygon, s, AccuracyTier::Default))
        });
    }
    g.finish();
    // The same 100,000 samples on one thread: the per-core rate, without the scheduler's noise
    // on a shared machine (the output is bitwise the same at any thread count).
    let shapes = paper_box_samples(100_000, 7);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    let mut g = c.benchmark_group("batch_metrics_1thread");
    g.sample_size(10);
    g.throughput(Throughput::Elements(shapes.len() as u64));
    g.bench_with_input(BenchmarkId::from_parameter(shapes.len()), &shapes, |b, s| {
        b.iter(|| pool.install(|| run(&polygon, s, AccuracyTier::Default)))
    });
    g.finish();
    // The fast tier (looser tolerances, for ranking), on all threads.
    let mut g = c.benchmark_group("batch_metrics_fast");
    g.sample_size(10);
    g.throughput(Throughput::Elements(shapes.len() as u64));
    g.bench_with_input(BenchmarkId::from_parameter(shapes.len()), &shapes, |b, s| {
        b.iter(|| run(&polygon, s, AccuracyTier::Fast))
    });
    g.finish();
}

/// Lanes of the micro-benchmarks: 2 × 16 KiB, in L1 with the kernel's own working set.
const LANES: usize = 2048;

/// x ← √x + 1 on every lane, `reps` times: independent chains (no latency bound), values near
/// the fixed point 2.6, so the loop runs at the vector square-root unit's throughput.
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
fn sqrt_sweep(x: &mut [f64; LANES], reps: usize) {
    for _ in 0..reps {
        for v in x.iter_mut() {
            *v = v.sqrt() + 1.0;
        }
    }
}

/// x ← 1 / x + 1, as [`sqrt_sweep`] for the divider (fixed point 1.618).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma"))]
fn div_sweep(x: &mut [f64; LANES], reps: usize) {
    for _ in 0..reps {
        for v in x.iter_mut() {
            *v = 1.0 / *v + 1.0;
        }
    }
}

/// Median of `runs` timings of `f`, in seconds.
fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}

/// Operations per second of a sweep on one core (median of 9 runs of ~20 ms).
fn per_second(sweep: fn(&mut [f64; LANES], usize)) -> f64 {
    let mut x = [2.0; LANES];
    let reps = 2000;
    let s = median_seconds(9, || sweep(black_box(&mut x), reps));
    black_box(x);
    (LANES * reps) as f64 / s
}

fn roofline(_c: &mut Criterion) {
    let polygon = example1_r4();
    let shapes = paper_box_samples(100_000, 7);
    let sqrt_rate = per_second(sqrt_sweep);
    let div_rate = per_second(div_sweep);
    let threads = rayon::current_num_threads();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("thread pool");
    println!(
        "roofline: this machine's vectorised sqrt {:.0} M/s, div {:.0} M/s on one core (measured now)",
        sqrt_rate / 1e6,
        div_rate / 1e6
    );
    for tier in [AccuracyTier::Default, AccuracyTier::Fast] {
        let w = batch_work(&polygon, &shapes, tier);
        let (sq, dv) = (w.sqrt_per_sample(), w.div_per_sample());
        // sqrt and div share the one divider unit of a core, so their times add.
        let bound = 1.0 / (sq / sqrt_rate + dv / div_rate);
        let one =
            shapes.len() as f64 / median_seconds(5, || _ = pool.install(|| run(&polygon, &shapes, tier)));
        let all = shapes.len() as f64 / median_seconds(5, || _ = run(&polygon, &shapes, tier));
        println!(
            "roofline {tier:?}: {sq:.0} sqrt + {dv:.0} div per sample ({:.2} bending + {:.2} distance rules of 32 lanes) \
             -> sqrt/div bound {:.2} M samples/s per core; measured {:.2} M/s on 1 thread = {:.0} % of it, \
             {:.2} M/s on {threads} threads = {:.0} % of {threads}x",
            w.bending_rules_per_sample(),
            w.distance_rules_per_sample(),
            bound / 1e6,
            one / 1e6,
            100.0 * one / bound,
            all / 1e6,
            100.0 * all / (threads as f64 * bound),
        );
    }
}

criterion_group!(benches, one_curve, batch, roofline);
criterion_main!(benches);
