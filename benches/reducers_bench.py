"""The reducers' bench: the sweep's rate against batch_metrics, the ε-front on and off, many polygons.

(This is the sweep bench as the reducers were measured with, ``--no-dask``; ``sweep_bench.py``
is the cluster comparison.)

For each size S (pairs per polygon; the paper's Example 1 has 10 polygons, so 20·S curves)
and each job — ``plan`` (counts and the best K, pruned by the certified OP bound), ``sweep``
(the default reducers: counts, summaries, best K, ε-Pareto archive) and ``sweep-nopareto``
(the same without the front) — one fresh subprocess runs the job in-process on 2 threads,
then on a ``LocalCluster`` of 2 worker processes × 1 thread started in the same subprocess
(its start-up is reported apart, not in the wall). Each reports wall time, curves/s, the
CPU seconds of the client and of the workers, and the peak RSS (``ru_maxrss``) of the client
and of each worker, measured in those processes. The results are checked equal.

``--rate`` times ``opah.batch_metrics`` over the same polygons and the same number of λ as a
sweep (both curves of every pair, the stream's own draws) right after that sweep in the same
process, alternating three times: the sweep's valid curves/s against the metrics' curves/s.

``--polygons N`` runs the many-polygons case: ``candidates="permutations"`` over N random
points (N·(N−1) polygons × 10 pairs), against the same number of curves over 10 polygons
(both ``plan``, in-process on 2 threads).

Every timing is given as wall seconds and CPU seconds (user + sys of the process, all its
threads): on a shared machine the CPU ratio is the steadier one. The 1-minute load average is
printed with each row. ``--no-dask`` skips the LocalCluster half.

Targets are reported, not asserted: Dask/in-process ≤ 1.10 for ``plan`` at S = 10^6 and
``sweep`` at 2×10^5 (4×10^6 curves); the front ≤ 10 % of a sweep's time; the sweep ≥ 0.9 × the
metrics' rate; per-polygon overhead ≤ 2×. Run under ``flock /tmp/opah-bench.lock``.

    python benches/reducers_bench.py                          # S = 1e5, 1e6, 1e7; every job
    python benches/reducers_bench.py --sizes 1e5 1e6 --jobs plan
    python benches/reducers_bench.py --sizes 2e5 --jobs sweep sweep-nopareto --rate
    python benches/reducers_bench.py --sizes --polygons 400
    python benches/reducers_bench.py --sizes 1e5 --jobs sweep sweep-nopareto --rate --no-dask
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

JOBS = ("plan", "sweep", "sweep-nopareto")


def _cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _rss_mib() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _load() -> float:
    import os

    return os.getloadavg()[0]


def _worker_ready() -> None:
    import opah  # noqa: F401 - imported on the workers outside the timing


def _run(job: str, sc, samples: int, client):
    import opah

    threads = None if client else 2
    if job == "plan":
        r = opah.plan(sc, samples=samples, seed=1, executor=client, threads=threads)
        return r, {"op_sum": float(r.pair.op_sum), "curves": r.settings["curves"]}
    reducers = ("counts", "summary", "best") + (("pareto",) if job == "sweep" else ())
    r = opah.sweep(sc, samples, seed=1, executor=client, threads=threads, reducers=reducers)
    valid = int(r.counts.valid_curves.sum())
    extra = {"curves": r.curves, "valid_curves": valid, "tasks": r.stats["tasks"]}
    if r.pareto is not None:
        extra["front"] = len(r.pareto)
    return r, extra


def _metrics_seconds(sc, samples: int) -> float:
    """batch_metrics over the sweep's own λ (both curves of every pair), block by block."""
    import numpy as np

    import opah
    from opah.engine.spec import SweepSpec
    from opah.engine.stream import Stream, root_seed

    spec = SweepSpec(sc, Stream(root_seed(1), samples, sc.shape_box))
    t, c = time.perf_counter(), _cpu()
    for k, b in spec.blocks():
        both = spec.stream.pair_shapes(k, b).reshape(-1, 3)
        opah.batch_metrics(spec.polygons[k], np.ascontiguousarray(both), domain="any")
    return time.perf_counter() - t, _cpu() - c


