"""The "free" family on the sweep engine: per-sample polygons in the block stream.

Bitwise the same for threads 1 vs 2, a process pool and a Dask LocalCluster; the pruned
best-K equals brute force over every sample (the per-sample OP bound is honest); the
per-polygon core batches against the numpy reference and the one-polygon batches."""

from __future__ import annotations

import numpy as np
import pytest
from engine_sweeps import BLOCK

import opah
from opah.control_region import ControlRegion
from opah.curve.reference import vectorized_metrics
from opah.engine.free_block import FreeSweepSpec
from opah.engine.free_stream import FreeStream
from opah.paper.examples import paper
from opah.per_polygon import (
    batch_clearance_per_polygon,
    batch_jerk_energy_per_polygon,
    batch_metrics_per_polygon,
    batch_smoothness_per_polygon,
)
from opah.scene import Point, Scene, Sphere

BEST_K = 20


@pytest.fixture(scope="module")
def scenario():
    # Example 1's obstacles, the free family in a box around the chord: 700 samples, 3 blocks.
    region = {"type": "box", "low": [24, 6, 10], "high": [40, 32, 32]}
    return paper(1, candidates="free", control_region=region, samples=700, seed=3)


def test_free_sweep_keeps_valid_pairs(reference):
    c = reference.counts
    assert c.valid_pairs.shape == (1,) and 0 < c.valid_pairs[0] < 700
    assert len(reference.best) == 20


def test_threads_do_not_change_the_free_result(executors_agree):
    executors_agree("threads")


def test_process_pool_gives_the_same_free_result(executors_agree):
    executors_agree("processes")


def test_dask_local_cluster_gives_the_same_free_result(executors_agree, dask_client):
    executors_agree(dask_client)


def _every_sample(sc):
    spec = FreeSweepSpec.of(sc, np.random.SeedSequence(sc.seed), block_size=BLOCK)
    st = spec.stream
    shapes, polys = zip(*(st.draw(b) for b in range(st.blocks_per_polygon)), strict=True)
    return spec, np.concatenate(shapes, axis=1), np.concatenate(polys)


def test_pruned_best_k_equals_brute_force_over_every_sample(scenario, reference):
    spec, shapes, polys = _every_sample(scenario)
    sc = scenario
    both = np.concatenate([polys, polys])
    lam = shapes.reshape(-1, 3)
    clear = batch_clearance_per_polygon(
        both, lam, sc.obstacles, sc.tool_radius, sc.margin, domain="any"
    ).reshape(2, -1)
    valid = (clear >= sc.margin).all(axis=0)
    assert valid.sum() == reference.counts.valid_pairs[0]
    met = [batch_metrics_per_polygon(polys, shapes[s], domain="any") for s in (0, 1)]
    op = np.stack([spec.op(m) for m in met], axis=1)
    s = np.flatnonzero(valid)
    order = np.lexsort((s, op[s].sum(axis=1)))[:20]
    best = reference.best
    assert np.array_equal(best.sample, s[order])
    assert np.array_equal(best.op, op[s[order]])
    # The bound the pruning used is below every pair's OP_sum.
    from opah.engine.free_block import FreeBlockData

    for b in range(spec.stream.blocks_per_polygon):
        data = FreeBlockData(spec, 0, b)
        rows = np.arange(data.n)
        lb = data.op_lower_bound(rows)
        assert np.all(lb <= op[data.samples].sum(axis=1))
    # The kept pairs' polygons come back from their sample indices alone.
    assert np.array_equal(spec.stream.polygons_of(best.sample), polys[best.sample])


def test_the_free_objective_folds_distance_onto_length(scenario):
    obj = scenario.objective
    assert obj.weight("distance") == 0.0 and obj.weight("length") == 0.5
    assert paper(1).objective.weight("distance") == 0.25


def test_stream_draws_depend_only_on_seed_and_block(scenario):
    region = ControlRegion.from_value(
        {"type": "ellipsoid", "center": [1, 2, 3], "radii": [2, 1, 0.5]}
    )
    root = np.random.SeedSequence(11)
    kw = dict(start=(0.0, 0.0, 0.0), goal=(2.0, 4.0, 6.0))
    a = FreeStream(root, 1000, scenario.shape_box, region, block_size=300, **kw)
    b = FreeStream(
        np.random.SeedSequence(11), 1000, scenario.shape_box, region, block_size=300, **kw
    )
    sa, pa = a.draw(2)
    sb, pb = b.draw(2)
    assert np.array_equal(sa, sb) and np.array_equal(pa, pb)
    # The definition: numpy's PCG64 on spawn key (FREE_KEY, block), 12 columns.
    from opah.engine.free_stream import FREE_KEY

    u = np.random.Generator(
        np.random.PCG64(np.random.SeedSequence(11, spawn_key=(FREE_KEY, 2)))
    ).random((300, 12))
    assert np.array_equal(a.unit(2), u)
    # Points in the ellipsoid, A before B along the chord, the ends fixed.
    inner = pa[:, 1:3].reshape(-1, 3)
    q = (inner - np.array([1, 2, 3])) / np.array([2, 1, 0.5])
    assert np.all(np.einsum("ij,ij->i", q, q) <= 1 + 1e-12)
    d = np.array([2.0, 4.0, 6.0])
    assert np.all(pa[:, 1] @ d <= pa[:, 2] @ d)
    assert np.all(pa[:, 0] == 0) and np.all(pa[:, 3] == d)
    other = FreeStream(
        root, 1000, scenario.shape_box, region, sampling="sobol", block_size=300, **kw
    )
    assert other.draw(1)[1].shape == (300, 4, 3)


