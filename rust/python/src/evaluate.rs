//! The batch over many λ for Python: metrics and, with a scene, clearance, in one core call.

use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::curve::Polygon;
use opah_core::curve::{
    batch_jerk_energy as core_jerk_energy, batch_work, check_shapes, AccuracyTier, BatchWork, Domain,
};
use opah_core::evaluate::{batch_evaluate, batch_evaluate_runs as core_runs, batch_jerk_runs, Evaluated};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cancel::{token, CancelToken};
use crate::convert::{batch_args, polygon_from, rows3, slice};
use crate::curve::set_metric_columns;
use crate::error::to_py;
use crate::scene::{options, options_of, SceneCore};

/// batch_metrics(control_points, shapes, domain, scene=None, tool_radius=0.0, margin=None,
/// tolerance=None, cancel=None, accuracy="default") -> dict of (S,) arrays. With a scene, adds
/// "clearance" (as batch_clearance) and, with a margin, "valid" (clearance ≥ margin).
/// `accuracy`: "default" or "fast" (the core's AccuracyTier). Releases the GIL; a cancelled
/// token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, domain, scene=None, tool_radius=0.0, margin=None, tolerance=None, cancel=None, accuracy="default"))]
#[allow(clippy::too_many_arguments)]
pub fn batch_metrics<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
    scene: Option<&SceneCore>,
    tool_radius: f64,
    margin: Option<f64>,
    tolerance: Option<f64>,
    cancel: Option<&CancelToken>,
    accuracy: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let tier = AccuracyTier::from_name(accuracy).map_err(to_py)?;
    let cancel = token(cancel);
    let (polygon, rows, domain) = batch_args(|| polygon_from(&control_points), &shapes, domain)?;
    let opt = options_of(domain, tool_radius, margin, tolerance);
    let scene = scene.map(|s| s.inner.clone());
    let Evaluated { metrics: out, clearance: clear } = py
        .detach(|| batch_evaluate(&polygon, rows, domain, tier, scene.as_deref().map(|s| (s, opt)), &cancel))
        .map_err(to_py)?;
    let d = PyDict::new(py);
    set_metric_columns(&d, &out)?;
    if let Some(clear) = clear {
        if let Some(m) = margin {
            let valid: Vec<bool> = clear.iter().map(|&c| c >= m).collect();
            d.set_item("valid", PyArray1::from_vec(py, valid))?;
        }
        d.set_item("clearance", PyArray1::from_vec(py, clear))?;
    }
    Ok(d)
}

/// (polygons, index) of batch_evaluate_runs' arguments, checked.
fn polygon_runs(
    control_points: &PyReadonlyArrayDyn<'_, f64>,
    index: &PyReadonlyArrayDyn<'_, i64>,
    rows: usize,
) -> PyResult<(Vec<Polygon>, Vec<usize>)> {
    let cp =
        slice(control_points, "control_points", "(m, 4, 3)", |s| s.len() == 3 && s[1] == 4 && s[2] == 3)?;
    let polygons = cp
        .chunks(12)
        .enumerate()
        .map(|(k, p)| Polygon::new(p, 3).map_err(|e| to_py(e.in_row(k))))
        .collect::<PyResult<Vec<_>>>()?;
    if index.shape() != [rows] {
        return Err(to_py(Error::shape("index", "(S,) as shapes", format!("{:?}", index.shape()))));
    }
    let idx =
        index.as_slice().map_err(|_| to_py(Error::invalid("index", "the array must be C-contiguous")))?;
    let idx = idx
        .iter()
        .map(|&k| usize::try_from(k).ok().filter(|&k| k < polygons.len()))
        .collect::<Option<Vec<usize>>>()
        .ok_or_else(|| to_py(Error::invalid("index", "every index must pick a row of control_points")))?;
    Ok((polygons, idx))
}

/// batch_jerk_energy_runs(control_points (m, 4, 3), index (S,) int64, shapes (S, 3), domain)
/// -> (S,): batch_jerk_energy of each row on polygon index[s]. Releases the GIL.
#[pyfunction]
pub fn batch_jerk_energy_runs<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    index: PyReadonlyArrayDyn<'py, i64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let rows = rows3(&shapes, "shapes")?;
    let (polygons, idx) = polygon_runs(&control_points, &index, rows.len())?;
    let domain = Domain::parse(domain).map_err(to_py)?;
    let out = py.detach(|| batch_jerk_runs(&polygons, &idx, rows, domain)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, out))
}

