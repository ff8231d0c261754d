"""``opah sweep`` (summary, Parquet rows read back with pyarrow) and ``opah plan --workers``."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import opah
from opah.engine.local import NO_DASHBOARD
from opah.paper.examples import paper


def _opah(*args, cwd):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    return subprocess.run(
        [sys.executable, "-m", "opah.cli", *args], capture_output=True, text=True, cwd=cwd, env=env
    )


def test_sweep_command_writes_one_row_per_curve(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    sc = paper(1, candidates=[[0, 1], [16, 17]], samples=9000, seed=4)
    sc.to_file(tmp_path / "s.json")
    r = _opah("sweep", "s.json", "--out", "rows.parquet", "--quiet", "--pareto", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "Pareto front" in r.stdout and "valid curves" in r.stdout
    f = pq.ParquetFile(tmp_path / "rows.parquet")
    assert f.metadata.num_rows == 2 * 9000 * 2
    assert f.metadata.num_row_groups == 4  # 2 polygons × 2 blocks of ≤ 8192 pairs
    assert json.loads(f.schema_arrow.metadata[b"opah.block_size"]) == opah.engine.BLOCK_SIZE
    t = f.read().to_pandas()
    assert not list(tmp_path.glob(".rows.parquet*"))  # no temporary file left
    # Rows in canonical order: polygon, block, side, sample.
    assert (t["polygon"].diff().fillna(0) >= 0).all()
    # A few rows recomputed independently: the documented stream, then opah's single-curve calls.
    for i in (0, 8191 + 8192 + 5, len(t) - 1):
        row = t.iloc[i]
        k, s, side = int(row.polygon), int(row["sample"]), int(row.side)
        b, j = divmod(s, opah.engine.BLOCK_SIZE)
        n = min(opah.engine.BLOCK_SIZE, 9000 - b * opah.engine.BLOCK_SIZE)
        ss = np.random.SeedSequence(4, spawn_key=(k, b))
        u = np.random.Generator(np.random.PCG64(ss)).random((n, 6))[j, 3 * side : 3 * side + 3]
        lo, hi = np.array(sc.shape_box.low), np.array(sc.shape_box.high)
        lam = lo + u * (hi - lo)
        np.testing.assert_allclose([row.lambda1, row.lambda2, row.lambda3], lam, rtol=0, atol=0)
        curve = opah.Curve(sc.polygons()[k], lam, domain="any")
        c = opah.clearance(curve, sc.obstacles)
        assert row.clearance == pytest.approx(c.distance, abs=c.tolerance)
        if abs(c.distance - sc.margin) > c.tolerance:  # decided: not within the tolerance
            assert bool(row.valid) == (c.distance >= sc.margin)
        assert row.length == pytest.approx(curve.length(), rel=1e-9)


def test_plan_on_a_local_cluster_matches_in_process(tmp_path):
    pytest.importorskip("distributed")
    a = _opah("plan", "--samples", "1500", "--out", "a", "--quiet", "--workers", "2", cwd=tmp_path)
    assert a.returncode == 0, a.stderr
    b = _opah("plan", "--samples", "1500", "--out", "b", "--quiet", cwd=tmp_path)
    assert b.returncode == 0, b.stderr
    da, db = (json.loads((tmp_path / d / "result.json").read_text()) for d in "ab")
    for d in (da, db):
        d.pop("timings")
        d["settings"].pop("evaluated_pairs")
    assert da == db
    bad = _opah("plan", "--workers", "2", "--scheduler", "tcp://x:1", cwd=tmp_path)
    assert bad.returncode == 1 and bad.stderr.count("\n") == 1 and "give one" in bad.stderr


def test_sweep_command_on_a_running_scheduler(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=True,
        dashboard_address=None,
        scheduler_kwargs=NO_DASHBOARD,  # its HTTP routes off the default port 8787
    ) as cluster:
        args = ("sweep", "--samples", "700", "--quiet", "--keep", "5")
        remote = _opah(*args, "--scheduler", cluster.scheduler_address, cwd=tmp_path)
    local = _opah(*args, cwd=tmp_path)
    assert remote.returncode == 0 and local.returncode == 0, remote.stderr + local.stderr
    # Everything but the last line (seconds and executor) is the same.
    assert remote.stdout.splitlines()[:-1] == local.stdout.splitlines()[:-1]
    assert "(dask," in remote.stdout.splitlines()[-1]
