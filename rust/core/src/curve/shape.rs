//! Shape parameters λ = (λ1, λ2, λ3) and the boxes they may live in.
//!
//! Three boxes matter (docs/design.md §1):
//! - the paper's stated box λ1 ∈ (-2, 1), λ2 ∈ (-1, 2), λ3 ∈ (-1, 3), the default for sampling;
//! - the *non-negativity* box λ1 ∈ (-3, 1], λ2 ∈ [-2, 2], λ3 ∈ [-1, 3), where every basis
//!   function stays ≥ 0, so the curve keeps the convex-hull property. Its ends λ1 = -3 and
//!   λ3 = 3 are left out because there the end speed vanishes and curvature is unbounded;
//! - any finite λ (the paper's own tables use values outside its box).

use crate::error::{Error, Result};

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

    /// Checks one λ; `arg` names it in the error (e.g. "shape" or "shapes[17]").
    pub fn check(self, arg: &str, shape: &[f64; 3]) -> Result<()> {
        for (k, v) in shape.iter().enumerate() {
            if !v.is_finite() {
                return Err(Error::non_finite(arg, format!("{arg}: λ{} = {v} is not finite", k + 1)));
            }
        }
        let Some(bounds) = self.bounds() else { return Ok(()) };
        for (k, (&v, (lo, hi))) in shape.iter().zip(bounds.iter()).enumerate() {
            let above = if lo.closed { v >= lo.value } else { v > lo.value };
            let below = if hi.closed { v <= hi.value } else { v < hi.value };
            if !(above && below) {
                return Err(Error::domain(
                    arg,
                    format!(
                        "λ{} = {v} is outside {}{}, {}{} (domain \"{}\"); pass domain=\"any\" to \
                         evaluate it anyway (the convex-hull property is then lost)",
                        k + 1,
                        if lo.closed { "[" } else { "(" },
                        lo.value,
                        hi.value,
                        if hi.closed { "]" } else { ")" },
                        self.name()
                    ),
                ));
            }
        }
        Ok(())
    }
}
