//! The λ-cell lookup of a sweep block for Python (opah.engine.cells).

use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::cells::{lookup, CellGrid};
use opah_core::Error;
use pyo3::prelude::*;

use crate::convert::rows3;
use crate::errors::to_py;

/// Each row's (verdict, bound).
type Looked<'py> = (Bound<'py, PyArray1<i8>>, Bound<'py, PyArray1<f64>>);

/// cells_lookup(shapes (S, 3), low, high, verdict (n, n, n) int8, bound (n, n, n), outside)
/// -> (verdict (S,) int8, bound (S,)): each row's cell values; `outside` and NaN off the box.
#[pyfunction]
pub fn cells_lookup<'py>(
    py: Python<'py>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    low: [f64; 3],
    high: [f64; 3],
    verdict: PyReadonlyArrayDyn<'py, i8>,
    bound: PyReadonlyArrayDyn<'py, f64>,
    outside: i8,
) -> PyResult<Looked<'py>> {
    let rows = rows3(&shapes, "shapes")?;
    let n = verdict.shape().first().copied().unwrap_or(0);
    let grid = CellGrid::new(low, high, n).map_err(to_py)?;
    let contiguous = |arg: &str| to_py(Error::invalid(arg, "the array must be C-contiguous"));
    let v = verdict.as_slice().map_err(|_| contiguous("verdict"))?;
    let b = bound.as_slice().map_err(|_| contiguous("bound"))?;
    let (vo, bo) = py.detach(|| lookup(&grid, v, b, outside, rows)).map_err(to_py)?;
    Ok((vo.into_pyarray(py), bo.into_pyarray(py)))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cells_lookup, m)?)?;
    Ok(())
}
