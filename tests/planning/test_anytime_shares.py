"""How the anytime route search shares its time budget (opah.planning.route_search.anytime_routes),
on a scripted clock: each OMPL search is a stub that takes a set number of seconds and finds a
route or not, so every limit handed to it follows from the rules the docstring states, computed
here by hand."""

from __future__ import annotations

import numpy as np
import pytest

from opah.planning import route_search
from opah.planning.ompl_route import RouteNotFound
from opah.planning.route_search import _BITSTAR_STREAM, CHECKPOINTS, SOLVE_SHARE, anytime_routes

SCENE, START, GOAL = object(), np.zeros(3), np.ones(3)


class Clock:
    def __init__(self):
        self.t = 64.0  # not 0 (a rule that forgets the start shows), and exact in binary

    def perf_counter(self) -> float:
        return self.t


def _route(length: float) -> np.ndarray:
    return np.array([[0.0, 0.0, 0.0], [length, 0.0, 0.0]])


def _script(monkeypatch, rrt, bit=None, checkpoint=None, seed=7):
    """``rrt``: per RRT-Connect attempt (seconds, route length or None, simplify seconds);
    ``bit``: the same for the short budget's BIT*; ``checkpoint``: (seconds, lengths) of the
    long budget's checkpointed BIT*. Returns the clock and the list of calls made."""
    clock, calls = Clock(), []
    monkeypatch.setattr(route_search, "time", clock)
    attempts = iter(rrt)
    want = {"vertex_clearance": 0.4, "seed": seed}

    def timed_route(scene, a, b, need, *, limits, stream, planner, **kw):
        assert scene is SCENE and a is START and b is GOAL and need == 0.3
        assert kw == {**want, "simplify": True, "bounds": None}
        calls.append((planner, stream, limits, clock.t))
        seconds, length, simplify = next(attempts) if planner == "rrtconnect" else bit
        clock.t += seconds
        if length is None:
            raise RouteNotFound("none")
        return _route(length), simplify

    def checkpoint_routes(scene, a, b, need, *, checkpoints, time_budget, **kw):
        assert scene is SCENE and a is START and b is GOAL and need == 0.3
        assert kw == want and checkpoints == CHECKPOINTS
        calls.append(("checkpoints", None, time_budget, clock.t))
        seconds, lengths = checkpoint
        clock.t += seconds
        if not lengths:
            raise RouteNotFound("none")
        return [_route(x) for x in lengths]

    monkeypatch.setattr(route_search, "timed_route", timed_route)
    monkeypatch.setattr(route_search, "checkpoint_routes", checkpoint_routes)
    return clock, calls


def _run(budget, **kw):
    kw.setdefault("seed", 7)
    return anytime_routes(SCENE, START, GOAL, 0.3, vertex_clearance=0.4, time_budget=budget, **kw)


def _lengths(routes):
    return [float(r[-1, 0]) for r in routes]


def test_a_long_budget_restarts_rrt_connect_then_checkpoints_bitstar(monkeypatch):
    # 2 s: RRT-Connect attempts of a quarter each, restarted with the next stream while half
    # is left; BIT* gets what is left less twice RRT-Connect's simplification (≤ a tenth).
    _, calls = _script(
        monkeypatch,
        rrt=[(0.5, None, 0.0), (0.2, 5.0, 0.04)],
        checkpoint=(0.6, [4.0, 6.0, 3.0]),
    )
    routes = _run(2.0)
    assert [c[:2] for c in calls] == [("rrtconnect", 0), ("rrtconnect", 1), ("checkpoints", None)]
    assert calls[0][2] == (0.5, None, None)
    assert calls[1][2] == (0.5, None, None)
    assert calls[2][2] == pytest.approx(2.0 - 0.7 - 2 * 0.04, abs=1e-12)
    # The default's route (BIT*'s first) first, then the rest by length.
    assert _lengths(routes) == [4.0, 3.0, 5.0, 6.0]


def test_a_long_budget_stops_restarting_below_half_and_caps_bitstars_reserve(monkeypatch):
    # Three failed quarters: the third starts with exactly half left (still allowed), none
    # after. A slow simplification (0.4 s) caps BIT*'s reserve at a tenth of the budget.
    _, calls = _script(
        monkeypatch,
        rrt=[(0.5, None, 0.0), (0.5, None, 0.0), (0.2, 2.0, 0.4)],
        checkpoint=(0.1, [9.0]),
    )
    routes = _run(2.0)
    assert [c[:2] for c in calls] == [
        ("rrtconnect", 0),
        ("rrtconnect", 1),
        ("rrtconnect", 2),
        ("checkpoints", None),
    ]
    assert calls[2][2] == (0.5, None, None)
    assert calls[3][2] == pytest.approx(2.0 - 1.2 - 0.2, abs=1e-12)
    assert _lengths(routes) == [9.0, 2.0]

    _, calls = _script(monkeypatch, rrt=[(0.5, None, 0.0)] * 3, checkpoint=(0.1, [9.0]))
    assert _lengths(_run(2.0)) == [9.0]
    assert [c[:2] for c in calls][-1] == ("checkpoints", None)
    assert calls[-1][2] == 0.5  # nothing simplified: no reserve


