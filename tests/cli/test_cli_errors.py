"""Every CLI failure is one line naming the file and field, with a distinct exit code.

0 done, 1 bad input (usage errors included), 2 infeasible, 130 interrupted. Most cases run
``opah.cli.main`` in-process (fast); Ctrl-C and memory exhaustion need a real process.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

import opah
from child_signals import default_sigint
from opah.cli import main

SCENARIO = """
start = [0, 0, 0]
goal = [10, 0, 0]
samples = {samples}
[[obstacles]]
type = "point"
at = [3, 2, 0]
[[obstacles]]
type = "point"
at = [7, 2, 0]
"""


def cli(capsys, *argv):
    """(exit code, stdout, stderr lines) of ``opah *argv`` run in-process."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse's --help and usage errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err.strip().splitlines()


def one_line(err, *words):
    assert len(err) == 1, err
    assert re.match(r"opah( \w+)?: error: ", err[0]) and "Traceback" not in err[0], err
    assert "internal error" not in err[0], err
    for w in words:
        assert str(w) in err[0], (w, err)
    return err[0]


@pytest.mark.parametrize(
    ("content", "what"),
    [
        (b"\x00\x01\x02\xff binary", "UTF-8"),
        ("start = [0, 0, 0]  # \xe9".encode("cp1252"), "UTF-8"),
        (SCENARIO.format(samples="nan").encode(), "samples"),
        (SCENARIO.format(samples="inf").encode(), "samples"),
        (SCENARIO.format(samples="1e13").encode(), "samples"),
        (SCENARIO.format(samples="true").encode(), "samples"),
        (SCENARIO.format(samples=10).encode() + b"candidates = [[0.7, 1.9]]\n", "candidates"),
    ],
)
def test_bad_scenario_files(tmp_path, capsys, content, what):
    p = tmp_path / "s.toml"
    p.write_bytes(content)
    for cmd in ("plan", "check"):
        code, _, err = cli(capsys, cmd, p)
        assert code == 1
        one_line(err, p, what)


@pytest.fixture(scope="module")
def result_dict():
    return opah.plan(opah.examples.paper(1), samples=300, seed=0, keep=100).to_dict()


@pytest.mark.parametrize("command", ["surface", "motion", "report"])
@pytest.mark.parametrize(
    ("damage", "field"),
    [
        (lambda d: d.pop("pair"), "pair"),
        (lambda d: d["pair"].update(op=None), "pair.op"),
        (lambda d: d["pair"]["curve"].update(shape="abc"), "pair.curve.shape"),
        (lambda d: d.update(scenario=[]), "scenario"),
        (lambda d: d["candidates"].update(op=[1, 2]), "candidates.op"),
        (lambda d: d["cbc"].pop("length") and d["cbc"].update(length=[0.0]), "cbc.length"),
    ],
)
def test_damaged_result_files(tmp_path, capsys, result_dict, command, damage, field):
    d = json.loads(json.dumps(result_dict))
    damage(d)
    p = tmp_path / "result.json"
    p.write_text(json.dumps(d))
    args = [command, p] + (["--out", tmp_path / "r.html"] if command == "report" else [])
    code, _, err = cli(capsys, *args)
    assert code == 1
    one_line(err, p, field)


def test_truncated_and_binary_result_files(tmp_path, capsys, result_dict):
    p = tmp_path / "result.json"
    p.write_text(json.dumps(result_dict)[:500])
    code, _, err = cli(capsys, "surface", p)
    assert code == 1 and "not valid JSON" in one_line(err, p)
    p.write_bytes(b"\x89PNG\r\n\x1a\n")
    code, _, err = cli(capsys, "motion", p)
    assert code == 1 and "not a result file" in one_line(err, p)


@pytest.mark.parametrize(
    ("argv", "option"),
    [
        (["plan", "--samples", "abc"], "--samples"),
        (["plan", "--samples", "0"], "--samples"),
        (["plan", "--samples", "1.5"], "--samples"),
        (["plan", "--keep", "-3"], "--keep"),
        (["plan", "--bogus"], "--bogus"),
        (["plan", "--clusters", "5000"], "--clusters"),
        (["figures", "--format", "gif"], "--format"),
        (["motion", "r.json", "--points", "1"], "--points"),
        (["surface"], "result"),
        ([], "command"),
    ],
)
def test_usage_errors_exit_1_naming_the_option(capsys, argv, option):
    code, out, err = cli(capsys, *argv)
    assert code == 1  # 2 is "infeasible"
    line = one_line(err, option)
    assert out == ""
    if option != "--clusters":  # argparse's own errors point to --help
        assert "--help" in line


