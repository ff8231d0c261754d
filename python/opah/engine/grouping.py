"""How a sweep's blocks are grouped into tasks: small at first, then as large as the
executor's cost per task asks, and small again at the end.

* The first task is one block, run alone: it gives the pruning hints (the best-K threshold,
  front points) before the other tasks start, instead of a first wave of tasks with none.
* Then groups grow at most :data:`GROWTH`-fold per task, towards the size at which the
  executor's measured cost per task (:meth:`task_cost` of the backends in
  :mod:`opah.engine.executors`) is :data:`STEADY` of the task's time, from the seconds the
  finished tasks took per block. Small early groups carry the hints as they tighten; large
  later ones keep the scheduler's share small.
* No group is larger than the remaining blocks over twice the workers, so the last tasks
  end close together; nor, at the end, smaller than the size at which the cost per task is
  :data:`TAIL` of the task's time.

The steady size aims at half of :data:`OVERHEAD` because the small tasks of the start and
the end cost about as much again. Sized at the whole 2 %, a lane of 125 blocks of 60 ms (a
sweep at 2×10⁵ pairs per polygon on two workers, 4.6 ms per task) spent 2.1 % of its time
being scheduled; as here, 1.2 % (tests/engine/test_grouping.py checks the 2 % over the
sizes the benchmarks run).

In-process (a thread pool: no cost per task to speak of) every task is one block, or, when the
blocks go to the core by chunks (:mod:`opah.engine.dense_chunk`), up to ``most`` blocks (one
core call): growing from one as above and halving what is left at the end, so the two tasks
in flight end close together. Groups change only the work pruning saves, never the result:
merges are exact.
"""

from __future__ import annotations

import math

#: Largest share of the tasks' time their scheduling should take, every task counted.
OVERHEAD = 0.02
#: The share a task of the steady size aims at (see the module's docstring).
STEADY = OVERHEAD / 2
#: The largest share the smallest tasks of the end may take: tasks of one 5 ms block (a
#: pruned plan's) would spend about as long being scheduled as running.
TAIL = 0.1
#: A group is at most this many times the one before it.
GROWTH = 4
#: Blocks per task at most (a task's partials and memory stay small).
MAX_GROUP = 256
_SMOOTH = 0.3  # weight of the latest task in the running seconds per block


class Groups:
    """Hands out consecutive groups of ``blocks``; :meth:`record` what each one took."""

    def __init__(
        self,
        blocks: list,
        workers: int,
        task_cost: float,
        single: bool = False,
        unit: int = 1,
        most: int = 1,
    ):
        """``unit``: blocks a task runs as one batch (SweepSpec.batch_blocks); groups are
        whole batches. ``single`` (in-process): tasks of at most ``most`` blocks."""
        self.blocks = blocks
        self.unit = max(1, unit)
        self.workers = max(1, workers)
        self.task_cost = task_cost
        self.single = single
        self.most = max(1, most)
        self.taken = 0
        self.count = 0
        self.size = 1
        self.per_block: float | None = None

    def __bool__(self) -> bool:
        return self.taken < len(self.blocks)

    def target(self, share: float = STEADY) -> int:
        """Blocks per task at which the cost per task is ``share`` of the task's time."""
        if self.per_block is None or self.per_block <= 0:
            return self.size
        return math.ceil(self.task_cost / share / self.per_block)

    def take(self) -> list:
        """The next group (non-empty; only while ``self`` is true)."""
        n = 1
        left = len(self.blocks) - self.taken
        if self.single and self.count:
            n = max(1, min(self.most, GROWTH * self.size, math.ceil(left / (2 * self.workers))))
            self.size = n
        # One block first, unless the seconds per block are known already (a lane that starts
        # after the seed task, see Lanes).
        if not self.single and (self.count or self.per_block is not None):
            n = min(self.target(), GROWTH * self.size, MAX_GROUP)
            end = max(math.ceil(left / (2 * self.workers)), self.target(TAIL))
            n = max(1, min(n, end))
            self.size = n
        n = self.unit * math.ceil(n / self.unit)
        group = self.blocks[self.taken : self.taken + n]
        self.taken += len(group)
        self.count += 1
        return group

    def record(self, blocks: int, seconds: float) -> None:
        """A finished task of ``blocks`` blocks took ``seconds`` on its worker."""
        if blocks < 1:
            return
        x = seconds / blocks
        self.per_block = (
            x if self.per_block is None else (1 - _SMOOTH) * self.per_block + _SMOOTH * x
        )


class Lanes:
    """Groups for several workers, each worker on its own polygons (Dask).

    A worker builds a polygon's certified λ-cells the first time one of its tasks needs them
    (tens of ms per polygon), so workers that take turns on one polygon's blocks each build
    them. Here the polygons, in the sweep's order, are dealt round-robin to one lane per
    worker; a task goes to its lane's worker (a loose restriction: Dask still runs it
    elsewhere if that worker is gone), and a worker whose lane is done helps the lane with the
    most blocks left. :meth:`take` returns (group, worker address).
    """

    def __init__(self, blocks: list, workers: list[str], task_cost: float, unit: int = 1):
        """``workers``: one address per worker thread (a worker of n threads n times)."""
        polygons = list(dict.fromkeys(k for k, _ in blocks))  # in the sweep's order
        lane_of = {k: i % len(workers) for i, k in enumerate(polygons)}
        per_lane: list[list] = [[] for _ in workers]
        for kb in blocks:
            per_lane[lane_of[kb[0]]].append(kb)
        self.workers = workers
        self.lanes = [Groups(b, 1, task_cost, unit=unit) for b in per_lane]
        self.pending = [0] * len(workers)  # tasks in flight per worker
        self.count = 0

    def __bool__(self) -> bool:
        return any(self.lanes)

    def take(self) -> tuple[list, int, int]:
        """(group, worker index, lane index) of the next task (only while true); the worker's
        address is ``workers[index]``."""
        w = min(range(len(self.workers)), key=lambda i: (self.pending[i], i))
        lane = (
            w
            if self.lanes[w]
            else max(
                range(len(self.lanes)),
                key=lambda i: len(self.lanes[i].blocks) - self.lanes[i].taken,
            )
        )
        if self.count == 0:  # the seed task: the first block of the first polygon
            lane = w = 0
        g = self.lanes[lane]
        if g.per_block is None:  # a lane's first task: sized from the lanes that ran (the seed)
            known = [x.per_block for x in self.lanes if x.per_block is not None]
            if known:
                g.per_block = sum(known) / len(known)
        group = g.take()
        self.pending[w] += 1
        self.count += 1
        return group, w, lane

    def record(self, worker: int, lane: int, blocks: int, seconds: float) -> None:
        self.pending[worker] -= 1
        self.lanes[lane].record(blocks, seconds)
