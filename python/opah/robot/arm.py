"""Whole-arm clearance: the signed distance of every link's collision capsules to a scene over
a motion.

:func:`arm_clearance` is continuous, not sampled: between two samples the joints move along
their interpolation, and conservative advancement bounds how far any point of a link can go —
Σ_j L_j |Δq_j| with L_j a bound on the link's distance from joint j's axis (the joint offsets
up to the link plus the capsule's reach). Each interval's lower bound is
(d0 + d1 − Σ_j L_j |Δq_j|) / 2 from the distances d0, d1 at its ends; an interval whose bound
does not settle the question is split at its midpoint, where the distance is measured (see
``rust/core/src/robot/arm_clearance.rs``). The time law may leave the interpolation between
samples by a_j Δt² s (1 − s) / 2 per joint at s (a_j its acceleration bound), which widens each
piece's bound by the largest of that over the piece; the waypoint laws (trapezoidal,
jerk_limited) move along straight joint segments, so with their waypoints inserted the
interpolation is their exact path. A cap on the evaluations per capsule bounds the work for any
motion (a capped link keeps a certified, looser bound and is flagged).

Distances are signed, in metres: the Rust core's closed-form segment–obstacle distances minus
the capsule radius, negative by the penetration depth when a capsule enters an obstacle (exact
for points, balls, capsules and boxes; see ``rust/core/src/robot/capsule_distance.rs``).
Obstacles stay in scenario coordinates and the arm is mapped into them by the placement (a
similarity: distances scale by its metres per unit). Results keep what was measured
(``distance`` at ``time``) apart from what is proved (``lower_bound``).
"""

from __future__ import annotations

import time
import weakref
from dataclasses import dataclass

import numpy as np

from .. import _core
from .._validate import positive
from ..errors import OpahError
from ..scene.scene import Scene, as_scene
from .placement import Placement

__all__ = [
    "ArmClearance",
    "LinkClearance",
    "arm_clearance",
    "link_segments",
    "scene_arm_clearance",
]

#: Default absolute tolerance of the minimum distances (m): 0.1 mm.
DEFAULT_TOLERANCE = 1e-4


@dataclass(frozen=True)
class LinkClearance:
    """The clearance of one link over the motion (m, s). Distances are signed: negative
    when a capsule enters an obstacle, by that depth.

    Attributes:
        link: the link's name.
        distance: measured — the smallest signed distance at a configuration the motion
            visits (its samples, and the subdivision points when the path between samples
            is exact), at ``time``; the true minimum is ≤ it. With a margin, the first such
            distance found below the margin (or ≤ 0) when there is one.
        time: when ``distance`` occurs.
        lower_bound: certified — no configuration of the motion comes closer. With a margin
            and ``valid`` False, it covers the motion up to the first failure only.
        bound_time: where the search's lowest bound lies.
        obstacle_index, obstacle: the nearest obstacle at ``time`` (None for an empty scene).
        valid: with a margin, whether the link is proved to keep it: ``lower_bound`` ≥
            margin and > 0 (touching is a collision at any margin); else None.
        capped: the evaluation cap stopped the subdivision (the bound is certified but
            loose; with a margin, ``valid`` is then False).
        exact: False when a depth inside a solid mesh or hull was bounded (by half the
            obstacle's smallest box extent) rather than measured.
        evaluations: distance evaluations (samples plus subdivisions).
    """

    link: str
    distance: float
    lower_bound: float
    time: float
    bound_time: float
    obstacle_index: int | None
    obstacle: object | None
    valid: bool | None
    capped: bool
    exact: bool
    evaluations: int

    @property
    def collides(self) -> bool:
        """A measured configuration touches or enters an obstacle (distance ≤ 0)."""
        return self.distance <= 0.0

    def to_dict(self) -> dict:
        return {
            "link": self.link,
            "distance": self.distance,
            "lower_bound": self.lower_bound,
            "time": self.time,
            "bound_time": self.bound_time,
            "obstacle_index": self.obstacle_index,
            "valid": self.valid,
            "capped": self.capped,
            "exact": self.exact,
            "evaluations": self.evaluations,
        }


def _mm(d: float) -> str:
    # Below 0.05 mm, two significant digits: a depth of 0.01 mm is not "0.0 mm".
    v = d * 1e3
    return f"{v:.2g} mm" if 0.0 < abs(v) < 0.05 else f"{v:.1f} mm"


