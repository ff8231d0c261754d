//! A control polygon P0..P3 and the affine-in-λ structure of its curves.
//!
//! r(t; λ) = CBC(t) + λ1 t(1-t)³ (P1-P0) + (3/2) λ2 t²(1-t)² (P2-P1) + λ3 t³(1-t) (P3-P2)
//!
//! is a polynomial of degree 4 in t whose power-form coefficients are affine in λ. A
//! [`Polygon`] keeps the λ-free part and the three λ parts, so the coefficients of one sample
//! cost 3 multiply-adds each (docs/design.md §1).

use crate::error::{check_coordinates, Error, Result};
use crate::geom::{dot, norm, sub, V3};

/// Power-form coefficients c_0..c_4 of a curve, r(t) = Σ c_k t^k, always stored in 3-D
/// (a 2-D polygon has z = 0 throughout).
pub type Coefficients = [V3; 5];

/// A validated control polygon with its affine decomposition.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    points: [[f64; 3]; 4],
    dim: usize,
    base: Coefficients,
    terms: [Coefficients; 3],
    scale: f64,
}

impl Polygon {
    /// Builds a polygon from 4 points of dimension `dim` (2 or 3), given row-major.
    ///
    /// # Arguments
    /// * `flat` - 4 × `dim` coordinates, row-major.
    /// * `dim` - 2 or 3.
    ///
    /// # Errors
    /// Wrong length, NaN/inf, P0 = P3 (which includes all points equal).
    ///
    /// # Example
    /// ```
    /// use opah_core::curve::Polygon;
    /// let p = Polygon::new(&[0., 0., 0., 1., 1., 0., 2., 1., 0., 3., 0., 0.], 3).unwrap();
    /// assert_eq!(p.points()[3], [3., 0., 0.]);
    /// assert!(Polygon::new(&[0., 0., 1., 1., 2., 2., 0., 0.], 2).is_err()); // P0 = P3
    /// ```
    pub fn new(flat: &[f64], dim: usize) -> Result<Self> {
        if !(dim == 2 || dim == 3) || flat.len() != 4 * dim {
            return Err(Error::shape(
                "control_points",
                "(4, 3) or (4, 2)",
                format!("{} values in rows of {dim}", flat.len()),
            ));
        }
        check_coordinates("control_points", flat, dim)?;
        let mut points = [[0.0; 3]; 4];
        for (i, p) in points.iter_mut().enumerate() {
            p[..dim].copy_from_slice(&flat[i * dim..(i + 1) * dim]);
        }
        Self::from_points(points, dim)
    }

    /// Builds a polygon from 3-D points (z = 0 for a 2-D polygon).
    pub fn from_points(points: [[f64; 3]; 4], dim: usize) -> Result<Self> {
        check_coordinates("control_points", points.as_flattened(), 3)?;
        let mut scale: f64 = 0.0;
        for a in &points {
            for c in &points {
                scale = scale.max(norm(&sub(a, c)));
            }
        }
        if scale == 0.0 {
            return Err(Error::degenerate(
                "control_points",
                "all four control points are equal: the curve is a single point",
            ));
        }
        // P0 = P3 up to rounding, relative to the polygon's size: the path goes nowhere.
        if norm(&sub(&points[3], &points[0])) <= 1e-12 * scale {
            return Err(Error::degenerate(
                "control_points",
                "the start P0 and the goal P3 coincide: the path goes nowhere",
            ));
        }
        let [p0, p1, p2, p3] = points;
        let mut base = [[0.0; 3]; 5];
        let mut terms = [[[0.0; 3]; 5]; 3];
        for j in 0..3 {
            // Classical cubic (Bernstein) in power form.
            base[0][j] = p0[j];
            base[1][j] = 3.0 * (p1[j] - p0[j]);
            base[2][j] = 3.0 * (p0[j] - 2.0 * p1[j] + p2[j]);
            base[3][j] = (p3[j] - p0[j]) + 3.0 * (p1[j] - p2[j]);
            let e1 = p1[j] - p0[j];
            let e2 = p2[j] - p1[j];
            let e3 = p3[j] - p2[j];
            // λ1: t(1-t)³ = t - 3t² + 3t³ - t⁴
            terms[0][1][j] = e1;
            terms[0][2][j] = -3.0 * e1;
            terms[0][3][j] = 3.0 * e1;
            terms[0][4][j] = -e1;
            // λ2: (3/2) t²(1-t)² = (3/2)(t² - 2t³ + t⁴)
            terms[1][2][j] = 1.5 * e2;
            terms[1][3][j] = -3.0 * e2;
            terms[1][4][j] = 1.5 * e2;
            // λ3: t³(1-t) = t³ - t⁴
            terms[2][3][j] = e3;
            terms[2][4][j] = -e3;
        }
        Ok(Polygon { points, dim, base, terms, scale })
    }

    /// The control points, always as 3-D rows.
    pub fn points(&self) -> &[[f64; 3]; 4] {
        &self.points
    }

    /// 2 or 3.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The largest distance between two control points (the polygon's size).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// The power-form coefficients of the curve with shape λ: 15 multiply-adds.
    #[inline]
    pub fn coefficients(&self, shape: &[f64; 3]) -> Coefficients {
        let mut c = self.base;
        for (k, ck) in c.iter_mut().enumerate() {
            for (j, v) in ck.iter_mut().enumerate() {
                *v += shape[0] * self.terms[0][k][j]
                    + shape[1] * self.terms[1][k][j]
                    + shape[2] * self.terms[2][k][j];
            }
        }
        c
    }

    /// The polygon traversed backwards, P3..P0. By the symmetry b_i(t; λ1, λ2, λ3) =
    /// b_{3-i}(1-t; -λ3, -λ2, -λ1), its curve with shape (-λ3, -λ2, -λ1) is this curve with
    /// s = 1 - t: its power form expands r around t = 1, accurate there (r(1) = P3 exactly).
    pub fn reversed(&self) -> Polygon {
        let p = self.points;
        Polygon::from_points([p[3], p[2], p[1], p[0]], self.dim).expect("a valid polygon reversed is valid")
    }

    /// The λ-free part (the CBC) and the three λ parts of the power-form coefficients.
    pub fn affine_parts(&self) -> (&Coefficients, &[Coefficients; 3]) {
        (&self.base, &self.terms)
    }

    /// The jerk energy ∫₀¹ ||r'''||² dt is the quadratic form [1, λ]ᵀ M [1, λ]; this returns M.
    ///
    /// r''' = 6 c3 + 24 c4 t, so ∫||r'''||² = 36 c3·c3 + 144 c3·c4 + 192 c4·c4, and c3, c4
    /// are affine in λ.
    pub fn jerk_matrix(&self) -> [[f64; 4]; 4] {
        let part = |i: usize, k: usize| -> [f64; 3] {
            if i == 0 {
                self.base[k]
            } else {
                self.terms[i - 1][k]
            }
        };
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                let (a3, a4, b3, b4) = (part(i, 3), part(i, 4), part(j, 3), part(j, 4));
                *v = 36.0 * dot(&a3, &b3) + 72.0 * (dot(&a3, &b4) + dot(&a4, &b3)) + 192.0 * dot(&a4, &b4);
            }
        }
        m
    }
}
