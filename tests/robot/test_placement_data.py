"""A scenario's robot placement is data on the scenario: given, read from its file, or the
one shipped for a paper example's name; it depends on nothing imported before (checked in
fresh interpreters), and the paper's files and plans do not change."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import opah
from opah.robot import Placement, placement_for, shipped_placement

DATA = Path(opah.__file__).parent / "paper" / "data" / "paper_placements.json"


def _expected(k: int) -> dict:
    """The shipped placement of example k, read from the data file with json alone."""
    return json.loads(DATA.read_text(encoding="utf-8"))["examples"][str(k)]


def _fresh(code: str) -> str:
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True
    )
    return out.stdout.strip()


@pytest.fixture(scope="module")
def paper_result(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("placement") / "result.json"
    opah.plan(opah.examples.paper(2), samples=200).to_json(path)
    return path


def test_a_result_file_gets_its_paper_placement_whatever_was_imported(paper_result):
    want = _expected(2)
    read = (
        "import json, sys, opah\n"
        f"r = opah.PlanResult.from_json({str(paper_result)!r})\n"
        "p = opah.robot.placement_for(r.scenario)\n"
        "print(json.dumps([p.to_dict(), 'opah.paper' in sys.modules]))\n"
    )
    # Without opah.paper ever imported (the registry it used to fill on import stays empty).
    got, paper_imported = json.loads(_fresh(read))
    assert not paper_imported
    assert got["units"] == want["units"] and got["offset"] == want["offset"]
    np.testing.assert_array_equal(got["rotation"], np.eye(3))
    # And the same with the paper imported first.
    got_after, _ = json.loads(_fresh("import opah.paper\n" + read))
    assert got_after == got


def test_the_placement_is_a_field_written_only_when_the_scenario_has_its_own(tmp_path):
    sc = opah.examples.paper(1)
    assert sc.placement == shipped_placement("paper example 1") == Placement.from_dict(_expected(1))
    assert "placement" not in sc.to_dict()  # the paper's files and plan JSON are unchanged
    own = sc.replace(name="bench cell", placement={"units": "mm", "offset": [0.4, 0.0, 0.1]})
    assert placement_for(own) == Placement("mm", offset=(0.4, 0.0, 0.1))
    assert own.to_dict()["placement"]["units"] == "mm"
    for ext in ("toml", "json"):
        back = opah.Scenario.from_file(own.to_file(tmp_path / f"own.{ext}"))
        assert back == own and back.placement == own.placement
    # Another name and no placement: the default, from the scenario's units.
    plain = opah.examples.paper(1, name="bench cell")
    assert plain.placement is None and placement_for(plain) == Placement("cm")
    assert placement_for(plain.replace(units="mm")) == Placement("mm")


@pytest.mark.parametrize(
    ("placement", "message"),
    [
        ({"unit": "cm"}, "placement: unknown key 'unit'"),
        ({"units": "furlong"}, "placement: units: expected one of"),
        ({"offset": [0.0, float("nan"), 0.0]}, "placement: offset"),
        ("cm", "placement: expected a table"),
    ],
)
def test_a_bad_placement_in_a_file_names_the_file_and_the_field(tmp_path, placement, message):
    path = tmp_path / "s.json"
    path.write_text(json.dumps({"start": [0, 0, 0], "goal": [1, 0, 0], "placement": placement}))
    with pytest.raises(opah.OpahError, match=message) as e:
        opah.Scenario.from_file(path)
    assert str(path) in str(e.value)


def test_registering_a_placement_by_name_is_deprecated_but_still_works():
    sc = opah.examples.paper(1, name="deprecated cell")
    with pytest.warns(DeprecationWarning, match="register_placement"):
        opah.robot.register_placement("deprecated cell", Placement("mm"))
    assert placement_for(sc) == Placement("mm")


def test_the_summary_says_where_the_scenario_sits_and_why():
    k = 3
    offset = _expected(k)["offset"]
    line = opah.examples.paper(k).summary().splitlines()[-1]
    # The shipped offset, as the data file has it, to the 4 digits the summary prints.
    assert line.startswith("  robot placement: Placement(units='cm', offset=(")
    shown = [float(v) for v in line.split("offset=(")[1].split(")")[0].split(", ")]
    assert shown == pytest.approx(offset, rel=1e-3)
    assert line.endswith("(shipped for 'paper example 3')")
    free = opah.Scenario(start=[0, 0, 0], goal=[1, 0, 0], units="m")
    assert free.summary().splitlines()[-1] == (
        "  robot placement: Placement(units='m', offset=(0, 0, 0)) (the default)"
    )
    own = free.replace(placement=Placement("m", (0.5, 0.0, 0.0)))
    assert own.summary().splitlines()[-1].endswith("offset=(0.5, 0, 0)) (the scenario's)")
