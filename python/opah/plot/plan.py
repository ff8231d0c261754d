"""Figures of a plan: the candidate curves among the obstacles (Fig. 4) and the dendrogram of
the planner's clustering.
"""

from __future__ import annotations

import numpy as np
from scipy.cluster import hierarchy

from ..curve.bezier import Curve
from ..errors import OpahError
from ..planning.free_family import candidate_polygons, cbc_polygons
from ..planning.result import as_result
from ..style import tex_name as tex
from ._base import axes3d, draw_obstacles, equal_3d, new_figure, t_grid, xyz_labels

# --- Fig. 4 and the planner ----------------------------------------------------------------


def plot_candidates(result, *, max_pairs: int = 60, n: int = 101, elev=22, azim=-60):
    """Fig. 4: the candidate curves among the obstacles (3-D).

    Draws the obstacles, every polygon's CBC (thin, dashed, in its polygon's colour), up to
    ``max_pairs`` of the best kept pairs that are pair candidates (thin, both curves), and
    the chosen pair (thick; the optimal curve solid, its partner dashed) with the paper's
    names r_k.

    Args:
        result: an :class:`opah.PlanResult`.
        max_pairs: at most this many candidate pairs (by OP_sum) are drawn.
        n: samples of t per curve.

    Returns:
        The Figure. Lines carry gids: ``"cbc:k"``, ``"candidate:i"`` / ``"candidate*:i"``
        (row i of ``result.candidates``), ``"optimal"`` and ``"partner"``; for a route-stage
        result, ``"route"`` (its whole path).
    """
    res = as_result(result)
    sc = res.scenario
    polys = cbc_polygons(res)
    t = t_grid(n)
    fig = new_figure((8.0, 6.4))
    ax = axes3d(fig)
    extent = draw_obstacles(ax, sc.obstacles)
    m = len(polys)
    for k, p in enumerate(polys):
        r = Curve(p, (0.0, 0.0, 0.0), domain="any").evaluate(t)
        (line,) = ax.plot(
            *r.T,
            color=f"C{k % 10}",
            lw=0.8,
            ls="--",
            label=f"CBC {tex(res.curve_name(k))}" if m <= 12 else None,
        )
        line.set_gid(f"cbc:{k}")
        extent.append(r)
    c = res.candidates
    if c.rows:
        own = candidate_polygons(res)  # each row's polygon
        rows = np.flatnonzero(c["is_candidate"])[: int(max_pairs)]
        for i in rows:
            k = int(c["polygon"][i])
            for key, tag in (("shape", "candidate"), ("partner_shape", "candidate*")):
                r = Curve(own[i], c[key][i], domain="any").evaluate(t)
                (line,) = ax.plot(*r.T, color=f"C{k % 10}", lw=0.5, alpha=0.45)
                line.set_gid(f"{tag}:{i}")
    cmp_ = res.comparison()
    if res.pair is not None and cmp_ is not None:
        pr = res.pair
        for curve, gid, style, row in (
            (pr.best, "optimal", {"color": "r", "lw": 2.6}, cmp_.optimal),
            (pr.other, "partner", {"color": "b", "lw": 2.0, "ls": "--"}, cmp_.pair),
        ):
            name = tex(str(row.name))
            r = curve.evaluate(t)
            (line,) = ax.plot(*r.T, label=f"{name} ({gid})", **style)
            line.set_gid(gid)
    elif res.path is not None:  # a route: one line over its segments
        r = res.path.evaluate(np.linspace(0.0, 1.0, max(int(n), 50 * len(res.path))))
        (line,) = ax.plot(*r.T, color="r", lw=2.6, label=f"route ({len(res.path)} segment(s))")
        line.set_gid("route")
        extent.append(r)
    ends = np.vstack([sc.start, sc.goal])
    ax.scatter(*ends.T, c=["g", "r"], s=50, marker="D", depthshade=False)
    ax.text(*sc.start, "  start")
    ax.text(*sc.goal, "  goal")
    equal_3d(ax, np.vstack([*extent, ends]))
    xyz_labels(ax)
    ax.view_init(elev=elev, azim=azim)
    ax.set_title(f"Candidate paths among the obstacles (Fig. 4) — {sc.name or 'scenario'}")
    ax.legend(fontsize="x-small", loc="upper left", ncol=2)
    return fig


def plot_dendrogram(result, *, truncate: int | None = None, cut: bool = True):
    """The dendrogram of the planner's hierarchical clustering (scipy's, truncated).

    Args:
        result: an :class:`opah.PlanResult` with a linkage (status "ok" or clustered).
        truncate: show ``truncate`` leaves (scipy ``truncate_mode="lastp"``); default the
            number of clusters at the cut (each leaf is then one cluster), or 30.
        cut: draw the cut that gave the clusters (dashed) between the merge heights.

    Returns:
        The Figure; the U-shaped lines are scipy's ``dendrogram(result.linkage, ...)``
        (icoord, dcoord), the heights are the linkage distances.
    """
    res = as_result(result)
    if res.linkage is None or len(res.linkage) == 0:
        raise OpahError(f"result: no clustering to draw (the plan is {res.status})")
    z = np.asarray(res.linkage, dtype=float)
    fig = new_figure((9.0, 4.8))
    ax = fig.add_subplot()
    k = None
    c = res.candidates
    if len(c.get("cluster", [])):
        k = len(np.unique(np.concatenate([c.cluster, c.partner_cluster])))
    if truncate is None:
        truncate = k if k is not None and 2 <= k <= 80 else 30
    p = max(2, min(int(truncate), len(z) + 1))
    threshold = None
    if cut and k is not None and 1 < k <= len(z):
        heights = np.sort(z[:, 2])
        threshold = 0.5 * (heights[-k] + heights[-k + 1])
    hierarchy.dendrogram(
        z,
        ax=ax,
        truncate_mode="lastp",
        p=p,
        color_threshold=threshold if threshold is not None else 0.7 * float(z[:, 2].max()),
        above_threshold_color="0.4",
        show_contracted=True,
        leaf_font_size=7,
    )
    if threshold is not None:
        ax.axhline(threshold, color="r", ls="--", lw=1, label=f"cut: {k} clusters")
        ax.legend(fontsize="small")
    n = (len(z) + 1) // 2
    ax.set_xlabel(f"curves ({p} leaves; (n) = number of curves under a leaf)")
    ax.set_ylabel("linkage distance")
    ax.set_title(
        f"Hierarchical clustering of the {2 * n} curves of the {n} best pairs "
        f"({res.settings.get('method', 'ward')})"
    )
    return fig
