"""``opah plan``: plan a scenario file (default: the paper's Example 1) and print the tables."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..paper.examples import paper
from ..planner import plan
from ..scenario import Scenario
from .common import Progress, add_command, lam_text
from .executor import add_arguments, executor_from


def add_parser(sub) -> None:
    p = add_command(sub, "plan", help="plan a scenario (default: the paper's Example 1)")
    p.add_argument("scenario", nargs="?", help="scenario file (.toml or .json)")
    p.add_argument(
        "--samples", type=int, help="(λ, λ*) pairs per polygon (default: the scenario's)"
    )
    p.add_argument("--seed", type=int, help="random seed (default: the scenario's)")
    p.add_argument("--refine", action="store_true", help="refine λ continuously with scipy")
    p.add_argument("--out", help="directory for result.json and candidates.csv")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--keep", type=int, default=1000, help="best pairs kept for clustering")
    p.add_argument("--clusters", type=int, help="number of clusters at the cut")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_arguments(p)
    p.set_defaults(func=run)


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
                f"  {result.curve_name(k):5s} {result.curve_name(k, True):5s} {lam_text(c['shape'][i])} "
                f"{lam_text(c['partner_shape'][i])} {c['length'][i]:9.4f} {c['partner_length'][i]:9.4f} "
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
            out.append(f"  {label:22s} {lam_text(lam)} {length:10.4f} {op:10.4f} {cl:10.4f}")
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


def run(args) -> int:
    sc = Scenario.from_file(args.scenario) if args.scenario else paper(1)
    samples = sc.samples if args.samples is None else args.samples
    bar = Progress("planning", not args.quiet, curves=2 * samples * len(sc.index_pairs()))
    with executor_from(args) as executor:
        try:
            result = plan(
                sc,
                samples=args.samples,
                seed=args.seed,
                refine=args.refine,
                progress=bar,
                keep=args.keep,
                clusters=args.clusters,
                executor=executor,
                threads=args.threads,
            )
        finally:
            bar.close()
    if args.out:
        result.write(args.out)  # result.json and candidates.csv, both complete or neither
    if args.json:
        print(result.to_json(indent=1))
    else:
        print(format_plan(result))
        if args.out:
            print(f"wrote {Path(args.out) / 'result.json'} and {Path(args.out) / 'candidates.csv'}")
    return 0 if result.ok else 2
