"""The draws of the ``"free"`` family: per sample, a control polygon and its pair (λ, λ*).

The paper's families draw λ on a few fixed polygons (:mod:`opah.engine.stream`). A free
polygon (start, A, B, goal) has its inner control points drawn with λ, so every sample is
its own polygon, and the pair (λ, λ*) of a sample lies on that polygon: the OPA-H pairing
keeps its meaning inside each polygon. The family is one *slot* (polygon index 0) of
``samples`` samples, cut into blocks of :data:`~opah.engine.stream.BLOCK_SIZE` as any polygon.

Block ``b``, for a root ``numpy.random.SeedSequence`` ``root``:

* ``"uniform"``: ``rng = Generator(PCG64(SeedSequence(root.entropy, spawn_key=root.spawn_key
  + (FREE_KEY, b))))``; ``u = rng.random((n, 12))``;
* ``"sobol"``: one scrambled 12-D Sobol sequence seeded with ``Generator(PCG64(SeedSequence(
  root.entropy, spawn_key=root.spawn_key + (FREE_KEY,))))``; block b holds its points
  b·BLOCK_SIZE … b·BLOCK_SIZE + n − 1.

Columns 0–5 of ``u`` give λ and λ* exactly as the paper's stream maps its six
(:func:`opah._core.unit_shapes`), columns 6–8 and 9–11 two points of the region through
:meth:`opah.control_region.ControlRegion.points`; A is the one whose projection on
goal − start is smaller (ties keep the first), B the other. :data:`FREE_KEY` keeps these draws apart
from a paper polygon's (whose spawn keys are small polygon indices). Sample s lives in block
s // BLOCK_SIZE at row s % BLOCK_SIZE, so any kept sample's polygon is regenerated from its
index alone (:meth:`FreeStream.polygons_of`). Nothing depends on threads, workers or
executor.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .. import _core
from ..control_region import ControlRegion
from ..curve.shape import ShapeBox
from .stream import BLOCK_SIZE, SAMPLINGS, Blocks, Stream, block_seed

#: The first spawn-key word of the free family's blocks ("free" in ASCII).
FREE_KEY = 0x66726565
#: Uniform variates per sample: λ (3), λ* (3), A (3), B (3).
WIDTH = 12


@dataclass(frozen=True)
class FreeStream(Blocks):
    """The free family's draws: root seed, samples, the λ box, the control region, the
    chord's ends, the method and the block size (see the module doc)."""

    seed: np.random.SeedSequence
    samples: int
    box: ShapeBox
    region: ControlRegion
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    sampling: str = "uniform"
    block_size: int = BLOCK_SIZE

    def __post_init__(self):
        # The paper's stream validates the method and the block size the same way.
        Stream(self.seed, self.samples, self.box, self.sampling, self.block_size)
        if self.sampling not in SAMPLINGS:  # pragma: no cover - Stream checked it
            raise AssertionError(self.sampling)

    def _key(self, *key: int) -> np.random.SeedSequence:
        return block_seed(self.seed, FREE_KEY, *key)

    def unit(self, block: int) -> np.ndarray:
        """(n, 12) the block's uniform variates in [0, 1)."""
        first, n = self.block_rows(block)
        if self.sampling == "uniform":
            return np.random.Generator(np.random.PCG64(self._key(block))).random((n, WIDTH))
        # Lazy: scipy.stats adds about 2 s to `import opah`; only Sobol draws need it.
        from scipy.stats import qmc

        eng = qmc.Sobol(
            WIDTH, scramble=True, seed=np.random.Generator(np.random.PCG64(self._key()))
        )
        if first:
            eng.fast_forward(first)
        with warnings.catch_warnings():  # balance warnings for n not a power of 2
            warnings.simplefilter("ignore", UserWarning)
            return eng.random(n)

    def draw(self, block: int) -> tuple[np.ndarray, np.ndarray]:
        """(shapes (2, n, 3) λ and λ*, polygons (n, 4, 3) start, A, B, goal) of a block,
        C-contiguous."""
        u = self.unit(block)
        box = self.box
        shapes = _core.unit_shapes(np.ascontiguousarray(u[:, :6]), box.low, box.high)
        n = len(u)
        polys = np.empty((n, 4, 3))
        polys[:, 0] = self.start
        a, b = self.region.points(u[:, 6:9]), self.region.points(u[:, 9:12])
        # A is the point nearer the start along the chord: a polygon that doubles back
        # (B before A) only makes a loop, so the pair is ordered, not redrawn.
        d = np.subtract(self.goal, self.start)
        swap = (a @ d) > (b @ d)
        polys[:, 1] = np.where(swap[:, None], b, a)
        polys[:, 2] = np.where(swap[:, None], a, b)
        polys[:, 3] = self.goal
        return shapes, polys

    def pair_shapes(self, polygon: int, block: int) -> np.ndarray:
        """(2, n, 3) the block's λ and λ* (``polygon`` is the family's one slot, 0)."""
        return self.draw(block)[0]

    def polygons_of(self, samples) -> np.ndarray:
        """(K, 4, 3) the polygons of sample indices ``samples`` (K,), regenerated."""
        samples = np.asarray(samples, dtype=np.int64)
        out = np.empty((len(samples), 4, 3))
        blocks = samples // self.block_size
        for b in np.unique(blocks):
            sel = blocks == b
            out[sel] = self.draw(int(b))[1][samples[sel] % self.block_size]
        return out
