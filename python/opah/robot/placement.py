"""Where a scenario sits in front of the robot: scenario coordinates → robot base frame."""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable, Mapping
from functools import cache
from importlib import resources

import numpy as np

from .._validate import as_array, finite, point
from .._validate import points as _points
from ..errors import ArrayShapeError, OpahError, UnreachableError
from .model import gen3

#: Length of one scenario unit in metres, by name.
UNITS = {"m": 1.0, "dm": 0.1, "cm": 0.01, "mm": 0.001}


class Placement:
    """p_base = R @ (scale * p) + offset, with scale = metres per scenario unit.

    Args:
        units: "m", "dm", "cm" (default: the paper's coordinates are unitless; we read them as
            cm) or "mm", or a positive number of metres per unit.
        offset: (3,) in metres, in the base frame.
        rotation: (3, 3) rotation matrix, or None for the identity.
    """

    def __init__(self, units="cm", offset=(0.0, 0.0, 0.0), rotation=None):
        if isinstance(units, str):
            if units not in UNITS:
                raise OpahError(
                    f"units: expected one of {sorted(UNITS)} or a number, got {units!r}"
                )
            scale = UNITS[units]
        else:
            try:
                scale = float(units)
            except (TypeError, ValueError):
                raise OpahError(f"units: expected a unit name or a number, got {units!r}") from None
            if not (np.isfinite(scale) and scale > 0):
                raise OpahError(f"units: metres per unit must be finite and > 0, got {scale}")
        self.units = units
        self.scale = scale
        self.offset = point(offset, "offset")
        if rotation is None:
            rot = np.eye(3)
        else:
            rot = finite(as_array(rotation, "rotation"), "rotation")
            if rot.shape != (3, 3):
                raise ArrayShapeError(f"rotation: expected shape (3, 3), got {rot.shape}")
            if np.abs(rot.T @ rot - np.eye(3)).max() > 1e-9 or abs(np.linalg.det(rot) - 1) > 1e-9:
                raise OpahError("rotation: not a rotation matrix (orthonormal, determinant +1)")
        self.rotation = np.ascontiguousarray(rot)

    def apply(self, points) -> np.ndarray:
        """Scenario points (n, 3) or (3,) → base-frame points in metres, same shape."""
        arr = as_array(points, "points")
        single = arr.ndim == 1
        pts = _points(arr, "points")
        out = (self.scale * pts) @ self.rotation.T + self.offset
        return np.ascontiguousarray(out[0] if single else out)

    __call__ = apply

    def inverse(self, points) -> np.ndarray:
        """Base-frame points (m) → scenario coordinates."""
        arr = as_array(points, "points")
        single = arr.ndim == 1
        pts = _points(arr, "points")
        out = ((pts - self.offset) @ self.rotation) / self.scale
        return np.ascontiguousarray(out[0] if single else out)

    def apply_rotation(self, rotations) -> np.ndarray:
        """Scenario-frame rotations (..., 3, 3) → base frame (R @ each)."""
        return np.ascontiguousarray(self.rotation @ np.asarray(rotations, dtype=float))

    def to_dict(self) -> dict:
        return {
            "units": self.units,
            "offset": self.offset.tolist(),
            "rotation": self.rotation.tolist(),
        }

    @classmethod
    def coerce(cls, value) -> Placement:
        """``value`` as a Placement: one already, or a table of ``units``, ``offset`` and
        ``rotation`` (as :meth:`to_dict` writes; each optional)."""
        if isinstance(value, Placement):
            return value
        if not isinstance(value, Mapping):
            raise OpahError(f"expected a table {{units, offset, rotation}}, got {value!r}")
        unknown = sorted(set(value) - {"units", "offset", "rotation"})
        if unknown:
            raise OpahError(f"unknown key {unknown[0]!r}; expected units, offset, rotation")
        return cls.from_dict(value)

    @classmethod
    def from_dict(cls, d: Mapping) -> Placement:
        return cls(
            units=d.get("units", "cm"),
            offset=d.get("offset", (0, 0, 0)),
            rotation=d.get("rotation"),
        )

    def __repr__(self) -> str:
        off = ", ".join(f"{v:.4g}" for v in self.offset)
        rot = "" if np.allclose(self.rotation, np.eye(3)) else ", rotation=..."
        return f"Placement(units={self.units!r}, offset=({off}){rot})"

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, Placement)
            and self.scale == other.scale
            and np.array_equal(self.offset, other.offset)
            and np.array_equal(self.rotation, other.rotation)
        )

    __hash__ = None  # type: ignore[assignment]  # equality by value, so unhashable


def _hull_samples(pts: np.ndarray, n: int, seed: int) -> np.ndarray:
    """The points, their pairwise midpoints and n random convex combinations (all in the hull)."""
    rng = np.random.default_rng(seed)
    i, j = np.triu_indices(len(pts), 1)
    mids = 0.5 * (pts[i] + pts[j])
    w = rng.dirichlet(np.full(len(pts), 0.3), size=n)  # α < 1 pushes samples toward the faces
    return np.vstack([pts, mids, w @ pts])


