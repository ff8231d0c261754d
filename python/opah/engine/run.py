"""The task a worker runs: a group of blocks reduced to one partial per reducer.

This is the only code that runs on workers. A group is a list of (polygon, block) pairs;
the hints a group starts from (e.g. the best-K threshold when the task was submitted)
tighten as its blocks complete, and with what the other tasks of the same sweep in the same
process have found since (:func:`shared_hints`: the tasks a Dask worker ran before, the other
in-process thread). Grouping changes neither the draws (each block has its own generator) nor
the result (merges are exact): only how much work pruning saves.
"""

from __future__ import annotations

import pickle
import threading
import time
from collections import OrderedDict

from .. import _core
from ..errors import Cancelled
from . import dense, dense_chunk
from . import threads as _threads
from .allocator import restore_dynamic_thresholds
from .block import BlockData
from .spec import SweepSpec

#: Sweeps whose hints a process keeps (one runs at a time in the common case).
LIVE_SWEEPS = 4
_live: OrderedDict[str, dict] = OrderedDict()
_live_lock = threading.Lock()
_tokens: OrderedDict[str, _core.CancelToken] = OrderedDict()  # the live sweeps' cancel tokens


def sweep_token(sweep_id: str) -> _core.CancelToken:
    """This process's cancel token of sweep ``sweep_id`` (made on first use)."""
    with _live_lock:
        token = _tokens.get(sweep_id)
        if token is None:
            token = _tokens[sweep_id] = _core.CancelToken()
            while len(_tokens) > LIVE_SWEEPS:
                _tokens.popitem(last=False)
        return token


def cancel_sweep(sweep_id: str) -> None:
    """Cancels sweep ``sweep_id`` in this process: its running tasks stop within one chunk of
    samples, and later ones at once. Dask runs it on every worker (``Client.run``) when a
    sweep is interrupted, since cancelling a Dask future does not stop a task that runs."""
    sweep_token(sweep_id).cancel()


def tighter(reducers, a: dict, b: dict | None) -> dict:
    """Hints that hold both ``a`` and ``b`` (each reducer's :meth:`Reducer.tighter`)."""
    if not b:
        return a
    out = dict(a)
    for r in reducers:
        if r.name in b:
            out[r.name] = b[r.name] if r.name not in a else r.tighter(a[r.name], b[r.name])
    return out


def shared_hints(sweep_id: str | None, reducers, hints: dict, found: dict | None = None) -> dict:
    """``hints`` tightened by this process's record of sweep ``sweep_id``, after adding
    ``found`` (hints a task just derived) to that record. Every hint comes from valid curves
    some task evaluated, so any mix of them is a valid hint: only the work changes."""
    if sweep_id is None:
        return tighter(reducers, hints, found)
    with _live_lock:
        live = _live.get(sweep_id, {})
        if found:
            live = tighter(reducers, live, found)
            _live[sweep_id] = live
            _live.move_to_end(sweep_id)
            while len(_live) > LIVE_SWEEPS:
                _live.popitem(last=False)
    return tighter(reducers, hints, live)


def reduce_group(spec: SweepSpec, blocks, reducers, hints=None, cancel=None, sweep_id=None):
    """A tuple of partials, one per reducer, merged over ``blocks``.

    ``cancel``: an optional :class:`opah.CancelToken`; once cancelled, the running core call
    and the group stop with :class:`opah.errors.Cancelled`. ``sweep_id``: a name shared by
    the tasks of one sweep, so they share their hints within a process (None: they do not).
    """
    total = None
    hints = dict(hints or {})
    # Small blocks of many polygons run as batches, one core call per stage for all of them
    # (streamed rows go block by block).
    unit = 1 if any(getattr(r, "streams", False) for r in reducers) else spec.batch_blocks
    req = dense.request(spec, reducers)  # one core call per block, when the reducers allow
    fused = unit == 1 and dense_chunk.applies(spec, reducers, req)
    if fused:  # several blocks of one polygon per core call, reduced there
        units = [[(k, b) for b in bs] for k, bs in dense_chunk.runs(blocks)]
    else:
        units = [blocks[i : i + unit] for i in range(0, len(blocks), unit)]
    for batch in units:
        if cancel is not None and cancel.is_cancelled:
            raise Cancelled("the sweep was cancelled")
        hints = shared_hints(sweep_id, reducers, hints)
        parts = _unit_parts(spec, batch, reducers, req, hints, cancel, fused)
        total = (
            parts
            if total is None
            else tuple(r.merge(a, p) for r, a, p in zip(reducers, total, parts, strict=True))
        )
        found = {}
        for r, p in zip(reducers, total, strict=True):
            h = r.hint(p, hints.get(r.name))
            if h is not None:
                found[r.name] = h
        hints = shared_hints(sweep_id, reducers, hints, found)
    return total


