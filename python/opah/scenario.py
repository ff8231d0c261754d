"""Scenarios: what to plan — start, goal, obstacles, which polygons, and the planner settings.

A scenario is a :class:`Scenario` object or a TOML/JSON file with the same keys::

    start = [27.25, 9, 14]
    goal = [37.25, 29, 29]
    candidates = "rows"                  # "rows" | "pairs" | "permutations" | [[i, j], ...]
    margin = 0.5                         # clearance a valid curve keeps, scenario units
    tool_radius = 0.0                    # radius of the end-effector ball
    shape_box = [[-2, -1, -1], [1, 2, 3]]  # sampling box of λ (the paper's)
    weights = [0.25, 0.25, 0.25, 0.25]   # jerk, curvature, distance, length; sum to 1
    normalize = "chord"                  # "chord" (dimensionless) | "none" (raw, as the paper)
    samples = 10000                      # (λ, λ*) pairs drawn per polygon
    seed = 0
    [[obstacles]]
    type = "point"
    at = [31, 19, 18]

Candidate polygons are (start, A, B, goal) with A, B taken from the *point* obstacles in
the order listed: ``"rows"`` pairs them as consecutive rows (points 0-1, 2-3, ...: the
paper's examples), ``"pairs"`` takes every unordered pair i < j (the paper's
max(m) = C(n, 2)), ``"permutations"`` every ordered pair, and an explicit list of index
pairs takes exactly those. Every obstacle of any type counts for clearance.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from itertools import combinations, permutations
from pathlib import Path

import numpy as np

from .errors import OpahError, ScenarioError
from .obstacles import Obstacle, Point, Scene
from .shape import PAPER_BOX, ShapeBox

try:  # Python ≥ 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib

CANDIDATE_MODES = ("rows", "pairs", "permutations")
NORMALIZE_MODES = ("chord", "none")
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
)


# The keys each obstacle type takes in a scenario file (besides "type").
OBSTACLE_KEYS = {
    "point": {"at"},
    "sphere": {"center", "radius"},
    "box": {"center", "half_extents", "rotation"},
    "capsule": {"a", "b", "radius"},
    "hull": {"points"},
    "mesh": {"file", "vertices", "faces", "solid"},
    "cloud": {"points", "file"},
}


def _fail(source: str | None, fld: str, msg: str):
    where = f"{source}: " if source else ""
    raise ScenarioError(f"{where}{fld}: {msg}")


def _point3(value, source, fld) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        _fail(source, fld, f"expected [x, y, z], got {value!r}")
    if arr.shape != (3,):
        _fail(source, fld, f"expected [x, y, z], got {value!r}")
    if not np.all(np.isfinite(arr)):
        _fail(source, fld, f"must be finite, got {arr.tolist()}")
    return arr


def _number(value, source, fld, *, minimum=None, integer=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        _fail(source, fld, f"expected a number, got {value!r}")
    if integer and int(value) != value:
        _fail(source, fld, f"expected an integer, got {value!r}")
    x = int(value) if integer else float(value)
    if not math.isfinite(x):
        _fail(source, fld, f"must be finite, got {x}")
    if minimum is not None and x < minimum:
        _fail(source, fld, f"must be ≥ {minimum}, got {x}")
    return x


@dataclass(frozen=True)
class Scenario:
    """A planning problem; see the module docstring for the meaning of each field.

    Coordinates are in scenario units (the paper's are unitless; ``units`` records what
    they are, e.g. "cm", for mapping onto a robot). ``obstacles`` may be a
    :class:`opah.obstacles.Scene`, a list of obstacles or dicts, or an (n, 3) array of
    points. Every field is validated here; errors name the field (and the file, when read
    from one).
    """

    start: np.ndarray
    goal: np.ndarray
    obstacles: Scene = field(default_factory=Scene)
    candidates: str | tuple = "rows"
    margin: float = 0.5
    tool_radius: float = 0.0
    shape_box: ShapeBox = PAPER_BOX
    weights: tuple[float, float, float, float] = (0.25, 0.25, 0.25, 0.25)
    normalize: str = "chord"
    samples: int = 10_000
    seed: int = 0
    units: str | None = None
    name: str | None = None
    source: str | None = field(default=None, compare=False, repr=False)

    def __post_init__(self):
        src = self.source
        start = _point3(self.start, src, "start")
        goal = _point3(self.goal, src, "goal")
        if np.linalg.norm(goal - start) <= 1e-12 * max(1.0, np.abs(start).max()):
            _fail(src, "goal", "start and goal coincide: the path goes nowhere")
        set_ = object.__setattr__
        set_(self, "start", start)
        set_(self, "goal", goal)
        set_(self, "obstacles", self._scene(self.obstacles))
        set_(self, "margin", _number(self.margin, src, "margin", minimum=0.0))
        set_(self, "tool_radius", _number(self.tool_radius, src, "tool_radius", minimum=0.0))
        try:
            set_(self, "shape_box", ShapeBox.coerce(self.shape_box))
        except OpahError as exc:
            _fail(src, "shape_box", str(exc).removeprefix("shape_box: "))
        set_(self, "weights", self._weights(self.weights))
        if self.normalize not in NORMALIZE_MODES:
            _fail(src, "normalize", f"expected one of {NORMALIZE_MODES}, got {self.normalize!r}")
        set_(self, "samples", _number(self.samples, src, "samples", minimum=1, integer=True))
        set_(self, "seed", _number(self.seed, src, "seed", minimum=0, integer=True))
        if self.units is not None and not isinstance(self.units, str):
            _fail(src, "units", f"expected a string such as 'cm', got {self.units!r}")
        set_(self, "candidates", self._candidates(self.candidates))
        self.polygons()  # fails now if there are too few point obstacles

    def __reduce__(self):
        # From the fields (validated again on unpickling); the scene pickles its obstacles.
        return (_from_fields, ({f.name: getattr(self, f.name) for f in fields(self)},))

    # -- validation helpers ------------------------------------------------------------
    def _scene(self, obstacles) -> Scene:
        if isinstance(obstacles, Scene):
            return obstacles
        if isinstance(obstacles, np.ndarray):
            obstacles = [Point(p) for p in obstacles]
        if not isinstance(obstacles, Sequence):
            _fail(self.source, "obstacles", "expected a list of obstacles")
        items = []
        for i, ob in enumerate(obstacles):
            try:
                items.append(ob if isinstance(ob, Obstacle) else self._obstacle(ob))
            except OpahError as exc:
                _fail(self.source, f"obstacles[{i}]", str(exc))
        return Scene(items)

    def _obstacle(self, d) -> Obstacle:
        if not isinstance(d, Mapping):
            raise OpahError(f"expected a table with a 'type', got {d!r}")
        d = dict(d)
        kind = d.get("type")
        if kind not in OBSTACLE_KEYS:
            raise OpahError(
                f"type: unknown obstacle type {kind!r}; expected one of {sorted(OBSTACLE_KEYS)}"
            )
        extra = sorted(set(d) - OBSTACLE_KEYS[kind] - {"type"})
        if extra:
            raise OpahError(
                f"{extra[0]}: unknown key for an obstacle of type {kind!r}; expected {sorted(OBSTACLE_KEYS[kind])}"
            )
        if "file" in d and self.source is not None:
            # Mesh and cloud files are relative to the scenario file.
            d["file"] = str((Path(self.source).parent / d["file"]).resolve())
        return Obstacle.from_dict(d)

    def _weights(self, w):
        src = self.source
        if isinstance(w, (str, bytes)) or not isinstance(w, (Sequence, np.ndarray)) or len(w) != 4:
            _fail(
                src, "weights", f"expected 4 numbers (jerk, curvature, distance, length), got {w!r}"
            )
        ws = tuple(_number(v, src, f"weights[{i}]") for i, v in enumerate(w))
        if any(v < 0 for v in ws):
            _fail(src, "weights", f"every weight must be ≥ 0, got {list(ws)}")
        if abs(sum(ws) - 1.0) > 1e-9:
            _fail(src, "weights", f"must sum to 1, got {list(ws)} (sum {sum(ws):.12g})")
        return ws

    def _candidates(self, c):
        if isinstance(c, str):
            if c not in CANDIDATE_MODES:
                _fail(
                    self.source,
                    "candidates",
                    f"expected one of {CANDIDATE_MODES} or [[i, j], ...], got {c!r}",
                )
            return c
        try:
            rows = tuple((int(a), int(b)) for a, b in c)
        except (TypeError, ValueError):
            _fail(self.source, "candidates", f"expected index pairs [[i, j], ...], got {c!r}")
        if not rows:
            _fail(self.source, "candidates", "the list of index pairs is empty")
        return rows

    # -- derived -----------------------------------------------------------------------
    @property
    def waypoints(self) -> np.ndarray:
        """(n, 3) the point obstacles, in listed order: the candidate inner control points."""
        pts = [ob.at for ob in self.obstacles if isinstance(ob, Point)]
        return np.array(pts, dtype=float).reshape(-1, 3)

    def index_pairs(self) -> list[tuple[int, int]]:
        """The (i, j) indices into :attr:`waypoints` of each candidate polygon's P1, P2."""
        n = len(self.waypoints)
        c = self.candidates
        need = {"rows": 2, "pairs": 2, "permutations": 2}
        if isinstance(c, str):
            if n < need[c]:
                _fail(
                    self.source,
                    "obstacles",
                    f"candidates = {c!r} needs at least 2 point obstacles, found {n}",
                )
            if c == "rows":
                if n % 2:
                    _fail(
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
                _fail(
                    self.source,
                    f"candidates[{k}]",
                    f"index out of range for {n} point obstacles: [{i}, {j}]",
                )
        return list(c)

    def polygons(self) -> np.ndarray:
        """(m, 4, 3) the candidate control polygons (start, A, B, goal)."""
        w = self.waypoints
        pairs = self.index_pairs()
        out = np.empty((len(pairs), 4, 3))
        for k, (i, j) in enumerate(pairs):
            out[k] = [self.start, w[i], w[j], self.goal]
        return out

    @property
    def chord(self) -> float:
        """D = ||goal − start||, the length scale of the "chord" normalisation."""
        return float(np.linalg.norm(self.goal - self.start))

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
            "weights": list(self.weights),
            "normalize": self.normalize,
            "samples": self.samples,
            "seed": self.seed,
            "obstacles": [ob.to_dict() for ob in self.obstacles],
        }
        if self.units is not None:
            d["units"] = self.units
        if self.name is not None:
            d["name"] = self.name
        return d

    @classmethod
    def from_dict(cls, d: Mapping, source: str | None = None) -> Scenario:
        if not isinstance(d, Mapping):
            _fail(source, "(top level)", "expected a table of scenario keys")
        unknown = sorted(set(d) - set(KEYS))
        if unknown:
            _fail(source, unknown[0], f"unknown key; expected one of {', '.join(KEYS)}")
        for req in ("start", "goal"):
            if req not in d:
                _fail(source, req, "missing (required)")
        kw = dict(d)
        kw.setdefault("obstacles", [])
        return cls(**kw, source=source)

    @classmethod
    def from_file(cls, path) -> Scenario:
        """Reads a ``.toml`` or ``.json`` scenario; errors name the file and the field."""
        p = Path(path)
        if not p.is_file():
            raise ScenarioError(f"{p}: cannot read the scenario file (no such file)")
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise ScenarioError(f"{p}: cannot read the scenario file ({exc.strerror})") from None
        try:
            if p.suffix.lower() == ".json":
                data = json.loads(text)
            else:
                data = tomllib.loads(text)
        except (json.JSONDecodeError, tomllib.TOMLDecodeError) as exc:
            raise ScenarioError(
                f"{p}: not valid {'JSON' if p.suffix.lower() == '.json' else 'TOML'}: {exc}"
            ) from None
        return cls.from_dict(data, source=str(p))

    def to_file(self, path) -> Path:
        """Writes TOML (``.toml``) or JSON (``.json``), readable by :meth:`from_file`."""
        p = Path(path)
        d = self.to_dict()
        if p.suffix.lower() == ".json":
            p.write_text(json.dumps(d, indent=2) + "\n", encoding="utf-8")
        else:
            import tomli_w

            p.write_text(tomli_w.dumps(d), encoding="utf-8")
        return p

    def summary(self) -> str:
        kinds: dict[str, int] = {}
        for ob in self.obstacles:
            kinds[ob.TYPE] = kinds.get(ob.TYPE, 0) + 1
        obs = ", ".join(f"{n} {k}" for k, n in kinds.items()) or "none"
        cand = (
            self.candidates
            if isinstance(self.candidates, str)
            else f"{len(self.candidates)} explicit"
        )
        lines = [
            f"scenario: {self.name or self.source or '(in memory)'}",
            f"  start {self.start.tolist()}  goal {self.goal.tolist()}  chord D = {self.chord:.6g}"
            + (f" {self.units}" if self.units else ""),
            f"  obstacles: {obs}",
            f"  candidate polygons: {len(self.index_pairs())} ({cand})",
            f"  margin {self.margin:g}, tool radius {self.tool_radius:g}",
            f"  λ box {self.shape_box.as_list()}, {self.samples} (λ, λ*) pairs per polygon, seed {self.seed}",
            f"  weights (jerk, curvature, distance, length) = {list(self.weights)}, normalize = {self.normalize!r}",
        ]
        return "\n".join(lines)


def _from_fields(kw: dict) -> Scenario:
    """Unpickles a Scenario (see Scenario.__reduce__)."""
    return Scenario(**kw)
