//! The one error type of the core. Every input-error variant carries a structured
//! [`Location`] — the argument, the obstacle it belongs to, the row and column of the bad
//! value — so callers can add context (an obstacle's index, a sample's row) without
//! rewriting message strings, and the Python layer raises an exception whose message points
//! at the caller's mistake. [`Error::Cancelled`] is the one variant that is not about an input.
//!
//! Messages read `<location> = <value> <detail>` when the bad value is known, else
//! `<location>: <detail>`; the location is formatted in one place ([`Location`]'s `Display`):
//! `control_points[1, 2]`, `t[4]`, `shapes row 7, λ3`, `obstacles[2].faces row 5`.

use std::fmt;

/// Which element of an argument an error is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Index {
    /// The argument as a whole (a scalar, or an array of the wrong shape).
    #[default]
    Whole,
    /// Element i of a 1-D array: `t[4]`.
    Item(usize),
    /// Row r, column c of a 2-D array: `control_points[1, 2]`.
    Cell(usize, usize),
    /// Row r of a 2-D array as a whole: `faces row 5`.
    Row(usize),
    /// Shape parameter λ_{k+1} of one λ (`shape λ2`) or of row r of many (`shapes row 7, λ3`).
    Lambda { row: Option<usize>, k: usize },
}

/// Where a bad input is: the argument (or field), the obstacle it belongs to, the element.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Location {
    /// The argument or field name, as the caller spells it: "control_points", "radius".
    pub arg: String,
    /// The index of the obstacle (in the scene's list) whose field this is.
    pub obstacle: Option<usize>,
    /// The element of the argument.
    pub index: Index,
}

impl Location {
    /// The argument `arg` as a whole.
    pub fn new(arg: impl Into<String>) -> Self {
        Location { arg: arg.into(), obstacle: None, index: Index::Whole }
    }
    /// The same argument, at element `index`.
    pub fn at(mut self, index: Index) -> Self {
        self.index = index;
        self
    }
    /// Element `i` of a flat array of rows of `width` values: a cell (width > 1) or an item.
    pub fn flat(self, i: usize, width: usize) -> Self {
        if width > 1 {
            self.at(Index::Cell(i / width, i % width))
        } else {
            self.at(Index::Item(i))
        }
    }
    /// The same location, as a field of obstacle `i`.
    pub fn in_obstacle(mut self, i: usize) -> Self {
        self.obstacle = Some(i);
        self
    }
    /// The argument's path without the element: `obstacles[2].points`, `shapes`.
    pub fn path(&self) -> String {
        match self.obstacle {
            Some(i) => format!("obstacles[{i}].{}", self.arg),
            None => self.arg.clone(),
        }
    }
}

impl From<&str> for Location {
    fn from(arg: &str) -> Self {
        Location::new(arg)
    }
}

impl From<String> for Location {
    fn from(arg: String) -> Self {
        Location::new(arg)
    }
}

impl From<&String> for Location {
    fn from(arg: &String) -> Self {
        Location::new(arg.clone())
    }
}

/// The one location formatter.
impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let path = self.path();
        match self.index {
            Index::Whole => write!(f, "{path}"),
            Index::Item(i) => write!(f, "{path}[{i}]"),
            Index::Cell(r, c) => write!(f, "{path}[{r}, {c}]"),
            Index::Row(r) => write!(f, "{path} row {r}"),
            Index::Lambda { row: None, k } => write!(f, "{path} λ{}", k + 1),
            Index::Lambda { row: Some(r), k } => write!(f, "{path} row {r}, λ{}", k + 1),
        }
    }
}

/// A number as a message shows it: plainly, or in exponent form when very large or small.
fn show(v: f64) -> String {
    let a = v.abs();
    if a.is_finite() && a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// An input the core refuses, with where it is.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// NaN or ±inf where a finite number is required.
    NonFinite { at: Location, value: Option<f64>, detail: String },
    /// An array of the wrong shape, e.g. 5 control points or shapes of width 2.
    Shape { at: Location, expected: String, got: String },
    /// A shape parameter λ outside the allowed box.
    Domain { at: Location, value: Option<f64>, detail: String },
    /// Geometry that defines no curve or solid: P0 = P3, all points equal, a flat mesh.
    Degenerate { at: Location, value: Option<f64>, detail: String },
    /// Any other invalid argument value (a negative radius, an unknown option).
    Invalid { at: Location, value: Option<f64>, detail: String },
    /// The caller cancelled the computation through a [`crate::Cancel`] token.
    Cancelled,
}

