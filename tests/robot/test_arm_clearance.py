"""Whole-arm clearance: Gen3 link capsules against obstacles, continuous over the motion.

References: a numpy forward kinematics of the URDF joints (opah.curve.reference.link_frames) and a
dense sweep of the configurations the motion visits (20001 per motion), measured with numpy
point–segment distances.
"""

import numpy as np
import pytest

import opah
from opah.curve.reference import capsule_segments, segment_point_distance
from opah.robot import (
    GEN3_COLLISION,
    Placement,
    Robot,
    arm_clearance,
    gen3,
    jerk_limited,
    link_segments,
    time_optimal,
    trapezoidal,
)
from opah.scene import Point, Scene, Sphere

# A point the forearm sweeps through when joint 1 turns from -1 to +1 rad about home, 0.37 m
# from the tool's path.
OBSTACLE = np.array([0.16, 0.008, 0.615])
ABOVE = OBSTACLE + np.array([0.0, 0.0, 0.09])  # 9 cm higher: only the upper arm reaches it


@pytest.fixture(scope="module")
def robot():
    return gen3()


def swing(robot, n_samples=4, law=trapezoidal):
    q0, q1 = robot.home.copy(), robot.home.copy()
    q0[0], q1[0] = -1.0, 1.0
    return law(np.array([q0, q1]), robot=robot, n_samples=n_samples)


