"""Fuzzed inputs (hypothesis, bounded: the "ci" profile's 60 examples per test).

* Generated scenarios, valid and corrupted (wrong types, NaN/inf, huge numbers, junk bytes),
  through ``Scenario.from_dict`` / ``from_file`` and through the CLI in-process
  (``opah check`` and a small ``opah plan``): each ends in a result or a one-line exit 1,
  never a traceback, an internal error, a NaN in any output, or more than the deadline.
* Far-offset and multi-scale curves through the certified clearance, against a dense
  sampling of the curve (numpy): lower bound ≤ sampled minimum, distance ≤ sampled minimum
  + the reported tolerance.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import tempfile
from pathlib import Path

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import opah
from opah import OpahError, Scenario
from opah.cli import main

FAST = settings(deadline=20_000, suppress_health_check=[HealthCheck.too_slow])

finite = st.floats(-50, 50, allow_nan=False)
point = st.lists(finite, min_size=3, max_size=3)
junk = st.one_of(
    st.booleans(),
    st.text(max_size=4),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**30), 10**30),
    st.lists(st.one_of(st.floats(), st.booleans(), st.text(max_size=2)), max_size=4),
    st.none(),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def maybe(valid):
    """Mostly the valid value, sometimes junk: each key is corrupted on its own."""
    return st.one_of(valid, valid, valid, junk)


obstacle = st.one_of(
    st.fixed_dictionaries({"type": st.just("point"), "at": maybe(point)}),
    st.fixed_dictionaries(
        {"type": st.just("sphere"), "center": maybe(point), "radius": maybe(st.floats(0.01, 3))}
    ),
    st.fixed_dictionaries(
        {
            "type": maybe(st.just("box")),
            "center": maybe(point),
            "half_extents": maybe(st.lists(st.floats(0.01, 3), min_size=3, max_size=3)),
        }
    ),
)

scenario = st.fixed_dictionaries(
    {
        "start": maybe(point),
        "goal": maybe(point),
        "obstacles": maybe(st.lists(obstacle, min_size=2, max_size=5)),
    },
    optional={
        "candidates": maybe(
            st.one_of(
                st.sampled_from(["rows", "pairs", "permutations"]),
                st.lists(
                    st.lists(st.integers(0, 4), min_size=2, max_size=2), min_size=1, max_size=3
                ),
            )
        ),
        "margin": maybe(st.floats(0, 2)),
        "tool_radius": maybe(st.floats(0, 1)),
        "shape_box": maybe(st.just([[-2, -1, -1], [1, 2, 3]])),
        "weights": maybe(st.just([0.25, 0.25, 0.25, 0.25])),
        "samples": maybe(st.integers(1, 30)),
        "seed": maybe(st.integers(0, 2**40)),
        "normalize": maybe(st.sampled_from(["chord", "none"])),
        "units": maybe(st.just("cm")),
    },
)


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:
            code = exc.code
    return code, out.getvalue(), err.getvalue().strip().splitlines()


def check_outcome(code, out, err):
    assert code in (0, 1, 2), (code, err)
    assert not any("Traceback" in line or "internal error" in line for line in err), err
    errors = [line for line in err if re.match(r"opah( \w+)?: error: ", line)]
    if code == 1:
        assert len(errors) == 1, err
    else:
        assert not errors, err
    assert not re.search(r"\bnan\b", out, re.IGNORECASE), out


@FAST
@given(scenario)
def test_scenarios_from_dict_end_in_a_scenario_or_one_line(d):
    try:
        sc = Scenario.from_dict(d, source="fuzz.json")
    except OpahError as exc:
        msg = str(exc)
        assert msg.startswith("fuzz.json: ") and "\n" not in msg
        return
    assert sc == Scenario.from_dict(sc.to_dict())  # valid ones round-trip
    assert all(math.isfinite(v) for v in sc.weights)


@FAST
@given(scenario, st.sampled_from([".json", ".toml"]), st.booleans())
def test_scenario_files_through_the_cli(d, suffix, plan_it):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / f"s{suffix}"
        if suffix == ".json":
            p.write_text(json.dumps(d))  # NaN and Infinity as JSON writes them
        else:
            try:
                import tomli_w

                p.write_text(tomli_w.dumps(d))
            except (TypeError, ValueError):  # not representable in TOML (None, NaN keys)
                p.write_text(json.dumps(d))
        code, out, err = run_cli("check", p)
        check_outcome(code, out, err)
        if plan_it and code == 0:
            code, out, err = run_cli(
                "plan", p, "--samples", "12", "--keep", "12", "--quiet", "--out", Path(tmp) / "o"
            )
            check_outcome(code, out, err)
            if code in (0, 2):
                back = opah.planning.PlanResult.from_json(Path(tmp) / "o" / "result.json")
                assert back.status == ("ok" if code == 0 else "infeasible")


@FAST
@given(st.binary(max_size=200), st.sampled_from([".json", ".toml"]))
def test_junk_bytes_are_one_line_errors(data, suffix):
    with tempfile.TemporaryDirectory() as tmp:
        p = Path(tmp) / f"s{suffix}"
        p.write_bytes(data)
        code, out, err = run_cli("check", p)
        assert code == 1
        check_outcome(code, out, err)
        q = Path(tmp) / "result.json"
        q.write_bytes(data)
        code, out, err = run_cli("surface", q)
        assert code == 1
        check_outcome(code, out, err)


@settings(deadline=20_000)
@given(
    st.lists(st.floats(-1, 1), min_size=12, max_size=12),
    st.integers(-2, 5),  # size 10^s
    st.integers(0, 8),  # offset 10^k from the origin
    st.lists(st.floats(-2, 1), min_size=3, max_size=3),
    st.floats(0, 1),
    st.integers(-9, -1),  # the obstacle 10^g × size from the curve
)
def test_clearance_certified_against_dense_sampling(v, s, k, lam, t0, g):
    size, off = 10.0**s, 10.0**k
    cp = off + size * np.array(v).reshape(4, 3)
    try:
        curve = opah.Curve(cp, lam, domain="any")
    except OpahError:
        return  # a degenerate polygon
    q = curve.evaluate(t0)[0]
    d = np.array([1.0, -0.5, 0.25]) / np.linalg.norm([1.0, -0.5, 0.25])
    at = q + d * size * 10.0**g
    r = opah.clearance(curve, [opah.scene.Point(at)])
    t = np.linspace(0.0, 1.0, 20_001)
    dense = float(np.min(np.linalg.norm(curve.evaluate(t) - at, axis=1)))
    slop = 16 * np.finfo(float).eps * (off + 10 * size)
    assert np.isfinite([r.distance, r.lower_bound, r.tolerance]).all()
    assert r.lower_bound <= dense + slop
    # Sampled points are actual curve points, so the sampled minimum is ≥ the truth: the
    # certificate (lower ≤ truth ≤ distance ≤ truth + tolerance) implies both bounds below.
    assert r.distance <= dense + r.tolerance + slop
    assert r.distance - r.lower_bound <= r.tolerance * (1 + 1e-12)
    assert r.tolerance <= 1e-9 * curve_size(cp) + 1e-13 * (off + 10 * size)


def curve_size(cp):
    return max(np.linalg.norm(a - b) for a in cp for b in cp)
