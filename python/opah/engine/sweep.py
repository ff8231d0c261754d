"""``opah.sweep``: a streaming Monte Carlo sweep over λ, in-process or on a cluster.

Blocks (:mod:`opah.engine.stream`) are grouped into tasks, tasks are submitted to the
executor a bounded number at a time, and each finished task's partials are merged into the
running totals (:mod:`opah.engine.reducers`). Memory is O(window × block + the reducers'
state), independent of ``samples``. Hints from the running totals (the best-K threshold, known
front points) go with each new task, so pruning tightens as tasks complete.

Determinism: the draws depend only on (seed, polygon, block) and merges are exact and
order-independent, so the result is bitwise the same for any executor, worker count, thread
count or completion order (``stats`` aside).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from .. import _atomic
from ..errors import Cancelled, OpahError
from ..scenario import Scenario
from . import dense, dense_chunk
from . import threads as _threads
from .executors import backend
from .free_block import sweep_spec
from .grouping import Groups, Lanes
from .parquet import ParquetSink
from .reducers import BestPairs, EpsilonFront, MetricSummary, ParetoFront, Reducer, ValidCounts
from .reducers.epsilon import RELATIVE
from .result import SweepResult
from .rows import CurveRows
from .spec import SweepSpec
from .stream import BLOCK_SIZE, root_seed, seed_record

log = logging.getLogger(__name__)

#: "pareto" is the bounded ε-dominance archive unless ``pareto="exact"``.
DEFAULT_REDUCERS = ("counts", "summary", "best", "pareto")
PARETO_KINDS = ("epsilon", "exact")
_WAIT = 0.1  # seconds the main thread sleeps at a time, so Ctrl-C lands at once


def as_scenario(scenario) -> Scenario:
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, (str, Path)):
        return Scenario.from_file(scenario)
    if isinstance(scenario, dict):
        return Scenario.from_dict(scenario)
    raise OpahError(
        f"scenario: expected a Scenario, a file path or a dict, got {type(scenario).__name__}"
    )


def make_reducers(
    reducers, keep: int, pareto: str = "epsilon", epsilon=RELATIVE
) -> tuple[Reducer, ...]:
    """Reducer objects from names ("counts", "best", "summary", "pareto") or instances."""
    if pareto not in PARETO_KINDS:
        raise OpahError(f'pareto: expected "epsilon" or "exact", got {pareto!r}')
    names = {
        "counts": ValidCounts,
        "summary": MetricSummary,
        "pareto": (lambda: EpsilonFront(epsilon)) if pareto == "epsilon" else ParetoFront,
        "best": lambda: BestPairs(keep),
    }
    if isinstance(reducers, (str, Reducer)):
        reducers = (reducers,)
    out = []
    for r in reducers:
        if isinstance(r, str):
            if r not in names:
                raise OpahError(f"reducers: unknown reducer {r!r}; expected one of {sorted(names)}")
            r = names[r]()
        if not isinstance(r, Reducer):
            raise OpahError(f"reducers: expected a name or a Reducer, got {type(r).__name__}")
        out.append(r)
    seen = [r.name for r in out]
    if len(set(seen)) != len(seen):
        raise OpahError(f"reducers: each reducer may appear once, got {seen}")
    return tuple(out)


def sweep(
    scenario,
    samples: int | None = None,
    *,
    seed=None,
    executor=None,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    reducers: Sequence = DEFAULT_REDUCERS,
    keep: int = 100,
    pareto: str = "epsilon",
    epsilon=RELATIVE,
    sampling: str = "uniform",
    block_size: int = BLOCK_SIZE,
    out=None,
    deadline: float | None = None,
) -> SweepResult:
    """Sweeps ``samples`` (λ, λ*) pairs on every candidate polygon and reduces them.

    Args:
        scenario: a :class:`opah.Scenario`, a path to a scenario file, or a dict.
        samples: pairs per polygon (default: the scenario's).
        seed: an int ≥ 0 or a ``numpy.random.SeedSequence`` (default: the scenario's seed).
        executor: None (this process), a ``concurrent.futures.Executor`` or a
            ``dask.distributed.Client``.
        threads: core threads per task: in-process default ``OPAH_NUM_THREADS`` or all cores;
            on process or Dask workers default 1 (one per worker thread). In-process, a count
            equal to rayon's global pool's (all cores, or ``RAYON_NUM_THREADS``) runs on that
            pool, two tasks at a time, as the default does; another count on a pool of its
            own, one task at a time.
        progress: called as ``progress(blocks_done, blocks_total)`` as tasks complete.
        reducers: names or :class:`~opah.engine.reducers.Reducer` objects: "counts" (valid
            curves and pairs per polygon), "best" (the best ``keep`` pairs by OP_sum),
            "summary" (metric summaries of every valid curve) and "pareto" (the valid curves'
            Pareto front on (O_J, O_κ, O_d, O_L), by default an ε-dominance archive: see
            ``pareto``). "summary" and "pareto" need the metrics of every valid curve; with
            only "counts" and "best" the engine skips the metrics of pairs the certified OP
            bound rules out (the planner's case), which is much faster.
        keep: K of the "best" reducer.
        pareto: "epsilon" (default): the ε-dominance archive
            (:class:`~opah.engine.reducers.epsilon.EpsilonFront`), bounded by its box count:
            every front curve is within ε of an archive curve, and no archive curve is
            dominated. "exact": the exact non-dominated set, which grows with the sweep
            (meant for ≲ 10^5 curves).
        epsilon: ε relative to each objective's range over a pilot of the sweep's draws, one
            value or four (O_J, O_κ, O_d, O_L); default 10⁻³. For ``pareto="epsilon"``.
        sampling: "uniform" or "sobol" (see :mod:`opah.engine.stream`).
        block_size: pairs per block. Part of the stream's definition, like the seed: another
            block size draws other λ. Keep the default unless you mean to change the draws.
        out: a path: also streams one row per curve (polygon, sample, side, λ, certified
            clearance, valid, metrics, OP) to this Parquet file, one row group per block, in
            canonical order (needs pyarrow). Written under a temporary name and renamed at
            the end: an interrupted sweep leaves no file.
        deadline: a ``time.perf_counter()`` value: no task starts after it, and the ones
            running then are cancelled and left out; the result reduces the blocks that
            completed (``stats["complete"]`` False when some did not; ``stats["done"]`` the
            (polygon, block) pairs that did). It then depends on timing; without a deadline
            it never does. Not with ``out``.

    Returns:
        A :class:`SweepResult`; bitwise the same for any executor, partitioning or thread
        count.

    Raises:
        KeyboardInterrupt: on Ctrl-C, after stopping the running work (≲ one block).
    """
    t0 = time.perf_counter()
    sc = as_scenario(scenario)
    if samples is not None:
        sc = sc.replace(samples=samples)
    root = root_seed(sc.seed if seed is None else seed)
    if isinstance(seed, int):
        sc = sc.replace(seed=seed)
    if isinstance(keep, bool) or not isinstance(keep, int) or keep < 1:
        raise OpahError(f"keep: must be an integer ≥ 1, got {keep!r}")
    reds = make_reducers(reducers, keep, pareto, epsilon)
    threads = _threads.resolve(threads)
    spec = sweep_spec(sc, root, sampling, block_size)
    if out is not None:  # before any work: a Parquet file, in a folder we can write
        out = _atomic.check_target(out, "out", (".parquet",))
    reds = tuple(r.prepare(spec) for r in reds)
    if out is not None and deadline is not None:
        raise OpahError("deadline: a sweep that writes rows (out=) must run every block")
    if out is None:
        parts, stats = reduce_sweep(
            spec, reds, executor=executor, threads=threads, progress=progress, deadline=deadline
        )
    else:
        meta = {
            "scenario": sc.to_dict(),
            "seed": seed_record(root),
            "sampling": sampling,
            "block_size": block_size,
        }
        with ParquetSink(out, meta) as sink:
            parts, stats = reduce_sweep(
                spec,
                (*reds, CurveRows()),
                executor=executor,
                threads=threads,
                progress=progress,
                sink=sink.write,
            )
        parts = parts[: len(reds)]
        stats["rows"] = sink.rows
    stats["seconds"] = time.perf_counter() - t0
    log.info(
        "sweep: %s pairs in %d blocks on %s in %.2f s",
        f"{sc.samples * len(sc.index_pairs()):,}",
        stats["blocks"],
        stats["executor"],
        stats["seconds"],
    )
    return SweepResult(
        sc,
        seed_record(root),
        sampling,
        spec.stream.block_size,
        {r.name: r.result(spec, p) for r, p in zip(reds, parts, strict=True)},
        stats,
    )


def reduce_sweep(
    spec: SweepSpec,
    reducers,
    *,
    executor=None,
    threads=None,
    progress=None,
    sink=None,
    deadline: float | None = None,
):
    """(final partials, stats): runs every block of ``spec`` and merges the partials
    (with a ``deadline``, those of the blocks that complete before it; see :func:`sweep`).

    A streaming reducer (``streams = True``, e.g. per-curve rows) is not merged: its partials
    go to ``sink(item)`` in canonical block order; tasks that finish early wait in a buffer
    that counts against the window, so memory stays bounded.
    """
    reducers = tuple(r.prepare(spec) for r in reducers)  # fixed before any block runs
    be = backend(executor, spec, reducers, threads)
    blocks = spec.blocks()
    streaming = [i for i, r in enumerate(reducers) if getattr(r, "streams", False)]
    if not streaming:  # streamed partials must come in canonical order; merged ones need not
        order = next((o for o in (r.polygon_order(spec) for r in reducers) if o is not None), None)
        if order is not None:
            rank = {k: i for i, k in enumerate(order)}
            blocks.sort(key=lambda kb: rank[kb[0]])  # stable: blocks stay in order within one
    total = [r.empty(spec) for r in reducers]
    pending: dict = {}  # future -> (group index, blocks in it, worker and lane or -1, -1)
    ready: dict = {}  # group index -> streamed items, waiting for their turn
    next_out = 0
    done_blocks = 0
    evaluated = 0
    task_seconds = 0.0  # the tasks' own seconds, as their workers timed them
    done: list[tuple[int, int]] = []
    submitted: dict = {}  # task -> its (polygon, block) pairs
    complete = True

    def hints() -> dict:
        out = {}
        for r, p in zip(reducers, total, strict=True):
            h = r.hint(p)
            if h is not None:
                out[r.name] = h
        return out

    try:
        cost = be.task_cost()
        # Polygons dealt to Dask workers (each builds its polygons' cells once); streamed
        # partials need the canonical order, so they never take lanes.
        addrs = None if streaming else be.lanes()
        unit = 1 if streaming else spec.batch_blocks
        lanes = Lanes(blocks, addrs, cost, unit) if addrs and len(addrs) > 1 else None
        most = 1
        if executor is None and dense_chunk.applies(spec, reducers, dense.request(spec, reducers)):
            most = dense_chunk.IN_PROCESS
        groups = Groups(blocks, be.workers, cost, single=executor is None, unit=unit, most=most)
        feed = lanes if lanes is not None else groups
        log.debug(
            "sweep: %d blocks of %d pairs on %s (%d workers, window %d, %.2f ms per task%s)",
            len(blocks),
            spec.stream.block_size,
            be.name,
            be.workers,
            be.window,
            1e3 * cost,
            ", a lane per worker thread" if lanes else "",
        )
        while feed or pending:
            wait = _WAIT
            if deadline is not None:
                wait = min(_WAIT, deadline - time.perf_counter())
                if wait <= 0:
                    complete = False
                    be.cancel(list(pending))
                    pending.clear()
                    break
            # The first task runs alone: its hints reach every later one.
            window = be.window if done_blocks else 1
            while feed and len(pending) + len(ready) < window:
                if lanes is not None:
                    group, w, lane = lanes.take()
                    fut = be.submit(group, hints(), worker=lanes.workers[w])
                    pending[fut] = (lanes.count - 1, len(group), w, lane)
                    submitted[fut] = group
                else:
                    g = groups.count
                    group = groups.take()
                    fut = be.submit(group, hints())
                    pending[fut] = (g, len(group), -1, -1)
                    submitted[fut] = group
            for f in be.wait(list(pending), wait):
                g, n, w, lane = pending.pop(f)
                done.extend(submitted.pop(f))
                parts, seconds = be.result(f)
                task_seconds += seconds
                if lanes is None:
                    groups.record(n, seconds)
                else:
                    lanes.record(w, lane, n, seconds)
                for i, r in enumerate(reducers):
                    if i in streaming:
                        continue
                    total[i] = r.merge(total[i], parts[i])
                    evaluated += getattr(parts[i], "evaluated", 0)
                if streaming:
                    ready[g] = [parts[i] for i in streaming]
                    while next_out in ready:
                        for items in ready.pop(next_out):
                            for item in items:
                                sink(item)
                        next_out += 1
                done_blocks += n
                if progress is not None:
                    progress(done_blocks, len(blocks))
    except (KeyboardInterrupt, Cancelled):
        be.cancel(list(pending))
        raise
    finally:
        be.close()
    stats = {
        "blocks": len(blocks),
        "tasks": feed.count,
        "executor": be.name,
        "workers": be.workers,
        "evaluated_pairs": evaluated,
        "task_cost": cost,
        "task_seconds": task_seconds,
        # What scheduling took against the work: the measured cost per task over the tasks'
        # mean seconds (the groups are sized to keep it at most grouping.OVERHEAD).
        "scheduling_share": cost * feed.count / task_seconds if task_seconds > 0 else 0.0,
        "complete": complete and not feed,
    }
    if deadline is not None:  # what a budgeted sweep reduced; a full one reduces every block
        stats["done"] = sorted(done)
    return total, stats
