"""``opah plan``: plan a scenario file (default: the paper's Example 1) and print the tables."""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

from ..paper.examples import paper
from ..planning import plan
from ..planning.ompl_route import RouteNotFound
from ..scenario import Scenario
from .common import (
    EXIT_INFEASIBLE,
    EXIT_OK,
    Progress,
    UsageError,
    add_command,
    check_out_dir,
    count,
    lam_text,
)
from .executor import add_arguments, executor_from
from .tool_options import add_tool_arguments, orientation_from, tool_from

FILES = ("result.json", "candidates.csv")

#: The largest whole-arm margin accepted (m): beyond the Gen3's reach no motion could keep it.
MAX_ARM_MARGIN = 10.0


def metres(text: str) -> float:
    """An argparse type: a finite distance in metres, 0 ≤ m ≤ ``MAX_ARM_MARGIN``."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected metres, got {text!r}") from None
    if not math.isfinite(v) or not 0.0 <= v <= MAX_ARM_MARGIN:
        raise argparse.ArgumentTypeError(
            f"expected a finite margin in metres from 0 to {MAX_ARM_MARGIN:g}, got {text!r}"
        )
    return v


metres.__name__ = "metres"


def add_parser(sub) -> None:
    p = add_command(sub, "plan", help="plan a scenario (default: the paper's Example 1)")
    p.add_argument("scenario", nargs="?", help="scenario file (.toml or .json)")
    p.add_argument(
        "--samples", type=count(1), help="(λ, λ*) pairs per polygon (default: the scenario's)"
    )
    p.add_argument("--seed", type=count(0), help="random seed (default: the scenario's)")
    p.add_argument(
        "--refine",
        nargs="?",
        const="lambda",
        choices=("lambda", "joint"),
        help="refine the optimal curve with scipy: λ (the default) or, with 'joint', its "
        "inner control points and λ together",
    )
    p.add_argument("--out", help="directory for result.json and candidates.csv")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--keep", type=count(1), default=1000, help="best pairs kept for clustering")
    p.add_argument(
        "--clusters",
        type=count(1),
        help="number of clusters at the cut (fewer than the 2 × KEEP clustered curves)",
    )
    p.add_argument(
        "--arm-clearance",
        type=metres,
        metavar="M",
        help="keep every link of the Kinova Gen3 at least M metres from the obstacles "
        "(proved, continuous over the motion; 0 rejects touching): the first pair candidate "
        "in OP_sum order whose arm motion keeps it is chosen",
    )
    p.add_argument(
        "--arm-candidates",
        type=count(1),
        metavar="N",
        help="with --arm-clearance: try at most N pair candidates (default all)",
    )
    add_tool_arguments(p, "with --arm-clearance: ", "the scenario file's")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument(
        "--time-budget",
        type=_seconds,
        metavar="S",
        help="anytime: the best certified result within about S seconds (the sweep's blocks "
        "that fit; for a route, the search and the fit; without it a route is the same "
        "for a given seed on any machine)",
    )
    add_arguments(p)
    p.set_defaults(func=run)


def _seconds(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not (math.isfinite(v) and v > 0):
        raise argparse.ArgumentTypeError(f"expected seconds > 0, got {text!r}")
    return v


def format_path(result) -> list[str]:
    """The segments of the planned path and the candidate family that won."""
    path = result.path
    if path is None:
        return []
    family = result.settings.get("family", "polygons")
    lines = [
        f"Path: {len(path)} segment(s), family {family!r}, length {path.length():.6g}"
        + (f", joins {'/'.join(path.continuity)}" if len(path) > 1 else "")
    ]
    lines.append(
        f"  {'#':>3s} {'from':>30s} {'to':>30s} {'λ1':>8s} {'λ2':>8s} {'λ3':>8s} {'length':>10s}"
    )
    for i, s in enumerate(path.segments):
        a, b = s.control_points[0], s.control_points[-1]
        lines.append(
            f"  {i:3d} {_point(a):>30s} {_point(b):>30s} {lam_text(s.shape)} {s.length():10.6g}"
        )
    lines.append("")
    return lines


def _point(p) -> str:
    return "(" + ", ".join(f"{v:.5g}" for v in p) + ")"


def format_plan(result, top: int = 10) -> str:
    """Tables in the manner of the paper's Table I (best pairs) and Tables II/IV/VI (CBC),
    and the path's segments with the family that won."""
    sc = result.scenario
    ran = what_ran(result)
    summary = sc.summary().split("\n")
    if ran is not None and sc.candidates == "auto":
        # A hand-over: the scenario is the one asked for, whose candidate count did not run.
        summary = [
            f"  candidates 'auto': {ran}" if ln.startswith("  candidate polygons:") else ln
            for ln in summary
        ]
    out = ["\n".join(summary), ""]
    c = result.candidates
    if c.rows:
        cand = np.flatnonzero(c.is_candidate)[:top]
        out.append(
            f"Best pair candidates (as the paper's Table I; {int(c.is_candidate.sum())} of the "
            f"{len(c.op_sum)} best valid pairs share a cluster)"
        )
        out.append(
            f"  {'R':5s} {'R*':5s} {'λ1':>8s} {'λ2':>8s} {'λ3':>8s} {'λ1*':>8s} {'λ2*':>8s} {'λ3*':>8s}"
            f" {'L(R)':>9s} {'L(R*)':>9s} {'OP(R)':>9s} {'OP(R*)':>9s} {'OP_sum':>9s}"
        )
        for i in cand:
            k = int(c.polygon[i])
            out.append(
                f"  {result.curve_name(k):5s} {result.curve_name(k, True):5s} {lam_text(c.shape[i])} "
                f"{lam_text(c.partner_shape[i])} {c.length[i]:9.4f} {c.partner_length[i]:9.4f} "
                f"{c.op[i]:9.4f} {c.partner_op[i]:9.4f} {c.op_sum[i]:9.4f}"
            )
        out.append("")
    cmp_ = result.comparison()
    if cmp_ is not None:
        out.append(
            f"Optimal path {cmp_.optimal.name} (polygon {cmp_.polygon + 1}) against the CBC "
            "(as the paper's Tables II/IV/VI)"
        )
        out.append(
            f"  {'curve':22s} {'λ1':>8s} {'λ2':>8s} {'λ3':>8s} {'length':>10s} {'OP':>10s} {'clearance':>10s}"
        )
        for r in cmp_.rows:
            out.append(
                f"  {r.label:22s} {lam_text(r.shape)} {r.length:10.4f} {r.op:10.4f} {r.clearance:10.4f}"
            )
        if not cmp_.cbc_valid:
            out.append("  (the CBC of this polygon violates the margin)")
        out.append("")
    out.extend(format_path(result))
    arm = result.settings.get("arm_clearance")
    if arm:
        tried = arm.get("attempts", [])
        verdict = (
            f"row {arm['chosen']} keeps it" if arm.get("chosen") is not None else "no row keeps it"
        )
        held = result.orientation()  # checked when the result was read
        holding = "" if held is None else f", {held.describe()}"
        out.append(
            f"Whole arm (margin {arm['margin'] * 1e3:.1f} mm{holding}): {verdict}, "
            f"{len(tried)} candidate(s) tried"
        )
        for a in tried:
            out.append(f"  row {a['row']}: {a['status']} — {a['reason']}")
        out.append("")
    family, asked = result.settings.get("family"), result.settings.get("candidates")
    if asked is not None:  # only when a family was resolved at plan time ("chord", "auto")
        out.append(
            f"candidate family: {family}" + (f" (asked for {asked!r})" if asked != family else "")
        )
    if ran is not None:
        out.append(f"what ran: {ran}")
    budget = result.settings.get("time_budget")
    if budget is not None and budget.get("partial"):
        out.append(
            f"time budget {budget['seconds']:g} s: the first {budget['partial']:,} samples of "
            f"block 1 of {budget['blocks_total']} evaluated (a whole block did not fit)"
        )
    elif budget is not None:
        out.append(
            f"time budget {budget['seconds']:g} s: {budget['blocks']} of {budget['blocks_total']} "
            f"blocks evaluated" + ("" if budget["complete"] else " (the rest did not fit)")
        )
    t = result.timings
    out.append(
        f"status: {result.status}"
        + (f" — {result.reason}" if result.reason else "")
        + f"   ({work_done(result)} in {t.get('total', 0):.2f} s)"
    )
    return "\n".join(out)


