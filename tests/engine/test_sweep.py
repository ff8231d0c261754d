"""opah.sweep: bitwise identity whatever the partitioning, threads or executor; reducers
against brute force; pickling of everything a task carries."""

from __future__ import annotations

import math
import pickle
import random

import numpy as np
import pytest
from engine_sweeps import BLOCK, reducers
from hypothesis import given, settings
from hypothesis import strategies as st

import opah
from opah.engine import BestPairs, MetricSummary, ParetoFront, ValidCounts
from opah.engine.block import BlockData
from opah.engine.histogram import SUB, LogHistogram
from opah.engine.pareto import nondominated
from opah.engine.run import reduce_group
from opah.engine.spec import SweepSpec
from opah.engine.stream import Stream
from opah.paper.examples import paper


@pytest.fixture(scope="module")
def scenario():
    # Three polygons of Example 1 (some curves invalid on each) and 600 pairs: 3 blocks each.
    return paper(1, candidates=[[0, 1], [14, 15], [16, 17]], samples=600, seed=7)


@pytest.fixture(scope="module")
def brute(scenario):
    """Every curve of the sweep evaluated at once, without the engine. OP is Eq. 7's weighted
    sum for each row on its own, in the batch order (two lanes: (O_J + O_d) + (O_κ + O_L),
    the order earlier versions' matrix product rounded in; a matrix product's rounding here
    would depend on the rows sharing it)."""
    from opah.objectives import objective_terms

    spec = SweepSpec(
        scenario, Stream(np.random.SeedSequence(7), 600, scenario.shape_box, block_size=BLOCK)
    )
    rows = []
    for k, p in enumerate(scenario.polygons()):
        parts = [spec.stream.shapes(k, b) for b in range(spec.stream.blocks_per_polygon)]
        a = np.concatenate([x for x, _ in parts])
        b = np.concatenate([y for _, y in parts])
        for side, sh in ((0, a), (1, b)):
            ok = opah.check_obstacles(p, sh, scenario.obstacles, scenario.margin, domain="any")
            met = opah.batch_metrics(p, sh, domain="any")
            t = objective_terms(met, scenario.chord)
            w = scenario.weights
            op = (t[:, 0] * w[0] + t[:, 2] * w[2]) + (t[:, 1] * w[1] + t[:, 3] * w[3])
            rows.append((k, side, sh, ok, met, op))
    return rows


def test_partials_merge_to_the_same_result_in_any_order_and_grouping(scenario, reference):
    spec = SweepSpec(
        scenario, Stream(np.random.SeedSequence(7), 600, scenario.shape_box, block_size=BLOCK)
    )
    reds = reducers()
    blocks = spec.blocks()
    assert len(blocks) == 9
    one = reduce_group(spec, blocks, reds)  # every block in one task
    per_block = [reduce_group(spec, [b], reds) for b in blocks]

    @settings(max_examples=12, deadline=None)
    @given(st.randoms(use_true_random=False))
    def check(rnd: random.Random):
        # A random split of the blocks into groups, each group's blocks in random order...
        order = list(range(len(blocks)))
        rnd.shuffle(order)
        cuts = sorted(rnd.sample(range(1, len(blocks)), rnd.randint(0, 4)))
        groups = [order[i:j] for i, j in zip([0, *cuts], [*cuts, len(blocks)], strict=True)]
        partials = [per_block[g[0]] for g in groups if len(g) == 1]
        partials += [
            tuple(_fold(r, [per_block[i][n] for i in g]) for n, r in enumerate(reds))
            for g in groups
            if len(g) > 1
        ]
        # ...then the groups' partials merged in another random order.
        rnd.shuffle(partials)
        total = partials[0]
        for p in partials[1:]:
            total = tuple(r.merge(a, b) for r, a, b in zip(reds, total, p, strict=True))
        for r, a, b in zip(reds, total, one, strict=True):
            assert _equal(r.result(spec, a), r.result(spec, b)), r.name

    check()
    # The engine's own result is that merge too.
    for r, a in zip(reds, one, strict=True):
        assert _equal(reference.parts[r.name], r.result(spec, a))


def _fold(r, parts):
    out = parts[0]
    for p in parts[1:]:
        out = r.merge(out, p)
    return out


def _equal(a, b) -> bool:
    from opah.engine.result import _same

    return _same(a, b)


