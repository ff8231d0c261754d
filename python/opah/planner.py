"""The OPA-H planner (paper Algorithms 1–3, docs/design.md §2): :func:`plan` and its :class:`PlanResult`.

For every candidate polygon, S pairs (λ, λ*) are drawn from the scenario's box. The Rust
core certifies each curve's clearance (paper Algorithm 3: valid iff clearance ≥ margin,
every obstacle counting, the polygon's own inner control points included) and computes the
metrics of the pairs whose two curves are both valid; OP (Eq. 7) ranks them. The best K
pairs by OP_sum are clustered on their feature vectors (Eq. 6); the pairs whose two curves
share a cluster are the pair candidates; the one with the least OP_sum is chosen and its
member with the smaller OP is the optimal path (Eq. 8). Curves are named as in the paper:
polygon k (1-based) gives r_k and its partner r_{k+m}, m the number of polygons.
"""

from __future__ import annotations

import json
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _atomic, clustering
from ._validate import first_non_finite
from .clearance import batch_clearance, clearance
from .curve import Curve, batch_metrics
from .errors import NonFiniteError, OpahError
from .objectives import op_value
from .scenario import Scenario

PAIR_COLUMNS = (
    "polygon",
    "shape",
    "partner_shape",
    "length",
    "partner_length",
    "op",
    "partner_op",
    "op_sum",
    "clearance",
    "partner_clearance",
    "cluster",
    "partner_cluster",
    "is_candidate",
)


def _as_scenario(scenario) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, Path)):
        return Scenario.from_file(scenario)
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    raise OpahError(
        f"scenario: expected a Scenario, a file path or a dict, got {type(scenario).__name__}"
    )


@dataclass(frozen=True)
class Pair:
    """The chosen pair (r_i, r_i*) of one polygon: both curves, their OP and the OP_sum."""

    polygon: int
    curve: Curve
    partner: Curve
    op: float
    partner_op: float
    clearance: float
    partner_clearance: float

    @property
    def op_sum(self) -> float:
        return self.op + self.partner_op

    @property
    def best(self) -> Curve:
        """The member with the smaller OP (Eq. 8)."""
        return self.curve if self.op <= self.partner_op else self.partner

    @property
    def other(self) -> Curve:
        return self.partner if self.op <= self.partner_op else self.curve


