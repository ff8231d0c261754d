"""The classical curve (λ = 0) of every polygon: the CBC the paper compares against."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator, Mapping

import numpy as np

from .. import _core
from ..curve.bezier import METRICS
from ..objectives import SOURCES

#: The table's columns, in order.
COLUMNS = ("polygon", "length", "op", "clearance", "valid")


class CbcTable(Mapping):
    """The CBC table, {column: (m,) array} (:data:`COLUMNS`), each pass computed on first
    read of one of its columns: the metrics ("length", "op"), the exact minimum distance
    ("clearance") and the margin check ("valid"). A plan reads none of them (its report and
    comparison do), and over 10⁵ polygons they took longer than the sweep's per-polygon work.
    Each column has the bits an eager pass gives it (the same core calls). Pickles as a
    plain dict."""

    def __init__(self, columns: dict, passes: dict[str, Callable[[], dict]]):
        """``passes``: {column: the pass that returns it (and the other columns it computes)}."""
        self._columns = columns
        self._passes = passes
        self._lock = threading.Lock()

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self._columns and key in self._passes:
            with self._lock:  # one pass at a time, once
                if key not in self._columns:
                    self._columns.update(self._passes[key]())
        return self._columns[key]

    def __iter__(self) -> Iterator[str]:
        return iter(COLUMNS)

    def __len__(self) -> int:
        return len(COLUMNS)

    def __repr__(self) -> str:
        return f"CbcTable({dict(self.items())!r})"

    def __reduce__(self):
        return (dict, (dict(self.items()),))


def cbc_table(sc, polygons=None) -> CbcTable:
    """{polygon, length, op, clearance, valid}: one entry per polygon of ``sc`` (or of
    ``polygons`` (m, 4, 3): a free result's, whose one slot has no polygon of its own),
    computed when first read (see :class:`CbcTable`).

    The scenario is already validated, so its values go to the core as they are. Every
    polygon's λ = 0 curve in one core call per pass (the values of one call per polygon)."""
    polygons = np.ascontiguousarray(
        sc.polygons() if polygons is None else polygons, dtype=np.float64
    )
    m = len(polygons)
    zero = np.zeros((m, 3))
    scene, rho = sc.obstacles.core, sc.tool_radius

    # Row by row on its own polygon (one polygon per curve: the per-row batches are cheaper
    # than runs of one row each).
    def metrics() -> dict:
        met = _core.batch_metrics_per_polygon(polygons, zero, "any")
        return {"length": np.asarray(met["length"], dtype=float), "op": _op(sc, met, polygons)}

    def clearance() -> dict:
        c = _core.batch_clearance_per_polygon(polygons, zero, scene, "any", rho, None)
        return {"clearance": np.asarray(c, dtype=float)}

    def valid() -> dict:
        # From the margin pass: a clearance below the margin never passes; one within the
        # tolerance above it may fail.
        margin = _core.batch_clearance_per_polygon(polygons, zero, scene, "any", rho, sc.margin)
        return {"valid": np.asarray(margin >= sc.margin)}

    passes = {"length": metrics, "op": metrics, "clearance": clearance, "valid": valid}
    return CbcTable({"polygon": np.arange(m, dtype=np.int64)}, passes)


def _op(sc, met, polygons) -> np.ndarray:
    """(m,) OP of each polygon's λ = 0 curve, each a curve on its own (the bits
    :meth:`opah.Objective.op` gives the floats of :meth:`opah.Curve.metrics`), in one
    vectorised pass; the columns of other sources than the metrics (e.g. the smoothness
    terms), when weighed, one call per polygon as for a curve on its own."""
    obj = sc.objective
    cols = {n: np.asarray(met[n], dtype=float) for n in METRICS}
    zero = np.zeros((1, 3))
    for s in obj.sources:
        src = SOURCES[s]
        if src.columns[0] in cols:
            continue
        got = [src.compute(p, zero) for p in polygons]
        cols.update({c: np.array([float(g[c][0]) for g in got]) for c in src.columns})
    return obj.op_each(cols)