def test_pruning_with_any_hint_keeps_the_same_best_k(scenario, reference):
    spec = SweepSpec(
        scenario, Stream(np.random.SeedSequence(7), 600, scenario.shape_box, block_size=BLOCK)
    )
    best = BestPairs(25)
    kth = float(reference.best.op_sum[-1])
    for hint in (math.inf, kth * 1.5, kth):
        parts = [best.block(BlockData(spec, k, b, {"best": hint})) for k, b in spec.blocks()]
        total = parts[0]
        for p in parts[1:]:
            total = best.merge(total, p)
        assert total == reference.best
    # A tight hint skips metrics (that is what it is for).
    loose = sum(best.block(BlockData(spec, k, b)).evaluated for k, b in spec.blocks())
    tight = sum(
        best.block(BlockData(spec, k, b, {"best": kth})).evaluated for k, b in spec.blocks()
    )
    assert tight < loose


class _ReversedBest(BestPairs):
    """Visits the polygons in the opposite of the order BestPairs prefers."""

    def polygon_order(self, spec):
        return super().polygon_order(spec)[::-1]


def test_polygon_order_changes_the_work_not_the_result(scenario, reference, small_sweep):
    # The sweep visits polygons best-first for the threshold; any other order merges to the
    # same partials, bit for bit.
    reducers = (ValidCounts(), MetricSummary(), ParetoFront(), _ReversedBest(25))
    assert small_sweep(scenario, threads=1, reducers=reducers) == reference


def test_best_pairs_order_polygons_by_the_centre_curve_op(scenario):
    from opah.objectives import op_value

    spec = SweepSpec(
        scenario, Stream(np.random.SeedSequence(7), 600, scenario.shape_box, block_size=BLOCK)
    )
    box = scenario.shape_box
    centre = tuple((np.asarray(box.low, float) + np.asarray(box.high, float)) / 2)
    op = [
        op_value(
            opah.Curve(p, centre, domain="any").metrics(),
            scenario.weights,
            scenario.chord,
            scenario.normalize,
        )
        for p in scenario.polygons()
    ]
    assert BestPairs(25).polygon_order(spec) == sorted(range(len(op)), key=lambda k: op[k])


def test_threads_do_not_change_the_result(executors_agree):
    executors_agree("threads")


def test_process_pool_gives_the_same_result(executors_agree):
    executors_agree("processes")


def test_dask_local_cluster_gives_the_same_result(executors_agree, dask_client):
    executors_agree(dask_client)


def test_best_k_equals_brute_force(reference, brute, scenario):
    m = len(scenario.polygons())
    rows = []
    for k in range(m):
        (_, _, _, ok_a, _, op_a), (_, _, _, ok_b, _, op_b) = brute[2 * k], brute[2 * k + 1]
        both = np.flatnonzero(ok_a & ok_b)
        rows += [(op_a[i] + op_b[i], k, int(i)) for i in both]
    rows.sort()
    want = rows[:25]
    got = reference.best
    np.testing.assert_array_equal(got.polygon, [k for _, k, _ in want])
    np.testing.assert_array_equal(got.sample, [i for *_, i in want])
    np.testing.assert_array_equal(got.op_sum, [v for v, *_ in want])


def test_counts_and_summary_equal_brute_force(reference, brute):
    for k in range(3):
        (_, _, _, ok_a, met_a, op_a), (_, _, _, ok_b, met_b, op_b) = brute[2 * k], brute[2 * k + 1]
        assert reference.counts.valid_curves[k] == ok_a.sum() + ok_b.sum()
        assert reference.counts.valid_pairs[k] == (ok_a & ok_b).sum()
        for name in ("length", "jerk_energy", "mean_abs_torsion", "op"):
            va = op_a if name == "op" else met_a[name]
            vb = op_b if name == "op" else met_b[name]
            v = np.concatenate([va[ok_a], vb[ok_b]])
            s = reference.summary[k][name]
            assert s.count == len(v)
            assert s.minimum == v.min() and s.maximum == v.max()
            assert s.mean == pytest.approx(math.fsum(v) / len(v), rel=1e-15)
            for q in (0.05, 0.5, 0.95):
                true = np.quantile(v, q, method="lower")
                # The bucket holding the order statistic is at most 1/SUB wide (relative).
                assert s.quantile(q) == pytest.approx(true, rel=1.0 / SUB)
    assert reference.summary["all"]["length"].count == reference.counts.valid_curves.sum()


def _brute_front(f: np.ndarray) -> set:
    """Every point against every point: kept unless some point is ≤ in all and < in one."""
    keep = set()
    for s in range(0, len(f), 256):
        c = f[s : s + 256]
        le = (f[None, :, :] <= c[:, None, :]).all(axis=2)
        lt = (f[None, :, :] < c[:, None, :]).any(axis=2)
        keep.update((s + np.flatnonzero(~(le & lt).any(axis=1))).tolist())
    return keep


