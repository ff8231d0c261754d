"""The ``opah`` command line. ``opah plan`` with no arguments plans the paper's Example 1.

Exit codes: 0 ok, 2 infeasible (no pair of curves clears the obstacles), 1 bad input (a
one-line message naming the file and the field).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from .errors import OpahError


class _Progress:
    """A one-line progress bar on stderr (only when stderr is a terminal)."""

    def __init__(self, label: str, enabled: bool):
        self.label = label
        self.enabled = enabled and sys.stderr.isatty()

    def __call__(self, done: int, total: int):
        if not self.enabled:
            return
        width = 30
        filled = int(width * done / max(total, 1))
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _lam(v) -> str:
    return " ".join(f"{x:8.4f}" for x in v)


def format_plan(result, top: int = 10) -> str:
    """Tables in the manner of the paper's Table I (best pairs) and Tables II/IV/VI (CBC)."""
    sc = result.scenario
    out = [sc.summary(), ""]
    c = result.candidates
    if len(c.get("op_sum", [])):
        cand = np.flatnonzero(c["is_candidate"])[:top]
        out.append(
            f"Best pair candidates (as the paper's Table I; {int(c['is_candidate'].sum())} of the "
            f"{len(c['op_sum'])} best valid pairs share a cluster)"
        )
        out.append(
            f"  {'R':5s} {'R*':5s} {'λ1':>8s} {'λ2':>8s} {'λ3':>8s} {'λ1*':>8s} {'λ2*':>8s} {'λ3*':>8s}"
            f" {'L(R)':>9s} {'L(R*)':>9s} {'OP(R)':>9s} {'OP(R*)':>9s} {'OP_sum':>9s}"
        )
        for i in cand:
            k = int(c["polygon"][i])
            out.append(
                f"  {result.curve_name(k):5s} {result.curve_name(k, True):5s} {_lam(c['shape'][i])} "
                f"{_lam(c['partner_shape'][i])} {c['length'][i]:9.4f} {c['partner_length'][i]:9.4f} "
                f"{c['op'][i]:9.4f} {c['partner_op'][i]:9.4f} {c['op_sum'][i]:9.4f}"
            )
        out.append("")
    if result.pair is not None:
        p = result.pair
        best_is_partner = p.best is p.partner
        name = result.curve_name(p.polygon, best_is_partner)
        other = result.curve_name(p.polygon, not best_is_partner)
        k = p.polygon
        out.append(
            f"Optimal path {name} (polygon {k + 1}) against the CBC (as the paper's Tables II/IV/VI)"
        )
        out.append(
            f"  {'curve':22s} {'λ1':>8s} {'λ2':>8s} {'λ3':>8s} {'length':>10s} {'OP':>10s} {'clearance':>10s}"
        )
        rows = [
            (
                f"{name} (optimal)",
                p.best.shape,
                p.best.length(),
                min(p.op, p.partner_op),
                p.clearance if not best_is_partner else p.partner_clearance,
            ),
            (
                f"{other} (its pair)",
                p.other.shape,
                p.other.length(),
                max(p.op, p.partner_op),
                p.partner_clearance if not best_is_partner else p.clearance,
            ),
        ]
        ref = result.refinement
        if ref is not None:
            rows.append(
                (
                    "refined" + ("" if ref["improved"] else " (no gain)"),
                    ref["shape"],
                    ref["length"],
                    ref["op"],
                    ref["clearance"],
                )
            )
        cbc = result.cbc
        rows.append(("CBC", (0.0, 0.0, 0.0), cbc["length"][k], cbc["op"][k], cbc["clearance"][k]))
        for label, lam, length, op, cl in rows:
            out.append(f"  {label:22s} {_lam(lam)} {length:10.4f} {op:10.4f} {cl:10.4f}")
        if not cbc["valid"][k]:
            out.append("  (the CBC of this polygon violates the margin)")
        out.append("")
    t = result.timings
    out.append(
        f"status: {result.status}"
        + (f" — {result.reason}" if result.reason else "")
        + f"   ({result.settings.get('curves', 0):,} curves in {t.get('total', 0):.2f} s)"
    )
    return "\n".join(out)


