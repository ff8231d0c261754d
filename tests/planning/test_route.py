"""The route stage: via points and OMPL routes (real OMPL from PyPI, the test extra), each
segment certified; the certificate is checked against a dense numpy sampling of the returned
path measured with closed-form box and sphere distances (no opah distance code)."""

from __future__ import annotations

import builtins
import json

import numpy as np
import pytest

import opah
from opah.cli import main
from opah.planning.ompl_route import RouteNotFound
from opah.scene import Box, Point, Sphere

pytest.importorskip("ompl")


def numpy_distance(points: np.ndarray, scene) -> np.ndarray:
    """(n,) distance of each point to the nearest box or sphere (0 inside), closed form."""
    out = np.full(len(points), np.inf)
    for ob in scene:
        if isinstance(ob, Box):
            np.testing.assert_array_equal(np.asarray(ob.rotation), np.eye(3))
            c, h = np.asarray(ob.center), np.asarray(ob.half_extents)
            d = np.linalg.norm(np.maximum(np.abs(points - c) - h, 0.0), axis=1)
        else:
            assert isinstance(ob, Sphere)
            d = np.maximum(np.linalg.norm(points - np.asarray(ob.center), axis=1) - ob.radius, 0)
        out = np.minimum(out, d)
    return out


def dense_clearance(path, scene, n: int = 4001) -> float:
    # Per segment, so every segment is sampled densely whatever its length.
    t = np.linspace(0.0, 1.0, n)
    return float(min(numpy_distance(s.evaluate(t), scene).min() for s in path.segments))


@pytest.mark.parametrize("name", opah.examples.SCENES)
def test_every_scene_is_solved_with_a_certified_path(name):
    sc = opah.examples.scene(name)
    result = opah.plan(sc, seed=1)
    assert result.ok and result.settings["family"] == "route"
    path = result.path
    cert = opah.clearance(path, sc.obstacles)
    assert cert.lower_bound >= sc.margin
    sampled = dense_clearance(path, sc.obstacles)
    # The certificate never over-reports: the sampled minimum (an upper bound of the true
    # clearance) is at least the certified lower bound, up to rounding.
    assert sampled >= cert.lower_bound - 1e-12
    assert sampled >= sc.margin
    np.testing.assert_array_equal(path.evaluate(0.0), sc.start)
    np.testing.assert_array_equal(path.evaluate(1.0), sc.goal)
    assert all(c == "G2" for c in path.continuity)
    back = opah.PlanResult.from_json(result.to_json())
    assert back.path == path and back.settings["family"] == "route"


def test_bug_trap_turns_around():
    sc = opah.examples.scene("bug_trap")
    result = opah.plan(sc, seed=2)
    # A U-turn: the path leaves the cup backwards (x below the cup's opening at -0.3).
    assert result.path.evaluate(np.linspace(0, 1, 2001))[:, 0].min() < -0.3


def _slalom():
    """A closed tunnel along x with four walls whose windows alternate between y > 0 and y < 0.

    No single segment can pass: y(t) of one shape-parameter cubic is a polynomial of degree
    at most 4, zero at the start and at the goal (both on y = 0), and it must change sign
    between consecutive windows (three times), so it would have five roots and be zero
    everywhere, which misses the windows. At least two segments are needed.
    """
    t, r, m = 0.01, 0.25, 0.02
    obs = [
        Box([0, 0, -r - t], [0.6 + t, r + t, t]),  # floor
        Box([0, 0, r + t], [0.6 + t, r + t, t]),  # lid
        Box([0, -r - t, 0], [0.6 + t, t, r]),  # sides
        Box([0, r + t, 0], [0.6 + t, t, r]),
        Box([-0.6 - t, 0, 0], [t, r, r]),  # end caps
        Box([0.6 + t, 0, 0], [t, r, r]),
    ]
    lo, hi, h = 0.06, 0.24, 0.12  # a window: y in [lo, hi] (mirrored), |z| ≤ h
    for k, x in enumerate((-0.3, -0.1, 0.1, 0.3)):
        s = 1.0 if k % 2 == 0 else -1.0
        y0, y1 = sorted((s * lo, s * hi))
        for ya, yb, za, zb in (
            (-r, r, -r, -h),
            (-r, r, h, r),
            (-r, y0, -h, h),
            (y1, r, -h, h),
        ):
            obs.append(Box([x, (ya + yb) / 2, (za + zb) / 2], [t, (yb - ya) / 2, (zb - za) / 2]))
    return opah.Scenario(start=[-0.5, 0, 0], goal=[0.5, 0, 0], obstacles=obs, margin=m)


