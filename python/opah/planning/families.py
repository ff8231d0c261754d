"""The candidate families beyond the paper's: the chord, and "auto" (chord first).

* ``"chord"``: the straight polygon (start, start + D/3, start + 2D/3, goal), D = goal − start.
  Every λ traces the same segment on it, so it is evaluated once, at λ = 0, where
  r(t) = start + t·D exactly: length D (the lower bound of every path), κ = 0, J = 0,
  O_J = 0. It is the answer when it clears the margin (certified, as every curve). Its "pair"
  is the chord twice: there is nothing to pair or cluster.
* ``"auto"``: the chord first (one certified clearance check, microseconds to milliseconds);
  when it is blocked, the ``"free"`` family (:mod:`opah.planning.free_family`: inner control
  points drawn per sample in ``control_region``); when no free pair clears, the paper's
  ``"pairs"`` family over the point obstacles (every unordered pair, the paper's
  max(m) = C(n, 2)) if there are two or more, else the route stage
  (:mod:`opah.planning.route`). A scenario without point obstacles goes to the route stage
  (chord first) without a free sweep: on the five blocked scenes of :data:`opah.scenes.SCENES`
  a free sweep's single cubic was rougher than the route's on every scene it solved
  (docs/planning.md).

The result's scenario carries the family that won (``candidates = "chord"``, ``"free"`` or
``"pairs"``), so every table, figure and file of the result describes the polygons it used;
``settings["candidates"]`` keeps what was asked for and ``settings["family"]`` what won.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..curve.bezier import Curve
from ..scenario import Scenario
from .baseline import cbc_table
from .candidates import Candidates
from .pair import Pair
from .result import PlanResult

#: Families :func:`opah.plan` resolves before the sweep.
RESOLVED_FAMILIES = ("chord", "auto")

ZERO = np.zeros((1, 3))


def chord_scenario(sc: Scenario) -> Scenario:
    return sc.replace(candidates="chord")


@dataclass(frozen=True)
class ChordStage:
    """The chord's outcome: ``won`` when it is the answer; the parts of its
    :class:`PlanResult` (built by :meth:`result`, once, with the plan's timings)."""

    scenario: Scenario
    status: str
    reason: str | None
    won: bool
    settings: dict
    timings: dict
    parts: dict

    def result(self, timings: dict) -> PlanResult:
        return PlanResult(
            self.status,
            self.scenario,
            self.reason,
            timings=timings,
            settings=self.settings,
            **self.parts,
        )


def chord_stage(sc: Scenario, settings: dict, arm_stage: Callable | None = None) -> ChordStage:
    """The chord's outcome: the answer when it is clear (and through ``arm_stage(chord
    scenario, table, timings, settings) -> (row or None, reason)`` if given); when it is not,
    "infeasible" with what blocked it."""
    t0 = time.perf_counter()
    csc = chord_scenario(sc)
    # The chord's one curve is the CBC table's one row (the scenario is validated: the
    # table hands its values to the core as they are). Validity is the margin pass's (a
    # clearance below the margin never passes; one within the tolerance above it may
    # fail); the full certified value goes into the table.
    cbc = cbc_table(csc)
    valid = bool(cbc["valid"][0])
    clear, op, length = (float(cbc[k][0]) for k in ("clearance", "op", "length"))
    settings = {**settings, "family": "chord", "curves": 1, "evaluated_pairs": int(valid)}
    timings = {"chord": time.perf_counter() - t0}
    counts = {"valid_curves": np.array([int(valid)]), "valid_pairs": np.array([int(valid)])}

    def build(status: str, reason: str | None = None, won: bool = False, **parts) -> ChordStage:
        parts = {"cbc": cbc, "counts": counts, **parts}
        return ChordStage(csc, status, reason, won, settings, timings, parts)

    if not valid:
        # The obstacle nearest the chord, named in the reason.
        distance, nearest = _core.batch_nearest(sc.chord_polygon, ZERO, sc.obstacles.core, "any")
        i, c = int(nearest[0]), float(distance[0]) - sc.tool_radius
        why = (
            f"the chord (the straight segment start→goal) is blocked: obstacles[{i}] "
            f"({sc.obstacles[i].TYPE}) is {c:.6g} from it, below the margin {sc.margin:g}"
        )
        return build("infeasible", why)
    one = np.array([0])
    table = Candidates(
        polygon=one,
        sample=one.copy(),
        shape=ZERO.copy(),
        partner_shape=ZERO.copy(),
        length=np.array([length]),
        partner_length=np.array([length]),
        op=np.array([op]),
        partner_op=np.array([op]),
        op_sum=np.array([2 * op]),
        clearance=np.array([clear]),
        partner_clearance=np.array([clear]),
        cluster=one.copy(),
        partner_cluster=one.copy(),
        is_candidate=np.array([True]),
    )
    if arm_stage is not None:
        chosen, why = arm_stage(csc, table, timings, settings)
        if chosen is None:
            return build("infeasible", why, candidates=table)
    curve = Curve.of_checked(sc.chord_polygon, ZERO[0], "any")
    pair = Pair(0, curve, curve, op, op, clear, clear)
    return build("ok", won=True, pair=pair, candidates=table)


def fallback_family(sc: Scenario) -> Scenario | None:
    """The scenario "auto" sweeps when the chord is blocked: ``"pairs"`` over the point
    obstacles, or None when there are fewer than two."""
    if len(sc.waypoints) < 2:
        return None
    return sc.replace(candidates="pairs")
