"""The non-dominated set of points under minimisation of every coordinate.

Point a dominates b when a ≤ b in every coordinate and a < b in at least one. Points are
visited in the order (a positively weighted coordinate sum, then the coordinates
lexicographically): a dominator always comes before what it dominates (positive scaling and
float addition are monotone; ties in the sum fall to the lexicographic order), so a point is
kept iff no point kept before it dominates it. Equal points do not dominate each other and
are all kept. The non-dominated set of a union is the non-dominated set of the union of the
parts' non-dominated sets, so fronts merge in any order or grouping to the same set.

Cost: a first pass over the best-ranked points finds an "elite" that dominates most of the
rest, which is then culled against the elite in one vectorised pass; the survivors are
checked against the growing front chunk by chunk.
"""

from __future__ import annotations

import numpy as np

CHUNK = 256
ELITE = 512
_CELLS = 1 << 20  # (front × candidates) comparisons per vectorised step
_STAGE = 8  # front rows in the first stage of dominated_by_any


def _dominates(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(len(a), len(b)) bool: row i of ``a`` dominates row j of ``b``."""
    le = np.ones((len(a), len(b)), bool)
    lt = np.zeros((len(a), len(b)), bool)
    for d in range(a.shape[1]):
        x, y = a[:, d, None], b[None, :, d]
        le &= x <= y
        lt |= x < y
    return le & lt


def _dominated_by_block(front: np.ndarray, cand: np.ndarray) -> np.ndarray:
    out = np.zeros(len(cand), bool)
    step = max(1, _CELLS // len(front))
    for i in range(0, len(cand), step):
        out[i : i + step] = _dominates(front, cand[i : i + step]).any(axis=0)
    return out


def dominated_by_any(front: np.ndarray, cand: np.ndarray) -> np.ndarray:
    """(len(cand),) bool: each candidate is dominated by some row of ``front``.

    The front's rows are tried best-ranked first (see :func:`_order`), in stages of growing
    size, each only against the candidates no earlier stage dominated: most candidates of a
    block fall to the first few rows, so the full comparison runs on few of them.
    """
    out = np.zeros(len(cand), bool)
    if len(front) == 0 or len(cand) == 0:
        return out
    if len(front) > _STAGE:
        front = front[_order(front)]
    alive = np.arange(len(cand))
    start, size = 0, _STAGE
    while start < len(front) and len(alive):
        hit = _dominated_by_block(front[start : start + size], cand[alive])
        out[alive[hit]] = True
        alive = alive[~hit]
        start += size
        size *= 4
    return out


def _order(f: np.ndarray) -> np.ndarray:
    scale = np.median(np.abs(f), axis=0)
    scale = 1.0 / np.where(scale > 0, scale, 1.0)
    return np.lexsort((*f.T[::-1], (f * scale).sum(axis=1)))


def nondominated(f: np.ndarray) -> np.ndarray:
    """Sorted indices of the non-dominated rows of ``f`` (n, d), finite values."""
    f = np.asarray(f, dtype=np.float64)
    n = len(f)
    if n == 0:
        return np.zeros(0, np.int64)
    order = _order(f)
    g = f[order]
    kept: list[np.ndarray] = []
    front = np.zeros((0, f.shape[1]))

    def visit(idx: np.ndarray) -> None:
        nonlocal front
        idx = idx[~dominated_by_any(front, g[idx])]
        c = g[idx]
        idx = idx[~np.triu(_dominates(c, c), k=1).any(axis=0)]
        kept.append(idx)
        front = np.concatenate([front, g[idx]])

    head = min(ELITE, n)
    for s in range(0, head, CHUNK):
        visit(np.arange(s, min(s + CHUNK, head)))
    rest = np.arange(head, n)
    rest = rest[~dominated_by_any(front, g[rest])]
    for s in range(0, len(rest), CHUNK):
        visit(rest[s : s + CHUNK])
    return np.sort(order[np.concatenate(kept)])


def merge_fronts(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For two non-dominated sets: (rows of a, rows of b) that stay non-dominated together."""
    return (
        np.flatnonzero(~dominated_by_any(b, a)),
        np.flatnonzero(~dominated_by_any(a, b)),
    )


def elite(f: np.ndarray, n: int = 256) -> np.ndarray:
    """Up to ``n`` rows of a front that dominate much of the space (smallest scaled sums)."""
    if len(f) <= n:
        return f
    return f[_order(f)[:n]]
