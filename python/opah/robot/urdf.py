"""A small URDF reader for serial arms: the kinematic chain from the root link to a tip link.

Why our own parser: kinematics needs only ``<joint>`` elements (type, origin, parent, child,
axis, limit), which xml.etree reads in a page of code. The maintained parsers on PyPI
(yourdfpy, urdfpy) pull in lxml plus mesh loading, and urdfpy is unmaintained and pins old
networkx/numpy; neither is worth a dependency for six fields per joint.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..errors import OpahError
from .collision import primitive_capsule

SUPPORTED = ("revolute", "continuous", "prismatic", "fixed")


class URDFError(OpahError):
    """A URDF file that cannot be read as a serial chain; the message names the element."""


@dataclass(frozen=True)
class URDFJoint:
    """One joint of the chain. Lengths in m, angles in rad, velocity in rad/s or m/s."""

    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float
    velocity: float


def _floats(text: str | None, n: int, where: str, default: tuple[float, ...]) -> tuple[float, ...]:
    if text is None:
        return default
    try:
        vals = tuple(float(v) for v in text.split())
    except ValueError:
        raise URDFError(f"{where}: cannot read {text!r} as {n} numbers") from None
    if len(vals) != n or not all(math.isfinite(v) for v in vals):
        raise URDFError(f"{where}: expected {n} finite numbers, got {text!r}")
    return vals


def _vec3(
    text: str | None, where: str, default: tuple[float, float, float]
) -> tuple[float, float, float]:
    x, y, z = _floats(text, 3, where, default)
    return x, y, z


def _limit(el: ET.Element, jtype: str, where: str) -> tuple[float, float, float]:
    lim = el.find("limit")
    if lim is None:
        if jtype in ("revolute", "prismatic"):
            raise URDFError(f"{where}: a {jtype} joint needs a <limit> element")
        return -math.inf, math.inf, math.inf

    def get(key: str, default: float) -> float:
        raw = lim.get(key)
        if raw is None:
            return default
        try:
            return float(raw)
        except ValueError:
            raise URDFError(f"{where}/limit: {key}={raw!r} is not a number") from None

    if jtype == "continuous":
        lower, upper = -math.inf, math.inf
    else:
        lower, upper = get("lower", 0.0), get("upper", 0.0)
        if lower > upper:
            raise URDFError(f"{where}/limit: lower = {lower} exceeds upper = {upper}")
    velocity = get("velocity", math.inf)
    if velocity <= 0:
        velocity = math.inf  # URDF uses 0 for "not given" in some exporters
    return lower, upper, velocity


def _read(source) -> tuple[str, ET.Element]:
    """(name of the file for messages, the <robot> element)."""
    text = os.fspath(source)
    where_file = "urdf"
    try:
        if text.lstrip().startswith("<"):
            root = ET.fromstring(text)
        else:
            where_file = text
            root = ET.parse(text).getroot()
    except (ET.ParseError, OSError) as exc:
        raise URDFError(f"{where_file}: cannot read the URDF ({exc})") from None
    if root.tag != "robot":
        raise URDFError(f"{where_file}: the root element is <{root.tag}>, expected <robot>")
    return where_file, root


def parse_urdf(source: str | os.PathLike, *, tip: str | None = None) -> tuple[str, list[URDFJoint]]:
    """Reads a URDF and returns (robot name, joints from the root link to ``tip``).

    Args:
        source: a file path, or the XML text itself (a string starting with ``<``).
        tip: the last link of the chain; default the only leaf link (an error when the tree
            branches, naming the leaves to choose from).

    Joint types: revolute, continuous, prismatic, fixed. Others (floating, planar) and mimic
    joints on the chain are errors. Missing <origin> is the identity, missing <axis> is (1, 0, 0),
    as the URDF specification says.
    """
    where_file, root = _read(source)

    # child link -> (its joint, the parent link)
    by_child: dict[str, tuple[ET.Element, str]] = {}
    parents: set[str] = set()
    for el in root.findall("joint"):
        name = el.get("name", "?")
        p, c = el.find("parent"), el.find("child")
        parent = None if p is None else p.get("link")
        child = None if c is None else c.get("link")
        if parent is None or child is None:
            raise URDFError(
                f"{where_file}: joint {name!r} needs <parent link=...> and <child link=...>"
            )
        by_child[child] = (el, parent)
        parents.add(parent)
    if not by_child:
        raise URDFError(f"{where_file}: no <joint> elements")
    if tip is None:
        leaves = sorted(set(by_child) - parents)
        if len(leaves) != 1:
            raise URDFError(f"{where_file}: the tree has leaves {leaves}; pass tip= to choose one")
        tip = leaves[0]
    if tip not in by_child:
        raise URDFError(f"{where_file}: tip link {tip!r} is not the child of any joint")

    chain: list[tuple[ET.Element, str, str]] = []  # (joint, parent link, child link)
    link, seen = tip, set()
    while link in by_child:
        if link in seen:
            raise URDFError(f"{where_file}: the joints form a cycle through link {link!r}")
        seen.add(link)
        el, parent = by_child[link]
        chain.append((el, parent, link))
        link = parent
    chain.reverse()

    joints = []
    for el, parent, child in chain:
        name = el.get("name", "?")
        where = f"{where_file}: joint {name!r}"
        jtype = el.get("type")
        if jtype not in SUPPORTED:
            raise URDFError(
                f"{where}: type {jtype!r} is not supported (one of {', '.join(SUPPORTED)})"
            )
        if el.find("mimic") is not None:
            raise URDFError(f"{where}: mimic joints are not supported")
        origin = el.find("origin")
        xyz = _vec3(
            None if origin is None else origin.get("xyz"), f"{where}/origin xyz", (0.0, 0.0, 0.0)
        )
        rpy = _vec3(
            None if origin is None else origin.get("rpy"), f"{where}/origin rpy", (0.0, 0.0, 0.0)
        )
        ax_el = el.find("axis")
        axis = _vec3(None if ax_el is None else ax_el.get("xyz"), f"{where}/axis", (1.0, 0.0, 0.0))
        if jtype != "fixed" and math.hypot(*axis) < 1e-12:
            raise URDFError(f"{where}/axis: the axis is the zero vector")
        lower, upper, velocity = (
            _limit(el, jtype, where) if jtype != "fixed" else (0.0, 0.0, math.inf)
        )
        joints.append(
            URDFJoint(
                name=name,
                type=jtype,
                parent=parent,
                child=child,
                xyz=xyz,
                rpy=rpy,
                axis=axis,
                lower=lower,
                upper=upper,
                velocity=velocity,
            )
        )
    if not any(j.type != "fixed" for j in joints):
        raise URDFError(f"{where_file}: the chain to {tip!r} has no moving joint")
    return root.get("name", ""), joints


def rpy_matrix(rpy) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), the URDF convention."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _positive(el: ET.Element, key: str, where: str, n: int = 1) -> tuple[float, ...]:
    vals = _floats(el.get(key), n, f"{where} {key}", ())
    if len(vals) != n or any(v <= 0 for v in vals):
        raise URDFError(f"{where}: {key} must be {n} positive number(s), got {el.get(key)!r}")
    return vals


def parse_collision(source, joints: list[URDFJoint]) -> tuple[list, list[str]]:
    """The primitive ``<collision>`` geometry of the links on the chain ``joints``.

    Returns (capsules, skipped): :class:`~opah.robot.collision.CollisionCapsule` objects in the
    frames of the chain (0 = base, i = after the i-th moving joint; links fixed to another are
    moved into its frame), and the names of links whose collision geometry is a mesh (not
    read). Spheres and capsules are exact, cylinders and boxes become enclosing capsules (see
    :mod:`opah.robot.collision`).
    """
    where_file, root = _read(source)
    links = {el.get("name"): el for el in root.findall("link")}
    # Each chain link: (frame index, rotation and offset of the link frame in that frame).
    placed = {joints[0].parent: (0, np.eye(3), np.zeros(3))}
    frame = 0
    for j in joints:
        if j.type == "fixed":
            f, rot, xyz = placed[j.parent]
            o_rot = rpy_matrix(j.rpy)
            placed[j.child] = (f, rot @ o_rot, rot @ np.asarray(j.xyz) + xyz)
        else:
            frame += 1
            placed[j.child] = (frame, np.eye(3), np.zeros(3))
    capsules, skipped = [], []
    for name, (f, rot, xyz) in placed.items():
        el = links.get(name)
        if el is None:
            continue
        for i, col in enumerate(el.findall("collision")):
            where = f"{where_file}: link {name!r} collision {i}"
            geom = col.find("geometry")
            shape = None if geom is None else next(iter(geom), None)
            if shape is None:
                raise URDFError(f"{where}: <geometry> needs one shape element")
            origin = col.find("origin")
            c_xyz = _floats(
                None if origin is None else origin.get("xyz"), 3, f"{where}/origin xyz", (0.0,) * 3
            )
            c_rpy = _floats(
                None if origin is None else origin.get("rpy"), 3, f"{where}/origin rpy", (0.0,) * 3
            )
            kind = shape.tag
            if kind == "mesh":
                skipped.append(name)
                continue
            if kind == "sphere":
                dims: dict[str, float | tuple[float, ...]] = {
                    "radius": _positive(shape, "radius", where)[0]
                }
            elif kind in ("cylinder", "capsule"):
                dims = {
                    "radius": _positive(shape, "radius", where)[0],
                    "length": _positive(shape, "length", where)[0],
                }
            elif kind == "box":
                dims = {"size": _positive(shape, "size", where, 3)}
            else:
                raise URDFError(f"{where}: geometry <{kind}> is not supported")
            cap = primitive_capsule(name, f, kind, dims)
            c_rot = rpy_matrix(c_rpy)
            capsules.append(cap.transformed(rot @ c_rot, rot @ np.asarray(c_xyz) + xyz, f))
    return capsules, sorted(set(skipped))
