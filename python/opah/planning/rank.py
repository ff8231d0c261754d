"""Stage 2, rank: the best K valid pairs by OP_sum as a table with clustering features.

The ranking itself runs inside the sweep's blocks (:class:`opah.engine.BestPairs`, pruned by
the certified OP bound); this stage lays the kept pairs out for the next stages.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine import PairTable
from .candidates import Candidates
from .clustering import FEATURES


@dataclass(frozen=True)
class Ranked:
    """The kept pairs in order of (OP_sum, polygon, sample).

    Attributes: polygon, sample (K,); shape, partner_shape (K, 3); op, partner_op (K,);
    features, partner_features: {name: (K,)} for ``opah.planning.clustering.FEATURES``.
    """

    polygon: np.ndarray
    sample: np.ndarray
    shape: np.ndarray
    partner_shape: np.ndarray
    op: np.ndarray
    partner_op: np.ndarray
    features: dict
    partner_features: dict

    def __len__(self) -> int:
        return len(self.polygon)

    @property
    def op_sum(self) -> np.ndarray:
        return self.op + self.partner_op

    def rows(self, start: int, stop: int) -> Ranked:
        """The kept pairs ``start`` to ``stop`` (the best first)."""
        cut = slice(start, stop)
        return Ranked(
            polygon=self.polygon[cut],
            sample=self.sample[cut],
            shape=self.shape[cut],
            partner_shape=self.partner_shape[cut],
            op=self.op[cut],
            partner_op=self.partner_op[cut],
            features={n: v[cut] for n, v in self.features.items()},
            partner_features={n: v[cut] for n, v in self.partner_features.items()},
        )


def rank(best: PairTable) -> Ranked:
    return Ranked(
        polygon=best.polygon,
        sample=best.sample,
        shape=best.shape[:, 0].copy(),
        partner_shape=best.shape[:, 1].copy(),
        op=best.op[:, 0].copy(),
        partner_op=best.op[:, 1].copy(),
        features={n: best.metric(n, 0) for n in (*FEATURES,)},
        partner_features={n: best.metric(n, 1) for n in (*FEATURES,)},
    )


def candidates_table(
    ranked: Ranked, clear, partner_clear, labels, partner_labels, is_cand, polys=None
) -> Candidates:
    """The candidates table from the stages' outputs: one row per kept pair; ``polys``
    (K, 4, 3), the free family's own polygons, give the rows' A and B."""
    return Candidates(
        polygon=ranked.polygon,
        sample=ranked.sample,
        a=None if polys is None else polys[:, 1].copy(),
        b=None if polys is None else polys[:, 2].copy(),
        shape=ranked.shape,
        partner_shape=ranked.partner_shape,
        length=ranked.features["length"],
        partner_length=ranked.partner_features["length"],
        op=ranked.op,
        partner_op=ranked.partner_op,
        op_sum=ranked.op_sum,
        clearance=clear,
        partner_clearance=partner_clear,
        cluster=labels,
        partner_cluster=partner_labels,
        is_candidate=is_cand,
    )
