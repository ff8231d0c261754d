"""What :func:`opah.plan` returns: :class:`PlanResult`, made of typed parts.

The parts: the chosen :class:`~opah.planning.pair.Pair`, the
:class:`~opah.planning.candidates.Candidates` table, the CBC table, the linkage, the counts
and an optional :class:`~opah.planning.refinement.Refinement`. JSON lives in
:mod:`opah.planning.codec`; surfaces and motion in :mod:`opah.curve.surface` and
:mod:`opah.robot` (the methods here are shortcuts).
"""

from __future__ import annotations

import contextlib
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import _atomic
from ..curve.bezier import Curve
from ..curve.developable import best_developable_partner
from ..curve.path import Path as CurvePath
from ..curve.surface import RuledSurface
from ..errors import OpahError
from ..robot import path_motion, placement_for
from ..scenario import Scenario
from ..scene.clearance import batch_clearance
from . import codec
from .candidates import Candidates
from .comparison import Comparison, comparison
from .pair import Pair
from .refinement import Refinement


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What :func:`opah.plan` found. ``status`` is "ok" or "infeasible" (then ``reason`` says why).

    Attributes:
        best: the optimal curve (:class:`opah.Curve`), None when infeasible.
        pair: the chosen :class:`Pair`.
        candidates: the :class:`Candidates` table (a mapping of column → array): the best K
            valid pairs by OP_sum, with polygon (0-based), sample, shape and partner_shape
            (K, 3), lengths, OPs, op_sum, certified clearance, cluster ids, ``is_candidate``.
        cbc: per polygon, the classical curve (λ = 0): length, op, clearance, valid (a
            mapping; the clearance is computed on first read).
        linkage: the scipy linkage matrix of the clustered curves (rows 0..K−1 are the
            r_i, K..2K−1 the r_i*), for a dendrogram.
        counts: per polygon, the numbers of valid curves and of valid pairs.
        refinement: with ``refine=True``, a :class:`Refinement` (also a mapping), else None.
        timings: seconds per stage.
        settings: the planner's settings; ``evaluated_pairs`` counts pairs whose metrics were
            computed (work, which depends on the executor; the result does not). From the
            route stage (:mod:`opah.planning.route`): ``family``, ``segments``,
            ``continuity`` and ``route``.
        route_path: the multi-segment path of the route stage (None from the polygon sweep);
            read :attr:`path`, which is always set for an "ok" result.

    A result is frozen: :func:`opah.plan` builds it once, when it knows its status.
    """

    status: str
    scenario: Scenario
    reason: str | None = None
    pair: Pair | None = None
    candidates: Candidates = field(default_factory=Candidates)
    cbc: Mapping = field(default_factory=dict)
    linkage: np.ndarray | None = None
    counts: dict = field(default_factory=dict)
    refinement: Refinement | None = None
    timings: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)
    route_path: CurvePath | None = None

    def __post_init__(self):
        # A mapping (as read from JSON) becomes the typed part; frozen, so set it in place once.
        if not isinstance(self.candidates, Candidates):
            object.__setattr__(self, "candidates", Candidates.from_mapping(self.candidates))
        if self.refinement is not None and not isinstance(self.refinement, Refinement):
            object.__setattr__(self, "refinement", Refinement.from_mapping(self.refinement))

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def best(self) -> Curve | None:
        """The optimal curve; for a route-stage result, its only segment (None if several)."""
        if self.refinement is not None and self.refinement.improved:
            return self.refinement.curve
        if self.pair is None and self.route_path is not None and len(self.route_path) == 1:
            return self.route_path.segments[0]
        return None if self.pair is None else self.pair.best

    @property
    def path(self) -> CurvePath | None:
        """The planned :class:`opah.Path` (None when infeasible).

        From the route stage, its segments; otherwise the one segment :attr:`best`, so that
        ``result.path.segments == (result.best,)``.
        """
        if self.route_path is not None:
            return self.route_path
        b = self.best
        return None if b is None else CurvePath([b])

    def curve_name(self, polygon: int, partner: bool = False) -> str:
        """The paper's name of a curve: r_k for polygon k (1-based), r_{k+m} for its partner.

        Which member of the chosen pair is the optimal one is :attr:`Pair.best_is_partner`;
        :meth:`comparison` names both. The chord family's one curve is "chord".
        """
        if self.scenario.candidates == "chord":
            return "chord"
        m = len(self.scenario.index_pairs())
        return f"r_{polygon + 1 + (m if partner else 0)}"

    def comparison(self) -> Comparison | None:
        """The optimal curve against its pair, the refined curve and the CBC (the paper's
        Tables II/IV/VI); None without a chosen pair. See :func:`opah.planning.comparison`."""
        return comparison(self)

    def op(self, curve: Curve) -> float:
        """OP of any curve under this scenario's weights and normalisation."""
        return self.scenario.objective.op(curve.metrics(), curve.control_points, curve.shape)

    def is_clear(self, curve: Curve) -> bool:
        """Paper Algorithm 3 for one curve under this scenario's margin and tool radius."""
        sc = self.scenario
        v = batch_clearance(
            curve.control_points,
            np.array([curve.shape]),
            sc.obstacles,
            sc.tool_radius,
            sc.margin,
            domain="any",
        )
        return bool(v[0] >= sc.margin)

    def _need_pair(self) -> Pair:
        if self.pair is None and self.route_path is not None:
            raise OpahError(
                f"the plan is a path of {len(self.route_path)} segment(s) from the route stage "
                f"(family {self.settings.get('family', 'route')!r}), not a pair of curves: "
                "surfaces and the pair's joint motion need the paper's method (a scenario "
                "with point obstacles and no via points); the route's motion is "
                "path_trajectory() (opah motion)"
            )
        if self.pair is None:
            raise OpahError(f"the plan is {self.status}: {self.reason}")
        return self.pair

    # -- shortcuts to surfaces and motion ------------------------------------------------
    def surface(self):
        """The robot-pose ruled surface of the chosen pair (paper Figs. 15, 17, 19)."""
        p = self._need_pair()
        return RuledSurface(p.best, p.other)

    def developable_surface(self, samples: int = 64):
        """The best developable partner of the optimal curve (paper Figs. 16, 18, 20).

        One λ of the optimal curve is changed; index and value minimise OP subject to the
        clearance constraint. Returns ``None`` when no such partner is clear.
        """
        found = best_developable_partner(
            self._need_pair().best,
            self.op,
            self.is_clear,
            box=self.scenario.shape_box,
            samples=samples,
            seed=self.scenario.seed,
        )
        return None if found is None else found.surface()

    def robot(self):
        """The Kinova Gen3 this plan was made for: with the tool its whole-arm stage carried
        (``settings["arm_clearance"]["tool"]``, ``opah plan --tool``); without an arm stage,
        the scenario's ``tool``; else the bare flange.

        >>> import opah
        >>> opah.plan(opah.examples.paper(1), samples=20).robot().tool is None
        True
        """
        from ..robot import Tool, gen3

        if "arm_clearance" not in self.settings:  # no arm stage: the scenario's cell
            return gen3(tool=self.scenario.tool)
        tool = (self.settings["arm_clearance"] or {}).get("tool")
        if tool is None:
            return gen3()
        return gen3(tool=Tool.from_dict(tool, "settings.arm_clearance.tool"))

    def orientation(self):
        """The :class:`opah.robot.ToolOrientation` the plan's whole-arm stage held along the
        path (``settings["arm_clearance"]["orientation"]``, ``opah plan --tool-axis``);
        without an arm stage, the scenario's ``tool_orientation``; or None (position-only IK).
        :meth:`joint_trajectory` and :meth:`path_trajectory` hold it again.

        >>> import opah
        >>> opah.plan(opah.examples.paper(1), samples=20).orientation() is None
        True
        """
        from ..robot import ToolOrientation

        if "arm_clearance" not in self.settings:  # no arm stage: the scenario's cell
            return self.scenario.tool_orientation
        held = (self.settings["arm_clearance"] or {}).get("orientation")
        if held is None:
            return None
        return ToolOrientation.from_dict(held, "settings.arm_clearance.orientation.")

    def path_trajectory(self, robot=None, placement=None, time_law: str = "trapezoidal", **options):
        """Joint-space motion of the plan's Kinova Gen3 (:meth:`robot`) along :attr:`path`:
        the optimal curve of a pair, or a route's every segment as one motion (IK continuous
        across the G1 joins, one time law over the whole path, ``n_points`` spread by arc
        length over all segments). With the stage's time law and point count (the defaults),
        it is the motion the route stage's whole-arm check proves clear; other options give
        another motion, unchecked. Options as :meth:`joint_trajectory`.
        """
        path = self.path
        if path is None:
            raise OpahError(f"the plan is {self.status}: {self.reason}")
        placement = placement or placement_for(self.scenario)
        robot = self.robot() if robot is None else robot
        options.setdefault("orientation", self.orientation())
        curve = path.segments[0] if len(path) == 1 else path
        return path_motion(curve, robot, placement, time_law, **options)

    def joint_trajectory(
        self, robot=None, placement=None, time_law: str = "trapezoidal", **options
    ):
        """Joint-space motion of the plan's Kinova Gen3 (:meth:`robot`, the tool it was
        planned with) or of ``robot`` along the chosen pair.

        Returns ``(best, partner)``: the :class:`opah.robot.JointTrajectory` of the optimal
        curve and of its pair partner (the paper's Figs. 6, 9, 12 compare the two).
        ``placement`` maps scenario coordinates into the robot base frame; by default the
        placement shipped for a paper example (:func:`opah.robot.placement_for`).
        ``time_law`` is "trapezoidal" or "time_optimal"; ``options`` go to
        :func:`opah.robot.path_motion`; the orientation the whole-arm stage held
        (:meth:`orientation`) unless ``orientation`` is given. Raises UnreachableError naming
        the first point the arm cannot reach.
        """
        p = self._need_pair()
        placement = placement or placement_for(self.scenario)
        robot = self.robot() if robot is None else robot
        options.setdefault("orientation", self.orientation())
        best = path_motion(self.best, robot, placement, time_law, **options)
        partner = path_motion(p.other, robot, placement, time_law, **options)
        return best, partner

    # -- files ---------------------------------------------------------------------------
    def write(self, folder) -> tuple[Path, Path]:
        """Writes ``result.json`` and ``candidates.csv`` into ``folder`` together.

        Both are complete before either replaces an earlier file: a failure (a NaN in the
        result, a full disk, Ctrl-C) leaves the previous pair of files as it was.
        """
        out = Path(folder)
        res, cand = out / "result.json", out / "candidates.csv"
        text = self.to_json()  # raises on a non-finite value before any file is touched
        csv_text = self.candidates.csv()
        created = not out.exists()
        out.mkdir(parents=True, exist_ok=True)
        try:
            with _atomic.replacing() as stage:
                stage(res).write_text(text + "\n", encoding="utf-8")
                stage(cand).write_text(csv_text, encoding="utf-8")
        except BaseException:
            if created:  # a folder made for these files goes with them (rmdir: only if empty)
                with contextlib.suppress(OSError):
                    out.rmdir()
            raise
        return res, cand

    def to_dict(self) -> dict:
        return codec.to_dict(self)

    def to_json(self, path=None, indent: int | None = None) -> str:
        """The result as JSON text (and written to ``path``, atomically, if given)."""
        return codec.to_json(self, path, indent)

    @classmethod
    def from_json(cls, text_or_path) -> PlanResult:
        """Reads :meth:`to_json` output (text, or a path to a file)."""
        return cls(**codec.read(text_or_path))


def as_result(result) -> PlanResult:
    """``result`` itself when it is a :class:`PlanResult`, else OpahError naming ``result``.

    The figures and the report take a PlanResult only; reading a result file is
    :meth:`PlanResult.from_json`'s job, done once by whoever holds the path (the CLI).
    """
    if not isinstance(result, PlanResult):
        hint = (
            " (read the file with opah.PlanResult.from_json first)"
            if isinstance(result, (str, Path))
            else ""
        )
        raise OpahError(f"result: expected an opah.PlanResult, got {type(result).__name__}{hint}")
    return result
