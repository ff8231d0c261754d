"""A tool on the flange: the tool centre point (TCP) the path is for, and its collision capsules.

:class:`Tool` holds the TCP's offset from the arm's flange (the URDF's last link, the Gen3's
``end_effector_link``) and the tool's collision capsules in the flange frame. :meth:`Tool.fit`
mounts it on a chain: a fixed joint from the flange to the TCP is appended (so forward
kinematics, the Jacobians, IK, every time law and everything built on them follow the TCP),
and the capsules are moved into the frame of the last moving joint, where
:func:`opah.robot.arm_clearance` checks them with the links' (each labelled ``tool:<name>``).

Lengths in m, angles in rad.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .._validate import as_array, finite
from ..errors import ArrayShapeError, OpahError
from .collision import CollisionCapsule
from .urdf import URDFJoint, rpy_matrix

__all__ = ["TOOLS", "Tool", "ToolCapsule", "robotiq_2f85_vertices"]

#: Largest tool dimension accepted (m): a tool longer than this is not a tool of an arm.
MAX_TOOL_SIZE = 10.0


@dataclass(frozen=True)
class ToolCapsule:
    """Points within ``radius`` of segment a–b, in the flange frame (m)."""

    name: str
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float


def _robotiq_data() -> dict:
    import json
    from importlib import resources

    path = resources.files("opah").joinpath("data").joinpath("robotiq_2f85.json")
    return json.loads(path.read_text(encoding="utf-8"))


def robotiq_2f85_vertices() -> dict[str, np.ndarray]:
    """The decimated Robotiq 2F-85 points the shipped capsules enclose, per group
    ("base", "left_finger", "right_finger"): (n, 3) in the flange frame (m)."""
    return {k: np.asarray(v, dtype=float) for k, v in _robotiq_data()["vertices"].items()}


#: The tools ``gen3(tool=...)`` knows by name.
TOOLS = ("robotiq_2f85",)


def _vec3(value, name: str) -> tuple[float, float, float]:
    arr = finite(as_array(value, name), name)
    if arr.shape != (3,):
        raise ArrayShapeError(f"{name}: expected 3 numbers (m), got shape {arr.shape}")
    if (np.abs(arr) > MAX_TOOL_SIZE).any():
        raise OpahError(f"{name}: {arr.tolist()} m is beyond {MAX_TOOL_SIZE:g} m from the flange")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


class Tool:
    """A tool on the flange.

    Args:
        offset: (3,) the TCP in the flange frame (m).
        capsules: the tool's collision capsules in the flange frame: :class:`ToolCapsule`
            objects or (a (3,), b (3,), radius) triples (m); radius ≥ 0.
        name: the tool's name (capsules are reported as ``tool:<name>[k]`` unless named).
        rpy: the TCP's orientation in the flange frame (roll, pitch, yaw, rad; default none).

    Example:
        >>> from opah.robot import Tool, gen3
        >>> probe = Tool((0, 0, 0.1), [((0, 0, 0), (0, 0, 0.1), 0.01)], name="probe")
        >>> arm = gen3(tool=probe)
        >>> # At home the flange's z axis points along the base's +x: the TCP is 10 cm further.
        >>> round(float(arm.positions(arm.home)[0] - gen3().positions(arm.home)[0]), 3)
        0.1
    """

    def __init__(self, offset, capsules: Sequence = (), *, name: str = "tool", rpy=(0, 0, 0)):
        self.name = str(name)
        self.offset = _vec3(offset, "tool.offset")
        r = finite(as_array(rpy, "tool.rpy"), "tool.rpy")
        if r.shape != (3,) or (np.abs(r) > 2 * math.pi).any():
            raise OpahError(f"tool.rpy: expected 3 angles in [-2π, 2π] rad, got {rpy!r}")
        self.rpy = (float(r[0]), float(r[1]), float(r[2]))
        caps = []
        for k, c in enumerate(capsules):
            where = f"tool.capsules[{k}]"
            if isinstance(c, ToolCapsule):
                cname, a, b, radius = c.name, c.a, c.b, c.radius
            else:
                try:
                    a, b, radius = c
                except (TypeError, ValueError):
                    raise OpahError(f"{where}: expected (a, b, radius), got {c!r}") from None
                cname = f"{self.name}[{k}]"
            rad = float(finite(as_array(radius, f"{where}.radius"), f"{where}.radius"))
            if not 0.0 <= rad <= MAX_TOOL_SIZE:
                raise OpahError(f"{where}.radius: must be in [0, {MAX_TOOL_SIZE:g}] m, got {rad}")
            caps.append(ToolCapsule(cname, _vec3(a, f"{where}.a"), _vec3(b, f"{where}.b"), rad))
        self.capsules = tuple(caps)

    @classmethod
    def robotiq_2f85(cls) -> Tool:
        """The Robotiq 2F-85 gripper as Kinova mounts it on the Gen3 (``gen3(tool="robotiq_2f85")``).

        Geometry from Robotiq's URDF and collision meshes as Kinova ships them in ros_kortex
        (``kortex_description/grippers/robotiq_2f_85``; BSD-3-Clause, © ROS-Industrial, see
        ``opah/data/robotiq_2f85.LICENSE``), derived by ``tools/robotiq_2f85_geometry.py``:
        the TCP is Kinova's ``tool_frame``, 0.120 m along the flange's z; three capsules (the
        base and each finger assembly) contain every collision-mesh vertex and the pads at
        every finger position from open to closed (finger_joint 0–0.8 rad, 401 positions,
        plus 0.5 mm for the motion between them), as the arm's capsules contain Kinova's
        meshes: a clearance measured on them is a lower bound whatever the gripper's state.
        :func:`robotiq_2f85_vertices` gives a decimated set of the enclosed points.
        """
        data = _robotiq_data()
        caps = [
            ToolCapsule(f"robotiq_2f85:{c['name']}", c["a"], c["b"], c["radius"])
            for c in data["capsules"]
        ]
        return cls(data["tcp"], caps, name="robotiq_2f85")

    def __repr__(self) -> str:
        return f"Tool({self.name!r}, offset={self.offset}, {len(self.capsules)} capsules)"

    def __eq__(self, other) -> bool:
        return isinstance(other, Tool) and self.to_dict() == other.to_dict()

    __hash__ = None  # type: ignore[assignment]  # mutable attributes: no hash

    def to_dict(self) -> dict:
        """The tool as plain JSON values (m, rad); :meth:`from_dict` reads it back.

        >>> t = Tool((0, 0, 0.1), [((0, 0, 0), (0, 0, 0.1), 0.01)], name="probe")
        >>> Tool.from_dict(t.to_dict()) == t
        True
        """
        return {
            "name": self.name,
            "offset": list(self.offset),
            "rpy": list(self.rpy),
            "capsules": [
                {"name": c.name, "a": list(c.a), "b": list(c.b), "radius": c.radius}
                for c in self.capsules
            ],
        }

    @classmethod
    def from_dict(cls, d, where: str = "tool") -> Tool:
        """A tool from :meth:`to_dict`'s output (e.g. read from a result file). Every value is
        checked as the constructor checks it; a missing or malformed field raises an
        OpahError naming ``where`` and the field."""
        if not isinstance(d, dict):
            raise OpahError(f"{where}: expected a mapping, got {type(d).__name__}")
        try:
            caps = [
                ToolCapsule(str(c["name"]), c["a"], c["b"], c["radius"])
                for c in d.get("capsules", [])
            ]
            return cls(d["offset"], caps, name=str(d["name"]), rpy=d.get("rpy", (0, 0, 0)))
        except (KeyError, TypeError) as exc:
            raise OpahError(f"{where}: malformed tool ({type(exc).__name__}: {exc})") from None
        except OpahError as exc:
            raise OpahError(f"{where}: {exc}") from None

    def fit(
        self, joints: list[URDFJoint], collision: Sequence[CollisionCapsule]
    ) -> tuple[list[URDFJoint], tuple[CollisionCapsule, ...]]:
        """The chain with the TCP joint appended and the collision with the tool's capsules
        (in the frame of the last moving joint)."""
        moving = [j for j in joints if j.type != "fixed"]
        last = max(i for i, j in enumerate(joints) if j.type != "fixed")
        # Flange frame in the last moving joint's frame: the fixed joints after it.
        rot, pos = np.eye(3), np.zeros(3)
        for j in joints[last + 1 :]:
            pos = pos + rot @ np.asarray(j.xyz, float)
            rot = rot @ rpy_matrix(j.rpy)
        tip = joints[-1].child
        tcp = URDFJoint(
            name=f"{self.name}_tcp",
            type="fixed",
            parent=tip,
            child=f"{self.name}_tcp_link",
            xyz=self.offset,
            rpy=self.rpy,
            axis=(0.0, 0.0, 1.0),
            lower=0.0,
            upper=0.0,
            velocity=0.0,
        )
        frame = len(moving)
        caps = tuple(collision) + tuple(
            CollisionCapsule(
                f"tool:{c.name}",
                frame,
                tuple((rot @ np.asarray(c.a) + pos).tolist()),
                tuple((rot @ np.asarray(c.b) + pos).tolist()),
                c.radius,
                "tool",
            )
            for c in self.capsules
        )
        return [*joints, tcp], caps


def tool_record(robot) -> dict | None:
    """What a trajectory records of the tool ``robot`` carried (``info["tool"]``): its
    :meth:`Tool.to_dict`, or None for the bare flange (or a robot without a ``tool``)."""
    tool = getattr(robot, "tool", None)
    return tool.to_dict() if isinstance(tool, Tool) else None
