"""Forward kinematics and Jacobian of the Gen3 and of URDF chains, against numpy written here."""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import opah
from opah.robot import Robot, URDFError, gen3

PI = np.pi
URDF = Path(opah.__file__).parent / "data" / "gen3.urdf"


def _urdf_table():
    """(xyz, roll) of joints 1..7 and of the fixed tool, read from the shipped URDF with the
    standard library's XML parser (not opah's): the one copy of the numbers, every axis z."""
    joints = ET.parse(URDF).getroot().findall("joint")
    rows = []
    for j in joints:
        o = j.find("origin")
        xyz = tuple(float(v) for v in o.get("xyz").split())
        r, p, y = (float(v) for v in o.get("rpy").split())
        assert p == y == 0.0
        axis = j.find("axis")
        assert axis is None or axis.get("xyz") == "0 0 1"
        rows.append((xyz, r))
    assert [j.get("type") for j in joints][-1] == "fixed"
    return rows[:-1], rows[-1]


GEN3_TABLE, TOOL = _urdf_table()


def trans(xyz):
    t = np.eye(4)
    t[:3, 3] = xyz
    return t


def rot(axis, angle):
    """Rodrigues, as a 4x4."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    t = np.eye(4)
    t[:3, :3] = np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k
    return t


def rpy(r, p, y):
    return rot((0, 0, 1), y) @ rot((0, 1, 0), p) @ rot((1, 0, 0), r)


def gen3_fk_numpy(q):
    t = np.eye(4)
    for (xyz, roll), qi in zip(GEN3_TABLE, q, strict=True):
        t = t @ trans(xyz) @ rot((1, 0, 0), roll) @ rot((0, 0, 1), qi)
    return t @ trans(TOOL[0]) @ rot((1, 0, 0), TOOL[1])


@pytest.fixture(scope="module")
def robot():
    return gen3()


def test_home_pose_is_kinovas(robot):
    home = np.radians([0, 15, 180, -130, 0, 55, 90])
    np.testing.assert_array_equal(robot.home, home)
    p = robot.fk(home)[:3, 3]
    # Kinova quotes the home position to the millimetre; 2 mm leaves room for its rounding.
    assert np.linalg.norm(p - [0.456, 0.001, 0.434]) < 2e-3


def test_fk_matches_numpy_products(robot):
    rng = np.random.default_rng(0)
    q = rng.uniform(-3, 3, size=(50, 7))
    got = robot.fk(q)
    assert got.shape == (50, 4, 4)
    for qi, gi in zip(q, got, strict=True):
        # Seven 4x4 products of entries ≤ 1 in size: rounding stays ~1e-15; 1e-12 is the spec.
        np.testing.assert_allclose(gi, gen3_fk_numpy(qi), rtol=0, atol=1e-12)
    np.testing.assert_allclose(robot.fk(q[0]), got[0], rtol=0, atol=0)


def test_jacobian_matches_central_differences(robot):
    rng = np.random.default_rng(1)
    h = 1e-6
    for q in rng.uniform(-2, 2, size=(5, 7)):
        jac = robot.jacobian(q)
        assert jac.shape == (6, 7)
        t0 = robot.fk(q)
        for i in range(7):
            dq = np.zeros(7)
            dq[i] = h
            tp, tm = robot.fk(q + dq), robot.fk(q - dq)
            lin = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
            w = (tp[:3, :3] - tm[:3, :3]) / (2 * h) @ t0[:3, :3].T  # = skew(ω)
            ang = np.array([w[2, 1], w[0, 2], w[1, 0]])
            # Central differences: O(h²) ≈ 1e-12 truncation plus ~1e-16/h ≈ 1e-10 rounding.
            np.testing.assert_allclose(jac[:3, i], lin, atol=1e-8)
            np.testing.assert_allclose(jac[3:, i], ang, atol=1e-8)
    batch = robot.jacobian(rng.uniform(-2, 2, size=(3, 7)))
    assert batch.shape == (3, 6, 7)


def test_gen3_limits_and_overrides():
    r = gen3()
    assert r.joint_types == ["continuous", "revolute"] * 3 + ["continuous"]
    # The tightest Kinova source: ros_kortex's and ros2_kortex's 7-DOF gen3_macro.xacro (the
    # wider ±2.41 / ±2.66 / ±2.23 of ros2_kortex's kortex.ros2_control.xacro are not used).
    np.testing.assert_array_equal(r.upper[[1, 3, 5]], [2.24, 2.57, 2.09])
    np.testing.assert_array_equal(r.lower[[1, 3, 5]], [-2.24, -2.57, -2.09])
    assert np.isinf(r.upper[[0, 2, 4, 6]]).all()
    np.testing.assert_array_equal(r.max_velocity, [1.3963] * 4 + [1.2218] * 3)
    # Kinova's hard_joint_limits.yaml (ros_kortex MoveIt configuration of the Gen3 7 DOF).
    np.testing.assert_array_equal(r.max_acceleration, [4.94] * 4 + [9.5] * 3)
    lim = np.column_stack([r.lower, r.upper])
    lim[0] = (-1.0, 1.0)
    o = gen3(max_velocity=0.5, max_acceleration=np.arange(1, 8), position_limits=lim)
    np.testing.assert_array_equal(o.max_velocity, [0.5] * 7)
    np.testing.assert_array_equal(o.max_acceleration, np.arange(1, 8))
    assert o.joint_types[0] == "revolute" and o.upper[0] == 1.0
    with pytest.raises(opah.OpahError, match="max_velocity"):
        gen3(max_velocity=-1)
    with pytest.raises(opah.ArrayShapeError, match="position_limits"):
        gen3(position_limits=np.zeros((6, 2)))


def test_bad_q_names_the_argument(robot):
    with pytest.raises(opah.ArrayShapeError, match="q"):
        robot.fk(np.zeros(6))
    with pytest.raises(opah.NonFiniteError, match="q"):
        robot.fk([0, 0, np.nan, 0, 0, 0, 0])


URDF = """<?xml version="1.0"?>
<robot name="toy">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
  <link name="tip"/>
  <link name="side"/>
  <joint name="mount" type="fixed">
    <origin xyz="0.1 0 0.05" rpy="0 0 0.3"/><parent link="base"/><child link="a"/>
  </joint>
  <joint name="yaw" type="continuous">
    <origin xyz="0 0 0.2" rpy="0.1 -0.2 0.4"/><parent link="a"/><child link="b"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="pitch" type="revolute">
    <origin xyz="0.05 0.02 0.3" rpy="1.5707963267948966 0 0"/><parent link="b"/><child link="c"/>
    <axis xyz="0 1 1"/><limit lower="-2" upper="2" effort="10" velocity="1.5"/>
  </joint>
  <joint name="slide" type="prismatic">
    <origin xyz="0.3 0 0" rpy="0 0.5 0"/><parent link="c"/><child link="d"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.2" effort="10" velocity="0.25"/>
  </joint>
  <joint name="flange" type="fixed">
    <origin xyz="0 0 0.07" rpy="0.2 0.3 -0.1"/><parent link="d"/><child link="tip"/>
  </joint>
  <joint name="branch" type="fixed"><parent link="base"/><child link="side"/></joint>