def test_a_scene_that_needs_several_segments():
    sc, lo = _slalom(), 0.06
    # No budget: the search is a fixed amount of work, so the test does not depend on the
    # machine's load.
    result = opah.plan(sc, seed=3)
    assert result.ok and len(result.path) >= 2 and result.best is None
    path = result.path
    cert = opah.clearance(path, sc.obstacles)
    assert cert.lower_bound >= sc.margin
    sampled = dense_clearance(path, sc.obstacles)
    assert sampled >= sc.margin and sampled >= cert.lower_bound - 1e-12
    # It passes every window on its side: y at each wall has the window's sign.
    pts = np.concatenate([s.evaluate(np.linspace(0, 1, 4001)) for s in path.segments])
    for k, x in enumerate((-0.3, -0.1, 0.1, 0.3)):
        y = pts[np.argmin(np.abs(pts[:, 0] - x)), 1]
        assert y * (1 if k % 2 == 0 else -1) > lo
    for j, c in zip(path.joins, path.continuity, strict=True):
        assert j.angle <= 1e-9 and (c == "G1" or j.curvature_gap * path.size <= 1e-9)


def test_one_segment_result_is_its_best():
    sc = opah.examples.scene("wall_hole", obstacles=[Sphere([0, 0.3, 0], 0.1)])
    result = opah.plan(sc)
    assert result.settings["family"] == "straight"
    assert result.path.segments == (result.best,)


def test_via_points_give_one_segment_per_leg():
    sc = opah.examples.scene("wall_hole", via=[[0.0, 0.25, 0.2]])
    result = opah.plan(sc)
    assert result.ok and result.settings["family"] == "via" and len(result.path) == 2
    np.testing.assert_array_equal(result.path.via_points[1], [0.0, 0.25, 0.2])
    assert opah.clearance(result.path, sc.obstacles).lower_bound >= sc.margin
    assert dense_clearance(result.path, sc.obstacles) >= sc.margin


@pytest.mark.parametrize(
    "via, message",
    [
        ([[0.0, 0.0, 0.0]], r"via\[0\]: \(0, 0, 0\) is 0 from the obstacles"),
        ([[0.0, 0.25, 0.2], [0.0, 0.5, 0.5]], r"via\[1\]: .* closer than the margin"),
        ([[float("nan"), 0.0, 0.0]], r"via: must be finite"),
        ([[0.0, 0.25]], r"via: expected a non-empty list"),
        ([], r"via: expected a non-empty list"),
    ],
)
def test_bad_via_points_name_the_field(via, message):
    with pytest.raises(opah.ScenarioError, match=message):
        opah.examples.scene("wall_hole", via=via)


