//! Maps each core error to a Python exception. Input errors subclass
//! `opah.OpahError(ValueError)`; `Cancelled` does not, since it is not about bad input.

use opah_core::Error;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;

create_exception!(opah, OpahError, PyValueError, "Base class of every error opah raises for bad input.");
create_exception!(opah, NonFiniteError, OpahError, "NaN or inf where a finite number is required.");
create_exception!(opah, ArrayShapeError, OpahError, "An array argument has the wrong shape.");
create_exception!(opah, DomainError, OpahError, "A shape parameter λ lies outside the allowed box.");
create_exception!(
    opah,
    DegenerateError,
    OpahError,
    "Geometry that defines no curve or solid (e.g. P0 = P3)."
);
create_exception!(
    opah,
    Cancelled,
    PyException,
    "The computation was cancelled through its CancelToken; no partial result is returned."
);

pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::NonFinite { .. } => NonFiniteError::new_err(msg),
        Error::Shape { .. } => ArrayShapeError::new_err(msg),
        Error::Domain { .. } => DomainError::new_err(msg),
        Error::Degenerate { .. } => DegenerateError::new_err(msg),
        Error::Invalid { .. } => OpahError::new_err(msg),
        Error::Cancelled => Cancelled::new_err(msg),
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("OpahError", py.get_type::<OpahError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("ArrayShapeError", py.get_type::<ArrayShapeError>())?;
    m.add("DomainError", py.get_type::<DomainError>())?;
    m.add("DegenerateError", py.get_type::<DegenerateError>())?;
    m.add("Cancelled", py.get_type::<Cancelled>())?;
    Ok(())
}
