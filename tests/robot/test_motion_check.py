"""The check every export runs on the motion it writes: the Gen3's joint limits and the whole
arm's certified clearance (links and tool), whatever time law, point count or tool made it.

References: the numpy forward kinematics of ``opah.curve.reference`` (capsule end points) with
numpy point–segment distances, the joint limit tables of :func:`opah.robot.gen3`, and the
files read back with protobuf (Kortex) and rosbags' CDR (ROS 2).
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

from opah.curve.reference import capsule_segments, segment_point_distance
from opah.robot import (
    GEN3_MAX_ACCELERATION,
    MotionCheckError,
    Placement,
    check_motion,
    gen3,
    jerk_limited,
    time_optimal,
    trapezoidal,
)
from opah.robot.export import KORTEX_LIMITS, export, to_csv, to_kortex, to_ros2_yaml
from opah.robot.motion_check import UncheckedMotionWarning
from opah.scene import Scene, Sphere

LAWS = {"trapezoidal": trapezoidal, "jerk_limited": jerk_limited, "time_optimal": time_optimal}


@pytest.fixture(scope="module")
def robot():
    return gen3()


def swing(robot, law="trapezoidal", n_samples=6, **kw):
    """Joint 1 from -1 to +1 rad about home, in the base frame (placement "m")."""
    q0, q1 = robot.home.copy(), robot.home.copy()
    q0[0], q1[0] = -1.0, 1.0
    kw = kw if "dt" in kw else {"n_samples": n_samples, **kw}
    tr = LAWS[law](np.array([q0, q1]), robot=robot, **kw)
    tr.info["placement"] = Placement("m")
    return tr


def forearm_ball(robot, radius=0.005):
    """A ball on the forearm capsule's axis at home (the swing's middle), and its depth."""
    k = [c.link for c in robot.collision].index("forearm_link")
    seg = capsule_segments(robot, robot.home)[k]
    centre = 0.5 * (seg[0] + seg[1])
    return Scene([Sphere(centre, radius)]), robot.collision[k].radius + radius


def dense_min(robot, traj, scene_centre, radius, n=4001):
    """Per-capsule minimum signed distance over the swing's configurations (joint 1 dense)."""
    q = np.repeat(robot.home[None], n, axis=0)
    q[:, 0] = np.linspace(traj.q[0, 0], traj.q[-1, 0], n)
    radii = np.array([c.radius for c in robot.collision])
    seg = np.array([capsule_segments(robot, qi) for qi in q])
    d = segment_point_distance(seg[:, :, 0], seg[:, :, 1], scene_centre) - radii - radius
    return d.min(axis=0)


@pytest.mark.parametrize(
    ("law", "n"),
    [("trapezoidal", 6), ("jerk_limited", 50), ("time_optimal", 6), ("time_optimal", 400)],
)
@pytest.mark.parametrize("fmt", ["csv", "ros2", "kortex"])
def test_a_colliding_motion_is_refused_and_nothing_written(tmp_path, robot, law, n, fmt):
    scene, depth = forearm_ball(robot)
    # Kortex: 1 ms steps within its 50 °/s and 1 °/s² (the point count is then the law's).
    kw = {"dt": 1e-3, "max_velocity": 0.8, "max_acceleration": 0.0174} if fmt == "kortex" else {}
    tr = swing(robot, law, n, **kw)
    # The reference: the forearm really enters the ball, by its radius plus the ball's.
    fore = [c.link for c in robot.collision].index("forearm_link")
    assert dense_min(robot, tr, scene[0].center, 0.005)[fore] == pytest.approx(-depth, abs=1e-6)
    path = tmp_path / f"m.{fmt}"
    with pytest.raises(MotionCheckError) as err:
        export(tr, path, fmt, robot=robot, scene=scene)
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"{fmt}: the motion fails its check, nothing written")
    assert "forearm_link enters obstacles[0] by" in msg and "at t = " in msg
    assert "check=False" in msg
    assert not list(tmp_path.iterdir())  # no file, no temporary
    v = err.value.verdict
    lc = next(x for x in v.clearance.links if x.link == "forearm_link")
    assert lc.distance < 0 and lc.lower_bound <= lc.distance


def test_the_opt_out_writes_it_with_a_warning(tmp_path, robot):
    scene, _ = forearm_ball(robot)
    tr = swing(robot)
    path = tmp_path / "m.csv"
    with pytest.warns(UncheckedMotionWarning, match="not checked"):
        to_csv(tr, path, robot=robot, scene=scene, check=False)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 1:8], tr.q)


def test_the_tool_is_checked(tmp_path, robot):
    """A ball between the gripper's fingers at the swing's middle: the bare flange passes, the
    Gen3 with the Robotiq 2F-85 (its capsules checked with the links) is refused."""
    grip = gen3(tool="robotiq_2f85")
    names = [c.link for c in grip.collision]
    k = next(i for i, n in enumerate(names) if n.startswith("tool:"))
    seg = capsule_segments(grip, grip.home)[k]
    scene = Scene([Sphere(0.5 * (seg[0] + seg[1]), 0.002)])
    bare = check_motion(swing(robot), robot, scene, margin=0.0)
    assert bare.ok, bare.reason()
    tr = swing(grip)
    with pytest.raises(MotionCheckError, match=rf"{names[k]} enters obstacles\[0\]"):
        to_ros2_yaml(tr, tmp_path / "m.yaml", robot=grip, scene=scene)
    assert not list(tmp_path.iterdir())


