"""Inverse kinematics along paths: accuracy, limits, continuity, orientation, failures."""

import numpy as np
import pytest

import opah
from opah import Curve
from opah.paper import datafiles as paper_data
from opah.paper import paper_placement
from opah.robot import Placement, arc_length_points, gen3

# The paper's optimal paths (Tables II, IV, VI): example -> (row, λ).
OPTIMAL = {
    1: (4, (-1.2134, 0.8085, 0.8449)),
    2: (5, (-0.3504, -0.5651, 1.4121)),
    3: (5, (-1.7566, 1.7882, 1.1029)),
}


def examples():
    return paper_data.examples()["examples"]


@pytest.fixture(scope="module")
def robot():
    return gen3()


@pytest.fixture(scope="module")
def optimal_paths():
    """Base-frame points of each optimal path at 200 points of constant arc-length spacing."""
    out = {}
    for k, (row, lam) in OPTIMAL.items():
        e = examples()[str(k)]
        cp = np.array([e["start"], *e["rows"][row - 1], e["goal"]], float)
        c = Curve(cp, lam, domain="any")
        t, _ = arc_length_points(c, 200)
        out[k] = paper_placement(k).apply(c.evaluate(t))
    return out


@pytest.mark.parametrize("example", [1, 2, 3])
def test_arc_length_sampling_matches_the_curve(example):
    row, lam = OPTIMAL[example]
    e = examples()[str(example)]
    c = Curve(np.array([e["start"], *e["rows"][row - 1], e["goal"]], float), lam, domain="any")
    t_fast, s = arc_length_points(c, 7)
    t_exact, s_exact = arc_length_points(c, 7, exact=True)  # curve.parameter_at_length
    np.testing.assert_allclose(s, s_exact, rtol=0, atol=1e-15)
    # Both invert s(t) to ~1e-14 L; the speed is ≥ 1 unit per unit t here, so t agrees to 1e-12.
    np.testing.assert_allclose(t_fast, t_exact, rtol=0, atol=1e-12)
    np.testing.assert_allclose(c.arc_length(t_fast), s * c.length(), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("example", [1, 2, 3])
def test_optimal_paths_are_tracked(robot, optimal_paths, example):
    pts = optimal_paths[example]
    sol = robot.ik(pts)
    assert sol.q.shape == (200, 7)
    got = robot.positions(sol.q)
    # IK tolerance is 1e-9 m; the spec asks 1e-6 m.
    assert np.linalg.norm(got - pts, axis=1).max() < 1e-6
    np.testing.assert_array_less(sol.error, 1e-6)
    assert robot.within_limits(sol.q)
    # Neighbouring points are ≤ 3.5 mm apart: a continuous joint path moves a few mrad per
    # step (a branch switch would move ≥ 0.25 rad, the default bound).
    assert sol.max_jump < 0.05
    # Continuous joints: no 2π jumps anywhere.
    assert np.abs(np.diff(sol.q, axis=0)).max() < np.pi


def test_hull_of_each_example_is_reachable(robot):
    """Every obstacle point, start and goal, and random hull points, IK'd from home."""
    rng = np.random.default_rng(5)
    for k in (1, 2, 3):
        e = examples()[str(k)]
        pts = np.array([e["start"], e["goal"]] + [p for r in e["rows"] for p in r], float)
        w = rng.dirichlet(np.full(len(pts), 0.3), size=40)
        base = paper_placement(k).apply(np.vstack([pts, w @ pts]))
        for p in base:
            sol = robot.ik(p[None])
            assert sol.error[0] < 1e-6 and robot.within_limits(sol.q)


def test_every_cbc_path_is_tracked(robot):
    """The classical curve (λ = 0) of every row of every example, with uniform t."""
    for k in (1, 2, 3):
        e = examples()[str(k)]
        pl = paper_placement(k)
        for row in e["rows"]:
            c = Curve(np.array([e["start"], *row, e["goal"]], float))
            pts = pl.apply(c.evaluate(np.linspace(0, 1, 300)))
            sol = robot.ik(pts)
            assert np.linalg.norm(robot.positions(sol.q) - pts, axis=1).max() < 1e-6
            assert robot.within_limits(sol.q)


def test_full_turn_of_joint_1_has_no_wrap_jump(robot):
    # A circle about the base axis: joint 1 must turn through 2π continuously.
    a = np.linspace(0, 2 * np.pi, 400)
    pts = np.column_stack([0.5 * np.cos(a), 0.5 * np.sin(a), np.full_like(a, 0.35)])
    sol = robot.ik(pts)
    assert np.linalg.norm(robot.positions(sol.q) - pts, axis=1).max() < 1e-6
    assert np.abs(np.diff(sol.q, axis=0)).max() < 0.1
    # Joint 1 carries most of the turn (joints 3, 5 share it): its values leave (-π, π]
    # continuously instead of jumping by 2π.
    assert np.ptp(sol.q[:, 0]) > np.pi


def test_fixed_and_per_point_orientation(robot):
    pts = np.column_stack([np.full(60, 0.45), np.linspace(-0.15, 0.15, 60), np.full(60, 0.30)])
    sol = robot.ik(pts, orientation="fixed")
    r0 = robot.fk(robot.home)[:3, :3]
    tf = robot.fk(sol.q)
    np.testing.assert_allclose(tf[:, :3, :3], np.broadcast_to(r0, (60, 3, 3)), atol=1e-8)
    np.testing.assert_allclose(tf[:, :3, 3], pts, atol=1e-8)
    # Per point: tilt the tool progressively about the base x axis.
    ang = np.linspace(0, 0.4, 60)
    rx = np.array([[[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]] for t in ang])
    target = rx @ r0
    sol = robot.ik(pts, orientation=target)
    tf = robot.fk(sol.q)
    np.testing.assert_allclose(tf[:, :3, :3], target, atol=1e-8)
    np.testing.assert_allclose(tf[:, :3, 3], pts, atol=1e-8)
    assert sol.rot_error.max() < 1e-8


def test_out_of_reach_names_the_index(robot):
    pts = np.array([[0.45, 0.0, 0.3], [0.5, 0.0, 0.3], [0.55, 0.0, 0.3], [1.5, 0.0, 0.3]])
    with pytest.raises(opah.UnreachableError, match=r"points\[3\].*out of reach") as info:
        robot.ik(pts)
    assert info.value.index == 3
    assert isinstance(info.value, ValueError)


def test_joint_limit_failure_names_the_index():
    # Elbow and wrist limited to ±0.3 rad: the arm cannot fold to reach near the shoulder.
    lim = [
        (-np.inf, np.inf),
        (-2.24, 2.24),
        (-np.inf, np.inf),
        (-0.3, 0.3),
        (-np.inf, np.inf),
        (-0.3, 0.3),
        (-np.inf, np.inf),
    ]
    q_ok = np.array([0.0, 0.5, 0.0, 0.2, 0.0, 0.2, 0.0])
    r = gen3(position_limits=lim, home=q_ok)
    p0 = r.positions(q_ok)
    pts = np.array([p0, p0 + np.array([0.0, 0.01, 0.0]), [0.3, 0.0, 0.3]])
    assert np.linalg.norm(pts[2] - r.reach[0]) < r.reach[1]  # inside the reach ball
    with pytest.raises(opah.UnreachableError, match=r"points\[2\].*joint limit"):
        r.ik(pts)


def test_jump_bound(robot):
    # Two points far apart: the tracked solution moves more than a tiny bound allows.
    pts = np.array([[0.45, -0.2, 0.3], [0.45, 0.2, 0.3]])
    with pytest.raises(opah.UnreachableError, match=r"points\[1\].*joint jump"):
        robot.ik(pts, max_jump=0.05)
    sol = robot.ik(pts, max_jump=1.0)
    assert sol.max_jump <= 1.0


def test_bad_arguments(robot):
    with pytest.raises(opah.ArrayShapeError, match="points"):
        robot.ik(np.zeros((4, 2)))
    with pytest.raises(opah.NonFiniteError, match="points"):
        robot.ik([[0.4, 0.0, np.nan]])
    with pytest.raises(opah.OpahError, match="orientation"):
        robot.ik([[0.4, 0, 0.3]], orientation="upright")
    with pytest.raises(opah.OpahError, match="rotation"):
        robot.ik([[0.4, 0, 0.3]], orientation=np.ones((3, 3)))
    with pytest.raises(opah.ArrayShapeError, match="q0"):
        robot.ik([[0.4, 0, 0.3]], q0=np.zeros(6))


def test_placement_maps_and_inverts():
    rot = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    pl = Placement(units="mm", offset=(0.1, 0.2, 0.3), rotation=rot)
    p = np.array([[10.0, 20.0, 30.0]])
    np.testing.assert_allclose(pl.apply(p), [[0.1 - 0.02, 0.2 + 0.01, 0.33]], atol=1e-15)
    np.testing.assert_allclose(pl.inverse(pl.apply(p)), p, atol=1e-12)
    assert Placement.from_dict(pl.to_dict()) == pl
    with pytest.raises(opah.OpahError, match="units"):
        Placement(units="furlong")
    with pytest.raises(opah.OpahError, match="rotation"):
        Placement(rotation=2 * np.eye(3))


def test_placement_for_paper_scenarios():
    from opah.paper.examples import paper
    from opah.robot import placement_for

    for k in (1, 2, 3):
        assert placement_for(paper(k)) == paper_placement(k)
    assert placement_for(object()) == Placement("cm")
