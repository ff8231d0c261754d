"""A tool on the Gen3's flange: the TCP the kinematics follow, its capsules in the clearance.

References: the bare arm's own flange pose (4 × 4) composed in numpy with the TCP offset, and
numpy point–segment distances of the tool's capsule at the arm's configurations.
"""

import numpy as np
import pytest

import opah
from opah.curve.reference import segment_point_distance
from opah.robot import Placement, Tool, arm_clearance, gen3, link_segments, trapezoidal
from opah.scene import Point, Scene

OFFSET = np.array([0.01, -0.02, 0.15])
TOOL = Tool(OFFSET, [((0, 0, 0.02), (0.0, 0.0, 0.13), 0.04)], name="gripper")


def test_tcp_is_the_flange_composed_with_the_offset():
    bare, armed = gen3(), gen3(tool=TOOL)
    rng = np.random.default_rng(5)
    q = armed.home + rng.uniform(-0.8, 0.8, size=(20, 7))
    flange = bare.fk(q)
    want = flange[:, :3, :3] @ OFFSET + flange[:, :3, 3]
    np.testing.assert_allclose(armed.positions(q), want, atol=1e-12)
    np.testing.assert_allclose(armed.fk(q)[:, :3, :3], flange[:, :3, :3], atol=1e-12)


def test_ik_and_the_time_laws_follow_the_tcp():
    armed = gen3(tool=TOOL)
    start = armed.positions(armed.home)
    pts = start + np.linspace(0, 1, 30)[:, None] * np.array([0.0, 0.15, -0.1])
    sol = armed.ik(pts)
    np.testing.assert_allclose(armed.positions(sol.q), pts, atol=1e-8)
    tr = trapezoidal(sol.q[[0, -1]], robot=armed)
    np.testing.assert_allclose(armed.positions(tr.q[-1]), pts[-1], atol=1e-8)


def test_arm_clearance_checks_the_tool():
    armed = gen3(tool=TOOL)
    q0, q1 = armed.home.copy(), armed.home.copy()
    q0[0], q1[0] = -0.5, 0.5
    traj = trapezoidal(np.array([q0, q1]), robot=armed, n_samples=5)
    # A point the tool's capsule sweeps through, beyond the bare arm's reach.
    seg = link_segments(armed, armed.home)[0, -1]
    point = 0.5 * (seg[0] + seg[1]) + np.array([0.0, 0.0, 0.02])
    res = arm_clearance(armed, traj, Scene([Point(point)]), Placement("m"), tolerance=1e-7)
    tool = next(lc for lc in res.links if lc.link == "tool:gripper[0]")
    # Numpy: the capsule at dense configurations of the swing.
    qd = trapezoidal(np.array([q0, q1]), robot=armed, n_samples=4001).q
    segs = link_segments(armed, qd)[:, -1]
    want = (segment_point_distance(segs[:, 0], segs[:, 1], point) - 0.04).min()
    assert want < 0 and tool.distance == pytest.approx(want, abs=1e-6)
    bare = arm_clearance(gen3(), traj, Scene([Point(point)]), Placement("m"), margin=0.0)
    assert (
        bare.ok
        and arm_clearance(armed, traj, [Point(point)], Placement("m"), margin=0.0).ok is False
    )


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Tool((0, 0, 0.1), [((0, 0, 0), (0, 0, 0.1), -0.01)]), "radius"),
        (lambda: Tool((0, 0, np.nan)), "offset"),
        (lambda: Tool((0, 0, 1e300)), "offset"),
        (lambda: Tool((0, 0)), "offset"),
        (lambda: Tool((0, 0, 0.1), [((0, 0, 0), (0, 0, 0.1))]), "capsules"),
        (lambda: gen3(tool="robotiq"), "tool"),
    ],
)
def test_bad_tools(make, match):
    with pytest.raises(opah.OpahError, match=match):
        make()


def test_robotiq_capsules_contain_the_gripper_mesh():
    from opah.robot.tool import robotiq_2f85_vertices

    bare, armed = gen3(), gen3(tool="robotiq_2f85")
    verts = robotiq_2f85_vertices()
    assert sum(len(v) for v in verts.values()) > 3000
    rng = np.random.default_rng(11)
    q = armed.home + rng.uniform(-1.0, 1.0, size=(4, 7))
    caps = [c for c in armed.collision if c.source == "tool"]
    assert [c.link for c in caps] == [f"tool:robotiq_2f85:{k}" for k in verts]
    segs = link_segments(armed, q)[:, -3:]  # the tool's capsules, base frame (the core's FK)
    for i, pose in enumerate(bare.fk(q)):
        for k, (name, v) in enumerate(verts.items()):
            world = v @ pose[:3, :3].T + pose[:3, 3]  # flange frame → base, numpy
            d = segment_point_distance(segs[i, k, 0], segs[i, k, 1], world)
            assert (d <= caps[k].radius + 1e-12).all(), name
    # The TCP is Kinova's tool_frame: 0.120 m along the flange's z.
    pose = bare.fk(armed.home)
    np.testing.assert_allclose(
        armed.positions(armed.home), pose[:3, 3] + 0.12 * pose[:3, 2], atol=1e-12
    )
