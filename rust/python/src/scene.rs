//! Obstacles, scenes and certified clearance for Python.

use numpy::{PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::curve::{Curve, Domain};
use opah_core::scene::{
    batch_clearance_cancellable as core_batch, min_clearance, min_distance, point_bound as core_point_bound,
    BatchOptions, Obstacle, Scene, Workspace, DEFAULT_RELATIVE_TOLERANCE,
};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rayon::prelude::*;
use std::sync::Arc;

use crate::cancel::{token, CancelToken};
use crate::convert::{batch_args, polygon_from, rows3, slice};
use crate::error::to_py;

fn field<'py>(d: &Bound<'py, PyDict>, i: usize, key: &str) -> PyResult<Bound<'py, PyAny>> {
    d.get_item(key)?.ok_or_else(|| to_py(Error::invalid(format!("obstacles[{i}].{key}"), "missing field")))
}

fn vec3(d: &Bound<'_, PyDict>, i: usize, key: &str) -> PyResult<[f64; 3]> {
    let arr: PyReadonlyArrayDyn<'_, f64> = field(d, i, key)?.extract()?;
    let s = slice(&arr, &format!("obstacles[{i}].{key}"), "(3,)", |s| s == [3])?;
    Ok([s[0], s[1], s[2]])
}

fn rows(d: &Bound<'_, PyDict>, i: usize, key: &str) -> PyResult<Vec<[f64; 3]>> {
    let arr: PyReadonlyArrayDyn<'_, f64> = field(d, i, key)?.extract()?;
    Ok(rows3(&arr, &format!("obstacles[{i}].{key}"))?.to_vec())
}

fn number(d: &Bound<'_, PyDict>, i: usize, key: &str) -> PyResult<f64> {
    field(d, i, key)?.extract()
}

fn obstacle_from(i: usize, d: &Bound<'_, PyDict>) -> PyResult<Obstacle> {
    let kind: String = field(d, i, "type")?.extract()?;
    Ok(match kind.as_str() {
        "point" => Obstacle::Point(vec3(d, i, "at")?),
        "sphere" => Obstacle::Sphere { center: vec3(d, i, "center")?, radius: number(d, i, "radius")? },
        "box" => {
            let arr: PyReadonlyArrayDyn<'_, f64> = field(d, i, "rotation")?.extract()?;
            let r = slice(&arr, &format!("obstacles[{i}].rotation"), "(3, 3)", |s| s == [3, 3])?;
            Obstacle::Box {
                center: vec3(d, i, "center")?,
                half_extents: vec3(d, i, "half_extents")?,
                rotation: [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]],
            }
        }
        "capsule" => {
            Obstacle::Capsule { a: vec3(d, i, "a")?, b: vec3(d, i, "b")?, radius: number(d, i, "radius")? }
        }
        "hull" => Obstacle::ConvexHull { points: rows(d, i, "points")? },
        "cloud" => Obstacle::PointCloud { points: rows(d, i, "points")? },
        "mesh" => {
            let arr: PyReadonlyArrayDyn<'_, i64> = field(d, i, "faces")?.extract()?;
            let arg = format!("obstacles[{i}].faces");
            if arr.ndim() != 2 || arr.shape()[1] != 3 {
                return Err(to_py(Error::shape(arg, "(m, 3)", format!("{:?}", arr.shape()))));
            }
            let flat = arr.as_slice().map_err(|_| to_py(Error::invalid(&arg, "must be C-contiguous")))?;
            let mut faces = Vec::with_capacity(flat.len() / 3);
            for (r, f) in flat.chunks_exact(3).enumerate() {
                let mut tri = [0u32; 3];
                for (k, &x) in f.iter().enumerate() {
                    tri[k] = u32::try_from(x)
                        .map_err(|_| to_py(Error::invalid(&arg, format!("row {r} has the bad index {x}"))))?;
                }
                faces.push(tri);
            }
            let solid: bool = field(d, i, "solid")?.extract()?;
            Obstacle::Mesh { vertices: rows(d, i, "vertices")?, faces, solid }
        }
        other => {
            return Err(to_py(Error::invalid(
                format!("obstacles[{i}].type"),
                format!(
                "unknown obstacle type {other:?}; expected point, sphere, box, capsule, hull, mesh or cloud"
            ),
            )))
        }
    })
}

/// The Rust half of opah.scene.Scene: validated obstacles and their hierarchy.
#[pyclass(module = "opah._core", frozen)]
pub struct SceneCore {
    pub inner: Arc<Scene>,
}