def _unit_parts(spec, batch, reducers, req, hints, cancel, fused=False) -> tuple:
    """The partials of one unit of a group: a chunk of one polygon's blocks (``fused``), one
    block, or a batch of small blocks."""
    if fused:
        (k, _) = batch[0]
        got = dense_chunk.reduce_chunk(spec, k, [b for _, b in batch], reducers, req, hints, cancel)
        if got is not None:
            return got
        # An exact sum overflowed: block by block, as the per-block path sums.
        each = [_unit_parts(spec, [kb], reducers, req, hints, cancel) for kb in batch]
        out = each[0]
        for p in each[1:]:
            out = tuple(r.merge(a, q) for r, a, q in zip(reducers, out, p, strict=True))
        return out
    if len(batch) == 1:
        (k, b) = batch[0]
        if req is not None:
            data = dense.dense_block(spec, k, b, req, hints, cancel)
        else:
            data = (spec.block_class or BlockData)(spec, k, b, hints, cancel)
    else:
        data = BlockData.batch(spec, batch, hints, cancel)
    # Reducers that need every valid curve's metrics run first: the best-K reducer then finds
    # those metrics cached and skips its bound-ordered evaluation.
    order = sorted(range(len(reducers)), key=lambda i: not reducers[i].needs_every_valid_curve)
    parts: list = [None] * len(reducers)
    for i in order:
        parts[i] = reducers[i].block(data)
    return tuple(parts)


def run_group(spec, blocks, reducers, hints=None, threads=None, cancel=None, sweep_id=None):
    """(partials, seconds): :func:`reduce_group` on ``threads`` core threads (see
    :mod:`opah.engine.threads`), and the seconds it took on the worker (the engine sizes
    later groups from them)."""
    restore_dynamic_thresholds()  # a Dask worker's heap; see opah.engine.allocator
    if isinstance(spec, Shipped):
        spec = spec.spec
    if cancel is None and sweep_id is not None:
        cancel = sweep_token(sweep_id)  # set by cancel_sweep on this worker
    t0 = time.perf_counter()
    parts = _threads.run(
        threads, lambda: reduce_group(spec, blocks, reducers, hints, cancel, sweep_id)
    )
    return parts, time.perf_counter() - t0


def noop() -> None:
    """A task that does nothing: the engine times a few to learn an executor's cost per task."""


# -- shipping the spec to process workers ---------------------------------------------------
_cache: dict[str, SweepSpec] = {}
_cache_lock = threading.Lock()


def _load(token: str, payload: bytes) -> Shipped:
    with _cache_lock:
        spec = _cache.get(token)
        if spec is None:
            spec = pickle.loads(payload)
            _cache.clear()  # one sweep at a time per worker process is the common case
            _cache[token] = spec
    return Shipped(token, spec)


class Shipped:
    """A spec sent to process workers: unpickled (and its scene's hierarchy built) once per
    worker process, then taken from a cache for every later task of the same sweep."""

    def __init__(self, token: str, spec: SweepSpec, payload: bytes | None = None):
        self.token = token
        self.spec = spec
        self._payload = payload

    def __reduce__(self):
        if self._payload is None:
            self._payload = pickle.dumps(self.spec, protocol=pickle.HIGHEST_PROTOCOL)
        return (_load, (self.token, self._payload))