@dataclass
class PlanResult:
    """What :func:`plan` found. ``status`` is "ok" or "infeasible" (then ``reason`` says why).

    Attributes:
        best: the optimal curve (:class:`opah.Curve`), None when infeasible.
        pair: the chosen :class:`Pair`.
        candidates: per kept pair (the best K by OP_sum), a dict of arrays: polygon (0-based),
            shape and partner_shape (K, 3), lengths, OPs, op_sum, clearance (certified, in
            scenario units, after the tool radius), cluster ids and ``is_candidate``.
        cbc: per polygon, the classical curve (λ = 0): length, op, clearance, valid.
        linkage: the scipy linkage matrix of the clustered curves (rows 0..K−1 are the
            r_i, K..2K−1 the r_i*), for a dendrogram.
        counts: per polygon, the numbers of valid curves and of valid pairs.
        refinement: with ``refine=True``, the continuous refinement of λ (see
            :func:`opah.refine.refine`), else None.
        timings: seconds per stage.
    """

    status: str
    scenario: Scenario
    reason: str | None = None
    pair: Pair | None = None
    candidates: dict = field(default_factory=dict)
    cbc: dict = field(default_factory=dict)
    linkage: np.ndarray | None = None
    counts: dict = field(default_factory=dict)
    refinement: dict | None = None
    timings: dict = field(default_factory=dict)
    settings: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def best(self) -> Curve | None:
        if self.refinement and self.refinement.get("improved"):
            return self.refinement["curve"]
        return None if self.pair is None else self.pair.best

    @property
    def polygons(self) -> np.ndarray:
        return self.scenario.polygons()

    def curve_name(self, polygon: int, partner: bool = False) -> str:
        """The paper's name of a curve: r_k for polygon k (1-based), r_{k+m} for its partner."""
        m = len(self.scenario.index_pairs())
        return f"r_{polygon + 1 + (m if partner else 0)}"

    def op(self, curve: Curve) -> float:
        """OP of any curve under this scenario's weights and normalisation."""
        return op_value(
            curve.metrics(), self.scenario.weights, self.scenario.chord, self.scenario.normalize
        )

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

    # -- surfaces and motion ----------------------------------------------------------
    def surface(self):
        """The robot-pose ruled surface of the chosen pair (paper Figs. 15, 17, 19)."""
        from .surface import RuledSurface

        self._need_pair()
        return RuledSurface(self.pair.best, self.pair.other)

    def developable_surface(self, samples: int = 64):
        """The best developable partner of the optimal curve (paper Figs. 16, 18, 20).

        One λ of the optimal curve is changed; index and value minimise OP subject to the
        clearance constraint. Returns ``None`` when no such partner is clear.
        """
        from .developable import best_developable_partner

        self._need_pair()
        found = best_developable_partner(
            self.best,
            self.op,
            self.is_clear,
            box=self.scenario.shape_box,
            samples=samples,
            seed=self.scenario.seed,
        )
        return None if found is None else found.surface()

    def _need_pair(self):
        if self.pair is None:
            raise OpahError(f"the plan is {self.status}: {self.reason}")

    def joint_trajectory(
        self, robot=None, placement=None, time_law: str = "trapezoidal", **options
    ):
        """Joint-space motion of a Kinova Gen3 (or ``robot``) along the chosen pair.

        Returns ``(best, partner)``: the :class:`opah.robot.JointTrajectory` of the optimal
        curve and of its pair partner (the paper's Figs. 6, 9, 12 compare the two).
        ``placement`` maps scenario coordinates into the robot base frame; by default the
        placement shipped for a paper example (:func:`opah.robot.placement_for`).
        ``time_law`` is "trapezoidal" or "time_optimal"; ``options`` go to
        :func:`opah.robot.path_motion`. Raises UnreachableError naming the first point the arm
        cannot reach.
        """
        from .robot import path_motion, placement_for

        self._need_pair()
        placement = placement or placement_for(self.scenario)
        best = path_motion(self.best, robot, placement, time_law, **options)
        partner = path_motion(self.pair.other, robot, placement, time_law, **options)
        return best, partner

    # -- tables -----------------------------------------------------------------------
    def to_pandas(self):
        """The candidates table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.DataFrame(self._flat_candidates())

    def _flat_candidates(self) -> dict:
        c = self.candidates
        out = {}
        for k in PAIR_COLUMNS:
            if k not in c:
                continue
            v = np.asarray(c[k])
            if v.ndim == 2:
                for j in range(v.shape[1]):
                    out[f"{k}_{j + 1}"] = v[:, j]
            else:
                out[k] = v
        return out

    def candidates_csv(self) -> str:
        """The candidates table (one row per kept pair) as CSV text."""
        flat = self._flat_candidates()
        names = list(flat)
        lines = [",".join(names)]
        n = len(next(iter(flat.values()))) if flat else 0
        for i in range(n):
            lines.append(",".join(_fmt(flat[k][i]) for k in names))
        return "\n".join(lines) + "\n"

    def write_candidates_csv(self, path) -> Path:
        """Writes the candidates table (one row per kept pair) as CSV (atomically)."""
        return _atomic.write_text(path, self.candidates_csv())

    def write(self, folder) -> tuple[Path, Path]:
        """Writes ``result.json`` and ``candidates.csv`` into ``folder`` together.

        Both are complete before either replaces an earlier file: a failure (a NaN in the
        result, a full disk, Ctrl-C) leaves the previous pair of files as it was.
        """
        out = Path(folder)
        out.mkdir(parents=True, exist_ok=True)
        res, cand = out / "result.json", out / "candidates.csv"
        text = self.to_json()  # raises on a non-finite value before any file is touched
        csv_text = self.candidates_csv()
        with _atomic.replacing() as stage:
            stage(res).write_text(text + "\n", encoding="utf-8")
            stage(cand).write_text(csv_text, encoding="utf-8")
        return res, cand

    # -- JSON ---------------------------------------------------------------------------
    def to_dict(self) -> dict:
        def curve(c: Curve | None):
            return (
                None
                if c is None
                else {"control_points": c.control_points.tolist(), "shape": list(c.shape)}
            )

        pair = None
        if self.pair is not None:
            p = self.pair
            pair = {
                "polygon": p.polygon,
                "curve": curve(p.curve),
                "partner": curve(p.partner),
                "op": p.op,
                "partner_op": p.partner_op,
                "op_sum": p.op_sum,
                "clearance": p.clearance,
                "partner_clearance": p.partner_clearance,
            }
        ref = None
        if self.refinement is not None:
            ref = {k: v for k, v in self.refinement.items() if k != "curve"}
            ref["curve"] = curve(self.refinement.get("curve"))
        return {
            "opah_result": 1,
            "status": self.status,
            "reason": self.reason,
            "best": curve(self.best),
            "pair": pair,
            "candidates": {k: np.asarray(v).tolist() for k, v in self.candidates.items()},
            "cbc": {k: np.asarray(v).tolist() for k, v in self.cbc.items()},
            "linkage": None if self.linkage is None else self.linkage.tolist(),
            "counts": {k: np.asarray(v).tolist() for k, v in self.counts.items()},
            "refinement": ref,
            "timings": self.timings,
            "settings": self.settings,
            "scenario": self.scenario.to_dict(),
        }

    def to_json(self, path=None, indent: int | None = None) -> str:
        """The result as JSON text (and written to ``path`` if given)."""
        d = self.to_dict()
        bad = first_non_finite(d)
        if bad is not None:
            # JSON has no NaN; a NaN in a result is a bug upstream, never written as success.
            where, value = bad
            raise NonFiniteError(f"result: {where} = {value} is not finite; nothing was written")
        text = json.dumps(d, indent=indent, allow_nan=False)
        if path is not None:
            _atomic.write_text(path, text + "\n")
        return text

    @classmethod
    def from_json(cls, text_or_path) -> PlanResult:
        """Reads :meth:`to_json` output (text, or a path to a file).

        A damaged file raises OpahError naming the file and the field (``pair.op``,
        ``candidates.shape[3]``), never a KeyError or TypeError.
        """
        text = str(text_or_path)
        where = "result"
        if not text.lstrip().startswith("{"):
            p = Path(text_or_path)
            where = str(p)
            try:
                raw = p.read_bytes()
            except OSError as exc:
                raise OpahError(f"{p}: cannot read the result file ({exc.strerror})") from None
            try:
                text = raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise OpahError(
                    f"{p}: not a result file (not UTF-8 text: byte 0x{raw[exc.start]:02x} at "
                    f"offset {exc.start})"
                ) from None
        try:
            d = json.loads(text)
        except RecursionError:
            raise OpahError(f"{where}: not a result file (nested too deeply)") from None
        except ValueError as exc:  # JSONDecodeError, or an integer too long to convert
            raise OpahError(f"{where}: not valid JSON ({exc})") from None
        if not isinstance(d, dict) or d.get("opah_result") != 1:
            raise OpahError(f"{where}: not an opah plan result (no 'opah_result': 1 key)")
        return _ResultReader(where).result(cls, d)


class _ResultReader:
    """Reads the dict of :meth:`PlanResult.to_dict` back, checking every field it uses."""

    def __init__(self, where: str):
        self.where = where

    def fail(self, fld: str, msg: str):
        raise OpahError(f"{self.where}: {fld}: {msg}")

    def get(self, d: dict, key: str, fld: str, required: bool = True):
        if not isinstance(d, dict):
            self.fail(fld.rsplit(".", 1)[0], f"expected a table, got {type(d).__name__}")
        if key not in d:
            if required:
                self.fail(fld, "missing")
            return None
        return d[key]

    def number(self, v, fld: str, integer: bool = False):
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float))
            or (integer and not isinstance(v, int))
        ):
            self.fail(fld, f"expected {'an integer' if integer else 'a number'}, got {v!r}")
        if not np.isfinite(v):
            self.fail(fld, f"must be finite, got {v}")
        return v

    def array(self, v, fld: str, *, ndim=None, cols=None, rows=None, kind="iuf") -> np.ndarray:
        try:
            a = np.asarray(v)
        except (ValueError, TypeError):
            self.fail(fld, "expected a regular array of numbers")
        if a.dtype.kind not in kind or (a.size == 0 and ndim not in (None, 1) and a.ndim != ndim):
            if not (a.size == 0 and "f" in kind):
                self.fail(fld, f"expected an array of numbers, got {str(v)[:60]}")
            a = a.astype(float)
        if a.dtype.kind == "b" and "b" not in kind:
            self.fail(fld, "expected numbers, got true/false")
        if ndim is not None and a.ndim != ndim:
            self.fail(fld, f"expected a {ndim}-D array, got shape {a.shape}")
        if cols is not None and (a.ndim < 2 or a.shape[1] != cols):
            self.fail(fld, f"expected {cols} columns, got shape {a.shape}")
        if rows is not None and len(a) != rows:
            self.fail(fld, f"expected {rows} rows, got {len(a)}")
        if a.dtype.kind == "f":
            bad = first_non_finite(a, fld)
            if bad is not None:
                self.fail(bad[0], f"must be finite, got {bad[1]}")
        return a

    def curve(self, c, fld: str) -> Curve | None:
        if c is None:
            return None
        cp = self.array(
            self.get(c, "control_points", f"{fld}.control_points"), f"{fld}.control_points"
        )
        sh = self.array(self.get(c, "shape", f"{fld}.shape"), f"{fld}.shape", ndim=1, rows=3)
        try:
            return Curve(cp, sh, domain="any")
        except OpahError as exc:
            self.fail(fld, str(exc))

    def table(self, t, fld: str, spec: dict, rows=None) -> dict:
        if t is None:
            return {}
        if not isinstance(t, dict):
            self.fail(fld, f"expected a table, got {type(t).__name__}")
        out = {}
        for k, v in t.items():
            kind, ndim, cols = spec.get(k, ("iufb", None, None))
            out[k] = self.array(v, f"{fld}.{k}", ndim=ndim, cols=cols, kind=kind)
            if rows is None:
                rows = len(out[k])
            elif len(out[k]) != rows:
                self.fail(
                    f"{fld}.{k}", f"expected {rows} rows like the other columns, got {len(out[k])}"
                )
        return out

    def result(self, cls, d: dict) -> PlanResult:
        status = self.get(d, "status", "status")
        if status not in ("ok", "infeasible"):
            self.fail("status", f'expected "ok" or "infeasible", got {status!r}')
        reason = self.get(d, "reason", "reason", required=False)
        if reason is not None and not isinstance(reason, str):
            self.fail("reason", f"expected text, got {reason!r}")
        sd = self.get(d, "scenario", "scenario")
        if not isinstance(sd, dict):
            self.fail("scenario", f"expected a table, got {type(sd).__name__}")
        try:
            scenario = Scenario.from_dict(sd, source=f"{self.where}: scenario")
        except OpahError as exc:
            raise OpahError(str(exc)) from None
        m = len(scenario.index_pairs())
        pair = None
        p = self.get(d, "pair", "pair", required=False)
        if p:
            polygon = self.number(self.get(p, "polygon", "pair.polygon"), "pair.polygon", True)
            if not 0 <= polygon < m:
                self.fail("pair.polygon", f"expected a polygon index in [0, {m}), got {polygon}")
            nums = {
                k: self.number(self.get(p, k, f"pair.{k}"), f"pair.{k}")
                for k in ("op", "partner_op", "clearance", "partner_clearance")
            }
            pair = Pair(
                polygon,
                self.curve(self.get(p, "curve", "pair.curve"), "pair.curve"),
                self.curve(self.get(p, "partner", "pair.partner"), "pair.partner"),
                nums["op"],
                nums["partner_op"],
                nums["clearance"],
                nums["partner_clearance"],
            )
            if pair.curve is None or pair.partner is None:
                self.fail("pair", "both curves of the pair are needed")
        elif status == "ok":
            self.fail("pair", 'missing (a result with status "ok" has a chosen pair)')
        ref = self.get(d, "refinement", "refinement", required=False)
        if ref is not None:
            if not isinstance(ref, dict):
                self.fail("refinement", f"expected a table, got {type(ref).__name__}")
            ref = dict(ref)
            ref["curve"] = self.curve(ref.get("curve"), "refinement.curve")
            for k in ("op", "length", "clearance"):
                if k in ref:
                    self.number(ref[k], f"refinement.{k}")
            if "shape" in ref:
                self.array(ref["shape"], "refinement.shape", ndim=1, rows=3)
        spec = {
            "shape": ("iuf", 2, 3),
            "partner_shape": ("iuf", 2, 3),
            "is_candidate": ("b", 1, None),
            "polygon": ("iu", 1, None),
            "cluster": ("iu", 1, None),
            "partner_cluster": ("iu", 1, None),
        }
        candidates = self.table(self.get(d, "candidates", "candidates", False), "candidates", spec)
        if "polygon" in candidates and len(candidates["polygon"]):
            bad = (candidates["polygon"] < 0) | (candidates["polygon"] >= m)
            if bad.any():
                i = int(np.flatnonzero(bad)[0])
                self.fail(f"candidates.polygon[{i}]", f"expected an index in [0, {m})")
        cbc_spec = {"valid": ("b", 1, None), "polygon": ("iu", 1, None)}
        cbc = self.table(
            self.get(d, "cbc", "cbc", False), "cbc", cbc_spec, rows=m if d.get("cbc") else None
        )
        counts = self.table(
            self.get(d, "counts", "counts", False),
            "counts",
            {},
            rows=m if d.get("counts") else None,
        )
        link = self.get(d, "linkage", "linkage", required=False)
        if link is not None:
            link = self.array(link, "linkage", ndim=2, cols=4).astype(float)
        timings = self.get(d, "timings", "timings", required=False) or {}
        settings = self.get(d, "settings", "settings", required=False) or {}
        for fld, v in (("timings", timings), ("settings", settings)):
            if not isinstance(v, dict):
                self.fail(fld, f"expected a table, got {type(v).__name__}")
        return cls(
            status=status,
            scenario=scenario,
            reason=reason,
            pair=pair,
            candidates=candidates,
            cbc=cbc,
            linkage=link,
            counts=counts,
            refinement=ref,
            timings=timings,
            settings=settings,
        )


def _fmt(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def _diagnose(sc: Scenario, polys: np.ndarray, shapes_of, per_polygon: int = 64) -> str:
    """Which obstacle blocked most often, and on which polygon, from a subsample."""
    blocked: Counter = Counter()
    for k, p in enumerate(polys):
        for lam in shapes_of(k)[:per_polygon]:
            c = clearance(Curve(p, lam, domain="any"), sc.obstacles, sc.tool_radius)
            if c.distance < sc.margin and c.obstacle_index is not None:
                blocked[(k, c.obstacle_index)] += 1
    if not blocked:
        return "no pair of curves cleared every obstacle"
    (k, ob), n = blocked.most_common(1)[0]
    by_ob = Counter()
    for (_, o), v in blocked.items():
        by_ob[o] += v
    ob_all, n_all = by_ob.most_common(1)[0]
    return (
        f"no pair of curves cleared every obstacle by the margin {sc.margin:g}: obstacle "
        f"{ob_all} ({sc.obstacles[ob_all].TYPE}) blocked most often ({n_all} of the sampled "
        f"curves), polygon {k + 1} most often against obstacle {ob} ({n})"
    )


def plan(
    scenario,
    samples: int | None = None,
    seed: int | None = None,
    refine: bool = False,
    progress: Callable[[int, int], None] | None = None,
    *,
    keep: int = 1000,
    clusters: int | None = None,
    distance: float | None = None,
    method: str = "ward",
    sampling: str = "uniform",
) -> PlanResult:
    """Plans the optimal path of a scenario with OPA-H (docs/design.md §2).

    Args:
        scenario: a :class:`Scenario`, a path to a TOML/JSON scenario, or a dict.
        samples: (λ, λ*) pairs per polygon (default: the scenario's).
        seed: overrides the scenario's seed. Draws depend only on the seed and the polygon
            index, never on the thread count.
        refine: continuous refinement of the optimal λ with scipy (see :mod:`opah.refine`).
        progress: called as ``progress(done, total)`` after each polygon.
        keep: the best K valid pairs by OP_sum that are clustered (clustering is O(K²)).
        clusters: the cut, as a number of clusters (default √K, see
            :func:`opah.clustering.default_clusters`); or ``distance``, a linkage height.
        method: the linkage method (Ward by default).
        sampling: "uniform" (i.i.d.) or "sobol" (scrambled low-discrepancy) draws of λ.

    Returns:
        A :class:`PlanResult`. A scenario in which no pair of curves clears the obstacles is
        a result with status "infeasible", not an exception.
    """
    t_start = time.perf_counter()
    sc = _as_scenario(scenario)
    if samples is not None:
        sc = sc.replace(samples=samples)
    if seed is not None:
        sc = sc.replace(seed=seed)
    if int(keep) < 1:
        raise OpahError(f"keep: must be ≥ 1, got {keep}")
    polys = sc.polygons()
    m, S = len(polys), sc.samples
    seeds = np.random.SeedSequence(sc.seed).spawn(m)
    timings = {"sampling": 0.0, "clearance": 0.0, "metrics": 0.0}

    def shapes_of(k: int) -> np.ndarray:
        rng = np.random.default_rng(seeds[k])
        return sc.shape_box.sample(2 * S, rng, sampling)

    w, D, norm = sc.weights, sc.chord, sc.normalize
    scale = np.array([D**-2, D**2, 1.0 / D, 1.0 / D]) if norm == "chord" else np.ones(4)
    parts = []  # (polygon, valid pair indices, shapes (2S, 3), OP lower bounds (n, 2))
    counts = {"valid_curves": np.zeros(m, int), "valid_pairs": np.zeros(m, int)}
    for k, p in enumerate(polys):
        t0 = time.perf_counter()
        shapes = shapes_of(k)
        t1 = time.perf_counter()
        clear = batch_clearance(p, shapes, sc.obstacles, sc.tool_radius, sc.margin, domain="any")
        t2 = time.perf_counter()
        valid = clear >= sc.margin
        both = np.flatnonzero(valid[:S] & valid[S:])
        counts["valid_curves"][k] = int(valid.sum())
        counts["valid_pairs"][k] = len(both)
        if len(both):
            lb = np.stack(
                [
                    _op_lower_bound(p, shapes[both], w, scale),
                    _op_lower_bound(p, shapes[S + both], w, scale),
                ],
                axis=1,
            )
            parts.append((k, both, shapes, lb))
        timings["sampling"] += t1 - t0
        timings["clearance"] += t2 - t1
        if progress is not None:
            progress(k + 1, m)

    settings = {
        "samples": S,
        "seed": sc.seed,
        "keep": int(keep),
        "clusters": clusters,
        "distance": distance,
        "method": method,
        "sampling": sampling,
        "curves": 2 * S * m,
    }
    cbc = _cbc_table(sc, polys)
    result = PlanResult(
        "infeasible", sc, cbc=cbc, counts=counts, timings=timings, settings=settings
    )
    if not parts:
        result.reason = _diagnose(sc, polys, shapes_of)
        timings["total"] = time.perf_counter() - t_start
        return result

    t4 = time.perf_counter()
    # Rank the valid pairs by OP_sum and keep the best K. Metrics cost most, so pairs are
    # evaluated in the order of a certified lower bound of OP_sum (jerk is exact and cheap,
    # length and distance are bounded below by the polygon), and evaluation stops once the
    # K-th best OP_sum found is below every remaining bound: the same best K as evaluating all.
    poly_id = np.concatenate([np.full(len(b), k) for k, b, *_ in parts])
    sample_id = np.concatenate([b for _, b, *_ in parts])
    shape_a_all = np.concatenate([sh[b] for _, b, sh, _ in parts])
    shape_b_all = np.concatenate([sh[S + b] for _, b, sh, _ in parts])
    lb_sum = np.concatenate([lb.sum(axis=1) for *_, lb in parts])
    by_bound = np.argsort(lb_sum, kind="stable")
    n_pairs = len(by_bound)
    K = int(keep)
    evaluated = np.zeros(0, dtype=np.int64)
    cols = {
        n: []
        for n in (
            "op_a",
            "op_b",
            "mean_curvature_a",
            "mean_curvature_b",
            "mean_abs_torsion_a",
            "mean_abs_torsion_b",
            "length_a",
            "length_b",
        )
    }
    done, chunk = 0, max(4 * K, 20_000)
    while done < n_pairs:
        idx = by_bound[done : done + chunk]
        done += len(idx)
        chunk *= 2
        res = {n: np.empty(len(idx)) for n in cols}
        for k in np.unique(poly_id[idx]):
            sel = np.flatnonzero(poly_id[idx] == k)
            for side, shapes_all in (("a", shape_a_all), ("b", shape_b_all)):
                met = batch_metrics(polys[k], shapes_all[idx[sel]], domain="any")
                res[f"op_{side}"][sel] = op_value(met, w, D, norm)
                for n in ("mean_curvature", "mean_abs_torsion", "length"):
                    res[f"{n}_{side}"][sel] = met[n]
        evaluated = np.concatenate([evaluated, idx])
        for n in cols:
            cols[n].append(res[n])
        if len(evaluated) >= K and done < n_pairs:
            op_sum_so_far = np.concatenate(cols["op_a"]) + np.concatenate(cols["op_b"])
            kth = np.partition(op_sum_so_far, K - 1)[K - 1]
            if kth < lb_sum[by_bound[done]]:
                break
    cols = {n: np.concatenate(v) for n, v in cols.items()}
    op_sum_e = cols["op_a"] + cols["op_b"]
    # Ties broken by the pair's index, as a stable sort over all pairs would.
    top = np.lexsort((evaluated, op_sum_e))[:K]
    order = evaluated[top]
    timings["metrics"] = time.perf_counter() - t4
    settings["evaluated_pairs"] = len(evaluated)
    op_a, op_b = cols["op_a"][top], cols["op_b"][top]
    shape_a, shape_b = shape_a_all[order], shape_b_all[order]
    kept_poly = poly_id[order]
    feats = {
        side: {
            n: cols[f"{n}_{side}"][top] for n in ("mean_curvature", "mean_abs_torsion", "length")
        }
        for side in ("a", "b")
    }

    # Certified clearance of the kept curves (the batch pass above stopped at the margin).
    clear_a = np.empty(len(order))
    clear_b = np.empty(len(order))
    for k in np.unique(kept_poly):
        sel = kept_poly == k
        clear_a[sel] = batch_clearance(
            polys[k], shape_a[sel], sc.obstacles, sc.tool_radius, domain="any"
        )
        clear_b[sel] = batch_clearance(
            polys[k], shape_b[sel], sc.obstacles, sc.tool_radius, domain="any"
        )
    t5 = time.perf_counter()
    timings["ranking"] = t5 - t4

    if len(order) == 1:
        # A single valid pair: nothing to cluster, the pair is its own cluster.
        la = lb = np.array([1])
        link = np.array([[0.0, 1.0, 0.0, 2.0]])
    else:
        la, lb, link = clustering.pair_clusters(
            feats["a"], feats["b"], method=method, clusters=clusters, distance=distance
        )
    timings["clustering"] = time.perf_counter() - t5
    is_cand = la == lb
    result.candidates = {
        "polygon": kept_poly,
        "sample": sample_id[order],
        "shape": shape_a,
        "partner_shape": shape_b,
        "length": feats["a"]["length"],
        "partner_length": feats["b"]["length"],
        "op": op_a,
        "partner_op": op_b,
        "op_sum": op_a + op_b,
        "clearance": clear_a,
        "partner_clearance": clear_b,
        "cluster": la,
        "partner_cluster": lb,
        "is_candidate": is_cand,
    }
    result.linkage = link
    if not is_cand.any():
        result.reason = (
            f"none of the {len(order)} best valid pairs has both curves in one cluster at the cut; "
            "use fewer clusters (--clusters) or a larger distance"
        )
        timings["total"] = time.perf_counter() - t_start
        return result
    i = int(np.flatnonzero(is_cand)[0])  # rows are sorted by OP_sum: the first candidate wins
    k = int(kept_poly[i])
    result.pair = Pair(
        polygon=k,
        curve=Curve(polys[k], shape_a[i], domain="any"),
        partner=Curve(polys[k], shape_b[i], domain="any"),
        op=float(op_a[i]),
        partner_op=float(op_b[i]),
        clearance=float(clear_a[i]),
        partner_clearance=float(clear_b[i]),
    )
    result.status = "ok"
    if refine:
        from .refine import refine as refine_fn

        t6 = time.perf_counter()
        result.refinement = refine_fn(result)
        timings["refinement"] = time.perf_counter() - t6
    timings["total"] = time.perf_counter() - t_start
    return result


def _op_lower_bound(p: np.ndarray, shapes: np.ndarray, weights, scale: np.ndarray) -> np.ndarray:
    """(n,) a certified lower bound of OP for curves on polygon ``p``.

    O_J is exact (the quadratic form [1, λ] M [1, λ]); O_κ ≥ 0; L ≥ ||P3 − P0||; and by the
    triangle inequality Σ_i ||r − P_i|| ≥ ||P3 − P0|| + ||P2 − P1|| pointwise, so O_d is at
    least that. A relative 1e-6 is taken off to cover rounding and quadrature error.
    """
    M = Curve(p, (0.0, 0.0, 0.0)).jerk_matrix()
    x = np.concatenate([np.ones((len(shapes), 1)), shapes], axis=1)
    jerk = np.einsum("ni,ij,nj->n", x, M, x)
    chord = float(np.linalg.norm(p[3] - p[0]))
    inner = float(np.linalg.norm(p[2] - p[1]))
    w = np.asarray(weights, dtype=float) * scale
    bound = w[0] * jerk + w[2] * (chord + inner) + w[3] * chord
    return bound * (1.0 - 1e-6)


def _cbc_table(sc: Scenario, polys: np.ndarray) -> dict:
    """Length, OP, certified clearance and validity of every polygon's classical curve."""
    zero = np.zeros((1, 3))
    rows = {"polygon": [], "length": [], "op": [], "clearance": [], "valid": []}
    for k, p in enumerate(polys):
        met = batch_metrics(p, zero, domain="any")
        cl = float(batch_clearance(p, zero, sc.obstacles, sc.tool_radius, domain="any")[0])
        # Validity from the margin pass: a clearance within the tolerance of the margin fails.
        ok = batch_clearance(p, zero, sc.obstacles, sc.tool_radius, sc.margin, domain="any")[0]
        rows["polygon"].append(k)
        rows["length"].append(float(met["length"][0]))
        rows["op"].append(float(op_value(met, sc.weights, sc.chord, sc.normalize)[0]))
        rows["clearance"].append(cl)
        rows["valid"].append(bool(ok >= sc.margin))
    return {k: np.asarray(v) for k, v in rows.items()}
