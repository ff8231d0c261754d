"""The route stage's candidates: the shortest-then-smoothest single cubic, BIT*'s checkpoint
routes, and the ranking that keeps a longer budget from returning a worse path."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

import opah
from box_distance import box_distance
from opah.planning.fit import Segment, line_points
from opah.planning.ompl_checkpoints import checkpoint_routes
from opah.planning.ompl_route import route_vertices
from opah.planning.route import DEFAULT_ROUTE_WORK, _energy, _fit_routes, _slack
from opah.planning.route_rank import LENGTH_SLACK, best_candidate
from opah.planning.route_search import CHECKPOINTS
from opah.planning.single_cubic import single_segment

pytest.importorskip("ompl")


def dense_clearance(path, scene, n: int = 4001) -> float:
    """The least distance of 4001 points per segment to the scene's axis-aligned boxes (numpy,
    closed form: the norm of the excess over the half extents)."""
    t = np.linspace(0.0, 1.0, n)
    pts = np.concatenate([s.evaluate(t) for s in path.segments])
    return box_distance(pts, scene)


def _length(pts) -> float:
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def _shelf():
    sc = opah.examples.scene("shelf")
    need = sc.margin + sc.tool_radius
    return sc, need, need + _slack(sc, need)


def _bitstar_simplified(sc, need, seed) -> float:
    # OMPL's own answer, as the comparison runs it: BIT* with the margin at every state
    # (no slack), 40,000 validity checks, simplifyMax.
    pts = route_vertices(
        sc.obstacles, sc.start, sc.goal, need, time_budget=60.0, seed=seed, planner="bitstar",
        work=40_000,
    )  # fmt: skip
    return _length(pts)


def test_the_shelf_is_as_short_as_ompls_simplified_route():
    sc, need, _ = _shelf()
    ompl = min(_bitstar_simplified(sc, need, s) for s in range(2))
    for seed in range(3):
        r = opah.plan(sc, seed=seed)
        assert r.ok and r.settings["family"] == "route"
        # Within 3 % of BIT*'s simplified polyline (which has corners and comes within the
        # margin between its checks), certified, and checked by dense numpy sampling.
        assert r.path.length() <= 1.03 * ompl, (seed, r.path.length(), ompl)
        assert opah.clearance(r.path, sc.obstacles, sc.tool_radius).lower_bound >= sc.margin
        assert dense_clearance(r.path, sc.obstacles) >= sc.margin


def test_the_shortest_cubic_does_not_follow_a_long_route():
    sc, need, corner = _shelf()
    # Seed 1's route at the default's work is 25 % longer than the shortest path around the
    # board; the energy-only fit (≤ 1.01 × the route) keeps that length.
    pts = route_vertices(
        sc.obstacles, sc.start, sc.goal, need, vertex_clearance=corner, time_budget=60.0,
        seed=1, planner="bitstar", work=DEFAULT_ROUTE_WORK,
    )  # fmt: skip
    core = sc.obstacles.core
    plain = single_segment(pts, core, need)
    short = single_segment(pts, core, need, shortest=True)
    assert short is not None and short.bound(core) >= need
    assert dense_clearance(opah.Path([short.curve()]), sc.obstacles) >= need
    assert short.length() < 0.9 * _length(pts)
    assert plain is None or short.length() < plain.length()
    assert short.length() <= 1.03 * _bitstar_simplified(sc, need, 0)


def test_the_first_checkpoint_route_is_the_defaults():
    sc, need, corner = _shelf()
    for seed in (0, 1):
        default = route_vertices(
            sc.obstacles, sc.start, sc.goal, need, vertex_clearance=corner, time_budget=60.0,
            seed=seed, planner="bitstar", work=DEFAULT_ROUTE_WORK,
        )  # fmt: skip
        routes = checkpoint_routes(
            sc.obstacles, sc.start, sc.goal, need, vertex_clearance=corner, time_budget=1.5,
            seed=seed, checkpoints=CHECKPOINTS[:2],
        )  # fmt: skip
        assert CHECKPOINTS[0] == DEFAULT_ROUTE_WORK
        np.testing.assert_array_equal(routes[0], default)  # bit for bit
        assert len({r.tobytes() for r in routes}) == len(routes)
        for r in routes:  # every edge certified clear
            edges = [Segment.of(line_points(a, b)) for a, b in pairwise(r)]
            assert min(s.bound(sc.obstacles.core) for s in edges) >= need


def test_more_routes_never_give_a_worse_path():
    # random_spheres' ∫κ² ds had been 15.0 at 5 s against 4.4 at the default: the budgeted
    # stage fitted one route, the default another. A budget that reaches the first
    # checkpoint has the default's route first (tested above); fitting more routes after it
    # can only win by the ranking, never lose what the default's route gave.
    sc = opah.examples.scene("random_spheres")
    need = sc.margin + sc.tool_radius
    corner = need + _slack(sc, need)
    for seed in (0, 1):
        d = opah.plan(sc, seed=seed)
        routes = checkpoint_routes(
            sc.obstacles, sc.start, sc.goal, need, vertex_clearance=corner, time_budget=3.0,
            seed=seed, checkpoints=CHECKPOINTS[:2],
        )  # fmt: skip
        alone, won_alone, _ = _fit_routes(sc, routes[:1], need, corner - need, 0.0, None)
        every, _, fitted = _fit_routes(sc, routes, need, corner - need, 0.0, None)
        assert fitted >= len(routes)
        ld, lb = _path_length(alone), _path_length(every)
        ed, eb = _energy(alone), _energy(every)
        # The default's path is the first route's fit, bit for bit.
        assert ld == d.path.length() and won_alone == 0
        # Smoother, or shorter than the default's path by more than the ranking's slack
        # (then the default's is no longer eligible) — and never longer than it by more.
        assert eb <= ed or lb * (1 + LENGTH_SLACK) < ld, (seed, ed, eb, ld, lb)
        assert lb <= ld * (1 + LENGTH_SLACK)
        for seg in every:
            assert seg.bound(sc.obstacles.core) >= need


def _path_length(segments) -> float:
    return sum(s.length() for s in segments)


def test_best_candidate_is_the_smoothest_nearly_shortest():
    assert best_candidate([1.0], [5.0]) == 0
    # 1.014 is within 1.5 % of 1.0: eligible, and the smoothest.
    assert best_candidate([1.0, 1.014, 1.02], [9.0, 3.0, 1.0]) == 1
    # Equal energies: the shorter; equal both: the first.
    assert best_candidate([1.01, 1.0], [2.0, 2.0]) == 1
    assert best_candidate([1.0, 1.0], [2.0, 2.0]) == 0
    with pytest.raises(ValueError):
        best_candidate([], [])


def test_best_candidate_takes_a_length_exactly_at_the_slack_and_checks_its_arguments():
    edge = (1.0 + LENGTH_SLACK) * 2.0
    assert best_candidate([2.0, edge], [5.0, 1.0]) == 1
    assert best_candidate([2.0, np.nextafter(edge, np.inf)], [5.0, 1.0]) == 0
    for lengths, energies in (([1.0, 2.0], [1.0]), ([1.0], [1.0, 2.0]), ([], [])):
        with pytest.raises(
            ValueError, match=r"^best_candidate: one length and one energy per candidate, ≥ 1$"
        ):
            best_candidate(lengths, energies)


def test_a_routes_length_is_the_sum_of_its_legs():
    from opah.planning.route_search import _length

    pts = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 0.0], [3.0, 4.0, 12.0], [3.0, 4.0, 12.0]])
    assert _length(pts) == 17.0  # 5 + 12 + 0
