//! Batches whose rows each carry their own control polygon, for Python: metrics, jerk energy,
//! smoothness and clearance of (polygon_s, λ_s) rows (a free-polygon family's sweep block).

use numpy::{PyArray1, PyReadonlyArrayDyn};
use opah_core::curve::{
    batch_jerk_energy_per_polygon as core_jerk, batch_metrics_per_polygon as core_metrics,
    batch_smoothness_per_polygon as core_smoothness, polygons_of_rows, AccuracyTier, Polygon,
};
use opah_core::scene::batch_clearance_per_polygon as core_clearance;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cancel::{token, CancelToken};
use crate::convert::{batch_args, slice};
use crate::curve::set_metric_columns;
use crate::error::to_py;
use crate::scene::{options_of, SceneCore};
use crate::smoothness::smoothness_dict;

/// An (S, 4, 3) array as one validated polygon per row.
fn polygons(arr: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<Vec<Polygon>> {
    let data = slice(arr, "control_points", "(n, 4, 3)", |s| s.len() == 3 && s[1] == 4 && s[2] == 3)?;
    let (rows, _) = data.as_chunks::<12>();
    let points: Vec<[[f64; 3]; 4]> =
        rows.iter().map(|r| std::array::from_fn(|i| [r[3 * i], r[3 * i + 1], r[3 * i + 2]])).collect();
    polygons_of_rows(&points).map_err(to_py)
}

/// batch_metrics_per_polygon(control_points (S, 4, 3), shapes (S, 3), domain, cancel=None,
/// accuracy="default") -> dict of (S,) arrays, the columns of batch_metrics; row s is the
/// curve with λ_s on polygon s. Releases the GIL; a cancelled token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, domain, cancel=None, accuracy="default"))]
pub fn batch_metrics_per_polygon<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
    cancel: Option<&CancelToken>,
    accuracy: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let tier = AccuracyTier::from_name(accuracy).map_err(to_py)?;
    let cancel = token(cancel);
    let (polys, rows, domain) = batch_args(|| polygons(&control_points), &shapes, domain)?;
    let out = py.detach(|| core_metrics(&polys, rows, domain, tier, &cancel)).map_err(to_py)?;
    let d = PyDict::new(py);
    set_metric_columns(&d, &out)?;
    Ok(d)
}

/// batch_jerk_energy_per_polygon(control_points (S, 4, 3), shapes (S, 3), domain) -> (S,):
/// the closed-form jerk energy, the same bits as batch_metrics_per_polygon's.
#[pyfunction]
pub fn batch_jerk_energy_per_polygon<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (polys, rows, domain) = batch_args(|| polygons(&control_points), &shapes, domain)?;
    let out = py.detach(|| core_jerk(&polys, rows, domain)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, out))
}

/// batch_smoothness_per_polygon(control_points (S, 4, 3), shapes (S, 3), domain, cancel=None)
/// -> dict of (S,) arrays "arc_jerk" and "max_curvature". Releases the GIL.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, domain, cancel=None))]
pub fn batch_smoothness_per_polygon<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyDict>> {
    let cancel = token(cancel);
    let (polys, rows, domain) = batch_args(|| polygons(&control_points), &shapes, domain)?;
    let out = py.detach(|| core_smoothness(&polys, rows, domain, &cancel)).map_err(to_py)?;
    smoothness_dict(py, &out)
}

/// batch_clearance_per_polygon(control_points (S, 4, 3), shapes (S, 3), scene, domain,
/// tool_radius=0.0, margin=None, tolerance=None, cancel=None) -> (S,): as batch_clearance, row
/// s on polygon s. Releases the GIL; a cancelled token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, scene, domain, tool_radius=0.0, margin=None, tolerance=None, cancel=None))]
#[allow(clippy::too_many_arguments)]
pub fn batch_clearance_per_polygon<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    scene: &SceneCore,
    domain: &str,
    tool_radius: f64,
    margin: Option<f64>,
    tolerance: Option<f64>,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let cancel = token(cancel);
    let (polys, rows, domain) = batch_args(|| polygons(&control_points), &shapes, domain)?;
    let opt = options_of(domain, tool_radius, margin, tolerance);
    let scene = scene.inner.clone();
    let out = py.detach(|| core_clearance(&polys, rows, &scene, opt, &cancel)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, out))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(batch_metrics_per_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(batch_jerk_energy_per_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(batch_smoothness_per_polygon, m)?)?;
    m.add_function(wrap_pyfunction!(batch_clearance_per_polygon, m)?)?;
    Ok(())
}
