"""``opah motion --format csv|ros2|kortex``: files a ROS 2 node or a Gen3 takes, read back."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

yaml = pytest.importorskip("yaml")


def run(*args):
    return subprocess.run([sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    out = tmp_path_factory.mktemp("plan")
    assert run("plan", "--samples", "200", "--out", str(out), "--quiet").returncode == 0
    return out / "result.json"


# The paper's Example 1 arm enters point obstacle 4 (by micrometres): the export check refuses
# it (tests/cli/test_motion_check_cli.py). These tests are of the formats: --unchecked.


def test_ros2_yaml(result, tmp_path):
    path = tmp_path / "traj.yaml"
    r = run(
        "motion", str(result), "--format", "ros2", "--points", "40", "--out", str(path),
        "--unchecked",
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    for p in (path, tmp_path / "traj_partner.yaml"):
        msg = yaml.load(p.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
        assert msg["joint_names"] == [f"joint_{i}" for i in range(1, 8)]
        pts = msg["points"]
        t = np.array(
            [x["time_from_start"]["sec"] + 1e-9 * x["time_from_start"]["nanosec"] for x in pts]
        )
        assert len(pts) == 1000 and t[0] == 0 and (np.diff(t) > 0).all()
        q = np.array([x["positions"] for x in pts])
        qd = np.array([x["velocities"] for x in pts])
        # Velocities are the derivative of the positions (central differences, 1.6 ms steps).
        fd = np.gradient(q, t, axis=0)
        assert np.abs(fd[1:-1] - qd[1:-1]).max() < 0.05
        assert np.abs(qd).max() <= 1.3963 + 1e-9


def test_kortex_json_and_its_limits(result, tmp_path):
    path = tmp_path / "traj.json"
    r = run(
        "motion",
        str(result),
        "--format",
        "kortex",
        "--law",
        "time-optimal",
        "--points",
        "40",
        "--out",
        str(path),
        "--unchecked",
    )
    assert r.returncode == 0, r.stderr
    msg = json.loads(path.read_text())
    el = msg["trajectory_elements"]
    t = np.array([e["time_from_start"] for e in el])
    assert t[0] == 0 and np.allclose(np.diff(t), 1e-3, rtol=1e-9) and len(el) <= 30000
    assert np.abs([e["joint_speeds"] for e in el]).max() <= 50 * (1 + 1e-9)
    assert np.abs([e["joint_accelerations"] for e in el]).max() <= 1 * (1 + 1e-9)
    # Ten stops at 1 °/s² last longer than Kortex's 30 s: refused in one line, nothing written.
    bad = tmp_path / "stops.json"
    r = run(
        "motion",
        str(result),
        "--format",
        "kortex",
        "--law",
        "trapezoidal",
        "--points",
        "40",
        "--out",
        str(bad),
    )
    assert r.returncode == 1 and "at most 30000" in r.stderr and len(r.stderr.splitlines()) == 1
    # The refusal names the way out: the time-optimal law (the default) or a higher limit.
    assert "without --law" in r.stderr and "--max-accel" in r.stderr
    assert not bad.exists()


def test_a_failing_write_keeps_the_previous_pair(result, tmp_path, monkeypatch, capsys):
    """A full disk while the partner's file is written: neither file is replaced."""
    import errno
    import pathlib

    from opah.cli import main

    out, partner = tmp_path / "t.csv", tmp_path / "t_partner.csv"
    out.write_text("old\n")
    partner.write_text("old partner\n")
    real = pathlib.Path.write_text

    def full_disk(self, *a, **k):
        if "partner" in self.name:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, *a, **k)

    monkeypatch.setattr(pathlib.Path, "write_text", full_disk)
    rc = main(["motion", str(result), "--points", "40", "--out", str(out), "--unchecked"])
    monkeypatch.undo()
    err = capsys.readouterr().err
    assert rc == 1 and "No space left" in err and err.count("opah: error:") == 1
    assert out.read_text() == "old\n" and partner.read_text() == "old partner\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t_partner.csv"]
