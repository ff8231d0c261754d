"""Reading a scenario's fields: numbers, points, counts and distances with the bounds the
planner needs, and the arm cell's tool and held orientation; each failure an error naming
the file and the field (:class:`ScenarioError`)."""

from __future__ import annotations

from typing import NoReturn

import numpy as np

from ._reader import FieldReader, file_size
from ._validate import MAX_COORDINATE, magnitude_message
from .errors import OpahError, ScenarioError

__all__ = [
    "MAX_SAMPLES",
    "check_chord",
    "distance_field",
    "fail_field",
    "field_reader",
    "number_field",
    "point3",
    "samples_field",
    "tool_field",
    "tool_orientation_field",
]


def field_reader(source: str | None) -> FieldReader:
    return FieldReader(source, ScenarioError)


def fail_field(source: str | None, fld: str, msg: str) -> NoReturn:
    field_reader(source).fail(fld, msg)


# A (λ, λ*) pair per sample: the most a polygon may draw. Beyond it the planner would run
# for days (about a microsecond per curve and core), and one block of draws would not fit
# in memory; a typo such as 1e12 is caught here instead of as a MemoryError.
MAX_SAMPLES = 10**9
# The bytes one (λ, λ*) pair costs while it is drawn and certified (two λ, two clearances).
_BYTES_PER_SAMPLE = 2 * 3 * 8 + 2 * 8


def point3(value, source, fld) -> np.ndarray:
    p = field_reader(source).numbers(value, fld, shape=(3,), want="[x, y, z]")
    big = np.flatnonzero(np.abs(p) > MAX_COORDINATE)
    if len(big):  # as the core says it of a polygon's control points
        k = int(big[0])
        fail_field(source, f"{fld}[{k}]", magnitude_message(float(p[k])).removeprefix("= "))
    return p


def number_field(value, source, fld, *, minimum=None, integer=False):
    # An integral float (1e6 in TOML) is a count; 2.5 or 1e300 is not.
    return field_reader(source).number(
        value, fld, minimum=minimum, integer=integer, integral_float=True
    )


def samples_field(value, source) -> int:
    """The ``samples`` field: an integer in [1, :data:`MAX_SAMPLES`]."""
    n = number_field(value, source, "samples", minimum=1, integer=True)
    if n > MAX_SAMPLES:
        need = 2 * float(min(n, 10**300)) * _BYTES_PER_SAMPLE  # an int beyond float64 too
        fail_field(
            source,
            "samples",
            f"{n} (λ, λ*) pairs per polygon would need {file_size(need)} to hold their draws "
            f"and clearances; at most {MAX_SAMPLES:.0e} per polygon",
        )
    return n


def distance_field(value, source, fld) -> float:
    # A margin or radius: ≥ 0 and, like a coordinate, at most MAX_COORDINATE.
    x = number_field(value, source, fld, minimum=0.0)
    if x > MAX_COORDINATE:
        fail_field(source, fld, magnitude_message(x).removeprefix("= "))
    return x


def check_chord(start: np.ndarray, goal: np.ndarray, source) -> None:
    """Start and goal distinct, and far enough apart to resolve at their magnitude."""
    chord = float(np.linalg.norm(goal - start))
    size = float(max(np.abs(start).max(), np.abs(goal).max()))
    if chord <= 16 * np.spacing(size):  # equal up to the rounding of their coordinates
        fail_field(source, "goal", "start and goal coincide: the path goes nowhere")
    if chord <= 1e-12 * max(1.0, size):
        fail_field(
            source,
            "goal",
            f"start and goal are {chord:.3g} apart at coordinates of magnitude {size:.3g}: "
            "float64 cannot resolve a path that short there (move the scene towards the "
            "origin or rescale its units)",
        )


def tool_field(value, source) -> str | None:
    """The ``tool`` field: the name of a tool shipped for the Gen3's flange
    (:data:`opah.robot.tool.TOOLS`), or ``"none"`` (the bare flange) → None."""
    from .robot.tool import TOOLS

    if value is None or value == "none":
        return None
    if not isinstance(value, str) or value not in TOOLS:
        names = ", ".join(f'"{t}"' for t in (*TOOLS, "none"))
        fail_field(source, "tool", f"expected one of {names}, got {value!r}")
    return value


def tool_orientation_field(value, source):
    """The ``tool_orientation`` field: None, an :class:`opah.robot.ToolOrientation` or its
    table (``axis`` or ``rotation``, and ``tolerance_rad`` in rad), checked as the class does."""
    from .robot.orientation import ToolOrientation

    try:
        return ToolOrientation.coerce(value, "tool_orientation.")
    except OpahError as exc:  # it names tool_orientation.<field>; this adds the file
        raise ScenarioError(f"{source}: {exc}" if source else str(exc)) from None
