"""The exact front and the ε-archive's inputs against numpy: a block culled by a hint keeps
the front of what no hint point dominates, and the blocks still merge to the brute-force
front; hints are points (boxes) of the partial and the previous hint, at most
``hint_size``; the pilot's objectives are the documented curves' own; a flat or empty pilot
falls back to the magnitude."""

from __future__ import annotations

import numpy as np
import pytest
from reducer_truth import PAPER_OBJECTIVES, every_curve, scenario, spec_of

import opah
from opah.engine import EpsilonFront, Front, ParetoFront
from opah.engine.block import BlockData
from opah.engine.reducers import epsilon as E
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream


def _dominated(by: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(len(f),) bool, brute force: some row of ``by`` is ≤ in all and < in one."""
    le = (by[None, :, :] <= f[:, None, :]).all(axis=2)
    lt = (by[None, :, :] < f[:, None, :]).any(axis=2)
    return (le & lt).any(axis=1)


def _points(truth, blocks, spec):
    """(objectives (n, 4), [(polygon, sample, side)]) of the valid curves of ``blocks``."""
    objs, ids = [], []
    for k, b in blocks:
        first, n = spec.stream.block_rows(b)
        for s in (0, 1):
            rows = first + np.flatnonzero(truth.valid[k][s][first : first + n])
            o = np.stack([truth.metrics[k][s][m] for m in PAPER_OBJECTIVES], axis=1)
            objs.append(o[rows])
            ids += [(k, int(i), s) for i in rows]
    return np.concatenate(objs), ids


@pytest.fixture
def sweep():
    sc = scenario()
    spec = spec_of(sc)
    return sc, spec, every_curve(sc, spec)


def test_a_hinted_block_keeps_what_no_hint_point_dominates_and_the_blocks_merge_to_the_front(
    sweep,
):
    _sc, spec, truth = sweep
    every, ids = _points(truth, spec.blocks(), spec)
    front = ~_dominated(every, every)
    red = ParetoFront(hint_size=16)
    hint = red.hint(Front(objectives=every[front][::7]))  # valid curves, some on the front
    total = red.empty(spec)
    for kb in spec.blocks()[::-1]:
        got = red.block(BlockData(spec, *kb, {"pareto": hint}))
        pts, bid = _points(truth, [kb], spec)
        keep = ~_dominated(pts, pts) & ~_dominated(hint, pts)
        want = sorted(i for i, ok in zip(bid, keep, strict=True) if ok)
        assert (
            list(zip(got.polygon.tolist(), got.sample.tolist(), got.side.tolist(), strict=True))
            == want
        )
        where = {i: n for n, i in enumerate(bid)}
        np.testing.assert_array_equal(got.objectives, pts[[where[i] for i in want]])
        for row, (k, i, s) in enumerate(want):
            np.testing.assert_array_equal(got.shape[row], truth.shape[k][s][i])
        total = red.merge(got, total)
    want = sorted(i for i, ok in zip(ids, front, strict=True) if ok)
    assert (
        list(zip(total.polygon.tolist(), total.sample.tolist(), total.side.tolist(), strict=True))
        == want
    )
    assert total.exact and len(want) > 10
    # Without a hint, the same front.
    plain = red.empty(spec)
    for kb in spec.blocks():
        plain = red.merge(plain, red.block(BlockData(spec, *kb)))
    assert plain == total


def test_front_hints_are_points_of_the_partial_and_the_previous_hint():
    rng = np.random.default_rng(6)
    f = rng.uniform(size=(3000, 4))
    f = f[~_dominated(f, f)]  # a partial is a front
    prev = f[:40] + 0.01
    assert len(f) > 100
    red = ParetoFront(hint_size=25)
    for previous in (None, prev[:0], prev):
        h = red.hint(Front(objectives=f), previous)
        pool = f if previous is None else np.concatenate([previous, f])
        assert len(h) == 25
        assert {tuple(r) for r in h} <= {tuple(r) for r in pool}
    small = ParetoFront(hint_size=500)
    h = small.hint(Front(objectives=f), prev)
    assert len(h) == len(f) + 40 <= 500  # all of them, fewer than hint_size
    t = red.tighter(f[:100], prev)
    assert len(t) == 25 and {tuple(r) for r in t} <= {
        tuple(r) for r in np.concatenate([f[:100], prev])
    }
    assert len(small.tighter(f[:10], prev[:5])) == 15


def test_epsilon_hints_are_the_boxes_with_the_least_index_sums():
    rng = np.random.default_rng(7)
    obj = rng.uniform(0, 10, (200, 4))
    red = EpsilonFront(widths=[0.5, 1.0, 2.0, 0.25], lo=[0.0, -1.0, 0.0, 0.5], hint_size=10)
    f = Front(
        np.zeros(200, np.int64),
        np.arange(200, dtype=np.int64),
        np.zeros(200, np.int64),
        obj,
        np.zeros((200, 3)),
    )
    boxes = np.floor((obj - [0.0, -1.0, 0.0, 0.5]) / [0.5, 1.0, 2.0, 0.25])
    prev = boxes[:30] - 3
    for previous, pool in ((None, boxes), (prev[:0], boxes), (prev, np.concatenate([prev, boxes]))):
        h = red.hint(f, previous)
        sums = np.sort(pool.sum(axis=1))
        np.testing.assert_array_equal(np.sort(h.sum(axis=1)), sums[:10])
        assert {tuple(r) for r in h} <= {tuple(r) for r in pool}
    assert len(red.hint(Front(), None)) == 0
    np.testing.assert_array_equal(red.hint(Front(), prev[:4]), prev[:4])
    t = red.tighter(boxes[:50], prev)
    np.testing.assert_array_equal(
        np.sort(t.sum(axis=1)), np.sort(np.concatenate([boxes[:50], prev]).sum(axis=1))[:10]
    )
    assert red.tighter(prev, prev) is prev
    assert len(red.tighter(prev[:3], boxes[:4])) == 7


def test_the_pilot_is_block_0s_first_pairs_of_evenly_spaced_polygons():
    from engine_sweeps import many_polygons

    for sc, block in ((scenario(), 512), (many_polygons(samples=300), 512), (scenario(), 64)):
        spec = SweepSpec(
            sc, Stream(np.random.SeedSequence(3), sc.samples, sc.shape_box, block_size=block)
        )
        m = spec.n_polygons
        picks = range(m) if m <= 16 else sorted({round(j * (m - 1) / 15) for j in range(16)})
        want = []
        for k in picks:
            both = spec.stream.pair_shapes(k, 0)[:, :256]
            n = min(256, block, sc.samples)
            assert both.shape[1] == n
            met = opah.batch_metrics(spec.polygons[k], both.reshape(-1, 3), domain="any")
            want.append(np.stack([met[o] for o in PAPER_OBJECTIVES], axis=1))
        want = np.concatenate(want)
        got = E.pilot_objectives(spec)
        np.testing.assert_array_equal(got, want[np.isfinite(want).all(axis=1)])
        red = EpsilonFront().prepare(spec)
        np.testing.assert_array_equal(red.lo, want.min(axis=0))
        np.testing.assert_array_equal(red.widths, 1e-3 * (want.max(axis=0) - want.min(axis=0)))


def test_a_flat_or_empty_pilot_takes_the_magnitude_as_its_range(sweep, monkeypatch):
    _, spec, _ = sweep
    flat = np.array([[2.0, -0.25, 0.0, 5.0]] * 3 + [[2.0, -0.25, 0.0, 7.0]])
    monkeypatch.setattr(E, "pilot_objectives", lambda spec: flat)
    red = EpsilonFront(relative=0.1).prepare(spec)
    np.testing.assert_array_equal(red.lo, flat[0])
    np.testing.assert_array_equal(red.widths, [0.2, 0.1, 0.1, 0.2])
    monkeypatch.setattr(E, "pilot_objectives", lambda spec: np.zeros((0, 4)))
    red = EpsilonFront(relative=[0.1, 0.2, 0.3, 0.4]).prepare(spec)
    np.testing.assert_array_equal(red.lo, np.zeros(4))
    np.testing.assert_array_equal(red.widths, [0.1, 0.2, 0.3, 0.4])
    given = EpsilonFront(widths=[1, 2, 3, 4]).prepare(spec)
    np.testing.assert_array_equal(given.widths, [1, 2, 3, 4])
    np.testing.assert_array_equal(given.lo, np.zeros(4))
    fixed = EpsilonFront(widths=[1, 2, 3, 4], lo=[9, 9, 9, 9])
    assert fixed.prepare(spec) is fixed
    keep_lo = EpsilonFront(lo=[9, 8, 7, 6], hint_size=5).prepare(spec)
    np.testing.assert_array_equal(keep_lo.lo, [9, 8, 7, 6])
    assert keep_lo.hint_size == 5 and keep_lo.relative.tolist() == [1e-3] * 4


def test_the_archive_result_carries_its_widths_and_empty_partials_merge_as_nothing(sweep):
    _, spec, _ = sweep
    red = EpsilonFront(widths=[1.0, 2.0, 3.0, 4.0], lo=np.zeros(4))
    part = red.block(BlockData(spec, 1, 2))
    assert len(part)
    for a, b in ((red.empty(spec), part), (part, red.empty(spec))):
        assert red.merge(a, b) == part
    res = red.result(spec, part)
    np.testing.assert_array_equal(res.widths, [1.0, 2.0, 3.0, 4.0])
    assert not res.exact
    for k in Front._FIELDS:
        np.testing.assert_array_equal(getattr(res, k), getattr(part, k))
    with pytest.raises(RuntimeError, match="prepare"):
        EpsilonFront().boxes(np.zeros((1, 4)))
    assert len(red.archive(Front())) == 0
