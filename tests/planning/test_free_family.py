"""candidates = "free": plans, control_region validation (API, file, CLI), "auto", refinement
and result files. Clearances are checked against distances computed with numpy."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

import opah
from opah.cli import main
from opah.control_region import ControlRegion, default_region
from opah.paper.examples import paper
from opah.planning.result import PlanResult
from opah.scene import Point, Sphere

FREE_SCENE = """
start = [0, 0, 0]
goal = [10, 0, 0]
candidates = "free"
samples = 400
margin = 0.2
{region}
[[obstacles]]
type = "sphere"
center = [5, 0, 0]
radius = 1.5
"""
BOX = 'control_region = { type = "box", low = [1, -5, -5], high = [9, 5, 5] }'


def _dense_clearance(curve, sc) -> float:
    """The distance from 20 001 points of the curve to the scene's spheres, by numpy."""
    pts = curve.evaluate(np.linspace(0, 1, 20001))
    d = [np.linalg.norm(pts - ob.center, axis=1) - ob.radius for ob in sc.obstacles]
    return float(np.min(d)) - sc.tool_radius


@pytest.fixture(scope="module")
def blocked():
    """A sphere on the chord: the chord is blocked, free polygons go round it."""
    sc = opah.Scenario.from_dict(
        {
            "start": [0, 0, 0],
            "goal": [10, 0, 0],
            "obstacles": [{"type": "sphere", "center": [5, 0, 0], "radius": 1.5}],
            "margin": 0.2,
            "samples": 2000,
            "seed": 4,
        }
    )
    return sc


def test_a_free_plan_keeps_the_margin_by_a_dense_numpy_check(blocked):
    r = opah.plan(blocked.replace(candidates="free"), keep=200)
    assert r.status == "ok" and r.scenario.candidates == "free"
    for c, clear in ((r.pair.curve, r.pair.clearance), (r.pair.partner, r.pair.partner_clearance)):
        dense = _dense_clearance(c, blocked)
        # Certified: never above the true clearance (dense sampling is above it by at most
        # the curve's sampling gap); and both above the margin.
        assert clear >= blocked.margin and dense >= blocked.margin
        assert clear <= dense + 1e-9 and dense - clear < 1e-3
        # Ends fixed, inner points in the default region.
        lo, hi = default_region(blocked.start, blocked.goal, blocked.obstacles, 0.2, 0.0).bounds()
        cp = c.control_points
        assert np.array_equal(cp[0], blocked.start) and np.array_equal(cp[3], blocked.goal)
        assert np.all((cp[1:3] >= lo) & (cp[1:3] <= hi))
    # The pair is one polygon's two curves.
    assert np.array_equal(r.pair.curve.control_points, r.pair.partner.control_points)
    # OP is the free objective's (O_d weighs 0): recomputed from the curve's metrics.
    m = r.best.metrics()
    want = r.scenario.objective.op(m)
    assert r.pair.best_op == pytest.approx(want, rel=1e-12)


def test_a_free_plan_takes_the_tool_radius_off_each_polygons_clearance(blocked):
    # Every kept pair on its own polygon, certified in one core call, less the tool's radius.
    sc = blocked.replace(candidates="free", tool_radius=0.3, samples=400)
    r = opah.plan(sc, keep=60)
    assert r.status == "ok"
    for c, clear in ((r.pair.curve, r.pair.clearance), (r.pair.partner, r.pair.partner_clearance)):
        dense = _dense_clearance(c, sc)
        assert clear <= dense + 1e-9 and dense - clear < 1e-3


def test_auto_sweeps_free_polygons_when_the_chord_is_blocked(blocked):
    # With a point obstacle (a scene without any goes to the route stage).
    sc = blocked.replace(obstacles=[*blocked.obstacles, Point([5, 8, 0])])
    r = opah.plan(sc, keep=200)
    assert r.status == "ok"
    assert r.settings["candidates"] == "auto" and r.settings["family"] == "free"
    assert r.scenario.candidates == "free"


def test_auto_returns_the_chord_on_the_paper_scenes():
    for ex in (1, 2, 3):
        r = opah.plan(paper(ex, candidates="auto"))
        assert r.settings["family"] == "chord" and r.status == "ok"


def _no_free_polygon_clears() -> opah.Scenario:
    # A region entirely inside a big sphere around the chord: every free curve is blocked;
    # the paper's pairs over two point obstacles far off the chord still clear.
    return opah.Scenario.from_dict(
        {
            "start": [0, 0, 0],
            "goal": [10, 0, 0],
            "obstacles": [
                {"type": "sphere", "center": [5, 0, 0], "radius": 2.0},
                {"type": "point", "at": [3, 9, 0]},
                {"type": "point", "at": [7, 9, 0]},
            ],
            "control_region": {"type": "box", "low": [4, -1, -1], "high": [6, 1, 1]},
            "samples": 300,
            "margin": 0.2,
        }
    )


def test_auto_falls_back_to_the_pairs_when_no_free_polygon_clears():
    sc = _no_free_polygon_clears()
    r = opah.plan(sc, keep=50)
    assert r.settings["family"] == "pairs" and r.scenario.candidates == "pairs"
    assert "free polygons" in r.settings["free"]


