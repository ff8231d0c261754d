"""Every writer replaces its file only when the new one is complete.

A full disk is simulated by a write that puts part of the data down and then fails with
ENOSPC, as a real full disk does; the previous file must survive unchanged and no temporary
file may be left behind.
"""

from __future__ import annotations

import dataclasses
import errno
import os
import stat
from pathlib import Path

import numpy as np
import pytest

import opah
from opah import _atomic
from opah.mesh_io import write_mesh


def _disk_full_after(monkeypatch, nbytes: int):
    """Path.write_text / write_bytes write ``nbytes`` then fail with ENOSPC."""
    real_text, real_bytes = Path.write_text, Path.write_bytes

    def text(self, data, *a, **k):
        real_text(self, data[:nbytes], *a, **k)
        raise OSError(errno.ENOSPC, "No space left on device")

    def bytes_(self, data):
        real_bytes(self, data[:nbytes])
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_text", text)
    monkeypatch.setattr(Path, "write_bytes", bytes_)


def _only(folder: Path, *names):
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)


def test_write_text_replaces_only_when_complete(tmp_path, monkeypatch):
    p = tmp_path / "a.txt"
    _atomic.write_text(p, "good\n")
    mode = stat.S_IMODE(p.stat().st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert mode == 0o666 & ~umask  # as an ordinary open() would create it
    _disk_full_after(monkeypatch, 3)
    with pytest.raises(OSError, match="No space"):
        _atomic.write_text(p, "better but longer\n")
    assert p.read_text() == "good\n"
    _only(tmp_path, "a.txt")


def test_interrupt_leaves_previous_file(tmp_path):
    p = tmp_path / "a.txt"
    p.write_text("good\n")
    with pytest.raises(KeyboardInterrupt), _atomic.atomic_path(p) as tmp:
        tmp.write_text("half")
        raise KeyboardInterrupt
    assert p.read_text() == "good\n"
    _only(tmp_path, "a.txt")


@pytest.fixture(scope="module")
def result():
    return opah.plan(opah.examples.paper(1), samples=300, seed=0, keep=100)


def test_result_and_candidates_fail_together(tmp_path, result, monkeypatch):
    res, cand = result.write(tmp_path)
    before = (res.read_bytes(), cand.read_bytes())
    assert opah.planning.PlanResult.from_json(res).pair.op_sum == result.pair.op_sum
    other = opah.plan(opah.examples.paper(1), samples=300, seed=1, keep=100)

    # candidates.csv fails (disk full while writing it): result.json must not change either.
    real = Path.write_text

    def fail_csv(self, data, *a, **k):
        if ".candidates.csv." in self.name:
            real(self, data[:10], *a, **k)
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, data, *a, **k)

    monkeypatch.setattr(Path, "write_text", fail_csv)
    with pytest.raises(OSError):
        other.write(tmp_path)
    assert (res.read_bytes(), cand.read_bytes()) == before
    _only(tmp_path, "result.json", "candidates.csv")
    monkeypatch.undo()

    # A NaN in the result: refused before either file is touched.
    nan = np.full(other.candidates.rows, np.nan)
    other = dataclasses.replace(other, candidates=other.candidates.replace(op=nan))
    with pytest.raises(opah.NonFiniteError):
        other.write(tmp_path)
    assert (res.read_bytes(), cand.read_bytes()) == before


def test_a_result_folder_made_for_files_that_fail_is_removed(tmp_path, result, monkeypatch):
    # On a full disk `opah plan --out new/folder` leaves no empty folder behind; one that
    # existed stays (with its files unchanged, as above).
    _disk_full_after(monkeypatch, 10)
    with pytest.raises(OSError, match="No space"):
        result.write(tmp_path / "new")
    assert not (tmp_path / "new").exists()
    (tmp_path / "old").mkdir()
    with pytest.raises(OSError, match="No space"):
        result.write(tmp_path / "old")
    assert (tmp_path / "old").is_dir() and list((tmp_path / "old").iterdir()) == []


def test_result_json_survives_full_disk(tmp_path, result, monkeypatch):
    p = tmp_path / "result.json"
    result.to_json(p)
    good = p.read_bytes()
    _disk_full_after(monkeypatch, 100)
    with pytest.raises(OSError):
        result.to_json(p)
    with pytest.raises(OSError):
        result.candidates.write_csv(tmp_path / "candidates.csv")
    assert p.read_bytes() == good
    _only(tmp_path, "result.json")


@pytest.mark.parametrize("ext", [".obj", ".ply", ".stl"])
def test_mesh_writers_are_atomic(tmp_path, ext, monkeypatch):
    pytest.importorskip("trimesh")
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1.0]])
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    p = write_mesh(tmp_path / f"m{ext}", v, f)
    good = p.read_bytes()
    if ext == ".stl":
        import trimesh

        def boom(self, file_obj=None, **k):
            Path(file_obj).write_bytes(b"solid half")
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(trimesh.Trimesh, "export", boom)
    else:
        _disk_full_after(monkeypatch, 20)
    with pytest.raises(OSError):
        write_mesh(p, v * 2, f)
    assert p.read_bytes() == good
    _only(tmp_path, p.name)


def test_trajectory_csv_is_atomic(tmp_path, monkeypatch):
    from opah.robot.timing import JointTrajectory

    t = np.linspace(0, 1, 5)
    q = np.zeros((5, 7))
    traj = JointTrajectory(t, q, q, q, [f"j{i}" for i in range(7)], "trapezoidal")
    p = tmp_path / "traj.csv"
    traj.to_csv(p)
    good = p.read_text()
    _disk_full_after(monkeypatch, 10)
    with pytest.raises(OSError):
        traj.to_csv(p)
    assert p.read_text() == good
    _only(tmp_path, "traj.csv")


def test_scenario_file_is_atomic(tmp_path, monkeypatch):
    sc = opah.examples.paper(1)
    p = sc.to_file(tmp_path / "s.json")
    good = p.read_text()
    _disk_full_after(monkeypatch, 10)
    with pytest.raises(OSError):
        sc.replace(seed=4).to_file(p)
    assert p.read_text() == good
    _only(tmp_path, "s.json")