/// The location of every located variant: the one match behind [`Error::location`] and
/// `Error::location_mut` (the binding mode, `&` or `&mut`, follows the scrutinee).
macro_rules! located {
    ($e:expr) => {
        match $e {
            Error::NonFinite { at, .. }
            | Error::Shape { at, .. }
            | Error::Domain { at, .. }
            | Error::Degenerate { at, .. }
            | Error::Invalid { at, .. } => Some(at),
            Error::Cancelled => None,
        }
    };
}

impl Error {
    pub fn non_finite(at: impl Into<Location>, detail: impl Into<String>) -> Self {
        Error::NonFinite { at: at.into(), value: None, detail: detail.into() }
    }
    pub fn shape(at: impl Into<Location>, expected: impl Into<String>, got: impl Into<String>) -> Self {
        Error::Shape { at: at.into(), expected: expected.into(), got: got.into() }
    }
    pub fn domain(at: impl Into<Location>, detail: impl Into<String>) -> Self {
        Error::Domain { at: at.into(), value: None, detail: detail.into() }
    }
    pub fn degenerate(at: impl Into<Location>, detail: impl Into<String>) -> Self {
        Error::Degenerate { at: at.into(), value: None, detail: detail.into() }
    }
    pub fn invalid(at: impl Into<Location>, detail: impl Into<String>) -> Self {
        Error::Invalid { at: at.into(), value: None, detail: detail.into() }
    }

    /// The same error, naming the bad value: the message reads `<location> = <value> <detail>`.
    pub fn with_value(mut self, v: f64) -> Self {
        match &mut self {
            Error::NonFinite { value, .. }
            | Error::Domain { value, .. }
            | Error::Degenerate { value, .. }
            | Error::Invalid { value, .. } => *value = Some(v),
            Error::Shape { .. } | Error::Cancelled => {}
        }
        self
    }

    /// Where the error is (None for [`Error::Cancelled`]).
    pub fn location(&self) -> Option<&Location> {
        located!(self)
    }

    fn location_mut(&mut self) -> Option<&mut Location> {
        located!(self)
    }

    /// The argument's path, e.g. `obstacles[1].radius` (empty for [`Error::Cancelled`]).
    pub fn arg(&self) -> String {
        self.location().map(Location::path).unwrap_or_default()
    }

    /// The same error, located in obstacle `i` of a scene.
    pub fn in_obstacle(mut self, i: usize) -> Self {
        if let Some(at) = self.location_mut() {
            at.obstacle = Some(i);
        }
        self
    }

    /// The same error, located in row `r` of a batch of shape parameters (its λ column kept).
    pub fn in_row(mut self, r: usize) -> Self {
        if let Some(at) = self.location_mut() {
            at.index = match at.index {
                Index::Lambda { k, .. } => Index::Lambda { row: Some(r), k },
                _ => Index::Row(r),
            };
        }
        self
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Shape { at, expected, got } => {
                write!(f, "{at}: expected an array of shape {expected}, got {got}")
            }
            Error::NonFinite { at, value, detail }
            | Error::Domain { at, value, detail }
            | Error::Degenerate { at, value, detail }
            | Error::Invalid { at, value, detail } => match value {
                Some(v) => write!(f, "{at} = {} {detail}", show(*v)),
                None => write!(f, "{at}: {detail}"),
            },
            Error::Cancelled => write!(f, "cancelled"),
        }
    }
}

impl std::error::Error for Error {}

pub type Result<T> = std::result::Result<T, Error>;

/// Fails with [`Error::NonFinite`] at the first NaN or inf of `values` (rows of `width`).
pub fn check_finite(arg: &str, values: &[f64], width: usize) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => {
            Err(Error::non_finite(Location::new(arg).flat(i, width), "is not finite").with_value(values[i]))
        }
    }
}

/// The largest magnitude accepted for a coordinate, radius or half-extent of a polygon or an
/// obstacle. The closed-form distances multiply up to four coordinates' worth of numbers
/// (segment–segment: |d1|²|d2|²), so 1e50 keeps every intermediate below 1e300 with room for
/// the curve's own spread (see [`MAX_ABS_SHAPE`]); plant coordinates in any unit are far below.
pub const MAX_COORDINATE: f64 = 1e50;

