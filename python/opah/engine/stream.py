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
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import OpahError
from ..shape import ShapeBox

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


@dataclass(frozen=True)
class Stream:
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

    @property
    def blocks_per_polygon(self) -> int:
        return math.ceil(self.samples / self.block_size)

    def block_rows(self, block: int) -> tuple[int, int]:
        """(first sample index, number of pairs) of a block."""
        first = block * self.block_size
        return first, min(self.block_size, self.samples - first)

    def _key(self, *key: int) -> np.random.SeedSequence:
        s = self.seed
        return np.random.SeedSequence(
            s.entropy, spawn_key=(*s.spawn_key, *key), pool_size=s.pool_size
        )

    def unit(self, polygon: int, block: int) -> np.ndarray:
        """(n, 6) the block's uniform variates in [0, 1): λ's three, then λ*'s."""
        first, n = self.block_rows(block)
        if self.sampling == "uniform":
            return np.random.Generator(np.random.PCG64(self._key(polygon, block))).random((n, 6))
        # Lazy: scipy.stats adds about 2 s to `import opah`; only Sobol/Halton draws need it.
        from scipy.stats import qmc

        rng = np.random.Generator(np.random.PCG64(self._key(polygon)))
        eng = qmc.Sobol(6, scramble=True, seed=rng)
        if first:
            eng.fast_forward(first)
        with warnings.catch_warnings():  # balance warnings for n not a power of 2
            warnings.simplefilter("ignore", UserWarning)
            return eng.random(n)

    def shapes(self, polygon: int, block: int) -> tuple[np.ndarray, np.ndarray]:
        """(λ (n, 3), λ* (n, 3)) of one block, C-contiguous."""
        u = self.unit(polygon, block)
        box = self.box
        return (
            np.ascontiguousarray(box.from_unit(u[:, :3])),
            np.ascontiguousarray(box.from_unit(u[:, 3:])),
        )
