"""What the export check names: the arm it checked (the tool the trajectory was made with),
the deepest penetration of a refused motion (not the first one found), and its arguments.

References: the numpy forward kinematics of ``opah.curve.reference`` (capsule end points) with
numpy point–segment distances over a dense sweep of the motion.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from opah.curve.reference import capsule_segments, segment_point_distance
from opah.errors import OpahError
from opah.robot import MotionCheckError, Placement, check_motion, gen3, time_optimal, trapezoidal
from opah.robot.export import export
from opah.scene import Scene, Sphere


@pytest.fixture(scope="module")
def robot():
    return gen3()


@pytest.fixture(scope="module")
def grip():
    return gen3(tool="robotiq_2f85")


def swing(robot, law=trapezoidal, **kw):
    """Joint 1 from -1 to +1 rad about home, in the base frame (placement "m")."""
    q0, q1 = robot.home.copy(), robot.home.copy()
    q0[0], q1[0] = -1.0, 1.0
    tr = law(np.array([q0, q1]), robot=robot, **{"n_samples": 50, **kw})
    tr.info["placement"] = Placement("m")
    return tr


def dense_min(robot, q0, q1, centre, radius, n=8001):
    """(capsules,) minimum signed distance to a ball over joint 1 swept densely q0 → q1, and
    (capsules,) the joint-1 value where it occurs."""
    q = np.repeat(robot.home[None], n, axis=0)
    q[:, 0] = np.linspace(q0, q1, n)
    radii = np.array([c.radius for c in robot.collision])
    seg = np.array([capsule_segments(robot, qi) for qi in q])
    d = segment_point_distance(seg[:, :, 0], seg[:, :, 1], centre) - radii - radius
    return d.min(axis=0), q[d.argmin(axis=0), 0]


def finger_ball(grip, radius=0.002):
    """A ball on the first tool capsule's axis at home (the swing's middle)."""
    k = next(i for i, c in enumerate(grip.collision) if c.link.startswith("tool:"))
    seg = capsule_segments(grip, grip.home)[k]
    return Scene([Sphere(0.5 * (seg[0] + seg[1]), radius)]), grip.collision[k].link


def test_the_trajectorys_tool_is_the_one_checked(tmp_path, robot, grip):
    """A motion made with the gripper records it: exported without robot=, the gripper's
    capsules are checked (refused); robot=gen3() (no tool) is refused as the wrong arm; the
    bare arm's own motion passes and says it had no tool."""
    scene, cap = finger_ball(grip)
    tr = swing(grip)
    assert tr.info["tool"]["name"] == "robotiq_2f85"
    # The reference: the gripper's capsule enters the ball, the bare arm stays clear.
    d_grip, _ = dense_min(grip, -1.0, 1.0, scene[0].center, 0.002)
    d_bare, _ = dense_min(robot, -1.0, 1.0, scene[0].center, 0.002)
    assert d_grip.min() < -0.01 and d_bare.min() > 0.01
    path = tmp_path / "m.csv"
    with pytest.raises(MotionCheckError) as err:
        export(tr, path, "csv", scene=scene)
    assert "(tool: robotiq_2f85)" in str(err.value) and f"{cap} enters obstacles[0]" in str(
        err.value
    )
    with pytest.raises(
        MotionCheckError,
        match=r"^robot: carries no tool, but the trajectory was made with robotiq_2f85",
    ):
        export(tr, path, "csv", robot=robot, scene=scene)
    with pytest.raises(MotionCheckError, match="carries no tool"):
        check_motion(tr, robot)
    with pytest.raises(MotionCheckError, match=r"\(tool: robotiq_2f85\)"):
        export(tr, path, "csv", robot=grip, scene=scene)
    assert not list(tmp_path.iterdir())
    # The bare arm's motion: written, and the message names what was checked.
    bare = swing(robot)
    assert bare.info["tool"] is None
    v = check_motion(bare, robot, scene)
    assert v.ok and v.tool == "no tool" and "tool: no tool" in v.reason()
    export(bare, path, "csv", scene=scene)
    assert path.exists()


