"""How blocks become tasks: group sizes, hints shared within a process, the worker's heap."""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
import textwrap

import pytest

from opah.engine import BestPairs, EpsilonFront
from opah.engine.grouping import GROWTH, MAX_GROUP, OVERHEAD, STEADY, TAIL, Groups
from opah.engine.run import LIVE_SWEEPS, shared_hints, tighter


def _all_groups(g: Groups, seconds_per_block: float) -> list[list]:
    out = []
    while g:
        grp = g.take()
        out.append(grp)
        g.record(len(grp), seconds_per_block * len(grp))
    return out


def test_groups_cover_every_block_once_in_order():
    blocks = [(k, b) for k in range(7) for b in range(53)]
    for cost in (0.0, 1e-4, 5e-3, 1.0):
        for workers in (1, 2, 9):
            groups = _all_groups(Groups(blocks, workers, cost), 3e-3)
            assert [b for g in groups for b in g] == blocks
            assert all(1 <= len(g) <= MAX_GROUP for g in groups)


def test_groups_start_with_one_block_grow_step_by_step_and_reach_the_target():
    blocks = list(range(100_000))
    g = Groups(blocks, 2, task_cost=4e-3)
    sizes = [len(x) for x in _all_groups(g, 3e-3)]
    assert sizes[:4] == [1, GROWTH, GROWTH**2, GROWTH**3]
    want = math.ceil(4e-3 / STEADY / 3e-3)  # cost per task = STEADY of the task's time
    assert max(sizes) == want
    assert all(b <= GROWTH * a for a, b in itertools.pairwise(sizes))
    # The end: no group is larger than what is left over twice the workers, nor smaller
    # than the size at which the cost per task is TAIL of the task's time (but the rest).
    floor = math.ceil(4e-3 / TAIL / 3e-3)
    left = len(blocks)
    for i, s in enumerate(sizes):
        assert s <= max(floor, math.ceil(left / 4))
        if i >= sizes.index(want):
            assert s >= min(floor, left)
        left -= s
    assert 1 < sizes[-1] <= floor


def _lanes_share(polygons: int, per_polygon: int, cost: float, per_block: float) -> float:
    """The scheduling share of a sweep on two 1-thread workers (the benchmarks' cluster), as
    the engine runs it: the seed task alone, then a window of 2 tasks per worker, each task
    taking ``per_block`` seconds per block."""
    from collections import deque

    from opah.engine.grouping import Lanes

    blocks = [(k, b) for k in range(polygons) for b in range(per_polygon)]
    lanes = Lanes(blocks, ["tcp://a:1", "tcp://b:1"], cost)
    inflight: deque = deque()
    while lanes or inflight:
        while lanes and len(inflight) < (4 if lanes.count else 1):
            group, w, lane = lanes.take()
            inflight.append((w, lane, len(group)))
        w, lane, n = inflight.popleft()
        lanes.record(w, lane, n, per_block * n)
    return cost * lanes.count / (len(blocks) * per_block)


@pytest.mark.parametrize(
    ("per_polygon", "ratio"),
    [
        # Sweeps with the default reducers at 10⁵, 2×10⁵, 10⁶ and 10⁷ pairs per polygon
        # (13, 25, 123, 1221 blocks): blocks of 50-100 ms, tasks of 2.6-12.7 ms measured.
        *[(n, r) for n in (13, 25, 123, 1221) for r in (1 / 40, 1 / 12)],
        # Plans at 10⁶ and 10⁷: pruned blocks of 4-9 ms.
        (123, 0.3),
        (123, 0.625),
        (1221, 1.25),
    ],
)
def test_scheduling_takes_at_most_its_share_at_the_benchmark_sizes(per_polygon, ratio):
    # cost / per_block = ratio: the grouping depends only on it.
    share = _lanes_share(10, per_polygon, cost=ratio * 0.06, per_block=0.06)
    assert share <= OVERHEAD, share


def test_in_process_groups_are_single_blocks():
    assert {len(x) for x in _all_groups(Groups(list(range(50)), 1, 0.0, single=True), 1.0)} == {1}