def test_pareto_front_equals_brute_force_filter(reference, brute):
    objs, ids = [], []
    for k, side, _, ok, met, _ in brute:
        rows = np.flatnonzero(ok)
        objs.append(
            np.stack(
                [
                    met[n]
                    for n in ("jerk_energy", "curvature_energy", "distance_objective", "length")
                ],
                1,
            )[rows]
        )
        ids += [(k, int(i), side) for i in rows]
    f = np.concatenate(objs)
    want = sorted(ids[i] for i in _brute_front(f))
    front = reference.pareto
    got = list(zip(front.polygon.tolist(), front.sample.tolist(), front.side.tolist(), strict=True))
    assert got == want
    assert len(got) > 10


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 300), st.integers(2, 4))
def test_nondominated_matches_brute_force(seed, n, d):
    rng = np.random.default_rng(seed)
    # Rounded values: many ties and equal points, the hard cases.
    f = np.round(rng.random((n, d)) * 6) / 6
    assert set(nondominated(f).tolist()) == _brute_front(f)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(1e-300, 1e300), min_size=1, max_size=200), st.randoms(use_true_random=False)
)
def test_histogram_merges_exactly_and_brackets_values(xs, rnd):
    x = np.array(xs)
    whole = LogHistogram.of(x)
    idx = list(range(len(x)))
    rnd.shuffle(idx)
    parts = [LogHistogram.of(x[idx[i : i + 7]]) for i in range(0, len(x), 7)]
    rnd.shuffle(parts)
    total = LogHistogram()
    for p in parts:
        total = total.merge(p)
    assert total == whole
    q = np.quantile(x, 0.5, method="lower")
    assert whole.quantile(0.5) == pytest.approx(q, rel=1.0 / SUB)


@pytest.mark.parametrize("sigma", [0.05, 1.0, 40.0])
def test_histograms_of_a_sweeps_spans_merge_to_the_whole(sigma):
    # Narrow spans take the dense count, wide ones np.unique: both give the whole's buckets.
    rng = np.random.default_rng(5)
    x = rng.lognormal(0.0, sigma, 20_000)
    x = np.concatenate([x[np.isfinite(x) & (x > 0)], np.zeros(3)])
    whole = LogHistogram.of(x)
    total = LogHistogram()
    for part in np.array_split(rng.permutation(x), 9):
        total = LogHistogram.of(part).merge(total)
    assert total == whole and total.zeros == 3
    assert total.ids.dtype == total.counts.dtype == np.int64


def test_seed_sequence_and_int_seed(scenario):
    a = opah.sweep(scenario, 300, seed=3, reducers=("counts", "best"), keep=5)
    b = opah.sweep(
        scenario, 300, seed=np.random.SeedSequence(3), reducers=("counts", "best"), keep=5
    )
    assert _equal(a.parts, b.parts) and a.seed == b.seed == 3
    c = opah.sweep(
        scenario,
        300,
        seed=np.random.SeedSequence(3, spawn_key=(1,)),
        reducers=("counts", "best"),
        keep=5,
    )
    assert c.seed == {"entropy": 3, "spawn_key": [1]}
    assert not np.array_equal(c.best.shape, a.best.shape)


def test_progress_over_blocks_and_bad_arguments(scenario):
    calls = []
    opah.sweep(
        scenario,
        600,
        reducers=("counts",),
        progress=lambda d, t: calls.append((d, t)),
        block_size=BLOCK,
    )
    assert calls == [(i, 9) for i in range(1, 10)]
    with pytest.raises(opah.OpahError, match="reducers"):
        opah.sweep(scenario, 10, reducers=("nope",))
    with pytest.raises(opah.OpahError, match="executor"):
        opah.sweep(scenario, 10, executor=object())
    with pytest.raises(opah.OpahError, match="threads"):
        opah.sweep(scenario, 10, threads=0)
    with pytest.raises(opah.OpahError, match="seed"):
        opah.sweep(scenario, 10, seed=-1)


def test_thread_count_from_the_environment(monkeypatch):
    from opah.engine import threads

    monkeypatch.setenv("OPAH_NUM_THREADS", "1")
    assert threads.resolve(None) == 1 and threads.resolve(2) == 2
    monkeypatch.setenv("OPAH_NUM_THREADS", "many")
    with pytest.raises(opah.OpahError, match="OPAH_NUM_THREADS"):
        threads.resolve(None)
    monkeypatch.delenv("OPAH_NUM_THREADS")
    assert threads.resolve(None) is None
    assert opah.sweep(paper(1), 50).parts.keys() == {"counts", "summary", "best", "pareto"}


