"""A route is a pure function of (scenario, seed): however many routes a process plans
before it, and in which order (OMPL's generators are reseeded per search; real OMPL from
PyPI, the test extra). Fresh processes are real subprocesses."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import opah
from opah.planning.ompl_route import find_route, ompl_seed

pytest.importorskip("ompl")

SCENES = ("wall_hole", "narrow_slot")

_SCRIPT = """
import json, sys
import opah
out = {}
for name in sys.argv[2:]:
    r = opah.plan(opah.examples.scene(name), seed=int(sys.argv[1]))
    out.setdefault(name, []).append(r.path.to_dict())
print(json.dumps(out))
"""


def _fresh(seed: int, *names: str) -> dict:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    done = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(seed), *names],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        timeout=600,
    )
    return json.loads(done.stdout)


def test_alternating_routes_in_one_process_equal_each_alone():
    seed = 4
    alone = {name: _fresh(seed, name)[name][0] for name in SCENES}
    # In one process: a, b, a, b; every plan gives the bits of its scene planned alone.
    mixed = _fresh(seed, *SCENES, *SCENES)
    for name in SCENES:
        assert mixed[name] == [alone[name], alone[name]]
    # And in this (test) process, after whatever it planned before.
    for name in reversed(SCENES):
        here = opah.plan(opah.examples.scene(name), seed=seed).path.to_dict()
        assert json.loads(json.dumps(here)) == alone[name]
    # The scenes' paths differ, so the comparison is not of one constant path.
    assert alone[SCENES[0]] != alone[SCENES[1]]


def test_the_seed_changes_the_route():
    sc = opah.examples.scene("wall_hole")
    need = sc.margin + sc.tool_radius
    a = find_route(sc.obstacles, sc.start, sc.goal, need, seed=1)
    b = find_route(sc.obstacles, sc.start, sc.goal, need, seed=2)
    again = find_route(sc.obstacles, sc.start, sc.goal, need, seed=1)
    np.testing.assert_array_equal(a, again)
    assert a.shape != b.shape or not np.array_equal(a, b)


def test_ompl_seeds_are_valid_and_distinct():
    seeds = {ompl_seed(s, k) for s in range(20) for k in range(4)}
    assert len(seeds) == 80
    assert all(1 <= s <= 2**31 - 1 for s in seeds)
