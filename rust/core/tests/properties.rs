//! Properties of the basis and the curve that hold exactly (up to rounding), on seeded random
//! polygons and shape parameters. Tolerances are a few ulps of the quantities' magnitude.

use opah_core::curve::{basis, batch_metrics, Curve, Domain, Polygon};
use opah_core::Error;
use rand::{rngs::StdRng, Rng, SeedableRng};

mod common;

use common::{random_polygon, random_shape};

const EPS: f64 = f64::EPSILON;

#[test]
fn basis_is_a_partition_of_unity_and_nonnegative_on_the_box() {
    let mut rng = StdRng::seed_from_u64(1);
    for _ in 0..20_000 {
        let s = random_shape(&mut rng);
        let t: f64 = rng.random_range(0.0..=1.0);
        let b = basis(t, &s);
        let sum: f64 = b.iter().sum();
        // Each b_i is O(1) and is computed with ~6 roundings: 16 ulps is ample.
        assert!((sum - 1.0).abs() <= 16.0 * EPS, "sum {sum} at t={t}, λ={s:?}");
        for bi in b {
            assert!(bi >= -4.0 * EPS, "negative basis {bi} at t={t}, λ={s:?}");
        }
    }
}

#[test]
fn basis_symmetry_and_bernstein_limit() {
    let mut rng = StdRng::seed_from_u64(2);
    for _ in 0..5_000 {
        let s = random_shape(&mut rng);
        let t: f64 = rng.random_range(0.0..=1.0);
        let b = basis(t, &s);
        let m = basis(1.0 - t, &[-s[2], -s[1], -s[0]]);
        for i in 0..4 {
            assert!((b[i] - m[3 - i]).abs() <= 16.0 * EPS, "symmetry b{i}");
        }
        let z = basis(t, &[0.0; 3]);
        let u = 1.0 - t;
        let bern = [u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t];
        for i in 0..4 {
            assert!((z[i] - bern[i]).abs() <= 4.0 * EPS);
        }
    }
}

#[test]
fn curve_matches_the_basis_sum_and_interpolates_the_ends() {
    let mut rng = StdRng::seed_from_u64(3);
    for scale in [1e-2, 1.0, 1e3] {
        for _ in 0..2_000 {
            let p = random_polygon(&mut rng, scale);
            let s = random_shape(&mut rng);
            let c = Curve::new(p.clone(), s, Domain::Nonnegative).expect("valid");
            let pts = p.points();
            let t: f64 = rng.random_range(0.0..=1.0);
            let b = basis(t, &s);
            let r = c.point(t).expect("t in range");
            for j in 0..3 {
                let direct: f64 = (0..4).map(|i| b[i] * pts[i][j]).sum();
                assert!((r[j] - direct).abs() <= 64.0 * EPS * scale, "{} vs {}", r[j], direct);
            }
            let r0 = c.point(0.0).expect("0");
            let r1 = c.point(1.0).expect("1");
            let d0 = c.derivative(0.0, 1).expect("0");
            let d1 = c.derivative(1.0, 1).expect("1");
            for j in 0..3 {
                assert_eq!(r0[j], pts[0][j]);
                assert!((r1[j] - pts[3][j]).abs() <= 16.0 * EPS * scale);
                let e0 = (3.0 + s[0]) * (pts[1][j] - pts[0][j]);
                let e1 = (3.0 - s[2]) * (pts[3][j] - pts[2][j]);
                assert!((d0[j] - e0).abs() <= 32.0 * EPS * scale);
                assert!((d1[j] - e1).abs() <= 64.0 * EPS * scale);
            }
        }
    }
}

#[test]
fn curve_is_affine_in_the_shape_parameters() {
    let mut rng = StdRng::seed_from_u64(4);
    for _ in 0..2_000 {
        let p = random_polygon(&mut rng, 10.0);
        let (a, b) = (random_shape(&mut rng), random_shape(&mut rng));
        let w: f64 = rng.random_range(0.0..=1.0);
        let mix = [0, 1, 2].map(|k| (1.0 - w) * a[k] + w * b[k]);
        let ca = Curve::new(p.clone(), a, Domain::Any).expect("a");
        let cb = Curve::new(p.clone(), b, Domain::Any).expect("b");
        let cm = Curve::new(p, mix, Domain::Any).expect("mix");
        let t: f64 = rng.random_range(0.0..=1.0);
        let (ra, rb, rm) = (ca.point(t).unwrap(), cb.point(t).unwrap(), cm.point(t).unwrap());
        for j in 0..3 {
            let lin = (1.0 - w) * ra[j] + w * rb[j];
            assert!((rm[j] - lin).abs() <= 1e-13 * 10.0, "affine identity");
        }
    }
}

