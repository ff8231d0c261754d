"""Edited result files, bad options and hostile output paths: exit 1 with one line naming the
file and the field, never exit 3 ("a bug"); the library raises OpahError for the same."""

from __future__ import annotations

import errno
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import opah
from opah.cli import main
from opah.paper.examples import paper

EXIT_INTERNAL = 3


@pytest.fixture(scope="module")
def result_dict():
    return opah.plan(paper(1), samples=300, seed=0, keep=20).to_dict()


def cli(capsys, *argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err.strip().splitlines()


def _edit(d, path, value):
    node = d
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _leaves(d, path=(), depth=0):
    """Paths of the result's fields: every key, the first entry of every list."""
    if isinstance(d, dict):
        for k, v in d.items():
            yield (*path, k)
            yield from _leaves(v, (*path, k), depth + 1)
    elif isinstance(d, list) and d and depth < 6:
        yield (*path, 0)
        yield from _leaves(d[0], (*path, 0), depth + 1)


HOSTILE = [None, "x", True, -1, 10**400, 1e308, -5.0, float("nan"), [], {}]


def test_every_edited_field_is_exit_0_1_or_2_never_3(tmp_path, capsys, result_dict):
    paths = [p for p in _leaves(result_dict) if p[0] not in ("timings", "settings")]
    assert len(paths) > 80  # the walk reaches the pair, the scenario and every table
    bad_codes = []
    for i, path in enumerate(paths):
        for value in HOSTILE[i % 3 :: 3]:  # a third of the values per field, all over the set
            d = json.loads(json.dumps(result_dict))
            _edit(d, path, value)
            p = tmp_path / "result.json"
            p.write_text(json.dumps(d))  # NaN written as JSON's NaN literal (Python reads it)
            code, _, err = cli(capsys, "surface", p)
            if code not in (0, 1, 2) or (code == 1 and (len(err) != 1 or str(p) not in err[0])):
                bad_codes.append((path, value, code, err))
    assert not bad_codes, "\n".join(map(str, bad_codes))


@pytest.mark.parametrize("command", ["surface", "motion", "report"])
@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda d: d["pair"].update(polygon=10**400), "pair.polygon"),
        (lambda d: d["pair"]["curve"].update(shape=[-5, 0, 0]), "pair.curve.shape[0]"),
        (lambda d: d["pair"].update(clearance=d["pair"]["clearance"] + 1.0), "pair.clearance"),
        (lambda d: d["pair"].update(partner_op=d["pair"]["partner_op"] * 1.01), "pair.partner_op"),
        (lambda d: d["best"].update(shape=[float("nan"), 0, 0]), "best.shape"),
        (lambda d: d["scenario"].update(units="furlong"), "units"),
        (lambda d: d["settings"].update(arm_clearance="x"), "settings.arm_clearance"),
        (lambda d: d["settings"].update(arm_clearance=[1]), "settings.arm_clearance"),
    ],
)
def test_an_edited_result_is_refused_by_every_reader(
    tmp_path, capsys, result_dict, command, edit, field
):
    d = json.loads(json.dumps(result_dict))
    edit(d)
    p = tmp_path / "result.json"
    p.write_text(json.dumps(d))
    args = [command, p] + (["--out", tmp_path / "r.html"] if command == "report" else [])
    code, _, err = cli(capsys, *args)
    assert code == 1, err
    assert len(err) == 1 and str(p) in err[0] and field in err[0], err
    with pytest.raises(opah.OpahError, match=field.replace("[", r"\[").replace("]", r"\]")):
        opah.PlanResult.from_json(p)


def test_the_stored_curve_must_be_its_polygons(result_dict):
    d = json.loads(json.dumps(result_dict))
    d["pair"]["curve"]["control_points"][1][0] += 1.0
    with pytest.raises(opah.OpahError, match=r"pair\.curve\.control_points: not the control"):
        opah.PlanResult.from_json(json.dumps(d))
    # Untouched, the file reads back to the same result.
    r = opah.PlanResult.from_json(json.dumps(result_dict))
    assert r.to_dict() == result_dict


