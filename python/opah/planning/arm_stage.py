"""The planner's whole-arm stage: the first pair candidate whose arm motion stays clear.

:func:`arm_clearance_stage` takes the pair candidates in OP_sum order (the order the planner
ranks them in), solves the arm's motion along each one's optimal curve, checks every link
against the scene with :func:`opah.robot.arm_clearance` and stops at the first that keeps the
margin. Earlier candidates are kept with the reason they failed (unreachable, or which link
comes within what distance of which obstacle, and when).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from ..errors import OpahError, UnreachableError
from ..robot.arm import scene_arm_clearance
from ..robot.model import gen3
from ..robot.motion import path_motion
from ..scene.scene import Scene, as_scene

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class ArmCandidate:
    """One pair candidate, as the planner ranks them: its row in the candidates table, the
    polygon, OP_sum and the curve the arm would follow (the pair's optimal member)."""

    row: int
    polygon: int
    op_sum: float
    curve: object


@dataclass
class ArmStageResult:
    """What the stage found.

    Attributes:
        chosen: the row of the first candidate whose arm stays clear, or None.
        attempts: per candidate tried, in order: row, polygon, op_sum, status ("clear",
            "collides", "unreachable"), reason, seconds, and for the checked ones the
            per-link clearance (``links``).
        timings: seconds spent solving motions (``arm_motion``) and checking them
            (``arm_clearance``).
        tool: the :class:`opah.robot.Tool` on the arm's flange (None: the bare flange);
            :meth:`opah.PlanResult.robot` rebuilds the arm from it.
    """

    margin: float
    tool: Any = None  # the opah.robot.Tool the arm carried, or None
    chosen: int | None = None
    attempts: list = field(default_factory=list)
    timings: dict = field(default_factory=lambda: {"arm_motion": 0.0, "arm_clearance": 0.0})

    def reason(self) -> str:
        """Why no candidate was kept (one line per candidate tried)."""
        lines = [f"row {a['row']} (OP_sum {a['op_sum']:.6g}): {a['reason']}" for a in self.attempts]
        return f"no pair candidate keeps the arm {self.margin * 1e3:.1f} mm clear: " + "; ".join(
            lines
        )

    def to_dict(self) -> dict:
        return {
            "margin": self.margin,
            "tool": None if self.tool is None else self.tool.to_dict(),
            "chosen": self.chosen,
            "attempts": self.attempts,
            "timings": dict(self.timings),
        }


def arm_clearance_stage(candidates: Iterable[ArmCandidate], scene, margin: float, **options):
    """Walks ``candidates`` (in OP_sum order) and keeps the first whose arm stays clear.

    ``scene``: the obstacles (an :class:`opah.scene.Scene`, or what
    :func:`opah.scene.as_scene` takes; scenario coordinates); the rest as for
    :func:`scene_arm_stage`.
    """
    return scene_arm_stage(candidates, as_scene(scene), margin, **options)


def scene_arm_stage(
    candidates: Iterable[ArmCandidate],
    scene: Scene,
    margin: float,
    *,
    robot=None,
    placement=None,
    time_law: str = "trapezoidal",
    max_candidates: int | None = None,
    motion_options: dict | None = None,
) -> ArmStageResult:
    """:func:`arm_clearance_stage` for a scenario's validated scene.

    Args:
        candidates: :class:`ArmCandidate` objects, best first.
        scene: the scenario's :class:`opah.scene.Scene` (scenario coordinates).
        margin: the clearance every link must keep (m).
        robot: default :func:`opah.robot.gen3`; placement: scenario → base frame (default
            ``Placement()``).
        time_law, motion_options: passed to :func:`opah.robot.path_motion`.
        max_candidates: stop after this many (default all).

    Returns:
        :class:`ArmStageResult`; ``chosen`` is None when no candidate passes.
    """
    m = float(margin)
    if not m == m or m in (float("inf"), float("-inf")):
        raise OpahError(f"arm_clearance: expected a finite margin in metres, got {margin!r}")
    robot = gen3() if robot is None else robot
    out = ArmStageResult(margin=m, tool=getattr(robot, "tool", None))
    for n, cand in enumerate(candidates):
        if max_candidates is not None and n >= max_candidates:
            break
        entry: dict[str, Any] = {
            "row": cand.row,
            "polygon": cand.polygon,
            "op_sum": float(cand.op_sum),
        }
        t0 = time.perf_counter()
        try:
            traj = path_motion(cand.curve, robot, placement, time_law, **(motion_options or {}))
        except UnreachableError as exc:
            dt = time.perf_counter() - t0
            out.timings["arm_motion"] += dt
            entry.update(status="unreachable", reason=f"unreachable: {exc}", seconds=dt)
            out.attempts.append(entry)
            log.info("arm: row %d (polygon %d): %s", cand.row, cand.polygon + 1, entry["reason"])
            continue
        t1 = time.perf_counter()
        res = scene_arm_clearance(robot, traj, scene, traj.info.get("placement"), margin=m)
        t2 = time.perf_counter()
        out.timings["arm_motion"] += t1 - t0
        out.timings["arm_clearance"] += t2 - t1
        entry.update(
            status="clear" if res.ok else "collides",
            reason=res.reason(),
            seconds=t2 - t0,
            links=[lc.to_dict() for lc in res.links],
        )
        out.attempts.append(entry)
        log.info("arm: row %d (polygon %d): %s", cand.row, cand.polygon + 1, entry["reason"])
        if res.ok:
            out.chosen = cand.row
            break
    return out


def route_arm_stage(
    segments: Iterable,
    scene: Scene,
    margin: float,
    *,
    robot=None,
    placement=None,
    time_law: str = "trapezoidal",
    motion_options: dict | None = None,
    max_candidates: int | None = None,
) -> ArmStageResult:
    """The whole-arm check of a route: there is one path, not candidates to choose from.

    Each segment's motion (:func:`opah.robot.path_motion`, IK seeded with the previous
    segment's last configuration) is checked like a candidate's; the route is ``clear``
    (``chosen`` = 0) only when every segment is proved to keep ``margin``. One attempt (row 0)
    holds the verdict, the first failing segment's reason and every segment's links.
    ``max_candidates`` is accepted for the planner's options and has no effect here.
    """
    m = float(margin)
    if not m == m or m in (float("inf"), float("-inf")):
        raise OpahError(f"arm_clearance: expected a finite margin in metres, got {margin!r}")
    robot = gen3() if robot is None else robot
    out = ArmStageResult(margin=m, tool=getattr(robot, "tool", None))
    options = dict(motion_options or {})
    q0 = options.pop("q0", None)
    entry: dict[str, Any] = {"row": 0, "polygon": None, "op_sum": None, "segments": []}
    status, reason = "clear", None
    t_start = time.perf_counter()
    for k, seg in enumerate(segments):
        t0 = time.perf_counter()
        try:
            traj = path_motion(seg, robot, placement, time_law, q0=q0, **options)
        except UnreachableError as exc:
            out.timings["arm_motion"] += time.perf_counter() - t0
            status, reason = "unreachable", f"segment {k}: unreachable: {exc}"
            break
        t1 = time.perf_counter()
        res = scene_arm_clearance(robot, traj, scene, traj.info.get("placement"), margin=m)
        out.timings["arm_motion"] += t1 - t0
        out.timings["arm_clearance"] += time.perf_counter() - t1
        entry["segments"].append(
            {"reason": res.reason(), "links": [lc.to_dict() for lc in res.links]}
        )
        q0 = traj.q[-1]
        if not res.ok:
            status, reason = "collides", f"segment {k}: {res.reason()}"
            break
    if reason is None:
        n = len(entry["segments"])
        reason = f"every link keeps {m * 1e3:.1f} mm over the route's {n} segment(s)"
    entry.update(status=status, reason=reason, seconds=time.perf_counter() - t_start)
    out.attempts.append(entry)
    log.info("arm: route: %s", reason)
    if status == "clear":
        out.chosen = 0
    return out
