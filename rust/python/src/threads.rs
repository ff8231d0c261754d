//! ThreadPool: a rayon pool of a chosen size for the batch calls. `pool.install(f)` runs the
//! Python callable `f` on one of the pool's threads, so every parallel core call `f` makes
//! (batch_metrics, batch_clearance) uses this pool instead of rayon's global one. This is how
//! `opah.sweep(threads=n)` and sweep workers sharing a machine choose their thread count per
//! call. Results never depend on the count: the batch calls are per sample.

use pyo3::prelude::*;

use crate::error::OpahError;

#[pyclass(frozen, module = "opah._core")]
pub struct ThreadPool {
    pool: rayon::ThreadPool,
}

#[pymethods]
impl ThreadPool {
    #[new]
    fn new(threads: usize) -> PyResult<Self> {
        if threads == 0 {
            return Err(OpahError::new_err("threads: must be ≥ 1, got 0"));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("opah-pool-{i}"))
            .build()
            .map_err(|e| OpahError::new_err(format!("threads: cannot start {threads} threads ({e})")))?;
        Ok(Self { pool })
    }

    /// The number of threads.
    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// install(f) -> f(): calls `f` on a pool thread and returns its result (or raises its
    /// exception). The calling thread waits with the GIL released.
    fn install(&self, py: Python<'_>, f: Py<PyAny>) -> PyResult<Py<PyAny>> {
        py.detach(|| self.pool.install(|| Python::attach(|py| f.call0(py))))
    }
}

/// global_threads() -> int: the threads of rayon's global pool (the batch calls' pool outside
/// any `ThreadPool.install`; started on first use, RAYON_NUM_THREADS or all cores).
#[pyfunction]
fn global_threads(py: Python<'_>) -> usize {
    py.detach(rayon::current_num_threads)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ThreadPool>()?;
    m.add_function(wrap_pyfunction!(global_threads, m)?)?;
    Ok(())
}
