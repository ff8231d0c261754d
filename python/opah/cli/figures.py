"""``opah figures``: draw the paper's figures for one of its examples."""

from __future__ import annotations

from .common import add_command, check_out_dir, count, trajectories_or_none


def add_parser(sub) -> None:
    p = add_command(sub, "figures", help="draw the paper's figures for one of its examples")
    p.add_argument("--example", type=int, default=1, choices=(1, 2, 3))
    p.add_argument("--out", default="figures", help="directory for the figure files")
    p.add_argument("--format", default="png", choices=("png", "svg", "pdf"))
    p.add_argument("--samples", type=count(1), help="(λ, λ*) pairs per polygon for the plan")
    p.add_argument("--seed", type=count(0))
    p.set_defaults(func=run)


def run(args) -> int:
    from ..paper.figures import figures_main  # the plot stack: only when drawing

    check_out_dir(args.out)
    paths = figures_main(
        args.example,
        args.out,
        args.format,
        samples=args.samples,
        seed=args.seed,
        trajectories=trajectories_or_none,
    )
    for path in paths:
        print(path)
    return 0
