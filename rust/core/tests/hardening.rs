//! Bounded work and memory for every input, finite outputs, certified answers at any
//! offset and scale. Each input that once crashed or hung is a test here (they used to abort
//! with a 4 GiB allocation or run for minutes), and proptests check the certificate against a
//! dense-sampling reference on far-offset, multi-scale curves.

use opah_core::curve::{batch_metrics, Curve, Domain, Polygon};
use opah_core::scene::{
    batch_clearance, margin_check, min_distance, BatchOptions, Obstacle, Scene, Workspace, MAX_PIECES,
};
use opah_core::Error;
use proptest::prelude::*;

mod common;

use common::{dense_min, norm, offset, point_at, README};

/// The certificate: lower ≤ truth ≤ distance ≤ truth + tolerance, with the dense minimum as
/// the (upper-bound) stand-in for the truth; `slop` covers its rounding at this magnitude.
fn assert_certified(c: &opah_core::scene::Clearance, want: f64, slop: f64) {
    assert!(c.distance.is_finite() && c.lower_bound.is_finite() && c.tolerance.is_finite());
    assert!(c.lower_bound <= want + slop, "lower {} > dense {want}", c.lower_bound);
    assert!(
        c.distance <= want + c.tolerance + slop,
        "distance {} > dense {want} + {}",
        c.distance,
        c.tolerance
    );
    assert!(c.distance - c.lower_bound <= c.tolerance * (1.0 + 1e-12), "{c:?}");
}

#[test]
fn tiny_tolerance_is_raised_to_what_float64_certifies() {
    // Was: tolerance=1e-13 on the README's curve split to depth 60 and aborted on a 4 GiB
    // allocation, while 1e-12 returned at once.
    let p = Polygon::new(&README, 3).unwrap();
    let c = p.coefficients(&[0.5, -0.2, 1.0]);
    let scene = Scene::new(vec![Obstacle::Point([2.0, 3.0, 0.0])]).unwrap();
    for tol in [1e-13, 1e-15, 1e-300] {
        let mut ws = Workspace::new();
        let got = min_distance(&c, &scene, tol, &mut ws).unwrap();
        assert!(got.tolerance >= tol && got.tolerance < 1e-11 && !got.capped, "{got:?}");
        assert_certified(&got, dense_min(&c, &|q| norm(&[q[0] - 2.0, q[1] - 3.0, q[2]])), 1e-14);
        assert!(ws.buffer_capacity() < 10_000, "buffer grew to {}", ws.buffer_capacity());
    }
}

#[test]
fn far_from_the_origin() {
    // Was: one curve at 7.5e5, or a 10-unit scene 1e6 from the origin, aborted.
    for o in [7.5e5, 1e6, 1e9, 1e12] {
        let flat = offset(&README, [o, -o, 0.5 * o]);
        let p = Polygon::new(&flat, 3).unwrap();
        let c = p.coefficients(&[0.5, -0.2, 1.0]);
        let at = [2.0 + o, 3.0 - o, 0.5 * o];
        let scene = Scene::new(vec![
            Obstacle::Point(at),
            Obstacle::Sphere { center: [o + 3.0, -o - 1.0, 0.5 * o], radius: 0.25 },
        ])
        .unwrap();
        let mut ws = Workspace::new();
        let got = min_distance(&c, &scene, 1e-9 * p.scale(), &mut ws).unwrap();
        let want = dense_min(&c, &|q| {
            let d0 = norm(&[q[0] - at[0], q[1] - at[1], q[2] - at[2]]);
            let d1 = norm(&[q[0] - o - 3.0, q[1] + o + 1.0, q[2] - 0.5 * o]) - 0.25;
            d0.min(d1.max(0.0))
        });
        // The tolerance reported covers float64's resolution at |x| ≈ o: a few ulps of o (the
        // floor, 4 × the curve's slack, and the allowance for the search's own rounding).
        assert!(got.tolerance <= 1e-9 * p.scale() + 64.0 * f64::EPSILON * 5.0 * o, "{o}: {got:?}");
        assert_certified(&got, want, 8.0 * f64::EPSILON * o);
        // The batch margin check agrees with the minimum (valid iff clearance ≥ margin).
        for m in [0.5 * want, 2.0 * want] {
            let opt = BatchOptions { margin: Some(m), ..Default::default() };
            let v = batch_clearance(&p, &[[0.5, -0.2, 1.0]], &scene, opt).unwrap()[0];
            assert_eq!(v >= m, m < got.lower_bound, "{o} {m} {v} {got:?}");
        }
    }
}

