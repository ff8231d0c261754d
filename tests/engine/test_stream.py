"""The λ stream drawn by the Rust core is numpy's, bit for bit (docs/determinism.md).

numpy is the reference: every expected value below is computed by numpy's own SeedSequence,
PCG64 and Generator.random, written out here from the stream's definition.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import opah
from opah import _core
from opah.curve.shape import ShapeBox
from opah.engine.stream import Stream, root_seed, seed_words
from opah.errors import OpahError
from opah.paper.examples import paper

BOX = paper(1).shape_box


def numpy_block(root: np.random.SeedSequence, k: int, b: int, n: int) -> np.ndarray:
    ss = np.random.SeedSequence(
        root.entropy, spawn_key=(*root.spawn_key, k, b), pool_size=root.pool_size
    )
    return np.random.Generator(np.random.PCG64(ss)).random((n, 6))


def numpy_pairs(box: ShapeBox, u: np.ndarray) -> np.ndarray:
    lo, hi = np.asarray(box.low), np.asarray(box.high)
    out = [lo + u[:, s] * (hi - lo) for s in (slice(0, 3), slice(3, 6))]
    return np.stack([np.clip(x, np.nextafter(lo, hi), np.nextafter(hi, lo)) for x in out])


ROOTS = [
    0,
    1,
    12345,
    2**32 - 1,
    2**32,
    2**64 + 5,
    2**200 + 3,
    np.random.SeedSequence([1, 2, 3]),
    np.random.SeedSequence(np.array([7, 2**31, 0], dtype=np.uint32)),
    np.random.SeedSequence(np.array([2**40, 3], dtype=np.uint64)),
    np.random.SeedSequence(7, spawn_key=(3,)),
    np.random.SeedSequence(9, pool_size=8),
    np.random.SeedSequence(5, spawn_key=(2**40, 0), pool_size=6),
    np.random.SeedSequence(),  # 128 bits of fresh OS entropy
    np.random.SeedSequence(11).spawn(3)[2],
]


@pytest.mark.parametrize("seed", ROOTS, ids=repr)
@pytest.mark.parametrize("block_size", [1, 7, 8192])
def test_core_draws_are_numpys(seed, block_size):
    root = root_seed(seed)
    # Block 2**32 + 1 is the last one, shorter than the others when block_size > 1.
    s = Stream(root, (2**32 + 2) * block_size - block_size // 2, BOX, block_size=block_size)
    for k, b in [(0, 0), (3, 1), (2**33, 2), (1, 2**32 + 1)]:
        n = s.block_rows(b)[1]
        u = numpy_block(root, k, b, n)
        got = s.unit(k, b)
        assert got.shape == (n, 6) and got.dtype == np.float64
        np.testing.assert_array_equal(got, u)
        pairs = s.pair_shapes(k, b)
        assert pairs.flags.c_contiguous and pairs.shape == (2, n, 3)
        np.testing.assert_array_equal(pairs, numpy_pairs(BOX, u))
        a, b_ = s.shapes(k, b)
        np.testing.assert_array_equal(np.stack([a, b_]), pairs)


@settings(max_examples=60, deadline=None)
@given(
    entropy=st.one_of(
        st.integers(0, 2**130), st.lists(st.integers(0, 2**70), min_size=0, max_size=6)
    ),
    key=st.lists(st.integers(0, 2**66), max_size=4),
    pool=st.integers(4, 9),
    n=st.integers(0, 40),
)
def test_core_seed_sequence_and_pcg64_match_numpy(entropy, key, pool, n):
    ss = np.random.SeedSequence(entropy, spawn_key=tuple(key), pool_size=pool)
    words, spawn = seed_words(entropy), seed_words(tuple(key))
    assert words is not None and spawn is not None
    got = _core.stream_unit(words, spawn, pool, n)
    np.testing.assert_array_equal(got, np.random.Generator(np.random.PCG64(ss)).random((n, 6)))


@settings(max_examples=40, deadline=None)
@given(
    low=st.lists(st.floats(-1e6, 1e6), min_size=3, max_size=3),
    span=st.lists(st.floats(1e-9, 1e6), min_size=3, max_size=3),
    seed=st.integers(0, 2**64),
)
def test_map_into_the_box_matches_from_unit(low, span, seed):
    box = ShapeBox(tuple(low), tuple(lo + s for lo, s in zip(low, span, strict=True)))
    u = np.random.default_rng(seed).random((50, 6))
    u[0] = 0.0
    u[1] = np.nextafter(1.0, 0.0)  # the largest variate random() can return
    want = np.stack([box.from_unit(u[:, :3]), box.from_unit(u[:, 3:])])
    np.testing.assert_array_equal(_core.unit_shapes(u, box.low, box.high), want)
    np.testing.assert_array_equal(want, numpy_pairs(box, u))
    assert (want > np.asarray(box.low)).all() and (want < np.asarray(box.high)).all()


def test_bad_pool_and_rows_are_errors():
    with pytest.raises(OpahError, match="pool_size"):
        _core.stream_unit([1], [], 3, 5)
    with pytest.raises(OpahError, match=r"u.*\(n, 6\)"):
        _core.unit_shapes(np.zeros((4, 3)), BOX.low, BOX.high)


def test_plan_is_the_same_with_numpy_draws(monkeypatch):
    """End to end: a plan whose draws come from numpy (the fallback path) equals the core's."""
    sc = paper(1, candidates=[[0, 1], [14, 15]], samples=700)
    core = opah.plan(sc, seed=4, keep=30)
    monkeypatch.setattr(Stream, "_core_key", lambda self, *key: None)
    ref = opah.plan(sc, seed=4, keep=30)
    assert core.pair == ref.pair
    for name in ("valid_curves", "valid_pairs"):
        np.testing.assert_array_equal(core.counts[name], ref.counts[name])
    for col in ("polygon", "sample", "shape", "partner_shape", "op_sum", "cluster"):
        np.testing.assert_array_equal(getattr(core.candidates, col), getattr(ref.candidates, col))
