//! opah._core: the thin PyO3 layer over opah-core. It converts arrays (C-contiguous
//! float64), releases the GIL around parallel work and maps core errors to Python exceptions.
//! One file per concept, each with a `register` function.

use pyo3::prelude::*;

mod arm_clearance;
mod cancel;
mod cells;
mod convert;
mod curve;
mod dense_block;
mod dense_chunk;
mod error;
mod evaluate;
mod per_polygon;
mod reduce;
mod robot;
mod scene;
mod smoothness;
mod stream;
mod threads;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    error::register(m)?;
    cancel::register(m)?;
    curve::register(m)?;
    robot::register(m)?;
    scene::register(m)?;
    evaluate::register(m)?;
    arm_clearance::register(m)?;
    threads::register(m)?;
    stream::register(m)?;
    cells::register(m)?;
    smoothness::register(m)?;
    per_polygon::register(m)?;
    reduce::register(m)?;
    dense_block::register(m)?;
    dense_chunk::register(m)?;
    Ok(())
}