#[test]
fn large_shape_parameters_are_bounded_work_or_an_error() {
    // Was: λ ≈ 1e6 took 1.8 s for one exact clearance and a λ box of ±1e6..±1e150 hung the
    // planner; λ = 1e200 returned NaN jerk and distance objectives.
    let p = Polygon::new(&README, 3).unwrap();
    let scene = Scene::new(vec![Obstacle::Point([2.0, 3.0, 0.0])]).unwrap();
    for lam in [1e6, 1e12, 1e20] {
        let s = [lam, -lam, lam];
        let c = p.coefficients(&s);
        let got = min_distance(&c, &scene, 1e-9 * p.scale(), &mut Workspace::new()).unwrap();
        assert!(!got.capped, "{lam}: {got:?}");
        assert_certified(&got, dense_min(&c, &|q| norm(&[q[0] - 2.0, q[1] - 3.0, q[2]])), 1e-9 * lam);
        let m = &batch_metrics(&p, &[s], Domain::Any).unwrap()[0];
        for v in m.values() {
            assert!(v.is_finite(), "{lam}: {m:?}");
        }
    }
    for lam in [1e21, 1e150, 1e300] {
        let e = batch_metrics(&p, &[[lam, 0.0, 0.0]], Domain::Any).unwrap_err();
        assert!(matches!(e, Error::Domain { .. }) && e.to_string().contains("overflow"), "{e}");
        let e = batch_clearance(
            &p,
            &[[0.0, lam, 0.0]],
            &scene,
            BatchOptions { domain: Domain::Any, ..Default::default() },
        );
        assert!(e.unwrap_err().to_string().contains("λ2"));
    }
}

#[test]
fn huge_coordinates_and_radii_are_clear_errors() {
    // Was: a sphere of radius ≥ 1e155 overflowed the norm to an infinite clearance.
    let e = Scene::new(vec![Obstacle::Sphere { center: [0.0; 3], radius: 1e155 }]).unwrap_err();
    assert!(e.to_string().contains("obstacles[0].radius") && e.to_string().contains("overflow"), "{e}");
    let e = Scene::new(vec![Obstacle::Point([1e60, 0.0, 0.0])]).unwrap_err();
    assert!(e.to_string().contains("at"), "{e}");
    let e = Polygon::new(&offset(&README, [1e51, 0.0, 0.0]), 3).unwrap_err();
    assert!(e.to_string().contains("control_points"), "{e}");
    // Within the limits, a sphere holding the whole curve gives 0, never inf.
    let p = Polygon::new(&README, 3).unwrap();
    for r in [1e10, 1e30, 1e50] {
        let scene = Scene::new(vec![Obstacle::Sphere { center: [r, 0.0, 0.0], radius: r }]).unwrap();
        let got = min_distance(&p.coefficients(&[0.0; 3]), &scene, 1e-9, &mut Workspace::new()).unwrap();
        assert_eq!(got.distance, 0.0, "{r}");
        let v = batch_clearance(
            &p,
            &[[0.0; 3]],
            &scene,
            BatchOptions { margin: Some(0.1), ..Default::default() },
        )
        .unwrap();
        assert!(v[0] < 0.1);
    }
}

