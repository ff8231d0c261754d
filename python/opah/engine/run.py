"""The task a worker runs: a group of blocks reduced to one partial per reducer.

This is the only code that runs on workers. A group is a list of (polygon, block) pairs;
the hints a group starts from (e.g. the best-K threshold when the task was submitted)
tighten as its blocks complete. Grouping changes neither the draws (each block has its own
generator) nor the result (merges are exact): only how much work pruning saves.
"""

from __future__ import annotations

import pickle
import threading

from ..errors import Cancelled
from . import threads as _threads
from .block import BlockData
from .spec import SweepSpec


def reduce_group(spec: SweepSpec, blocks, reducers, hints=None, cancel=None):
    """A tuple of partials, one per reducer, merged over ``blocks``.

    ``cancel``: an optional :class:`opah.CancelToken`; once cancelled, the running core call
    and the group stop with :class:`opah.errors.Cancelled`.
    """
    # Reducers that need every valid curve's metrics run first: the best-K reducer then finds
    # those metrics cached and skips its bound-ordered evaluation.
    order = sorted(range(len(reducers)), key=lambda i: not reducers[i].needs_every_valid_curve)
    total = None
    hints = dict(hints or {})
    for k, b in blocks:
        if cancel is not None and cancel.is_cancelled:
            raise Cancelled("the sweep was cancelled")
        data = BlockData(spec, k, b, hints, cancel)
        parts = [None] * len(reducers)
        for i in order:
            parts[i] = reducers[i].block(data)
        total = (
            tuple(parts)
            if total is None
            else tuple(r.merge(a, p) for r, a, p in zip(reducers, total, parts, strict=True))
        )
        for r, p in zip(reducers, total, strict=True):
            h = r.hint(p, hints.get(r.name))
            if h is not None:
                hints[r.name] = h
    return total


def run_group(spec, blocks, reducers, hints=None, threads=None, cancel=None):
    """:func:`reduce_group` on ``threads`` core threads (see :mod:`opah.engine.threads`)."""
    if isinstance(spec, Shipped):
        spec = spec.spec
    return _threads.run(threads, lambda: reduce_group(spec, blocks, reducers, hints, cancel))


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
