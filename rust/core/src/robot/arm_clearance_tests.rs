//! Tests of the whole-arm clearance against dense sampling of the motions.

use super::*;
use crate::geom::sub;
use crate::robot::gen3;
use crate::scene::obstacles::Obstacle;

/// A capsule along the first half of the Gen3 forearm (frame 4) and one at the wrist.
fn model() -> ArmModel {
    let caps = vec![
        LinkCapsule { frame: 4, a: [0.0, 0.0, -0.02], b: [0.0, -0.19, -0.006], radius: 0.048 },
        LinkCapsule { frame: 7, a: [0.0, 0.0, -0.036], b: [0.0, -0.054, -0.055], radius: 0.047 },
    ];
    ArmModel::new(gen3(), caps).unwrap()
}

const Q0: [f64; 7] = [0.0, 0.26, 3.0, -2.27, 0.0, 0.96, 1.5];
const Q1: [f64; 7] = [1.2, 0.6, 3.0, -1.5, 0.4, 0.5, 1.0];

fn sweep(m: usize) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..m).map(|i| i as f64 / (m - 1) as f64).collect();
    let q: Vec<f64> = t.iter().flat_map(|&s| (0..7).map(move |j| Q0[j] + s * (Q1[j] - Q0[j]))).collect();
    (t, q)
}

fn dense_min(m: &ArmModel, scene: &Scene, c: usize, n: usize) -> f64 {
    let (td, qd) = sweep(n);
    (0..td.len())
        .map(|i| {
            let (a, b) = m.capsule_at(c, &qd[i * 7..(i + 1) * 7]);
            scene.segment_signed_distance(&a, &b).value - m.capsules[c].radius
        })
        .fold(f64::INFINITY, f64::min)
}

fn run(
    m: &ArmModel,
    t: &[f64],
    q: &[f64],
    acc: Option<&[f64]>,
    scene: &Scene,
    mode: ArmMode,
) -> Vec<CapsuleClearance> {
    let motion = Motion { t, q, qdd_bound: acc };
    arm_clearance(m, &motion, scene, &SceneFrame::identity(), mode, default_max_evaluations(t.len())).unwrap()
}

/// Every point of a capsule moves no faster than the lever bound allows.
#[test]
fn lever_bounds_hold() {
    let m = model();
    let q = [0.3, -0.4, 1.1, 1.2, -0.7, 0.5, 0.2];
    let h = 1e-6;
    for c in 0..2 {
        let (a0, b0) = m.capsule_at(c, &q);
        for j in 0..7 {
            let mut qp = q;
            qp[j] += h;
            let (a1, b1) = m.capsule_at(c, &qp);
            let v = norm(&sub(&a1, &a0)).max(norm(&sub(&b1, &b0))) / h;
            assert!(v <= m.lever[c][j] * (1.0 + 1e-6), "capsule {c} joint {j}: {v} > {}", m.lever[c][j]);
        }
    }
}

/// Min mode against dense sampling of the interpolated motion.
#[test]
fn min_matches_dense_sampling() {
    let m = model();
    let (t, q) = sweep(11); // coarse samples: the continuous part does the work
    let scene = Scene::new(vec![
        Obstacle::Sphere { center: [0.2, 0.3, 0.5], radius: 0.05 },
        Obstacle::Point([0.45, 0.2, 0.3]),
    ])
    .unwrap();
    let tol = 1e-6;
    let got = run(&m, &t, &q, None, &scene, ArmMode::Min { tolerance: tol });
    for (c, r) in got.iter().enumerate() {
        let want = dense_min(&m, &scene, c, 20001);
        assert!(r.lower_bound <= want + 1e-12, "{c}: {} > {want}", r.lower_bound);
        assert!(r.distance - r.lower_bound <= tol + 1e-12);
        // Dense samples overestimate the minimum by at most half a step's motion (≈ 1e-4 m).
        assert!(r.distance <= want + tol && want - r.distance < 2e-4, "{c}: {} vs {want}", r.distance);
        assert!(r.distance < 0.3 && r.evaluations > 11 && !r.capped, "{c}: not a near miss: {}", r.distance);
    }
}

/// A ball the forearm passes through: the depth is measured (negative distance), margin 0
/// fails, and a margin-mode failure reports a measured distance, not a bound.
#[test]
fn penetration_is_negative_and_fails_margin_zero() {
    let m = model();
    let (t, q) = sweep(11);
    // A point on the forearm capsule's axis halfway through the motion, as a 1 cm ball.
    let qm: Vec<f64> = (0..7).map(|j| 0.5 * (Q0[j] + Q1[j])).collect();
    let (a, b) = m.capsule_at(0, &qm);
    let center = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])];
    let scene = Scene::new(vec![Obstacle::Sphere { center, radius: 0.01 }]).unwrap();
    let min = run(&m, &t, &q, None, &scene, ArmMode::Min { tolerance: 1e-7 });
    let want = dense_min(&m, &scene, 0, 20001);
    assert!((min[0].distance - (-0.048 - 0.01)).abs() < 1e-9, "{}", min[0].distance);
    assert!(min[0].lower_bound <= want + 1e-12 && (min[0].distance - want).abs() < 1e-6);
    let margin = run(&m, &t, &q, None, &scene, ArmMode::Margin { margin: 0.0 });
    assert_eq!(margin[0].valid, Some(false));
    assert!(margin[0].distance <= 0.0 && margin[0].lower_bound <= margin[0].distance);
    // The measured distance is a real configuration's: at its time the capsule is that far.
    let s = margin[0].time;
    let qs: Vec<f64> = (0..7).map(|j| Q0[j] + s * (Q1[j] - Q0[j])).collect();
    let (a, b) = m.capsule_at(0, &qs);
    let at = scene.segment_signed_distance(&a, &b).value - 0.048;
    assert!((at - margin[0].distance).abs() < 1e-12, "{at} vs {}", margin[0].distance);
}

