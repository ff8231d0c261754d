"""Figures of single curves: basis (Fig. 1), shape effect (Fig. 2), curvature and torsion
(Fig. 3), one polygon's paths for several λ (Figs. 7, 10, 13) and their lengths (Figs. 8, 11, 14).
"""

from __future__ import annotations

import numpy as np

from ..curve.bezier import Curve, basis
from ..errors import ArrayShapeError
from ..style import tex_name as tex
from ._base import (
    LINESTYLES,
    as_colors,
    as_labels,
    as_shapes,
    axes3d,
    draw_obstacles,
    equal_3d,
    lam_label,
    new_figure,
    t_grid,
    xyz_labels,
)

#: The three λ sets of the paper's Fig. 1 (solid, dashed, dotted lines there).
PAPER_FIG1_SHAPES = ((-1.5, 1.0, -0.8), (-1.0, -0.5, 1.5), (0.7, 1.5, 2.5))

# --- Figs. 1–3: the curve ------------------------------------------------------------------


def plot_basis(shapes=PAPER_FIG1_SHAPES, n: int = 201, *, classical: bool = False):
    """Fig. 1: the four basis functions b0..b3 (paper Eq. 1) for each λ in ``shapes``.

    Args:
        shapes: (k, 3) λ sets; default the three of the paper's Fig. 1 (solid, dashed,
            dotted there and here).
        n: samples of t on [0, 1].
        classical: also draw the Bernstein cubics (λ = 0) in grey.

    Returns:
        The Figure; ``ax.lines[4 j + i]`` (gid ``"b{i}:{j}"``) is b_i for the j-th λ, with
        ydata = :func:`opah.basis` (t, λ)[:, i].
    """
    lams = as_shapes(shapes)
    t = t_grid(n)
    fig = new_figure((7.0, 4.6))
    ax = fig.add_subplot()
    for j, lam in enumerate(lams):
        b = basis(t, lam)
        ls = LINESTYLES[j % len(LINESTYLES)]
        for i in range(4):
            (line,) = ax.plot(
                t,
                b[:, i],
                color=f"C{i}",
                linestyle=ls,
                label=f"$b_{i}$" if j == 0 else None,
            )
            line.set_gid(f"b{i}:{j}")
    for j, lam in enumerate(lams):  # legend entries for the line styles, after the data
        ax.plot(
            [], [], color="0.3", linestyle=LINESTYLES[j % len(LINESTYLES)], label=lam_label(lam)
        )
    if classical:
        b = basis(t, (0.0, 0.0, 0.0))
        for i in range(4):
            ax.plot(t, b[:, i], color="0.7", lw=0.8, label="λ = 0 (Bernstein)" if i == 0 else None)
    ax.axhline(0.0, color="0.8", lw=0.6, zorder=0)
    ax.set_xlabel("t")
    ax.set_ylabel("$b_i(t)$")
    ax.set_title("Basis functions with three shape parameters (Fig. 1)")
    ax.legend(fontsize="small", ncol=2)
    return fig


def _default_effect_shapes() -> np.ndarray:
    return np.array(
        [
            (0.0, 0.0, 0.0),
            (-1.5, 0.0, 0.0),
            (0.9, 0.0, 0.0),
            (0.0, -0.9, 0.0),
            (0.0, 1.9, 0.0),
            (0.0, 0.0, -0.9),
            (0.0, 0.0, 2.9),
        ]
    )


def _polygon_title(base: str, name: str | None) -> str:
    return base if not name else f"{base}\npolygon: {name}"


def plot_shape_effect(control_points, shapes=None, n: int = 201, *, labels=None, name=None):
    """Fig. 2: one control polygon P0..P3 under several λ (the local effect of each λ_k).

    Args:
        control_points: (4, 3) or (4, 2).
        shapes: (k, 3); default the CBC and each λ_k alone moved to either end of the box.
        n: samples of t.
        labels: k legend labels (default the λ).
        name: the polygon's name for the title (e.g. "r_5: P1 = waypoint 3, P2 = waypoint 8");
            default its control points.

    Returns:
        The Figure; its curve lines (``ax.lines[1:]``, after the polygon) hold
        Curve(P, λ).evaluate(t) (3-D: ``line.get_data_3d()``).
    """
    lams = _default_effect_shapes() if shapes is None else as_shapes(shapes)
    t = t_grid(n)
    curves = [Curve(control_points, lam, domain="any") for lam in lams]
    p = curves[0].control_points
    labels = as_labels(labels, len(lams), [lam_label(lam) for lam in lams])
    fig = new_figure((7.0, 5.6))
    three = p.shape[1] == 3
    ax = axes3d(fig) if three else fig.add_subplot()
    ax.plot(*p.T, "o--", color="0.5", lw=1, label="control polygon")
    pts = [p]
    for k, (c, lab) in enumerate(zip(curves, labels, strict=True)):
        r = c.evaluate(t)
        pts.append(r)
        style = {"color": "k", "lw": 2.2} if not np.any(lams[k]) else {"color": f"C{k % 10}"}
        (line,) = ax.plot(*r.T, label=lab + (" (CBC)" if not np.any(lams[k]) else ""), **style)
        line.set_gid(f"curve:{k}")
    if three:
        equal_3d(ax, np.vstack(pts))
        xyz_labels(ax)
        _point_labels_3d(ax, p)
    else:
        for i, q in enumerate(p):
            ax.text(*q, f"  $P_{i}$")
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    ax.set_title(
        _polygon_title(
            "Effect of the shape parameters on one polygon (Fig. 2)", name or _points(p)
        ),
        fontsize="medium",
    )
    ax.legend(fontsize="x-small", loc="upper left")
    return fig


