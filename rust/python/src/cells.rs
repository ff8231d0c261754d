//! The λ-cell lookup of a sweep block for Python (opah.engine.cells).

use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::cells::{lookup, CellGrid};
use opah_core::Error;
use pyo3::prelude::*;

use crate::convert::rows3;
use crate::error::to_py;

/// cells_lookup(shapes (S, 3), low, high, verdict (n, n, n) int8, outside) -> (S,) int8: each
/// row's cell verdict; `outside` off the box.
#[pyfunction]
pub fn cells_lookup<'py>(
    py: Python<'py>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    low: [f64; 3],
    high: [f64; 3],
    verdict: PyReadonlyArrayDyn<'py, i8>,
    outside: i8,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let rows = rows3(&shapes, "shapes")?;
    let n = verdict.shape().first().copied().unwrap_or(0);
    let grid = CellGrid::new(low, high, n).map_err(to_py)?;
    let v =
        verdict.as_slice().map_err(|_| to_py(Error::invalid("verdict", "the array must be C-contiguous")))?;
    let out = py.detach(|| lookup(&grid, v, outside, rows)).map_err(to_py)?;
    Ok(out.into_pyarray(py))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(cells_lookup, m)?)?;
    Ok(())
}
