"""Every curve of a small sweep computed without the engine, for the reducer tests: the
stream's draws block by block, the obstacle check and the metrics of each curve from the
public functions (``opah.check_obstacles``, ``opah.batch_metrics``), and OP as Eq. 7's
weighted sum of the chord-normalised terms, row by row."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import opah
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream
from opah.objectives import objective_terms
from opah.paper.examples import paper

#: Small blocks: a 600-sample sweep of three polygons has ten blocks a polygon.
BLOCK = 64
SAMPLES = 600
SEED = 7
PAPER_OBJECTIVES = ("jerk_energy", "curvature_energy", "distance_objective", "length")


def scenario(**kw):
    """Three polygons of Example 1, some curves of each blocked (``kw`` overrides fields)."""
    fields = {"candidates": [[0, 1], [14, 15], [16, 17]], "samples": SAMPLES, "seed": SEED}
    return paper(1, **{**fields, **kw})


def one_polygon_blocked():
    """Rows 2–4 of Example 1 at a margin of 2.4: every curve of polygon 0 (clearances up to
    2.37) is blocked; about half of the others are valid."""
    return scenario(candidates=[[2, 3], [4, 5], [6, 7]], margin=2.4)


def spec_of(sc, block: int = BLOCK) -> SweepSpec:
    return SweepSpec(
        sc, Stream(np.random.SeedSequence(SEED), sc.samples, sc.shape_box, block_size=block)
    )


@dataclass
class Curves:
    """Per polygon k and side s (0: λ, 1: λ*), over the whole stream in sample order:
    ``valid[k][s]`` (n,) bool, ``metrics[k][s]`` {name: (n,)}, ``op[k][s]`` (n,), ``shape[k][s]``
    (n, 3)."""

    valid: list
    metrics: list
    op: list
    shape: list

    def pairs(self) -> list[tuple[float, int, int]]:
        """(OP_sum, polygon, sample) of every pair whose two curves are valid, sorted."""
        rows = []
        for k, (va, vb) in enumerate(self.valid):
            for i in np.flatnonzero(va & vb):
                rows.append((self.op[k][0][i] + self.op[k][1][i], k, int(i)))
        return sorted(rows)

    def valid_values(self, k: int, name: str) -> np.ndarray:
        """Every valid curve's ``name`` (a metric or "op") of polygon k, both sides."""
        out = []
        for s in (0, 1):
            v = self.op[k][s] if name == "op" else self.metrics[k][s][name]
            out.append(v[self.valid[k][s]])
        return np.concatenate(out)


def every_curve(sc, spec: SweepSpec) -> Curves:
    valid, metrics, op, shape = [], [], [], []
    w = np.asarray(sc.weights, float)
    for k, p in enumerate(sc.polygons()):
        nb = spec.stream.blocks_per_polygon
        both = np.concatenate([spec.stream.pair_shapes(k, b) for b in range(nb)], axis=1)
        vk, mk, ok_, sk = [], [], [], []
        for s in (0, 1):
            sh = both[s]
            vk.append(opah.check_obstacles(p, sh, sc.obstacles, sc.margin, domain="any"))
            met = opah.batch_metrics(p, sh, domain="any")
            mk.append(met)
            t = objective_terms(met, sc.chord, sc.normalize)
            # Eq. 7 in two lanes, (O_J + O_d) + (O_κ + O_L): the order the core sums in, so
            # that OP is the same bits and ties and minima compare exactly.
            ok_.append((t[:, 0] * w[0] + t[:, 2] * w[2]) + (t[:, 1] * w[1] + t[:, 3] * w[3]))
            sk.append(sh)
        valid.append(vk)
        metrics.append(mk)
        op.append(ok_)
        shape.append(sk)
    return Curves(valid, metrics, op, shape)