def cmd_plan(args) -> int:
    from .examples import paper
    from .planner import plan
    from .scenario import Scenario

    sc = Scenario.from_file(args.scenario) if args.scenario else paper(1)
    result = plan(
        sc,
        samples=args.samples,
        seed=args.seed,
        refine=args.refine,
        progress=_Progress("planning", not args.quiet),
        keep=args.keep,
        clusters=args.clusters,
    )
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        result.to_json(out / "result.json")
        result.write_candidates_csv(out / "candidates.csv")
    if args.json:
        print(result.to_json(indent=1))
    else:
        print(format_plan(result))
        if args.out:
            print(f"wrote {Path(args.out) / 'result.json'} and {Path(args.out) / 'candidates.csv'}")
    return 0 if result.ok else 2


def cmd_reproduce(args) -> int:
    from .reproduce import report

    text, _ = report((args.example,) if args.example else (1, 2, 3))
    print(text)
    return 0


def cmd_check(args) -> int:
    from .scenario import Scenario

    sc = Scenario.from_file(args.scenario)
    print(sc.summary())
    print("ok")
    return 0


def cmd_surface(args) -> int:
    from .planner import PlanResult
    from .surface import surface_summary

    result = PlanResult.from_json(args.result)
    if not result.ok:
        raise OpahError(f"{args.result}: the plan is {result.status}: {result.reason}")
    surf = result.developable_surface() if args.developable else result.surface()
    if surf is None:
        print("no developable partner of the optimal curve clears the obstacles")
        return 2
    s = surface_summary(surf)
    kind = "developable partner (one λ changed)" if args.developable else "chosen pair"
    print(
        f"robot-pose ruled surface of the {kind}: λ_A = {_lam(s['shape_a'])}, λ_B = {_lam(s['shape_b'])}"
    )
    print(f"  max |Δ| = {s['max_abs_developability']:.6e} at t = {s['t_at_max']:.6f}")
    print(
        f"  scale-free max |Δ| / H = {s['relative_developability']:.3e} (tolerance {s['relative_tolerance']:.1e})"
    )
    print(f"  developable: {'yes' if s['developable'] else 'no'}")
    if args.out:
        path = surf.export(args.out)
        print(f"wrote {path}")
    return 0


def _trajectories(result):
    """The pair's joint trajectories for figures and reports, or None if unreachable."""
    from .errors import UnreachableError

    try:
        return result.joint_trajectory()
    except UnreachableError as exc:
        print(f"opah: note: no joint profiles: {exc}", file=sys.stderr)
        return None


def cmd_motion(args) -> int:
    from .planner import PlanResult

    result = PlanResult.from_json(args.result)
    if not result.ok:
        raise OpahError(f"{args.result}: the plan is {result.status}: {result.reason}")
    law = "time_optimal" if args.time_optimal else "trapezoidal"
    best, partner = result.joint_trajectory(time_law=law, n_points=args.points)
    p = result.pair
    names = [
        result.curve_name(p.polygon, p.best is p.partner) + " (optimal)",
        result.curve_name(p.polygon, p.best is not p.partner) + " (its pair)",
    ]
    print(
        f"{law.replace('_', '-')} joint motion of a Kinova Gen3, placement {best.info['placement']!r}"
    )
    for name, traj in zip(names, (best, partner), strict=True):
        dev = traj.info.get("path_deviation")
        extra = f", max deviation from the path {dev * 1e3:.2f} mm" if dev is not None else ""
        print(
            f"  {name:18s} duration {traj.duration:.3f} s, peak |qd| {np.abs(traj.qd).max():.4f} rad/s, "
            f"peak |qdd| {np.abs(traj.qdd).max():.4f} rad/s², IK error ≤ {traj.info['ik'].error.max():.1e} m{extra}"
        )
    if args.out:
        out = Path(args.out)
        best.to_csv(out)
        other = out.with_name(out.stem + "_partner" + out.suffix)
        partner.to_csv(other)
        print(f"wrote {out} and {other}")
    return 0


