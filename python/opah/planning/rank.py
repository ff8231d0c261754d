"""Stage 2, rank: the best K valid pairs by OP_sum as a table with clustering features.

The ranking itself runs inside the sweep's blocks (:class:`opah.engine.BestPairs`, pruned by
the certified OP bound); this stage lays the kept pairs out for the next stages.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..engine import PairTable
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
