"""Sweep engine benchmark: the paper's Example 1 at growing sizes, in-process and on Dask.

For each size S (pairs per polygon; Example 1 has 10 polygons, so 20·S curves) it runs
``opah.plan`` (the engine with the planner's reducers: counts and the best K, pruned by the
certified OP bound) in a fresh subprocess under ``/usr/bin/time -v`` and reports wall time,
curves/s and peak RSS; then the same plan on a Dask ``LocalCluster`` of 2 worker processes
× 1 thread, started in the subprocess (its start-up is reported apart, not in the wall).
Targets are reported, not asserted: peak RSS ≤ 1 GiB, wall linear in S within 10 %, Dask
overhead ≤ 10 % at S ≥ 10^6, 2×10^8 curves within 3 minutes on 2 cores.

    python benches/sweep_bench.py                     # S = 1e5, 1e6, 1e7
    python benches/sweep_bench.py --sizes 1e5 1e6     # quicker
    python benches/sweep_bench.py --summary 1e5       # also opah.sweep's default summary
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import time


def child(mode: str, samples: int) -> None:
    import opah
    from opah.paper.examples import paper

    sc = paper(1)
    if mode == "summary":
        t = time.perf_counter()
        r = opah.sweep(sc, samples, seed=1, threads=2)
        wall = time.perf_counter() - t
        print(json.dumps({"wall": wall, "curves": r.curves, "startup": 0.0}))
        return
    client = cluster = None
    startup = 0.0
    if mode == "dask":
        import logging

        from distributed import Client, LocalCluster

        logging.getLogger("distributed").setLevel(logging.ERROR)
        t = time.perf_counter()
        cluster = LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        )
        client = Client(cluster)
        client.run(lambda: __import__("opah"))  # imports on the workers, outside the timing
        startup = time.perf_counter() - t
    t = time.perf_counter()
    r = opah.plan(sc, samples=samples, seed=1, executor=client, threads=None if client else 2)
    wall = time.perf_counter() - t
    out = {
        "wall": wall,
        "startup": startup,
        "curves": r.settings["curves"],
        "evaluated_pairs": r.settings["evaluated_pairs"],
        "op_sum": float(r.pair.op_sum),
    }
    if client is not None:
        client.close()
        cluster.close()
    print(json.dumps(out))


def measure(mode: str, samples: int) -> dict:
    cmd = ["/usr/bin/time", "-v", sys.executable, __file__, "--child", mode, str(samples)]
    p = subprocess.run(cmd, capture_output=True, text=True, check=True)
    res = json.loads(p.stdout.strip().splitlines()[-1])
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    res["rss_mib"] = int(rss.group(1)) / 1024 if rss else float("nan")
    return res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="*", type=float, default=[1e5, 1e6, 1e7])
    ap.add_argument("--summary", nargs="*", type=float, default=[], help="full-sweep sizes")
    ap.add_argument("--no-dask", action="store_true")
    ap.add_argument("--child", nargs=2, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.child:
        child(a.child[0], int(float(a.child[1])))
        return
    rows = []
    print(
        f"{'mode':10s} {'S':>10s} {'curves':>12s} {'wall s':>9s} {'curves/s':>11s} "
        f"{'peak RSS MiB':>13s} {'start s':>8s}",
        flush=True,
    )
    modes = ["inproc"] + ([] if a.no_dask else ["dask"])
    for s in a.sizes:
        for mode in modes:
            r = measure(mode, int(s))
            r.update(mode=mode, samples=int(s))
            rows.append(r)
            print(
                f"{mode:10s} {int(s):10d} {r['curves']:12,d} {r['wall']:9.2f} "
                f"{r['curves'] / r['wall']:11,.0f} {r['rss_mib']:13.0f} {r['startup']:8.2f}",
                flush=True,
            )
    for s in a.summary:
        r = measure("summary", int(s))
        print(
            f"{'summary':10s} {int(s):10d} {r['curves']:12,d} {r['wall']:9.2f} "
            f"{r['curves'] / r['wall']:11,.0f} {r['rss_mib']:13.0f} {'':>8s} "
            f"(front {r['front']})",
            flush=True,
        )
    inproc = [r for r in rows if r["mode"] == "inproc"]
    if len(inproc) >= 2:
        per = [r["wall"] / r["samples"] for r in inproc]
        print(
            "wall per pair relative to the smallest size:",
            ", ".join(f"{p / per[0]:.3f}" for p in per),
        )
    for s in a.sizes:
        pair = {r["mode"]: r for r in rows if r["samples"] == int(s)}
        if "dask" in pair:
            same = pair["dask"]["op_sum"] == pair["inproc"]["op_sum"]
            print(
                f"S = {int(s):.0e}: Dask/in-process wall = "
                f"{pair['dask']['wall'] / pair['inproc']['wall']:.3f}, same plan: {same}"
            )
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