def child(job: str, samples: int, rate: bool, dask: bool = True) -> None:
    import importlib
    import logging

    from opah.paper.examples import paper

    sc = paper(1)
    out: dict = {"job": job, "samples": samples}
    c0, t0 = _cpu(), time.perf_counter()
    ref, extra = _run(job, sc, samples, None)
    out["inproc"] = {"wall": time.perf_counter() - t0, "cpu": _cpu() - c0, **extra}
    out["inproc"]["rss_client_mib"] = _rss_mib()
    if rate and job != "plan":
        walls, cpus, metrics, mcpus = [], [], [], []
        for _ in range(3):
            t, c = time.perf_counter(), _cpu()
            _run(job, sc, samples, None)
            walls.append(time.perf_counter() - t)
            cpus.append(_cpu() - c)
            w, mc = _metrics_seconds(sc, samples)
            metrics.append(w)
            mcpus.append(mc)
        med = sorted(walls)[1], sorted(cpus)[1], sorted(metrics)[1], sorted(mcpus)[1]
        out["rate"] = {
            "sweep_valid_per_s": extra["valid_curves"] / med[0],
            "metrics_per_s": 2 * samples * 10 / med[2],
            "sweep_valid_per_cpu_s": extra["valid_curves"] / med[1],
            "metrics_per_cpu_s": 2 * samples * 10 / med[3],
            "sweep_s": walls,
            "sweep_cpu_s": cpus,
            "metrics_s": metrics,
            "metrics_cpu_s": mcpus,
            "load": _load(),
        }
    if not dask:
        out["dask"] = None
        out["same"] = None
        print(json.dumps(out))
        return
    from distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.ERROR)
    t = time.perf_counter()
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        client.run(importlib.import_module, "opah.engine")
        out["startup"] = time.perf_counter() - t
        w0 = sum(client.run(_cpu).values())
        c0, t0 = _cpu(), time.perf_counter()
        res, extra = _run(job, sc, samples, client)
        wall = time.perf_counter() - t0
        out["dask"] = {
            "wall": wall,
            "cpu_client": _cpu() - c0,
            "cpu_workers": sum(client.run(_cpu).values()) - w0,
            "rss_client_mib": _rss_mib(),
            "rss_workers_mib": sorted(client.run(_rss_mib).values()),
            **extra,
        }
    out["same"] = (
        extra.get("op_sum") == out["inproc"].get("op_sum") if job == "plan" else res == ref
    )
    print(json.dumps(out))


def polygons_child(points: int) -> None:
    import numpy as np

    import opah
    from opah.scenario import Scenario

    rng = np.random.default_rng(0)
    pts = rng.uniform([25, 5, 10], [40, 30, 30], (points, 3))
    many = Scenario(
        start=[27.25, 9, 14],
        goal=[37.25, 29, 29],
        obstacles=pts,
        candidates="permutations",
        samples=10,
        seed=1,
    )
    m = len(many.index_pairs())
    few = many.replace(candidates=[[i, i + 1] for i in range(10)], samples=m)
    out = {"points": points, "polygons": m}
    for name, sc in (("few", few), ("many", many)):
        t, c = time.perf_counter(), _cpu()
        opah.plan(sc, threads=2)
        out[name] = time.perf_counter() - t
        out[name + "_cpu"] = _cpu() - c
    out["load"] = _load()
    print(json.dumps(out))


def _measure(args: list[str]) -> dict:
    p = subprocess.run(
        [sys.executable, __file__, *args], capture_output=True, text=True, check=True
    )
    return json.loads(p.stdout.strip().splitlines()[-1])


