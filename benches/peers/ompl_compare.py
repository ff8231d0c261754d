"""opah against OMPL (RRT-Connect, BIT*; simplifyMax + smoothBSpline) on the paper's three
scenes and the five scenes beyond the paper. Needs ``pip install '.[bench]'`` (OMPL 2).

    python benches/peers/ompl_compare.py --out docs/peers_table.md

Per scene and run: success, wall time, length, ∫κ² ds, max κ, J = ∫|d³r/ds³|² ds and the
minimum clearance.

* opah: ``opah.plan`` at its defaults, and with ``time_budget`` equal to OMPL's (the route
  stage's search; the paper's polygons are run as the paper has them, without a budget).
  ``--families free`` adds rows "opah free": the scenario with ``candidates = "free"`` (inner
  control points drawn in its control region), at the default and at every budget. Its path's metrics are computed
  here in numpy from the curves' exact derivatives (Gauss–Legendre, 32 panels × 16 nodes per
  segment; max κ on 4001 samples per segment, then refined by a bounded scalar search); the
  clearance is opah's certified lower bound.
* OMPL, as a user sets it up: a RealVectorStateSpace(3) over the scene's box grown by a fifth
  of its diagonal, a state valid when its exact distance to the obstacles (opah's) is ≥ the
  margin, OMPL's default discrete motion check (resolution 1 % of the space's extent), the
  planner run for the budget (RRT-Connect stops at its first solution), then
  ``PathSimplifier.simplifyMax`` and ``smoothBSpline``. Its smoothed path is a polyline:
  length is exact; κ at a vertex is the turning angle over the mean of its two edges,
  ∫κ² ds = Σ κ² × that length, τ from the angle between consecutive osculating planes, κ_s
  from consecutive differences, J = Σ (κ_s² + κ⁴ + κ²τ²) Δs (a discrete estimate; the
  simplified path before smoothing has corners, where κ is unbounded). The clearance is the
  certified clearance of the polyline, edge by edge, with opah's exact distances.

Seeds: run i of every cell uses seed i. opah's routes take it through ``opah.plan(seed=i)``;
each OMPL run reseeds OMPL's process-wide generator sequence with
``opah.planning.ompl_route.ompl_seed(i)`` before it builds its objects, as opah does, so every
cell is reproducible on its own, in any order (up to the clock: every planner here stops at
its time budget or, RRT-Connect, at its first solution).

The OMPL rows' "simplified" column is the median length of the path after ``simplifyMax``
and before ``smoothBSpline``: the length target compares opah against it.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import time
from pathlib import Path as FilePath

import numpy as np
from scipy.optimize import minimize_scalar

import opah
from opah.curve.path import Path
from opah.planning.ompl_route import ompl_seed, scene_bounds
from opah.scene.clearance import point_clearance, polyline_clearance

PAPER = ("paper1", "paper2", "paper3")
SCENES = PAPER + opah.examples.SCENES
BUDGETS = (0.05, 0.5, 5.0)
#: opah's rows: the scenario as given, and its free control polygons.
FAMILIES = ("default", "free")

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def scenario(name: str):
    return opah.examples.paper(int(name[-1])) if name in PAPER else opah.examples.scene(name)


# -- metrics of opah's curves (numpy, from exact t-derivatives) ------------------------
def _nodes(panels: int = 32):
    edges = np.linspace(0.0, 1.0, panels + 1)
    a, b = edges[:-1, None], edges[1:, None]
    t = (a + b) / 2 + (b - a) / 2 * _GL_X[None, :]
    w = (b - a) / 2 * _GL_W[None, :]
    return t.ravel(), w.ravel()


def curve_metrics(curve: opah.Curve) -> dict:
    t, w = _nodes()
    d1, d2, d3 = (curve.derivative(t, k) for k in (1, 2, 3))
    v = np.linalg.norm(d1, axis=1)
    dv = np.einsum("ij,ij->i", d1, d2) / v
    ddv = (np.einsum("ij,ij->i", d2, d2) + np.einsum("ij,ij->i", d1, d3) - dv**2) / v
    # d³r/ds³ from the t-derivatives (d/ds = (1/v) d/dt).
    r3 = (
        d3 / v[:, None] ** 3
        - 3 * d2 * (dv / v**4)[:, None]
        - d1 * (ddv / v**4)[:, None]
        + 3 * d1 * (dv**2 / v**5)[:, None]
    )
    kappa = curve.curvature(t)
    ts = np.linspace(0.0, 1.0, 4001)
    ks = curve.curvature(ts)
    i = int(np.argmax(ks))
    lo, hi = ts[max(i - 1, 0)], ts[min(i + 1, len(ts) - 1)]
    res = minimize_scalar(
        lambda x: -curve.curvature(float(x)),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-12},
    )
    kmax = max(float(ks[i]), -float(res.fun))
    return {
        "length": curve.length(),
        "k2ds": float(np.sum(w * kappa**2 * v)),
        "kmax": kmax,
        "J": float(np.sum(w * np.einsum("ij,ij->i", r3, r3) * v)),
    }


def path_metrics(path: Path) -> dict:
    ms = [curve_metrics(s) for s in path.segments]
    return {
        "length": sum(m["length"] for m in ms),
        "k2ds": sum(m["k2ds"] for m in ms),
        "kmax": max(m["kmax"] for m in ms),
        "J": sum(m["J"] for m in ms),
    }


# -- metrics of a polyline --------------------------------------------------------------
def polyline_metrics(pts: np.ndarray) -> dict:
    e = np.diff(pts, axis=0)
    ell = np.linalg.norm(e, axis=1)
    keep = ell > 0
    e, ell = e[keep], ell[keep]
    length = float(ell.sum())
    if len(e) < 2:
        return {"length": length, "k2ds": 0.0, "kmax": 0.0, "J": 0.0}
    u = e / ell[:, None]
    cosang = np.clip(np.einsum("ij,ij->i", u[:-1], u[1:]), -1.0, 1.0)
    theta = np.arccos(cosang)
    ds = (ell[:-1] + ell[1:]) / 2
    kappa = theta / ds
    b = np.cross(u[:-1], u[1:])
    bn = np.linalg.norm(b, axis=1)
    tau = np.zeros(len(kappa))
    ok = (bn[:-1] > 1e-12) & (bn[1:] > 1e-12)
    if len(kappa) > 1:
        bb = np.einsum("ij,ij->i", b[:-1], b[1:])
        ang = np.arccos(np.clip(bb[ok] / (bn[:-1][ok] * bn[1:][ok]), -1.0, 1.0))
        tau_mid = np.zeros(len(kappa) - 1)
        tau_mid[ok] = ang / ell[1:-1][ok]
        tau[:-1] += tau_mid / 2
        tau[1:] += tau_mid / 2
    ks = np.zeros(len(kappa))
    if len(kappa) > 1:
        dk = np.diff(kappa) / ((ds[:-1] + ds[1:]) / 2)
        ks[:-1] += dk / 2
        ks[1:] += dk / 2
    return {
        "length": length,
        "k2ds": float(np.sum(kappa**2 * ds)),
        "kmax": float(kappa.max()),
        "J": float(np.sum((ks**2 + kappa**4 + kappa**2 * tau**2) * ds)),
    }


# -- OMPL, as a user sets it up ---------------------------------------------------------
def ompl_run(sc, planner: str, budget: float, seed: int) -> dict:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.RNG.setSeed(ompl_seed(seed))
    box = scene_bounds(sc.obstacles, sc.start, sc.goal)
    space = ob.RealVectorStateSpace(3)
    rb = ob.RealVectorBounds(3)
    for i in range(3):
        rb.setLow(i, float(box[0, i]))
        rb.setHigh(i, float(box[1, i]))
    space.setBounds(rb)
    ss = og.SimpleSetup(space)
    need = sc.margin + sc.tool_radius
    scene = sc.obstacles

    def valid(s) -> bool:
        return point_clearance(np.array([s[0], s[1], s[2]]), scene) >= need

    ss.setStateValidityChecker(valid)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.01)
    a, g = space.allocState(), space.allocState()
    for i in range(3):
        a[i], g[i] = float(sc.start[i]), float(sc.goal[i])
    ss.setStartAndGoalStates(a, g)
    ss.setPlanner(og.RRTConnect(si) if planner == "RRTConnect" else og.BITstar(si))
    t0 = time.perf_counter()
    ss.solve(budget)
    ok = ss.haveExactSolutionPath()
    out: dict = {"success": bool(ok)}
    if ok:
        path = ss.getSolutionPath()
        ps = og.PathSimplifier(si)
        ps.simplifyMax(path)
        simplified = _points(path)
        ps.smoothBSpline(path)
        smooth = _points(path)
        out["time"] = time.perf_counter() - t0
        out["simplified_length"] = polyline_metrics(simplified)["length"]
        out.update(polyline_metrics(smooth))
        out["clearance"] = polyline_clearance(smooth, scene, sc.tool_radius)
        out["simplified_clearance"] = polyline_clearance(simplified, scene, sc.tool_radius)
    else:
        out["time"] = time.perf_counter() - t0
    return out


def _points(path) -> np.ndarray:
    return np.array(
        [[path.getState(i)[j] for j in range(3)] for i in range(path.getStateCount())], float
    )


def opah_run(sc, seed: int, budget: float | None, family: str = "default") -> dict:
    """One opah plan: ``family`` "default" (the scenario as it is) or "free" (its candidates
    set to the free control polygons, ``candidates = "free"``)."""
    if family == "free":
        sc = sc.replace(candidates="free")
    t0 = time.perf_counter()
    try:
        r = opah.plan(sc, seed=seed, time_budget=budget)
    except opah.OpahError:
        return {"success": False, "time": time.perf_counter() - t0}
    dt = time.perf_counter() - t0
    if not r.ok:
        return {"success": False, "time": dt}
    out = {"success": True, "time": dt, "segments": len(r.path)}
    out.update(path_metrics(r.path))
    out["clearance"] = opah.clearance(r.path, sc.obstacles, sc.tool_radius).lower_bound
    out["family"] = r.settings.get("family", "polygons")
    return out


def _label(family: str) -> str:
    return "opah" if family == "default" else f"opah {family}"


# -- the table ----------------------------------------------------------------------------
def _med(rows, key):
    vals = [r[key] for r in rows if r.get("success") and key in r]
    return statistics.median(vals) if vals else math.nan


def _fmt(v, digits=4):
    if isinstance(v, float) and math.isnan(v):
        return "–"
    if isinstance(v, float) and math.isinf(v):
        return "∞"
    return f"{v:.{digits}g}"


def table(results: dict) -> str:
    head = (
        "| scene | method | budget (s) | success | time (s) | length | ∫κ² ds | max κ | J "
        "| min clearance | < margin | simplified |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    )
    lines = [head]
    for (scene, method, budget), rows in results.items():
        sc = scenario(scene)
        ok = [r for r in rows if r.get("success")]
        viol = sum(1 for r in ok if r["clearance"] < sc.margin)
        clear = [r["clearance"] for r in ok]
        lines.append(
            f"| {scene} | {method} | {budget if budget is not None else 'default'} "
            f"| {len(ok)}/{len(rows)} | {_fmt(_med(rows, 'time'), 3)} | {_fmt(_med(rows, 'length'))} "
            f"| {_fmt(_med(rows, 'k2ds'))} | {_fmt(_med(rows, 'kmax'))} | {_fmt(_med(rows, 'J'))} "
            f"| {_fmt(min(clear) if clear else math.nan)} | {viol} "
            f"| {_fmt(_med(rows, 'simplified_length')) if method.startswith('OMPL') else ''} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budgets", type=float, nargs="+", default=list(BUDGETS))
    ap.add_argument("--scenes", nargs="+", default=list(SCENES), choices=SCENES)
    ap.add_argument(
        "--families",
        nargs="+",
        default=["default"],
        choices=FAMILIES,
        help='opah\'s rows: "default" (the scenario as given) and/or "free" (candidates = '
        '"free": inner control points drawn in the control region)',
    )
    ap.add_argument("--out", help="write the markdown table here")
    ap.add_argument("--json", help="write every run here")
    args = ap.parse_args()
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    load0 = os.getloadavg()
    results: dict = {}
    for scene in args.scenes:
        sc = scenario(scene)
        for fam in args.families:
            results[(scene, _label(fam), None)] = [
                opah_run(sc, s, None, fam) for s in range(args.seeds)
            ]
        for b in args.budgets:
            for fam in args.families:
                if scene in PAPER and fam == "default":
                    continue  # the paper's method is run as the paper has it, without a budget
                results[(scene, _label(fam), b)] = [
                    opah_run(sc, s, b, fam) for s in range(args.seeds)
                ]
            for planner in ("RRTConnect", "BITstar"):
                results[(scene, f"OMPL {planner}", b)] = [
                    ompl_run(sc, planner, b, s) for s in range(args.seeds)
                ]
        print(
            table({k: v for k, v in results.items() if k[0] == scene}).split("\n", 2)[-1],
            flush=True,
        )
    text = (
        f"machine: {platform.processor() or platform.machine()}, {platform.system()} "
        f"{platform.release()}, Python {platform.python_version()}, opah {opah.__version__}, "
        f"seeds {args.seeds}, budgets {args.budgets}, {os.cpu_count()} CPUs, load average "
        f"(1/5/15 min) {'/'.join(f'{x:.1f}' for x in load0)} at the start and "
        f"{'/'.join(f'{x:.1f}' for x in os.getloadavg())} at the end\n\n" + table(results) + "\n"
    )
    if args.out:
        FilePath(args.out).write_text(text)
    if args.json:
        FilePath(args.json).write_text(
            json.dumps({" / ".join(map(str, k)): v for k, v in results.items()}, indent=1)
        )
    print(text)


if __name__ == "__main__":
    main()