def _rows(n=400, seed=5):
    rng = np.random.default_rng(seed)
    polys = rng.uniform(-10, 10, (n, 4, 3))
    lo, hi = np.array([-1.9, -0.9, -0.9]), np.array([0.9, 1.9, 2.9])
    return polys, rng.uniform(lo, hi, (n, 3))


def test_per_polygon_metrics_against_the_numpy_reference(monkeypatch):
    # The reference asks numpy for its Gauss–Legendre rule on every call (an eigenproblem,
    # seconds for 1024 nodes): the same rule, computed once per size.
    rules: dict = {}
    leggauss = np.polynomial.legendre.leggauss
    monkeypatch.setattr(
        np.polynomial.legendre,
        "leggauss",
        lambda n: rules[n] if n in rules else rules.setdefault(n, leggauss(n)),
    )
    polys, shapes = _rows(200)
    got = batch_metrics_per_polygon(polys, shapes, domain="paper")
    # The core requests length to 1e-11 and the κ integrals and O_d to 1e-8 relative
    # (docs/accuracy.md); ∫|τ| to 1e-6. The reference is a fixed Gauss–Legendre rule, exact
    # only where its 256- and 1024-node values agree: each value is compared where they
    # agree to a tenth of the tolerance (random polygons include near-cusp curves, on which
    # a fixed rule is not converged), and most values are.
    tol = {
        "length": 1e-9,
        "jerk_energy": 1e-9,
        "distance_objective": 1e-9,
        "curvature_energy": 1e-7,
        "mean_curvature": 1e-7,
        "mean_abs_torsion": 1e-5,
    }
    compared = dict.fromkeys(tol, 0)
    for i in range(len(polys)):
        coarse = vectorized_metrics(polys[i], shapes[i : i + 1], nodes=256)
        fine = vectorized_metrics(polys[i], shapes[i : i + 1], nodes=1024)
        for k, t in tol.items():
            scale = max(1.0, abs(fine[k][0]))
            if abs(coarse[k][0] - fine[k][0]) > 0.1 * t * scale:
                continue
            compared[k] += 1
            assert abs(got[k][i] - fine[k][0]) <= t * scale, (k, i, got[k][i], fine[k][0])
    assert all(n >= 0.8 * len(polys) for n in compared.values()), compared


def test_per_polygon_rows_are_the_one_polygon_calls():
    polys, shapes = _rows(120, 9)
    scene = Scene([Sphere([0, 0, 0], 2.0), Point([3, 1, 0])])
    met = batch_metrics_per_polygon(polys, shapes, domain="paper")
    jerk = batch_jerk_energy_per_polygon(polys, shapes, domain="paper")
    smooth = batch_smoothness_per_polygon(polys, shapes, domain="paper")
    clear = batch_clearance_per_polygon(polys, shapes, scene, 0.1, 0.3, domain="paper")
    for i in range(0, 120, 7):
        one = opah.batch_metrics(polys[i], shapes[i : i + 1], domain="paper")
        assert all(met[k][i] == one[k][0] for k in one)
        assert jerk[i] == one["jerk_energy"][0]
        s1 = opah.curve.batch_smoothness(polys[i], shapes[i : i + 1], domain="paper")
        assert smooth["arc_jerk"][i] == s1["arc_jerk"][0]
        c1 = opah.batch_clearance(polys[i], shapes[i : i + 1], scene, 0.1, 0.3, domain="paper")
        assert clear[i] == c1[0]


@pytest.mark.parametrize(
    "cp, shapes, match",
    [
        (np.zeros((3, 4, 2)), np.zeros((3, 3)), "control_points"),
        (np.zeros((4, 3)), np.zeros((1, 3)), "control_points"),
        (np.tile(np.eye(4, 3), (2, 1, 1)), np.zeros((3, 3)), "one λ per control polygon"),
        (np.full((2, 4, 3), np.nan), np.zeros((2, 3)), "control_points"),
        (np.zeros((2, 4, 3)), np.zeros((2, 3)), "control_points"),  # P0 = P3
    ],
)
def test_per_polygon_bad_input_names_the_argument(cp, shapes, match):
    with pytest.raises(opah.OpahError, match=match):
        batch_metrics_per_polygon(cp, shapes, domain="any")
    with pytest.raises(opah.OpahError, match=match):
        batch_clearance_per_polygon(cp, shapes, Scene([Point([1, 1, 1])]), domain="any")


def test_the_epsilon_pilot_of_a_free_sweep_is_on_the_drawn_polygons():
    from opah.engine.reducers.epsilon import PILOT_PAIRS, pilot_objectives
    from opah.engine.reducers.front import OBJECTIVES

    sc = opah.examples.scene("wall_hole").replace(candidates="free")
    spec = FreeSweepSpec.of(sc, np.random.SeedSequence(3), "uniform", 8192)
    got = pilot_objectives(spec)
    shapes, polys = spec.stream.draw(0)
    want = []
    for side in (0, 1):  # λ rows, then λ* rows, each on its sample's own polygon
        for i in range(PILOT_PAIRS):
            met = opah.batch_metrics(polys[i], shapes[side, i][None], domain="any")
            want.append([met[n][0] for n in OBJECTIVES])
    want = np.array(want)
    want = want[np.isfinite(want).all(axis=1)]
    np.testing.assert_array_equal(got, want)  # the one-polygon batch's bits, row by row
    # The chord stand-in would give no spread in length: the drawn polygons do.
    assert np.ptp(got[:, OBJECTIVES.index("length")]) > 0.1
