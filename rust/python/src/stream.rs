//! The λ stream of a sweep block for Python (opah.engine.stream): numpy's draws, in Rust.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArrayDyn};
use opah_core::stream::{batch_shapes, block_shapes, block_unit, SeedSequence, UnitMap};
use pyo3::prelude::*;

use crate::convert::slice;
use crate::error::to_py;

fn seed(entropy: Vec<u32>, spawn_key: Vec<u32>, pool_size: usize) -> PyResult<SeedSequence> {
    SeedSequence::new(&entropy, &spawn_key, pool_size).map_err(to_py)
}

fn pairs_out<'py>(py: Python<'py>, rows: [Vec<[f64; 3]>; 2]) -> Bound<'py, PyArray3<f64>> {
    let n = rows[0].len();
    let flat: Vec<f64> = rows.iter().flat_map(|side| side.iter().flatten().copied()).collect();
    Array3::from_shape_vec((2, n, 3), flat).expect("2 x n x 3").into_pyarray(py)
}

/// stream_unit(entropy, spawn_key, pool_size, n) -> (n, 6): `Generator(PCG64(SeedSequence(...)))
/// .random((n, 6))`, entropy and spawn key given as numpy's 32-bit words.
#[pyfunction]
pub fn stream_unit<'py>(
    py: Python<'py>,
    entropy: Vec<u32>,
    spawn_key: Vec<u32>,
    pool_size: usize,
    n: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let ss = seed(entropy, spawn_key, pool_size)?;
    let flat: Vec<f64> = py.detach(|| block_unit(&ss, n).into_iter().flatten().collect());
    Ok(Array2::from_shape_vec((n, 6), flat).expect("n x 6").into_pyarray(py))
}

/// stream_shapes(entropy, spawn_key, pool_size, n, low, high) -> (2, n, 3): the block's λ
/// (side 0) and λ* (side 1), `ShapeBox(low, high).from_unit` of the draws of `stream_unit`.
#[pyfunction]
pub fn stream_shapes<'py>(
    py: Python<'py>,
    entropy: Vec<u32>,
    spawn_key: Vec<u32>,
    pool_size: usize,
    n: usize,
    low: [f64; 3],
    high: [f64; 3],
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let ss = seed(entropy, spawn_key, pool_size)?;
    let map = UnitMap::new(low, high);
    let rows = py.detach(|| block_shapes(&ss, n, &map));
    Ok(pairs_out(py, rows))
}

/// stream_shapes_batch(entropy, spawn_prefix, pool_size, keys, low, high) -> (2, N, 3): the
/// blocks `keys` [(polygon, block, n), …] of `stream_shapes` one after another, block (k, b)
/// with spawn key `spawn_prefix` + k's words + b's words; drawn in parallel, GIL released.
#[pyfunction]
pub fn stream_shapes_batch<'py>(
    py: Python<'py>,
    entropy: Vec<u32>,
    spawn_prefix: Vec<u32>,
    pool_size: usize,
    keys: Vec<(u64, u64, usize)>,
    low: [f64; 3],
    high: [f64; 3],
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let map = UnitMap::new(low, high);
    let rows = py.detach(|| batch_shapes(&entropy, &spawn_prefix, pool_size, &keys, &map)).map_err(to_py)?;
    Ok(pairs_out(py, rows))
}

/// unit_shapes(u (n, 6), low, high) -> (2, n, 3): the map of `stream_shapes` on given variates
/// (e.g. a Sobol block).
#[pyfunction]
pub fn unit_shapes<'py>(
    py: Python<'py>,
    u: PyReadonlyArrayDyn<'py, f64>,
    low: [f64; 3],
    high: [f64; 3],
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let data = slice(&u, "u", "(n, 6)", |s| s.len() == 2 && s[1] == 6)?;
    let map = UnitMap::new(low, high);
    let rows = data.as_chunks::<6>().0;
    let side = |o: usize| rows.iter().map(|r| map.map([r[o], r[o + 1], r[o + 2]])).collect();
    Ok(pairs_out(py, [side(0), side(3)]))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(stream_unit, m)?)?;
    m.add_function(wrap_pyfunction!(stream_shapes, m)?)?;
    m.add_function(wrap_pyfunction!(stream_shapes_batch, m)?)?;
    m.add_function(wrap_pyfunction!(unit_shapes, m)?)?;
    Ok(())
}
