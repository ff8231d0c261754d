//! Several dense sweep blocks of one polygon in one core call, reduced, for Python
//! (opah.engine.dense_chunk).

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyReadonlyArrayDyn};
use opah_core::curve::Domain;
use opah_core::dense_chunk::{
    dense_chunk as core_chunk, ChunkArchive, ChunkBlock, DenseChunk, DenseChunkInput,
};
use opah_core::Error;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::cancel::{token, CancelToken};
use crate::convert::{polygon_from, rows3};
use crate::dense_block::{cells_from, op_terms_from, CellsArg};
use crate::error::to_py;
use crate::reduce::{ints, rows4, set_stats};
use crate::scene::{options_of, SceneCore};

type BlockArg<'py> = (PyReadonlyArrayDyn<'py, f64>, PyReadonlyArrayDyn<'py, i64>);
type ArchiveArg<'py> = ([f64; 4], [f64; 4], PyReadonlyArrayDyn<'py, f64>);

/// dense_chunk(control_points (4, 3), polygon, blocks, scene, tool_radius, margin, op_terms,
/// summary, best, cells=None, archive=None, cancel=None) -> dict: the blocks of polygon
/// `polygon` as dense_block evaluates them, reduced over the chunk.
///
/// `blocks`: [(shapes (2n, 3), samples (n,) int64)], each block's rows the n pairs' first
/// curves, then their partners'. `op_terms` and `cells` as dense_block's; `best`: K of the
/// best pairs kept (0: none); `archive`: (lo, widths, hint (h, 4)) of the ε-archive, or None.
///
/// Returns "counts" (3,) int64 (curves, valid curves, valid pairs); with `summary` the
/// segment_stats entries of the seven rows (METRICS, then OP) merged over the chunk (their
/// "sum" nan), "block_sums" (blocks, 7) (each block's correctly rounded sums, nan where it
/// has no finite value or overflowed) and "overflow" (a block's sum overflowed); the best
/// pairs by (OP_sum, sample) as "best_sample" (k,), "best_shape" (k, 2, 3), "best_metrics"
/// (k, 2, 6), "best_op" (k, 2); the archive by (sample, side) as "archive_sample",
/// "archive_side" (a,) int64, "archive_objectives" (a, 4), "archive_shape" (a, 3). Releases
/// the GIL; a cancelled token raises Cancelled.
#[pyfunction]
#[pyo3(signature = (control_points, polygon, blocks, scene, tool_radius, margin, op_terms, summary, best, cells=None, archive=None, cancel=None))]
#[allow(clippy::too_many_arguments)]
pub fn dense_chunk<'py>(
    py: Python<'py>,
    control_points: PyReadonlyArrayDyn<'py, f64>,
    polygon: i64,
    blocks: Vec<BlockArg<'py>>,
    scene: &SceneCore,
    tool_radius: f64,
    margin: f64,
    op_terms: Vec<(usize, Option<f64>, f64)>,
    summary: bool,
    best: usize,
    cells: Option<CellsArg<'py>>,
    archive: Option<ArchiveArg<'py>>,
    cancel: Option<&CancelToken>,
) -> PyResult<Bound<'py, PyDict>> {
    let cancel = token(cancel);
    let points = polygon_from(&control_points)?;
    let mut chunk = Vec::with_capacity(blocks.len());
    for (shapes, samples) in &blocks {
        let rows = rows3(shapes, "shapes")?;
        if rows.len() % 2 != 0 {
            return Err(to_py(Error::shape("shapes", "(2n, 3)", format!("({}, 3)", rows.len()))));
        }
        chunk.push(ChunkBlock { shapes: rows, samples: ints(samples, "samples", rows.len() / 2)? });
    }
    let op = op_terms_from(&op_terms)?;
    let cells = cells_from(&cells)?;
    let archive = match &archive {
        None => None,
        Some((lo, widths, hint)) => {
            Some(ChunkArchive { lo: *lo, widths: *widths, hint: rows4(hint, "hint")? })
        }
    };
    let scene = scene.inner.clone();
    let input = DenseChunkInput {
        polygon: &points,
        polygon_index: polygon,
        blocks: &chunk,
        cells,
        scene: &scene,
        clearance: options_of(Domain::Any, tool_radius, Some(margin), None),
        op: &op,
        summary,
        best,
        archive,
    };
    let out = py.detach(|| core_chunk(&input, &cancel)).map_err(to_py)?;
    let d = PyDict::new(py);
    d.set_item("counts", out.counts.to_vec().into_pyarray(py))?;
    if summary {
        set_stats(&d, &out.stats, 1, 7)?;
        let sums: Vec<f64> = out.block_sums.iter().flatten().map(|s| s.unwrap_or(f64::NAN)).collect();
        let sums = Array2::from_shape_vec((out.block_sums.len(), 7), sums).expect("blocks x 7");
        d.set_item("block_sums", sums.into_pyarray(py))?;
        d.set_item("overflow", out.overflow)?;
    }
    set_best(&d, &out)?;
    set_archive(&d, &out)?;
    Ok(d)
}

fn set_best(d: &Bound<'_, PyDict>, out: &DenseChunk) -> PyResult<()> {
    let py = d.py();
    let k = out.best.len();
    let sample: Vec<i64> = out.best.iter().map(|p| p.sample).collect();
    let shape: Vec<f64> = out.best.iter().flat_map(|p| p.shape.into_iter().flatten()).collect();
    let metrics: Vec<f64> = out.best.iter().flat_map(|p| p.metrics.into_iter().flatten()).collect();
    let op: Vec<f64> = out.best.iter().flat_map(|p| p.op).collect();
    d.set_item("best_sample", sample.into_pyarray(py))?;
    d.set_item("best_shape", Array3::from_shape_vec((k, 2, 3), shape).expect("k x 2 x 3").into_pyarray(py))?;
    d.set_item(
        "best_metrics",
        Array3::from_shape_vec((k, 2, 6), metrics).expect("k x 2 x 6").into_pyarray(py),
    )?;
    d.set_item("best_op", Array2::from_shape_vec((k, 2), op).expect("k x 2").into_pyarray(py))?;
    Ok(())
}

fn set_archive(d: &Bound<'_, PyDict>, out: &DenseChunk) -> PyResult<()> {
    let py = d.py();
    let a = out.archive.len();
    let sample: Vec<i64> = out.archive.iter().map(|c| c.sample).collect();
    let side: Vec<i64> = out.archive.iter().map(|c| c.side).collect();
    let obj: Vec<f64> = out.archive.iter().flat_map(|c| c.objectives).collect();
    let shape: Vec<f64> = out.archive.iter().flat_map(|c| c.shape).collect();
    d.set_item("archive_sample", sample.into_pyarray(py))?;
    d.set_item("archive_side", side.into_pyarray(py))?;
    d.set_item("archive_objectives", Array2::from_shape_vec((a, 4), obj).expect("a x 4").into_pyarray(py))?;
    d.set_item("archive_shape", Array2::from_shape_vec((a, 3), shape).expect("a x 3").into_pyarray(py))?;
    Ok(())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(dense_chunk, m)?)?;
    Ok(())
}
