"""Kinova's ``PreComputedJointTrajectory`` as protobuf reads it: a descriptor built from Base.proto's
fields, the read-back of an opah Kortex file through the wire format, and the constraints of
Kinova's ``PlayPreComputedJointTrajectory`` page (see tests/robot/test_kortex.py)."""

from __future__ import annotations

import math

import numpy as np
from google.protobuf import descriptor_pb2, descriptor_pool, json_format, message_factory

from opah.robot import gen3

F = descriptor_pb2.FieldDescriptorProto


def kortex_message_class():
    """PreComputedJointTrajectory, from a descriptor built field by field."""
    fdp = descriptor_pb2.FileDescriptorProto(
        name="kortex_base_precomputed.proto", package="Kinova.Api.Base", syntax="proto3"
    )
    mode = fdp.enum_type.add(name="TrajectoryContinuityMode")
    for number, name in enumerate(("UNSPECIFIED", "POSITION", "SPEED", "ACCELERATION")):
        mode.value.add(name=f"TRAJECTORY_CONTINUITY_MODE_{name}", number=number)
    el = fdp.message_type.add(name="PreComputedJointTrajectoryElement")
    for number, name in enumerate(("joint_angles", "joint_speeds", "joint_accelerations"), 1):
        el.field.add(name=name, number=number, type=F.TYPE_FLOAT, label=F.LABEL_REPEATED)
    el.field.add(name="time_from_start", number=4, type=F.TYPE_FLOAT, label=F.LABEL_OPTIONAL)
    msg = fdp.message_type.add(name="PreComputedJointTrajectory")
    msg.field.add(
        name="mode",
        number=1,
        type=F.TYPE_ENUM,
        label=F.LABEL_OPTIONAL,
        type_name=".Kinova.Api.Base.TrajectoryContinuityMode",
    )
    msg.field.add(
        name="trajectory_elements",
        number=2,
        type=F.TYPE_MESSAGE,
        label=F.LABEL_REPEATED,
        type_name=".Kinova.Api.Base.PreComputedJointTrajectoryElement",
    )
    pool = descriptor_pool.DescriptorPool()
    pool.Add(fdp)
    desc = pool.FindMessageTypeByName("Kinova.Api.Base.PreComputedJointTrajectory")
    return message_factory.GetMessageClass(desc)


def read_back(path):
    """The file → the protobuf message → wire bytes → the message again: float32 arrays."""
    cls = kortex_message_class()
    msg = json_format.Parse(path.read_text(), cls())
    back = cls.FromString(msg.SerializeToString())
    el = back.trajectory_elements
    t = np.array([e.time_from_start for e in el], dtype=np.float32)
    q = np.array([list(e.joint_angles) for e in el], dtype=np.float32)
    qd = np.array([list(e.joint_speeds) for e in el], dtype=np.float32)
    qdd = np.array([list(e.joint_accelerations) for e in el], dtype=np.float32)
    return back, t, q, qd, qdd


def check_documented_constraints(back, t, q, qd, qdd, vmax=50.0, amax=1.0):
    """Kinova's page: 1 ms steps from 0, ≤ 30 s / 30000 points, joint limits, |v| ≤ 50 °/s,
    |a| ≤ 1 °/s², position continuity; and the motion ends at rest."""
    robot = gen3()
    assert back.mode == 1  # TRAJECTORY_CONTINUITY_MODE_POSITION
    m = len(t)
    assert 2 <= m <= 30000 and q.shape == qd.shape == qdd.shape == (m, 7)
    # Every stamp is the float32 nearest k ms (what float32 can carry of 1 ms steps).
    np.testing.assert_array_equal(t, (np.arange(m) * 1e-3).astype(np.float32))
    assert float(t[-1]) <= 30.0
    deg = 180.0 / math.pi
    lo, hi = robot.lower * deg, robot.upper * deg
    assert ((q >= lo) & (q <= hi)).all()
    assert np.abs(qd).max() <= vmax and np.abs(qdd).max() <= amax
    jump = np.abs(np.diff(q.astype(np.float64), axis=0))
    assert (jump <= vmax * 1e-3 + 2 * np.spacing(np.abs(q[1:]))).all()
    assert not qd[-1].any() and not qdd[-1].any()
