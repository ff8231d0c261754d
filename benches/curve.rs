//! Criterion benches of the curve core: one curve, and batch metrics over many λ samples.
//!
//! Inputs are seeded and fixed (the paper's Example 1 polygon r_4 and uniform λ in the paper's
//! box), so runs are comparable. `cargo bench --bench curve`; `cargo bench --bench curve -- batch_metrics`
//! for the batch groups only (all threads, and one thread).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use opah_core::curve::Curve;
use opah_core::metrics::batch_metrics;
use opah_core::polygon::Polygon;
use opah_core::shape::Domain;
use rand::{rngs::StdRng, Rng, SeedableRng};
use std::hint::black_box;

fn example1_r4() -> Polygon {
    Polygon::new(&[27.25, 9., 14., 22., 15., 12., 22., 14., 22., 37.25, 29., 29.], 3).expect("valid polygon")
}

fn paper_box_samples(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..3.0)])
        .collect()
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
            b.iter(|| batch_metrics(&polygon, s, Domain::Nonnegative).expect("valid"))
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
        b.iter(|| pool.install(|| batch_metrics(&polygon, s, Domain::Nonnegative).expect("valid")))
    });
    g.finish();
}

criterion_group!(benches, one_curve, batch);
criterion_main!(benches);