def test_a_long_budget_leaves_bitstar_out_below_a_tenth(monkeypatch):
    # RRT-Connect's first attempt took 1.68 s of 2 s: 0.32 − min(0.2, 0.2) < 0.2 is left.
    _, calls = _script(monkeypatch, rrt=[(1.68, 2.0, 0.1)], checkpoint=(0.0, [1.0]))
    assert _lengths(_run(2.0)) == [2.0]
    assert [c[0] for c in calls] == ["rrtconnect"]
    # With 0.6 s left and a 0.2 s simplification it runs on 0.6 − min(0.4, 0.2) = 0.4 s.
    _, calls = _script(monkeypatch, rrt=[(1.4, 2.0, 0.2)], checkpoint=(0.0, [1.0]))
    assert _lengths(_run(2.0)) == [1.0, 2.0]
    assert calls[-1][0] == "checkpoints"
    assert calls[-1][2] == pytest.approx(0.4, abs=1e-12)


def test_a_long_budget_runs_bitstar_on_exactly_a_tenth(monkeypatch):
    # 2.5 s (a tenth, 0.25, and every clock reading exact in binary): two failed quarters,
    # a third attempt of 0.625 s plus 0.125 s simplifying leaves 0.5 − min(0.25, 0.25) = 0.25.
    _, calls = _script(
        monkeypatch,
        rrt=[(0.625, None, 0.0), (0.625, None, 0.0), (0.75, 3.0, 0.125)],
        checkpoint=(0.25, [2.0]),
    )
    assert _lengths(_run(2.5)) == [2.0, 3.0]
    assert calls[-1][:3] == ("checkpoints", None, 0.25)


def test_a_budget_of_a_quarter_second_is_a_long_one(monkeypatch):
    # 0.25 s: attempts of a quarter, not cut at the end (simplified to the end).
    _, calls = _script(monkeypatch, rrt=[(0.0625, 1.0, 0.0)], checkpoint=(0.0, [2.0]))
    assert _lengths(_run(0.25)) == [2.0, 1.0]
    assert calls[0][2] == (0.0625, None, None)


def test_the_search_seed_defaults_to_zero(monkeypatch):
    _script(monkeypatch, rrt=[(0.5, 1.0, 0.0)], checkpoint=(0.0, [2.0]), seed=0)
    assert _lengths(
        anytime_routes(SCENE, START, GOAL, 0.3, vertex_clearance=0.4, time_budget=2.0)
    ) == [
        2.0,
        1.0,
    ]


def test_a_short_budget_shares_what_is_left_and_ends_simplifications_at_the_budget(
    monkeypatch,
):
    # 0.1 s: an attempt searches SOLVE_SHARE of what is left, restarted while 5 % is left;
    # BIT* then has what is left less min(2 × the simplification, a tenth), on its own stream;
    # every search is cut at the end of the budget; the routes come shortest first.
    clock, calls = _script(
        monkeypatch,
        rrt=[(0.02, None, 0.0), (0.03, 4.0, 0.004)],
        bit=(0.02, 3.5, 0.001),
    )
    end = clock.t + 0.1
    routes = _run(0.1)
    assert [c[:2] for c in calls] == [
        ("rrtconnect", 0),
        ("rrtconnect", 1),
        ("bitstar", _BITSTAR_STREAM),
    ]
    assert calls[0][2] == (pytest.approx(SOLVE_SHARE * 0.1, abs=1e-12), None, end)
    assert calls[1][2] == (pytest.approx(SOLVE_SHARE * 0.08, abs=1e-12), None, end)
    assert calls[2][2] == (pytest.approx(0.1 - 0.05 - 2 * 0.004, abs=1e-12), None, end)
    assert _lengths(routes) == [3.5, 4.0]


def test_a_short_budget_stops_restarting_below_five_percent(monkeypatch):
    # Failures until 4 % is left: no attempt then; BIT* is left out below a tenth; nothing
    # found: RouteNotFound, saying so with the clearance and the budget.
    _, calls = _script(
        monkeypatch, rrt=[(0.05, None, 0.0), (0.046, None, 0.0), (0.0, 1.0, 0.0)], bit=(0, 1, 0)
    )
    with pytest.raises(RouteNotFound) as e:
        _run(0.1)
    assert [c[:2] for c in calls] == [("rrtconnect", 0), ("rrtconnect", 1)]
    assert str(e.value) == (
        "route: OMPL found no path keeping 0.3 from the obstacles within the time budget of "
        "0.1 s; give it more time (--time-budget) or check the scene"
    )


def test_a_long_budget_without_any_route_says_so(monkeypatch):
    _script(monkeypatch, rrt=[(0.25, None, 0.0)] * 3, checkpoint=(0.25, []))
    with pytest.raises(RouteNotFound, match=r"time budget of 1 s;"):
        _run(1.0)