def test_json_text_that_is_not_an_object_is_read_as_json():
    for text in ("[]", " [1, 2]"):
        with pytest.raises(opah.OpahError, match="not an opah plan result"):
            opah.PlanResult.from_json(text)


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        (["sweep", "--samples", "10", "--out", "{tmp}/s.csv"], ["--out", ".parquet"]),
        (["sweep", "--samples", "10", "--out", "/proc/s.parquet"], ["--out", "/proc"]),
        (["report", "{result}", "--out", "/proc/r.html"], ["--out", "/proc"]),
        (["report", "{result}", "--out", "{tmp}/r.txt"], ["--out", ".html"]),
        (["surface", "{result}", "--out", "/proc/s.obj"], ["--out", "/proc"]),
        (["motion", "{result}", "--out", "/proc/m.csv"], ["--out", "/proc"]),
        (["plan", "--samples", "10", "--out", "/proc/plan"], ["--out", "/proc"]),
        (["plan", "--samples", "10", "--threads", "1000000"], ["threads", "1024"]),
        (["figures", "--out", "/proc/figs"], ["--out", "/proc"]),
        (["motion", "{result}", "--points", "1000000000000"], ["--points", "100_000"]),
        (["plan", "{tmp}"], ["a folder, not a file"]),
    ],
)
def test_bad_options_and_outputs_fail_before_the_work(tmp_path, capsys, result_dict, argv, words):
    rp = tmp_path / "result.json"
    rp.write_text(json.dumps(result_dict))
    args = [a.format(tmp=tmp_path, result=rp) for a in argv]
    code, _, err = cli(capsys, *args)
    assert code == 1 and len(err) == 1, err
    assert "internal error" not in err[0] and ".tmp" not in err[0], err
    for w in words:
        assert w in err[0], (w, err)


def test_the_api_checks_out_before_the_work(tmp_path):
    sc = paper(1, samples=10)
    for out, words in (
        (tmp_path / "x.csv", r"name it \*\.parquet"),
        (tmp_path, r"name it \*\.parquet"),
        ("/proc/x.parquet", "cannot write in /proc"),
        (tmp_path / "nowhere" / "x.parquet", "does not exist"),
    ):
        with pytest.raises(opah.OpahError, match=words):
            opah.sweep(sc, out=out)
    assert not list(tmp_path.iterdir())
    folder = tmp_path / "a.parquet"
    folder.mkdir()
    with pytest.raises(opah.OpahError, match="is a folder"):
        opah.sweep(sc, out=folder)


def test_threads_are_bounded_before_any_work():
    with pytest.raises(opah.OpahError, match="threads: at most 1024"):
        opah.plan(paper(1, samples=10), threads=10**6)
    with pytest.raises(opah.OpahError, match="threads: at most 1024"):
        opah.sweep(paper(1, samples=10), threads=10**6)


def test_a_full_disk_names_the_file_not_its_temporary_name(tmp_path, monkeypatch):
    from opah import _atomic

    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    target = tmp_path / "result.json"
    with pytest.raises(OSError) as err:
        _atomic.write_text(target, "{}")
    assert err.value.filename == str(target) and err.value.errno == errno.ENOSPC
    assert not list(tmp_path.iterdir())  # the temporary file is gone too


def test_a_full_disk_in_the_cli_is_one_line_naming_the_file(tmp_path, capsys, monkeypatch):
    def full(self, *a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", full)
    code, _, err = cli(capsys, "plan", "--samples", "50", "--out", tmp_path / "o")
    assert code == 1 and len(err) == 1, err
    assert str(tmp_path / "o") in err[0] and "No space left" in err[0] and ".tmp" not in err[0]


def test_a_closed_stdout_is_quiet(tmp_path, result_dict):
    rp = tmp_path / "result.json"
    rp.write_text(json.dumps(result_dict))
    proc = subprocess.Popen(
        [sys.executable, "-m", "opah", "surface", str(rp)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # the reader is gone before the first line (`| head -0`)
    err = proc.stderr.read()
    proc.wait(timeout=120)
    assert proc.returncode in (0, 141) and err == b"", (proc.returncode, err)


def test_scenario_units_come_from_a_closed_list():
    for units in ("m", "dm", "cm", "mm"):
        assert paper(1, units=units).units == units
    for bad in ("furlong", "", 3, ["cm"]):
        with pytest.raises(opah.errors.ScenarioError, match="units: expected one of m, dm"):
            paper(1, units=bad)
    # The robot placement maps exactly these.
    from opah.robot.placement import UNITS

    assert set(UNITS) == set(opah.scenario.UNITS)


def test_nan_in_a_result_file_is_refused_wherever_it_is(result_dict):
    for path in (("pair", "op"), ("best", "shape", 1), ("scenario", "margin")):
        d = json.loads(json.dumps(result_dict))
        _edit(d, path, float("nan"))
        text = json.dumps(d)
        assert "NaN" in text
        with pytest.raises(opah.OpahError, match=r"finite|nan"):
            opah.PlanResult.from_json(text)
    assert (
        math.isfinite(result_dict["pair"]["op"]) and np.isfinite(result_dict["best"]["shape"]).all()
    )
