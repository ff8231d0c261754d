"""Collision geometry of an arm's links: capsules (a segment and a radius) in the link frames.

A capsule is the set of points within ``radius`` of the segment a–b; its distance to an
obstacle is the segment's distance minus the radius, which the Rust core computes in closed
form for every obstacle type. URDF primitives become the smallest capsule of their axis that
contains them, so a clearance measured on them is never larger than on the primitive itself:

- ``<sphere radius="r">``: a = b = centre, radius r (exact);
- ``<capsule radius="r" length="l">`` (SDF/Drake convention: l between the two sphere centres,
  along the local z axis): exact;
- ``<cylinder radius="r" length="l">`` (along local z): the segment ±l/2 along z, radius r
  (it adds a half ball of radius r beyond each flat end);
- ``<box size="x y z">``: the segment along the longest axis through the box, radius the
  half-diagonal of the other two sides (it adds at most that radius around the box).

``<mesh>`` collision geometry is not read (skipped, and listed in ``Robot.collision_skipped``).

Frames: ``frame`` 0 is the robot's base (root link), frame i (1 ≤ i ≤ dof) moves with the i-th
moving joint (the link after it, and any link fixed to that one). Lengths in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import OpahError


@dataclass(frozen=True)
class CollisionCapsule:
    """One capsule of a link: points within ``radius`` of segment a–b (link frame, m)."""

    link: str
    frame: int
    a: tuple[float, float, float]
    b: tuple[float, float, float]
    radius: float
    source: str = "capsule"

    def __post_init__(self):
        vals = (*self.a, *self.b, self.radius)
        if len(self.a) != 3 or len(self.b) != 3 or not all(math.isfinite(v) for v in vals):
            raise OpahError(f"collision capsule of {self.link!r}: a, b must be 3 finite numbers")
        if not self.radius >= 0:
            raise OpahError(f"collision capsule of {self.link!r}: radius must be ≥ 0")

    def transformed(self, rot: np.ndarray, xyz: np.ndarray, frame: int) -> CollisionCapsule:
        """The capsule moved by x ↦ rot x + xyz into ``frame``."""
        a = rot @ np.asarray(self.a) + xyz
        b = rot @ np.asarray(self.b) + xyz
        return CollisionCapsule(
            self.link, frame, tuple(a.tolist()), tuple(b.tolist()), self.radius, self.source
        )


def primitive_capsule(link: str, frame: int, kind: str, dims: dict) -> CollisionCapsule:
    """The capsule (in the primitive's own frame) enclosing a URDF primitive; see the module doc."""
    if kind == "sphere":
        r = dims["radius"]
        return CollisionCapsule(link, frame, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), r, "sphere")
    if kind in ("cylinder", "capsule"):
        r, h = dims["radius"], 0.5 * dims["length"]
        return CollisionCapsule(link, frame, (0.0, 0.0, -h), (0.0, 0.0, h), r, kind)
    if kind == "box":
        half = [0.5 * s for s in dims["size"]]
        k = int(np.argmax(half))
        others = [half[i] for i in range(3) if i != k]
        a = [0.0, 0.0, 0.0]
        b = [0.0, 0.0, 0.0]
        a[k], b[k] = -half[k], half[k]
        return CollisionCapsule(
            link, frame, (a[0], a[1], a[2]), (b[0], b[1], b[2]), math.hypot(*others), "box"
        )
    raise OpahError(f"collision geometry of {link!r}: {kind!r} is not a primitive")


#: Kinova Gen3 (7 DOF, Bracelet with the vision module, no gripper): one capsule per link.
#:
#: Derived from Kinova's own collision meshes (ros2_kortex, kortex_description/arms/gen3/7dof/
#: meshes/*.STL, the files the official URDF's <collision> elements name): for each link,
#: the segment minimising the capsule's volume subject to containing every mesh vertex
#: (Nelder–Mead on the two end points), rounded to 0.1 mm, and the radius the largest
#: vertex distance from the rounded segment, rounded up to 0.1 mm. So each capsule contains
#: its link's collision mesh (conservative: a clearance measured on them is a lower bound of
#: the mesh clearance). Link tubes are 92 mm across (±46 mm in the meshes), the radii are
#: 40–54 mm because the capsules also hold the joint housings. Volumes are 1.5–5 × the meshes'.
GEN3_COLLISION = (
    CollisionCapsule("base_link", 0, (-0.0047, 0.0003, 0.0144), (-0.0002, 0.0001, 0.1452), 0.0528),
    CollisionCapsule(
        "shoulder_link", 1, (0.0008, -0.0007, -0.0310), (-0.0001, -0.0078, -0.1284), 0.0535
    ),
    CollisionCapsule(
        "half_arm_1_link", 2, (-0.0010, 0.0029, -0.0194), (-0.0001, -0.2131, -0.0070), 0.0482
    ),
    CollisionCapsule(
        "half_arm_2_link", 3, (-0.0005, -0.0003, -0.0294), (-0.0003, -0.0042, -0.2152), 0.0522
    ),
    CollisionCapsule(
        "forearm_link", 4, (-0.0012, 0.0025, -0.0200), (0.0003, -0.1888, -0.0061), 0.0485
    ),
    CollisionCapsule(
        "spherical_wrist_1_link", 5, (0.0001, -0.0005, -0.0292), (0.0001, -0.0128, -0.1059), 0.0431
    ),
    CollisionCapsule(
        "spherical_wrist_2_link",
        6,
        (-0.0004, -0.0013, -0.0189),
        (-0.0001, -0.0993, -0.0002),
        0.0398,
    ),
    CollisionCapsule(
        "bracelet_link", 7, (0.0000, 0.0000, -0.0359), (0.0000, -0.0538, -0.0548), 0.0472
    ),
)