def test_a_refusal_quotes_the_deepest_penetration(robot):
    """The forearm sweeps through a ball: the margin mode stops where it first enters, the
    refusal quotes the depth at the sweep's middle (capsule + ball radius) from the whole
    motion, as the dense numpy sweep finds it."""
    k = [c.link for c in robot.collision].index("forearm_link")
    seg = capsule_segments(robot, robot.home)[k]
    ball = Sphere(0.5 * (seg[0] + seg[1]), 0.01)
    tr = swing(robot, time_optimal, n_samples=400)
    d, q_at = dense_min(robot, tr.q[0, 0], tr.q[-1, 0], ball.center, 0.01)
    worst = -d[k]
    assert worst == pytest.approx(robot.collision[k].radius + 0.01, abs=1e-6)
    v = check_motion(tr, robot, Scene([ball]), margin=0.0)
    assert not v.ok
    first = next(lc for lc in v.clearance.links if lc.link == "forearm_link")
    # Premise: the first witness is far shallower than the worst (the message used to quote it).
    assert -first.distance < 0.5 * worst
    deep = v.deepest
    assert deep.link == "forearm_link"
    # Measured at a sample (the deepest sample, as numpy finds it: ≤ the true depth) and
    # certified (≥ the true depth, within the spacing of the samples).
    seg_s = np.array([capsule_segments(robot, qi)[k] for qi in tr.q])
    at_samples = segment_point_distance(seg_s[:, 0], seg_s[:, 1], ball.center)
    sampled = -(at_samples.min() - robot.collision[k].radius - 0.01)
    assert -deep.distance == pytest.approx(sampled, abs=1e-9)
    assert -deep.distance <= worst + 1e-9 <= -deep.lower_bound + 2e-9
    assert -deep.lower_bound - worst < 2e-3
    i = int(np.argmin(np.abs(tr.t - deep.time)))
    assert abs(tr.q[i, 0] - q_at[k]) < 0.02  # where numpy finds the deepest point
    msg = v.reason()
    depth = float(re.search(r"forearm_link enters obstacles\[0\] by ([0-9.]+) mm", msg).group(1))
    assert depth == math.floor(sampled * 1e4) / 10 and depth > 0.9 * worst * 1e3
    bound = float(re.search(r"certified ≤ ([0-9.]+) mm", msg).group(1))
    assert bound >= worst * 1e3
    assert (
        "(the deepest measured; certified ≤" in msg
        and "first found failing: forearm_link at t =" in msg
    )


def test_a_pass_says_its_figure_is_a_bound(robot):
    far = Scene([Sphere((2.0, 2.0, 2.0), 0.01)])
    v = check_motion(swing(robot), robot, far, margin=0.01)
    assert v.ok and "(a certified lower bound, not the distance; margin 10.0 mm" in v.reason()


@pytest.mark.parametrize("scene", [None, Scene([Sphere((2.0, 2.0, 2.0), 0.01)])])
@pytest.mark.parametrize(
    ("kw", "pattern"),
    [
        ({"placement": "junk"}, r"placement: expected None or an opah.robot.Placement, got str"),
        ({"margin": float("nan")}, r"margin: nan is not finite"),
        ({"margin": "0.1"}, r"margin: expected a number of metres, got '0.1'"),
        ({"margin": True}, r"margin: expected a number of metres"),
        ({"margin": -0.1}, r"margin: must be ≥ 0"),
    ],
)
def test_bad_placement_and_margin_are_refused_with_or_without_a_scene(
    tmp_path, robot, scene, kw, pattern
):
    tr = swing(robot)
    with pytest.raises(OpahError, match=f"^{pattern}"):
        check_motion(tr, robot, scene, **kw)
    for check in (True, False):
        with pytest.raises(OpahError, match=f"^{pattern}"):
            export(tr, tmp_path / "m.csv", "csv", scene=scene, check=check, **kw)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize(
    ("value", "pattern"),
    [
        (float("nan"), r"gridpoints: expected an integer, got nan"),
        (200.0, r"gridpoints: expected an integer, got 200.0"),
        (True, r"gridpoints: expected an integer, got True"),
        (2, r"gridpoints: expected 3 ≤ gridpoints ≤ 20000, got 2"),
        (0, r"gridpoints: expected 3 ≤ gridpoints ≤ 20000, got 0"),
        (-5, r"gridpoints: expected 3 ≤ gridpoints ≤ 20000, got -5"),
        (10**7, r"gridpoints: expected 3 ≤ gridpoints ≤ 20000, got 10000000"),
    ],
)
def test_time_optimal_refuses_bad_gridpoints(robot, value, pattern):
    q = np.array([robot.home, robot.home + 0.1])
    with pytest.raises(OpahError, match=f"^{pattern}$"):
        time_optimal(q, robot=robot, gridpoints=value)


def test_time_optimal_takes_the_gridpoints_cap(robot):
    from opah.robot.timing import MAX_GRIDPOINTS

    q = np.array([robot.home, robot.home + 0.1])
    a = time_optimal(q, robot=robot, gridpoints=3)
    b = time_optimal(q, robot=robot, gridpoints=MAX_GRIDPOINTS)
    # One straight joint segment: a bang-bang profile whichever the grid, to the grid's step.
    assert a.t[-1] == pytest.approx(b.t[-1], rel=2e-2)