/// Coarse samples with a large acceleration bound: the deviation term dominates, yet the
/// search ends quickly with a certified (loose) bound.
#[test]
fn coarse_samples_with_deviation_end() {
    let m = model();
    let (t, q) = sweep(6);
    let scene =
        Scene::new(vec![Obstacle::Point([0.45, 0.2, 0.3]), Obstacle::Point([0.2, 0.3, 0.5])]).unwrap();
    let acc = [8.6; 7];
    let got = run(&m, &t, &q, Some(&acc), &scene, ArmMode::Min { tolerance: 1e-6 });
    for (c, r) in got.iter().enumerate() {
        let want = dense_min(&m, &scene, c, 20001);
        assert!(r.lower_bound <= want && r.evaluations < 2000, "{c}: {r:?}");
    }
    let margin = run(&m, &t, &q, Some(&acc), &scene, ArmMode::Margin { margin: 0.0 });
    assert!(margin.iter().all(|r| r.evaluations < 2000));
}

/// The evaluation cap stops a search that would go on, with a certified bound and the flag.
#[test]
fn evaluation_cap_is_flagged_and_certified() {
    let m = model();
    let (t, q) = sweep(3);
    let scene = Scene::new(vec![Obstacle::Point([0.45, 0.2, 0.3])]).unwrap();
    let motion = Motion { t: &t, q: &q, qdd_bound: None };
    let r = arm_clearance(&m, &motion, &scene, &SceneFrame::identity(), ArmMode::Min { tolerance: 1e-9 }, 10)
        .unwrap();
    let want = dense_min(&m, &scene, 0, 20001);
    assert!(r[0].capped && r[0].evaluations <= 11 && r[0].lower_bound <= want);
}

#[test]
fn rejects_huge_joints_and_negative_margins() {
    let m = model();
    let (t, mut q) = sweep(3);
    let scene = Scene::new(vec![Obstacle::Point([0.45, 0.2, 0.3])]).unwrap();
    let frame = SceneFrame::identity();
    let margin = ArmMode::Margin { margin: -1e-3 };
    let motion = Motion { t: &t, q: &q, qdd_bound: None };
    assert_eq!(arm_clearance(&m, &motion, &scene, &frame, margin, 100).unwrap_err().arg(), "margin");
    q[8] = 1e300;
    let motion = Motion { t: &t, q: &q, qdd_bound: None };
    let e = arm_clearance(&m, &motion, &scene, &frame, ArmMode::Min { tolerance: 1e-4 }, 100).unwrap_err();
    assert!(e.to_string().contains("q[1, 1]"), "{e}");
}

/// Many samples: the runs of samples far from the obstacle are settled by their end samples'
/// distances, so a few samples are measured, yet the bound is ≤ the dense minimum and the
/// measured minimum within the tolerance of it; margin mode reports the earliest failure.
#[test]
fn many_samples_are_searched_not_all_measured() {
    let m = model();
    let n = 10_001;
    let (t, q) = sweep(n);
    let scene = Scene::new(vec![Obstacle::Point([0.45, 0.2, 0.3])]).unwrap();
    let tol = 1e-4;
    let got = run(&m, &t, &q, None, &scene, ArmMode::Min { tolerance: tol });
    for (c, r) in got.iter().enumerate() {
        let want = dense_min(&m, &scene, c, n); // the samples themselves
        assert!(r.lower_bound <= want + 1e-12 && r.distance <= want + tol, "{c}: {r:?} vs {want}");
        assert!(r.evaluations < n / 10, "{c}: {} evaluations of {n} samples", r.evaluations);
    }
    // Two separate obstacles the wrist passes: the failure reported is the earlier one in
    // time, whichever the search meets first.
    let (a0, _) = m.capsule_at(1, &q[2000 * 7..2001 * 7]);
    let (a1, _) = m.capsule_at(1, &q[8000 * 7..8001 * 7]);
    let scene = Scene::new(vec![Obstacle::Point(a1), Obstacle::Point(a0)]).unwrap();
    let r = run(&m, &t, &q, None, &scene, ArmMode::Margin { margin: 0.01 })[1];
    assert_eq!(r.valid, Some(false));
    assert!(r.distance < 0.01 && r.time < t[2000] + 1e-12 && r.obstacle == Some(1), "{r:?}");
    // No sample before the reported one fails (the dense check over the samples).
    let first_fail = (0..n)
        .find(|&i| {
            let (a, b) = m.capsule_at(1, &q[i * 7..(i + 1) * 7]);
            scene.segment_signed_distance(&a, &b).value - m.capsules[1].radius < 0.01
        })
        .unwrap();
    assert!(
        r.time <= t[first_fail] + 1e-12 && r.time >= t[first_fail.saturating_sub(1)],
        "{r:?} {first_fail}"
    );
}
