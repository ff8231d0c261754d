"""What a reducer is: how one block reduces to a partial, and how partials merge.

A reducer turns a :class:`~opah.engine.block.BlockData` into a *partial* (a small,
picklable value) and merges partials. ``merge`` must be associative and commutative, exactly,
not just up to rounding: the engine merges partials in whatever order blocks complete, and
the result must be bitwise the same. Integer counts, exact sums (:mod:`opah.engine.exact`),
fixed-bucket histograms, sets sorted canonically and top-K lists with a total order all
qualify.
"""

from __future__ import annotations

from typing import Any


class Reducer:
    """Base class. Subclasses set ``name`` and implement empty/block/merge/result."""

    name = ""
    #: True when the reducer needs the metrics of every valid curve: then the engine cannot
    #: skip metrics by the certified bound (only the best-K reducer can prune).
    needs_every_valid_curve = False

    def empty(self, spec) -> Any:
        raise NotImplementedError

    def block(self, data) -> Any:
        raise NotImplementedError

    def merge(self, a, b) -> Any:
        raise NotImplementedError

    def prepare(self, spec) -> Reducer:
        """This reducer, with what it fixes before any block runs (e.g. the ε-archive's box
        widths from a pilot of the stream); on the client, once per sweep."""
        return self

    def result(self, spec, partial) -> Any:
        """The public value of the final partial (the partial itself by default)."""
        return partial

    def hint(self, partial, previous=None) -> Any:
        """What blocks may use to skip work, from a partial and the hint they were given
        (None: no hint). A hint may only let a block drop what cannot change the final
        result, e.g. the best-K threshold or known front points."""
        return None

    def tighter(self, a, b) -> Any:
        """One hint that holds what two valid hints hold (e.g. the smaller threshold). The
        default keeps ``a``: always valid, it only forgoes ``b``'s savings."""
        return a

    def polygon_order(self, spec) -> list[int] | None:
        """The polygons in the order in which this reducer's hints tighten fastest (None: no
        preference). The engine follows it when no reducer streams; since merges are exact,
        the result never depends on it, only the work does."""
        return None

    def __repr__(self) -> str:
        return f"{type(self).__name__}()"
