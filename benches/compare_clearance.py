"""Throughput of opah.batch_clearance against a vectorised numpy polyline check.

Run: python benches/compare_clearance.py [--samples N] [--numpy-samples N]

1. The paper's Example 1: the 20 point obstacles, margin 0.5, every polygon r_1..r_10,
   shape parameters uniform in the paper's box. opah's certified check vs numpy's
   (uncertified) check of the same samples: each curve as a polyline of 100 points, the
   distance of each obstacle to each polyline segment, min < margin.
2. A 10^4-point cloud (the walls of a room 1 unit around the polygons' hull) plus the 20
   obstacles, margin 0.5 (every curve must be proved clear); then 10^4 points uniform in
   that room (most curves are invalid).
3. Scaling: 10 ... 10^5 point obstacles (room walls), margin 0.5 and exact clearance.
Prints samples/s (wall clock, best of 3, all cores).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import opah
from opah.paper import datafiles as paper_data
from opah.scene import Point, PointCloud, Scene


def example1():
    data = paper_data.examples()
    ex = data["examples"]["1"]
    start, goal, rows = (np.array(ex[k], dtype=np.float64) for k in ("start", "goal", "rows"))
    polys = [np.array([start, r[0], r[1], goal]) for r in rows]
    return polys, rows.reshape(-1, 3)


def paper_shapes(n, seed=0):
    rng = np.random.default_rng(seed)
    lo, hi = np.array([-2.0, -1.0, -1.0]), np.array([1.0, 2.0, 3.0])
    # The paper's open box: stay strictly inside (λ3 = 3 stops the curve at the goal).
    return lo + (hi - lo) * rng.uniform(1e-6, 1 - 1e-6, size=(n, 3))


CPU_TIME = []  # (samples, CPU seconds of the whole process) of every timed opah call


def best_of(f, reps=3, samples=0):
    """Best wall time of ``reps`` calls. Also records the CPU time of the fastest call:
    on a machine shared with other jobs the wall clock overstates the cost, while
    samples / CPU-second × cores is what the cores deliver when they are free."""
    best, best_cpu = np.inf, np.inf
    for _ in range(reps):
        c, t = time.process_time(), time.perf_counter()
        out = f()
        wall, cpu = time.perf_counter() - t, time.process_time() - c
        if wall < best:
            best, best_cpu = wall, cpu
    if samples:
        CPU_TIME.append((samples, best_cpu))
    return best, out


def cpu_rate(since):
    """Samples per CPU-second × the number of CPUs, over the calls recorded since ``since``."""
    n = sum(s for s, _ in CPU_TIME[since:])
    c = sum(t for _, t in CPU_TIME[since:])
    return n / c * (os.cpu_count() or 1)


def numpy_check(cp, shapes, obstacles, margin, n_points=100, chunk=2000):
    """Polyline check in numpy: True where every obstacle is ≥ margin from the polyline."""
    t = np.linspace(0.0, 1.0, n_points)[None, :]
    out = np.empty(len(shapes), dtype=bool)
    for s0 in range(0, len(shapes), chunk):
        lam = shapes[s0 : s0 + chunk]
        l1, l2, l3 = (lam[:, k : k + 1] for k in range(3))
        b0 = (1 - t) ** 3 * (1 - l1 * t)
        b1 = 3 * (1 - t) ** 2 * t * (1 + l1 / 3 * (1 - t) - l2 / 2 * t)
        b2 = 3 * (1 - t) * t**2 * (1 + l2 / 2 * (1 - t) - l3 / 3 * t)
        b3 = t**3 * (1 + l3 * (1 - t))
        pts = np.einsum("snk,kd->snd", np.stack([b0, b1, b2, b3], axis=-1), cp)  # (s, n, 3)
        a, ab = pts[:, :-1], pts[:, 1:] - pts[:, :-1]  # segments (s, n-1, 3)
        ab2 = np.einsum("snd,snd->sn", ab, ab)
        dmin = np.full(len(lam), np.inf)
        for o in obstacles:
            ao = o - a
            u = np.clip(np.einsum("snd,snd->sn", ao, ab) / np.where(ab2 > 0, ab2, 1.0), 0, 1)
            d = np.linalg.norm(ao - u[..., None] * ab, axis=-1).min(axis=1)
            dmin = np.minimum(dmin, d)
        out[s0 : s0 + chunk] = dmin >= margin
    return out


def room_walls(n, lo, hi, seed=1):
    """n points uniform on the surface of the box [lo, hi] (area-weighted faces)."""
    rng = np.random.default_rng(seed)
    size = hi - lo
    areas = np.array([size[1] * size[2], size[0] * size[2], size[0] * size[1]] * 2)
    face = rng.choice(6, size=n, p=areas / areas.sum())
    p = lo + size * rng.uniform(size=(n, 3))
    axis = face % 3
    p[np.arange(n), axis] = np.where(face < 3, lo[axis], hi[axis])
    return p


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--numpy-samples", type=int, default=20_000)
    args = ap.parse_args()
    polys, obstacles = example1()
    scene20 = Scene([Point(p) for p in obstacles])
    margin = 0.5
    shapes = paper_shapes(args.samples)
    print(f"opah {opah.__version__}, {os.cpu_count()} CPUs, S = {args.samples:,} per polygon")

    print("\n1. Example 1, 20 point obstacles, margin 0.5")
    head = ("curve", "opah samples/s", "valid", "numpy samples/s", "speed-up")
    print("{:>6} {:>15} {:>7} {:>16} {:>9}".format(*head))
    tot_o = tot_n = 0.0
    ns = shapes[: args.numpy_samples]
    agree = 0
    for k, cp in enumerate(polys):
        dt, v = best_of(
            lambda cp=cp: opah.batch_clearance(cp, shapes, scene20, margin=margin),
            samples=len(shapes),
        )
        dn, vn = best_of(lambda cp=cp: numpy_check(cp, ns, obstacles, margin), reps=1)
        tot_o += dt
        tot_n += dn * len(shapes) / len(ns)
        agree += int(np.sum((v[: len(ns)] >= margin) == vn))
        ratio = (dn / len(ns)) / (dt / len(shapes))
        print(
            f"r_{k + 1:<4} {len(shapes) / dt:>15,.0f} {np.mean(v >= margin):>7.3f} "
            f"{len(ns) / dn:>16,.0f} {ratio:>8.0f}x"
        )
    n_all = len(shapes) * len(polys)
    print(f"all r_k, from CPU time: {cpu_rate(0):,.0f} samples/s on {os.cpu_count()} free cores")
    print(
        f"all    {n_all / tot_o:>15,.0f}         {n_all / tot_n:>16,.0f} {tot_n / tot_o:>8.0f}x"
        f"   (numpy's 100-point polyline verdict agrees on {agree / (len(ns) * 10):.4f})"
    )

    lo = np.min([p.min(axis=0) for p in polys], axis=0) - 1.0
    hi = np.max([p.max(axis=0) for p in polys], axis=0) + 1.0
    print("\n2. 10^4-point cloud (room walls 1 unit around the polygons) + the 20 points")
    cloud = Scene([Point(p) for p in obstacles] + [PointCloud(room_walls(10_000, lo, hi))])
    s2 = shapes[: max(args.samples // 5, 1000)]
    tot = 0.0
    for cp in polys:
        dt, v = best_of(
            lambda cp=cp: opah.batch_clearance(cp, s2, cloud, margin=margin), samples=len(s2)
        )
        tot += dt
    print(
        f"margin 0.5: {len(s2) * len(polys) / tot:,.0f} samples/s over r_1..r_10"
        f" (from CPU time: {cpu_rate(len(CPU_TIME) - len(polys)):,.0f})"
    )
    # Clutter: 10^4 points uniform in the box (most curves hit one: decided early).
    rng = np.random.default_rng(2)
    clutter = Scene([PointCloud(lo + (hi - lo) * rng.uniform(size=(10_000, 3)))])
    tot, nvalid = 0.0, 0
    for cp in polys:
        dt, v = best_of(lambda cp=cp: opah.batch_clearance(cp, s2, clutter, margin=margin))
        tot += dt
        nvalid += int(np.sum(v >= margin))
    frac = nvalid / (len(s2) * len(polys))
    print(
        f"10^4 points uniform in that box instead: {len(s2) * len(polys) / tot:,.0f} samples/s"
        f" (valid fraction {frac:.3f})"
    )

    print("\n3. Scaling with the number of point obstacles (walls), polygon r_4")
    print("samples/s, wall clock (and from CPU time on free cores)")
    print(f"{'obstacles':>10} {'margin 0.5':>25} {'exact':>22} {'valid':>6}")
    cp = polys[3]
    s3 = shapes[: max(args.samples // 5, 1000)]
    for n in (10, 100, 1_000, 10_000, 100_000):
        sc = Scene.from_points(room_walls(n, lo, hi, seed=n))
        k0 = len(CPU_TIME)
        dm, v = best_of(lambda sc=sc: opah.batch_clearance(cp, s3, sc, margin=margin), samples=1)
        cm = cpu_rate(k0)
        k0 = len(CPU_TIME)
        de, _ = best_of(lambda sc=sc: opah.batch_clearance(cp, s3, sc), samples=1)
        ce = cpu_rate(k0)
        valid = np.mean(v >= margin)
        print(
            f"{n:>10,} {len(s3) / dm:>13,.0f} ({len(s3) * cm:>9,.0f}) "
            f"{len(s3) / de:>10,.0f} ({len(s3) * ce:>9,.0f}) {valid:>6.3f}"
        )


if __name__ == "__main__":
    main()