fn cube(h: f64) -> Obstacle {
    let v = |x: f64, y: f64, z: f64| [x * h, y * h, z * h];
    let vertices = vec![
        v(-1., -1., -1.),
        v(1., -1., -1.),
        v(1., 1., -1.),
        v(-1., 1., -1.),
        v(-1., -1., 1.),
        v(1., -1., 1.),
        v(1., 1., 1.),
        v(-1., 1., 1.),
    ];
    let faces = vec![
        [0, 2, 1],
        [0, 3, 2],
        [4, 5, 6],
        [4, 6, 7],
        [0, 1, 5],
        [0, 5, 4],
        [1, 2, 6],
        [1, 6, 5],
        [2, 3, 7],
        [2, 7, 6],
        [3, 0, 4],
        [3, 4, 7],
    ];
    Obstacle::Mesh { vertices, faces, solid: true }
}

#[test]
fn inside_a_solid_mesh_the_distance_is_zero() {
    // Was: a curve ending inside a solid mesh got a negative clearance.
    let scene = Scene::new(vec![cube(1.0)]).unwrap();
    let p = Polygon::new(&[-5., 0.1, 0.2, -3., 1., 0., -1., 1., 0., 0., 0.1, 0.1], 3).unwrap();
    let got = min_distance(&p.coefficients(&[0.0; 3]), &scene, 1e-12, &mut Workspace::new()).unwrap();
    assert_eq!(got.distance, 0.0, "{got:?}");
    assert_eq!(got.lower_bound, 0.0);
    let inner = Polygon::new(&[-0.3, 0., 0., -0.1, 0.2, 0., 0.1, 0.2, 0., 0.3, 0., 0.], 3).unwrap();
    let v = batch_clearance(&inner, &[[0.0; 3]], &scene, BatchOptions::default()).unwrap();
    assert_eq!(v[0], 0.0);
}

#[test]
fn the_work_cap_returns_a_certified_flagged_bound() {
    // Many nearly equidistant obstacles and a tolerance at the floor: a small cap stops the
    // subdivision early; the lower bound must still be certified and the gap reported.
    let p = Polygon::new(&[0., 0., 0., 1., 0., 0., 2., 0., 0., 3., 0., 0.], 3).unwrap();
    let c = p.coefficients(&[0.0; 3]);
    let pts: Vec<[f64; 3]> = (0..200)
        .map(|i| {
            let a = i as f64 * 2.399_963;
            [3.0 * (i as f64 + 0.5) / 200.0, a.cos(), a.sin()]
        })
        .collect();
    let scene = Scene::new(vec![Obstacle::PointCloud { points: pts.clone() }]).unwrap();
    let want = dense_min(&c, &|q| {
        pts.iter().map(|a| norm(&[q[0] - a[0], q[1] - a[1], q[2] - a[2]])).fold(f64::INFINITY, f64::min)
    });
    let mut capped = 0;
    for cap in [1, 2, 4, 8, 16, 64] {
        let got = min_distance(&c, &scene, 1e-15, &mut Workspace::with_max_pieces(cap)).unwrap();
        assert!(got.capped || cap > 2, "{cap}: {got:?}");
        capped += got.capped as usize;
        assert_certified(&got, want, 1e-14);
        // Capped in the margin check: "valid" only with a certified bound ≥ the threshold.
        for thr in [want - 1e-9, want + 1e-9] {
            let m = margin_check(&c, &scene, thr, 1e-15, &mut Workspace::with_max_pieces(cap)).unwrap();
            assert!(!m.valid || (m.value >= thr && thr <= want), "{cap} {thr}: {m:?}");
            assert!(m.valid || m.value < thr);
        }
    }
    assert!(capped >= 2);
    let full = min_distance(&c, &scene, 1e-12, &mut Workspace::new()).unwrap();
    assert!(!full.capped && (full.distance - want).abs() <= 1e-12 + 1e-14, "{full:?} {want}");
    const { assert!(MAX_PIECES >= 1 << 12) };
}

#[test]
fn outputs_are_finite_for_valid_input() {
    let p = Polygon::new(&README, 3).unwrap();
    let c = Curve::new(p.clone(), [1e20, 1e20, -1e20], Domain::Any).unwrap();
    assert!(c.length().is_finite() && c.jerk_energy().is_finite());
    assert!(c.curvature(0.5).unwrap().is_finite() && c.torsion(0.5).unwrap().is_finite());
}