def test_shared_hints_keep_the_tightest_and_forget_old_sweeps():
    reds = (BestPairs(5),)
    assert tighter(reds, {"best": 3.0}, {"best": 2.0}) == {"best": 2.0}
    assert tighter(reds, {}, {"best": 2.0}) == {"best": 2.0}
    assert tighter(reds, {"best": 3.0}, None) == {"best": 3.0}
    assert shared_hints("s0", reds, {"best": 9.0}, {"best": 4.0}) == {"best": 4.0}
    assert shared_hints("s0", reds, {"best": 9.0}) == {"best": 4.0}  # another task, same sweep
    assert shared_hints("s0", reds, {"best": 1.0}) == {"best": 1.0}
    assert shared_hints("other", reds, {"best": 9.0}) == {"best": 9.0}
    for i in range(LIVE_SWEEPS + 1):
        shared_hints(f"n{i}", reds, {}, {"best": 0.0})
    assert shared_hints("s0", reds, {"best": 9.0}) == {"best": 9.0}  # evicted
    assert shared_hints(None, reds, {"best": 9.0}, {"best": 1.0}) == {"best": 1.0}


def test_front_hints_combine_to_at_most_hint_size_boxes():
    import numpy as np

    red = EpsilonFront(widths=[1, 1, 1, 1], lo=np.zeros(4), hint_size=8)
    a = np.arange(24, dtype=float).reshape(6, 4)
    assert len(red.tighter(a, a[::-1] + 1)) == 8


CHILD = textwrap.dedent(
    """
    import resource
    import numpy as np
    from opah.engine import allocator

    def faults():
        return resource.getrusage(resource.RUSAGE_SELF).ru_minflt

    def churn():  # a block's worth of 0.4 MiB arrays, allocated and freed
        for _ in range(200):
            a = np.ones((8192, 6))
            del a

    churn()
    f0 = faults(); churn(); before = faults() - f0
    set_now = allocator.restore_dynamic_thresholds()
    churn()
    f0 = faults(); churn(); after = faults() - f0
    print(before, after, set_now)
    """
)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_dask_heap_setting_is_undone_in_a_worker_process():
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path), MALLOC_TRIM_THRESHOLD_="65536")
    out = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    before, after, set_now = int(out[0]), int(out[1]), out[2]
    assert set_now == "True"
    # 200 arrays of 96 pages: with the variable each one faults its pages in again.
    assert before >= 200 * 90 and after < 200, (before, after)
    env.pop("MALLOC_TRIM_THRESHOLD_")
    out = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    assert out[2] == "False"  # nothing to undo: left alone


def test_lanes_deal_polygons_to_workers_and_cover_every_block_once():
    from collections import deque

    from opah.engine.grouping import Lanes

    order = [3, 0, 2, 1, 4]  # the sweep's polygon order
    blocks = [(k, b) for k in order for b in range(200)]
    lanes = Lanes(blocks, ["tcp://a:1", "tcp://b:1"], task_cost=1e-3)
    seen, where = [], {}
    inflight: deque = deque()
    first = None
    while lanes or inflight:
        while lanes and len(inflight) < (4 if seen else 1):  # a window of 2 per worker
            group, w, lane = lanes.take()
            first = first or group
            seen += group
            inflight.append((w, lane, len(group)))
            for k, _ in group:
                where.setdefault(k, set()).add(w)
        w, lane, n = inflight.popleft()  # tasks end in the order they started
        lanes.record(w, lane, n, 3e-3 * n)
    assert first == [(3, 0)]  # the seed: the first block of the first polygon, alone
    assert sorted(seen) == sorted(blocks) and len(seen) == len(blocks)
    # Round-robin: 3, 2, 4 on worker 0's lane, 0, 1 on worker 1's; worker 1, done first,
    # then helps with the polygon worker 0 is on, and only that one.
    assert where[3] == where[2] == {0}
    assert where[0] == where[1] == {1}
    assert where[4] == {0, 1}
