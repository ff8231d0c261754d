//! What a sweep block reduces to, for Python (opah.engine.reducers): metric summaries per
//! segment and the ε-dominance archive.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use opah_core::reduce::{batch_segment_stats, epsilon_archive as core_archive, ArchiveInput, Stats};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::slice;
use crate::error::to_py;

pub fn ints<'a>(arr: &'a PyReadonlyArrayDyn<'_, i64>, arg: &str, n: usize) -> PyResult<&'a [i64]> {
    if arr.shape() != [n] {
        return Err(to_py(Error::shape(arg, format!("({n},)"), format!("{:?}", arr.shape()))));
    }
    arr.as_slice().map_err(|_| to_py(Error::invalid(arg, "the array must be C-contiguous")))
}

pub fn rows4<'a>(arr: &'a PyReadonlyArrayDyn<'_, f64>, arg: &str) -> PyResult<&'a [[f64; 4]]> {
    let data = slice(arr, arg, "(n, 4)", |s| s.len() == 2 && s[1] == 4)?;
    Ok(data.as_chunks::<4>().0)
}

/// segment_stats(values (C, n), offsets (s + 1,) int64) -> dict: the summary of each metric
/// row over each segment offsets[j]..offsets[j + 1] of the columns. "count", "nonfinite",
/// "zeros", "negatives" (s, C) int64; "min", "max", "sum" (s, C) float64 (sum: math.fsum's
/// correctly rounded value, nan on an intermediate overflow); the positive values' histogram
/// as "hist_offsets" (s·C + 1,) into "hist_ids", "hist_counts". Releases the GIL.
#[pyfunction]
pub fn segment_stats<'py>(
    py: Python<'py>,
    values: PyReadonlyArrayDyn<'py, f64>,
    offsets: PyReadonlyArrayDyn<'py, i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let data = slice(&values, "values", "(C, n)", |s| s.len() == 2)?;
    let (rows, n) = (values.shape()[0], values.shape()[1]);
    let segments = offsets.shape().first().copied().unwrap_or(0).saturating_sub(1);
    let off = ints(&offsets, "offsets", segments + 1)?;
    let mut bounds = Vec::with_capacity(off.len());
    for &o in off {
        match usize::try_from(o) {
            Ok(u) if u <= n && bounds.last().is_none_or(|&l| l <= u) => bounds.push(u),
            _ => return Err(to_py(Error::invalid("offsets", "must rise from 0 to at most n"))),
        }
    }
    let stats = py.detach(|| batch_segment_stats(data, rows, &bounds));
    let out = PyDict::new(py);
    set_stats(&out, &stats, segments, rows)?;
    Ok(out)
}

/// Puts the segment_stats entries of `stats` ((segment, metric) row-major) into `out`.
pub fn set_stats(out: &Bound<'_, PyDict>, stats: &[Stats], segments: usize, rows: usize) -> PyResult<()> {
    let py = out.py();
    let grid = |f: &dyn Fn(&Stats) -> i64| {
        Array2::from_shape_vec((segments, rows), stats.iter().map(f).collect()).expect("s x C")
    };
    let gridf = |f: &dyn Fn(&Stats) -> f64| {
        Array2::from_shape_vec((segments, rows), stats.iter().map(f).collect()).expect("s x C")
    };
    out.set_item("count", grid(&|s| s.count).into_pyarray(py))?;
    out.set_item("nonfinite", grid(&|s| s.nonfinite).into_pyarray(py))?;
    out.set_item("zeros", grid(&|s| s.zeros).into_pyarray(py))?;
    out.set_item("negatives", grid(&|s| s.negatives).into_pyarray(py))?;
    out.set_item("min", gridf(&|s| s.min).into_pyarray(py))?;
    out.set_item("max", gridf(&|s| s.max).into_pyarray(py))?;
    out.set_item("sum", gridf(&|s| s.sum.unwrap_or(f64::NAN)).into_pyarray(py))?;
    let mut hist_offsets = vec![0i64];
    let (mut ids, mut counts) = (Vec::new(), Vec::new());
    for s in stats {
        for &(id, c) in &s.histogram {
            ids.push(id);
            counts.push(c);
        }
        hist_offsets.push(ids.len() as i64);
    }
    out.set_item("hist_offsets", hist_offsets.into_pyarray(py))?;
    out.set_item("hist_ids", ids.into_pyarray(py))?;
    out.set_item("hist_counts", counts.into_pyarray(py))?;
    Ok(())
}

/// epsilon_archive(objectives (n, 4), polygon, sample, side (n,) int64, lo (4), widths (4),
/// hint (h, 4)) -> (k,) int64: the rows the ε-dominance archive keeps, sorted by (polygon,
/// sample, side); rows whose box a hint box dominates are left out. Objectives finite.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn epsilon_archive<'py>(
    py: Python<'py>,
    objectives: PyReadonlyArrayDyn<'py, f64>,
    polygon: PyReadonlyArrayDyn<'py, i64>,
    sample: PyReadonlyArrayDyn<'py, i64>,
    side: PyReadonlyArrayDyn<'py, i64>,
    lo: [f64; 4],
    widths: [f64; 4],
    hint: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let obj = rows4(&objectives, "objectives")?;
    let n = obj.len();
    if obj.iter().flatten().any(|v| !v.is_finite()) {
        return Err(to_py(Error::non_finite("objectives", "every objective must be finite")));
    }
    if !widths.iter().all(|w| w.is_finite() && *w > 0.0) || !lo.iter().all(|v| v.is_finite()) {
        return Err(to_py(Error::invalid("widths", "lo finite and widths finite and > 0")));
    }
    let input = ArchiveInput {
        objectives: obj,
        polygon: ints(&polygon, "polygon", n)?,
        sample: ints(&sample, "sample", n)?,
        side: ints(&side, "side", n)?,
        lo,
        widths,
    };
    let hint = rows4(&hint, "hint")?;
    let kept = py.detach(|| core_archive(&input, hint));
    Ok(kept.into_iter().map(|i| i as i64).collect::<Vec<_>>().into_pyarray(py))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(segment_stats, m)?)?;
    m.add_function(wrap_pyfunction!(epsilon_archive, m)?)?;
    Ok(())
}
