"""The candidate families "chord" and "auto": the straight polygon first, the paper's after.

Independent values: the chord's length is ‖goal − start‖ (numpy); its clearance is the
least distance from the segment start→goal to the point obstacles, by the closed-form
point–segment distance in numpy; the paper's families are untouched (their plans are the
same bits with and without the new families in the code: ``opah reproduce`` and the
figures were diffed before and after, and test_planner's pinned values still hold).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import opah
from opah.paper.examples import paper


def _segment_distance(a, b, points):
    d = b - a
    t = np.clip((points - a) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * d), axis=1)


@pytest.mark.parametrize("example", [1, 2, 3])
def test_auto_returns_the_chord_on_the_paper_scenes(example):
    sc = paper(example, candidates="auto")
    r = opah.plan(sc)
    assert r.ok and r.settings["family"] == "chord" and r.settings["candidates"] == "auto"
    assert r.scenario.candidates == "chord" and r.curve_name(0) == "chord"
    chord = float(np.linalg.norm(sc.goal - sc.start))
    # Length: 1e-11 requested of the quadrature, r(t) = start + t·D up to rounding.
    assert abs(r.best.length() - chord) <= 1e-11 * chord
    want = _segment_distance(sc.start, sc.goal, sc.waypoints).min()
    # The certified clearance brackets the true distance within its tolerance (1e-9 × size).
    assert abs(r.pair.clearance - want) <= 1e-8 * chord, (r.pair.clearance, want)
    assert r.pair.clearance >= sc.margin
    np.testing.assert_array_equal(r.best.shape, [0.0, 0.0, 0.0])
    # The paper's explicit family of the same scene is still the paper's plan.
    assert paper(example).candidates == "rows"


def test_a_scenario_without_candidates_is_auto_and_round_trips(tmp_path):
    # With point obstacles (without, a scenario is the route stage's, opah.planning.route).
    p = tmp_path / "s.toml"
    p.write_text(
        "start = [0, 0, 0]\ngoal = [10, 0, 0]\n"
        '[[obstacles]]\ntype = "sphere"\ncenter = [5, 3, 0]\nradius = 1\n'
        '[[obstacles]]\ntype = "point"\nat = [3, 4, 0]\n'
        '[[obstacles]]\ntype = "point"\nat = [7, 4, 1]\n'
    )
    sc = opah.Scenario.from_file(p)
    assert sc.candidates == "auto"
    r = opah.plan(sc)
    assert r.ok and r.best.length() == pytest.approx(10.0, rel=1e-12)
    assert r.pair.clearance == pytest.approx(2.0, abs=1e-8)
    back = opah.PlanResult.from_json(r.to_json())
    assert back.scenario.candidates == "chord" and back.best == r.best
    assert json.loads(r.to_json())["settings"]["family"] == "chord"


def test_a_blocked_chord_names_the_obstacle_and_auto_falls_back_to_free_polygons():
    sphere = {"type": "sphere", "center": [5.0, 0.2, 0.0], "radius": 1.0}
    sc = opah.Scenario(start=[0, 0, 0], goal=[10, 0, 0], obstacles=[sphere], candidates="chord")
    r = opah.plan(sc)
    assert r.status == "infeasible" and "obstacles[0] (sphere)" in r.reason
    points = [{"type": "point", "at": [3.0, 4.0, 0.0]}, {"type": "point", "at": [7.0, 4.0, 1.0]}]
    r = opah.plan(sc.replace(candidates="auto", obstacles=[sphere, *points]), samples=500)
    assert r.ok and r.settings["family"] == "free" and r.scenario.candidates == "free"
    assert r.pair.best_clearance >= sc.margin
    assert r.best.length() > 10.0  # not the chord: the sphere is on it


def test_a_blocked_chord_names_the_nearest_obstacle_and_its_exact_distance():
    # Two spheres on the chord x ∈ [0, 10]: obstacles[0] 0.3 from it, obstacles[1] 0.05
    # (centre off the segment minus radius, exact), both below the margin 0.5; the reason
    # names the nearer, obstacles[1], at its distance less the tool radius.
    far = {"type": "sphere", "center": [3.0, 0.5, 0.0], "radius": 0.2}
    near = {"type": "sphere", "center": [6.0, 0.0, 0.1], "radius": 0.05}
    sc = opah.Scenario(
        start=[0, 0, 0],
        goal=[10, 0, 0],
        obstacles=[far, near],
        candidates="chord",
        margin=0.5,
        tool_radius=0.01,
    )
    r = opah.plan(sc)
    assert r.status == "infeasible"
    head = "the chord (the straight segment start→goal) is blocked: obstacles[1] (sphere) is "
    assert r.reason.startswith(head) and r.reason.endswith(", below the margin 0.5")
    said = float(r.reason[len(head) :].split(" ")[0])
    assert said == pytest.approx(0.1 - 0.05 - 0.01, rel=1e-5)  # printed to 6 digits


def test_the_chord_polygon_is_straight_with_inner_points_at_the_thirds():
    sc = paper(1, candidates="chord")
    (p,) = sc.polygons()
    d = sc.goal - sc.start
    np.testing.assert_allclose(p, [sc.start, sc.start + d / 3, sc.start + 2 * d / 3, sc.goal])
    assert sc.index_pairs() == [opah.scenario.CHORD]
    auto = paper(1, candidates="auto")
    # The chord, the free slot (the chord as its stand-in), then every pair.
    assert auto.index_pairs()[:2] == [opah.scenario.CHORD, opah.scenario.FREE]
    assert len(auto.polygons()) == 2 + 20 * 19 // 2


def _cli(*args):
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "opah", *args], capture_output=True, text=True, timeout=300
    )


def test_cli_plans_start_goal_and_obstacles_alone_and_check_lists_the_defaults(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(
        "start = [0, 0, 0]\ngoal = [10, 0, 0]\n"
        '[[obstacles]]\ntype = "sphere"\ncenter = [5, 3, 0]\nradius = 1\n'
        '[[obstacles]]\ntype = "point"\nat = [3, 4, 0]\n'
        '[[obstacles]]\ntype = "point"\nat = [7, 4, 1]\n'
    )
    r = _cli("plan", str(p), "--quiet")
    assert r.returncode == 0, r.stderr
    assert "candidate family: chord (asked for 'auto')" in r.stdout
    r = _cli("check", str(p))
    assert r.returncode == 0 and 'candidates: "auto"' in r.stdout and "margin: 0.5" in r.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text("goal = [1, 2, 3]\n")
    r = _cli("check", str(bad))
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.strip().splitlines() == [f"opah: error: {bad}: start: {opah.scenario.REQUIRED}"]


def test_the_report_of_a_chord_draws_no_surface(tmp_path):
    # The chord's pair is one curve twice: it spans no ruled surface, and the page says none.
    from opah import report

    r = opah.plan(paper(1, candidates="auto"))
    fig = report.scene_figure(r, n=11, developable=False)
    assert not [t for t in fig.data if (t.name or "").endswith("surface")]
    with pytest.raises(opah.OpahError, match="curve_b"):
        r.surface()


def test_cli_report_of_a_chord_result(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(
        "start = [0, 0, 0]\ngoal = [10, 0, 0]\n"
        '[[obstacles]]\ntype = "point"\nat = [3, 4, 0]\n'
        '[[obstacles]]\ntype = "point"\nat = [7, 4, 1]\n'
    )
    assert _cli("plan", str(p), "--quiet", "--out", str(tmp_path / "out")).returncode == 0
    r = _cli("report", str(tmp_path / "out" / "result.json"), "--out", str(tmp_path / "r.html"))
    assert r.returncode == 0, r.stderr
    assert "chord" in (tmp_path / "r.html").read_text(encoding="utf-8")


def test_plan_output_of_a_hand_over_says_what_ran():
    from opah.cli.plan import format_plan
    from opah.scene import Point

    sc = opah.examples.scene("bug_trap")
    # Two points beside the trap: "auto" sweeps the chord, free polygons and the pairs over
    # the points, none of which clears the trap, then hands over to the route stage.
    points = [Point([-0.3, -0.3, 0.1]), Point([-0.35, -0.3, 0.12])]
    r = opah.plan(sc.replace(obstacles=[*sc.obstacles, *points], candidates="auto"), samples=500)
    assert r.ok and r.settings["family"] == "route" and r.settings["swept"]["family"] == "pairs"
    text = format_plan(r)
    n = len(r.path)
    ran = (
        f"the route stage ('route', {n} segment(s)), after the chord (blocked), 'free' "
        "(500 polygons, no pair clears) and 'pairs' (1,000 curves, no valid pair)"
    )
    assert f"  candidates 'auto': {ran}\n" in text and f"what ran: {ran}\n" in text
    assert "candidate polygons:" not in text  # the scenario's count is not what ran
    assert text.rstrip().splitlines()[-1].startswith(f"status: ok   ({n} segment(s) in ")
