"""The route search's motion check (Python floats, run thousands of times per search) gives
the bits of the segment's certified clearance it stands for."""

from __future__ import annotations

from itertools import pairwise

import numpy as np

import opah
from opah.planning.fit import Segment, line_points
from opah.planning.ompl_route import _segment_bound


def test_the_motion_check_is_the_segments_certified_clearance_bit_for_bit():
    rng = np.random.default_rng(7)
    for name in ("narrow_slot", "random_spheres", "shelf"):
        sc = opah.examples.scene(name)
        core = sc.obstacles.core
        lo, hi = sc.start.min() - 0.5, sc.goal.max() + 0.5
        pts = rng.uniform(lo, hi, (300, 3)) * rng.choice([1e-6, 1.0, 1e3], (300, 1))
        for p, q in pairwise(pts):
            tp, tq = tuple(p.tolist()), tuple(q.tolist())
            assert _segment_bound(tp, tq, core) == Segment.of(line_points(p, q)).bound(core)