def _link_failure(lc: LinkClearance, margin: float) -> str:
    """Why one link fails a margin, quoting the measured distance."""
    ob = "" if lc.obstacle_index is None else f" obstacles[{lc.obstacle_index}]"
    if lc.distance < 0.0:
        return f"{lc.link} enters{ob} by {_mm(-lc.distance)} at t = {lc.time:.3f} s"
    if lc.distance == 0.0:
        return f"{lc.link} touches{ob} at t = {lc.time:.3f} s"
    if lc.distance < margin:
        return (
            f"{lc.link} is {_mm(lc.distance)} from{ob} at t = {lc.time:.3f} s "
            f"(margin {_mm(margin)})"
        )
    why = "the evaluation cap was reached" if lc.capped else "the samples are too coarse"
    return (
        f"{lc.link} not proved clear: certified bound {_mm(lc.lower_bound)} near "
        f"t = {lc.bound_time:.3f} s < margin {_mm(margin)} ({why}); nearest measured "
        f"{_mm(lc.distance)} from{ob} at t = {lc.time:.3f} s"
    )


@dataclass(frozen=True)
class ArmClearance:
    """Per-link clearance of a motion; see :func:`arm_clearance`."""

    links: tuple[LinkClearance, ...]
    margin: float | None
    tolerance: float
    seconds: float

    @property
    def ok(self) -> bool | None:
        """With a margin: every link proved to keep it. Without: None."""
        if self.margin is None:
            return None
        return all(lc.valid for lc in self.links)

    @property
    def collides(self) -> bool:
        """Some link is measured touching or entering an obstacle."""
        return any(lc.collides for lc in self.links)

    @property
    def nearest(self) -> LinkClearance:
        """The link that comes closest (smallest measured ``distance``)."""
        return min(self.links, key=lambda lc: lc.distance)

    @property
    def violation(self) -> LinkClearance | None:
        """With a margin: the earliest failing link (link, time, obstacle), else None."""
        bad = [lc for lc in self.links if lc.valid is False]
        return min(bad, key=lambda lc: lc.time) if bad else None

    @property
    def evaluations(self) -> int:
        return sum(lc.evaluations for lc in self.links)

    def reason(self) -> str:
        """One line: why the motion fails the margin, or its smallest clearance. Quotes
        measured distances; certified bounds are named as such."""
        if self.margin is not None:
            bad = [lc for lc in self.links if lc.valid is False]
            if bad:
                bad.sort(key=lambda lc: (lc.distance > 0.0, lc.time))
                more = f" (and {len(bad) - 1} more link(s))" if len(bad) > 1 else ""
                return _link_failure(bad[0], self.margin) + more
        hit = sorted((lc for lc in self.links if lc.collides), key=lambda lc: lc.distance)
        if hit:
            return f"{len(hit)} link(s) touch or enter an obstacle: " + "; ".join(
                _link_failure(lc, 0.0) for lc in hit
            )
        n = self.nearest
        low = min(self.links, key=lambda lc: lc.lower_bound)
        return (
            f"nearest link {n.link}: {_mm(n.distance)} from obstacles[{n.obstacle_index}] at "
            f"t = {n.time:.3f} s (measured); certified ≥ {_mm(low.lower_bound)} for every link"
        )

    def summary(self) -> str:
        """A small table: link, measured min (mm), certified bound (mm), time, obstacle."""
        lines = [f"{'link':24s} {'min (mm)':>9s} {'bound (mm)':>10s} {'t (s)':>7s}  obstacle"]
        for lc in self.links:
            ob = "-" if lc.obstacle_index is None else str(lc.obstacle_index)
            flag = "" if lc.valid is None else ("  ok" if lc.valid else "  FAILS")
            if lc.capped:
                flag += " (capped)"
            lines.append(
                f"{lc.link:24s} {lc.distance * 1e3:9.2f} {lc.lower_bound * 1e3:10.2f} "
                f"{lc.time:7.3f}  {ob}{flag}"
            )
        return "\n".join(lines)

    def to_dict(self) -> dict:
        return {
            "margin": self.margin,
            "tolerance": self.tolerance,
            "ok": self.ok,
            "collides": self.collides,
            "seconds": self.seconds,
            "links": [lc.to_dict() for lc in self.links],
        }


