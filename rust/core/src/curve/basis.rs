//! The four basis functions of the cubic Bézier curve with three shape parameters (paper Eq. 1).

/// b0..b3 at parameter `t` for shape λ. They sum to 1 for every λ, are ≥ 0 on the
/// non-negativity box for t ∈ [0, 1], and reduce to the Bernstein cubic at λ = 0.
///
/// # Example
/// ```
/// let b = opah_core::curve::basis(0.5, &[0.0, 0.0, 0.0]);
/// assert_eq!(b, [0.125, 0.375, 0.375, 0.125]);
/// ```
pub fn basis(t: f64, shape: &[f64; 3]) -> [f64; 4] {
    let [l1, l2, l3] = *shape;
    let s = 1.0 - t;
    [
        s * s * s * (1.0 - l1 * t),
        3.0 * s * s * t * (1.0 + l1 / 3.0 * s - l2 / 2.0 * t),
        3.0 * s * t * t * (1.0 + l2 / 2.0 * s - l3 / 3.0 * t),
        t * t * t * (1.0 + l3 * s),
    ]
}
