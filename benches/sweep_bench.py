"""Sweep engine benchmark: in-process against a Dask LocalCluster, in the same run.

For each size S (pairs per polygon; the paper's Example 1 has 10 polygons, so 20·S curves)
and each job — ``plan`` (counts and the best K, pruned by the certified OP bound), ``sweep``
(the default reducers: counts, summaries, best K, ε-Pareto archive) and ``sweep-nopareto``
(the same without the front) — one fresh subprocess starts a ``LocalCluster`` of 2 worker
processes × 1 thread (its start-up is not in the wall), then runs the job in-process on 2
threads and on the cluster, alternated ``--reps`` times so both see the same load. Each row
reports median wall time, curves/s, the CPU seconds (user + sys) of the client and of the
workers, the median ratios Dask/in-process of wall and of total CPU (the CPU ratio is the
less load-sensitive one on a shared machine), the load average before and after, and the
peak RSS (``ru_maxrss``) of the client (after the first in-process run, and at the end) and
of each worker, measured in those processes. The results are checked equal in every
repetition. ``--clusters quiet default``: opah's :func:`opah.engine.local.local_cluster` (no
profiler, 200 ms event-loop tick) and/or a LocalCluster with Dask's defaults. For sweeps the
row also gives the scheduling share (``stats["scheduling_share"]``: the measured cost per
task times the tasks, over the tasks' own seconds).

``--no-dask`` runs the job in-process only (``--reps`` times; no cluster is started).

``--rate`` times ``opah.batch_metrics`` over the same polygons and the same number of λ as a
sweep (both curves of every pair, the stream's own draws) right after that sweep in the same
process, alternating three times: the sweep's valid curves/s against the metrics' curves/s,
in wall and in CPU seconds. For ``sweep`` and ``sweep-nopareto`` at the same size the bench
also prints what the ε-Pareto front adds (on against off), in wall and CPU.

``--polygons N`` runs the many-polygons case: ``candidates="permutations"`` over N random
points (N·(N−1) polygons × 10 pairs), against the same number of curves over 10 polygons
(both ``plan``, in-process on 2 threads), in wall and CPU seconds; then, apart, what reading
each result's CBC table costs (its columns are computed on first read).

Every CPU figure is user + sys of the process, all its threads: on a shared machine the CPU
ratio is the steadier one. Each row prints the 1-minute load average.

Targets are reported, not asserted: Dask/in-process ≤ 1.10 for ``plan`` at S = 10^6 and
``sweep`` at 2×10^5 (4×10^6 curves); the front ≤ 10 % of a sweep's time; the sweep ≥ 0.9 × the
metrics' rate; per-polygon overhead ≤ 2×. Run it on a quiet machine.

    python benches/sweep_bench.py                          # S = 1e5, 1e6, 1e7; every job
    python benches/sweep_bench.py --sizes 1e5 1e6 --jobs plan --clusters quiet default
    python benches/sweep_bench.py --sizes 2e5 --jobs sweep sweep-nopareto --rate
    python benches/sweep_bench.py --sizes --polygons 400
    python benches/sweep_bench.py --sizes 1e5 --jobs sweep sweep-nopareto --rate --no-dask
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
    extra = {
        "curves": r.curves,
        "valid_curves": valid,
        "tasks": r.stats["tasks"],
        "scheduling_share": r.stats["scheduling_share"],
    }
    if r.pareto is not None:
        extra["front"] = len(r.pareto)
    return r, extra


def _metrics_seconds(sc, samples: int) -> tuple[float, float]:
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


def _median(xs: list[float]) -> float:
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else (xs[n // 2 - 1] + xs[n // 2]) / 2


def _cluster(kind: str):
    """A client of a LocalCluster of 2 workers × 1 thread: opah's (``quiet``: no profiler,
    200 ms tick; :func:`opah.engine.local.local_cluster`) or Dask's defaults (``default``);
    ``none``: no cluster (``None``)."""
    import contextlib
    import logging

    from opah.engine.local import local_cluster

    if kind == "none":
        return contextlib.nullcontext(None)
    if kind == "quiet":
        return local_cluster(2, dashboard_address=None)

    @contextlib.contextmanager
    def default():
        from distributed import Client, LocalCluster

        from opah.engine.local import NO_DASHBOARD

        with (
            LocalCluster(
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                scheduler_kwargs=NO_DASHBOARD,
                silence_logs=logging.ERROR,
            ) as cluster,
            Client(cluster) as client,
        ):
            yield client

    return default()


def child(job: str, samples: int, rate: bool, cluster: str, reps: int) -> None:
    import importlib
    import logging
    import os

    from opah.paper.examples import paper

    sc = paper(1)
    out: dict = {"job": job, "samples": samples, "cluster": cluster, "reps": reps}
    out["load_before"] = os.getloadavg()
    logging.getLogger("distributed").setLevel(logging.ERROR)
    t = time.perf_counter()
    runs: dict = {"inproc": [], "dask": []}
    with _cluster(cluster) as client:
        if client is not None:
            client.run(importlib.import_module, "opah.engine")
        out["startup"] = time.perf_counter() - t
        same = True
        for _ in range(reps):  # alternated, so both see the same load
            c0, t0 = _cpu(), time.perf_counter()
            ref, extra = _run(job, sc, samples, None)
            runs["inproc"].append({"wall": time.perf_counter() - t0, "cpu": _cpu() - c0, **extra})
            out.setdefault("rss_inproc_mib", _rss_mib())  # with the idle cluster's client side
            if client is None:
                continue
            w0 = client.run(_cpu)
            c0, t0 = _cpu(), time.perf_counter()
            res, dextra = _run(job, sc, samples, client)
            wall = time.perf_counter() - t0
            w1 = client.run(_cpu)
            cpu_workers = sum(w1[a] - w0[a] for a in w0)
            runs["dask"].append(
                {"wall": wall, "cpu_client": _cpu() - c0, "cpu_workers": cpu_workers, **dextra}
            )
            same = same and (
                dextra.get("op_sum") == extra.get("op_sum") if job == "plan" else res == ref
            )
        out["rss_client_mib"] = _rss_mib()
        if client is not None:
            out["rss_workers_mib"] = sorted(client.run(_rss_mib).values())
    a, d = runs["inproc"], runs["dask"]
    out["inproc"] = {**a[-1], "wall": _median([r["wall"] for r in a])}
    out["inproc"]["cpu"] = _median([r["cpu"] for r in a])
    out["walls"] = {"inproc": [r["wall"] for r in a], "dask": [r["wall"] for r in d]}
    if rate and job != "plan":
        out["rate"] = _rate(job, sc, samples, a[-1]["valid_curves"])
    out["load_after"] = os.getloadavg()
    if client is None:
        out["dask"] = None
        print(json.dumps(out))
        return
    out["dask"] = {**d[-1], "wall": _median([r["wall"] for r in d])}
    for k in ("cpu_client", "cpu_workers"):
        out["dask"][k] = _median([r[k] for r in d])
    out["wall_ratio"] = _median([y["wall"] / x["wall"] for x, y in zip(a, d, strict=True)])
    out["cpu_ratio"] = _median(
        [(y["cpu_client"] + y["cpu_workers"]) / x["cpu"] for x, y in zip(a, d, strict=True)]
    )
    out["same"] = same
    print(json.dumps(out))


def _rate(job: str, sc, samples: int, valid: int) -> dict:
    """The sweep's valid curves/s against batch_metrics' curves/s, wall and CPU, medians of three
    runs alternated in this process."""
    import os

    walls, cpus, metrics, mcpus = [], [], [], []
    for _ in range(3):
        t, c = time.perf_counter(), _cpu()
        _run(job, sc, samples, None)
        walls.append(time.perf_counter() - t)
        cpus.append(_cpu() - c)
        w, mc = _metrics_seconds(sc, samples)
        metrics.append(w)
        mcpus.append(mc)
    curves = 2 * samples * len(sc.index_pairs())
    return {
        "sweep_valid_per_s": valid / _median(walls),
        "metrics_per_s": curves / _median(metrics),
        "sweep_valid_per_cpu_s": valid / _median(cpus),
        "metrics_per_cpu_s": curves / _median(mcpus),
        "sweep_s": sorted(walls),
        "sweep_cpu_s": sorted(cpus),
        "metrics_s": sorted(metrics),
        "metrics_cpu_s": sorted(mcpus),
        "load": os.getloadavg()[0],
    }


def polygons_child(points: int) -> None:
    import os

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
    out: dict = {"points": points, "polygons": m}
    for name, sc in (("few", few), ("many", many)):
        t, c = time.perf_counter(), _cpu()
        r = opah.plan(sc, threads=2)
        out[name] = time.perf_counter() - t
        out[name + "_cpu"] = _cpu() - c
        # The CBC table's columns are computed on first read (the report and the JSON read
        # them, a plan does not): timed apart.
        t, c = time.perf_counter(), _cpu()
        dict(r.cbc.items())
        out[name + "_cbc"] = time.perf_counter() - t
        out[name + "_cbc_cpu"] = _cpu() - c
    out["load"] = os.getloadavg()[0]
    print(json.dumps(out))


def _measure(args: list[str]) -> dict:
    p = subprocess.run(
        [sys.executable, __file__, *args], capture_output=True, text=True, check=True
    )
    return json.loads(p.stdout.strip().splitlines()[-1])


def _print(r: dict) -> None:
    if r["dask"] is None:
        _print_inproc(r)
    else:
        _print_dask(r)
    if "rate" in r:
        q = r["rate"]
        print(
            f"    rate: sweep {q['sweep_valid_per_s']:,.0f} valid curves/s, batch_metrics "
            f"{q['metrics_per_s']:,.0f} curves/s: {q['sweep_valid_per_s'] / q['metrics_per_s']:.2f}× "
            f"wall, {q['sweep_valid_per_cpu_s'] / q['metrics_per_cpu_s']:.2f}× cpu (medians of 3 "
            f"alternated; load {q['load']:.1f})",
            flush=True,
        )


def _print_inproc(r: dict) -> None:
    s, a = r["samples"], r["inproc"]
    print(
        f"{r['job']:15s} S={s:<7.0e} {a['curves']:>12,d} curves, no cluster, median of "
        f"{r['reps']}, load {r['load_before'][0]:.1f}→{r['load_after'][0]:.1f}\n"
        f"    in-process {a['wall']:7.2f} s ({a['curves'] / a['wall']:11,.0f}/s, cpu "
        f"{a['cpu']:6.2f} s, peak rss {r['rss_inproc_mib']:.0f} MiB)"
        + (f"; front {a['front']}" if "front" in a else ""),
        flush=True,
    )


def _print_dask(r: dict) -> None:
    s, a, d = r["samples"], r["inproc"], r["dask"]
    share = f", scheduling {d['scheduling_share']:.1%}" if "scheduling_share" in d else ""
    print(
        f"{r['job']:15s} S={s:<7.0e} {a['curves']:>12,d} curves, {r['cluster']} cluster, "
        f"median of {r['reps']}, load {r['load_before'][0]:.1f}→{r['load_after'][0]:.1f}\n"
        f"    in-process {a['wall']:7.2f} s ({a['curves'] / a['wall']:11,.0f}/s, cpu "
        f"{a['cpu']:6.2f} s, peak rss {r['rss_inproc_mib']:.0f} MiB)\n"
        f"    dask       {d['wall']:7.2f} s ({d['curves'] / d['wall']:11,.0f}/s, cpu client "
        f"{d['cpu_client']:5.2f} + workers {d['cpu_workers']:6.2f} s{share})\n"
        f"    dask/in-process: wall {r['wall_ratio']:.3f}, cpu {r['cpu_ratio']:.3f}; peak rss "
        f"client {r['rss_client_mib']:.0f} MiB, workers "
        f"{'/'.join(f'{x:.0f}' for x in r['rss_workers_mib'])} MiB; same: {r['same']}"
        + (f"; front {a['front']}" if "front" in a else ""),
        flush=True,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="*", type=float, default=[1e5, 1e6, 1e7])
    ap.add_argument("--jobs", nargs="*", choices=JOBS, default=list(JOBS))
    ap.add_argument("--rate", action="store_true", help="sweep rate against batch_metrics")
    ap.add_argument("--polygons", type=int, help="permutations over N points")
    ap.add_argument("--reps", type=int, default=3, help="alternated runs per row (medians)")
    ap.add_argument(
        "--clusters",
        nargs="*",
        choices=("quiet", "default"),
        default=["quiet"],
        help="quiet: opah's local_cluster; default: a LocalCluster with Dask's defaults",
    )
    ap.add_argument("--no-dask", action="store_true", help="in-process only, no cluster")
    ap.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
    ap.add_argument("--polygons-child", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        job, size, rate, kind, reps = a.child
        child(job, int(float(size)), rate == "1", kind, int(reps))
        return
    if a.polygons_child:
        polygons_child(a.polygons_child)
        return
    rows = []
    for s in a.sizes:
        for job in a.jobs:
            for kind in ["none"] if a.no_dask else a.clusters:
                args = [job, str(int(s)), "1" if a.rate else "0", kind, str(a.reps)]
                r = _measure(["--child", *args])
                rows.append(r)
                _print(r)
    first = "none" if a.no_dask else a.clusters[0]
    by = {(r["job"], r["samples"]): r for r in rows if r["cluster"] == first}
    for s in a.sizes:
        on, off = by.get(("sweep", int(s))), by.get(("sweep-nopareto", int(s)))
        if on and off:
            dask = (
                ""
                if on["dask"] is None
                else f", {on['dask']['wall'] / off['dask']['wall'] - 1:+.1%} wall on Dask"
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
            f"{p['few']:.2f} s (cpu {p['few_cpu']:.2f} s): {p['many'] / p['few']:.2f}× wall, "
            f"{p['many_cpu'] / p['few_cpu']:.2f}× cpu (load {p['load']:.1f}); reading the "
            f"CBC table afterwards: {p['many_cbc']:.2f} s (cpu {p['many_cbc_cpu']:.2f} s) against "
            f"{p['few_cbc']:.3f} s"
        )
        rows.append(p)
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