fn polygon_strategy() -> impl Strategy<Value = (Vec<f64>, f64, f64)> {
    // Control points of size ~10^s, moved 10^k (both signs) from the origin.
    (prop::collection::vec(-1.0f64..1.0, 12), -2i32..=5, 0i32..=8, prop::bool::ANY).prop_map(
        |(v, s, k, neg)| {
            let scale = 10f64.powi(s);
            let o = if neg { -10f64.powi(k) } else { 10f64.powi(k) };
            (v, scale, o)
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Far-offset, multi-scale curves against points and spheres placed 1e-9..1e-1 × size from
    /// the curve: certified against the dense-sampling reference, finite, bounded work.
    #[test]
    fn certified_at_any_offset_and_scale(
        (v, scale, o) in polygon_strategy(),
        lam in prop::array::uniform3(-3.0f64..3.0),
        t0 in 0.0f64..1.0,
        dir in prop::array::uniform3(-1.0f64..1.0),
        gap_exp in -9i32..=-1,
        radius_frac in 0.0f64..0.5,
    ) {
        let mut flat = [0.0; 12];
        for (i, x) in flat.iter_mut().enumerate() {
            *x = o + scale * v[i];
        }
        let p = match Polygon::new(&flat, 3) { Ok(p) => p, Err(_) => return Ok(()) };
        let c = p.coefficients(&lam);
        let size = p.scale();
        let q = point_at(&c, t0);
        let dn = norm(&dir).max(1e-3);
        let gap = size * 10f64.powi(gap_exp);
        let r = radius_frac * size;
        let center = [q[0] + dir[0] / dn * (gap + r), q[1] + dir[1] / dn * (gap + r), q[2] + dir[2] / dn * (gap + r)];
        let obs = if r > 0.0 {
            Obstacle::Sphere { center, radius: r }
        } else {
            Obstacle::Point(center)
        };
        let scene = Scene::new(vec![obs]).unwrap();
        let mut ws = Workspace::new();
        let got = min_distance(&c, &scene, 1e-9 * size, &mut ws).unwrap();
        let want = dense_min(&c, &|x| (norm(&[x[0] - center[0], x[1] - center[1], x[2] - center[2]]) - r).max(0.0));
        let slop = 16.0 * f64::EPSILON * (o.abs() + 10.0 * size);
        assert_certified(&got, want, slop);
        prop_assert!(!got.capped);
        prop_assert!(got.tolerance <= 1e-9 * size + 1e-13 * (o.abs() + 10.0 * size));
        prop_assert!(ws.buffer_capacity() < 100_000);
        // The margin pass never reports a false "clear".
        let m = 0.5 * want;
        let opt = BatchOptions { margin: Some(m), domain: Domain::Any, ..Default::default() };
        let val = batch_clearance(&p, &[lam], &scene, opt).unwrap()[0];
        prop_assert!(val.is_finite());
        if val >= m {
            prop_assert!(val <= want + slop);
        }
    }

    /// Any finite λ within the limit gives finite metrics; beyond it, a domain error.
    #[test]
    fn metrics_finite_or_an_error(exp in 0i32..=40, sign in prop::array::uniform3(prop::bool::ANY), (v, scale, o) in polygon_strategy()) {
        let mut flat = [0.0; 12];
        for (i, x) in flat.iter_mut().enumerate() {
            *x = o + scale * v[i];
        }
        let p = match Polygon::new(&flat, 3) { Ok(p) => p, Err(_) => return Ok(()) };
        let mag = 10f64.powi(exp);
        let s = [if sign[0] { mag } else { -mag }, if sign[1] { mag } else { -mag }, if sign[2] { mag } else { -mag }];
        match batch_metrics(&p, &[s], Domain::Any) {
            Ok(m) => {
                prop_assert!(exp <= 20);
                let m = &m[0];
                for x in m.values() {
                    prop_assert!(x.is_finite(), "{:?}", m);
                }
            }
            Err(e) => prop_assert!(exp > 20, "{}", e),
        }
    }
}
