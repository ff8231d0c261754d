"""The paper's figure catalogue and the driver of ``opah figures``.

The generic figures live in :mod:`opah.plot`; this module knows which λ, polygons and figure
numbers the paper (Bulut, Robotica 2022) uses, plans its examples and writes every figure.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from .. import _atomic
from ..curve.bezier import Curve
from ..curve.surface import RuledSurface
from ..errors import OpahError
from ..planning import plan
from ..planning.result import as_result
from ..plot import (
    plot_basis,
    plot_candidates,
    plot_curvature_torsion,
    plot_dendrogram,
    plot_joint_profiles,
    plot_lengths,
    plot_paths,
    plot_shape_effect,
    plot_surface,
)
from ..style import tex_name as tex
from .datafiles import tables
from .examples import paper, polygon

__all__ = ["FORMATS", "PAPER_SURFACES", "figures_main", "paper_comparison"]

#: Output formats of :func:`figures_main`.
FORMATS = ("png", "svg", "pdf")

#: The λ of the paper's Figs. 15–20, per example: (curve, partner, λ, λ*) of the ruled
#: surface and (λ, λ*) of its developable variant (one λ changed), as printed in the captions
#: and the text of §5. The curves are on the polygon of row k of the example (r_k, r_{k+10}).
#: The developable pair keeps one curve of the pair and changes one λ of it, so the other
#: directrix is no longer the pair's partner: §5 gives Fig. 16's as (−1.2258, 0.2262,
#: 0.8449), r_4 with r_14's λ3, not Fig. 15's r_14 (−1.2134, 0.8085, 0.8449). Each figure
#: names its curves after what they are ("developable_curves"), e.g. r_4′ for that one.
PAPER_SURFACES = {
    1: {
        "figures": (15, 16),
        "curves": ("r_4", "r_14"),
        "ruled": ((-1.2258, 0.2262, 0.3796), (-1.2134, 0.8085, 0.8449)),
        "developable": ((-1.2258, 0.2262, 0.3796), (-1.2258, 0.2262, 0.8449)),
        "developable_curves": ("r_4", "r_4′ (λ3 changed)"),
    },
    2: {
        "figures": (17, 18),
        "curves": ("r_5", "r_15"),
        "ruled": ((-1.8709, -0.4930, 0.5965), (0.1952, 0.9432, -0.1963)),
        "developable": ((-1.8709, -0.4930, 0.5965), (0.1952, -0.4930, 0.5965)),
        "developable_curves": ("r_5", "r_5′ (λ1 changed)"),
    },
    3: {
        "figures": (19, 20),
        "curves": ("r_5", "r_15"),
        "ruled": ((-0.8945, 0.8769, 1.1209), (-1.7566, 1.7882, 1.1029)),
        "developable": ((-0.8945, 1.7882, 1.1029), (-1.7566, 1.7882, 1.1029)),
        "developable_curves": ("r_15′ (λ1 changed)", "r_15"),
    },
}

# The paper's figure numbers per example: joint profiles, paths, lengths.
_FIG_NUMBERS = {1: (6, 7, 8), 2: (9, 10, 11), 3: (12, 13, 14)}
_TABLE_OF_EXAMPLE = {1: "II", 2: "IV", 3: "VI"}


def paper_comparison(example: int) -> dict:
    """The λ rows of the paper's Table II, IV or VI (Example 1, 2 or 3), ready to plot.

    Returns:
        ``{"curve": "r_14", "polygon": (4, 3), "shapes": (k, 3), "labels": [...],
        "colors": [...], "lengths": paper's printed lengths (k,), "table": "II"}``; the last
        row is the CBC (λ = 0, black).
    """
    if example not in _TABLE_OF_EXAMPLE:
        raise OpahError(f"example: the paper has examples 1, 2 and 3, not {example!r}")
    name = _TABLE_OF_EXAMPLE[example]
    tab = tables()[name]
    rows = tab["rows"]
    curve = rows[0]["curve"]
    return {
        "table": name,
        "curve": curve,
        "polygon": polygon(tab["example"], curve),
        "shapes": np.array([r["shape"] for r in rows], dtype=float),
        "labels": [r["label"] for r in rows],
        "colors": [r["label"] if r["label"] != "CBC" else "k" for r in rows],
        "lengths": np.array([r["length"] for r in rows], dtype=float),
    }


# --- all figures of one example ------------------------------------------------------------


def figures_main(
    example: int = 1,
    out_dir="figures",
    fmt: str = "png",
    samples: int | None = None,
    seed: int | None = None,
    *,
    trajectories=None,
    result=None,
    dpi: int = 150,
    progress: Callable[[str], None] | None = None,
) -> list[Path]:
    """Writes every figure for one of the paper's examples (``opah figures``).

    Plans the example (``opah.plan(opah.examples.paper(example), samples, seed)``) and writes,
    into ``out_dir`` (created), as ``fmt``:

    - fig01_basis, fig02_shape_effect, fig03_curvature_torsion (the chosen polygon),
      fig04_candidates;
    - figNN_joint_profiles (Figs. 6/9/12), only when ``trajectories`` are given;
    - figNN_paths_paper / figNN_lengths_paper (Figs. 7/10/13, 8/11/14): the λ rows of the
      paper's Table II/IV/VI on the paper's polygon, lengths with the paper's as diamonds;
    - figNN_paths_plan / figNN_lengths_plan: the same for opah's own optimal path (optimal
      λ, its pair's λ, the refined λ if any, and the CBC);
    - dendrogram;
    - figNN_surface_paper / figNN_developable_paper (Figs. 15–20, the paper's λ) and
      figNN_surface_plan / figNN_developable_plan (the chosen pair and the best developable
      partner of the optimal curve; skipped when none clears the obstacles).

    Args:
        example: 1, 2 or 3.
        out_dir: the output directory.
        fmt: "png", "svg" or "pdf".
        samples, seed: passed to :func:`opah.plan` (None: the scenario's, 10,000 and 0).
        trajectories: the chosen pair's joint trajectories for the joint-profile figure:
            (trajectory, partner) (partner may be None), or a callable
            ``result -> (trajectory, partner)``; None skips that figure.
        result: a ready :class:`opah.PlanResult` of this example (then no planning).
        dpi: raster resolution for png.
        progress: called with each written file name.

    Returns:
        The written paths, in the order above.
    """
    if fmt not in FORMATS:
        raise OpahError(f"fmt: expected one of {FORMATS}, got {fmt!r}")
    if example not in _FIG_NUMBERS:
        raise OpahError(f"example: the paper has examples 1, 2 and 3, not {example!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res = plan(paper(example), samples=samples, seed=seed) if result is None else as_result(result)
    written: list[Path] = []

    def save(fig, stem):
        path = out / f"{stem}.{fmt}"
        with _atomic.atomic_path(path) as tmp:
            fig.savefig(tmp, format=fmt, dpi=dpi)
        written.append(path)
        if progress is not None:
            progress(str(path))

    f_joint, f_paths, f_len = _FIG_NUMBERS[example]
    polys = res.scenario.polygons()
    poly = polys[res.pair.polygon] if res.pair is not None else polys[0]
    save(plot_basis(), "fig01_basis")
    k_poly = res.pair.polygon if res.pair is not None else 0
    i, j = res.scenario.index_pairs()[k_poly]
    poly_name = (
        f"{k_poly + 1} of {len(polys)} (that of {tex(res.curve_name(k_poly))}): $P_0$ = start, "
        f"$P_1$ = waypoint {i + 1}, $P_2$ = waypoint {j + 1}, $P_3$ = goal"
    )
    save(plot_shape_effect(poly, name=poly_name), "fig02_shape_effect")
    save(plot_curvature_torsion(poly, name=poly_name), "fig03_curvature_torsion")
    save(plot_candidates(res), "fig04_candidates")
    pr = res.pair
    comp = res.comparison()
    names: tuple[str, str] = ("", "")
    if comp is not None:
        names = (str(comp.optimal.name), str(comp.pair.name))
    if trajectories is not None and pr is not None:
        tr = trajectories(res) if callable(trajectories) else trajectories
        if not isinstance(tr, (tuple, list)):
            tr = (tr, None)
        save(
            plot_joint_profiles(tr[0], tr[1] if len(tr) > 1 else None, names=names),
            f"fig{f_joint:02d}_joint_profiles",
        )
    cmp_ = paper_comparison(example)
    kw = {"labels": cmp_["labels"], "colors": cmp_["colors"], "name": cmp_["curve"]}
    save(plot_paths(cmp_["polygon"], cmp_["shapes"], **kw), f"fig{f_paths:02d}_paths_paper")
    save(
        plot_lengths(cmp_["polygon"], cmp_["shapes"], reference=cmp_["lengths"], **kw),
        f"fig{f_len:02d}_lengths_paper",
    )
    if comp is not None:
        # The comparison's rows; a refinement that did not improve is not drawn.
        improved = res.refinement is not None and res.refinement.improved
        rows = [r for r in comp.rows if r is not comp.refined or improved]
        shapes = [r.shape for r in rows]
        labels = [r.label for r in rows]
        colors = [*["r", "b", "g"][: len(shapes) - 1], "k"]
        kw = {"labels": labels, "name": names[0], "colors": colors}
        save(
            plot_paths(poly, shapes, obstacles=res.scenario.obstacles, **kw),
            f"fig{f_paths:02d}_paths_plan",
        )
        save(plot_lengths(poly, shapes, **kw), f"fig{f_len:02d}_lengths_plan")
    if res.linkage is not None and len(res.linkage):
        save(plot_dendrogram(res), "dendrogram")
    spec: dict = PAPER_SURFACES[example]
    f_ruled, f_dev = spec["figures"]
    pp = polygon(example, spec["curves"][0])
    for kind, fnum in (("ruled", f_ruled), ("developable", f_dev)):
        la, lb = spec[kind]
        s = RuledSurface(Curve(pp, la, domain="any"), Curve(pp, lb, domain="any"))
        stem = "surface" if kind == "ruled" else "developable"
        curves = spec["curves"] if kind == "ruled" else spec["developable_curves"]
        save(plot_surface(s, names=curves), f"fig{fnum:02d}_{stem}_paper")
    if pr is not None:
        save(plot_surface(res.surface(), names=names), f"fig{f_ruled:02d}_surface_plan")
        dev = res.developable_surface()
        if dev is not None:
            save(
                plot_surface(dev, names=(names[0], f"{names[0]}′ (one λ changed)")),
                f"fig{f_dev:02d}_developable_plan",
            )
    return written
