"""PlanResult ⇄ JSON (format ``"opah_result": 1``).

This module knows the file format only: :func:`to_dict` reads a result's attributes and
:func:`read` returns the keyword arguments of :class:`~opah.planning.result.PlanResult`, so
the result class imports this module and not the other way round.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

from .. import _atomic
from .._reader import FieldReader, read_text_file, show_number
from .._validate import first_non_finite
from ..control_region import region_of
from ..curve.bezier import Curve
from ..curve.path import Path as CurvePath
from ..errors import NonFiniteError, OpahError
from ..scenario import Scenario
from ..scene.clearance import batch_clearance, check_obstacles, clearance
from .pair import Pair


def _curve(c: Curve | None):
    return (
        None if c is None else {"control_points": c.control_points.tolist(), "shape": list(c.shape)}
    )


def to_dict(r) -> dict:
    pair = None
    if r.pair is not None:
        p = r.pair
        pair = {
            "polygon": p.polygon,
            "curve": _curve(p.curve),
            "partner": _curve(p.partner),
            "op": p.op,
            "partner_op": p.partner_op,
            "op_sum": p.op_sum,
            "clearance": p.clearance,
            "partner_clearance": p.partner_clearance,
        }
    return {
        "opah_result": 1,
        "status": r.status,
        "reason": r.reason,
        "best": _curve(r.best),
        "pair": pair,
        "candidates": {k: np.asarray(v).tolist() for k, v in r.candidates.items()},
        "cbc": {k: np.asarray(v).tolist() for k, v in r.cbc.items()},
        "linkage": None if r.linkage is None else r.linkage.tolist(),
        "counts": {k: np.asarray(v).tolist() for k, v in r.counts.items()},
        "refinement": None if r.refinement is None else r.refinement.to_dict(),
        "timings": r.timings,
        "settings": r.settings,
        "scenario": r.scenario.to_dict(),
        "path": None if r.route_path is None else r.route_path.to_dict(),
    }


def to_json(r, path=None, indent: int | None = None) -> str:
    d = to_dict(r)
    bad = first_non_finite(d)
    if bad is not None:
        # JSON has no NaN; a NaN in a result is a bug upstream, never written as success.
        where, value = bad
        raise NonFiniteError(f"result: {where} = {value} is not finite; nothing was written")
    text = json.dumps(d, indent=indent, allow_nan=False)
    if path is not None:
        _atomic.write_text(path, text + "\n")
    return text


def read(text_or_path) -> dict:
    """The PlanResult fields (keyword arguments) of :func:`to_json` output (text, or a path).

    A damaged file raises OpahError naming the file and the field (``pair.op``,
    ``candidates.shape[3]``), never a KeyError or TypeError.
    """
    if not isinstance(text_or_path, (str, os.PathLike)):
        raise OpahError(
            f"text_or_path: expected JSON text or a file path, got {type(text_or_path).__name__}"
        )
    text = str(text_or_path)
    where = "result"
    # JSON text starts with an object or an array ("[]" is a wrong result, not a file name).
    if not (isinstance(text_or_path, str) and text.lstrip()[:1] in ("{", "[")):
        where = str(Path(text_or_path))
        text = read_text_file(text_or_path, "result")
    try:
        d = json.loads(text)
    except RecursionError:
        raise OpahError(f"{where}: not a result file (nested too deeply)") from None
    except ValueError as exc:  # JSONDecodeError, or an integer too long to convert
        raise OpahError(f"{where}: not valid JSON ({exc})") from None
    if not isinstance(d, dict) or d.get("opah_result") != 1:
        raise OpahError(f"{where}: not an opah plan result (no 'opah_result': 1 key)")
    return _ResultReader(where).fields(d)


class _ResultReader(FieldReader):
    """Reads the dict of :meth:`PlanResult.to_dict` back, checking every field it uses as
    strictly as a scenario: λ inside the scenario's shape box, the pair's curves on their
    polygon with their own OP and certified clearance, the stored best curve the pair's."""

    def route_path(self, rp, scenario: Scenario) -> CurvePath | None:
        """The route stage's path, checked as strictly as a pair: from the scenario's start to
        its goal, every segment's certified clearance keeping the margin."""
        if rp is None:
            return None
        try:
            path = CurvePath.from_dict(rp)
        except OpahError as exc:
            self.fail("path", str(exc).removeprefix("path."))
        ends = path.via_points[[0, -1]]
        if not (np.array_equal(ends[0], scenario.start) and np.array_equal(ends[1], scenario.goal)):
            self.fail("path", "does not run from the scenario's start to its goal")
        cert = clearance(path, scenario.obstacles, scenario.tool_radius)
        if not cert.is_valid(scenario.margin):
            self.fail(
                f"path.segments[{cert.segment}]",
                f"its certified clearance {cert.lower_bound:.6g} is below the margin "
                f"{scenario.margin:g}",
            )
        return path

    def best(self, d: dict, pair: Pair | None, ref: dict | None, path=None) -> None:
        """The stored ``best`` (derived on reading) must be what the pair and refinement give
        (for a route-stage result: its only segment, or nothing)."""
        stored = self.curve(self.get(d, "best", "best", required=False), "best")
        if ref is not None and ref.get("improved"):
            want = ref.get("curve")
        elif pair is None and path is not None:
            want = path.segments[0] if len(path) == 1 else None
        else:
            want = None if pair is None else pair.best
        if stored is None and want is None:
            return
        if (
            stored is None
            or want is None
            or not np.array_equal(stored.control_points, want.control_points)
            or not np.array_equal(stored.shape, want.shape)
        ):
            self.fail("best", "is not the chosen pair's (or the refinement's) optimal curve")

    def curve(self, c, fld: str, scenario: Scenario | None = None, polygon=None) -> Curve | None:
        """A stored curve; with a scenario its λ must lie in the scenario's shape box and,
        with a polygon index, its control points must be that polygon's."""
        if c is None:
            return None
        cp = self.array(
            self.get(c, "control_points", f"{fld}.control_points"), f"{fld}.control_points"
        )
        sh = self.array(self.get(c, "shape", f"{fld}.shape"), f"{fld}.shape", ndim=1, rows=3)
        if np.iscomplexobj(sh) or np.iscomplexobj(cp):  # pragma: no cover - JSON has none
            self.fail(fld, "expected real numbers")
        try:
            curve = Curve(cp, sh, domain="any")
        except OpahError as exc:
            self.fail(fld, str(exc))
        if scenario is not None:
            lo, hi = np.array(scenario.shape_box.low), np.array(scenario.shape_box.high)
            out = np.flatnonzero((sh < lo) | (sh > hi))
            if len(out):
                k = int(out[0])
                self.fail(
                    f"{fld}.shape[{k}]",
                    f"λ{k + 1} = {float(sh[k])!r} is outside the scenario's shape_box "
                    f"[{lo[k]:g}, {hi[k]:g}]",
                )
        if polygon is not None and scenario is not None and scenario.candidates == "free":
            self.free_polygon(cp, scenario, fld)
        elif polygon is not None:
            want = scenario.polygons()[polygon] if scenario is not None else None
            if want is not None and (
                cp.shape != want.shape or not np.allclose(cp, want, rtol=1e-12, atol=0.0)
            ):
                self.fail(
                    f"{fld}.control_points",
                    f"not the control points of the scenario's polygon {polygon}",
                )
        return curve

    def inner_points(self, candidates: dict, scenario: Scenario) -> None:
        """A free result's table has both A and B (``a``, ``b``) or neither (a file written
        before the columns were), in the control region; the paper's families have neither."""
        have = [k for k in ("a", "b") if k in candidates]
        if scenario.candidates != "free":
            if have:
                self.fail(f"candidates.{have[0]}", "only a free result's table has A and B")
            return
        if len(have) == 1:
            missing = "b" if have == ["a"] else "a"
            self.fail(f"candidates.{missing}", "missing (a free result's table has A and B)")
        lo, hi = region_of(scenario).bounds()
        slack = 1e-12 * float(np.max(hi - lo))
        for k in have:
            pts = np.asarray(candidates[k], dtype=float)
            out = np.flatnonzero(((pts < lo - slack) | (pts > hi + slack)).any(axis=1))
            if len(out):
                i = int(out[0])
                self.fail(f"candidates.{k}[{i}]", "outside the scenario's control region")

    def free_polygon(self, cp: np.ndarray, scenario: Scenario, fld: str) -> None:
        """A free polygon's ends are the scenario's start and goal, its A and B in the
        scenario's control region (to 1e-12 of the region's size)."""
        sc = scenario
        if cp.shape != (4, 3) or not (
            np.array_equal(cp[0], sc.start) and np.array_equal(cp[3], sc.goal)
        ):
            self.fail(f"{fld}.control_points", "does not run from the scenario's start to its goal")
        lo, hi = region_of(sc).bounds()
        slack = 1e-12 * float(np.max(hi - lo))
        if np.any(cp[1:3] < lo - slack) or np.any(cp[1:3] > hi + slack):
            self.fail(
                f"{fld}.control_points",
                f"its inner points lie outside the control region ({region_of(sc).describe()})",
            )

    def clear(self, curve: Curve, partner: Curve, scenario: Scenario) -> None:
        """Both curves of a chosen pair keep the scenario's margin (paper Algorithm 3)."""
        sc = scenario
        for fld, c in (("pair.curve", curve), ("pair.partner", partner)):
            shape = np.array([c.shape])
            cp = c.control_points
            if not check_obstacles(
                cp, shape, sc.obstacles, sc.margin, sc.tool_radius, domain="any"
            )[0]:
                self.fail(fld, f"does not keep the scenario's margin {sc.margin:g}")

    def consistent(self, curve: Curve, scenario: Scenario, fld: str, op, clearance) -> None:
        """The stored OP and certified clearance must be this curve's (recomputed here)."""
        sc = scenario
        true_op = float(sc.objective.op(curve.metrics(), curve.control_points, curve.shape))
        if not math.isclose(op, true_op, rel_tol=1e-9, abs_tol=1e-12):
            self.fail(f"{fld}op", f"{op!r} is not the OP of its curve ({true_op!r})")
        cp = curve.control_points
        shape = np.array([curve.shape])
        true_c = float(batch_clearance(cp, shape, sc.obstacles, sc.tool_radius, domain="any")[0])
        size = float(np.ptp(cp, axis=0).max())
        # The certificate's tolerance is 1e-9 × the polygon's size; an edit is far larger.
        if not math.isclose(clearance, true_c, rel_tol=1e-9, abs_tol=1e-6 * size):
            self.fail(
                f"{fld}clearance",
                f"{clearance!r} is not the certified clearance of its curve ({true_c!r})",
            )

    def record(self, d: dict, fld: str) -> dict:
        """``timings`` or ``settings``: a table, or nothing (null or left out) read as {}."""
        v = self.get(d, fld, fld, required=False)
        if v is None:
            return {}
        if not isinstance(v, dict):  # [] or 0 too: a falsy value is not an empty table
            self.fail(fld, f"expected a table, got {type(v).__name__}")
        return v

    def table(self, t, fld: str, spec: dict, rows=None) -> dict:
        """A table of columns of one length (``rows`` if given); ``spec`` gives a column's
        dtype kinds, dimensions and columns; any other column is numbers (only a column the
        spec names may be true/false)."""
        if t is None:
            return {}
        if not isinstance(t, dict):
            self.fail(fld, f"expected a table, got {type(t).__name__}")
        out = {}
        for k, v in t.items():
            kind, ndim, cols = spec.get(k, ("iuf", None, None))
            out[k] = self.array(v, f"{fld}.{k}", ndim=ndim, cols=cols, kind=kind)
            if out[k].ndim == 0:
                self.fail(f"{fld}.{k}", f"expected a column (a list), got {v!r}")
            if rows is None:
                rows = len(out[k])
            elif len(out[k]) != rows:
                self.fail(
                    f"{fld}.{k}", f"expected {rows} rows like the other columns, got {len(out[k])}"
                )
        return out

    def fields(self, d: dict) -> dict:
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
            polygon = self.number(
                self.get(p, "polygon", "pair.polygon"), "pair.polygon", integer=True
            )
            if not 0 <= polygon < m:
                self.fail(
                    "pair.polygon",
                    f"expected a polygon index in [0, {m}), got {show_number(polygon)}",
                )
            nums = {
                k: self.number(self.get(p, k, f"pair.{k}"), f"pair.{k}")
                for k in ("op", "partner_op", "clearance", "partner_clearance")
            }
            curve = self.curve(self.get(p, "curve", "pair.curve"), "pair.curve", scenario, polygon)
            partner = self.curve(
                self.get(p, "partner", "pair.partner"), "pair.partner", scenario, polygon
            )
            if curve is None or partner is None:
                self.fail("pair", "both curves of the pair are needed")
            self.consistent(curve, scenario, "pair.", nums["op"], nums["clearance"])
            self.consistent(
                partner, scenario, "pair.partner_", nums["partner_op"], nums["partner_clearance"]
            )
            if status == "ok":
                self.clear(curve, partner, scenario)
            pair = Pair(
                polygon,
                curve,
                partner,
                nums["op"],
                nums["partner_op"],
                nums["clearance"],
                nums["partner_clearance"],
            )
        route_path = self.route_path(self.get(d, "path", "path", required=False), scenario)
        if pair is None and route_path is None and status == "ok":
            self.fail("pair", 'missing (a result with status "ok" has a chosen pair or a path)')
        ref = self.get(d, "refinement", "refinement", required=False)
        if ref is not None:
            if not isinstance(ref, dict):
                self.fail("refinement", f"expected a table, got {type(ref).__name__}")
            ref = dict(ref)
            ref["curve"] = self.curve(
                ref.get("curve"), "refinement.curve", scenario, pair and pair.polygon
            )
            if "improved" in ref:
                self.flag(ref["improved"], "refinement.improved")
            for k in ("op", "length", "clearance"):
                if k in ref:
                    self.number(ref[k], f"refinement.{k}")
            if "shape" in ref:
                self.array(ref["shape"], "refinement.shape", ndim=1, rows=3)
        spec = {
            "a": ("iuf", 2, 3),
            "b": ("iuf", 2, 3),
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
        self.inner_points(candidates, scenario)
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
        timings = self.record(d, "timings")
        settings = self.record(d, "settings")
        arm = settings.get("arm_clearance")
        if arm is not None and not isinstance(arm, dict):  # the arm stage's record
            self.fail("settings.arm_clearance", f"expected a table, got {type(arm).__name__}")
        self.best(d, pair, ref, route_path)
        return dict(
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
            route_path=route_path,
        )