</robot>
"""


def toy_fk_numpy(q):
    t = trans((0.1, 0, 0.05)) @ rpy(0, 0, 0.3)
    t = t @ trans((0, 0, 0.2)) @ rpy(0.1, -0.2, 0.4) @ rot((0, 0, 1), q[0])
    t = t @ trans((0.05, 0.02, 0.3)) @ rpy(PI / 2, 0, 0) @ rot((0, 1, 1), q[1])
    t = t @ trans((0.3, 0, 0)) @ rpy(0, 0.5, 0) @ trans((q[2], 0, 0))
    return t @ trans((0, 0, 0.07)) @ rpy(0.2, 0.3, -0.1)


def test_urdf_chain_with_prismatic_and_fixed_joints(tmp_path):
    path = tmp_path / "toy.urdf"
    path.write_text(URDF)
    with pytest.raises(URDFError, match="tip"):
        Robot.from_urdf(path)  # two leaves: tip and side
    r = Robot.from_urdf(path, tip="tip", max_acceleration=3.0)
    assert r.dof == 3 and r.joint_names == ["yaw", "pitch", "slide"]
    assert r.joint_types == ["continuous", "revolute", "prismatic"]
    np.testing.assert_array_equal(r.max_velocity, [np.inf, 1.5, 0.25])
    np.testing.assert_array_equal(r.lower[1:], [-2, 0])
    rng = np.random.default_rng(2)
    for q in rng.uniform([-3, -2, 0], [3, 2, 0.2], size=(20, 3)):
        np.testing.assert_allclose(r.fk(q), toy_fk_numpy(q), rtol=0, atol=1e-12)
    # The prismatic column of the Jacobian is its axis in the base frame, no rotation.
    q = np.array([0.3, 0.4, 0.1])
    jac = r.jacobian(q)
    h = 1e-6
    e3 = np.array([0, 0, h])
    lin = (r.fk(q + e3)[:3, 3] - r.fk(q - e3)[:3, 3]) / (2 * h)
    np.testing.assert_allclose(jac[:3, 2], lin, atol=1e-8)
    np.testing.assert_array_equal(jac[3:, 2], 0.0)


def test_gen3_urdf_equals_the_table():
    from importlib import resources

    with resources.as_file(resources.files("opah").joinpath("data", "gen3.urdf")) as p:
        r = Robot.from_urdf(p)
    q = np.random.default_rng(3).uniform(-2, 2, size=(10, 7))
    np.testing.assert_allclose(r.fk(q), np.array([gen3_fk_numpy(x) for x in q]), atol=1e-12, rtol=0)


PC = "<parent link='a'/><child link='b'/>"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("<robot name='x'></robot>", "no <joint>"),
        (f"<robot><joint name='j' type='floating'>{PC}</joint></robot>", "floating"),
        (f"<robot><joint name='j' type='revolute'>{PC}</joint></robot>", "limit"),
        (
            f"<robot><joint name='j' type='continuous'><origin xyz='0 0'/>{PC}</joint></robot>",
            "xyz",
        ),
        ("<notrobot/>", "root element"),
        ("<robot><joint", "cannot read"),
    ],
)
def test_bad_urdf_is_named(text, match):
    with pytest.raises(URDFError, match=match):
        Robot.from_urdf(text)


def test_the_design_docs_joint_table_is_the_urdfs():
    # docs/design.md §5 prints the table for readers; the URDF is the copy code reads.
    doc = (Path(__file__).parents[2] / "docs" / "design.md").read_text(encoding="utf-8")
    names = {"π": PI, "π/2": PI / 2, "-π/2": -PI / 2}
    section = doc[doc.index("## §5") :]
    section = section[: section.index("\n## ", 1)]
    rows = [
        ln.split("|")[1:-1]
        for ln in section.splitlines()
        if ln.startswith("| ") and ln.split("|")[1].strip() in {*"1234567", "tool (fixed)"}
    ]
    got = [
        (tuple(float(v) for v in r[1].split(",")), names[r[2].split(",")[0].strip()]) for r in rows
    ]
    assert got == [*GEN3_TABLE, TOOL]
