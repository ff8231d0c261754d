"""A mesh's notes (zero-area faces dropped, an open mesh, faces repaired) point at the caller's
own line, however the mesh reached opah: ``Mesh(...)``, ``Obstacle.from_dict``, a scene, a
scenario dict or a scenario file. Each case records the warning and compares its file and line
with the line that made the call (read from this file's frame, not hard-coded)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import opah
from opah.errors import OpahWarning
from opah.scene import Mesh, Obstacle, Scene

# A tetrahedron wound outward (each face's normal points away from the opposite vertex).
V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])

CASES = {
    "zero-area faces dropped": (V, np.vstack([F, [[0, 0, 1]]]), "dropped 1 faces of zero area"),
    "open": (V, F[:3], "the mesh is not closed"),
    "inside out": (V, F[:, ::-1], "faces of the closed mesh were wound against"),
}


def _recorded(call):
    """The one note ``call`` (a lambda of this file) gives: (its file and line, the lambda's
    file and line, its text)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    notes = [w for w in caught if issubclass(w.category, OpahWarning)]
    assert len(notes) == 1, [str(w.message) for w in caught]
    want = (call.__code__.co_filename, call.__code__.co_firstlineno)
    return (notes[0].filename, notes[0].lineno), want, str(notes[0].message)


@pytest.mark.parametrize("case", CASES, ids=list(CASES))
@pytest.mark.parametrize("route", ["Mesh", "from_dict", "Scene", "Scenario.from_dict"])
def test_a_mesh_note_points_at_the_callers_line(case, route):
    v, f, text = CASES[case]
    d = {"type": "mesh", "vertices": v.tolist(), "faces": f.tolist()}
    calls = {
        "Mesh": lambda: Mesh(v, f),
        "from_dict": lambda: Obstacle.from_dict(d),
        "Scene": lambda: Scene.from_dict({"obstacles": [d]}),
        "Scenario.from_dict": lambda: opah.Scenario.from_dict(
            {"start": [5, 5, 5], "goal": [9, 9, 9], "obstacles": [d]}
        ),
    }
    got, want, message = _recorded(calls[route])
    assert text in message
    assert want[0] == __file__ and got == want


def test_a_scenario_files_mesh_note_points_at_the_line_that_read_it(tmp_path):
    (tmp_path / "m.obj").write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in V)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F[:3])
    )
    scen = tmp_path / "s.json"
    scen.write_text(
        json.dumps(
            {
                "start": [5, 5, 5],
                "goal": [9, 9, 9],
                "obstacles": [{"type": "mesh", "file": "m.obj"}],
            }
        )
    )
    got, want, message = _recorded(lambda: opah.Scenario.from_file(scen))
    assert "m.obj" in message and "the mesh is not closed" in message
    assert want[0] == __file__ and got == want