def test_threads_as_many_as_the_global_pools_take_it(scenario):
    # The same threads, and two tasks at a time on them (one task's Python runs while the
    # other's core call holds the cores); other counts get a pool of their own, one task.
    from opah import _core
    from opah.engine import threads
    from opah.engine.executors import InProcess

    n = _core.global_threads()
    assert threads.pool_of(n) is None and threads.pool_of(n + 1) == n + 1
    assert threads.pool_of(None) is None
    spec = SweepSpec(scenario, Stream(np.random.SeedSequence(7), 10, scenario.shape_box))
    same, other = InProcess(spec, (), n), InProcess(spec, (), n + 1)
    try:
        assert (same.threads, same.window) == (None, 2)
        assert (other.threads, other.window) == (n + 1, 1)
    finally:
        same.close()
        other.close()


def test_memory_does_not_grow_with_samples(scenario):
    """The planner's reducers keep O(K) state: the partial of 40 blocks per polygon is as small
    as of one block per polygon (counts are per polygon held)."""
    spec = SweepSpec(
        scenario,
        Stream(np.random.SeedSequence(1), 40 * BLOCK, scenario.shape_box, block_size=BLOCK),
    )
    reds = (ValidCounts(), BestPairs(10))
    one = reduce_group(spec, [(k, 0) for k in range(spec.n_polygons)], reds)
    many = reduce_group(spec, spec.blocks(), reds)
    assert len(pickle.dumps(many)) <= len(pickle.dumps(one)) + 64


# -- pickling -------------------------------------------------------------------------------
def test_everything_a_task_carries_pickles(tmp_path, reference):
    from opah.robot import gen3
    from opah.scene import Box, Capsule, ConvexHull, Mesh, Point, PointCloud, Scene, Sphere

    trimesh = pytest.importorskip("trimesh")
    path = tmp_path / "box.stl"
    trimesh.creation.box(extents=(1, 2, 3)).export(path)
    rng = np.random.default_rng(0)
    obstacles = [
        Point([1, 2, 3]),
        Sphere([0, 0, 0], 1.5),
        Box([1, 1, 1], [1, 2, 3], rotation=(0.9, 0.1, 0.3, 0.2)),
        Capsule([0, 0, 0], [1, 1, 1], 0.2),
        ConvexHull(rng.random((12, 3))),
        Mesh.from_file(path),
        PointCloud(rng.random((50, 3))),
    ]
    for ob in obstacles:
        back = pickle.loads(pickle.dumps(ob))
        assert type(back) is type(ob) and back == ob
    mesh = pickle.loads(pickle.dumps(obstacles[5]))
    np.testing.assert_array_equal(mesh.vertices, obstacles[5].vertices)
    assert mesh.solid == obstacles[5].solid
    scene = Scene(obstacles)
    back = pickle.loads(pickle.dumps(scene))
    # The rebuilt hierarchy answers the same.
    curve = opah.Curve([[-3, 0, 0], [0, 4, 1], [2, -3, 2], [5, 1, 0]])
    assert opah.clearance(curve, back).distance == opah.clearance(curve, scene).distance
    sc = paper(2).replace(obstacles=[*paper(2).obstacles, obstacles[5]])
    sc2 = pickle.loads(pickle.dumps(sc))
    assert sc2.to_dict() == sc.to_dict() and sc2.obstacles[-1] == obstacles[5]
    robot = gen3()
    r2 = pickle.loads(pickle.dumps(robot))
    q = np.linspace(-1, 1, 7)
    np.testing.assert_array_equal(r2.fk(q), robot.fk(q))
    np.testing.assert_array_equal(r2.max_acceleration, robot.max_acceleration)
    assert pickle.loads(pickle.dumps(reference)) == reference
    plan = opah.plan(paper(1), samples=200, keep=20)
    p2 = pickle.loads(pickle.dumps(plan))
    assert p2.to_json() == plan.to_json()


def test_sobol_blocks_are_slices_of_one_sequence_per_polygon():
    from scipy.stats import qmc

    st_ = Stream(np.random.SeedSequence(5), 3 * 64 + 10, paper(1).shape_box, "sobol", block_size=64)
    seq = qmc.Sobol(
        6,
        scramble=True,
        seed=np.random.Generator(np.random.PCG64(np.random.SeedSequence(5, spawn_key=(2,)))),
    ).random(256)
    for b in range(4):
        n = 64 if b < 3 else 10
        np.testing.assert_array_equal(st_.unit(2, b), seq[64 * b : 64 * b + n])
    sc = paper(1, candidates=[[0, 1]], samples=300)
    a = opah.sweep(sc, sampling="sobol", reducers=("counts", "best"), keep=5, block_size=64)
    b = opah.sweep(
        sc, sampling="sobol", reducers=("counts", "best"), keep=5, block_size=64, threads=1
    )
    assert a == b and a.sampling == "sobol"
