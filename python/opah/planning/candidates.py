"""The candidates table: the best K valid pairs by OP_sum, one row per pair.

A :class:`Candidates` is a read-only mapping of column name → array (as the planner's
``candidates`` dict always was), with typed columns. Rows are sorted by (OP_sum, polygon,
sample).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from .. import _atomic

PAIR_COLUMNS = (
    "polygon",
    "a",
    "b",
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


@dataclass(frozen=True, eq=False)
class Candidates(Mapping):
    """Columns (n = number of kept pairs; absent columns are None and not in the mapping):

    polygon, sample (n,) int; shape, partner_shape (n, 3) λ and λ*; length, partner_length,
    op, partner_op, op_sum (n,); clearance, partner_clearance (n,) certified, scenario
    units, after the tool radius; cluster, partner_cluster (n,) int labels at the cut;
    is_candidate (n,) bool, both curves in one cluster; for the free family only, a, b (n, 3)
    each pair's inner control points A and B (its polygon is start, A, B, goal; CSV columns
    a_1 … b_3), which the paper's families leave out (their polygon is the scenario's
    ``polygons()[polygon]``).
    """

    polygon: np.ndarray | None = None
    sample: np.ndarray | None = None
    a: np.ndarray | None = None
    b: np.ndarray | None = None
    shape: np.ndarray | None = None
    partner_shape: np.ndarray | None = None
    length: np.ndarray | None = None
    partner_length: np.ndarray | None = None
    op: np.ndarray | None = None
    partner_op: np.ndarray | None = None
    op_sum: np.ndarray | None = None
    clearance: np.ndarray | None = None
    partner_clearance: np.ndarray | None = None
    cluster: np.ndarray | None = None
    partner_cluster: np.ndarray | None = None
    is_candidate: np.ndarray | None = None

    @classmethod
    def from_mapping(cls, d: Mapping) -> Candidates:
        names = {f.name for f in fields(cls)}
        return cls(**{k: np.asarray(v) for k, v in d.items() if k in names})

    def replace(self, **cols) -> Candidates:
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d.update(cols)
        return Candidates(**d)

    # -- mapping -----------------------------------------------------------------------
    def __getitem__(self, key: str) -> np.ndarray:
        v = getattr(self, key, None) if isinstance(key, str) else None
        if v is None or key.startswith("_"):
            raise KeyError(key)
        return v

    def __iter__(self) -> Iterator[str]:
        return (f.name for f in fields(self) if getattr(self, f.name) is not None)

    def __len__(self) -> int:
        return sum(1 for _ in self)

    @property
    def rows(self) -> int:
        return 0 if self.op_sum is None else len(self.op_sum)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Mapping):
            return NotImplemented
        return set(self) == set(other) and all(
            np.array_equal(self[k], np.asarray(other[k])) for k in self
        )

    # No __hash__: a class that defines __eq__ gets __hash__ = None, so a table (mutable
    # arrays inside) is unhashable, as dataclass(eq=False) leaves it.

    # -- tables ------------------------------------------------------------------------
    def flat(self) -> dict[str, np.ndarray]:
        """The table with (n, 3) columns split into ``name_1 … name_3``."""
        out = {}
        for k in PAIR_COLUMNS:
            if k not in self:
                continue
            v = np.asarray(self[k])
            if v.ndim == 2:
                for j in range(v.shape[1]):
                    out[f"{k}_{j + 1}"] = v[:, j]
            else:
                out[k] = v
        return out

    def to_pandas(self):
        """The table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd  # optional (opah[all]); only this conversion needs it

        return pd.DataFrame(self.flat())

    def csv(self) -> str:
        """The table (one row per kept pair) as CSV text."""
        flat = self.flat()
        names = list(flat)
        lines = [",".join(names)]
        n = len(next(iter(flat.values()))) if flat else 0
        for i in range(n):
            lines.append(",".join(_fmt(flat[k][i]) for k in names))
        return "\n".join(lines) + "\n"

    def write_csv(self, path) -> Path:
        """Writes the table as CSV, atomically."""
        return _atomic.write_text(path, self.csv())


def _fmt(v) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "1" if v else "0"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))