def _point_labels_3d(ax, p):
    """Labels P_i beside the control points, on the side facing the middle of the figure: a
    point at the right edge of the box (P3 usually is) sits by the z axis, whose tick labels
    a label to its right would print over."""
    from mpl_toolkits.mplot3d import proj3d

    x, _, _ = proj3d.proj_transform(*p.T, ax.get_proj())
    mid = 0.5 * (float(np.min(x)) + float(np.max(x)))
    for i, (q, xi) in enumerate(zip(p, x, strict=True)):
        if xi > mid:
            ax.text(*q, f"$P_{i}$  ", ha="right", va="bottom")
        else:
            ax.text(*q, f"  $P_{i}$")


def _points(p) -> str:
    return ", ".join(
        f"$P_{i}$ = (" + ", ".join(f"{v:.4g}" for v in q) + ")" for i, q in enumerate(p)
    )


def plot_curvature_torsion(control_points, shapes=None, n: int = 401, *, labels=None, name=None):
    """Fig. 3: curvature κ(t) (Eq. 3) and torsion τ(t) (Eq. 4) for several λ.

    Args:
        control_points: (4, 3) (torsion is 0 for planar input).
        shapes: (k, 3); default the CBC and the three λ of Fig. 1.
        n: samples of t.
        name: the polygon's name for the title; default its control points.

    Returns:
        The Figure with two axes: ``axes[0].lines[j]`` holds Curve(P, λ_j).curvature(t),
        ``axes[1].lines[j]`` its torsion(t) (1/length units).
    """
    lams = np.vstack([np.zeros(3), PAPER_FIG1_SHAPES]) if shapes is None else as_shapes(shapes)
    t = t_grid(n)
    labels = as_labels(labels, len(lams), [lam_label(lam) for lam in lams])
    fig = new_figure((7.0, 6.0))
    ax_k, ax_t = fig.subplots(2, 1, sharex=True)
    for k, (lam, lab) in enumerate(zip(lams, labels, strict=True)):
        c = Curve(control_points, lam, domain="any")
        color = "k" if not np.any(lam) else f"C{k % 10}"
        lab = lab + (" (CBC)" if not np.any(lam) else "")
        ax_k.plot(t, c.curvature(t), color=color, label=lab, gid=f"curvature:{k}")
        ax_t.plot(t, c.torsion(t), color=color, label=lab, gid=f"torsion:{k}")
    ax_k.set_ylabel("curvature κ(t)")
    ax_t.set_ylabel("torsion τ(t)")
    ax_t.set_xlabel("t")
    ax_t.axhline(0.0, color="0.8", lw=0.6, zorder=0)
    p = np.asarray(control_points, dtype=float)
    ax_k.set_title(
        _polygon_title(
            "Curvature and torsion for several shape parameters (Fig. 3)", name or _points(p)
        ),
        fontsize="medium",
    )
    ax_k.legend(fontsize="x-small")
    return fig