/// The largest |λ| accepted in any domain: the curve's coefficients are λ × polygon edges, and
/// its metrics square them (jerk) or cube them (curvature's |r'|³), so |λ| ≤ 1e20 with
/// coordinates ≤ [`MAX_COORDINATE`] keeps every metric finite.
pub const MAX_ABS_SHAPE: f64 = 1e20;

/// Checks that every value is finite and at most [`MAX_COORDINATE`] in magnitude.
pub fn check_coordinates(arg: &str, values: &[f64], width: usize) -> Result<()> {
    check_finite(arg, values, width)?;
    match values.iter().position(|v| v.abs() > MAX_COORDINATE) {
        None => Ok(()),
        Some(i) => Err(Error::invalid(
            Location::new(arg).flat(i, width),
            format!(
                "exceeds {MAX_COORDINATE:e} in magnitude: distances would overflow float64 (rescale \
                 the scene's units)"
            ),
        )
        .with_value(values[i])),
    }
}

/// Checks that one scalar (a margin, a tool radius) is at most [`MAX_COORDINATE`] in
/// magnitude, with the message [`check_coordinates`] gives.
pub fn check_magnitude(arg: &str, value: f64) -> Result<()> {
    if value.abs() > MAX_COORDINATE {
        return Err(Error::invalid(
            arg,
            format!(
                "exceeds {MAX_COORDINATE:e} in magnitude: distances would overflow float64 (rescale \
                 the scene's units)"
            ),
        )
        .with_value(value));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn locations_format_in_one_place() {
        let e = check_finite("control_points", &[0.0, 1.0, 2.0, 3.0, f64::NAN, 5.0], 3).unwrap_err();
        assert_eq!(e.to_string(), "control_points[1, 1] = NaN is not finite");
        assert_eq!(e.location().unwrap().index, Index::Cell(1, 1));
        let e = check_coordinates("points", &[1.0, 2e50, 0.0], 3).unwrap_err().in_obstacle(4);
        assert!(e.to_string().starts_with("obstacles[4].points[0, 1] = 2e50 exceeds 1e50"), "{e}");
        assert_eq!(e.arg(), "obstacles[4].points");
        let e = check_finite("t", &[0.5, f64::INFINITY], 1).unwrap_err();
        assert_eq!(e.to_string(), "t[1] = inf is not finite");
        let lam = Location::new("shapes").at(Index::Lambda { row: None, k: 2 });
        let e = Error::domain(lam, "is outside [-1, 3)").with_value(3.5).in_row(7);
        assert_eq!(e.to_string(), "shapes row 7, λ3 = 3.5 is outside [-1, 3)");
        let e = Error::invalid("radius", "must be > 0, got 0").in_obstacle(1);
        assert_eq!(e.to_string(), "obstacles[1].radius: must be > 0, got 0");
        assert_eq!(Error::Cancelled.arg(), "");
        let e = check_magnitude("margin", 1e100).unwrap_err();
        assert_eq!(
            e.to_string(),
            "margin = 1e100 exceeds 1e50 in magnitude: distances would overflow float64 (rescale the \
             scene's units)"
        );
        assert!(check_magnitude("tool_radius", MAX_COORDINATE).is_ok());
    }

    #[test]
    fn a_batch_names_the_row_and_the_lambda() {
        use crate::curve::{metrics::check_shapes, shape::Domain};
        let mut shapes = vec![[0.0; 3]; 10];
        shapes[7][2] = 3.5;
        let e = check_shapes(&shapes, Domain::Nonnegative).unwrap_err();
        assert!(matches!(e, Error::Domain { .. }));
        assert_eq!(e.location().unwrap().index, Index::Lambda { row: Some(7), k: 2 });
        assert!(e.to_string().starts_with("shapes row 7, λ3 = 3.5 is outside [-1, 3)"), "{e}");
        shapes[7][2] = f64::NAN;
        let e = check_shapes(&shapes, Domain::Any).unwrap_err();
        assert_eq!(e.to_string(), "shapes row 7, λ3 = NaN is not finite");
        let e = Domain::Paper.check("shape", &[-2.0, 0.0, 0.0]).unwrap_err();
        assert!(e.to_string().starts_with("shape λ1 = -2 is outside (-2, 1)"), "{e}");
    }
}
