//! One dense sweep block in one core call, for Python (opah.engine.block.BlockData).

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::cells::CellGrid;
use opah_core::curve::Domain;
use opah_core::dense_block::{
    dense_block as core_dense, metric_row, ArchiveSpec, Cells, DenseBlockInput, OpTerm,
};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cancel::{token, CancelToken};
use crate::convert::{polygon_from, rows3};
use crate::error::to_py;
use crate::reduce::{ints, rows4, set_stats};
use crate::scene::{options_of, SceneCore};

pub(crate) type CellsArg<'py> = ([f64; 3], [f64; 3], PyReadonlyArrayDyn<'py, i8>, f64, f64);
type ArchiveArg<'py> = (i64, PyReadonlyArrayDyn<'py, i64>, [f64; 4], [f64; 4], PyReadonlyArrayDyn<'py, f64>);

/// The OP terms (metric column, scale, weight) of dense_block and dense_chunk, checked.
pub(crate) fn op_terms_from(terms: &[(usize, Option<f64>, f64)]) -> PyResult<Vec<OpTerm>> {
    if terms.iter().any(|t| t.0 >= 6) {
        return Err(to_py(Error::invalid("op_terms", "every column must be < 6")));
    }
    Ok(terms.iter().map(|&(column, scale, weight)| OpTerm { column, scale, weight }).collect())
}

/// The λ cells of dense_block and dense_chunk: (low, high, verdict (k³,), clear and blocked
/// values), or None.
pub(crate) fn cells_from<'a>(cells: &'a Option<CellsArg<'_>>) -> PyResult<Option<Cells<'a>>> {
    let Some((low, high, verdict, clear_value, blocked_value)) = cells else {
        return Ok(None);
    };
    let k = verdict.shape().first().copied().unwrap_or(0);
    let grid = CellGrid::new(*low, *high, k).map_err(to_py)?;
    let verdict =
        verdict.as_slice().map_err(|_| to_py(Error::invalid("cells", "the verdict must be C-contiguous")))?;
    Ok(Some(Cells { grid, verdict, clear_value: *clear_value, blocked_value: *blocked_value }))
}

/// dense_block(control_points (4, 3), shapes (2n, 3), scene, tool_radius, margin, op_terms,
/// summary, cells=None, archive=None, cancel=None) -> dict. Rows are the n pairs' first curves,
/// then their partners'; λ anywhere (domain "any").
///
/// `op_terms`: [(metric column index in METRICS order, scale or None, weight)], OP's terms as
/// Objective.op sums them. `cells`: (low, high, verdict (k, k, k) int8, clear_value,
/// blocked_value) of the certified λ-cells, or None. `archive`: (polygon, samples (n,) int64,
/// lo, widths, hint (h, 4)) of the ε-archive, or None.
///
/// Returns "clearance" (2n,) (the margin pass's values, as batch_clearance or a cell's),
/// "rows" (v,) int64 the valid rows ascending, "metrics" (2n, 6) (columns as METRICS) and
/// "op" (2n,), both NaN on invalid rows; with
/// `summary` the segment_stats entries of the seven rows (METRICS, then OP) over the valid
/// rows as one segment; with `archive` "archive" (k,) int64, the rows it keeps by (sample,
/// side). Releases the GIL; a cancelled token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, scene, tool_radius, margin, op_terms, summary, cells=None, archive=None, cancel=None))]
#[allow(clippy::too_many_arguments)]
pub fn dense_block<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    scene: &SceneCore,
    tool_radius: f64,
    margin: f64,
    op_terms: Vec<(usize, Option<f64>, f64)>,
    summary: bool,
    cells: Option<CellsArg<'py>>,
    archive: Option<ArchiveArg<'py>>,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyDict>> {
    let cancel = token(cancel);
    let polygon = polygon_from(&control_points)?;
    let rows = rows3(&shapes, "shapes")?;
    if rows.len() % 2 != 0 {
        return Err(to_py(Error::shape("shapes", "(2n, 3)", format!("({}, 3)", rows.len()))));
    }
    let op = op_terms_from(&op_terms)?;
    let cells = cells_from(&cells)?;
    let archive = match &archive {
        None => None,
        Some((polygon, samples, lo, widths, hint)) => Some(ArchiveSpec {
            polygon: *polygon,
            samples: ints(samples, "samples", rows.len() / 2)?,
            lo: *lo,
            widths: *widths,
            hint: rows4(hint, "hint")?,
        }),
    };
    let scene = scene.inner.clone();
    let input = DenseBlockInput {
        polygon: &polygon,
        shapes: rows,
        cells,
        scene: &scene,
        clearance: options_of(Domain::Any, tool_radius, Some(margin), None),
        op: &op,
        summary,
        archive,
    };
    let out = py.detach(|| core_dense(&input, &cancel)).map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("clearance", PyArray1::from_vec(py, out.clearance))?;
    // Every row's metrics and OP, NaN where invalid (never computed): Python keeps these
    // arrays as they are.
    let n2 = rows.len();
    let (mut metrics, mut op) = (vec![f64::NAN; 6 * n2], vec![f64::NAN; n2]);
    for ((&r, m), &o) in out.rows.iter().zip(&out.metrics).zip(&out.op) {
        metrics[6 * r..6 * r + 6].copy_from_slice(&metric_row(m));
        op[r] = o;
    }
    let valid: Vec<i64> = out.rows.iter().map(|&r| r as i64).collect();
    d.set_item("rows", valid.into_pyarray(py))?;
    let metrics = Array2::from_shape_vec((n2, 6), metrics).expect("2n x 6");
    d.set_item("metrics", metrics.into_pyarray(py))?;
    d.set_item("op", PyArray1::from_vec(py, op))?;
    if summary {
        set_stats(&d, &out.stats, 1, 7)?;
    }
    let kept: Vec<i64> = out.archive.iter().map(|&r| r as i64).collect();
    d.set_item("archive", kept.into_pyarray(py))?;
    Ok(d)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(dense_block, m)?)?;
    Ok(())
}