#[pymethods]
impl SceneCore {
    /// SceneCore(specs): specs is a list of dicts {"type": ..., fields as float64 arrays}.
    #[new]
    fn new(py: Python<'_>, specs: &Bound<'_, PyList>) -> PyResult<Self> {
        let mut obstacles = Vec::with_capacity(specs.len());
        for (i, item) in specs.iter().enumerate() {
            let d = item
                .cast::<PyDict>()
                .map_err(|_| to_py(Error::invalid(format!("obstacles[{i}]"), "expected a dict")))?;
            obstacles.push(obstacle_from(i, d)?);
        }
        let scene = py.detach(|| Scene::new(obstacles)).map_err(to_py)?;
        Ok(SceneCore { inner: Arc::new(scene) })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn leaf_count(&self) -> usize {
        self.inner.leaf_count()
    }
}

fn tolerance_or(tol: Option<f64>, scale: f64) -> f64 {
    tol.unwrap_or(DEFAULT_RELATIVE_TOLERANCE * scale)
}

/// clearance(control_points, shape, scene, domain, tolerance=None, tool_radius=0.0)
///   -> (distance, lower_bound, t, point (3,), obstacle or None, tolerance): the core's
/// `min_clearance`, less the tool radius (0: the raw distance).
#[pyfunction]
#[pyo3(signature = (control_points, shape, scene, domain, tolerance=None, tool_radius=0.0))]
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
pub fn clearance(
    py: Python<'_>,
    control_points: PyReadonlyArrayDyn<'_, f64>,
    shape: PyReadonlyArrayDyn<'_, f64>,
    scene: &SceneCore,
    domain: &str,
    tolerance: Option<f64>,
    tool_radius: f64,
) -> PyResult<(f64, f64, f64, [f64; 3], Option<usize>, f64)> {
    let polygon = polygon_from(&control_points)?;
    let s = slice(&shape, "shape", "(3,)", |s| s == [3])?;
    let domain = Domain::parse(domain).map_err(to_py)?;
    let tol = tolerance_or(tolerance, polygon.scale());
    let curve = Curve::new(polygon, [s[0], s[1], s[2]], domain).map_err(to_py)?;
    let scene = scene.inner.clone();
    let c = py
        .detach(|| min_clearance(curve.power_coefficients(), &scene, tool_radius, tol, &mut Workspace::new()))
        .map_err(to_py)?;
    Ok((c.distance, c.lower_bound, c.t, c.point, c.obstacle, c.tolerance))
}

/// point_bound(point, scene) -> float: a certified lower bound of the distance from `point`
/// (3,) to the scene (0 inside an obstacle), as the core's `scene::point_bound` gives it.
#[pyfunction]
pub fn point_bound(point: PyReadonlyArrayDyn<'_, f64>, scene: &SceneCore) -> PyResult<f64> {
    let p = slice(&point, "point", "(3,)", |s| s == [3])?;
    core_point_bound([p[0], p[1], p[2]], &scene.inner, &mut Workspace::new()).map_err(to_py)
}

/// batch_nearest(control_points, shapes, scene, domain, tolerance=None, cancel=None)
///   -> ((S,) raw distance, (S,) int64 nearest obstacle, -1 for an empty scene): the
/// distance and obstacle of [`clearance`] for every curve, in parallel, GIL released.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, scene, domain, tolerance=None, cancel=None))]
#[allow(clippy::type_complexity)]
pub fn batch_nearest<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    shapes: PyReadonlyArrayDyn<'py, f64>,
    scene: &SceneCore,
    domain: &str,
    tolerance: Option<f64>,
    cancel: Option<&CancelToken>,
) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<i64>>)> {
    let cancel = token(cancel);
    let (polygon, rows, domain) = batch_args(|| polygon_from(&control_points), &shapes, domain)?;
    let tol = tolerance_or(tolerance, polygon.scale());
    let scene = scene.inner.clone();
    let found = py
        .detach(|| {
            rows.par_iter()
                .map_init(Workspace::new, |ws, s| {
                    cancel.check()?;
                    let curve = Curve::new(polygon.clone(), *s, domain)?;
                    let c = min_distance(curve.power_coefficients(), &scene, tol, ws)?;
                    Ok((c.distance, c.obstacle.map_or(-1, |o| o as i64)))
                })
                .collect::<Result<Vec<(f64, i64)>, Error>>()
        })
        .map_err(to_py)?;
    let (distance, obstacle): (Vec<f64>, Vec<i64>) = found.into_iter().unzip();
    Ok((PyArray1::from_vec(py, distance), PyArray1::from_vec(py, obstacle)))
}

pub fn options(
    domain: &str,
    tool_radius: f64,
    margin: Option<f64>,
    tolerance: Option<f64>,
) -> PyResult<BatchOptions> {
    Ok(BatchOptions { tool_radius, margin, tolerance, domain: Domain::parse(domain).map_err(to_py)? })
}

/// The batch options of a checked domain.
pub fn options_of(
    domain: Domain,
    tool_radius: f64,
    margin: Option<f64>,
    tolerance: Option<f64>,
) -> BatchOptions {
    BatchOptions { tool_radius, margin, tolerance, domain }
}

/// batch_clearance(control_points, shapes, scene, domain, tool_radius, margin, tolerance,
/// cancel=None) -> (S,) float64. Releases the GIL; a cancelled token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, shapes, scene, domain, tool_radius=0.0, margin=None, tolerance=None, cancel=None))]
#[allow(clippy::too_many_arguments)]
pub fn batch_clearance<'py>(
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
    let (polygon, rows, domain) = batch_args(|| polygon_from(&control_points), &shapes, domain)?;
    let opt = options_of(domain, tool_radius, margin, tolerance);
    let scene = scene.inner.clone();
    let out = py.detach(|| core_batch(&polygon, rows, &scene, opt, &cancel)).map_err(to_py)?;
    Ok(PyArray1::from_vec(py, out))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<SceneCore>()?;
    m.add_function(wrap_pyfunction!(clearance, m)?)?;
    m.add_function(wrap_pyfunction!(batch_clearance, m)?)?;
    m.add_function(wrap_pyfunction!(batch_nearest, m)?)?;
    m.add_function(wrap_pyfunction!(point_bound, m)?)?;
    Ok(())
}
