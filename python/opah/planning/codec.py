"""PlanResult ⇄ JSON (format ``"opah_result": 1``)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import _atomic
from ..curve import Curve
from ..errors import OpahError
from ..scenario import Scenario
from .candidates import Candidates
from .pair import Pair
from .refinement import Refinement


def _curve(c: Curve | None):
    return (
        None if c is None else {"control_points": c.control_points.tolist(), "shape": list(c.shape)}
    )


def _read_curve(c):
    return None if c is None else Curve(c["control_points"], c["shape"], domain="any")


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
    }


def to_json(r, path=None, indent: int | None = None) -> str:
    text = json.dumps(to_dict(r), indent=indent, allow_nan=False)
    if path is not None:
        _atomic.write_text(path, text + "\n")
    return text


def from_json(text_or_path):
    from .result import PlanResult

    text = str(text_or_path)
    if not text.lstrip().startswith("{"):
        p = Path(text_or_path)
        try:
            text = p.read_text(encoding="utf-8")
        except OSError as exc:
            raise OpahError(f"{p}: cannot read the result file ({exc.strerror})") from None
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise OpahError(f"result: not valid JSON ({exc})") from None
    if not isinstance(d, dict) or d.get("opah_result") != 1:
        raise OpahError("result: not an opah plan result (no 'opah_result' key)")
    scenario = Scenario.from_dict(d["scenario"])
    pair = None
    if d.get("pair"):
        p = d["pair"]
        pair = Pair(
            p["polygon"],
            _read_curve(p["curve"]),
            _read_curve(p["partner"]),
            p["op"],
            p["partner_op"],
            p["clearance"],
            p["partner_clearance"],
        )
    ref = d.get("refinement")
    if ref is not None:
        ref = dict(ref)
        ref["curve"] = _read_curve(ref.get("curve"))
        ref = Refinement.from_mapping(ref)
    return PlanResult(
        status=d["status"],
        scenario=scenario,
        reason=d.get("reason"),
        pair=pair,
        candidates=Candidates.from_mapping(d.get("candidates", {})),
        cbc={k: np.asarray(v) for k, v in d.get("cbc", {}).items()},
        linkage=None if d.get("linkage") is None else np.asarray(d["linkage"], dtype=float),
        counts={k: np.asarray(v) for k, v in d.get("counts", {}).items()},
        refinement=ref,
        timings=d.get("timings", {}),
        settings=d.get("settings", {}),
    )
