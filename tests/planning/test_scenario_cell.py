"""A scenario's arm cell: the ``tool`` on the Gen3's flange and the ``tool_orientation`` held,
read from TOML and JSON, checked strictly (errors name the file and the field), written back,
and used by the planner's whole-arm stage unless its options say otherwise."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import opah
from opah import Scenario, ScenarioError
from opah.planning.arm_stage import cell_options
from opah.robot import ToolOrientation

BASE = {
    "start": [0.45, 0.2, 0.3],
    "goal": [0.45, -0.2, 0.3],
    "units": "m",
    "margin": 0.05,
    "obstacles": [{"type": "box", "center": [0.45, 0.0, 0.12], "half_extents": [0.1, 0.1, 0.02]}],
}
TOML = """start = [0.45, 0.2, 0.3]
goal = [0.45, -0.2, 0.3]
units = "m"
margin = 0.05
{cell}
[[obstacles]]
type = "box"
center = [0.45, 0.0, 0.12]
half_extents = [0.1, 0.1, 0.02]
"""


def _scenario(tmp_path, suffix: str, cell: dict, text: str | None = None) -> Scenario:
    p = tmp_path / f"s{suffix}"
    if suffix == ".json":
        p.write_text(json.dumps({**BASE, **cell}), encoding="utf-8")
    else:
        p.write_text(TOML.format(cell=text), encoding="utf-8")
    return Scenario.from_file(p)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_the_cell_is_read_and_written_back(tmp_path, suffix):
    cell = {
        "tool": "robotiq_2f85",
        "tool_orientation": {"axis": [0, 0.6, -0.8], "tolerance_rad": 0.05},
    }
    text = (
        'tool = "robotiq_2f85"\ntool_orientation = { axis = [0, 0.6, -0.8], tolerance_rad = 0.05 }'
    )
    sc = _scenario(tmp_path, suffix, cell, text)
    assert sc.tool == "robotiq_2f85"
    assert sc.tool_orientation == ToolOrientation(axis=(0, 0.6, -0.8), tolerance_rad=0.05)
    back = Scenario.from_file(sc.to_file(tmp_path / f"back{suffix}"))
    assert back == sc and back.tool_orientation == sc.tool_orientation
    assert sc.to_dict()["tool_orientation"] == {"axis": [0.0, 0.6, -0.8], "tolerance_rad": 0.05}
    line = "  arm cell: tool robotiq_2f85, the tool axis held along (0, 0.6, -0.8) within 2.86°"
    assert line in sc.summary().splitlines()  # 0.05 rad = 2.8648°


def test_a_rotation_and_the_defaults():
    r = np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # z → +x: pointing forward
    sc = Scenario(**BASE, tool_orientation={"rotation": r.tolist()})
    assert sc.tool is None and sc.tool_orientation.mode == "rotation"
    assert sc.tool_orientation.tolerance_rad == pytest.approx(math.radians(2), rel=1e-15)
    assert "arm cell: the bare flange, the tool rotation held within 2°" in sc.summary()
    bare = Scenario(**BASE, tool="none")  # "none" is the bare flange, not written back
    assert bare.tool is None and "tool" not in bare.to_dict() and "arm cell" not in bare.summary()


BAD = [
    ({"tool": "robotiq_3f"}, "tool: expected one of", 'tool = "robotiq_3f"'),
    ({"tool": 3}, "tool: expected one of", "tool = 3"),
    ({"tool_orientation": {"axis": [1, 1, 0]}}, "tool_orientation.axis: expected a unit vector",
     "tool_orientation = { axis = [1, 1, 0] }"),
    ({"tool_orientation": {"axis": [1, 0]}}, "tool_orientation.axis: expected 3 numbers",
     "tool_orientation = { axis = [1, 0] }"),
    ({"tool_orientation": {"axis": [1e300, 0, 0]}}, "tool_orientation.axis: expected a unit",
     "tool_orientation = { axis = [1e300, 0, 0] }"),
    ({"tool_orientation": {"axis": [1, 0, 0], "roll": 0}}, "tool_orientation: unknown field",
     "tool_orientation = { axis = [1, 0, 0], roll = 0 }"),
    ({"tool_orientation": {"axis": [True, False, False]}}, "tool_orientation.axis: expected numbers",
     "tool_orientation = { axis = [true, false, false] }"),
    ({"tool_orientation": {"axis": [1, 0, 0], "tolerance_rad": 0}}, "tool_orientation.tolerance_rad",
     "tool_orientation = { axis = [1, 0, 0], tolerance_rad = 0 }"),
    ({"tool_orientation": {"axis": [1, 0, 0], "tolerance_rad": 2}}, "tool_orientation.tolerance_rad",
     "tool_orientation = { axis = [1, 0, 0], tolerance_rad = 2 }"),
    # The name without its unit is refused, pointing at the new one.
    ({"tool_orientation": {"axis": [1, 0, 0], "tolerance": 0.03}},
     "tool_orientation.tolerance: the unit is ambiguous; write tool_orientation.tolerance_rad",
     "tool_orientation = { axis = [1, 0, 0], tolerance = 0.03 }"),
    ({"tool_orientation": {"rotation": np.eye(3).tolist(), "axis": [1, 0, 0]}},
     "tool_orientation: give exactly one of axis and rotation",
     "tool_orientation = { axis = [1, 0, 0], rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }"),
    ({"tool_orientation": {"rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}},
     "tool_orientation.rotation: not a rotation matrix",
     "tool_orientation = { rotation = [[1, 0, 0], [0, 1, 0], [0, 0, -1]] }"),
    ({"tool_orientation": [1, 0, 0]}, "tool_orientation: expected a table",
     "tool_orientation = [1, 0, 0]"),
]  # fmt: skip


@pytest.mark.parametrize("suffix", [".toml", ".json"])
@pytest.mark.parametrize(("cell", "match", "text"), BAD)
def test_a_bad_cell_names_the_file_and_the_field(tmp_path, suffix, cell, match, text):
    with pytest.raises(ScenarioError) as err:
        _scenario(tmp_path, suffix, cell, text)
    assert str(err.value).startswith(f"{tmp_path / ('s' + suffix)}: {match}"), err.value


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_non_finite_axes_and_tolerances_in_toml(tmp_path, value):
    for text, fld in (
        (f"tool_orientation = {{ axis = [{value}, 0, 0] }}", "tool_orientation.axis"),
        (f"tool_orientation = {{ axis = [1, 0, 0], tolerance_rad = {value} }}", "tolerance_rad"),
    ):
        with pytest.raises(ScenarioError, match=f"s.toml: tool_orientation.{fld.split('.')[-1]}"):
            _scenario(tmp_path, ".toml", {}, text)


def test_the_options_override_the_cell():
    sc = Scenario(**BASE, tool="robotiq_2f85", tool_orientation={"axis": [1, 0, 0]})
    got = cell_options(sc, None)
    assert got["robot"].tool.name == "robotiq_2f85" and got["orientation"] is sc.tool_orientation
    off = cell_options(sc, {"orientation": None, "robot": opah.robot.gen3()})
    assert off["orientation"] is None and off["robot"].tool is None
    assert cell_options(Scenario(**BASE), {"max_candidates": 2}) == {"max_candidates": 2}


@pytest.mark.parametrize("options", [[("orientation", None)], "robot", 5])
def test_arm_options_that_are_not_a_dict_name_the_argument(options):
    with pytest.raises(opah.OpahError, match=r"^arm_options: expected a dict"):
        cell_options(Scenario(**BASE), options)


def test_an_orientation_among_the_motion_options_is_refused():
    # It would be held by the checked motion but not recorded, so exports would differ.
    with pytest.raises(opah.OpahError, match=r"^arm_options\.motion_options\.orientation"):
        opah.plan(
            opah.examples.paper(1),
            samples=20,
            arm_clearance=0.0,
            arm_options={"motion_options": {"orientation": {"axis": [1, 0, 0]}}},
        )