/// batch_evaluate_runs(control_points (m, 4, 3), index (S,) int64, shapes (S, 3), domain,
/// scene=None, tool_radius=0.0, margin=None, tolerance=None, metrics=True, cancel=None) ->
/// dict of (S,) arrays: row s is a curve on polygon index[s]; each curve's values are those
/// batch_metrics (metrics=True) and, with a scene, batch_clearance give on its own polygon.
/// Runs of rows on one polygon are evaluated in parallel. Releases the GIL.
#[pyfunction]
#[pyo3(signature = (control_points, index, shapes, domain, scene=None, tool_radius=0.0, margin=None, tolerance=None, metrics=true, cancel=None))]
#[allow(clippy::too_many_arguments)]
pub fn batch_evaluate_runs<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    index: PyReadonlyArrayDyn<'py, i64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
    scene: Option<&SceneCore>,
    tool_radius: f64,
    margin: Option<f64>,
    tolerance: Option<f64>,
    metrics: bool,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyDict>> {
    let cancel = token(cancel);
    let rows = rows3(&shapes, "shapes")?;
    let (polygons, idx) = polygon_runs(&control_points, &index, rows.len())?;
    let opt = options(domain, tool_radius, margin, tolerance)?;
    let scene = scene.map(|s| s.inner.clone());
    let tier = AccuracyTier::Default;
    let Evaluated { metrics: out, clearance: clear } = py
        .detach(|| {
            let sc = scene.as_deref().map(|s| (s, opt));
            core_runs(&polygons, &idx, rows, opt.domain, tier, sc, metrics, &cancel)
        })
        .map_err(to_py)?;
    let d = PyDict::new(py);
    if metrics {
        set_metric_columns(&d, &out)?;
    }
    if let Some(clear) = clear {
        d.set_item("clearance", PyArray1::from_vec(py, clear))?;
    }
    Ok(d)
}

/// batch_metrics_work(control_points, shapes, domain, accuracy="default") -> dict: the
/// quadrature work batch_metrics does on these samples, counted on one thread (for the
/// benches): "samples", "bending_rules" and "distance_rules" (rule evaluations of 32 lanes
/// each), "converged" (samples whose every integral met its tolerance), and the vector
/// "sqrt_per_sample" and "div_per_sample" those rules take. Checks Ctrl-C between chunks.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, domain, accuracy="default"))]
pub fn batch_metrics_work<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
    accuracy: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let tier = AccuracyTier::from_name(accuracy).map_err(to_py)?;
    let polygon = polygon_from(&control_points)?;
    let rows = rows3(&shapes, "shapes")?;
    check_shapes(rows, Domain::parse(domain).map_err(to_py)?).map_err(to_py)?;
    let mut work = BatchWork::default();
    for chunk in rows.chunks(4096) {
        work.add(&py.detach(|| batch_work(&polygon, chunk, tier)));
        py.check_signals()?;
    }
    let d = PyDict::new(py);
    d.set_item("samples", work.samples)?;
    d.set_item("bending_rules", work.bending_rules)?;
    d.set_item("distance_rules", work.distance_rules)?;
    d.set_item("converged", work.converged)?;
    d.set_item("sqrt_per_sample", work.sqrt_per_sample())?;
    d.set_item("div_per_sample", work.div_per_sample())?;
    Ok(d)
}

/// batch_jerk_energy(control_points, shapes, domain) -> (S,) array: the jerk energy of each
/// curve, the same bits as batch_metrics' "jerk_energy" (closed form). Releases the GIL.
#[pyfunction]
pub fn batch_jerk_energy<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    domain: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (polygon, rows, domain) = batch_args(|| polygon_from(&control_points), &shapes, domain)?;
    let out = py.detach(|| core_jerk_energy(&polygon, rows, domain)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, out))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(batch_metrics, m)?)?;
    m.add_function(wrap_pyfunction!(batch_metrics_work, m)?)?;
    m.add_function(wrap_pyfunction!(batch_jerk_energy, m)?)?;
    m.add_function(wrap_pyfunction!(batch_evaluate_runs, m)?)?;
    m.add_function(wrap_pyfunction!(batch_jerk_energy_runs, m)?)?;
    Ok(())
}