def cmd_figures(args) -> int:
    from .plot import figures_main

    paths = figures_main(
        args.example,
        args.out,
        args.format,
        samples=args.samples,
        seed=args.seed,
        trajectories=_trajectories,
    )
    for path in paths:
        print(path)
    return 0


def cmd_report(args) -> int:
    from .planner import PlanResult
    from .report import write_report

    result = PlanResult.from_json(args.result)
    path = write_report(result, args.out, trajectories=_trajectories(result) if result.ok else None)
    print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="opah",
        description="Optimal end-effector paths (OPA-H) with Bézier curves with three shape parameters.",
    )
    sub = ap.add_subparsers(dest="command", required=True)

    p = sub.add_parser("plan", help="plan a scenario (default: the paper's Example 1)")
    p.add_argument("scenario", nargs="?", help="scenario file (.toml or .json)")
    p.add_argument("--samples", type=int, help="(λ, λ*) pairs per polygon")
    p.add_argument("--seed", type=int, help="random seed")
    p.add_argument("--refine", action="store_true", help="refine λ continuously with scipy")
    p.add_argument("--out", help="directory for result.json and candidates.csv")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--keep", type=int, default=1000, help="best pairs kept for clustering")
    p.add_argument("--clusters", type=int, help="number of clusters at the cut")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_plan)

    p = sub.add_parser("reproduce", help="recompute the lengths of the paper's tables")
    p.add_argument("--example", type=int, choices=(1, 2, 3))
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("check", help="validate and summarise a scenario file")
    p.add_argument("scenario")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("surface", help="the ruled (or developable) surface of a plan result")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--developable", action="store_true", help="the best developable partner")
    p.add_argument("--out", help="mesh file (.obj, .stl or .ply)")
    p.set_defaults(func=cmd_surface)

    p = sub.add_parser("motion", help="joint-space motion of a Kinova Gen3 along a plan's pair")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--time-optimal", action="store_true", help="TOPP-RA instead of trapezoids")
    p.add_argument("--points", type=int, default=200, help="path points solved by IK")
    p.add_argument("--out", help="CSV of the optimal curve's trajectory (the partner's beside it)")
    p.set_defaults(func=cmd_motion)

    p = sub.add_parser("figures", help="draw the paper's figures for one of its examples")
    p.add_argument("--example", type=int, default=1, choices=(1, 2, 3))
    p.add_argument("--out", default="figures", help="directory for the figure files")
    p.add_argument("--format", default="png", choices=("png", "svg", "pdf"))
    p.add_argument("--samples", type=int, help="(λ, λ*) pairs per polygon for the plan")
    p.add_argument("--seed", type=int)
    p.set_defaults(func=cmd_figures)

    p = sub.add_parser("report", help="a self-contained HTML page of a plan result")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--out", default="report.html")
    p.set_defaults(func=cmd_report)
    return ap


def main(argv=None) -> int:
    ap = build_parser()
    args = ap.parse_args(argv)
    try:
        return args.func(args)
    except OpahError as exc:
        print(f"opah: error: {exc}", file=sys.stderr)
        return 1
    except ImportError as exc:  # an optional dependency (an extra) is not installed
        if isinstance(exc, ModuleNotFoundError) and exc.name and str(exc).startswith("No module"):
            msg = f"this command needs the package {exc.name!r}: pip install 'opah[all]'"
        else:
            msg = str(exc)
        print(f"opah: error: {msg}", file=sys.stderr)
        return 1
    except OSError as exc:
        print(f"opah: error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
