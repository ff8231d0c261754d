//! Curves, the basis and batch metrics for Python.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArrayDyn};
use opah_core::curve::arclength::arc_length_points;
use opah_core::curve::{basis as core_basis, check_ts, Curve, Domain, Metrics};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::convert::{points_out, polygon_from, slice};
use crate::error::to_py;

/// Two 1-D float64 arrays (t and s of a table).
type Pair1<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

fn shape_from(arr: &PyReadonlyArrayDyn<'_, f64>) -> PyResult<[f64; 3]> {
    let s = slice(arr, "shape", "(3,)", |s| s == [3])?;
    Ok([s[0], s[1], s[2]])
}

fn ts_from<'a>(arr: &'a PyReadonlyArrayDyn<'_, f64>) -> PyResult<&'a [f64]> {
    let t = slice(arr, "t", "(n,)", |s| s.len() == 1)?;
    check_ts(t).map_err(to_py)?;
    Ok(t)
}

fn domain_from(name: &str) -> PyResult<Domain> {
    Domain::parse(name).map_err(to_py)
}

/// basis(t, shape) -> (n, 4)
#[pyfunction]
pub fn basis<'py>(
    py: Python<'py>,
    t: PyReadonlyArrayDyn<'py, f64>,
    shape: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let ts = ts_from(&t)?;
    let lam = shape_from(&shape)?;
    Domain::Any.check("shape", &lam).map_err(to_py)?;
    let mut flat = Vec::with_capacity(ts.len() * 4);
    for &x in ts {
        flat.extend_from_slice(&core_basis(x, &lam));
    }
    Ok(Array2::from_shape_vec((ts.len(), 4), flat).expect("length matches").into_pyarray(py))
}

/// The Rust half of opah.Curve.
#[pyclass(module = "opah._core", frozen)]
pub struct CurveCore {
    pub inner: Curve,
}

#[pymethods]
impl CurveCore {
    #[new]
    fn new(
        control_points: PyReadonlyArrayDyn<'_, f64>,
        shape: PyReadonlyArrayDyn<'_, f64>,
        domain: &str,
    ) -> PyResult<Self> {
        let polygon = polygon_from(&control_points)?;
        let lam = shape_from(&shape)?;
        let inner = Curve::new(polygon, lam, domain_from(domain)?).map_err(to_py)?;
        Ok(CurveCore { inner })
    }

    fn dim(&self) -> usize {
        self.inner.polygon().dim()
    }

    fn evaluate<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ts = ts_from(&t)?;
        let rows: Vec<[f64; 3]> = ts.iter().map(|&x| self.inner.point(x).expect("t checked")).collect();
        Ok(points_out(py, &rows, self.dim()))
    }

    fn derivative<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
        order: usize,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let ts = ts_from(&t)?;
        let rows = ts.iter().map(|&x| self.inner.derivative(x, order)).collect::<Result<Vec<_>, Error>>();
        Ok(points_out(py, &rows.map_err(to_py)?, self.dim()))
    }

    fn curvature<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ts = ts_from(&t)?;
        let v: Vec<f64> = ts.iter().map(|&x| self.inner.curvature(x).expect("t checked")).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    fn torsion<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ts = ts_from(&t)?;
        let v: Vec<f64> = ts.iter().map(|&x| self.inner.torsion(x).expect("t checked")).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    fn arc_length<'py>(
        &self,
        py: Python<'py>,
        t: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ts = ts_from(&t)?;
        let v: Vec<f64> = ts.iter().map(|&x| self.inner.arc_length(x).expect("t checked")).collect();
        Ok(PyArray1::from_vec(py, v))
    }

    fn parameter_at_length<'py>(
        &self,
        py: Python<'py>,
        s: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let ss = slice(&s, "s", "(n,)", |sh| sh.len() == 1)?;
        let v = ss.iter().map(|&x| self.inner.parameter_at_length(x)).collect::<Result<Vec<_>, Error>>();
        Ok(PyArray1::from_vec(py, v.map_err(to_py)?))
    }

    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// arc_length_points(n_points) -> (t (n,), s (n,)): n points of constant arc-length
    /// spacing, s the normalised arc length i/(n-1).
    fn arc_length_points<'py>(&self, py: Python<'py>, n_points: usize) -> PyResult<Pair1<'py>> {
        let p = py.detach(|| arc_length_points(&self.inner, n_points)).map_err(to_py)?;
        Ok((PyArray1::from_vec(py, p.t), PyArray1::from_vec(py, p.s)))
    }

    fn jerk_energy(&self) -> f64 {
        self.inner.jerk_energy()
    }

    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.inner.metrics();
        let d = PyDict::new(py);
        for (k, v) in metric_fields(&m) {
            d.set_item(k, v)?;
        }
        Ok(d)
    }

    fn power_coefficients<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        points_out(py, self.inner.power_coefficients(), self.dim())
    }

    /// The affine-in-λ parts of the power form: (base (5, dim), terms (3, 5, dim)) with
    /// r(t; λ) = Σ_j (base_j + Σ_k λ_k terms_kj) t^j; terms_k = w_k ⊗ E_k.
    #[allow(clippy::type_complexity)]
    fn affine_parts<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray3<f64>>) {
        let (base, terms) = self.inner.polygon().affine_parts();
        let d = self.dim();
        let flat: Vec<f64> =
            terms.iter().flat_map(|t| t.iter().flat_map(move |r| r[..d].iter().copied())).collect();
        let terms = Array3::from_shape_vec((3, 5, d), flat).expect("3 x 5 x dim");
        (points_out(py, base, d), terms.into_pyarray(py))
    }

    fn jerk_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let m = self.inner.polygon().jerk_matrix();
        let flat: Vec<f64> = m.iter().flatten().copied().collect();
        Array2::from_shape_vec((4, 4), flat).expect("4x4").into_pyarray(py)
    }
}

/// The columns of the batch metrics, in order: the one list of their names (Python's
/// `opah.METRICS` is this tuple).
pub const METRIC_NAMES: [&str; 6] =
    ["length", "curvature_energy", "jerk_energy", "mean_curvature", "mean_abs_torsion", "distance_objective"];

/// The six metric columns of `out` into `d`, named as [`METRIC_NAMES`].
pub fn set_metric_columns(d: &Bound<'_, PyDict>, out: &[Metrics]) -> PyResult<()> {
    let mut cols: [Vec<f64>; 6] = Default::default();
    for c in cols.iter_mut() {
        c.reserve_exact(out.len());
    }
    for m in out {
        for (c, (_, v)) in cols.iter_mut().zip(metric_fields(m)) {
            c.push(v);
        }
    }
    for (name, col) in METRIC_NAMES.iter().zip(cols) {
        d.set_item(*name, PyArray1::from_vec(d.py(), col))?;
    }
    Ok(())
}

pub fn metric_fields(m: &Metrics) -> [(&'static str, f64); 6] {
    [
        (METRIC_NAMES[0], m.length),
        (METRIC_NAMES[1], m.curvature_energy),
        (METRIC_NAMES[2], m.jerk_energy),
        (METRIC_NAMES[3], m.mean_curvature),
        (METRIC_NAMES[4], m.mean_abs_torsion),
        (METRIC_NAMES[5], m.distance_objective),
    ]
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CurveCore>()?;
    m.add_function(wrap_pyfunction!(basis, m)?)?;
    m.add("METRIC_NAMES", PyTuple::new(m.py(), METRIC_NAMES)?)?;
    Ok(())
}
