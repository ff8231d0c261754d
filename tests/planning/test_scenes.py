"""The scenes beyond the paper: shipped, listed, loadable, and their chord is blocked.

The chord's blockage is checked twice: by opah's certified clearance (below the margin) and
independently, by numpy, as a point of the densely sampled chord that lies inside a box or a
sphere of the file (closed-form containment, no opah code involved).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import opah
from opah.robot import gen3
from opah.robot.ik import solve_ik
from opah.scene import Box, Sphere
from opah.scene.clearance import point_clearance, segment_clearance
from opah.scenes import SCENES, scene_path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


def test_the_five_scenes_are_listed():
    assert opah.examples.SCENES == SCENES
    assert set(SCENES) == {"wall_hole", "narrow_slot", "random_spheres", "bug_trap", "shelf"}
    readme = scene_path("shelf").parent.joinpath("README.md").read_text(encoding="utf-8")
    for name in SCENES:
        assert f"`{name}.toml`" in readme


def _inside(points: np.ndarray, ob: dict) -> np.ndarray:
    if ob["type"] == "box":
        c, h = np.array(ob["center"]), np.array(ob["half_extents"])
        return np.all(np.abs(points - c) <= h, axis=1)
    assert ob["type"] == "sphere"
    return np.linalg.norm(points - np.array(ob["center"]), axis=1) <= ob["radius"]


@pytest.mark.parametrize("name", SCENES)
def test_the_chord_is_blocked(name):
    sc = opah.examples.scene(name)
    raw = tomllib.loads(scene_path(name).read_text(encoding="utf-8"))
    assert raw["units"] == "m" and "What makes it hard:" in scene_path(name).read_text()
    # opah: the certified clearance of the straight segment is below the margin.
    assert not segment_clearance(sc.start, sc.goal, sc.obstacles).is_valid(sc.margin)
    # numpy: some sample of the chord lies inside an obstacle of the file.
    t = np.linspace(0.0, 1.0, 20001)[:, None]
    chord = np.array(raw["start"]) + t * (np.array(raw["goal"]) - np.array(raw["start"]))
    assert any(_inside(chord, ob).any() for ob in raw["obstacles"])
    # Start and goal themselves are clear by more than the margin.
    for p in (sc.start, sc.goal):
        assert point_clearance(p, sc.obstacles) > sc.margin
    assert all(isinstance(ob, (Box, Sphere)) for ob in sc.obstacles)


def test_random_spheres_has_fifty():
    sc = opah.examples.scene("random_spheres")
    assert len(sc.obstacles) == 50 and all(isinstance(ob, Sphere) for ob in sc.obstacles)


def test_shelf_start_and_goal_are_reachable_with_a_gripper():
    # A gripper of 0.15 m (about a Robotiq 2F-85 to its fingertip centre) pointing into the
    # shelf (+x): the flange is 0.15 m in front of each point, the tool z axis along +x.
    sc = opah.examples.scene("shelf")
    rot = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    arm = gen3()
    for p in (sc.start, sc.goal):
        flange = p - 0.15 * rot[:, 2]
        sol = solve_ik(arm, flange[None], orientation=rot)
        pose = arm.fk(sol.q[0])
        np.testing.assert_allclose(pose[:3, 3] + 0.15 * pose[:3, 2], p, atol=1e-8)
        np.testing.assert_allclose(pose[:3, :3], rot, atol=1e-8)


def test_unknown_scene_names_the_choices():
    with pytest.raises(opah.OpahError, match=r"unknown scene 'shelves'.*wall_hole"):
        opah.examples.scene("shelves")