def find_placement(
    points,
    robot=None,
    *,
    units="cm",
    rotation=None,
    centers=None,
    prefer=(0.45, 0.0, 0.3),
    n_samples: int = 300,
    margin: float = 0.05,
    seed: int = 0,
) -> Placement:
    """A placement under which the convex hull of ``points`` (scenario coordinates) is reachable.

    Tries base-frame positions for the centroid of ``points`` (``centers``, (k, 3) in m;
    default a 5 cm grid in front of the arm), nearest ``prefer`` first, and returns the first
    where every hull sample — the points, their pairwise midpoints and ``n_samples`` random
    convex combinations — lies at least ``margin`` m inside the reach ball and is reached by IK
    from ``robot.home`` within the joint limits. Deterministic for a given ``seed``.

    Raises:
        OpahError: when no candidate works (try other units).
    """
    robot = gen3() if robot is None else robot
    pts = _points(points, "points")
    base = Placement(units=units, rotation=rotation)
    local = base.apply(pts)
    centroid = local.mean(axis=0)
    samples = _hull_samples(local, n_samples, seed) - centroid
    if centers is None:
        g = np.arange(-0.4, 0.81, 0.05)
        cx, cy, cz = np.meshgrid(
            g[g >= 0.2], g[np.abs(g) <= 0.3], g[(g >= 0.0) & (g <= 0.6)], indexing="ij"
        )
        centers = np.c_[cx.ravel(), cy.ravel(), cz.ravel()]
    centers = _points(centers, "centers")
    order = np.argsort(np.linalg.norm(centers - np.asarray(prefer, float), axis=1), kind="stable")
    center, radius = robot.reach
    for k in order:
        cand = samples + centers[k]
        if (np.linalg.norm(cand - center, axis=1) > radius - margin).any():
            continue
        try:
            for p in cand:
                robot.ik(p[None, :])
        except UnreachableError:
            continue
        offset = centers[k] - centroid
        return Placement(units=units, offset=np.round(offset, 6), rotation=rotation)
    raise OpahError("points: no candidate placement makes the hull reachable; try other units")


@cache
def _shipped() -> dict:
    # Package data, not code: the paper's file is read, opah.paper is not imported.
    path = resources.files("opah").joinpath("paper").joinpath("data")
    return json.loads(path.joinpath("paper_placements.json").read_text(encoding="utf-8"))


def shipped_placement(name) -> Placement | None:
    """The placement shipped for a scenario named ``name``, or None.

    The paper's examples ("paper example 1|2|3", the names :func:`opah.examples.paper`
    gives) have one, kept as data in ``opah/paper/data/paper_placements.json`` (its
    ``names`` table maps a scenario name to an example's placement). A pure function of the
    name: it reads that file and depends on nothing imported before it.
    """
    if not isinstance(name, str):
        return None
    data = _shipped()
    key = data["names"].get(name.strip())
    return None if key is None else Placement.from_dict(data["examples"][key])


# Deprecated: names registered by register_placement (nothing inside opah registers any).
_NAMED: dict[str, Callable[[], Placement]] = {}


def register_placement(name: str, placement: Placement | Callable[[], Placement]) -> None:
    """Deprecated: give the scenario its placement (``Scenario(..., placement=...)``, or
    ``placement = {units, offset, rotation}`` in its file) instead.

    Makes :func:`placement_for` return ``placement`` for a scenario named ``name`` that has
    no placement of its own. ``placement`` is a :class:`Placement` or a function of no
    arguments returning one.
    """
    warnings.warn(
        "opah.robot.register_placement is deprecated: give the scenario its placement "
        "(Scenario(..., placement=Placement(...)), or a placement table in its file)",
        DeprecationWarning,
        stacklevel=2,
    )
    if not isinstance(name, str) or not name.strip():
        raise OpahError(f"name: expected a scenario name, got {name!r}")
    if not (isinstance(placement, Placement) or callable(placement)):
        raise OpahError(f"placement: expected a Placement, got {type(placement).__name__}")
    fixed = placement
    _NAMED[name.strip()] = (lambda: fixed) if isinstance(fixed, Placement) else fixed


def placement_for(scenario) -> Placement:
    """The placement of a scenario: its own (``scenario.placement``: the one it was given,
    or the one shipped for its name, :func:`shipped_placement`, as for the paper's
    examples), else ``Placement`` with the scenario's ``units`` (default "cm") and no
    offset. It depends on the scenario alone, not on what has been imported."""
    own = getattr(scenario, "placement", None)
    if isinstance(own, Placement):
        return own
    name = str(getattr(scenario, "name", None) or "").strip()
    if name in _NAMED:
        return _NAMED[name]()
    shipped = shipped_placement(name)  # an object that is not a Scenario, named like one
    if shipped is not None:
        return shipped
    units = getattr(scenario, "units", None) or "cm"
    return Placement(units=units)
