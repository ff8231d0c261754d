"""A path of k ≥ 1 shape-parameter cubics joined end to end at via points: :class:`Path`.

Segment i is an :class:`opah.Curve` r_i(t), t ∈ [0, 1]; r_i(1) = r_{i+1}(0) exactly (the
join is the same via point) and the tangent directions agree there (G1). Where the
curvature vectors κN of the two sides agree as well, the join is G2: :attr:`Path.joins`
measures both at every join and :attr:`Path.continuity` says which holds.

The path parameter u ∈ [0, 1] runs over the whole path: segment i covers
[u_i, u_{i+1}] with breakpoints u_i proportional to the arc length before the segment
(:attr:`Path.breaks`), and t = (u − u_i) / (u_{i+1} − u_i) inside it. A one-segment path
has breaks (0, 1), so u is exactly the segment's own t. Curvature and torsion are geometric
(they do not depend on the parameterisation); at a join u_i, :meth:`Path.evaluate` and the
others use the segment that starts there (the last segment at u = 1).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from .._validate import as_array
from ..errors import DegenerateError, OpahError
from .bezier import Curve

__all__ = ["G1_TOLERANCE", "G2_TOLERANCE", "Join", "Path"]

#: A join is G1 when the angle between the two unit tangents is at most this (rad).
G1_TOLERANCE = 1e-9
#: A join is G2 when |κN_end − κN_start| × D ≤ this, D the path's size (dimensionless).
G2_TOLERANCE = 1e-9


def curvature_vector(curve: Curve, t: float) -> np.ndarray:
    """κN at t: ((r' × r'') × r') / |r'|⁴, shape (d,), 1/length units.

    Its length is the curvature κ and it points towards the centre of curvature; it is
    the quantity that must agree on both sides of a G2 join.
    """
    d1 = curve.derivative(t, 1)
    d2 = curve.derivative(t, 2)
    s2 = float(d1 @ d1)
    return (d2 - d1 * (float(d1 @ d2) / s2)) / s2


@dataclass(frozen=True)
class Join:
    """Where segment ``index`` ends and segment ``index + 1`` starts.

    Attributes:
        index: the segment before the join (0-based).
        point: (d,) the via point, scenario units.
        angle: the angle between the two unit tangents (rad); ≤ :data:`G1_TOLERANCE`.
        curvature_gap: |κN_end − κN_start| (1/length units).
        continuity: "G2" when curvature_gap × D ≤ :data:`G2_TOLERANCE`, else "G1".
    """

    index: int
    point: np.ndarray
    angle: float
    curvature_gap: float
    continuity: str


def _tangent_angle(a: np.ndarray, b: np.ndarray) -> float:
    ua, ub = a / np.linalg.norm(a), b / np.linalg.norm(b)
    # atan2 of |a × b| and a · b is accurate near 0, where acos is not.
    cross = np.linalg.norm(np.cross(ua, ub)) if len(ua) == 3 else abs(ua[0] * ub[1] - ua[1] * ub[0])
    return float(np.arctan2(cross, float(ua @ ub)))


#: The most points :meth:`Path.arc_length_points` (and a joint motion) samples: each is an
#: IK solve and a trajectory sample downstream.
MAX_POINTS = 1_000_000


class Path:
    """k ≥ 1 shape-parameter cubics joined end to end, G1 at every join.

    Args:
        segments: :class:`opah.Curve` objects (at least one, all of one dimension); segment
            i's last control point must equal segment i+1's first exactly, and the end tangent
            of segment i must have the direction of the start tangent of segment i+1 (angle ≤
            :data:`G1_TOLERANCE`).

    Raises:
        OpahError naming ``segments[i]`` when a join is not continuous or not G1.

    Example:
        >>> a = Curve([[0, 0, 0], [1, 0, 0], [2, 1, 0], [2, 2, 0]])
        >>> b = Curve([[2, 2, 0], [2, 3, 0], [3, 4, 0], [4, 4, 0]])
        >>> p = Path([a, b])
        >>> len(p), p.continuity
        (2, ('G1',))
        >>> p.evaluate(0.0).tolist(), p.evaluate(1.0).tolist()
        ([0.0, 0.0, 0.0], [4.0, 4.0, 0.0])
        >>> bool(abs(p.length() - (a.length() + b.length())) < 1e-12)
        True
    """

    __slots__ = ("_breaks", "_joins", "_lengths", "_segments")

    def __init__(self, segments: Iterable[Curve]):
        segs = tuple(segments) if not isinstance(segments, Curve) else (segments,)
        if not segs:
            raise OpahError("segments: a path needs at least one segment")
        for i, s in enumerate(segs):
            if not isinstance(s, Curve):
                raise OpahError(f"segments[{i}]: expected an opah.Curve, got {type(s).__name__}")
            if s.dim != segs[0].dim:
                raise OpahError(
                    f"segments[{i}]: dimension {s.dim}, the first segment's is {segs[0].dim}"
                )
        self._segments = segs
        self._lengths = np.array([s.length() for s in segs])
        total = float(self._lengths.sum())
        if not total > 0.0:
            raise DegenerateError("segments: the path has zero length")
        cum = np.concatenate([[0.0], np.cumsum(self._lengths)]) / total
        cum[-1] = 1.0
        self._breaks = cum
        self._joins = tuple(self._join(i) for i in range(len(segs) - 1))

    def _join(self, i: int) -> Join:
        a, b = self._segments[i], self._segments[i + 1]
        p, q = a.control_points[-1], b.control_points[0]
        if not np.array_equal(p, q):
            raise OpahError(
                f"segments[{i + 1}]: starts at {q.tolist()}, segment {i} ends at {p.tolist()} "
                "(a path's segments must share their via points exactly)"
            )
        angle = _tangent_angle(a.derivative(1.0), b.derivative(0.0))
        if not angle <= G1_TOLERANCE:
            raise OpahError(
                f"segments[{i + 1}]: the tangents at the join with segment {i} differ by "
                f"{angle:.3g} rad (G1 needs ≤ {G1_TOLERANCE:g})"
            )
        gap = float(np.linalg.norm(curvature_vector(a, 1.0) - curvature_vector(b, 0.0)))
        cont = "G2" if gap * self.size <= G2_TOLERANCE else "G1"
        return Join(i, p.copy(), angle, gap, cont)

    # -- structure -----------------------------------------------------------------------
    @property
    def segments(self) -> tuple[Curve, ...]:
        """The k segments, in order."""
        return self._segments

    def __len__(self) -> int:
        return len(self._segments)

    def __iter__(self) -> Iterator[Curve]:
        return iter(self._segments)

    @property
    def breaks(self) -> np.ndarray:
        """(k + 1,) the path parameter u where each segment starts (and 1.0 at the end)."""
        return self._breaks.copy()

    @property
    def joins(self) -> tuple[Join, ...]:
        """The k − 1 joins, each with its tangent angle, curvature gap and continuity."""
        return self._joins

    @property
    def continuity(self) -> tuple[str, ...]:
        """ "G1" or "G2" per join (k − 1 entries)."""
        return tuple(j.continuity for j in self._joins)

    @property
    def via_points(self) -> np.ndarray:
        """(k + 1, d) start, the k − 1 join points, goal."""
        pts = [s.control_points[0] for s in self._segments] + [
            self._segments[-1].control_points[-1]
        ]
        return np.array(pts)

    @property
    def size(self) -> float:
        """The largest distance between two control points of the path (length units)."""
        cp = np.concatenate([s.control_points for s in self._segments])
        lo, hi = cp.min(axis=0), cp.max(axis=0)
        return float(np.linalg.norm(hi - lo)) or 1.0

    # -- evaluation ----------------------------------------------------------------------
    def locate(self, u) -> tuple[np.ndarray, np.ndarray]:
        """(segment index (n,) int, local t (n,)) of path parameters u (n,) in [0, 1]."""
        us = as_array(u, "u").reshape(-1)
        if us.size and (us.min() < 0.0 or us.max() > 1.0):
            raise OpahError(
                f"u: the path parameter lies in [0, 1], got {us.min():.6g}..{us.max():.6g}"
            )
        k = len(self._segments)
        idx = np.clip(np.searchsorted(self._breaks, us, side="right") - 1, 0, k - 1)
        lo, hi = self._breaks[idx], self._breaks[idx + 1]
        t = np.clip((us - lo) / (hi - lo), 0.0, 1.0)
        return idx, t

    def _per_segment(self, u, fn, width: int | None):
        arr = as_array(u, "u")
        scalar = arr.ndim == 0
        idx, t = self.locate(arr)
        out = np.empty((t.size, width) if width else t.size)
        for i in np.unique(idx):
            m = idx == i
            out[m] = fn(self._segments[i], t[m])
        return out[0] if scalar else out

    def evaluate(self, u) -> np.ndarray:
        """Points at path parameters u: (n, d) for u of shape (n,), (d,) for a scalar u."""
        return self._per_segment(u, Curve.evaluate, self._segments[0].dim)

    __call__ = evaluate

    def curvature(self, u):
        """κ at path parameters u (1/length units): (n,) or a float."""
        out = self._per_segment(u, Curve.curvature, None)
        return float(out) if np.ndim(out) == 0 else out

    def torsion(self, u):
        """τ at path parameters u (1/length units; 0 where undefined): (n,) or a float."""
        out = self._per_segment(u, Curve.torsion, None)
        return float(out) if np.ndim(out) == 0 else out

    def length(self) -> float:
        """The arc length, the sum of the segments' lengths (each to 1e-13 relative)."""
        return float(self._lengths.sum())

    def arc_length_points(self, n_points: int) -> tuple[np.ndarray, np.ndarray]:
        """(u (n,), s (n,)): n points of constant arc-length spacing over the whole path, s =
        i/(n−1) normalised; u the path parameters (:meth:`evaluate` takes them).

        Each point's local t is its segment's :meth:`opah.Curve.parameter_at_length` (to
        1e-13 of the segment's length); u_0 = 0 and u_{n−1} = 1, and a point on a join is
        the next segment's start.

        >>> a = Curve([[0, 0, 0], [1, 0, 0], [2, 1, 0], [2, 2, 0]])
        >>> b = Curve([[2, 2, 0], [2, 3, 0], [3, 4, 0], [4, 4, 0]])
        >>> u, s = Path([a, b]).arc_length_points(5)
        >>> bool(abs(u[2] - 0.5) < 1e-12), s.tolist()  # the two halves have equal length
        (True, [0.0, 0.25, 0.5, 0.75, 1.0])
        """
        if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)):
            raise OpahError(f"n_points: expected an integer, got {n_points!r}")
        if n_points < 2:
            raise OpahError(f"n_points: at least 2, got {n_points}")
        if n_points > MAX_POINTS:
            raise OpahError(f"n_points: at most {MAX_POINTS:_}, got {int(n_points):_}")
        s = np.linspace(0.0, 1.0, int(n_points))
        idx, _ = self.locate(s)  # breaks are the normalised arc length before each segment
        u = np.empty_like(s)
        total = self.length()
        for i in np.unique(idx):
            m = idx == i
            lo, hi = self._breaks[i], self._breaks[i + 1]
            local = np.clip((s[m] - lo) * total, 0.0, self._lengths[i])
            t = np.asarray(self._segments[i].parameter_at_length(local), dtype=float)
            u[m] = lo + t * (hi - lo)
        u[0], u[-1] = 0.0, 1.0
        return u, s

    def segment_lengths(self) -> np.ndarray:
        """(k,) each segment's length."""
        return self._lengths.copy()

    def metrics(self) -> dict[str, float]:
        """Each segment's :meth:`opah.Curve.metrics`, summed over the segments.

        Integrals are over each segment's own parameter t ∈ [0, 1] (as for one curve); a
        maximum (a key starting with ``max_``) is the maximum over the segments instead.
        """
        out: dict[str, float] = {}
        for s in self._segments:
            for k, v in s.metrics().items():
                if k.startswith("max_"):
                    out[k] = max(out.get(k, -np.inf), float(v))
                else:
                    out[k] = out.get(k, 0.0) + float(v)
        return out

    # -- comparison, pickling, JSON ------------------------------------------------------
    def __eq__(self, other) -> bool:
        if not isinstance(other, Path):
            return NotImplemented
        return self._segments == other._segments

    def __hash__(self) -> int:
        return hash(self._segments)

    def __repr__(self) -> str:
        return (
            f"Path({len(self)} segment{'s' if len(self) != 1 else ''}, length {self.length():.6g})"
        )

    def __reduce__(self):
        return (Path, (self._segments,))

    def to_dict(self) -> dict:
        """``{"segments": [{"control_points": ..., "shape": ..., "domain": ...}, ...]}``."""
        return {
            "segments": [
                {
                    "control_points": s.control_points.tolist(),
                    "shape": list(s.shape),
                    "domain": s.domain,
                }
                for s in self._segments
            ]
        }

    @classmethod
    def from_dict(cls, d) -> Path:
        """The inverse of :meth:`to_dict`."""
        segs = d.get("segments") if isinstance(d, dict) else None
        if not isinstance(segs, list):
            raise OpahError("path.segments: expected a list of segments")
        out = []
        for i, s in enumerate(segs):
            if not isinstance(s, dict) or "control_points" not in s or "shape" not in s:
                raise OpahError(f"path.segments[{i}]: expected control_points and shape")
            out.append(Curve(s["control_points"], s["shape"], domain=s.get("domain", "any")))
        return cls(out)