def _print(r: dict) -> None:
    s, a, d = r["samples"], r["inproc"], r["dask"]
    if d is None:
        print(
            f"{r['job']:15s} S={s:<9.0e} {a['curves']:>12,d} curves  in-process {a['wall']:7.2f} s "
            f"(cpu {a['cpu']:6.2f} s)" + (f"  front {a['front']}" if "front" in a else ""),
            flush=True,
        )
    else:
        _print_dask(r)
    if "rate" in r:
        q = r["rate"]
        print(
            f"{'':15s} rate: sweep {q['sweep_valid_per_s']:,.0f} valid curves/s, batch_metrics "
            f"{q['metrics_per_s']:,.0f} curves/s: {q['sweep_valid_per_s'] / q['metrics_per_s']:.2f}× "
            f"wall, {q['sweep_valid_per_cpu_s'] / q['metrics_per_cpu_s']:.2f}× cpu (medians of 3 "
            f"alternated; load {q['load']:.1f})",
            flush=True,
        )


def _print_dask(r: dict) -> None:
    s, a, d = r["samples"], r["inproc"], r["dask"]
    print(
        f"{r['job']:15s} S={s:<9.0e} {a['curves']:>12,d} curves  "
        f"in-process {a['wall']:7.2f} s ({a['curves'] / a['wall']:11,.0f}/s, cpu {a['cpu']:6.2f} s, "
        f"rss {a['rss_client_mib']:5.0f} MiB)  dask {d['wall']:7.2f} s "
        f"({d['curves'] / d['wall']:11,.0f}/s, cpu client {d['cpu_client']:5.2f} + workers "
        f"{d['cpu_workers']:6.2f} s, rss client {d['rss_client_mib']:4.0f} workers "
        f"{'/'.join(f'{x:.0f}' for x in d['rss_workers_mib'])} MiB)  "
        f"dask/in-process {d['wall'] / a['wall']:.3f}  same: {r['same']}"
        + (f"  front {a['front']}" if "front" in a else ""),
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="*", type=float, default=[1e5, 1e6, 1e7])
    ap.add_argument("--jobs", nargs="*", choices=JOBS, default=list(JOBS))
    ap.add_argument("--rate", action="store_true", help="sweep rate against batch_metrics")
    ap.add_argument("--polygons", type=int, help="permutations over N points")
    ap.add_argument("--no-dask", action="store_true", help="in-process only")
    ap.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    ap.add_argument("--polygons-child", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.child[0], int(float(a.child[1])), a.child[2] == "1", a.child[3] == "1")
        return
    if a.polygons_child:
        polygons_child(a.polygons_child)
        return
    rows = []
    for s in a.sizes:
        for job in a.jobs:
            r = _measure(
                ["--child", job, str(int(s)), "1" if a.rate else "0", "0" if a.no_dask else "1"]
            )
            rows.append(r)
            _print(r)
    by = {(r["job"], r["samples"]): r for r in rows}
    for s in a.sizes:
        on, off = by.get(("sweep", int(s))), by.get(("sweep-nopareto", int(s)))
        if on and off:
            dask = (
                ""
                if on["dask"] is None
                else f", {on['dask']['wall'] / off['dask']['wall'] - 1:+.1%} on Dask"
            )
            print(
                f"S={s:.0e}: the ε-Pareto front adds "
                f"{on['inproc']['wall'] / off['inproc']['wall'] - 1:+.1%} wall, "
                f"{on['inproc']['cpu'] / off['inproc']['cpu'] - 1:+.1%} cpu in-process{dask} "
                f"({on['inproc']['front']} curves kept)"
            )
    if a.polygons:
        p = _measure(["--polygons-child", str(a.polygons)])
        print(
            f"permutations over {p['points']} points: {p['polygons']:,} polygons × 10 pairs in "
            f"{p['many']:.2f} s (cpu {p['many_cpu']:.2f} s); the same curves over 10 polygons "
            f"{p['few']:.2f} s (cpu {p['few_cpu']:.2f} s): {p['many'] / p['few']:.1f}× wall, "
            f"{p['many_cpu'] / p['few_cpu']:.1f}× cpu (load {p['load']:.1f})"
        )
        rows.append(p)
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