#[test]
fn derivatives_match_central_differences() {
    let mut rng = StdRng::seed_from_u64(5);
    for _ in 0..500 {
        let p = random_polygon(&mut rng, 1.0);
        let c = Curve::new(p, random_shape(&mut rng), Domain::Nonnegative).expect("valid");
        let t: f64 = rng.random_range(0.05..0.95);
        let h = 1e-5;
        for order in 1..=4 {
            let d = c.derivative(t, order).unwrap();
            // Central difference of the (order-1)-th derivative (the points for order 1): error
            // O(h²·|r^(order+2)|) + rounding O(eps/h); both ≤ 1e-7 here.
            let lower =
                |x: f64| if order == 1 { c.point(x).unwrap() } else { c.derivative(x, order - 1).unwrap() };
            let (a, b) = (lower(t + h), lower(t - h));
            for j in 0..3 {
                let fd = (a[j] - b[j]) / (2.0 * h);
                assert!((d[j] - fd).abs() <= 1e-6 * (1.0 + d[j].abs()), "order {order}: {} vs {fd}", d[j]);
            }
        }
    }
}

#[test]
fn jerk_energy_is_the_quadratic_form_of_the_jerk_matrix() {
    let mut rng = StdRng::seed_from_u64(6);
    for _ in 0..500 {
        let p = random_polygon(&mut rng, 5.0);
        let s = random_shape(&mut rng);
        let m = p.jerk_matrix();
        let x = [1.0, s[0], s[1], s[2]];
        let q: f64 = (0..4).map(|i| (0..4).map(|j| x[i] * m[i][j] * x[j]).sum::<f64>()).sum();
        let c = Curve::new(p, s, Domain::Nonnegative).unwrap();
        let e = c.jerk_energy();
        assert!((q - e).abs() <= 1e-12 * e.abs().max(1.0), "{q} vs {e}");
    }
}

#[test]
fn batch_metrics_equal_single_curve_metrics_and_are_thread_independent() {
    let mut rng = StdRng::seed_from_u64(7);
    let p = random_polygon(&mut rng, 20.0);
    let shapes: Vec<[f64; 3]> = (0..3000).map(|_| random_shape(&mut rng)).collect();
    let a = batch_metrics(&p, &shapes, Domain::Nonnegative).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let b = pool.install(|| batch_metrics(&p, &shapes, Domain::Nonnegative).unwrap());
    assert_eq!(a, b, "same input, another thread count: bitwise the same");
    for (m, s) in a.iter().zip(&shapes).take(300) {
        let single = Curve::new(p.clone(), *s, Domain::Nonnegative).unwrap().metrics();
        assert!(((m.length - single.length) / single.length).abs() <= 1e-10);
        assert_eq!(m.jerk_energy, single.jerk_energy);
    }
}

#[test]
fn bad_input_is_named() {
    let ok = [0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.];
    assert!(matches!(Polygon::new(&ok[..9], 3), Err(Error::Shape { .. })));
    let mut nan = ok;
    nan[4] = f64::NAN;
    let e = Polygon::new(&nan, 3).unwrap_err();
    assert!(matches!(e, Error::NonFinite { .. }) && e.to_string().contains("control_points[1, 1]"), "{e}");
    let same = [1.0; 12];
    assert!(matches!(Polygon::new(&same, 3), Err(Error::Degenerate { .. })));
    let closed = [0., 0., 0., 1., 1., 0., 2., 1., 0., 0., 0., 0.];
    assert!(matches!(Polygon::new(&closed, 3), Err(Error::Degenerate { .. })));
    let p = Polygon::new(&ok, 3).unwrap();
    let e = Curve::new(p.clone(), [0.0, 2.5, 0.0], Domain::Nonnegative).unwrap_err();
    assert!(matches!(e, Error::Domain { .. }) && e.to_string().contains("λ2"), "{e}");
    assert!(Curve::new(p.clone(), [0.0, 2.5, 0.0], Domain::Any).is_ok());
    assert!(matches!(
        Curve::new(p.clone(), [f64::INFINITY, 0.0, 0.0], Domain::Any),
        Err(Error::NonFinite { .. })
    ));
    let e = batch_metrics(&p, &[[0.0; 3], [0.0, 0.0, 3.0]], Domain::Nonnegative).unwrap_err();
    assert!(e.to_string().contains("row 1"), "{e}");
    let c = Curve::new(p, [0.0; 3], Domain::Nonnegative).unwrap();
    assert!(matches!(c.point(1.5), Err(Error::Invalid { .. })));
    assert!(matches!(c.derivative(0.5, 5), Err(Error::Invalid { .. })));
    assert!(matches!(c.parameter_at_length(-1.0), Err(Error::Invalid { .. })));
}

#[test]
fn parameter_at_length_inverts_arc_length() {
    let mut rng = StdRng::seed_from_u64(8);
    for _ in 0..200 {
        let c =
            Curve::new(random_polygon(&mut rng, 3.0), random_shape(&mut rng), Domain::Nonnegative).unwrap();
        let l = c.length();
        let s = rng.random_range(0.0..=l);
        let t = c.parameter_at_length(s).unwrap();
        assert!((c.arc_length(t).unwrap() - s).abs() <= 1e-12 * l);
    }
}
