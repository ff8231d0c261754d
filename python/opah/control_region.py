"""Where the ``"free"`` family draws its inner control points A, B: a box or an ellipsoid.

A scenario may set it (TOML)::

    candidates = "free"
    control_region = { type = "box", low = [0, -2, -2], high = [10, 2, 2] }
    # or { type = "ellipsoid", center = [5, 0, 0], radii = [6, 2, 2] }  (axis-aligned)

Two points of every sample are drawn uniformly in the region, independently (a point of
the region for each of three uniform variates, :meth:`ControlRegion.points`); A is the one
nearer the start along the chord, B the other (:mod:`opah.engine.free_stream`). Without
``control_region`` the region is :func:`default_region`: the box around start, goal and the
obstacles near them, grown so that a curve can bend around an obstacle's edge.

A region must be non-empty (low < high on every axis, every radius > 0), finite, at most
:data:`opah._validate.MAX_COORDINATE` in magnitude, and at most :data:`MAX_SPAN` times the
chord across (a larger one is a units mistake: its draws would almost never be near the
path). Errors name ``control_region`` and the field.

>>> r = ControlRegion.from_value({"type": "box", "low": [0, 0, 0], "high": [2, 4, 6]})
>>> r.points(np.array([[0.5, 0.25, 1.0]])).tolist()
[[1.0, 1.0, 6.0]]
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ._reader import FieldReader
from ._validate import MAX_COORDINATE, magnitude_message

__all__ = ["KINDS", "MAX_SPAN", "ControlRegion", "default_region", "region_of"]

KINDS = ("box", "ellipsoid")
#: The largest region side (box) or diameter (ellipsoid), in chords D = ‖goal − start‖.
MAX_SPAN = 1e6
FIELD = "control_region"


@dataclass(frozen=True)
class ControlRegion:
    """An axis-aligned box (``low``, ``high``) or ellipsoid (``center``, ``radii``), (3,) each."""

    kind: str
    a: tuple[float, float, float]  # box: low; ellipsoid: center
    b: tuple[float, float, float]  # box: high; ellipsoid: radii

    @classmethod
    def box(cls, low, high) -> ControlRegion:
        return cls("box", tuple(map(float, low)), tuple(map(float, high)))  # type: ignore[arg-type]

    @classmethod
    def from_value(
        cls, value, chord: float | None = None, reader: FieldReader | None = None
    ) -> ControlRegion:
        """A region from its table (or a :class:`ControlRegion`), validated; ``chord`` (D)
        bounds its span to :data:`MAX_SPAN` × D when given."""
        rd = reader or FieldReader()
        if isinstance(value, ControlRegion):
            value = value.to_dict()
        if not isinstance(value, Mapping):
            rd.fail(FIELD, f"expected a table with a 'type' ({' or '.join(KINDS)}), got {value!r}")
        kind = value.get("type")
        if kind not in KINDS:
            rd.fail(f"{FIELD}.type", f"expected one of {', '.join(KINDS)}, got {kind!r}")
        names = ("low", "high") if kind == "box" else ("center", "radii")
        unknown = sorted(set(value) - {"type", *names})
        if unknown:
            rd.fail(f"{FIELD}.{unknown[0]}", f"unknown key; a {kind} has {' and '.join(names)}")
        a, b = (_vector(rd.get(value, n, f"{FIELD}.{n}"), rd, f"{FIELD}.{n}") for n in names)
        if kind == "box":
            empty = np.flatnonzero(~(b > a))
            if len(empty):
                k = int(empty[0])
                rd.fail(
                    FIELD,
                    f"the box is empty: high[{k}] = {b[k]:g} is not above low[{k}] = {a[k]:g}",
                )
            span = float(np.max(b - a))
        else:
            flat = np.flatnonzero(~(b > 0))
            if len(flat):
                k = int(flat[0])
                rd.fail(f"{FIELD}.radii[{k}]", f"must be > 0 (an empty region), got {b[k]:g}")
            span = 2 * float(np.max(b))
            far = np.flatnonzero(np.abs(a) + b > MAX_COORDINATE)
            if len(far):
                k = int(far[0])
                rd.fail(
                    f"{FIELD}.radii[{k}]",
                    magnitude_message(float(abs(a[k]) + b[k])).removeprefix("= "),
                )
        if chord is not None and not span <= MAX_SPAN * chord:
            rd.fail(
                FIELD,
                f"spans {span:.6g}, more than {MAX_SPAN:g} chords ({chord:.6g} each): "
                "its control points would almost never be near the path (check the units)",
            )
        return cls(kind, tuple(a.tolist()), tuple(b.tolist()))

    def to_dict(self) -> dict:
        names = ("low", "high") if self.kind == "box" else ("center", "radii")
        return {"type": self.kind, names[0]: list(self.a), names[1]: list(self.b)}

    def points(self, u: np.ndarray) -> np.ndarray:
        """(n, 3) points of the region from (n, 3) uniform variates in [0, 1): the box's
        ``low + u·(high − low)``; the ellipsoid's ``center + radii · ρ·d`` with
        ρ = u₀^(1/3), d the unit vector of z = 1 − 2u₁, φ = 2π u₂ (uniform in volume)."""
        u = np.asarray(u, dtype=np.float64)
        a, b = np.array(self.a), np.array(self.b)
        if self.kind == "box":
            # low + u·(high − low) can round to high; the box is closed, so clip it there.
            return np.minimum(a + u * (b - a), b)
        rho = np.cbrt(u[:, 0])
        z = 1.0 - 2.0 * u[:, 1]
        s = np.sqrt(np.maximum(0.0, 1.0 - z * z))
        phi = 2.0 * math.pi * u[:, 2]
        d = np.stack([s * np.cos(phi), s * np.sin(phi), z], axis=1)
        return a + b * (rho[:, None] * d)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low (3,), high (3,)): the region's bounding box."""
        a, b = np.array(self.a), np.array(self.b)
        return (a, b) if self.kind == "box" else (a - b, a + b)

    def describe(self) -> str:
        if self.kind == "box":
            return f"box low {_show(self.a)} high {_show(self.b)}"
        return f"ellipsoid center {_show(self.a)} radii {_show(self.b)}"