_CORES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _arm_core(robot):
    # Cached beside the robot, not on it: a Robot stays picklable.
    core = _CORES.get(robot)
    if core is None:
        caps = robot.collision
        if not caps:
            skipped = getattr(robot, "collision_skipped", ())
            extra = f" (mesh geometry on {', '.join(skipped)} is not read)" if skipped else ""
            raise OpahError(f"robot: {robot.name!r} has no collision capsules{extra}")
        core = _core.ArmCore(
            robot._core,
            [c.frame for c in caps],
            np.ascontiguousarray([c.a for c in caps], dtype=float),
            np.ascontiguousarray([c.b for c in caps], dtype=float),
            np.ascontiguousarray([c.radius for c in caps], dtype=float),
        )
        _CORES[robot] = core
    return core


def link_segments(robot, q) -> np.ndarray:
    """(n, k, 2, 3): the end points of the robot's k collision capsules (base frame, m) for
    joint positions q (n, dof) — for plots and checks."""
    q2, _ = robot.joint_rows(q)
    out = _arm_core(robot).segments(q2)
    return out.reshape(q2.shape[0], len(robot.collision), 2, 3)


def _configuration_path(trajectory, robot) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(t, q, qdd_bound) such that between consecutive rows the arm's configurations lie on
    the joint-space segment between them, up to qdd_bound Δt² / 8 per joint.

    The waypoint laws (trapezoidal, jerk_limited) move along straight joint segments between
    waypoints: with the waypoints inserted at their times the path between rows is exactly the
    segment (no bound needed), however coarse the sampling. Other laws: the acceleration limit
    the law kept (``info["max_acceleration"]``), else the robot's, else the sampled peak.
    """
    t = np.asarray(trajectory.t, dtype=float)
    q = np.asarray(trajectory.q, dtype=float)
    info = trajectory.info or {}
    wq, wt = info.get("q_waypoints"), trajectory.waypoint_times
    if trajectory.law in ("trapezoidal", "jerk_limited") and wq is not None and wt is not None:
        wq, wt = np.asarray(wq, float), np.asarray(wt, float)
        # Waypoints not already on a sample (1e-12 s: the stamps are sums of durations).
        gap = np.abs(t[None, :] - wt[:, None]).min(axis=1)
        keep = gap > 1e-12 * max(1.0, float(t[-1]))
        tt = np.concatenate([t, wt[keep]])
        qq = np.vstack([q, wq[keep]])
        order = np.argsort(tt, kind="stable")
        return np.ascontiguousarray(tt[order]), np.ascontiguousarray(qq[order]), None
    lim = info.get("max_acceleration")
    if lim is None:
        lim = robot.max_acceleration
    lim = np.asarray(lim, dtype=float)
    if lim.shape != (trajectory.dof,) or not np.isfinite(lim).all():
        lim = np.abs(trajectory.qdd).max(axis=0)
    return np.ascontiguousarray(t), np.ascontiguousarray(q), np.ascontiguousarray(lim)


def _combine(name: str, rs: list[dict], scene, with_margin: bool) -> LinkClearance:
    """One link's result from its capsules' (a link may have several)."""
    bad = [r for r in rs if r["valid"] is False]
    pick = min(bad, key=lambda r: r["time"]) if bad else min(rs, key=lambda r: r["distance"])
    low = min(rs, key=lambda r: r["lower_bound"])
    ob = pick["obstacle"]
    return LinkClearance(
        link=name,
        distance=float(pick["distance"]),
        lower_bound=float(low["lower_bound"]),
        time=float(pick["time"]),
        bound_time=float(low["bound_time"]),
        obstacle_index=ob,
        obstacle=None if ob is None else scene[ob],
        valid=(not bad) if with_margin else None,
        capped=any(r["capped"] for r in rs),
        exact=all(r["exact"] for r in rs),
        evaluations=int(sum(r["evaluations"] for r in rs)),
    )


def arm_clearance(
    robot,
    trajectory,
    scene,
    placement=None,
    *,
    margin: float | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    links=None,
    max_evaluations: int | None = None,
) -> ArmClearance:
    """The clearance of every link of ``robot`` from ``scene`` over ``trajectory``.

    Args:
        robot: a :class:`~opah.robot.Robot` with ``collision`` capsules (:func:`gen3` has
            Kinova-derived ones).
        trajectory: a :class:`~opah.robot.JointTrajectory` (t (m,) s, q (m, dof)).
        scene: an :class:`opah.scene.Scene` (or what :func:`opah.scene.as_scene`
            takes), in scenario coordinates.
        placement: scenario → base frame (default the trajectory's ``info["placement"]``, else
            ``Placement()``).
        margin: with a margin (m, ≥ 0), decide per link whether its distance is proved to
            stay ≥ margin and > 0, stopping at the first configuration or piece that fails
            (faster; the reported distances are then not minima). Margin 0 rejects touching
            and entering.
        tolerance: absolute tolerance (m) of the minimum distances (without a margin).
        links: names of the links to check (default all with capsules).
        max_evaluations: cap on distance evaluations per capsule (default 4 m + 4096 for m
            samples): the work is bounded for any motion; a link that reaches it is flagged
            ``capped`` with a certified, looser bound.

    Joint values beyond 10⁶ rad (or m) in magnitude, times beyond 10⁹ s, NaN or inf raise
    :class:`~opah.OpahError` naming the row and column.

    Returns:
        :class:`ArmClearance`: one :class:`LinkClearance` per link, ``ok``, ``violation``,
        ``nearest``, ``summary()``.
    """
    # By what they offer (a Robot's dof, a trajectory's t and q), so subclasses and stand-ins work.
    if not all(hasattr(robot, a) for a in ("dof", "collision")):
        raise OpahError(f"robot: expected an opah.robot.Robot, got {type(robot).__name__}")
    if not all(hasattr(trajectory, a) for a in ("t", "q", "info")):
        raise OpahError(
            f"trajectory: expected an opah.robot.JointTrajectory, got {type(trajectory).__name__}"
        )
    return scene_arm_clearance(
        robot,
        trajectory,
        as_scene(scene),
        placement,
        margin=margin,
        tolerance=tolerance,
        links=links,
        max_evaluations=max_evaluations,
    )


def scene_arm_clearance(
    robot,
    trajectory,
    scene: Scene,
    placement=None,
    *,
    margin: float | None = None,
    tolerance: float = DEFAULT_TOLERANCE,
    links=None,
    max_evaluations: int | None = None,
) -> ArmClearance:
    """:func:`arm_clearance` for a :class:`opah.scene.Scene` already built (a validated
    scenario's ``obstacles``) and a robot and trajectory of the right kinds; the joint values,
    margin and tolerance are checked as there."""
    if placement is None:
        placement = trajectory.info.get("placement") if trajectory.info else None
        placement = Placement() if placement is None else placement
    core = _arm_core(robot)
    if trajectory.q.ndim != 2 or trajectory.q.shape[1] != robot.dof:
        raise OpahError(
            f"trajectory: q has shape {trajectory.q.shape}, the robot has {robot.dof} joints"
        )
    t, q, qdd_bound = _configuration_path(trajectory, robot)
    if margin is None:
        mode, value = "min", positive(tolerance, "tolerance")
    else:
        mode, value = "margin", float(margin)
        if not np.isfinite(value) or value < 0:
            raise OpahError(f"margin: expected a finite number of metres ≥ 0, got {margin!r}")
    rot = placement.rotation.T
    offset = -rot @ placement.offset
    start = time.perf_counter()
    raw = core.clearance(
        t,
        q,
        qdd_bound,
        scene.core,
        np.ascontiguousarray(rot),
        np.ascontiguousarray(offset),
        float(placement.scale),
        mode,
        value,
        None if max_evaluations is None else int(max_evaluations),
    )
    seconds = time.perf_counter() - start
    names = [c.link for c in robot.collision]
    wanted = None if links is None else list(links)
    if wanted is not None:
        unknown = sorted(set(wanted) - set(names))
        if unknown:
            raise OpahError(f"links: {unknown} have no collision capsules (known: {names})")
    per_link: dict[str, list] = {}
    for name, r in zip(names, raw, strict=True):
        if wanted is None or name in wanted:
            per_link.setdefault(name, []).append(r)
    out = [_combine(name, rs, scene, margin is not None) for name, rs in per_link.items()]
    return ArmClearance(
        links=tuple(out),
        margin=None if margin is None else value,
        tolerance=float(tolerance),
        seconds=seconds,
    )
