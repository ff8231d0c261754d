"""What :func:`opah.sweep` returns: the reduced sweep, bitwise the same however it ran."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..scenario import Scenario
from .reducers import Counts, Front, MetricStats, PairTable


@dataclass(frozen=True, eq=False)
class SweepResult:
    """A finished sweep.

    Attributes:
        scenario: the scenario swept (``samples`` as swept).
        seed: the root seed, an int or ``{"entropy", "spawn_key"}`` (see :mod:`opah.engine.stream`).
        sampling: "uniform" or "sobol".
        block_size: pairs per block (:data:`opah.engine.stream.BLOCK_SIZE`).
        parts: {reducer name: value}; see the properties.
        stats: how it ran: seconds, blocks, tasks, executor, evaluated pairs. Work and timing,
            not part of the result: it differs between executors; ``==`` ignores it.
    """

    scenario: Scenario
    seed: object
    sampling: str
    block_size: int
    parts: dict
    stats: dict = field(default_factory=dict)

    @property
    def samples(self) -> int:
        return self.scenario.samples

    @property
    def curves(self) -> int:
        return 2 * self.samples * len(self.scenario.index_pairs())

    @property
    def counts(self) -> Counts | None:
        """Per polygon: curves, valid curves, valid pairs."""
        return self.parts.get("counts")

    @property
    def best(self) -> PairTable | None:
        """The best K valid pairs by OP_sum, ties by (polygon, sample)."""
        return self.parts.get("best")

    @property
    def summary(self) -> dict[object, dict[str, MetricStats]] | None:
        """{polygon index (0-based) or "all": {metric: MetricStats}} of the valid curves."""
        return self.parts.get("summary")

    @property
    def pareto(self) -> Front | None:
        """The valid curves' Pareto front on (O_J, O_κ, O_d, O_L): an ε-dominance archive
        (``Front.widths`` holds ε) or, with ``pareto="exact"``, the non-dominated set."""
        return self.parts.get("pareto")

    def __eq__(self, other) -> bool:
        """Same definition (scenario, seed, sampling, block size) and same reduced values."""
        if not isinstance(other, SweepResult):
            return NotImplemented
        return (
            self.scenario.to_dict() == other.scenario.to_dict()
            and self.seed == other.seed
            and (self.sampling, self.block_size) == (other.sampling, other.block_size)
            and self.parts.keys() == other.parts.keys()
            and all(_same(self.parts[k], other.parts[k]) for k in self.parts)
        )

    # No __hash__: a class that defines __eq__ gets __hash__ = None, so a result (arrays
    # inside) is unhashable, as dataclass(eq=False) leaves it.

    def format(self) -> str:
        """A text summary: counts per polygon, metric summaries, the front's size, best pairs."""
        sc = self.scenario
        out = [sc.summary(), ""]
        c = self.counts
        if c is not None:
            out.append(
                f"  {'polygon':>7s} {'curves':>12s} {'valid curves':>13s} {'valid pairs':>12s}"
            )
            for k in range(len(c.curves)):
                out.append(
                    f"  {k + 1:7d} {c.curves[k]:12,d} {c.valid_curves[k]:13,d} {c.valid_pairs[k]:12,d}"
                )
            out.append(
                f"  {'all':>7s} {c.curves.sum():12,d} {c.valid_curves.sum():13,d} {c.valid_pairs.sum():12,d}"
            )
            out.append("")
        s = self.summary
        if s is not None:
            out.append("Metrics of the valid curves (all polygons; quantiles to 0.4 %)")
            out.append(
                f"  {'metric':20s} {'count':>12s} {'min':>11s} {'p05':>11s} {'median':>11s} "
                f"{'mean':>11s} {'p95':>11s} {'max':>11s}"
            )
            for name, st in s["all"].items():
                d = st.as_dict()
                out.append(
                    f"  {name:20s} {d['count']:12,d} {d['min']:11.5g} {d['p05']:11.5g} "
                    f"{d['median']:11.5g} {d['mean']:11.5g} {d['p95']:11.5g} {d['max']:11.5g}"
                )
            out.append("")
        f = self.pareto
        if f is not None:
            if f.widths is None:
                out.append(
                    f"Pareto front on (O_J, O_κ, O_d, O_L): {len(f)} non-dominated valid curves"
                )
            else:
                eps = ", ".join(f"{w:.3g}" for w in f.widths)
                out.append(
                    f"Pareto front on (O_J, O_κ, O_d, O_L), ε-dominance archive (ε = {eps}): "
                    f"{len(f)} curves"
                )
            out.append("")
        b = self.best
        if b is not None and len(b):
            out.append(f"Best pairs by OP_sum ({len(b)} kept)")
            for i in range(min(5, len(b))):
                out.append(
                    f"  polygon {b.polygon[i] + 1:3d} sample {b.sample[i]:10d}  OP_sum {b.op_sum[i]:.6f}"
                )
            out.append("")
        run = self.stats
        out.append(
            f"{self.curves:,} curves in {run.get('seconds', 0.0):.2f} s "
            f"({run.get('executor', '?')}, {run.get('blocks', 0)} blocks of {self.block_size})"
        )
        return "\n".join(out)


def _same(a, b) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, np.ndarray):
        return np.array_equal(a, b)
    return a == b