def test_a_fallback_family_gets_what_is_left_of_the_budget():
    # The pairs family runs within what the chord and the free sweep left of the 5 s.
    r = opah.plan(_no_free_polygon_clears(), keep=50, time_budget=5.0)
    assert r.settings["family"] == "pairs" and r.ok
    assert 0.5 * 5.0 < r.settings["time_budget"]["seconds"] < 5.0


def test_auto_goes_to_the_route_stage_when_no_free_polygon_clears_and_pairs_cannot():
    pytest.importorskip("ompl")
    sc = opah.Scenario.from_dict(
        {
            "start": [0, 0, 0],
            "goal": [10, 0, 0],
            "obstacles": [
                {"type": "sphere", "center": [5, 0, 0], "radius": 2.0},
                {"type": "point", "at": [3, 9, 0]},
            ],
            "control_region": {"type": "box", "low": [4, -1, -1], "high": [6, 1, 1]},
            "samples": 300,
            "margin": 0.2,
        }
    )
    r = opah.plan(sc, keep=50)
    assert r.status == "ok" and r.settings["candidates"] == "auto"
    assert "free polygons" in r.settings["free"] and r.path is not None
    assert r.path.length() > 10.0


def test_the_same_free_plan_on_one_and_two_threads(blocked):
    sc = blocked.replace(candidates="free", samples=500)
    a, b = (opah.plan(sc, keep=100, threads=t).to_dict() for t in (1, 2))
    for d in (a, b):
        d.pop("timings")
        d["settings"].pop("evaluated_pairs")
    assert a == b


def test_joint_refinement_of_a_free_result(blocked):
    sc = blocked.replace(candidates="free", samples=500)
    r = opah.plan(sc, keep=100, refine="joint")
    ref = r.refinement
    assert ref is not None
    c = ref.curve
    assert _dense_clearance(c, sc) >= sc.margin
    assert ref["op"] <= r.pair.best_op
    again = opah.plan(sc, keep=100, refine="joint").refinement
    assert np.array_equal(again.curve.control_points, c.control_points)


def test_a_free_result_file_reads_back(blocked, tmp_path):
    r = opah.plan(blocked.replace(candidates="free", samples=400), keep=50)
    text = r.to_json()
    back = PlanResult.from_json(text)
    assert np.array_equal(back.best.control_points, r.best.control_points)
    assert back.to_json() == text
    # An edited inner point outside the control region is named.
    bad = json.loads(text)
    bad["pair"]["curve"]["control_points"][1] = [50.0, 50.0, 50.0]
    with pytest.raises(opah.OpahError, match=r"pair\.curve\.control_points"):
        PlanResult.from_json(json.dumps(bad))


@pytest.mark.parametrize(
    ("region", "field"),
    [
        ({"type": "box", "low": [1, 1, 1], "high": [1, 2, 2]}, "control_region: the box is empty"),
        ({"type": "box", "low": [5, 0, 0], "high": [1, 2, 2]}, "control_region: the box is empty"),
        ({"type": "box", "low": [0, float("nan"), 0], "high": [1, 2, 2]}, "control_region.low"),
        ({"type": "box", "low": [0, 0, 0], "high": [1, float("inf"), 2]}, "control_region.high"),
        ({"type": "box", "low": [0, 0, 0], "high": [1, 1e60, 2]}, "control_region.high[1]"),
        ({"type": "box", "low": [0, 0, 0], "high": [1, 1e9, 2]}, "chords"),
        ({"type": "box", "low": [0, 0], "high": [1, 2]}, "control_region.low"),
        ({"type": "box", "low": [[0, 0, 0]], "high": [1, 2, 3]}, "control_region.low"),
        ({"type": "box", "low": [0, 0, 0]}, "control_region.high: missing"),
        ({"type": "ellipsoid", "center": [0, 0, 0], "radii": [1, 0, 1]}, "radii[1]"),
        ({"type": "ellipsoid", "center": [0, 0, 0], "radii": [1, -1, 1]}, "radii[1]"),
        (
            {"type": "ellipsoid", "center": [0, 0, 0], "radii": [1, 1, 1], "low": 1},
            "control_region.low",
        ),
        ({"type": "cone"}, "control_region.type"),
        ([0, 0, 0], "control_region"),
        ("box", "control_region"),
    ],
)
def test_bad_control_regions_name_the_field(region, field):
    with pytest.raises(opah.OpahError, match=re.escape(field)):
        paper(1, candidates="free", control_region=region)


def test_a_bad_control_region_in_a_file_is_one_line_and_writes_nothing(tmp_path, capsys):
    for region in (
        'control_region = { type = "box", low = [1, 1, 1], high = [1, 2, 2] }',
        'control_region = { type = "box", low = [1, nan, 1], high = [2, 2, 2] }',
        'control_region = { type = "ellipsoid", center = [1, 1, 1], radii = [1, 1, inf] }',
        'control_region = { type = "box", low = [0, 0, 0], high = [1, 2, 1e300] }',
        'control_region = { type = "box", low = [0, 0, 0, 0], high = [1, 2, 3] }',
    ):
        p = tmp_path / "s.toml"
        p.write_text(FREE_SCENE.format(region=region))
        out = tmp_path / "out"
        code = main(["plan", str(p), "--out", str(out), "--quiet"])
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 1 and len(err) == 1, err
        assert "control_region" in err[0] and str(p) in err[0] and "Traceback" not in err[0]
        assert not out.exists()