def plot_paths(
    control_points,
    shapes,
    *,
    labels=None,
    colors=None,
    name: str | None = None,
    obstacles=None,
    n: int = 201,
    views=((25, -60), (90, -90), (0, -90)),
    title: str | None = None,
):
    """Figs. 7, 10, 13: one polygon's path for several λ against the CBC, from several views.

    Args:
        control_points: (4, 3) the optimal path's polygon.
        shapes: (k, 3) λ rows (e.g. :func:`paper_comparison`'s, the paper's Table II/IV/VI);
            a row λ = 0 is the CBC and is drawn black.
        labels, colors: per row (default the λ and the colour cycle; colour names "red",
            "CBC" etc. as in the paper's tables are accepted).
        name: the curve's name (e.g. "r_14") for the title.
        obstacles: an optional Scene drawn as well.
        views: (elev, azim) of each 3-D panel (perspective, top, front by default).

    Returns:
        The Figure; in every panel ``ax.lines[j]`` (for the j-th λ) holds
        Curve(P, λ_j).evaluate(t) (``get_data_3d()``).
    """
    lams = as_shapes(shapes)
    t = t_grid(n)
    labels = as_labels(labels, len(lams), [lam_label(lam) for lam in lams])
    cols = as_colors(colors, len(lams))
    cols = ["k" if not np.any(lam) else c for lam, c in zip(lams, cols, strict=True)]
    curves = [Curve(control_points, lam, domain="any") for lam in lams]
    pts = [c.evaluate(t) for c in curves]
    p = curves[0].control_points
    views = list(views)
    fig = new_figure((5.0 * len(views), 5.4))
    for v, (elev, azim) in enumerate(views):
        ax = axes3d(fig, 1, len(views), v + 1)
        for j, (r, lam, lab, col) in enumerate(zip(pts, lams, labels, cols, strict=True)):
            full = f"{tex(lab)}: {lam_label(lam)}" if lab != lam_label(lam) else lab
            ax.plot(
                *r.T,
                color=col,
                lw=2.2 if col == "k" else 1.5,
                label=full if v == 0 else None,
                gid=f"path:{j}",
            )
        extent = [*pts, p]
        ax.plot(*p.T, "o:", color="0.6", lw=0.8, ms=3)
        if obstacles is not None:
            extent += draw_obstacles(ax, obstacles, label=v == 0)
        equal_3d(ax, np.vstack(extent))
        xyz_labels(ax)
        ax.view_init(elev=elev, azim=azim)
        if abs(elev) == 90 or elev == 0:  # an axis seen edge-on: its ticks would pile up
            ax.set_proj_type("ortho")
            edge_on = ax.zaxis if abs(elev) == 90 else (ax.yaxis if azim % 180 else ax.xaxis)
            edge_on.set_ticklabels([])
            edge_on.label.set_visible(False)
    what = f"The optimal path {tex(name)}" if name else "The path"
    k = sum(1 for lam in lams if np.any(lam))
    cbc = " and the CBC (black)" if k < len(lams) else ""
    fig.suptitle(title or f"{what} for {k} shape parameter{'s' if k != 1 else ''} λ{cbc}")
    fig.legend(fontsize="x-small", loc="lower center", ncol=min(3, len(lams)))
    return fig


def plot_lengths(
    control_points,
    shapes,
    *,
    labels=None,
    colors=None,
    name: str | None = None,
    reference=None,
    title: str | None = None,
):
    """Figs. 8, 11, 14: the lengths L = ∫‖r'‖ dt of one polygon's path for several λ (bars).

    Args:
        control_points: (4, 3).
        shapes: (k, 3); a row λ = 0 (the CBC) is black.
        labels, colors: per row, as in :func:`plot_paths`.
        reference: optional (k,) lengths to mark (e.g. the paper's printed ones), drawn as
            white diamonds on the bars.

    Returns:
        The Figure; ``ax.patches[j].get_height()`` is Curve(P, λ_j).length().
    """
    lams = as_shapes(shapes)
    labels = as_labels(labels, len(lams), [lam_label(lam) for lam in lams])
    cols = as_colors(colors, len(lams))
    cols = ["k" if not np.any(lam) else c for lam, c in zip(lams, cols, strict=True)]
    lengths = np.array([Curve(control_points, lam, domain="any").length() for lam in lams])
    fig = new_figure((max(6.0, 1.1 * len(lams) + 2), 4.6))
    ax = fig.add_subplot()
    x = np.arange(len(lams))
    bars = ax.bar(x, lengths, color=cols, edgecolor="0.2", gid="lengths")
    for b, v in zip(bars, lengths, strict=True):
        ax.annotate(
            f"{v:.4f}",
            (b.get_x() + b.get_width() / 2, v),
            ha="center",
            va="bottom",
            fontsize="x-small",
            xytext=(0, 2),
            textcoords="offset points",
        )
    if reference is not None:
        ref = np.asarray(reference, dtype=float)
        if ref.shape != lengths.shape:
            raise ArrayShapeError(f"reference: expected shape {lengths.shape}, got {ref.shape}")
        ax.plot(x, ref, "D", mfc="w", mec="k", ms=5, ls="none", label="paper")
        ax.legend(fontsize="small", loc="lower right")
    # Long labels on two lines, each part's curve name as mathtext (no raw "r_12").
    ax.set_xticks(x, [",\n".join(tex(part) for part in lab.split(", ")) for lab in labels])
    ax.tick_params(axis="x", labelsize="x-small")
    # Bars encode magnitude: from 0 (the differences are in the printed values).
    ax.set_ylim(0.0, 1.12 * float(lengths.max()))
    ax.set_ylabel("path length L")
    what = f"the optimal path {tex(name)}" if name else "the path"
    ax.set_title(title or f"Lengths of {what} for several λ and the CBC (black)")
    return fig