def test_a_clear_motion_is_written_and_says_what_was_proved(tmp_path, robot):
    scene, _ = forearm_ball(robot)
    far = Scene([Sphere(scene[0].center + np.array([0.0, 0.0, 0.3]), 0.005)])
    tr = swing(robot, "time_optimal", 50)
    v = check_motion(tr, robot, far, margin=0.01)
    assert v.ok and v.reason().startswith("within the joint limits, every link proved ≥")
    # The certified bound is below the dense numpy minimum, which is above the margin.
    low = min(lc.lower_bound for lc in v.clearance.links)
    dense = dense_min(robot, tr, far[0].center, 0.005).min()
    assert 0.01 <= low <= dense + 1e-9
    text = to_ros2_yaml(tr, tmp_path / "m.yaml", robot=robot, scene=far, margin=0.01)
    assert (tmp_path / "m.yaml").read_text() == text


def _over(robot, kind):
    """A motion breaking one Gen3 limit: its trajectory, the joint and the phrase."""
    q0 = robot.home.copy()
    q1 = q0.copy()
    if kind == "position":
        q1[1] = robot.upper[1] + 0.05  # joint 2 past its limit
        return trapezoidal(np.array([q0, q1]), robot=robot, n_samples=50), 1
    if kind == "velocity":
        q1[4] += 2.0
        vmax = robot.max_velocity.copy()
        vmax[4] *= 1.5
        return time_optimal(
            np.array([q0, q1]),
            robot=robot,
            max_velocity=vmax,
            max_acceleration=robot.max_acceleration,
        ), 4
    q1[0] += 0.5
    amax = GEN3_MAX_ACCELERATION * 2.0
    return time_optimal(
        np.array([q0, q1]), robot=robot, max_velocity=robot.max_velocity, max_acceleration=amax
    ), 0


@pytest.mark.parametrize("kind", ["position", "velocity", "acceleration"])
def test_a_joint_limit_violation_is_refused(tmp_path, robot, kind):
    tr, j = _over(robot, kind)
    # The reference: the limit table of the Gen3.
    if kind == "position":
        worst = tr.q[:, j].max() - robot.upper[j]
    elif kind == "velocity":
        worst = np.abs(tr.qd[:, j]).max() - robot.max_velocity[j]
    else:
        worst = np.abs(tr.qdd[:, j]).max() - robot.max_acceleration[j]
    assert worst > 0.01
    path = tmp_path / "m.csv"
    with pytest.raises(MotionCheckError) as err:
        to_csv(tr, path)  # the Gen3's limits by default
    msg = str(err.value)
    assert f"{kind} limit of joint_{j + 1}" in msg and "at t = " in msg and "by " in msg
    assert not list(tmp_path.iterdir())
    # The opt-out writes it, every value as the law made it.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UncheckedMotionWarning)
        to_csv(tr, path, robot=robot, check=False)
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.testing.assert_array_equal(data[:, 1:8], tr.q)


def test_the_ros2_file_of_a_checked_motion_round_trips_through_cdr(tmp_path, robot):
    yaml = pytest.importorskip("yaml")
    from ros2_cdr import cdr_round_trip

    tr = swing(robot, "time_optimal", 50)
    scene, _ = forearm_ball(robot)
    far = Scene([Sphere(scene[0].center + np.array([0.0, 0.0, 0.3]), 0.005)])
    path = tmp_path / "m.yaml"
    to_ros2_yaml(tr, path, robot=robot, scene=far)
    d = yaml.safe_load(path.read_text())
    back = cdr_round_trip(d)
    q = np.array([p.positions for p in back.points])
    qdd = np.array([p.accelerations for p in back.points])
    np.testing.assert_array_equal(q, tr.q)
    assert (np.abs(qdd) <= robot.max_acceleration).all()


def test_kortex_checks_the_gen3_limits_beyond_kortexs(tmp_path, robot):
    """Kortex limits raised past the Gen3's (4.94 rad/s² on joints 1–4): the format accepts the
    motion, the Gen3's table does not."""
    from dataclasses import replace

    lim = replace(KORTEX_LIMITS, max_acceleration=math.degrees(9.0))
    q0 = robot.home.copy()
    q1 = q0.copy()
    q1[0] += 0.5
    vmax = robot.max_velocity * 0.5
    tr = time_optimal(
        np.array([q0, q1]), robot=robot, max_velocity=vmax, max_acceleration=8.9, dt=1e-3
    )
    with pytest.raises(MotionCheckError, match=r"acceleration limit of joint_1 \(4.94 rad/s²\)"):
        to_kortex(tr, tmp_path / "m.json", limits=lim)
    assert not list(tmp_path.iterdir())
    fast = gen3(max_acceleration=9.0)
    to_kortex(tr, tmp_path / "m.json", robot=fast, limits=lim)  # a robot that allows it
    assert json.loads((tmp_path / "m.json").read_text())["mode"].endswith("POSITION")


def test_bad_arguments_name_them(robot):
    tr = swing(robot)
    scene, _ = forearm_ball(robot)
    with pytest.raises(Exception, match=r"^margin"):
        check_motion(tr, robot, scene, margin=-1.0)
    with pytest.raises(Exception, match=r"^robot: expected an opah\.robot\.Robot"):
        check_motion(tr, object())
