//! Maps each core error to a Python exception. Input errors subclass
//! `opah.OpahError(ValueError)`; `Cancelled` does not, since it is not about bad input.
//!
//! As pydantic-core's errors carry `loc`, every input error carries where it is: `exc.arg`,
//! the argument's path (`"obstacles[1].radius"`), and `exc.loc`, the same as a tuple of names
//! and indices (`("obstacles", 1, "radius")`, `("shapes", 7, 2)` for λ3 of row 7). An
//! OpahError raised in Python has `arg = None` and `loc = ()` unless it sets them.

use opah_core::error::{Index, Location};
use opah_core::Error;
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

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

/// `exc.loc` of a location, as pydantic-core's: names and indices, outermost first.
fn loc<'py>(py: Python<'py>, at: &Location) -> PyResult<Bound<'py, PyTuple>> {
    let mut parts: Vec<Bound<'py, PyAny>> = Vec::with_capacity(5);
    if let Some(i) = at.obstacle {
        parts.push("obstacles".into_pyobject(py)?.into_any());
        parts.push(i.into_pyobject(py)?.into_any());
    }
    parts.push(at.arg.as_str().into_pyobject(py)?.into_any());
    let index = match at.index {
        Index::Whole => vec![],
        Index::Item(i) | Index::Row(i) => vec![i],
        Index::Cell(r, c) => vec![r, c],
        Index::Lambda { row: None, k } => vec![k],
        Index::Lambda { row: Some(r), k } => vec![r, k],
    };
    for i in index {
        parts.push(i.into_pyobject(py)?.into_any());
    }
    PyTuple::new(py, parts)
}

fn locate(py: Python<'_>, err: &PyErr, at: &Location) -> PyResult<()> {
    let value = err.value(py);
    value.setattr("arg", at.path())?;
    value.setattr("loc", loc(py, at)?)
}

pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    let err = match e {
        Error::NonFinite { .. } => NonFiniteError::new_err(msg),
        Error::Shape { .. } => ArrayShapeError::new_err(msg),
        Error::Domain { .. } => DomainError::new_err(msg),
        Error::Degenerate { .. } => DegenerateError::new_err(msg),
        Error::Invalid { .. } => OpahError::new_err(msg),
        Error::Cancelled => Cancelled::new_err(msg),
    };
    if let Some(at) = e.location() {
        // Attributes that cannot be set leave the message, which says the same.
        Python::attach(|py| locate(py, &err, at).ok());
    }
    err
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // Defaults on the class, so every OpahError has them (one raised in Python too).
    let base = py.get_type::<OpahError>();
    base.setattr("arg", py.None())?;
    base.setattr("loc", PyTuple::empty(py))?;
    m.add("OpahError", base)?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("ArrayShapeError", py.get_type::<ArrayShapeError>())?;
    m.add("DomainError", py.get_type::<DomainError>())?;
    m.add("DegenerateError", py.get_type::<DegenerateError>())?;
    m.add("Cancelled", py.get_type::<Cancelled>())?;
    Ok(())
}
