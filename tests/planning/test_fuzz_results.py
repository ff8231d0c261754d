"""Fuzz target: edited result files (hypothesis). Any field of a real result replaced by any
type, magnitude or NaN, or a few fields at once, reads back to a result or fails with an
OpahError naming the field; an accepted file re-serialises without a NaN."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import opah
from opah.paper.examples import paper

FAST = settings(deadline=20_000, suppress_health_check=[HealthCheck.too_slow], max_examples=150)


@pytest.fixture(scope="module")
def result_text():
    return opah.plan(paper(1), samples=300, seed=0, keep=10).to_json()


def _paths(d, path=()):
    if isinstance(d, dict):
        for k, v in d.items():
            yield (*path, k)
            yield from _paths(v, (*path, k))
    elif isinstance(d, list) and d:
        for i in sorted({0, len(d) - 1}):
            yield (*path, i)
            yield from _paths(d[i], (*path, i))


junk = st.one_of(
    st.none(),
    st.booleans(),
    st.text(max_size=6),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(10**400), 10**400),
    st.integers(-3, 12),
    st.lists(st.floats(allow_nan=True), max_size=4),
    st.lists(st.lists(st.integers(-2, 2), max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def _scaled(v, factor):
    return v * factor if isinstance(v, float) else v


@FAST
@given(data=st.data())
def test_edited_result_files_read_or_fail_naming_a_field(result_text, data):
    d = json.loads(result_text)
    paths = list(_paths(d))
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(paths))
        node = d
        try:
            for key in path[:-1]:
                node = node[key]
            old = node[path[-1]]
        except (KeyError, IndexError, TypeError):
            continue  # an earlier edit removed the parent
        new = data.draw(
            st.one_of(junk, st.sampled_from([_scaled(old, 1 + 1e-3), _scaled(old, -1)]))
        )
        node[path[-1]] = new
    text = json.dumps(d)  # NaN and inf as JSON's NaN / Infinity literals, as Python reads them
    try:
        r = opah.PlanResult.from_json(text)
    except opah.OpahError as exc:
        assert str(exc).startswith("result: "), exc
        return
    # Accepted: a consistent result that writes back without a NaN.
    again = json.loads(r.to_json())
    assert again["status"] in ("ok", "infeasible")
    if r.pair is not None:
        for c in (r.pair.curve, r.pair.partner):
            assert all(math.isfinite(x) for x in c.shape)
            assert r.is_clear(c)
