"""Scenario files: TOML/JSON round trips and validation errors that name the file and field."""

from __future__ import annotations

import numpy as np
import pytest

import opah
from opah import Scenario, ScenarioError
from opah.paper.examples import paper

BASE = """
start = [27.25, 9, 14]
goal = [37.25, 29, 29]
weights = [0.25, 0.25, 0.25, 0.25]
[[obstacles]]
type = "point"
at = [31, 19, 18]
[[obstacles]]
type = "point"
at = [17, 24, 14]
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_paper_examples_ship_with_the_package():
    for n in (1, 2, 3):
        sc = paper(n)
        assert len(sc.waypoints) == 20 and len(sc.polygons()) == 10
    np.testing.assert_array_equal(
        paper(1).polygons()[3], [[27.25, 9, 14], [22, 15, 12], [22, 14, 22], [37.25, 29, 29]]
    )
    with pytest.raises(opah.OpahError, match="example"):
        paper(4)


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_round_trip(tmp_path, suffix):
    sc = paper(2).replace(samples=123, seed=9, candidates="pairs", units="cm")
    p = sc.to_file(tmp_path / f"s{suffix}")
    back = Scenario.from_file(p)
    assert back.to_dict() == sc.to_dict()
    assert len(back.polygons()) == 190  # C(20, 2)


def test_candidate_modes():
    sc = paper(1)
    assert len(sc.replace(candidates="permutations").polygons()) == 380
    sc2 = sc.replace(candidates=[[0, 5], [7, 2]])
    np.testing.assert_array_equal(sc2.polygons()[1][1], sc.waypoints[7])


def test_polygons_are_start_waypoints_goal_built_once_and_read_only():
    sc = paper(1).replace(candidates="auto")
    got = sc.polygons()
    w = sc.waypoints
    chord = [sc.start, sc.start + (sc.goal - sc.start) / 3, sc.start + 2 * (sc.goal - sc.start) / 3]
    for k, (i, j) in enumerate(sc.index_pairs()):
        want = [*chord, sc.goal] if i < 0 else [sc.start, w[i], w[j], sc.goal]
        np.testing.assert_array_equal(got[k], want)  # bit for bit
    assert sc.polygons() is got  # the planner asks often; 400 points make 159,600
    with pytest.raises(ValueError):
        got[0, 0, 0] = 1.0
    pairs = sc.index_pairs()
    pairs.append((0, 0))  # a copy: the scenario's own list is untouched
    assert len(sc.index_pairs()) == len(got)


def test_mesh_file_is_relative_to_the_scenario(tmp_path):
    trimesh = pytest.importorskip("trimesh")
    sub = tmp_path / "meshes"
    sub.mkdir()
    trimesh.creation.box(extents=(1, 1, 1)).export(sub / "box.stl")
    p = write(tmp_path, BASE + '[[obstacles]]\ntype = "mesh"\nfile = "meshes/box.stl"\n')
    sc = Scenario.from_file(p)
    assert len(sc.obstacles) == 3


@pytest.mark.parametrize(
    ("patch", "field"),
    [
        ("weights = [0.5, 0.25, 0.25, 0.25]", "weights: must sum to 1"),
        ("weights = [1.25, -0.25, 0, 0]", "weights: every weight must be ≥ 0"),
        ("goal = [27.25, 9, 14]", "goal: start and goal coincide"),
        ("margin = -1", "margin: must be ≥ 0"),
        ("samples = 0", "samples"),
        ('normalize = "max"', "normalize"),
        ('candidates = "triples"', "candidates"),
        ("colour = 3", "colour: unknown key"),
        ("start = [1, 2]", "start: expected [x, y, z]"),
    ],
)
def test_bad_fields_name_file_and_field(tmp_path, patch, field):
    key = patch.split("=")[0].strip()
    lines = [ln for ln in BASE.splitlines() if not ln.startswith(key + " ")]
    text = patch + "\n" + "\n".join(lines)
    p = write(tmp_path, text)
    with pytest.raises(ScenarioError) as info:
        Scenario.from_file(p)
    msg = str(info.value)
    assert str(p) in msg and field in msg


@pytest.mark.parametrize(
    ("obstacle", "field"),
    [
        ('type = "blob"\nat = [1, 2, 3]', "obstacles[2]: type: unknown obstacle type 'blob'"),
        ('type = "point"\nat = [1, 2, 3]\nradius = 2', "obstacles[2]: radius: unknown key"),
        ('type = "sphere"\ncenter = [1, 2, 3]\nradius = -2', "obstacles[2]"),
        ('type = "mesh"\nfile = "missing.stl"', "missing.stl"),
    ],
)
def test_bad_obstacles(tmp_path, obstacle, field):
    p = write(tmp_path, BASE + "[[obstacles]]\n" + obstacle + "\n")
    with pytest.raises((ScenarioError, OSError)) as info:
        Scenario.from_file(p)
    assert field in str(info.value)


def test_too_few_points_and_odd_rows(tmp_path):
    rows = 'candidates = "rows"\n'
    one = '[[obstacles]]\ntype = "point"\nat = [1, 2, 3]\n'
    text = rows + BASE.split("[[obstacles]]")[0] + one
    with pytest.raises(ScenarioError, match="obstacles: candidates = 'rows' needs at least 2"):
        Scenario.from_file(write(tmp_path, text))
    text3 = rows + BASE + one
    with pytest.raises(ScenarioError, match="even number"):
        Scenario.from_file(write(tmp_path, text3))


def test_unreadable_files(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        Scenario.from_file(tmp_path / "nope.toml")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        Scenario.from_file(write(tmp_path, "start = [1, 2"))
    with pytest.raises(ScenarioError, match="not valid JSON"):
        Scenario.from_file(write(tmp_path, "{", "s.json"))


@pytest.mark.parametrize("key", ["start", "goal"])
def test_a_missing_required_key_is_named(tmp_path, key):
    lines = [ln for ln in BASE.splitlines() if not ln.startswith(key + " ")]
    p = write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(ScenarioError) as info:
        Scenario.from_file(p)
    assert str(info.value) == f"{p}: {key}: {opah.scenario.REQUIRED}"


def test_an_unknown_key_lists_the_known_ones(tmp_path):
    from opah.scenario import KEYS

    p = write(tmp_path, "colour = 3\n" + BASE)
    with pytest.raises(ScenarioError) as info:
        Scenario.from_file(p)
    assert str(info.value) == f"{p}: colour: unknown key; expected one of {', '.join(KEYS)}"
