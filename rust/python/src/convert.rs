//! Array conversion at the boundary: C-contiguous float64 in, with shapes checked and named.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::curve::{Domain, Polygon};
use opah_core::Error;
use pyo3::prelude::*;

use crate::error::to_py;

fn shape_str(shape: &[usize]) -> String {
    let parts: Vec<String> = shape.iter().map(|s| s.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// The data of a C-contiguous array, after checking its shape with `ok`.
pub fn slice<'a>(
    arr: &'a PyReadonlyArrayDyn<'_, f64>,
    arg: &str,
    expected: &str,
    ok: impl Fn(&[usize]) -> bool,
) -> PyResult<&'a [f64]> {
    let shape = arr.shape();
    if !ok(shape) {
        return Err(to_py(Error::shape(arg, expected, shape_str(shape))));
    }
    arr.as_slice().map_err(|_| to_py(Error::invalid(arg, "the array must be C-contiguous")))
}

/// A (rows, 3) array as rows of [f64; 3].
pub fn rows3<'a>(arr: &'a PyReadonlyArrayDyn<'_, f64>, arg: &str) -> PyResult<&'a [[f64; 3]]> {
    let data = slice(arr, arg, "(n, 3)", |s| s.len() == 2 && s[1] == 3)?;
    Ok(data.as_chunks::<3>().0)
}

/// (n, d) output from rows of 3-D points, keeping the first `d` columns.
pub fn points_out<'py>(py: Python<'py>, rows: &[[f64; 3]], d: usize) -> Bound<'py, PyArray2<f64>> {
    let mut flat = Vec::with_capacity(rows.len() * d);
    for r in rows {
        flat.extend_from_slice(&r[..d]);
    }
    Array2::from_shape_vec((rows.len(), d), flat).expect("length matches").into_pyarray(py)
}

/// A (4, 3) or (4, 2) control polygon.
pub fn polygon_from(arr: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Polygon> {
    let data = slice(arr, "control_points", "(4, 3) or (4, 2)", |s| {
        s.len() == 2 && s[0] == 4 && (s[1] == 2 || s[1] == 3)
    })?;
    let dim = data.len() / 4;
    Polygon::new(data, dim).map_err(to_py)
}

/// The arguments every batch checks first, in this order: its control polygon(s) (`polygons`
/// reads them: one `(4, 3)` polygon, or one per row), the λ rows `(S, 3)` and the domain.
pub fn batch_args<'a, P>(
    polygons: impl FnOnce() -> PyResult<P>,
    shapes: &'a PyReadonlyArrayDyn<'_, f64>,
    domain: &str,
) -> PyResult<(P, &'a [[f64; 3]], Domain)> {
    let p = polygons()?;
    let rows = rows3(shapes, "shapes")?;
    Ok((p, rows, Domain::parse(domain).map_err(to_py)?))
}
