//! Criterion benches of the certified clearance: the paper's Example 1 (20 point obstacles,
//! margin 0.5) and a point cloud of 10^4 points, per batch of 10^4 shape samples.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use opah_core::curve::{Domain, Polygon};
use opah_core::scene::{batch_clearance, BatchOptions, Obstacle, Scene};
use rand::{rngs::StdRng, Rng, SeedableRng};

// Example 1 of the paper: start, goal and the 10 rows of inner control points.
const START: [f64; 3] = [27.25, 9.0, 14.0];
const GOAL: [f64; 3] = [37.25, 29.0, 29.0];
const ROWS: [[[f64; 3]; 2]; 10] = [
    [[31., 19., 18.], [17., 24., 14.]],
    [[17., 24., 21.], [27., 20., 18.]],
    [[27., 12., 23.], [18., 22., 17.]],
    [[22., 15., 12.], [22., 14., 22.]],
    [[23., 19., 18.], [23., 16., 16.]],
    [[15., 18., 25.], [9., 13., 12.]],
    [[21., 21., 28.], [11., 19., 7.]],
    [[20., 24., 11.], [14., 14., 26.]],
    [[13., 19., 9.], [24., 28., 15.]],
    [[10., 13., 4.], [13., 29., 24.]],
];

fn shapes(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| [rng.random_range(-2.0..1.0), rng.random_range(-1.0..2.0), rng.random_range(-1.0..2.999)])
        .collect()
}

fn bench(c: &mut Criterion) {
    let points: Vec<Obstacle> = ROWS.iter().flatten().map(|p| Obstacle::Point(*p)).collect();
    let scene = Scene::new(points.clone()).expect("valid points");
    let polygon = Polygon::from_points([START, ROWS[3][0], ROWS[3][1], GOAL], 3).expect("valid polygon");
    let s = shapes(10_000, 7);
    let opt = BatchOptions { margin: Some(0.5), domain: Domain::Paper, ..Default::default() };
    let mut g = c.benchmark_group("clearance");
    g.throughput(Throughput::Elements(s.len() as u64));
    g.bench_function("example1_r4_margin", |b| {
        b.iter(|| batch_clearance(&polygon, &s, &scene, opt).unwrap())
    });
    let exact = BatchOptions { margin: None, ..opt };
    g.bench_function("example1_r4_exact", |b| {
        b.iter(|| batch_clearance(&polygon, &s, &scene, exact).unwrap())
    });
    // 10^4 points on the walls of a room 1 unit around the polygons, plus the 20 points.
    let mut rng = StdRng::seed_from_u64(1);
    let (lo, hi) = ([8.0, 8.0, 3.0], [38.25, 30.0, 30.0]);
    let wall: Vec<[f64; 3]> = (0..10_000)
        .map(|_| {
            let mut p = [0.0; 3];
            for j in 0..3 {
                p[j] = rng.random_range(lo[j]..hi[j]);
            }
            let axis = rng.random_range(0..3);
            p[axis] = if rng.random_bool(0.5) { lo[axis] } else { hi[axis] };
            p
        })
        .collect();
    let mut with_cloud = points;
    with_cloud.push(Obstacle::PointCloud { points: wall });
    let cloud = Scene::new(with_cloud).expect("valid cloud");
    g.bench_function("cloud1e4_r4_margin", |b| {
        b.iter(|| batch_clearance(&polygon, &s, &cloud, opt).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
