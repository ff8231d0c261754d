"""Strict scenario types, unreadable files, damaged result files, array acceptance.

Each case is a test here: the input is refused with an OpahError whose
one-line message names the file and the field, or accepted with the value it says.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

import opah
from opah import OpahError, Scenario, ScenarioError
from opah.planning import PlanResult

BASE = {
    "start": [0.0, 0.0, 0.0],
    "goal": [10.0, 0.0, 0.0],
    "obstacles": [
        {"type": "point", "at": [3.0, 2.0, 0.0]},
        {"type": "point", "at": [7.0, 2.0, 0.0]},
    ],
}


def with_(**kw):
    d = json.loads(json.dumps(BASE))
    d.update(kw)
    return d


@pytest.mark.parametrize(
    ("key", "value", "field"),
    [
        ("candidates", [[0.7, 1.9]], "candidates[0][0]"),  # a float is not an index
        ("candidates", [[0.0, 1.0]], "candidates[0][0]"),
        ("candidates", [[False, True]], "candidates[0][0]"),  # nor is a bool
        ("candidates", ["01"], "candidates[0]"),  # nor a string
        ("candidates", [[0, 1, 1]], "candidates"),
        ("start", [True, False, True], "start[0]"),
        ("goal", ["1", 2, 3], "goal[0]"),
        ("margin", True, "margin"),
        ("tool_radius", "0.1", "tool_radius"),
        ("weights", [0.25, 0.25, 0.25, True], "weights[3]"),
        ("shape_box", [[-2, -1, -1], [1, 2, True]], "shape_box[1][2]"),
        ("samples", float("nan"), "samples"),
        ("samples", float("inf"), "samples"),
        ("samples", 2.5, "samples"),
        ("samples", True, "samples"),
        ("samples", 10**12, "samples"),
        ("seed", 1e300, "seed"),
        ("normalize", ["chord"], "normalize"),
        ("obstacles", [{"type": "point", "at": [True, 2, 0]}], "at[0]"),
        ("obstacles", [{"type": "sphere", "center": [1, 1, 1], "radius": False}], "radius"),
    ],
)
def test_strict_types_name_the_field(key, value, field):
    with pytest.raises(ScenarioError) as exc:
        Scenario.from_dict(with_(**{key: value}), source="plant.toml")
    msg = str(exc.value)
    assert msg.startswith("plant.toml: ") and field in msg and "\n" not in msg


def test_huge_samples_names_the_memory_it_would_need():
    with pytest.raises(ScenarioError, match=r"samples: .* would need [\d.]+ TiB"):
        Scenario.from_dict(with_(samples=10**12))


def test_integral_counts_and_indices_still_read():
    sc = Scenario.from_dict(with_(samples=1e4, candidates=[[0, 1], [1, 0]]))
    assert sc.samples == 10_000 and isinstance(sc.samples, int)
    assert sc.candidates == ((0, 1), (1, 0))
    sc = Scenario.from_dict(with_(candidates=np.array([[1, 0]], dtype=np.int32)))
    assert sc.candidates == ((1, 0),)


def test_scenarios_compare_and_hash():
    a, b = Scenario.from_dict(with_()), Scenario.from_dict(with_())
    assert a == b and hash(a) == hash(b)
    assert a != a.replace(seed=1)
    assert a != "not a scenario"
    assert opah.examples.paper(1) == opah.examples.paper(1)


@pytest.mark.parametrize(
    ("content", "suffix", "match"),
    [
        (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", ".toml", "not UTF-8 text"),
        ("start = [0, 0, 0] # caf\xe9".encode("latin-1"), ".toml", "byte 0xe9"),
        (b'{"start": [0, 0, 0]\x00}', ".json", "NUL"),
        (b"[" * 100_000, ".json", "not valid JSON|nested too deeply"),
        (b'{"samples": ' + b"9" * 5000 + b"}", ".json", "not valid JSON"),
        (b"start = [0, 0", ".toml", "not valid TOML"),
    ],
)
def test_unreadable_scenario_files_are_one_line_errors(tmp_path, content, suffix, match):
    p = tmp_path / f"scene{suffix}"
    p.write_bytes(content)
    with pytest.raises(ScenarioError, match=match) as exc:
        Scenario.from_file(p)
    assert str(exc.value).startswith(str(p)) and "\n" not in str(exc.value)


# -- result files -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def result():
    return opah.plan(opah.examples.paper(1), samples=300, seed=0, keep=100)


def _corrupt(d, path, value):
    *head, last = path
    for k in head:
        d = d[k]
    if value is KeyError:
        del d[last]
    else:
        d[last] = value


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("pair",), None, "pair: missing"),
        (("pair", "op"), "x", "pair.op"),
        (("pair", "op"), KeyError, "pair.op: missing"),
        (("pair", "polygon"), 99, "pair.polygon"),
        (("pair", "polygon"), 1.5, "pair.polygon"),
        (("pair", "curve", "shape"), [0, 0], "pair.curve.shape"),
        (("pair", "curve", "control_points"), [[0, 0, 0]], "pair.curve"),
        (("pair", "curve"), "oops", "pair.curve: expected a table"),
        (("status",), "maybe", "status"),
        (("scenario",), KeyError, "scenario: missing"),
        (("scenario", "start"), [1, 2], "scenario: start"),
        (("candidates", "shape"), [[1, 2]], "candidates.shape"),
        (("candidates", "op"), [1.0], "candidates.op"),
        (("candidates", "polygon", 0), 77, "candidates.polygon[0]"),
        (("cbc", "length"), [1.0], "cbc.length"),
        (("linkage",), [[1, 2, 3]], "linkage"),
        (("linkage",), "abc", "linkage"),
        (("timings",), [1], "timings"),
    ],
)
def test_damaged_result_file_names_file_and_field(tmp_path, result, path, value, field):
    d = result.to_dict()
    _corrupt(d, path, value)
    p = tmp_path / "result.json"
    p.write_text(json.dumps(d))
    with pytest.raises(OpahError) as exc:
        PlanResult.from_json(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}: ") and field in msg and "\n" not in msg, msg


def test_binary_result_file(tmp_path):
    p = tmp_path / "result.json"
    p.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(OpahError, match="not a result file"):
        PlanResult.from_json(p)


def test_result_round_trips(tmp_path, result):
    p = tmp_path / "r.json"
    result.to_json(p)
    back = PlanResult.from_json(p)
    assert back.pair.op_sum == result.pair.op_sum
    np.testing.assert_array_equal(back.candidates["shape"], result.candidates["shape"])
    np.testing.assert_array_equal(back.linkage, result.linkage)


def test_nan_result_is_never_written(tmp_path, result):
    p = tmp_path / "result.json"
    p.write_text("previous\n")
    import dataclasses

    op = np.array(result.candidates.op, dtype=float)
    op[3] = np.nan
    bad = dataclasses.replace(result, candidates=result.candidates.replace(op=op))
    with pytest.raises(opah.NonFiniteError, match=r"candidates\.op\[3\] = nan"):
        bad.to_json(p)
    assert p.read_text() == "previous\n"


# -- arrays ---------------------------------------------------------------------------------


def _unaligned(a: np.ndarray) -> np.ndarray:
    raw = bytearray(b"\0" + np.ascontiguousarray(a, dtype=np.float64).tobytes())
    out = np.frombuffer(raw, dtype=np.float64, offset=1).reshape(a.shape)
    assert out.flags.c_contiguous and not out.flags.aligned
    return out


CP = np.array([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0.0]])
SH = np.array([[0.0, 0.0, 0.0], [0.5, -0.2, 1.0], [-1.0, 1.0, 2.0]])


@pytest.mark.parametrize(
    "make",
    [
        _unaligned,
        lambda a: np.repeat(a, 2, axis=1)[:, ::2],  # strided
        lambda a: np.asfortranarray(a),
        lambda a: a.astype(">f8"),  # big-endian
        lambda a: a.tolist(),
    ],
)
def test_any_array_numpy_views_as_float64(make):
    pts = [opah.scene.Point([2.0, 3.0, 0.0])]
    want_m = opah.batch_metrics(CP, SH)["length"]
    want_c = opah.batch_clearance(CP, SH, pts)
    np.testing.assert_array_equal(opah.batch_metrics(make(CP), make(SH))["length"], want_m)
    np.testing.assert_array_equal(opah.batch_clearance(make(CP), make(SH), pts), want_c)
    assert opah.Curve(make(CP), SH[1]).length() == opah.Curve(CP, SH[1]).length()


def test_binding_still_refuses_what_it_cannot_read():
    from opah import _core

    with pytest.raises(OpahError, match="C-contiguous"):
        _core.batch_metrics(_unaligned(CP), SH, "nonnegative")


def test_booleans_are_not_numbers():
    with pytest.raises(OpahError, match="shapes: expected numbers, got booleans"):
        opah.batch_metrics(CP, np.zeros((2, 3), dtype=bool))


# -- killed survivors of `make mutate` (opah/scenario.py) ------------------------------------


def test_sizes_in_messages_are_binary_units():
    from opah._reader import file_size

    got = [file_size(1024**k) for k in range(7)]
    assert got == [
        "1.0 B",
        "1.0 KiB",
        "1.0 MiB",
        "1.0 GiB",
        "1.0 TiB",
        "1.0 PiB",
        "1024.0 PiB",
    ]
    assert file_size(1023) == "1023.0 B"


def test_a_scenario_that_is_not_a_table_names_the_top_level():
    with pytest.raises(ScenarioError) as e:
        Scenario.from_dict([1, 2])
    assert str(e.value) == "(top level): expected a table of scenario keys"
    with pytest.raises(ScenarioError) as e:
        Scenario.from_dict([1, 2], source="plant.toml")
    assert str(e.value) == "plant.toml: (top level): expected a table of scenario keys"


@pytest.mark.parametrize(
    ("obstacle", "message"),
    [
        (5, "obstacles[0]: expected a table with a 'type', got 5"),
        (
            {"type": "mesh", "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "faces": [[0.5, 1, 2]]},
            "obstacles[0]: faces[0][0]: expected an integer, got 0.5",
        ),
        (
            {
                "type": "mesh",
                "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0]],
                "faces": [[0, 1, 2]],
                "solid": 1,
            },
            "obstacles[0]: solid: expected true or false, got 1",
        ),
        ({"type": "mesh", "file": 3}, "obstacles[0]: file: expected a file name, got 3"),
    ],
)
def test_obstacle_tables_are_checked_strictly(obstacle, message):
    d = opah.examples.paper(1).to_dict()
    d["obstacles"] = [obstacle]
    with pytest.raises(ScenarioError) as e:
        Scenario.from_dict(d, source="s.toml")
    assert str(e.value) == f"s.toml: {message}"


def test_to_dict_gives_plain_lists_and_the_hash_follows_the_content():
    s = opah.examples.paper(1, candidates=[[0, 1], [2, 3]])
    c = s.to_dict()["candidates"]
    assert c == [[0, 1], [2, 3]] and type(c) is list and all(type(r) is list for r in c)
    assert opah.examples.paper(1).to_dict()["candidates"] == "rows"
    assert hash(s) == hash(opah.examples.paper(1, candidates=[[0, 1], [2, 3]]))
    assert len({hash(opah.examples.paper(k)) for k in (1, 2, 3)} | {hash(s)}) == 4


def test_scenario_file_size_limit_and_read_errors(tmp_path, monkeypatch):
    from opah import _reader

    p = tmp_path / "s.json"
    opah.examples.paper(1).to_file(p)
    size = p.stat().st_size
    monkeypatch.setattr(_reader, "MAX_FILE_BYTES", size)
    assert Scenario.from_file(p) == opah.examples.paper(1)  # at the limit: read
    monkeypatch.setattr(_reader, "MAX_FILE_BYTES", size - 1)
    with pytest.raises(ScenarioError) as e:
        Scenario.from_file(p)
    assert str(e.value) == (
        f"{p}: {_reader.file_size(size)} is too large for a scenario file (at most "
        f"{_reader.file_size(size - 1)}; put meshes and clouds in their own files)"
    )
    monkeypatch.undo()

    def denied(self):
        raise PermissionError(13, "Permission denied", str(self))

    monkeypatch.setattr(type(p), "read_bytes", denied)
    with pytest.raises(ScenarioError) as e:
        Scenario.from_file(p)
    assert str(e.value) == f"{p}: cannot read the scenario file (Permission denied)"


def test_result_and_scenario_files_are_read_under_one_policy(tmp_path, monkeypatch, result):
    from opah import _reader

    good = tmp_path / "result.json"
    result.to_json(good)
    nul = tmp_path / "nul.json"
    nul.write_bytes(good.read_bytes()[:20] + b"\x00" + good.read_bytes()[20:])
    latin = tmp_path / "latin.json"
    latin.write_bytes(b'{"opah_result": 1, "name": "caf\xe9"}')
    for p, words in (
        (nul, "not a result file (not text: it holds NUL bytes)"),
        (latin, "not a result file (not UTF-8 text: byte 0xe9 at offset 31)"),
        (tmp_path, "cannot read the result file (a folder, not a file)"),
        (tmp_path / "missing.json", "cannot read the result file (no such file)"),
    ):
        with pytest.raises(OpahError) as e:
            PlanResult.from_json(p)
        assert str(e.value) == f"{p}: {words}"
    size = good.stat().st_size
    monkeypatch.setattr(_reader, "MAX_FILE_BYTES", size - 1)
    with pytest.raises(OpahError) as e:
        PlanResult.from_json(good)
    assert str(e.value) == (
        f"{good}: {_reader.file_size(size)} is too large for a result file (at most "
        f"{_reader.file_size(size - 1)})"
    )
    # the scenario's reader is the same function: the same words for the same fault
    sc = tmp_path / "s.json"
    sc.write_bytes(latin.read_bytes())
    with pytest.raises(ScenarioError, match=r"not a scenario file \(not UTF-8 text: byte 0xe9"):
        Scenario.from_file(sc)
