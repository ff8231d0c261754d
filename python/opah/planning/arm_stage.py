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
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..curve.path import Path
from ..errors import OpahError, UnreachableError
from ..robot.arm import scene_arm_clearance
from ..robot.model import gen3
from ..robot.motion import path_motion
from ..robot.orientation import ToolOrientation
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


#: How many candidates :meth:`ArmStageResult.reason` spells out.
REASON_ROWS = 3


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
        orientation: the :class:`opah.robot.ToolOrientation` the motions held (None:
            position-only IK); :meth:`opah.PlanResult.joint_trajectory` holds it again.
    """

    margin: float
    tool: Any = None  # the opah.robot.Tool the arm carried, or None
    orientation: Any = None  # the opah.robot.ToolOrientation held along the path, or None
    chosen: int | None = None
    attempts: list = field(default_factory=list)
    timings: dict = field(default_factory=lambda: {"arm_motion": 0.0, "arm_clearance": 0.0})

    def reason(self) -> str:
        """Why no candidate was kept: the first :data:`REASON_ROWS` candidates tried, and how
        many more (every attempt stays in :attr:`attempts`), so a status line stays short."""
        shown = self.attempts[:REASON_ROWS]
        lines = [f"row {a['row']} (OP_sum {a['op_sum']:.6g}): {a['reason']}" for a in shown]
        more = len(self.attempts) - len(shown)
        if more:
            lines.append(
                f"and {more} more candidate(s), listed in the result's arm_clearance attempts"
            )
        return f"no pair candidate keeps the arm {self.margin * 1e3:.1f} mm clear: " + "; ".join(
            lines
        )

    def to_dict(self) -> dict:
        return {
            "margin": self.margin,
            "tool": None if self.tool is None else self.tool.to_dict(),
            "orientation": None if self.orientation is None else self.orientation.to_dict(),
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
    orientation=None,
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
        orientation: a :class:`opah.robot.ToolOrientation` (or its dict; base frame) the tool
            holds along every motion, within its tolerance; None: position-only IK.

    Returns:
        :class:`ArmStageResult`; ``chosen`` is None when no candidate passes.
    """
    robot, out, options = _start(margin, robot, orientation, motion_options)
    m = out.margin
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
            traj = path_motion(cand.curve, robot, placement, time_law, **options)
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
    orientation=None,
) -> ArmStageResult:
    """The whole-arm check of a route: there is one path, not candidates to choose from.

    The motion along the whole path (:func:`opah.robot.path_motion` of the
    :class:`opah.Path` of ``segments``: IK continuous across the joins, one time law; what
    :meth:`opah.PlanResult.path_trajectory` and ``opah motion`` export) is checked like a
    candidate's; the route is ``clear`` (``chosen`` = 0) only when it is proved to keep
    ``margin``. One attempt (row 0) holds the verdict, the reason and the links.
    ``max_candidates`` is accepted for the planner's options and has no effect here;
    ``orientation`` as for :func:`scene_arm_stage`.
    """
    robot, out, options = _start(margin, robot, orientation, motion_options)
    m = out.margin
    segs = tuple(segments)
    curve = segs[0] if len(segs) == 1 else Path(segs)
    entry: dict[str, Any] = {"row": 0, "polygon": None, "op_sum": None}
    t0 = time.perf_counter()
    try:
        traj = path_motion(curve, robot, placement, time_law, **options)
    except UnreachableError as exc:
        out.timings["arm_motion"] += time.perf_counter() - t0
        status, reason = "unreachable", f"unreachable: {exc}"
    else:
        t1 = time.perf_counter()
        res = scene_arm_clearance(robot, traj, scene, traj.info.get("placement"), margin=m)
        out.timings["arm_motion"] += t1 - t0
        out.timings["arm_clearance"] += time.perf_counter() - t1
        entry["links"] = [lc.to_dict() for lc in res.links]
        status = "clear" if res.ok else "collides"
        reason = res.reason()
        if res.ok:
            reason += f" over the route's {len(segs)} segment(s)"
    entry.update(status=status, reason=reason, seconds=time.perf_counter() - t0)
    out.attempts.append(entry)
    log.info("arm: route: %s", reason)
    if status == "clear":
        out.chosen = 0
    return out


def cell_options(scenario, arm_options) -> dict:
    """``arm_options`` (a dict, or None) with the scenario's arm cell where it says nothing:
    ``robot`` the Gen3 with the scenario's ``tool``, ``orientation`` its
    ``tool_orientation``. A key given, even as None, overrides the scenario's."""
    if arm_options is not None and not isinstance(arm_options, Mapping):
        raise OpahError(f"arm_options: expected a dict, got {type(arm_options).__name__}")
    options = dict(arm_options or {})
    if "robot" not in options and scenario.tool is not None:
        options["robot"] = gen3(tool=scenario.tool)
    if "orientation" not in options and scenario.tool_orientation is not None:
        options["orientation"] = scenario.tool_orientation
    return options


def _start(margin, robot, orientation, motion_options):
    """(robot, an empty ArmStageResult, path_motion's keywords) after checking the margin
    and the orientation (``arm_options.orientation`` in errors)."""
    m = float(margin)
    if not m == m or m in (float("inf"), float("-inf")):
        raise OpahError(f"arm_clearance: expected a finite margin in metres, got {margin!r}")
    robot = gen3() if robot is None else robot
    held = ToolOrientation.coerce(orientation, "arm_options.orientation.")
    options = dict(motion_options or {})
    if "orientation" in options:  # it would be held but not recorded with the result
        raise OpahError(
            "arm_options.motion_options.orientation: give the orientation as "
            "arm_options.orientation, which the result records"
        )
    if held is not None:
        options["orientation"] = held
    out = ArmStageResult(margin=m, tool=getattr(robot, "tool", None), orientation=held)
    return robot, out, options
