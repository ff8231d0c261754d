"""``opah sweep``: a Monte Carlo sweep of a scenario; prints the summary, optionally writes
one Parquet row per curve (``--out sweep.parquet``)."""

from __future__ import annotations

from ..engine import sweep
from ..paper.examples import paper
from ..scenario import Scenario
from .common import Progress, add_command, check_out_file
from .executor import add_arguments, executor_from


def add_parser(sub) -> None:
    p = add_command(
        sub, "sweep", help="sweep λ over a scenario: counts, metric summaries, Pareto front"
    )
    p.add_argument("scenario", nargs="?", help="scenario file (default: the paper's Example 1)")
    p.add_argument(
        "--samples", type=int, help="(λ, λ*) pairs per polygon (default: the scenario's)"
    )
    p.add_argument("--seed", type=int, help="random seed (default: the scenario's)")
    p.add_argument("--keep", type=int, default=100, help="best pairs by OP_sum kept")
    p.add_argument(
        "--out", help="Parquet file of every curve (polygon, sample, λ, clearance, metrics)"
    )
    p.add_argument(
        "--pareto",
        nargs="?",
        const="epsilon",
        default="epsilon",
        choices=("epsilon", "exact", "off"),
        help="the Pareto front on (O_J, O_κ, O_d, O_L): an ε-dominance archive (bounded), "
        "the exact front (grows with the sweep, ≲ 10^5 curves) or none",
    )
    p.add_argument(
        "--epsilon",
        type=float,
        default=1e-3,
        help="ε of the archive, relative to each objective's range over a pilot of the draws",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    add_arguments(p)
    p.set_defaults(func=run)


def run(args) -> int:
    if args.out is not None:
        check_out_file(args.out, suffixes=(".parquet",))
    sc = Scenario.from_file(args.scenario) if args.scenario else paper(1)
    if args.samples is not None:
        sc = sc.replace(samples=args.samples)
    curves = 2 * sc.samples * len(sc.index_pairs())
    bar = Progress("sweeping", not args.quiet, curves=curves)
    with executor_from(args) as executor:
        try:
            result = sweep(
                sc,
                seed=args.seed,
                executor=executor,
                threads=args.threads,
                progress=bar,
                keep=args.keep,
                out=args.out,
                reducers=(
                    "counts",
                    "summary",
                    "best",
                    *(() if args.pareto == "off" else ("pareto",)),
                ),
                pareto="epsilon" if args.pareto == "off" else args.pareto,
                epsilon=args.epsilon,
            )
        finally:
            bar.close()
    print(result.format())
    if args.out:
        print(f"wrote {args.out} ({result.curves:,} rows)")
    return 0
