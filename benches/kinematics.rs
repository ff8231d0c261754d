//! Kinematics benchmarks: Gen3 FK, FK + Jacobian, and IK along a 500-point path
//! (target: ≤ 20 ms for the path). Run: `cargo bench --bench kinematics`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Matrix6xX;
use opah_core::robot::{fk_jacobian_unchecked, fk_unchecked, solve_path, IkOptions, Orientation};
use opah_core::robot::{Chain, JointKind, JointSpec};

// The Gen3 chain from the shipped URDF, the same reader as the core's tests.
#[path = "../rust/core/src/robot/gen3_urdf.rs"]
mod gen3_urdf;
use gen3_urdf::gen3;

/// A 500-point cubic Bézier in front of the arm (about the size of the paper's Example 1 at cm).
fn path() -> Vec<[f64; 3]> {
    let p = [[0.47, -0.10, 0.17], [0.52, 0.10, 0.40], [0.34, 0.05, 0.21], [0.57, 0.10, 0.32]];
    (0..500)
        .map(|k| {
            let t = k as f64 / 499.0;
            let b = [(1.0 - t).powi(3), 3.0 * (1.0 - t).powi(2) * t, 3.0 * (1.0 - t) * t * t, t.powi(3)];
            let mut x = [0.0; 3];
            for (bi, pi) in b.iter().zip(&p) {
                for d in 0..3 {
                    x[d] += bi * pi[d];
                }
            }
            x
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let chain = gen3();
    let home: Vec<f64> =
        [0.0, 15.0, 180.0, -130.0, 0.0, 55.0, 90.0].iter().map(|d: &f64| d.to_radians()).collect();
    c.bench_function("gen3_fk", |b| b.iter(|| fk_unchecked(&chain, black_box(&home))));
    let mut jac = Matrix6xX::zeros(7);
    c.bench_function("gen3_fk_jacobian", |b| {
        b.iter(|| fk_jacobian_unchecked(&chain, black_box(&home), &mut jac))
    });
    let pts = path();
    let opts = IkOptions::default();
    let sol = solve_path(&chain, &pts, &Orientation::Free, &home, &opts).expect("valid input");
    assert!(sol.failure.is_none(), "{:?}", sol.failure);
    c.bench_function("gen3_ik_path_500", |b| {
        b.iter(|| solve_path(&chain, black_box(&pts), &Orientation::Free, &home, &opts).expect("valid input"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