def _show(v) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"


def _vector(value, rd: FieldReader, fld: str) -> np.ndarray:
    v = rd.numbers(value, fld, want="[x, y, z]")
    if v.shape != (3,):
        rd.fail(fld, f"expected [x, y, z], got shape {v.shape}")
    big = np.flatnonzero(np.abs(v) > MAX_COORDINATE)
    if len(big):
        k = int(big[0])
        rd.fail(f"{fld}[{k}]", magnitude_message(float(v[k])).removeprefix("= "))
    return v


def obstacle_bounds(ob) -> tuple[np.ndarray, np.ndarray]:
    """(low (3,), high (3,)): a box holding the obstacle."""
    kind = ob.TYPE
    if kind == "point":
        return ob.at, ob.at
    if kind == "sphere":
        return ob.center - ob.radius, ob.center + ob.radius
    if kind == "box":
        reach = np.abs(ob.rotation) @ ob.half_extents
        return ob.center - reach, ob.center + reach
    if kind == "capsule":
        return np.minimum(ob.a, ob.b) - ob.radius, np.maximum(ob.a, ob.b) + ob.radius
    pts = ob.vertices if kind == "mesh" else ob.points
    return pts.min(axis=0), pts.max(axis=0)


def default_region(start, goal, obstacles, margin: float, tool_radius: float) -> ControlRegion:
    """The box the ``"free"`` family draws from when a scenario gives no ``control_region``.

    With D = ‖goal − start‖ and C = [min(start, goal) − D, max(start, goal) + D] (the chord's
    box grown by one chord): the smallest box holding start, goal and each obstacle's box
    clipped to C, grown by margin + tool radius + D/4 on every side, then clipped to C. So it
    reaches past the edges of the obstacles near the path (a cubic's inner control points lie
    beyond the curve: its bulge is at most 3/4 of theirs), and a far-away or huge obstacle (a
    floor, a wall) does not stretch it beyond a chord around the path.
    """
    s, g = np.asarray(start, float), np.asarray(goal, float)
    d = float(np.linalg.norm(g - s))
    c_lo, c_hi = np.minimum(s, g) - d, np.maximum(s, g) + d
    lo, hi = np.minimum(s, g), np.maximum(s, g)
    for ob in obstacles:
        olo, ohi = obstacle_bounds(ob)
        olo, ohi = np.maximum(olo, c_lo), np.minimum(ohi, c_hi)
        if np.all(olo <= ohi):  # the obstacle reaches into C
            lo, hi = np.minimum(lo, olo), np.maximum(hi, ohi)
    pad = margin + tool_radius + d / 4
    return ControlRegion.box(np.maximum(lo - pad, c_lo), np.minimum(hi + pad, c_hi))


def region_of(sc) -> ControlRegion:
    """Where the scenario ``sc``'s ``"free"`` family draws A and B: its ``control_region``,
    or :func:`default_region` of its start, goal, obstacles, margin and tool radius."""
    if sc.control_region is not None:
        return sc.control_region
    return default_region(sc.start, sc.goal, sc.obstacles, sc.margin, sc.tool_radius)
