"""``opah surface``: the ruled (or developable) surface of a plan result."""

from __future__ import annotations

from ..curve.surface import surface_summary
from ..errors import OpahError
from ..mesh_io import FORMATS
from ..planning import PlanResult
from .common import EXIT_INFEASIBLE, add_command, check_out_file, lam_text


def add_parser(sub) -> None:
    p = add_command(sub, "surface", help="the ruled (or developable) surface of a plan result")
    p.add_argument("result", help="result.json written by opah plan --out")
    p.add_argument("--developable", action="store_true", help="the best developable partner")
    p.add_argument("--out", help="mesh file (.obj, .stl or .ply)")
    p.set_defaults(func=run)


def run(args) -> int:
    if args.out:
        check_out_file(args.out, suffixes=FORMATS)
    result = PlanResult.from_json(args.result)
    if not result.ok:
        raise OpahError(f"{args.result}: the plan is {result.status}: {result.reason}")
    surf = result.developable_surface() if args.developable else result.surface()
    if surf is None:
        print("no developable partner of the optimal curve clears the obstacles")
        return EXIT_INFEASIBLE
    s = surface_summary(surf)
    kind = "developable partner (one λ changed)" if args.developable else "chosen pair"
    print(
        f"robot-pose ruled surface of the {kind}: λ_A = {lam_text(s['shape_a'])}, λ_B = {lam_text(s['shape_b'])}"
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
