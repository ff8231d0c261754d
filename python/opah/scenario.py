"""Scenarios: what to plan — start, goal, obstacles, which polygons, and the planner settings.

A scenario is a :class:`Scenario` object or a TOML/JSON file with the same keys::

    start = [27.25, 9, 14]
    goal = [37.25, 29, 29]
    candidates = "rows"                  # "auto" (default) | "chord" | "free" | "rows"
                                         # | "pairs" | "permutations" | [[i, j], ...]
    margin = 0.5                         # clearance a valid curve keeps, scenario units
    tool_radius = 0.0                    # radius of the end-effector ball
    shape_box = [[-2, -1, -1], [1, 2, 3]]  # sampling box of λ (the paper's)
    weights = [0.25, 0.25, 0.25, 0.25]   # jerk, curvature, distance, length; sum to 1
    normalize = "chord"                  # "chord" (dimensionless) | "none" (raw, as the paper)
    samples = 10000                      # (λ, λ*) pairs drawn per polygon
    seed = 0
    # via = [[30, 15, 20]]               # optional: the path passes these points, in order
    # control_region = { type = "box", low = [20, 0, 5], high = [45, 35, 35] }  # "free" only
    # placement = { units = "cm", offset = [0.25, -0.19, 0.13] }  # optional: robot base frame
    # tool = "robotiq_2f85"              # optional: the tool on the Gen3's flange ("none")
    # tool_orientation = { axis = [1, 0, 0], tolerance_rad = 0.0349 }  # optional: held
    [[obstacles]]
    type = "point"
    at = [31, 19, 18]

``via`` points (each at least margin + tool radius from every obstacle) make the plan a path
of one segment per leg; a scenario without point obstacles is planned around its obstacles
(:mod:`opah.planning.route`). ``placement`` (an :class:`opah.robot.Placement`) maps it
into the robot's base frame; without one, a scenario named like a paper example gets the one
shipped for it (:func:`opah.robot.shipped_placement`; not written back: the name brings it).
``tool`` and ``tool_orientation`` describe the arm cell: the tool on the Kinova Gen3's flange
(a name in :data:`opah.robot.tool.TOOLS`, whose TCP then follows the path) and the orientation
its TCP holds along the motion, in the robot's base frame (an
:class:`opah.robot.ToolOrientation`: ``axis``, the tool's z axis with the roll free, or a
whole ``rotation``, and ``tolerance_rad`` in rad, default 2°). The whole-arm stage
(:func:`opah.plan` with ``arm_clearance``), :meth:`opah.PlanResult.joint_trajectory` and the
CLI's ``plan``, ``motion`` and ``report`` use them unless told otherwise.

Candidate polygons are (start, A, B, goal). The paper's families take A, B from the
*point* obstacles in the order listed: ``"rows"`` pairs them as consecutive rows (points
0-1, 2-3, ...: the paper's examples), ``"pairs"`` takes every unordered pair i < j (the
paper's max(m) = C(n, 2)), ``"permutations"`` every ordered pair, and an explicit list of
index pairs takes exactly those. ``"chord"`` is the straight polygon, A and B at the thirds
of the segment start→goal (its index pair is :data:`CHORD`); ``"free"`` draws A and B per
sample in ``control_region`` (:mod:`opah.control_region`); ``"auto"``, the default when a
scenario names no family, plans the chord first, then ``"free"`` when the chord is blocked,
then ``"pairs"`` when no free polygon clears and there are two point obstacles or more, and
the route stage last; a scenario without point obstacles goes to the route stage (see
:mod:`opah.planning.families`). Every obstacle of any type counts for clearance.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from functools import cached_property
from itertools import combinations, permutations
from pathlib import Path

import numpy as np
import tomli_w

from . import _atomic
from ._reader import read_text_file
from .control_region import ControlRegion
from .curve.shape import PAPER_BOX, ShapeBox
from .errors import MissingFileError, OpahError, ScenarioError
from .objectives import NORMALIZE_MODES as NORMALIZE_MODES  # re-exported: it was defined here
from .objectives import SMOOTHNESS_TERMS, WEIGHT_NAMES, Objective, parse_weights
from .robot.orientation import ToolOrientation
from .robot.placement import Placement, shipped_placement
from .scenario_fields import MAX_SAMPLES as MAX_SAMPLES  # re-exported: it was defined here
from .scenario_fields import (
    check_chord,
    distance_field,
    fail_field,
    field_reader,
    number_field,
    point3,
    samples_field,
    tool_field,
    tool_orientation_field,
)
from .scenario_summary import scenario_summary
from .scene.kinds import OBSTACLE_KEYS as OBSTACLE_KEYS  # re-exported: it was defined here
from .scene.kinds import Obstacle, Point
from .scene.scene import Scene
from .via_points import via_points

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib

CANDIDATE_MODES = ("rows", "pairs", "permutations", "chord", "free", "auto")
#: What a scenario file must give, as the error for a missing start or goal says.
REQUIRED = (
    "missing (required): a scenario needs start and goal, [x, y, z] each; the rest is optional"
)
#: The index pair of the chord polygon (its inner points are not obstacles).
CHORD = (-1, -1)
FREE = (-2, -2)  #: The index pair of the ``"free"`` family's one slot (drawn per sample).
# What a scenario unit may be: the lengths a robot placement can map (opah.robot.placement).
UNITS = ("m", "dm", "cm", "mm")
KEYS = (
    "name",
    "start",
    "goal",
    "obstacles",
    "candidates",
    "margin",
    "tool_radius",
    "shape_box",
    "weights",
    "normalize",
    "samples",
    "seed",
    "units",
    "via",
    "control_region",
    "placement",
    "tool",
    "tool_orientation",
)


@dataclass(frozen=True)
class Scenario:
    """A planning problem; see the module docstring for the meaning of each field.

    Coordinates are in scenario units (the paper's are unitless; ``units`` records what
    they are, e.g. "cm", for mapping onto a robot). ``obstacles`` may be a
    :class:`opah.scene.Scene`, a list of obstacles or dicts, or an (n, 3) array of
    points. Every field is validated here; errors name the field (and the file, when read
    from one).
    """

    start: np.ndarray
    goal: np.ndarray
    obstacles: Scene = field(default_factory=Scene)
    candidates: str | tuple = "auto"
    margin: float = 0.5
    tool_radius: float = 0.0
    shape_box: ShapeBox = PAPER_BOX
    weights: tuple[float, float, float, float] = (0.25, 0.25, 0.25, 0.25)
    smoothness_weights: tuple[float, ...] = (0.0,) * len(SMOOTHNESS_TERMS)
    normalize: str = "chord"
    samples: int = 10_000
    seed: int = 0
    units: str | None = None
    via: np.ndarray | None = None
    control_region: ControlRegion | None = None
    name: str | None = None
    placement: Placement | None = None
    tool: str | None = None
    tool_orientation: ToolOrientation | None = None
    source: str | None = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        src = self.source
        start = point3(self.start, src, "start")
        goal = point3(self.goal, src, "goal")
        check_chord(start, goal, src)
        set_ = object.__setattr__
        set_(self, "start", start)
        set_(self, "goal", goal)
        set_(self, "obstacles", self._scene(self.obstacles))
        set_(self, "margin", distance_field(self.margin, src, "margin"))
        set_(self, "tool_radius", distance_field(self.tool_radius, src, "tool_radius"))
        if not isinstance(self.shape_box, ShapeBox):
            field_reader(src).numbers(
                self.shape_box, "shape_box", want="[[low1, low2, low3], [high1, high2, high3]]"
            )
        try:
            set_(self, "shape_box", ShapeBox.coerce(self.shape_box))
        except OpahError as exc:
            fail_field(src, "shape_box", str(exc).removeprefix("shape_box: "))
        ws, smooth = self._weights(self.weights)
        set_(self, "weights", ws)
        set_(self, "smoothness_weights", smooth)
        if not isinstance(self.normalize, str) or self.normalize not in NORMALIZE_MODES:
            fail_field(
                src, "normalize", f"expected one of {NORMALIZE_MODES}, got {self.normalize!r}"
            )
        set_(self, "samples", samples_field(self.samples, src))
        set_(self, "seed", number_field(self.seed, src, "seed", minimum=0, integer=True))
        if self.units is not None and not (isinstance(self.units, str) and self.units in UNITS):
            fail_field(src, "units", f"expected one of {', '.join(UNITS)}, got {self.units!r}")
        set_(self, "candidates", self._candidates(self.candidates))
        if self.control_region is not None:
            region = ControlRegion.from_value(self.control_region, self.chord, field_reader(src))
            set_(self, "control_region", region)
        if self.via is not None:
            need = self.margin + self.tool_radius
            set_(self, "via", via_points(self.via, field_reader(src), self.obstacles, need))
        try:  # the one given (a Placement or a table), else the one shipped for its name
            pl = self.placement
            set_(
                self,
                "placement",
                shipped_placement(self.name) if pl is None else Placement.coerce(pl),
            )
        except OpahError as exc:
            fail_field(src, "placement", str(exc))
        set_(self, "tool", tool_field(self.tool, src))
        set_(self, "tool_orientation", tool_orientation_field(self.tool_orientation, src))
        self.polygons()  # fails now if there are too few point obstacles

    def __reduce__(self):
        # From the fields (validated again on unpickling); the scene pickles its obstacles.
        return (_from_fields, ({f.name: getattr(self, f.name) for f in fields(self)},))

    def __eq__(self, other) -> bool:
        # The generated __eq__ would compare the numpy fields with ==, whose truth value is
        # ambiguous; two scenarios are equal when they describe the same file.
        if not isinstance(other, Scenario):
            return NotImplemented
        return self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(json.dumps(self.to_dict(), sort_keys=True))

    # -- validation helpers ------------------------------------------------------------
    def _scene(self, obstacles) -> Scene:
        if isinstance(obstacles, Scene):
            return obstacles
        if isinstance(obstacles, np.ndarray):
            obstacles = [Point(p) for p in obstacles]
        if not isinstance(obstacles, Sequence):
            fail_field(self.source, "obstacles", "expected a list of obstacles")
        # Mesh and cloud files are relative to the scenario file.
        base = None if self.source is None else Path(self.source).parent
        items = []
        for i, ob in enumerate(obstacles):
            if not isinstance(ob, (Obstacle, Mapping)):
                fail_field(
                    self.source, f"obstacles[{i}]", f"expected a table with a 'type', got {ob!r}"
                )
            try:
                items.append(ob if isinstance(ob, Obstacle) else Obstacle.from_dict(ob, base))
            except MissingFileError as exc:  # stays a FileNotFoundError, now naming the entry
                where = f"{self.source}: " if self.source else ""
                raise MissingFileError(f"{where}obstacles[{i}]: {exc}") from None
            except OpahError as exc:
                fail_field(self.source, f"obstacles[{i}]", str(exc))
        try:
            return Scene(items)
        except OpahError as exc:  # the core's checks (magnitudes): it names obstacles[i].field
            raise ScenarioError(f"{self.source}: {exc}" if self.source else str(exc)) from None

    def _weights(self, w):
        """(the paper's four weights, the two smoothness weights), validated together."""
        return parse_weights(
            w,
            self.smoothness_weights,
            lambda v, fld: number_field(v, self.source, fld),
            lambda fld, msg: fail_field(self.source, fld, msg),
        )

    def _candidates(self, c):
        if isinstance(c, str):
            if c not in CANDIDATE_MODES:
                fail_field(
                    self.source,
                    "candidates",
                    f"expected one of {CANDIDATE_MODES} or [[i, j], ...], got {c!r}",
                )
            return c
        if isinstance(c, (bytes, Mapping)) or not isinstance(c, (Sequence, np.ndarray)):
            fail_field(self.source, "candidates", f"expected index pairs [[i, j], ...], got {c!r}")
        if len(c) == 0:
            fail_field(self.source, "candidates", "the list of index pairs is empty")
        arr = field_reader(self.source).numbers(
            c, "candidates", integer=True, want="index pairs [[i, j], ...]"
        )
        if arr.ndim != 2 or arr.shape[1] != 2:
            fail_field(self.source, "candidates", f"expected index pairs [[i, j], ...], got {c!r}")
        rows = tuple((int(a), int(b)) for a, b in arr)
        if not rows:
            fail_field(self.source, "candidates", "the list of index pairs is empty")
        return rows

    # -- derived -----------------------------------------------------------------------
    @property
    def waypoints(self) -> np.ndarray:
        """(n, 3) the point obstacles, in listed order: the candidate inner control points."""
        pts = [ob.at for ob in self.obstacles if isinstance(ob, Point)]
        return np.array(pts, dtype=float).reshape(-1, 3)

    @cached_property
    def needs_route(self) -> bool:
        """True when :func:`opah.plan` plans this scenario with the route stage
        (:mod:`opah.planning.route`): it has via points, or no candidate polygon."""
        return self.via is not None or not self.index_pairs()

    def index_pairs(self) -> list[tuple[int, int]]:
        """The (i, j) indices into :attr:`waypoints` of each candidate polygon's P1, P2;
        :data:`CHORD` for the chord, :data:`FREE` for the free family's one slot; ``"auto"``:
        the chord, the free slot, then every pair (what :func:`opah.plan` may try)."""
        # Built once per scenario (400 points: 159,600 permutations; the planner asks often).
        pairs = self.__dict__.get("_index_pairs")
        if pairs is None:
            pairs = self.__dict__["_index_pairs"] = tuple(self._build_index_pairs())
        return list(pairs)

    def _build_index_pairs(self) -> list[tuple[int, int]]:
        n = len(self.waypoints)
        c = self.candidates
        if c == "chord":
            return [CHORD]
        if c == "free":  # one slot; its polygons are drawn per sample (region_of)
            return [FREE]
        if isinstance(c, str) and n == 0:
            # No point obstacle, no polygon of the paper's families: plan() goes to the
            # route stage (via points, or a route found by OMPL; opah.planning.route).
            return []
        if c == "auto":  # the route stage last (opah.plan)
            return [CHORD, FREE, *combinations(range(n), 2)]
        need = {"rows": 2, "pairs": 2, "permutations": 2}
        if isinstance(c, str):
            if n < need[c]:
                fail_field(
                    self.source,
                    "obstacles",
                    f"candidates = {c!r} needs at least 2 point obstacles, found {n}",
                )
            if c == "rows":
                if n % 2:
                    fail_field(
                        self.source,
                        "obstacles",
                        f'candidates = "rows" needs an even number of point obstacles (consecutive pairs), found {n}',
                    )
                return [(2 * k, 2 * k + 1) for k in range(n // 2)]
            if c == "pairs":
                return list(combinations(range(n), 2))
            return list(permutations(range(n), 2))
        for k, (i, j) in enumerate(c):
            if not (0 <= i < n and 0 <= j < n):
                fail_field(
                    self.source,
                    f"candidates[{k}]",
                    f"index out of range for {n} point obstacles: [{i}, {j}]",
                )
        return list(c)

    def polygons(self) -> np.ndarray:
        """(m, 4, 3) the candidate control polygons (start, A, B, goal), read-only.

        Built once per scenario, vectorised (the permutations of 400 points are 159,600
        polygons, and the planner asks for them several times); copy it to change it."""
        out = self.__dict__.get("_polygons")
        if out is None:
            out = self.__dict__["_polygons"] = self._build_polygons()
        return out

    def _build_polygons(self) -> np.ndarray:
        w = self.waypoints
        ij = np.array(self.index_pairs(), dtype=np.int64).reshape(-1, 2)
        out = np.empty((len(ij), 4, 3))
        out[:, 0], out[:, 3] = self.start, self.goal
        # The chord and the free slot (whose stand-in is the chord) have no waypoints.
        slot = (ij[:, None, :] == np.array([CHORD, FREE])[None]).all(axis=2).any(axis=1)
        pick = ~slot
        out[pick, 1], out[pick, 2] = w[ij[pick, 0]], w[ij[pick, 1]]
        out[slot] = self.chord_polygon
        out.flags.writeable = False
        return out

    @property
    def chord_polygon(self) -> np.ndarray:
        """(4, 3) the straight polygon (start, start + D/3, start + 2D/3, goal), D = goal − start."""
        d = self.goal - self.start
        return np.array([self.start, self.start + d / 3, self.start + 2 * d / 3, self.goal])

    @property
    def chord(self) -> float:
        """D = ||goal − start||, the length scale of the "chord" normalisation."""
        return float(np.linalg.norm(self.goal - self.start))

    @cached_property
    def objective(self) -> Objective:
        """OP of this scenario: its weights (the paper's four and :attr:`smoothness_weights`)
        over :data:`opah.objectives.KNOWN_TERMS`, its chord and normalisation; for ``"free"``
        with O_d's weight moved onto length (:meth:`~opah.objectives.Objective.folded`)."""
        weights = dict(zip(WEIGHT_NAMES, (*self.weights, *self.smoothness_weights), strict=True))
        obj = Objective(weights, self.chord, self.normalize)
        return obj.folded("distance", into="length") if self.candidates == "free" else obj

    def replace(self, **changes) -> Scenario:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    # -- files -------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = {
            "start": self.start.tolist(),
            "goal": self.goal.tolist(),
            "candidates": self.candidates
            if isinstance(self.candidates, str)
            else [list(r) for r in self.candidates],
            "margin": self.margin,
            "tool_radius": self.tool_radius,
            "shape_box": self.shape_box.as_list(),
            "weights": self.objective.record(),
            "normalize": self.normalize,
            "samples": self.samples,
            "seed": self.seed,
            "obstacles": [ob.to_dict() for ob in self.obstacles],
        }
        if self.units is not None:
            d["units"] = self.units
        if self.via is not None:
            d["via"] = self.via.tolist()
        if self.control_region is not None:
            d["control_region"] = self.control_region.to_dict()
        if self.name is not None:
            d["name"] = self.name
        if self.placement is not None and self.placement != shipped_placement(self.name):
            d["placement"] = self.placement.to_dict()
        if self.tool is not None:
            d["tool"] = self.tool
        if self.tool_orientation is not None:
            d["tool_orientation"] = self.tool_orientation.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: Mapping, source: str | None = None) -> Scenario:
        if not isinstance(d, Mapping):
            fail_field(source, "(top level)", "expected a table of scenario keys")
        unknown = sorted(set(d) - set(KEYS))
        if unknown:
            fail_field(source, unknown[0], f"unknown key; expected one of {', '.join(KEYS)}")
        for req in ("start", "goal"):
            if req not in d:
                fail_field(source, req, REQUIRED)
        kw = dict(d)
        kw.setdefault("obstacles", [])
        return cls(**kw, source=source)

    @classmethod
    def from_file(cls, path) -> Scenario:
        """Reads a ``.toml`` or ``.json`` scenario; errors name the file and the field."""
        p = Path(path)
        text = read_text_file(
            p,
            "scenario",
            error=ScenarioError,
            size_hint="; put meshes and clouds in their own files",
        )
        try:
            if p.suffix.lower() == ".json":
                data = json.loads(text)
            else:
                data = tomllib.loads(text)
        except RecursionError:
            raise ScenarioError(f"{p}: nested too deeply to be a scenario") from None
        except (ValueError, tomllib.TOMLDecodeError) as exc:  # JSONDecodeError is a ValueError
            raise ScenarioError(
                f"{p}: not valid {'JSON' if p.suffix.lower() == '.json' else 'TOML'}: {exc}"
            ) from None
        return cls.from_dict(data, source=str(p))

    def to_file(self, path) -> Path:
        """Writes TOML (``.toml``) or JSON (``.json``), readable by :meth:`from_file`."""
        p = Path(path)
        d = self.to_dict()
        if p.suffix.lower() == ".json":
            _atomic.write_text(p, json.dumps(d, indent=2) + "\n")
        else:
            _atomic.write_text(p, tomli_w.dumps(d))
        return p

    def summary(self) -> str:
        """A few lines saying what the scenario is (``opah check``, the report page)."""
        return scenario_summary(self)


def _from_fields(kw: dict) -> Scenario:
    """Unpickles a Scenario (see Scenario.__reduce__)."""
    return Scenario(**kw)