def _count(n: int, noun: str) -> str:
    return f"{n:,} {noun}" + ("" if n == 1 else "s")


def work_done(result) -> str:
    """What the plan evaluated, for its status line: the route's segments; the chord (one
    curve, certified); a budgeted sweep's curves of the blocks that completed, out of the
    sweep's total; a full sweep's curves."""
    s = result.settings
    family = s.get("family")
    if family in ROUTE_FAMILIES and result.path is not None:
        return f"{len(result.path)} segment(s)"
    if family == "chord":
        return "the chord: 1 curve"
    total = int(s.get("curves", 0))
    budget = s.get("time_budget")
    if budget is not None and "curves" in budget:
        done = int(budget["curves"])
        if done < total:
            return f"{_count(done, 'curve')} of {total:,} evaluated"
        return f"{_count(done, 'curve')} evaluated"
    return _count(total, "curve")


#: The route stage's constructions (``settings["family"]``): its result is segments, not a
#: sweep's curves.
ROUTE_FAMILIES = ("route", "straight", "via")


def what_ran(result) -> str | None:
    """For a plan of ``candidates = "auto"``: the family that produced the result with its
    count (curves swept, or the route's segments), then what was tried before it; None for
    any other plan."""
    s = result.settings
    family = s.get("family")
    if s.get("candidates") != "auto" or family is None:
        return None
    if family in ROUTE_FAMILIES:
        n = len(result.path) if result.path is not None else s.get("segments", 0)
        head = f"the route stage ({family!r}, {n} segment(s))"
    elif family == "chord":
        return "the chord (one certified segment)"
    else:
        budget = s.get("time_budget") or {}
        head = f"the {family!r} family ({_count(int(budget.get('curves', s.get('curves', 0))), 'curve')})"
    tried = ["the chord (blocked)"]
    if "free" in s:
        tried.append(f"'free' ({result.scenario.samples:,} polygons, no pair clears)")
    swept = s.get("swept")
    if swept and swept.get("family") not in (None, "free"):
        tried.append(f"{swept['family']!r} ({swept['curves']:,} curves, no valid pair)")
    return f"{head}, after {', '.join(tried[:-1])}{' and ' if len(tried) > 1 else ''}{tried[-1]}"