def swing_segments(robot, n=20001):
    """(n, k, 2, 3) capsules over the swing's configurations, from the numpy FK: joint 1 turns
    every link after it rigidly about the base z axis, so the home pose's capsules are turned
    by each angle (checked against the FK at a few angles)."""
    home = capsule_segments(robot, robot.home)
    th = np.linspace(-1.0, 1.0, n)
    c, s = np.cos(th), np.sin(th)
    rz = np.zeros((n, 3, 3))
    rz[:, 0, 0], rz[:, 0, 1], rz[:, 1, 0], rz[:, 1, 1], rz[:, 2, 2] = c, s, -s, c, 1.0
    seg = np.einsum("nij,kej->nkei", rz, home)
    seg[:, [i for i, cap in enumerate(robot.collision) if cap.frame == 0]] = home[
        [i for i, cap in enumerate(robot.collision) if cap.frame == 0]
    ]
    for i in (0, n // 3, n - 1):
        q = robot.home.copy()
        q[0] = th[i]
        np.testing.assert_allclose(seg[i], capsule_segments(robot, q), atol=1e-12)
    return seg


def dense_minimum(robot, point, radius=0.0, n=20001):
    """Per-link minimum signed distance of the capsules to a ball over the swing's
    configurations (negative: the capsule enters the ball by that depth — for a capsule and a
    ball, axis–centre distance minus both radii is the exact signed distance)."""
    seg = swing_segments(robot, n)
    radii = np.array([c.radius for c in robot.collision])
    d = segment_point_distance(seg[:, :, 0], seg[:, :, 1], np.asarray(point)) - radii - radius
    best = d.min(axis=0)
    return dict(zip([c.link for c in robot.collision], best, strict=True))


def test_capsules_follow_the_links(robot):
    rng = np.random.default_rng(3)
    q = rng.uniform(-2, 2, size=(5, 7))
    got = link_segments(robot, q)
    for i in range(5):
        np.testing.assert_allclose(got[i], capsule_segments(robot, q[i]), atol=1e-12)
    # The bracelet capsule holds the tool point (the mesh reaches the tool flange).
    seg = got[:, -1]
    tool = robot.positions(q)
    d = segment_point_distance(seg[:, 0], seg[:, 1], tool)
    assert (d < GEN3_COLLISION[-1].radius).all()


def test_obstacle_on_a_link_sweep_far_from_the_tool_is_caught(robot):
    traj = swing(robot, n_samples=4)  # samples at ±0.5 rad, none near the obstacle
    scene = Scene([Point(OBSTACLE)])
    tool = robot.positions(traj.q)
    assert np.linalg.norm(tool - OBSTACLE, axis=1).min() > 0.3  # samples
    tool_dense = robot.positions(swing(robot, n_samples=2001).q)
    assert np.linalg.norm(tool_dense - OBSTACLE, axis=1).min() > 0.3  # the whole tool path
    # At the samples every link is more than 1 cm away: a sampled check would pass.
    radii = np.array([c.radius for c in robot.collision])
    for q in traj.q:
        seg = capsule_segments(robot, q)
        assert (segment_point_distance(seg[:, 0], seg[:, 1], OBSTACLE) - radii > 0.01).all()
    res = arm_clearance(robot, traj, scene, Placement("m"), margin=0.01)
    assert res.ok is False
    v = res.violation
    assert v.link == "forearm_link" and v.obstacle_index == 0 and v.obstacle == scene[0]
    assert traj.t[1] < v.time < traj.t[2]  # between the samples
    assert "forearm_link" in res.reason()


def test_minimum_matches_a_dense_sweep(robot):
    center = ABOVE
    want = dense_minimum(robot, center, radius=0.02)
    traj = swing(robot, n_samples=6)
    res = arm_clearance(robot, traj, Scene([Sphere(center, 0.02)]), Placement("m"), tolerance=1e-5)
    for lc in res.links:
        w = want[lc.link]
        # Certified: the bound is below the truth (≤ the dense minimum), the reported
        # distance is a real configuration's (≥ truth), within the tolerance of the bound.
        assert lc.lower_bound <= w + 1e-12
        assert lc.distance - lc.lower_bound <= 1e-5 + 1e-12
        # The dense sweep overestimates by at most half a step's motion (≈ 3e-5 m).
        assert abs(lc.distance - w) < 5e-5, (lc.link, lc.distance, w)
    assert res.nearest.link == min(want, key=want.get) and res.ok is None


def test_just_outside_the_margin_passes_just_inside_fails(robot):
    center = ABOVE + np.array([0.0, 0.0, 0.03])
    d = min(dense_minimum(robot, center).values())
    assert d > 0.01
    scene = Scene([Point(center)])
    traj = swing(robot, n_samples=6)
    ok = arm_clearance(robot, traj, scene, Placement("m"), margin=d - 1e-3)
    assert ok.ok and all(lc.lower_bound >= d - 1e-3 for lc in ok.links)
    bad = arm_clearance(robot, traj, scene, Placement("m"), margin=d + 1e-3)
    assert bad.ok is False and bad.violation.distance < d + 1e-3


def test_placement_scales_the_scene(robot):
    # The same obstacle given in cm, offset and rotated by the placement: same distances (m).
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    pl = Placement("cm", offset=(0.1, -0.2, 0.05), rotation=rot)
    local = pl.inverse(ABOVE)
    traj = swing(robot, n_samples=6)
    a = arm_clearance(robot, traj, Scene([Sphere(local, 2.0)]), pl)
    b = arm_clearance(robot, traj, Scene([Sphere(ABOVE, 0.02)]), Placement("m"))
    for x, y in zip(a.links, b.links, strict=True):
        assert x.distance == pytest.approx(y.distance, abs=1e-9)


@pytest.mark.parametrize("law", [jerk_limited, time_optimal])
def test_other_time_laws(robot, law):
    if law is jerk_limited:
        pytest.importorskip("ruckig")
    traj = swing(robot, n_samples=400, law=law)
    center = ABOVE
    want = min(dense_minimum(robot, center, n=4001).values())
    res = arm_clearance(robot, traj, Scene([Point(center)]), Placement("m"))
    # The spline of time_optimal leaves the straight line only by its interpolation error.
    assert res.nearest.lower_bound <= want + 1e-9
    assert res.nearest.distance == pytest.approx(want, abs=2e-4)


def test_urdf_primitive_collision(tmp_path):
    urdf = """<robot name="two">
      <link name="base"><collision><geometry><sphere radius="0.1"/></geometry></collision></link>
      <link name="arm">
        <collision><origin xyz="0 0 0.25"/><geometry><cylinder radius="0.04" length="0.5"/></geometry></collision>
        <visual><geometry><box size="1 1 1"/></geometry></visual>
      </link>
      <link name="hand">
        <collision><origin xyz="0.05 0 0" rpy="0 1.5707963267948966 0"/>
          <geometry><capsule radius="0.03" length="0.1"/></geometry></collision>
        <collision><geometry><mesh filename="hand.stl"/></geometry></collision>
      </link>
      <link name="tip"><collision><geometry><box size="0.02 0.2 0.06"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
        <axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
      <joint name="j2" type="revolute"><parent link="arm"/><child link="hand"/>
        <origin xyz="0 0 0.5"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/></joint>
      <joint name="fix" type="fixed"><parent link="hand"/><child link="tip"/>
        <origin xyz="0.2 0 0" rpy="0 0 1.5707963267948966"/></joint>
    </robot>"""
    path = tmp_path / "two.urdf"
    path.write_text(urdf)
    r = Robot.from_urdf(path)
    assert r.collision_skipped == ("hand",)
    caps = {c.link: c for c in r.collision}
    assert [c.source for c in r.collision] == ["sphere", "cylinder", "capsule", "box"]
    np.testing.assert_allclose(caps["base"].a, 0, atol=1e-15)
    np.testing.assert_allclose([caps["arm"].a, caps["arm"].b], [[0, 0, 0], [0, 0, 0.5]], atol=1e-15)
    # Capsule along z turned by pitch 90° → along +x about (0.05, 0, 0).
    np.testing.assert_allclose(
        sorted([caps["hand"].a, caps["hand"].b]), [[0.0, 0, 0], [0.1, 0, 0]], atol=1e-12
    )
    # The tip box (fixed to hand, yawed 90°): its longest side (y, 0.2) runs along the hand's
    # x; radius the half-diagonal of 0.02 × 0.06.
    tip = caps["tip"]
    assert tip.frame == 2 and tip.radius == pytest.approx(np.hypot(0.01, 0.03))
    np.testing.assert_allclose(sorted([tip.a, tip.b]), [[0.1, 0, 0], [0.3, 0, 0]], atol=1e-12)
    # An obstacle 0.1 m beside the arm's plane of motion, level with its middle at j1 = 0.3.
    q = np.zeros((2, 2))
    q[1, 0] = 0.6
    traj = trapezoidal(q, 1.0, 1.0, n_samples=3)
    c, s = np.cos(0.3), np.sin(0.3)
    p = np.array([0.25 * s, 0.1, 0.25 * c])
    res = arm_clearance(r, traj, [Point(p)], Placement("m"), links=["arm"])
    assert res.links[0].distance == pytest.approx(0.1 - 0.04, abs=1e-4)


def test_bad_input(robot):
    traj = swing(robot)
    with pytest.raises(opah.OpahError, match="links"):
        arm_clearance(robot, traj, [Point(OBSTACLE)], links=["elbow"])
    with pytest.raises(opah.OpahError, match="margin"):
        arm_clearance(robot, traj, [Point(OBSTACLE)], margin=float("nan"))
    bare = Robot(robot.joints)
    with pytest.raises(opah.OpahError, match="no collision capsules"):
        arm_clearance(bare, traj, [Point(OBSTACLE)])


def test_stage_keeps_the_first_candidate_whose_arm_is_clear(robot):
    from opah import Curve
    from opah.planning.arm_stage import ArmCandidate, arm_clearance_stage

    home = robot.positions(robot.home)

    def line(d):
        end = home + np.asarray(d)
        return Curve(np.array([home + k * (end - home) / 3 for k in range(4)]), (0, 0, 0))

    # Where the forearm ends when the tool moves 30 cm to +y (from the IK of that path).
    obstacle = Sphere((0.147, 0.091, 0.612), 0.01)
    cands = [
        ArmCandidate(0, 0, 1.0, line([1.2, 0.0, 0.0])),  # out of reach
        ArmCandidate(3, 1, 2.0, line([-0.1, 0.3, 0.0])),  # forearm into the obstacle
        ArmCandidate(5, 0, 3.0, line([-0.1, -0.3, 0.0])),  # clear
        ArmCandidate(6, 0, 4.0, line([-0.1, -0.2, 0.0])),  # never tried
    ]
    opts = {"n_points": 50, "n_waypoints": 5}
    res = arm_clearance_stage(
        cands, [obstacle], 0.02, robot=robot, placement=Placement("m"), motion_options=opts
    )
    assert res.chosen == 5
    assert [a["status"] for a in res.attempts] == ["unreachable", "collides", "clear"]
    assert res.attempts[0]["reason"].startswith("unreachable: path point")
    assert (
        "forearm_link" in res.attempts[1]["reason"] and "obstacles[0]" in res.attempts[1]["reason"]
    )
    # The tool never comes near the obstacle: only the arm's body does.
    tool_end = home + np.array([-0.1, 0.3, 0.0])
    assert np.linalg.norm(tool_end - obstacle.center) > 0.25
    assert res.timings["arm_clearance"] > 0 and res.timings["arm_motion"] > 0
    none = arm_clearance_stage(
        cands[1:2], [obstacle], 0.02, robot=robot, placement=Placement("m"), motion_options=opts
    )
    assert none.chosen is None and "forearm_link" in none.reason()


def test_stage_holds_the_tool_axis(robot):
    from opah import Curve
    from opah.planning.arm_stage import ArmCandidate, arm_clearance_stage

    home = robot.positions(robot.home)
    end = home + np.array([-0.1, -0.3, 0.0])
    curve = Curve(np.array([home + k * (end - home) / 3 for k in range(4)]), (0, 0, 0))
    z0 = robot.fk(robot.home)[:3, 2]
    far = [Sphere((-0.5, 0.0, 0.2), 0.01)]
    kw = {"robot": robot, "placement": Placement("m"), "motion_options": {"n_points": 50}}
    held = arm_clearance_stage(
        [ArmCandidate(5, 0, 3.0, curve)], far, 0.0, **kw, orientation={"axis": z0}
    )
    assert held.chosen == 5 and held.attempts[0]["status"] == "clear"
    assert held.to_dict()["orientation"]["axis"] == pytest.approx(z0.tolist(), abs=1e-12)
    # The flange pointing back at the base along the whole line: no motion holds that.
    back = arm_clearance_stage(
        [ArmCandidate(5, 0, 3.0, curve)], far, 0.0, **kw, orientation={"axis": -z0}
    )
    assert back.chosen is None and back.attempts[0]["status"] == "unreachable"


def test_plan_with_arm_clearance():
    from opah.paper.examples import paper

    sc = paper(1)
    plain = opah.plan(sc, samples=300, seed=0)
    # A margin every motion keeps (only the base's capsule checked, far below the path): the
    # ordinary choice, with the stage's cost reported.
    g = gen3()
    base_only = Robot(
        g.joints, name="gen3", home=g.home, max_acceleration=8.6, collision=GEN3_COLLISION[:1]
    )
    easy = opah.plan(sc, samples=300, seed=0, arm_clearance=0.01, arm_options={"robot": base_only})
    assert easy.ok and easy.pair == plain.pair
    rec = easy.settings["arm_clearance"]
    assert rec["chosen"] == int(np.flatnonzero(plain.candidates.is_candidate)[0])
    assert [a["status"] for a in rec["attempts"]] == ["clear"]
    assert easy.timings["arm_clearance"] > 0 and easy.timings["arm_motion"] > 0
    # Example 1 at the paper's scale: the path passes within 5 mm of point obstacles, so the
    # 4–5 cm wrist and bracelet capsules cannot keep 1 cm: infeasible, each try explained.
    hard = opah.plan(sc, samples=300, seed=0, arm_clearance=0.01, arm_options={"max_candidates": 3})
    assert hard.status == "infeasible" and hard.pair is None
    tried = hard.settings["arm_clearance"]["attempts"]
    assert len(tried) == 3 and all(a["status"] == "collides" for a in tried)
    assert "no pair candidate keeps the arm 10.0 mm clear" in hard.reason
    assert "bracelet_link" in hard.reason or "wrist" in hard.reason
    # The record survives the JSON round trip.
    back = opah.PlanResult.from_json(hard.to_json())
    assert back.settings["arm_clearance"]["attempts"][0]["reason"] == tried[0]["reason"]


def test_robot_pickles_with_its_capsules(robot):
    import pickle

    r = pickle.loads(pickle.dumps(robot))
    assert r.collision == robot.collision


def forearm_axis_point(robot):
    """A point on the forearm capsule's axis at the swing's middle configuration (home)."""
    k = [c.link for c in robot.collision].index("forearm_link")
    seg = capsule_segments(robot, robot.home)[k]
    return 0.5 * (seg[0] + seg[1]), robot.collision[k].radius


def test_margin_zero_rejects_an_obstacle_inside_the_forearm(robot):
    center, _ = forearm_axis_point(robot)
    scene = Scene([Sphere(center, 0.005)])
    res = arm_clearance(robot, swing(robot, n_samples=6), scene, Placement("m"), margin=0.0)
    assert res.ok is False and res.collides
    fore = next(lc for lc in res.links if lc.link == "forearm_link")
    assert fore.valid is False and fore.distance < 0 and fore.lower_bound <= fore.distance
    assert res.reason().startswith("forearm_link enters obstacles[0] by")


def test_penetration_depth_matches_a_dense_numpy_sweep(robot):
    center, radius = forearm_axis_point(robot)
    scene = Scene([Sphere(center, 0.005)])
    res = arm_clearance(robot, swing(robot, n_samples=6), scene, Placement("m"), tolerance=1e-8)
    want = dense_minimum(robot, center, radius=0.005, n=100001)
    fore = next(lc for lc in res.links if lc.link == "forearm_link")
    # The axis passes through the centre at the middle: depth = capsule + ball radius.
    assert want["forearm_link"] == pytest.approx(-(radius + 0.005), abs=1e-9)
    for lc in res.links:
        # Dense steps of 2e-5 rad move the capsule by < 1e-5 m; at a smooth minimum the
        # sampled minimum is within (1e-5)² / (2 · 0.2 m) of the true one.
        assert lc.distance == pytest.approx(want[lc.link], abs=1e-6), lc.link
        assert lc.lower_bound <= want[lc.link] + 1e-12
    assert fore.distance == pytest.approx(-(radius + 0.005), abs=1e-6)
    assert "forearm_link enters obstacles[0] by 53.5 mm" in res.reason()


def test_coarse_time_optimal_motion_ends_with_a_certified_bound(robot):
    # A curved joint path (three waypoints), time-optimal, sampled at 6 points only: the
    # deviation term (a Δt² / 8 ≈ 0.1 rad) dominates, yet the work stays bounded.
    q0, qm, q1 = robot.home.copy(), robot.home.copy(), robot.home.copy()
    q0[0], qm[0], qm[1], q1[0] = -1.0, 0.0, 0.5, 1.0
    path = np.array([q0, qm, q1])
    coarse = time_optimal(path, robot=robot, n_samples=6)
    dense = time_optimal(path, robot=robot, n_samples=4001)  # the same path, finely sampled
    where = ABOVE + np.array([0.0, 0.0, 0.03])
    scene = Scene([Point(where)])
    res = arm_clearance(robot, coarse, scene, Placement("m"))
    cap = 4 * 6 + 4096
    radii = np.array([c.radius for c in robot.collision])
    seg = link_segments(robot, dense.q)
    d = segment_point_distance(seg[:, :, 0], seg[:, :, 1], where) - radii
    for lc, w in zip(res.links, d.min(axis=0), strict=True):
        assert lc.lower_bound <= w and lc.evaluations <= cap + 6, lc
    for margin in (0.0, 0.01):
        m = arm_clearance(robot, coarse, scene, Placement("m"), margin=margin)
        assert m.evaluations <= len(robot.collision) * (cap + 6)
        assert m.ok is False and "not proved clear" in m.reason()


@pytest.mark.parametrize(
    "scale, match",
    [(np.nan, "not finite"), (1e300, "exceeds 1e6"), (1e7, "exceeds 1e6")],
)
def test_bad_joint_values(robot, scale, match):
    from opah.robot import JointTrajectory

    tr = swing(robot)
    q = tr.q * scale
    bad = JointTrajectory(
        t=tr.t, q=q, qd=tr.qd, qdd=tr.qdd, joint_names=tr.joint_names, law="x", info={}
    )
    with pytest.raises(opah.OpahError, match=match):
        arm_clearance(robot, bad, [Point(OBSTACLE)], Placement("m"))


def test_stage_never_calls_a_colliding_attempt_clear(robot):
    from opah import Curve
    from opah.planning.arm_stage import ArmCandidate, arm_clearance_stage

    home = robot.positions(robot.home)
    end = home + np.array([-0.1, 0.3, 0.0])
    line = Curve(np.array([home + k * (end - home) / 3 for k in range(4)]), (0, 0, 0))
    obstacle = Sphere((0.147, 0.091, 0.612), 0.01)  # on the forearm's way
    opts = {"n_points": 50, "n_waypoints": 5}
    res = arm_clearance_stage(
        [ArmCandidate(3, 1, 2.0, line)],
        [obstacle],
        0.0,
        robot=robot,
        placement=Placement("m"),
        motion_options=opts,
    )
    (attempt,) = res.attempts
    assert res.chosen is None and attempt["status"] == "collides"
    assert "forearm_link enters obstacles[0]" in attempt["reason"]


def test_infeasible_reason_names_the_first_tries_and_counts_the_rest():
    from opah.planning.arm_stage import REASON_ROWS, ArmStageResult

    tries = [
        {"row": r, "op_sum": 10.0 + r, "status": "collides", "reason": f"link{r} enters"}
        for r in range(REASON_ROWS + 4)
    ]
    why = ArmStageResult(margin=0.01, attempts=tries).reason()
    assert why.startswith("no pair candidate keeps the arm 10.0 mm clear: row 0 (OP_sum 10): ")
    assert [f"link{r} enters" in why for r in range(len(tries))] == [True] * REASON_ROWS + [
        False
    ] * 4
    assert why.endswith("and 4 more candidate(s), listed in the result's arm_clearance attempts")
    few = ArmStageResult(margin=0.01, attempts=tries[:REASON_ROWS]).reason()
    assert "more candidate" not in few and few.count("; ") == REASON_ROWS - 1
