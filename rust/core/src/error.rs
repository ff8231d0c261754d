//! The one error type of the core. Every input-error variant names the argument it is about, so
//! the Python layer can raise an exception whose message points at the caller's mistake;
//! [`Error::Cancelled`] is the one variant that is not about an input.

use std::fmt;

/// An input the core refuses, with the argument (or field) it concerns.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Error {
    /// NaN or ±inf where a finite number is required.
    NonFinite { arg: String, detail: String },
    /// An array of the wrong shape, e.g. 5 control points or shapes of width 2.
    Shape { arg: String, expected: String, got: String },
    /// A shape parameter λ outside the allowed box.
    Domain { arg: String, detail: String },
    /// Geometry that defines no curve or solid: P0 = P3, all points equal, a flat mesh.
    Degenerate { arg: String, detail: String },
    /// Any other invalid argument value (a negative radius, an unknown option).
    Invalid { arg: String, detail: String },
    /// The caller cancelled the computation through a [`crate::Cancel`] token.
    Cancelled,
}

impl Error {
    pub fn non_finite(arg: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::NonFinite { arg: arg.into(), detail: detail.into() }
    }
    pub fn shape(arg: impl Into<String>, expected: impl Into<String>, got: impl Into<String>) -> Self {
        Error::Shape { arg: arg.into(), expected: expected.into(), got: got.into() }
    }
    pub fn domain(arg: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::Domain { arg: arg.into(), detail: detail.into() }
    }
    pub fn degenerate(arg: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::Degenerate { arg: arg.into(), detail: detail.into() }
    }
    pub fn invalid(arg: impl Into<String>, detail: impl Into<String>) -> Self {
        Error::Invalid { arg: arg.into(), detail: detail.into() }
    }
    /// The argument (or field) the error is about (empty for [`Error::Cancelled`]).
    pub fn arg(&self) -> &str {
        match self {
            Error::NonFinite { arg, .. }
            | Error::Shape { arg, .. }
            | Error::Domain { arg, .. }
            | Error::Degenerate { arg, .. }
            | Error::Invalid { arg, .. } => arg,
            Error::Cancelled => "",
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::NonFinite { arg, detail } => write!(f, "{arg}: {detail}"),
            Error::Shape { arg, expected, got } => {
                write!(f, "{arg}: expected an array of shape {expected}, got {got}")
            }
            Error::Domain { arg, detail }
            | Error::Degenerate { arg, detail }
            | Error::Invalid { arg, detail } => write!(f, "{arg}: {detail}"),
            Error::Cancelled => write!(f, "cancelled"),
        }
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;

/// Fails with [`Error::NonFinite`] naming `arg[index]` if any value is NaN or inf.
pub fn check_finite(arg: &str, values: &[f64], width: usize) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            let at = if width > 1 {
                format!("{}[{}, {}]", arg, i / width, i % width)
            } else {
                format!("{arg}[{i}]")
            };
            Err(Error::non_finite(arg, format!("{at} = {} is not finite", values[i])))
        }
    }
}
