//! The cancellation token for Python: a handle on a core [`Cancel`] flag.

use opah_core::Cancel;
use pyo3::prelude::*;

/// CancelToken(): pass as `cancel=` to the batch functions; `.cancel()` from any thread makes
/// the running call raise `opah.errors.Cancelled` within one chunk of samples.
#[pyclass(module = "opah._core", frozen)]
#[derive(Default)]
pub struct CancelToken {
    pub inner: Cancel,
}

#[pymethods]
impl CancelToken {
    #[new]
    fn new() -> Self {
        CancelToken::default()
    }

    /// Requests cancellation (idempotent, thread-safe, callable while a batch call runs).
    fn cancel(&self) {
        self.inner.cancel();
    }

    /// Whether cancel() was called.
    #[getter]
    fn is_cancelled(&self) -> bool {
        self.inner.is_cancelled()
    }

    fn __repr__(&self) -> String {
        format!("CancelToken(cancelled={})", if self.inner.is_cancelled() { "True" } else { "False" })
    }
}

/// The core token behind an optional Python one (a fresh, never-cancelled one for None).
pub fn token(cancel: Option<&CancelToken>) -> Cancel {
    cancel.map(|c| c.inner.clone()).unwrap_or_default()
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<CancelToken>()?;
    Ok(())
}
