//! Shape parameters λ = (λ1, λ2, λ3) and the boxes they may live in.
//!
//! Three boxes matter (docs/design.md §1):
//! - the paper's stated box λ1 ∈ (-2, 1), λ2 ∈ (-1, 2), λ3 ∈ (-1, 3), the default for sampling;
//! - the *non-negativity* box λ1 ∈ (-3, 1], λ2 ∈ [-2, 2], λ3 ∈ [-1, 3), where every basis
//!   function stays ≥ 0, so the curve keeps the convex-hull property. Its ends λ1 = -3 and
//!   λ3 = 3 are left out because there the end speed vanishes and curvature is unbounded;
//! - any finite λ (the paper's own tables use values outside its box).

use crate::error::{Error, Index, Location, Result, MAX_ABS_SHAPE};

/// Which shape parameters a curve accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Domain {
    /// λ1 ∈ (-3, 1], λ2 ∈ [-2, 2], λ3 ∈ [-1, 3): the basis is non-negative.
    #[default]
    Nonnegative,
    /// λ1 ∈ (-2, 1), λ2 ∈ (-1, 2), λ3 ∈ (-1, 3), as stated in the paper (open box).
    Paper,
    /// Every finite λ. The convex-hull property is lost outside the non-negative box.
    Any,
}

/// One bound of an interval, open or closed.
#[derive(Debug, Clone, Copy)]
struct Bound {
    value: f64,
    closed: bool,
}

const fn b(value: f64, closed: bool) -> Bound {
    Bound { value, closed }
}

impl Domain {
    /// Parses "nonnegative", "paper" or "any".
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "nonnegative" => Ok(Domain::Nonnegative),
            "paper" => Ok(Domain::Paper),
            "any" => Ok(Domain::Any),
            other => Err(Error::invalid(
                "domain",
                format!("unknown domain {other:?}; expected \"nonnegative\", \"paper\" or \"any\""),
            )),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Domain::Nonnegative => "nonnegative",
            Domain::Paper => "paper",
            Domain::Any => "any",
        }
    }

    fn bounds(self) -> Option<[(Bound, Bound); 3]> {
        match self {
            Domain::Nonnegative => Some([
                (b(-3.0, false), b(1.0, true)),
                (b(-2.0, true), b(2.0, true)),
                (b(-1.0, true), b(3.0, false)),
            ]),
            Domain::Paper => Some([
                (b(-2.0, false), b(1.0, false)),
                (b(-1.0, false), b(2.0, false)),
                (b(-1.0, false), b(3.0, false)),
            ]),
            Domain::Any => None,
        }
    }

    /// The closed box of the λ [`Domain::check`] accepts: an open end is the next float
    /// inside it, and a box's ends are far inside the magnitude cap (NaN meets no bound).
    /// A batch scans its rows with it and calls `check` only for the first bad row, whose
    /// error names its argument in an owned string (per row, that allocation cost more than
    /// the clearance kernel's own work per sample).
    pub fn accepted_box(self) -> AcceptedBox {
        match self.bounds() {
            None => AcceptedBox { lo: [-MAX_ABS_SHAPE; 3], hi: [MAX_ABS_SHAPE; 3] },
            Some(b) => AcceptedBox {
                lo: b.map(|(lo, _)| if lo.closed { lo.value } else { lo.value.next_up() }),
                hi: b.map(|(_, hi)| if hi.closed { hi.value } else { hi.value.next_down() }),
            },
        }
    }

    /// Checks one λ; `at` names it in the error (e.g. "shape"); the error's location is the
    /// bad component (`shape λ2`), so a batch adds the row with [`Error::in_row`].
    pub fn check(self, at: impl Into<Location>, shape: &[f64; 3]) -> Result<()> {
        let Some((k, problem)) = self.first_problem(shape) else { return Ok(()) };
        let v = shape[k];
        let lambda = at.into().at(Index::Lambda { row: None, k });
        Err(match problem {
            Problem::NonFinite => Error::non_finite(lambda, "is not finite"),
            Problem::Huge => Error::domain(
                lambda,
                format!(
                    "exceeds {MAX_ABS_SHAPE:e} in magnitude: the curve's coefficients and \
                     metrics would overflow float64"
                ),
            ),
            Problem::Outside(lo, hi) => Error::domain(
                lambda,
                format!(
                    "is outside {}{}, {}{} (domain \"{}\"); pass domain=\"any\" to evaluate it \
                     anyway (the convex-hull property is then lost)",
                    if lo.closed { "[" } else { "(" },
                    lo.value,
                    hi.value,
                    if hi.closed { "]" } else { ")" },
                    self.name()
                ),
            ),
        }
        .with_value(v))
    }

    /// The first bad component of `shape` and what is wrong with it: every component is
    /// checked for finiteness and magnitude before any is checked against the box.
    #[inline]
    fn first_problem(self, shape: &[f64; 3]) -> Option<(usize, Problem)> {
        for (k, &v) in shape.iter().enumerate() {
            if !v.is_finite() {
                return Some((k, Problem::NonFinite));
            }
            if v.abs() > MAX_ABS_SHAPE {
                return Some((k, Problem::Huge));
            }
        }
        let bounds = self.bounds()?;
        for (k, (&v, &(lo, hi))) in shape.iter().zip(bounds.iter()).enumerate() {
            let above = if lo.closed { v >= lo.value } else { v > lo.value };
            let below = if hi.closed { v <= hi.value } else { v < hi.value };
            if !(above && below) {
                return Some((k, Problem::Outside(lo, hi)));
            }
        }
        None
    }
}

/// The λ a domain accepts as a closed box ([`Domain::accepted_box`]): six compares a row.
#[derive(Debug, Clone, Copy)]
pub struct AcceptedBox {
    lo: [f64; 3],
    hi: [f64; 3],
}

impl AcceptedBox {
    #[inline(always)]
    pub fn contains(&self, s: &[f64; 3]) -> bool {
        (self.lo[0] <= s[0])
            & (s[0] <= self.hi[0])
            & (self.lo[1] <= s[1])
            & (s[1] <= self.hi[1])
            & (self.lo[2] <= s[2])
            & (s[2] <= self.hi[2])
    }
}

/// What [`Domain::first_problem`] found wrong with a component.
#[derive(Debug, Clone, Copy)]
enum Problem {
    NonFinite,
    Huge,
    Outside(Bound, Bound),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `accepted_box` (a batch's scan) and `check` (the error) agree on every kind of value: the
    /// boxes' ends, just inside and outside them, the magnitude cap, inf and NaN.
    #[test]
    fn accepts_agrees_with_check() {
        let mut values = vec![0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        for v in [-3.0, -2.0, -1.0, 1.0, 2.0, 3.0, MAX_ABS_SHAPE, -MAX_ABS_SHAPE] {
            values.extend([v, v.next_up(), v.next_down()]);
        }
        for domain in [Domain::Nonnegative, Domain::Paper, Domain::Any] {
            let accepted = domain.accepted_box();
            let mut rejected = 0;
            for &x in &values {
                for &y in &values {
                    for &z in &values {
                        let s = [x, y, z];
                        let ok = domain.check("shape", &s).is_ok();
                        assert_eq!(accepted.contains(&s), ok, "{domain:?} {s:?}");
                        rejected += !ok as usize;
                    }
                }
            }
            // Each domain rejects some of these rows and accepts some.
            assert!(rejected > 0 && rejected < values.len().pow(3), "{domain:?}");
        }
    }
}
