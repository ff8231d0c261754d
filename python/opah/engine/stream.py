"""The λ stream of a sweep: which (λ, λ*) pair every (polygon, sample) gets.

Samples of one polygon are cut into blocks of :data:`BLOCK_SIZE` pairs (the last block of a
polygon may be shorter). The block size is part of the stream's definition, like the seed:
it never depends on the executor, the number of workers or of threads, so a result is
bitwise the same however the blocks are spread out, and any block can be regenerated alone.

Block ``b`` of polygon ``k`` (0-based), for a root ``numpy.random.SeedSequence`` ``root``
(``SeedSequence(seed)`` for an integer seed):

* ``"uniform"``: ``rng = Generator(PCG64(SeedSequence(root.entropy,
  spawn_key=root.spawn_key + (k, b))))``; ``u = rng.random((n, 6))`` with n the block's
  pair count; λ = box.low + u[:, 0:3] · (box.high − box.low) and λ* the same from
  u[:, 3:6]; then clipped one ulp inside the box (it may be open).
* ``"sobol"``: one scrambled 6-D Sobol sequence per polygon, seeded with
  ``Generator(PCG64(SeedSequence(root.entropy, spawn_key=root.spawn_key + (k,))))``;
  block b holds its points b·BLOCK_SIZE … b·BLOCK_SIZE + n − 1 (scipy's ``fast_forward``),
  mapped as above.

Sample index s of polygon k lives in block s // BLOCK_SIZE at row s % BLOCK_SIZE. (A
:class:`Stream` may be built with another block size; that defines another stream.)

The uniform draws and the map into the box run in the Rust core (``opah._core.stream_shapes``),
which reproduces numpy's SeedSequence, PCG64 and ``random()`` bit for bit; numpy stays the
reference (:meth:`Stream.unit_numpy`, and the tests compare the two). Entropy numpy accepts but
the core is not handed (a string) falls back to numpy.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..curve.shape import ShapeBox
from ..errors import OpahError

#: Pairs (λ, λ*) per block. Part of the stream's definition: changing it changes the draws.
BLOCK_SIZE = 8192
SAMPLINGS = ("uniform", "sobol")


def root_seed(seed) -> np.random.SeedSequence:
    """The root SeedSequence of an integer seed ≥ 0 or of a SeedSequence (returned as is)."""
    if isinstance(seed, np.random.SeedSequence):
        return seed
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise OpahError(f"seed: expected an integer ≥ 0 or a numpy SeedSequence, got {seed!r}")
    return np.random.SeedSequence(int(seed))


def block_seed(root: np.random.SeedSequence, *key: int) -> np.random.SeedSequence:
    """The SeedSequence of the draws named by ``key`` (a polygon and a block, say): ``root``'s
    entropy and pool size, its spawn key extended by ``key``."""
    return np.random.SeedSequence(
        root.entropy, spawn_key=(*root.spawn_key, *key), pool_size=root.pool_size
    )


def seed_record(seed: np.random.SeedSequence):
    """A JSON value naming the root seed: the integer itself, or entropy and spawn key."""
    if not seed.spawn_key and isinstance(seed.entropy, int) and seed.pool_size == 4:
        return int(seed.entropy)
    return {"entropy": seed.entropy, "spawn_key": list(seed.spawn_key)}


def seed_from_record(rec) -> np.random.SeedSequence:
    """The inverse of :func:`seed_record`."""
    if isinstance(rec, dict):
        return np.random.SeedSequence(rec["entropy"], spawn_key=tuple(rec["spawn_key"]))
    return root_seed(rec)


_MASK32 = 0xFFFFFFFF


def seed_words(value) -> list[int] | None:
    """numpy's 32-bit words of SeedSequence entropy or of a spawn key (its
    ``_coerce_to_uint32_array``): an integer ≥ 0, least significant word first (0 is [0]); a
    uint32 array as is; a sequence, each element's words in turn. None for what the core is not
    handed (strings): the caller then draws with numpy."""
    if isinstance(value, np.ndarray) and value.dtype == np.uint32:
        return [int(v) for v in value.ravel()]
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        n = int(value)
        if n < 0:
            return None
        out = [n & _MASK32]
        n >>= 32
        while n:
            out.append(n & _MASK32)
            n >>= 32
        return out
    if isinstance(value, (str, bytes, float, bool)) or not hasattr(value, "__iter__"):
        return None
    out = []
    for v in value:
        w = seed_words(v)
        if w is None:
            return None
        out.extend(w)
    return out


class Blocks:
    """``samples`` draws cut into blocks of ``block_size`` (a stream's layout)."""

    samples: int
    block_size: int

    @property
    def blocks_per_polygon(self) -> int:
        return math.ceil(self.samples / self.block_size)

    def block_rows(self, block: int) -> tuple[int, int]:
        """(first sample index, number of samples) of a block."""
        first = block * self.block_size
        return first, min(self.block_size, self.samples - first)


@dataclass(frozen=True)
class Stream(Blocks):
    """The draws of one sweep: root seed, samples per polygon, the λ box and the method."""

    seed: np.random.SeedSequence
    samples: int
    box: ShapeBox
    sampling: str = "uniform"
    block_size: int = BLOCK_SIZE

    def __post_init__(self):
        if self.sampling not in SAMPLINGS:
            raise OpahError(
                f'sampling: unknown method {self.sampling!r}; expected "uniform" or "sobol"'
            )
        b = self.block_size
        if isinstance(b, bool) or not isinstance(b, int) or b < 1:
            raise OpahError(f"block_size: expected an integer ≥ 1, got {b!r}")

    def _key(self, *key: int) -> np.random.SeedSequence:
        return block_seed(self.seed, *key)

    def _core_key(self, *key: int) -> tuple[list[int], list[int], int] | None:
        """(entropy words, spawn key words, pool size) of a block's SeedSequence for the core,
        or None (numpy draws)."""
        s = self.seed
        entropy = seed_words(s.entropy)
        spawn = seed_words((*s.spawn_key, *key))
        if entropy is None or spawn is None:
            return None
        return entropy, spawn, s.pool_size

    def unit_numpy(self, polygon: int, block: int) -> np.ndarray:
        """:meth:`unit` drawn by numpy: the definition the core reproduces."""
        first, n = self.block_rows(block)
        if self.sampling == "uniform":
            return np.random.Generator(np.random.PCG64(self._key(polygon, block))).random((n, 6))
        return self._sobol(polygon, first, n)

    def unit(self, polygon: int, block: int) -> np.ndarray:
        """(n, 6) the block's uniform variates in [0, 1): λ's three, then λ*'s."""
        first, n = self.block_rows(block)
        if self.sampling == "uniform":
            key = self._core_key(polygon, block)
            if key is None:
                return self.unit_numpy(polygon, block)
            return _core.stream_unit(*key, n)
        return self._sobol(polygon, first, n)

    def _sobol(self, polygon: int, first: int, n: int) -> np.ndarray:
        # Lazy: scipy.stats adds about 2 s to `import opah`; only Sobol/Halton draws need it.
        from scipy.stats import qmc

        rng = np.random.Generator(np.random.PCG64(self._key(polygon)))
        eng = qmc.Sobol(6, scramble=True, seed=rng)
        if first:
            eng.fast_forward(first)
        with warnings.catch_warnings():  # balance warnings for n not a power of 2
            warnings.simplefilter("ignore", UserWarning)
            return eng.random(n)

    def pair_shapes(self, polygon: int, block: int) -> np.ndarray:
        """(2, n, 3) C-contiguous: the block's λ (side 0) and λ* (side 1)."""
        box = self.box
        if self.sampling == "uniform":
            key = self._core_key(polygon, block)
            if key is not None:
                return _core.stream_shapes(*key, self.block_rows(block)[1], box.low, box.high)
        u = np.ascontiguousarray(self.unit(polygon, block))
        return _core.unit_shapes(u, box.low, box.high)

    def batch_shapes(self, pairs) -> np.ndarray:
        """(2, N, 3): :meth:`pair_shapes` of the blocks ``pairs`` [(polygon, block), …], one
        after another (one core call for uniform draws)."""
        box = self.box
        s = self.seed
        entropy, prefix = seed_words(s.entropy), seed_words(s.spawn_key)
        if self.sampling != "uniform" or entropy is None or prefix is None:
            return np.concatenate([self.pair_shapes(k, b) for k, b in pairs], axis=1)
        keys = [(int(k), int(b), self.block_rows(b)[1]) for k, b in pairs]
        return _core.stream_shapes_batch(entropy, prefix, s.pool_size, keys, box.low, box.high)

    def shapes(self, polygon: int, block: int) -> tuple[np.ndarray, np.ndarray]:
        """(λ (n, 3), λ* (n, 3)) of one block, C-contiguous."""
        both = self.pair_shapes(polygon, block)
        return both[0], both[1]