def test_opah_plan_prints_the_free_family(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(FREE_SCENE.format(region=BOX))
    assert main(["plan", str(p)]) == 0
    out = capsys.readouterr().out
    assert "family 'free'" in out or "candidate family: free" in out, out


def test_control_region_round_trips_through_files(tmp_path):
    sc = paper(
        1,
        candidates="free",
        control_region={"type": "ellipsoid", "center": [30, 20, 20], "radii": [10, 10, 10]},
    )
    for name in ("s.toml", "s.json"):
        back = opah.Scenario.from_file(sc.to_file(tmp_path / name))
        assert back == sc and back.control_region == sc.control_region
    assert isinstance(back.control_region, ControlRegion)
    assert "ellipsoid" in sc.summary()


def test_the_default_region_reaches_past_the_obstacles_near_the_chord():
    ball = Sphere([5, 0, 0], 1.5)
    far = Sphere([500, 500, 500], 1.0)  # beyond a chord from the path: ignored
    lo, hi = default_region([0, 0, 0], [10, 0, 0], [ball, far], 0.2, 0.1).bounds()
    pad = 0.2 + 0.1 + 10 / 4
    assert np.allclose(lo, [-pad, -1.5 - pad, -1.5 - pad])
    assert np.allclose(hi, [10 + pad, 1.5 + pad, 1.5 + pad])


def test_a_free_results_tables_and_figures_carry_each_rows_polygon(blocked, tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from opah.engine.free_stream import FreeStream  # noqa: F401 - the stream regenerates below
    from opah.planning.free_family import candidate_polygons, cbc_polygons, row_polygons
    from opah.plot.plan import plot_candidates

    sc = blocked.replace(candidates="free", samples=400)
    r = opah.plan(sc, keep=50)
    c = r.candidates
    # A and B per row: the polygon the sample index regenerates (bit for bit).
    regen = row_polygons(sc, c.sample, np.random.SeedSequence(sc.seed), "uniform", 8192)
    np.testing.assert_array_equal(c.a, regen[:, 1])
    np.testing.assert_array_equal(c.b, regen[:, 2])
    np.testing.assert_array_equal(candidate_polygons(r), regen)
    # The CSV has them, so a row's curve is rebuilt from the file alone.
    path = c.write_csv(tmp_path / "candidates.csv")
    rows = np.genfromtxt(path, delimiter=",", names=True)
    i = 3
    poly = np.array(
        [
            sc.start,
            [rows[f"a_{j}"][i] for j in (1, 2, 3)],
            [rows[f"b_{j}"][i] for j in (1, 2, 3)],
            sc.goal,
        ]
    )
    lam = [rows[f"shape_{j}"][i] for j in (1, 2, 3)]
    assert np.isclose(opah.Curve(poly, lam, domain="any").length(), rows["length"][i], rtol=1e-12)
    # The CBC row is the chosen polygon's λ = 0 curve, not the chord's.
    chosen = r.pair.best.control_points
    np.testing.assert_array_equal(cbc_polygons(r)[0], chosen)
    cbc = opah.Curve(chosen, (0.0, 0.0, 0.0), domain="any")
    assert r.cbc["length"][0] == pytest.approx(cbc.length(), rel=1e-12)
    assert r.cbc["length"][0] > 1.0001 * 10.0  # the chord would be 10
    # The figure draws the CBC and every candidate on the row's own polygon.
    fig = plot_candidates(r, max_pairs=5)
    lines = {ln.get_gid(): ln for ln in fig.axes[0].lines}
    x, y, z = lines["cbc:0"].get_data_3d()
    np.testing.assert_allclose(np.c_[x, y, z], cbc.evaluate(np.linspace(0, 1, 101)), atol=1e-12)
    j = int(np.flatnonzero(c.is_candidate)[0])
    x, y, z = lines[f"candidate:{j}"].get_data_3d()
    want = opah.Curve(regen[j], c.shape[j], domain="any").evaluate(np.linspace(0, 1, 101))
    np.testing.assert_allclose(np.c_[x, y, z], want, atol=1e-12)
    # The result file keeps A and B; an edited one outside the region is named.
    text = r.to_json()
    assert PlanResult.from_json(text).candidates == c
    bad = json.loads(text)
    bad["candidates"]["a"][2] = [50.0, 50.0, 50.0]
    with pytest.raises(opah.OpahError, match=r"candidates\.a\[2\]"):
        PlanResult.from_json(json.dumps(bad))
    # The paper's families have no A, B columns (their tables are as before).
    assert paper(1).replace(samples=200).candidates != "free"
    r1 = opah.plan(paper(1), samples=200)
    assert r1.candidates.a is None and "a_1" not in r1.candidates.csv().split("\n")[0]
