"""A budgeted plan imports what its stages need before its clock starts (opah.planning.preload):
the budget is the planning's, the imports' seconds are recorded apart."""

from __future__ import annotations

import json
import subprocess
import sys

SCRIPT = """
import json, sys, time
import opah
from opah.paper.examples import paper
assert "scipy.optimize" not in sys.modules  # a fresh process: nothing imported yet
sc = paper(1)
plan = opah.plan  # the package's own modules: `import opah`'s cost, not the plan's
t0 = time.perf_counter()
r = plan(sc, samples=200, refine=True, time_budget=0.4)
wall = time.perf_counter() - t0
print(json.dumps({"timings": r.timings, "wall": wall, "refine": r.settings.get("refine"),
                  "refined": r.refinement is not None,
                  "loaded": [m for m in ("scipy.optimize", "scipy.cluster.hierarchy")
                             if m in sys.modules]}))
"""


def test_a_budgeted_plan_pays_its_imports_before_the_clock():
    r = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout.strip().splitlines()[-1])
    t = d["timings"]
    assert d["loaded"] == ["scipy.optimize", "scipy.cluster.hierarchy"]
    # The imports took time, recorded apart from the planning's total ...
    assert t["preload"] > 0.0
    assert abs(d["wall"] - (t["preload"] + t["total"])) < 0.05
    # ... which keeps the budget (within 20 % + 50 ms), and the refinement ran within it
    # instead of being skipped for the time scipy.optimize's import took.
    assert t["total"] <= 1.2 * 0.4 + 0.05
    assert d["refined"] and d["refine"] is None


def test_a_plan_without_a_budget_records_no_preload():
    import opah
    from opah.paper.examples import paper

    r = opah.plan(paper(1), samples=200)
    assert "preload" not in r.timings
    # Once loaded, a budgeted plan's preload costs nothing and is not recorded.
    r = opah.plan(paper(1), samples=200, time_budget=1.0)
    r = opah.plan(paper(1), samples=200, time_budget=1.0)
    assert "preload" not in r.timings


def test_preload_skips_an_absent_module_and_imports_the_rest(monkeypatch):
    from opah.planning import preload as pre

    # A module nobody imported yet (removed for this test), after one that is not installed.
    monkeypatch.delitem(sys.modules, "colorsys", raising=False)
    monkeypatch.setattr(pre, "MODULES", ("opah_no_such_module", "colorsys", "json"))
    assert pre.preload() == ["colorsys", "json"]
    assert "colorsys" in sys.modules


def test_preload_seconds_is_the_imports_time(monkeypatch):
    import time

    from opah.planning import preload as pre

    monkeypatch.delitem(sys.modules, "colorsys", raising=False)
    monkeypatch.setattr(pre, "MODULES", ("colorsys",))
    t0 = time.perf_counter()
    s = pre.preload_seconds()
    assert 0.0 < s <= time.perf_counter() - t0
    assert pre.preload_seconds() == 0.0  # loaded now