def run(args) -> int:
    if args.clusters is not None and args.clusters >= 2 * args.keep:
        raise UsageError(
            f"argument --clusters: {args.clusters} clusters of the at most 2 × {args.keep} "
            f"curves kept (--keep) would put every curve in a cluster of its own; use at most "
            f"{2 * args.keep - 1}"
        )
    # Checked before the work, so a plan is never computed only to be lost.
    out = None if args.out is None else check_out_dir(args.out, files=FILES)
    sc = Scenario.from_file(args.scenario) if args.scenario else paper(1)
    samples = sc.samples if args.samples is None else args.samples
    if args.arm_candidates is not None and args.arm_clearance is None:
        raise UsageError("argument --arm-candidates: needs --arm-clearance")
    if args.tool is not None and args.arm_clearance is None:
        raise UsageError("argument --tool: needs --arm-clearance")
    given, held = orientation_from(args)
    if given and args.arm_clearance is None:
        raise UsageError("argument --tool-axis: needs --arm-clearance")
    # What the options say overrides the scenario's tool and tool_orientation (cell_options).
    arm_options: dict = {}
    if args.arm_candidates is not None:
        arm_options["max_candidates"] = args.arm_candidates
    robot = tool_from(args)
    if robot is not None:
        arm_options["robot"] = robot
    if given:
        arm_options["orientation"] = held
    if args.time_budget is not None:  # the budget is the planning's, not the imports'
        from ..planning.preload import preload

        preload()
    bar = Progress("planning", not args.quiet, curves=2 * samples * len(sc.index_pairs()))
    with executor_from(args) as executor:
        try:
            result = plan(
                sc,
                time_budget=args.time_budget,
                samples=args.samples,
                seed=args.seed,
                refine=args.refine or False,
                progress=bar,
                keep=args.keep,
                clusters=args.clusters,
                executor=executor,
                threads=args.threads,
                arm_clearance=args.arm_clearance,
                arm_options=arm_options,
            )
        except RouteNotFound as exc:
            bar.close()
            print(f"opah: infeasible: {' '.join(str(exc).split())}", file=sys.stderr)
            return EXIT_INFEASIBLE
        finally:
            bar.close()
    if out is not None:
        result.write(out)  # both files, or neither: a failure keeps the previous ones
    if args.json:
        print(result.to_json(indent=1))
    else:
        print(format_plan(result))
        if out is not None:
            print(f"wrote {out / FILES[0]} and {out / FILES[1]}")
    return EXIT_OK if result.ok else EXIT_INFEASIBLE
