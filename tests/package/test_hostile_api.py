"""The public API under hostile arguments: every failure is an OpahError naming the argument.

Each call below is valid as written; hypothesis replaces one argument at a time with a
hostile value (None, text, NaN, ±inf, huge and negative numbers, an integer beyond float64,
complex numbers, booleans, empty and ragged arrays, wrong dtypes, arbitrary objects) and the
test fails on any exception that is not an :class:`opah.OpahError` — except MemoryError,
which a caller's own huge allocation may raise, and a plain success (many hostile values
are fine where they land, e.g. ``seed=True`` is refused but ``t=[]`` is an empty batch).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import opah
from opah.paper.examples import paper

SC = paper(1, samples=20)
CP = SC.polygons()[0]
CURVE = opah.Curve(CP, (0.1, 0.2, 0.3))
T = np.linspace(0, 1, 5)
LAM = np.array([[0.1, 0.2, 0.3], [0.0, 0.0, 0.0]])
RESULT = opah.plan(SC).to_json()

HOSTILE = [
    None,
    "x",
    b"\x00",
    float("nan"),
    float("inf"),
    -float("inf"),
    -1,
    0,
    10**400,
    -(10**400),
    1e308,
    -1e308,
    1e-320,
    0.5 + 1j,
    True,
    [],
    [[]],
    [1, [2, 3]],
    [[float("nan")] * 3],
    np.zeros((0, 3)),
    np.zeros((2, 2)),
    np.zeros((4, 3), dtype=complex) + 1j,
    np.array(["a", "b", "c"]),
    np.array([True, False, True]),
    np.full((4, 3), 1e300),
    object(),
    {},
    {"type": "sphere"},
    Path("/nonexistent/x.obj"),
]

# name -> (callable, keyword arguments that work)
CALLS = {
    "Curve": (opah.Curve, {"control_points": CP, "shape": (0.1, 0.2, 0.3), "domain": "any"}),
    "Curve.evaluate": (CURVE.evaluate, {"t": T}),
    "Curve.derivative": (CURVE.derivative, {"t": T, "order": 1}),
    "Curve.metrics": (CURVE.metrics, {}),
    "batch_metrics": (
        opah.batch_metrics,
        {"control_points": CP, "shapes": LAM, "domain": "any", "cancel": None},
    ),
    "basis": (opah.basis, {"t": T, "shape": (0.1, 0.2, 0.3)}),
    "clearance": (opah.clearance, {"curve": CURVE, "scene": SC.obstacles, "tool_radius": 0.1}),
    "batch_clearance": (
        opah.batch_clearance,
        {
            "control_points": CP,
            "shapes": LAM,
            "scene": SC.obstacles,
            "tool_radius": 0.1,
            "margin": 0.5,
            "domain": "any",
            "cancel": None,
        },
    ),
    "check_obstacles": (
        opah.check_obstacles,
        {"control_points": CP, "shapes": LAM, "scene": SC.obstacles, "margin": 0.5},
    ),
    "sample_shapes": (opah.sample_shapes, {"n": 3, "seed": 1}),
    "ShapeBox": (opah.ShapeBox, {"low": (-1, -1, -1), "high": (1, 1, 1)}),
    "Scenario": (
        opah.Scenario,
        {
            "start": SC.start,
            "goal": SC.goal,
            "obstacles": SC.obstacles,
            "margin": 0.5,
            "tool_radius": 0.0,
            "samples": 10,
            "seed": 0,
            "units": "cm",
            "weights": (0.25, 0.25, 0.25, 0.25),
            "normalize": "chord",
            "candidates": "rows",
        },
    ),
    "Scenario.from_dict": (opah.Scenario.from_dict, {"d": SC.to_dict()}),
    "PlanResult.from_json": (opah.PlanResult.from_json, {"text_or_path": RESULT}),
    "RuledSurface": (
        opah.RuledSurface,
        {"curve_a": CURVE, "curve_b": opah.Curve(CP, (0.2, 0.1, 0.0))},
    ),
    "developable_partner": (
        opah.developable_partner,
        {"curve": CURVE, "index": 1, "value": 0.5},
    ),
    "sweep": (opah.sweep, {"scenario": SC, "samples": 10, "keep": 5, "threads": 1}),
}


def _call(name, arg, value):
    fn, kwargs = CALLS[name]
    kwargs = dict(kwargs)
    kwargs[arg] = value
    return fn(**kwargs)


CASES = [(n, a) for n, (_, kw) in CALLS.items() for a in kw]


@pytest.mark.parametrize(("name", "arg"), CASES, ids=[f"{n}-{a}" for n, a in CASES])
def test_every_call_works_as_written(name, arg):
    fn, kwargs = CALLS[name]
    fn(**kwargs)


@settings(max_examples=400, deadline=None)
@given(case=st.sampled_from(CASES), value=st.sampled_from(HOSTILE))
def test_hostile_arguments_raise_opah_errors_only(case, value):
    name, arg = case
    try:
        _call(name, arg, value)
    except (opah.OpahError, MemoryError):
        pass
    except Exception as exc:
        pytest.fail(f"{name}({arg}={value!r}) raised {type(exc).__name__}: {exc}")


@pytest.mark.parametrize(("name", "arg"), CASES, ids=[f"{n}-{a}" for n, a in CASES])
def test_every_hostile_value_on_every_argument(name, arg):
    # The exhaustive product, so a case hypothesis did not draw still counts.
    bad = []
    for value in HOSTILE:
        try:
            _call(name, arg, value)
        except (opah.OpahError, MemoryError):
            pass
        except Exception as exc:
            bad.append(f"{arg}={value!r}: {type(exc).__name__}: {exc}")
    assert not bad, f"{name}: " + "; ".join(bad)


def test_arm_clearance_names_a_missing_robot_or_trajectory():
    from opah.robot import arm_clearance, gen3

    with pytest.raises(opah.OpahError, match="robot: expected an opah"):
        arm_clearance(None, None, SC.obstacles)
    with pytest.raises(opah.OpahError, match="trajectory: expected an opah"):
        arm_clearance(gen3(), None, SC.obstacles)


def test_a_trajectory_without_samples_and_a_path_of_10_12_points_are_refused():
    from opah.robot import JointTrajectory
    from opah.robot.joint_path import arc_length_points

    z = np.zeros((0, 7))
    with pytest.raises(opah.OpahError, match="t: expected"):
        JointTrajectory(np.zeros(0), z, z, z, ["j"] * 7, "trapezoidal")
    with pytest.raises(opah.OpahError, match="qd: expected shape"):
        JointTrajectory(np.zeros(2), np.zeros((2, 7)), z, z, ["j"] * 7, "trapezoidal")
    with pytest.raises(opah.OpahError, match="n_points: at most 1_000_000"):
        arc_length_points(CURVE, 10**12)