def test_bad_via_in_a_file_is_one_line_and_writes_nothing(tmp_path, capsys):
    src = opah.scenes.scene_path("wall_hole").read_text(encoding="utf-8")
    f = tmp_path / "s.toml"
    f.write_text(src.replace('units = "m"', 'units = "m"\nvia = [[0.0, 0.0, 0.0]]'))
    out = tmp_path / "out"
    assert main(["plan", str(f), "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "via[0]" in err and str(f) in err
    assert not out.exists() or not any(out.iterdir())


def test_no_route_within_the_budget():
    sc = opah.examples.scene("wall_hole")
    # The goal sealed inside a box: OMPL finds nothing.
    box = Box([0.5, 0.0, 0.0], [0.1, 0.1, 0.1])
    shell = opah.examples.scene(
        "wall_hole", obstacles=[*sc.obstacles, *_hollow(box)], goal=[0.5, 0.0, 0.0]
    )
    with pytest.raises(RouteNotFound, match=r"found no path .* within the time budget of 0.1 s"):
        opah.plan(shell, time_budget=0.1)


def _hollow(box: Box, t: float = 0.01):
    c, h = np.asarray(box.center), np.asarray(box.half_extents)
    walls = []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            center = c.copy()
            center[axis] += sign * h[axis]
            half = h + t
            half[axis] = t
            walls.append(Box(center, half))
    return walls


def test_cli_no_route_is_one_line_exit_2_nothing_written(tmp_path, capsys):
    sc = opah.examples.scene("wall_hole")
    box = Box([0.5, 0.0, 0.0], [0.1, 0.1, 0.1])
    sealed = sc.replace(obstacles=[*sc.obstacles, *_hollow(box)], goal=[0.5, 0.0, 0.0])
    f = sealed.to_file(tmp_path / "sealed.toml")
    out = tmp_path / "out"
    assert main(["plan", str(f), "--time-budget", "0.1", "--out", str(out)]) == 2
    cap = capsys.readouterr()
    assert len(cap.err.strip().splitlines()) == 1 and "found no path" in cap.err
    assert not out.exists() or not any(out.iterdir())


def test_cli_prints_the_segments_and_the_family(capsys):
    f = opah.scenes.scene_path("shelf")
    assert main(["plan", str(f)]) == 0
    text = capsys.readouterr().out
    assert "family 'route'" in text and "segment(s)" in text


def test_without_ompl_the_error_names_the_extra(monkeypatch):
    real = builtins.__import__

    def no_ompl(name, *args, **kwargs):
        if name == "ompl" or name.startswith("ompl."):
            raise ImportError(f"No module named {name!r}")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_ompl)
    with pytest.raises(opah.OpahError, match=r"pip install 'opah\[route\]'"):
        opah.plan(opah.examples.scene("bug_trap"))


def test_result_json_keeps_the_path(tmp_path):
    result = opah.plan(opah.examples.scene("shelf"))
    res, _ = result.write(tmp_path)
    d = json.loads(res.read_text())
    assert len(d["path"]["segments"]) == len(result.path)
    assert opah.PlanResult.from_json(res).path == result.path


def test_commands_that_need_a_pair_say_so(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["plan", str(opah.scenes.scene_path("shelf")), "--out", str(out)]) == 0
    capsys.readouterr()
    res = out / "result.json"
    assert main(["surface", str(res)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "route stage" in err
    # The report and the motion take a route (tests/cli/test_route_motion.py reads them).
    assert main(["report", str(res), "--out", str(tmp_path / "r.html")]) == 0
    assert (tmp_path / "r.html").exists()


def test_an_edited_route_result_is_refused(tmp_path):
    result = opah.plan(opah.examples.scene("shelf"))
    d = json.loads(result.to_json())
    seg = d["path"]["segments"][0]
    # Through the middle board: the certified clearance fails on reading.
    seg["control_points"][1] = [0.6, 0.0, 0.3]
    seg["control_points"][2] = [0.6, 0.0, 0.3]
    if len(d["path"]["segments"]) == 1:
        d["best"] = {"control_points": seg["control_points"], "shape": seg["shape"]}
    with pytest.raises(opah.OpahError, match=r"path.*(clearance|tangents)"):
        opah.PlanResult.from_json(json.dumps(d))
    d = json.loads(result.to_json())
    d["path"]["segments"][0]["control_points"][0] = [0.6, 0.1, 0.46]
    with pytest.raises(opah.OpahError, match=r"path"):
        opah.PlanResult.from_json(json.dumps(d))


def _points_beside_the_hole():
    """wall_hole with two point obstacles at y = −0.3, beside the wall's hole (y ∈ [0.17,
    0.33]): the chord hits the wall, and so does every curve of the one polygon (start, P1,
    P2, goal), whose points all have y ≤ 0."""
    pts = [Point([-0.25, -0.3, -0.1]), Point([0.25, -0.3, -0.1])]
    sc = opah.examples.scene("wall_hole")
    # "auto" sweeps free polygons before the pairs: draw their inner points where the
    # pairs' are (a small box around y = −0.3), so that they do not find the hole either.
    region = {"type": "box", "low": [-0.26, -0.31, -0.11], "high": [0.26, -0.29, -0.09]}
    return sc.replace(
        obstacles=[*sc.obstacles, *pts], candidates="auto", samples=2000, control_region=region
    )


def test_auto_hands_over_to_the_route_stage_when_no_polygon_clears():
    sc = _points_beside_the_hole()
    # The premise, by numpy on the polygon's curves: each crosses the wall's plane x = 0
    # below the hole (y < 0.17 − margin), so none clears.
    poly = sc.polygons()[0]
    rng = np.random.default_rng(0)
    lo, hi = np.array(sc.shape_box.low), np.array(sc.shape_box.high)
    for lam in rng.uniform(lo, hi, size=(200, 3)):
        r = opah.Curve(poly, lam, domain="any").evaluate(np.linspace(0, 1, 2001))
        assert r[np.argmin(np.abs(r[:, 0])), 1] < 0.17 - sc.margin
    result = opah.plan(sc, seed=2)
    assert result.ok and result.settings["family"] == "route"
    assert result.settings["candidates"] == "auto"
    swept = result.settings["swept"]
    assert swept["family"] == "pairs" and swept["valid_pairs"] == 0 and swept["curves"] > 0
    cert = opah.clearance(result.path, sc.obstacles)
    assert cert.lower_bound >= sc.margin
    # Dense check, the points included (the numpy distance knows boxes; points by hand).
    boxes = [ob for ob in sc.obstacles if isinstance(ob, Box)]
    t = np.linspace(0.0, 1.0, 4001)
    for s in result.path.segments:
        r = s.evaluate(t)
        assert numpy_distance(r, boxes).min() >= sc.margin
        for ob in sc.obstacles:
            if isinstance(ob, Point):
                assert np.linalg.norm(r - np.asarray(ob.at), axis=1).min() >= sc.margin
    # Explicit "pairs" keeps the paper's behaviour: infeasible, no route.
    paired = opah.plan(sc.replace(candidates="pairs"), seed=2)
    assert paired.status == "infeasible" and paired.path is None


def test_start_inside_an_obstacle_names_the_start(tmp_path, capsys):
    sc = opah.examples.scene("wall_hole", start=[0.0, 0.0, -0.3])
    with pytest.raises(opah.OpahError, match=r"^start: \(0, 0, -0.3\) is inside an obstacle"):
        opah.plan(sc)
    f = sc.to_file(tmp_path / "inside.toml")
    out = tmp_path / "out"
    assert main(["plan", str(f), "--out", str(out)]) in (1, 2)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "start" in err
    assert not out.exists() or not any(out.iterdir())


def test_goal_inside_an_obstacle_names_the_goal():
    sc = opah.examples.scene("narrow_slot", goal=[0.0, 0.0, 0.44])
    with pytest.raises(opah.OpahError, match=r"^goal: \(0, 0, 0.44\) is inside an obstacle"):
        opah.plan(sc, time_budget=0.5)


def test_single_cubic_fit_is_certified_or_nothing():
    import time

    from opah.planning.single_cubic import fit_single

    sc = opah.examples.scene("wall_hole")
    need = sc.margin + sc.tool_radius
    route = np.array([sc.start, [-0.05, 0.25, 0.2], [0.05, 0.25, 0.2], sc.goal])
    assert fit_single(route, sc.obstacles, need, deadline=time.perf_counter()) is None
    curve = fit_single(route, sc.obstacles, need)
    assert curve is not None
    assert opah.clearance(curve, sc.obstacles).lower_bound >= need
    assert dense_clearance(opah.Path([curve]), sc.obstacles) >= need
    # Through the hole in one cubic, no longer than 1.01 × the route.
    ell = float(np.linalg.norm(np.diff(route, axis=0), axis=1).sum())
    assert curve.length() <= 1.01 * ell