def test_help_lists_the_exit_codes(capsys):
    code, out, _ = cli(capsys, "--help")
    text = " ".join(out.split())
    assert code == 0 and "2 infeasible" in text and "130 interrupted" in text
    code, out, _ = cli(capsys, "plan", "--help")
    assert code == 0 and "1 bad input" in " ".join(out.split())


def test_samples_written_as_1e6_are_accepted(capsys):
    from opah.cli.common import count

    assert count(1)("1e6") == 10**6 and count(1)("100_000") == 100_000


def test_out_is_checked_before_the_work(tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("x")
    t0 = time.perf_counter()
    code, out, err = cli(capsys, "plan", "--samples", "100000", "--out", f)
    assert code == 1 and time.perf_counter() - t0 < 5 and out == ""
    one_line(err, "--out", f, "not a folder")
    (tmp_path / "o" / "result.json").mkdir(parents=True)
    code, _, err = cli(capsys, "plan", "--out", tmp_path / "o")
    assert code == 1
    one_line(err, "result.json", "is a folder")
    code, _, err = cli(capsys, "plan", "--out", f / "sub")
    assert code == 1
    one_line(err, "not a folder")
    code, _, err = cli(capsys, "surface", tmp_path / "missing.json", "--out", tmp_path / "s.gif")
    assert code == 1
    one_line(err, "--out", ".gif")


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write anywhere")
def test_out_without_permission(tmp_path, capsys):  # pragma: no cover - CI runs as root
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    code, _, err = cli(capsys, "plan", "--out", ro / "x")
    assert code == 1
    one_line(err, "permission denied")


def test_plan_writes_then_keeps_good_files_on_failure(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(SCENARIO.format(samples=200))
    out = tmp_path / "out"
    code, _, _ = cli(capsys, "plan", p, "--out", out, "--quiet")
    assert code == 0
    good = (out / "result.json").read_bytes(), (out / "candidates.csv").read_bytes()
    # The same plan with a cut that cannot work: exit 1 naming the option, files untouched.
    code, _, err = cli(capsys, "plan", p, "--out", out, "--keep", "3", "--clusters", "6")
    assert code == 1
    one_line(err, "clusters")
    assert ((out / "result.json").read_bytes(), (out / "candidates.csv").read_bytes()) == good


def test_clusters_larger_than_the_kept_set_is_a_clear_error():
    # At run time too: at most 4 valid pairs (8 curves) are clustered here.
    sc = opah.Scenario.from_dict(
        {
            "start": [0, 0, 0],
            "goal": [10, 0, 0],
            "obstacles": [{"type": "point", "at": [3, 2, 0]}, {"type": "point", "at": [7, 2, 0]}],
            "candidates": "rows",  # "auto" would return the chord, which clusters nothing
        }
    )
    with pytest.raises(opah.OpahError, match=r"clusters: 50 clusters of \d+ .* at most") as exc:
        opah.plan(sc, samples=4, clusters=50)
    n = int(re.search(r"of (\d+) clustered", str(exc.value)).group(1))
    assert n <= 8 and f"at most {n - 1}" in str(exc.value)
    assert opah.plan(sc, samples=4, clusters=n - 1).status in ("ok", "infeasible")


def _spawn(*args, preexec=default_sigint):
    return subprocess.Popen(
        [sys.executable, "-m", "opah.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=preexec,
    )


def test_ctrl_c_is_one_line_and_exit_130(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(SCENARIO.format(samples=10))
    # Enough work to be interrupted mid-plan: many polygons of many samples.
    proc = _spawn("plan", "--samples", "1000000", "--quiet", "--out", tmp_path / "out")
    # Interrupt once it is planning (past its imports): after 3 s of CPU time.
    tick = os.sysconf("SC_CLK_TCK")
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and proc.poll() is None:
        with open(f"/proc/{proc.pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        if (int(fields[11]) + int(fields[12])) / tick >= 3.0:
            break
        time.sleep(0.1)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (out, err)
    assert err.strip().splitlines() == ["opah: interrupted"]
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())


def test_out_of_memory_is_one_line(capsys, monkeypatch):
    # The planner streams its draws in blocks, so no --samples value exhausts memory any more
    # (10^8 per polygon runs, slowly, in bounded memory); the mapping of a MemoryError raised
    # anywhere in a command (numpy's own message included) is checked here.
    import opah.cli.plan as plan_cmd

    def exhausted(*a, **k):
        raise MemoryError("Unable to allocate 43.7 TiB for an array with shape (10000000000000, 3)")

    monkeypatch.setattr(plan_cmd, "plan", exhausted)
    code, _, err = cli(capsys, "plan", "--samples", "10")
    assert code == 1
    assert "not enough memory" in one_line(err, "43.7 TiB", "--samples")
