//! Kinematics benchmarks: Gen3 FK, FK + Jacobian, and IK along a 500-point path
//! (target: ≤ 20 ms for the path). Run: `cargo bench --bench kinematics`.

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Matrix6xX;
use opah_core::ik::{solve_path, IkOptions, Orientation};
use opah_core::kinematics::{fk_jacobian_unchecked, fk_unchecked};
use opah_core::robot::{Chain, JointKind, JointSpec};

fn gen3() -> Chain {
    let c = JointKind::Continuous;
    let r = JointKind::Revolute;
    let rows: [(JointKind, [f64; 3], f64, f64); 8] = [
        (c, [0.0, 0.0, 0.15643], PI, 0.0),
        (r, [0.0, 0.005375, -0.12838], PI / 2.0, 2.2497),
        (c, [0.0, -0.21038, -0.006375], -PI / 2.0, 0.0),
        (r, [0.0, 0.006375, -0.21038], PI / 2.0, 2.5796),
        (c, [0.0, -0.20843, -0.006375], -PI / 2.0, 0.0),
        (r, [0.0, 0.00017505, -0.10593], PI / 2.0, 2.0996),
        (c, [0.0, -0.10593, -0.00017505], -PI / 2.0, 0.0),
        (JointKind::Fixed, [0.0, 0.0, -0.061525], PI, 0.0),
    ];
    let specs: Vec<JointSpec> = rows
        .iter()
        .map(|&(kind, xyz, roll, lim)| JointSpec {
            kind,
            xyz,
            rpy: [roll, 0.0, 0.0],
            axis: [0.0, 0.0, 1.0],
            lower: -lim,
            upper: lim,
        })
        .collect();
    Chain::new(&specs).expect("valid chain")
}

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
