"""The paper's figures drawn from opah's own numbers (matplotlib; install ``opah[plot]``).

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot: it is
attached to an Agg canvas of its own, so importing or calling this module never changes the
global backend or pyplot's figure list (no window opens, nothing leaks between figures). Save
with ``fig.savefig("name.png")``; in Jupyter a returned figure displays as usual.

The figures (the paper's numbering, Bulut, Robotica 2022):

====================================  ========================================================
:func:`plot_basis`                    Fig. 1: b0..b3 (Eq. 1) for several λ
:func:`plot_shape_effect`             Fig. 2: one control polygon under several λ
:func:`plot_curvature_torsion`        Fig. 3: κ(t) and τ(t) (Eqs. 3, 4) for several λ
:func:`plot_candidates`               Fig. 4: the candidate curves among the obstacles, 3-D
:func:`plot_joint_profiles`           Figs. 6, 9, 12: q, q̇, q̈ of the chosen pair's two paths
:func:`plot_paths`                    Figs. 7, 10, 13: the optimal path for several λ vs. CBC
:func:`plot_lengths`                  Figs. 8, 11, 14: their lengths (bars), CBC in black
:func:`plot_dendrogram`               the hierarchical clustering of the kept curves
:func:`plot_surface`                  Figs. 15–20: a robot-pose ruled surface and Δ(t)
====================================  ========================================================

:func:`figures_main` writes all of them for one of the paper's examples (``opah figures``).
Coordinates are in scenario units (the paper's are unitless), t ∈ [0, 1] is the curve
parameter, joint angles are in rad and time in s.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from .curve import Curve, basis
from .errors import ArrayShapeError, OpahError

__all__ = [
    "FORMATS",
    "PAPER_FIG1_SHAPES",
    "PAPER_SURFACES",
    "figures_main",
    "obstacle_geometry",
    "paper_comparison",
    "plot_basis",
    "plot_candidates",
    "plot_curvature_torsion",
    "plot_dendrogram",
    "plot_joint_profiles",
    "plot_lengths",
    "plot_paths",
    "plot_shape_effect",
    "plot_surface",
]

#: Output formats of :func:`figures_main`.
FORMATS = ("png", "svg", "pdf")

#: The three λ sets of the paper's Fig. 1 (solid, dashed, dotted lines there).
PAPER_FIG1_SHAPES = ((-1.5, 1.0, -0.8), (-1.0, -0.5, 1.5), (0.7, 1.5, 2.5))

#: The λ of the paper's Figs. 15–20, per example: (curve, partner, λ, λ*) of the ruled
#: surface and (λ, λ*) of its developable variant (one λ changed), as printed in the captions
#: and the text of §5. The curves are on the polygon of row k of the example (r_k, r_{k+10}).
PAPER_SURFACES = {
    1: {
        "figures": (15, 16),
        "curves": ("r_4", "r_14"),
        "ruled": ((-1.2258, 0.2262, 0.3796), (-1.2134, 0.8085, 0.8449)),
        "developable": ((-1.2258, 0.2262, 0.3796), (-1.2258, 0.2262, 0.8449)),
    },
    2: {
        "figures": (17, 18),
        "curves": ("r_5", "r_15"),
        "ruled": ((-1.8709, -0.4930, 0.5965), (0.1952, 0.9432, -0.1963)),
        "developable": ((-1.8709, -0.4930, 0.5965), (0.1952, -0.4930, 0.5965)),
    },
    3: {
        "figures": (19, 20),
        "curves": ("r_5", "r_15"),
        "ruled": ((-0.8945, 0.8769, 1.1209), (-1.7566, 1.7882, 1.1029)),
        "developable": ((-0.8945, 1.7882, 1.1029), (-1.7566, 1.7882, 1.1029)),
    },
}

# The paper's figure numbers per example: joint profiles, paths, lengths.
_FIG_NUMBERS = {1: (6, 7, 8), 2: (9, 10, 11), 3: (12, 13, 14)}
_TABLE_OF_EXAMPLE = {1: "II", 2: "IV", 3: "VI"}
_NAMED_COLORS = {
    "magenta": "m",
    "red": "r",
    "blue": "b",
    "cyan": "c",
    "green": "g",
    "CBC": "k",
}
_LINESTYLES = ("-", "--", ":", "-.")


# --- matplotlib without global state --------------------------------------------------------


def _figure(figsize=(6.4, 4.8)):
    """A Figure on its own Agg canvas: no pyplot, no global backend switch."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - matplotlib is the optional "plot" extra
        raise OpahError("opah.plot needs matplotlib (pip install 'opah[plot]')") from None
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _axes3d(fig, *args, **kw):
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the "3d" projection)

    return fig.add_subplot(*args, projection="3d", **kw)


def _tex(name: str) -> str:
    """r_14 -> mathtext $r_{14}$ (the paper's curve names); other text is kept."""
    m = re.match(r"^r_(\d+)(.*)$", name)
    return f"$r_{{{m.group(1)}}}${m.group(2)}" if m else name


def _lam_label(shape) -> str:
    return "λ = (" + ", ".join(f"{float(v):.4g}" for v in shape) + ")"


def _shapes(shapes, name="shapes") -> np.ndarray:
    try:
        arr = np.asarray(shapes, dtype=float)
    except (TypeError, ValueError):
        raise OpahError(f"{name}: expected a sequence of λ = (λ1, λ2, λ3)") from None
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != 3 or len(arr) == 0:
        raise ArrayShapeError(f"{name}: expected shape (n, 3) with n ≥ 1, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise OpahError(f"{name}: every λ must be finite")
    return arr


def _ts(n: int, name: str = "n") -> np.ndarray:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise OpahError(f"{name}: expected an integer ≥ 2, got {n!r}")
    return np.linspace(0.0, 1.0, int(n))


def _labels(labels, n: int, default: Sequence[str], name="labels") -> list[str]:
    if labels is None:
        return list(default)
    labels = [str(v) for v in labels]
    if len(labels) != n:
        raise OpahError(f"{name}: expected {n} labels, got {len(labels)}")
    return labels


def _colors(colors, n: int) -> list:
    if colors is None:
        return [f"C{i % 10}" for i in range(n)]
    colors = [_NAMED_COLORS.get(c, c) for c in colors]
    if len(colors) != n:
        raise OpahError(f"colors: expected {n} colours, got {len(colors)}")
    return colors


def _equal_3d(ax, pts: np.ndarray):
    """Equal scale on the three axes around the points (n, 3)."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-12)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))


def _xyz_labels(ax):
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


# --- obstacles as drawable geometry (shared with opah.report) -------------------------------


def _uv_sphere(center, radius, n=12):
    u = np.linspace(0, 2 * np.pi, 2 * n + 1)[:-1]
    w = np.linspace(0, np.pi, n + 1)
    uu, ww = np.meshgrid(u, w)
    pts = np.stack([np.cos(uu) * np.sin(ww), np.sin(uu) * np.sin(ww), np.cos(ww)], axis=-1).reshape(
        -1, 3
    )
    m = len(u)
    faces = []
    for i in range(n):
        for j in range(m):
            a, b = i * m + j, i * m + (j + 1) % m
            c, d = a + m, b + m
            faces += [(a, c, d), (a, d, b)]
    return np.asarray(center) + radius * pts, np.asarray(faces, dtype=np.int64)


def _capsule(a, b, radius, n=12):
    """A capsule as a sphere whose two hemispheres are moved to the segment ends."""
    v, f = _uv_sphere((0, 0, 0), radius, n)
    axis = np.asarray(b, float) - np.asarray(a, float)
    length = float(np.linalg.norm(axis))
    z = axis / length if length > 0 else np.array([0.0, 0.0, 1.0])
    x = np.cross(z, [1.0, 0.0, 0.0])
    if np.linalg.norm(x) < 1e-6:
        x = np.cross(z, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    rot = np.stack([x, y, z], axis=1)
    v = v @ rot.T  # sphere's local z is the capsule's axis
    top = v @ z >= 0
    v = v + np.where(top[:, None], np.asarray(b, float), np.asarray(a, float))
    return v, f


def _box(center, half, rotation):
    s = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
    v = np.asarray(center) + (s * np.asarray(half)) @ np.asarray(rotation).T
    # Corners indexed by bits (x, y, z); two triangles per face.
    faces = [
        (0, 1, 3),
        (0, 3, 2),
        (4, 6, 7),
        (4, 7, 5),
        (0, 4, 5),
        (0, 5, 1),
        (2, 3, 7),
        (2, 7, 6),
        (0, 2, 6),
        (0, 6, 4),
        (1, 5, 7),
        (1, 7, 3),
    ]
    return v, np.asarray(faces, dtype=np.int64)


def obstacle_geometry(obstacle, max_points: int = 20_000) -> tuple:
    """Something to draw for one obstacle of :mod:`opah.obstacles`.

    Returns:
        ``("points", pts)`` with pts (n, 3) for a Point or a PointCloud (a cloud is thinned
        to at most ``max_points`` evenly spaced points), or ``("mesh", vertices (n, 3),
        faces (m, 3) int64)`` for the solids (spheres and capsules as 12-segment UV spheres,
        boxes with their rotation, convex hulls via scipy's ConvexHull, meshes as given).
    """
    from . import obstacles as ob

    if isinstance(obstacle, ob.Point):
        return ("points", np.asarray(obstacle.at, float)[None, :])
    if isinstance(obstacle, ob.PointCloud):
        p = np.asarray(obstacle.points)
        step = max(1, -(-len(p) // max_points))
        return ("points", p[::step])
    if isinstance(obstacle, ob.Sphere):
        return ("mesh", *_uv_sphere(obstacle.center, obstacle.radius))
    if isinstance(obstacle, ob.Capsule):
        return ("mesh", *_capsule(obstacle.a, obstacle.b, obstacle.radius))
    if isinstance(obstacle, ob.Box):
        return ("mesh", *_box(obstacle.center, obstacle.half_extents, obstacle.rotation))
    if isinstance(obstacle, ob.ConvexHull):
        from scipy.spatial import ConvexHull

        p = np.asarray(obstacle.points)
        return ("mesh", p, np.asarray(ConvexHull(p).simplices, dtype=np.int64))
    if isinstance(obstacle, ob.Mesh):
        return ("mesh", np.asarray(obstacle.vertices), np.asarray(obstacle.faces))
    raise OpahError(f"obstacle: cannot draw an object of type {type(obstacle).__name__}")


def _draw_obstacles(ax, scene, label=True) -> list[np.ndarray]:
    """Draws a Scene on 3-D axes; returns the drawn points (for the axis limits)."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    pts, extent = [], []
    for o in scene:
        g = obstacle_geometry(o)
        if g[0] == "points":
            pts.append(g[1])
        else:
            v, f = g[1], g[2]
            ax.add_collection3d(
                Poly3DCollection(v[f], facecolor="0.6", edgecolor="none", alpha=0.35)
            )
            extent.append(v)
    if pts:
        p = np.vstack(pts)
        ax.scatter(
            p[:, 0],
            p[:, 1],
            p[:, 2],
            c="k",
            s=14,
            marker="o",
            depthshade=False,
            label="obstacles" if label else None,
            gid="obstacles",
        )
        extent.append(p)
    return extent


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
    lams = _shapes(shapes)
    t = _ts(n)
    fig = _figure((7.0, 4.6))
    ax = fig.add_subplot()
    for j, lam in enumerate(lams):
        b = basis(t, lam)
        ls = _LINESTYLES[j % len(_LINESTYLES)]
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
            [], [], color="0.3", linestyle=_LINESTYLES[j % len(_LINESTYLES)], label=_lam_label(lam)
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


def plot_shape_effect(control_points, shapes=None, n: int = 201, *, labels=None):
    """Fig. 2: one control polygon P0..P3 under several λ (the local effect of each λ_k).

    Args:
        control_points: (4, 3) or (4, 2).
        shapes: (k, 3); default the CBC and each λ_k alone moved to either end of the box.
        n: samples of t.
        labels: k legend labels (default the λ).

    Returns:
        The Figure; its curve lines (``ax.lines[1:]``, after the polygon) hold
        Curve(P, λ).evaluate(t) (3-D: ``line.get_data_3d()``).
    """
    lams = _default_effect_shapes() if shapes is None else _shapes(shapes)
    t = _ts(n)
    curves = [Curve(control_points, lam, domain="any") for lam in lams]
    p = curves[0].control_points
    labels = _labels(labels, len(lams), [_lam_label(lam) for lam in lams])
    fig = _figure((7.0, 5.6))
    three = p.shape[1] == 3
    ax = _axes3d(fig) if three else fig.add_subplot()
    ax.plot(*p.T, "o--", color="0.5", lw=1, label="control polygon")
    pts = [p]
    for k, (c, lab) in enumerate(zip(curves, labels, strict=True)):
        r = c.evaluate(t)
        pts.append(r)
        style = {"color": "k", "lw": 2.2} if not np.any(lams[k]) else {"color": f"C{k % 10}"}
        (line,) = ax.plot(*r.T, label=lab + (" (CBC)" if not np.any(lams[k]) else ""), **style)
        line.set_gid(f"curve:{k}")
    for i, q in enumerate(p):
        ax.text(*q, f"  $P_{i}$")
    if three:
        _equal_3d(ax, np.vstack(pts))
        _xyz_labels(ax)
    else:
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    ax.set_title("Effect of the shape parameters on one polygon (Fig. 2)")
    ax.legend(fontsize="x-small", loc="upper left")
    return fig


def plot_curvature_torsion(control_points, shapes=None, n: int = 401, *, labels=None):
    """Fig. 3: curvature κ(t) (Eq. 3) and torsion τ(t) (Eq. 4) for several λ.

    Args:
        control_points: (4, 3) (torsion is 0 for planar input).
        shapes: (k, 3); default the CBC and the three λ of Fig. 1.
        n: samples of t.

    Returns:
        The Figure with two axes: ``axes[0].lines[j]`` holds Curve(P, λ_j).curvature(t),
        ``axes[1].lines[j]`` its torsion(t) (1/length units).
    """
    lams = np.vstack([np.zeros(3), PAPER_FIG1_SHAPES]) if shapes is None else _shapes(shapes)
    t = _ts(n)
    labels = _labels(labels, len(lams), [_lam_label(lam) for lam in lams])
    fig = _figure((7.0, 6.0))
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
    ax_k.set_title("Curvature and torsion for several shape parameters (Fig. 3)")
    ax_k.legend(fontsize="x-small")
    return fig


# --- Fig. 4 and the planner ----------------------------------------------------------------


def _result(result):
    from .planner import PlanResult

    if isinstance(result, (str, Path)):
        return PlanResult.from_json(result)
    if not isinstance(result, PlanResult):
        raise OpahError(f"result: expected an opah.PlanResult, got {type(result).__name__}")
    return result


def plot_candidates(result, *, max_pairs: int = 60, n: int = 101, elev=22, azim=-60):
    """Fig. 4: the candidate curves among the obstacles (3-D).

    Draws the obstacles, every polygon's CBC (thin, dashed, in its polygon's colour), up to
    ``max_pairs`` of the best kept pairs that are pair candidates (thin, both curves), and
    the chosen pair (thick; the optimal curve solid, its partner dashed) with the paper's
    names r_k.

    Args:
        result: an :class:`opah.PlanResult` (or a path to its JSON).
        max_pairs: at most this many candidate pairs (by OP_sum) are drawn.
        n: samples of t per curve.

    Returns:
        The Figure. Lines carry gids: ``"cbc:k"``, ``"candidate:i"`` / ``"candidate*:i"``
        (row i of ``result.candidates``), ``"optimal"`` and ``"partner"``.
    """
    res = _result(result)
    sc = res.scenario
    polys = sc.polygons()
    t = _ts(n)
    fig = _figure((8.0, 6.4))
    ax = _axes3d(fig)
    extent = _draw_obstacles(ax, sc.obstacles)
    m = len(polys)
    for k, p in enumerate(polys):
        r = Curve(p, (0.0, 0.0, 0.0), domain="any").evaluate(t)
        (line,) = ax.plot(
            *r.T,
            color=f"C{k % 10}",
            lw=0.8,
            ls="--",
            label=f"CBC {_tex(res.curve_name(k))}" if m <= 12 else None,
        )
        line.set_gid(f"cbc:{k}")
        extent.append(r)
    c = res.candidates
    if len(c.get("op_sum", [])):
        rows = np.flatnonzero(c["is_candidate"])[: int(max_pairs)]
        for i in rows:
            k = int(c["polygon"][i])
            for key, tag in (("shape", "candidate"), ("partner_shape", "candidate*")):
                r = Curve(polys[k], c[key][i], domain="any").evaluate(t)
                (line,) = ax.plot(*r.T, color=f"C{k % 10}", lw=0.5, alpha=0.45)
                line.set_gid(f"{tag}:{i}")
    if res.pair is not None:
        pr = res.pair
        best_is_partner = pr.best is pr.partner
        for curve, gid, style, partner in (
            (pr.best, "optimal", {"color": "r", "lw": 2.6}, best_is_partner),
            (pr.other, "partner", {"color": "b", "lw": 2.0, "ls": "--"}, not best_is_partner),
        ):
            name = _tex(res.curve_name(pr.polygon, partner))
            r = curve.evaluate(t)
            (line,) = ax.plot(*r.T, label=f"{name} ({gid})", **style)
            line.set_gid(gid)
    ends = np.vstack([sc.start, sc.goal])
    ax.scatter(*ends.T, c=["g", "r"], s=50, marker="D", depthshade=False)
    ax.text(*sc.start, "  start")
    ax.text(*sc.goal, "  goal")
    _equal_3d(ax, np.vstack([*extent, ends]))
    _xyz_labels(ax)
    ax.view_init(elev=elev, azim=azim)
    ax.set_title(f"Candidate paths among the obstacles (Fig. 4) — {sc.name or 'scenario'}")
    ax.legend(fontsize="x-small", loc="upper left", ncol=2)
    return fig


def paper_comparison(example: int) -> dict:
    """The λ rows of the paper's Table II, IV or VI (Example 1, 2 or 3), ready to plot.

    Returns:
        ``{"curve": "r_14", "polygon": (4, 3), "shapes": (k, 3), "labels": [...],
        "colors": [...], "lengths": paper's printed lengths (k,), "table": "II"}``; the last
        row is the CBC (λ = 0, black).
    """
    from .examples import tables
    from .reproduce import polygon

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
    lams = _shapes(shapes)
    t = _ts(n)
    labels = _labels(labels, len(lams), [_lam_label(lam) for lam in lams])
    cols = _colors(colors, len(lams))
    cols = ["k" if not np.any(lam) else c for lam, c in zip(lams, cols, strict=True)]
    curves = [Curve(control_points, lam, domain="any") for lam in lams]
    pts = [c.evaluate(t) for c in curves]
    p = curves[0].control_points
    views = list(views)
    fig = _figure((5.0 * len(views), 5.4))
    for v, (elev, azim) in enumerate(views):
        ax = _axes3d(fig, 1, len(views), v + 1)
        for j, (r, lam, lab, col) in enumerate(zip(pts, lams, labels, cols, strict=True)):
            full = f"{_tex(lab)}: {_lam_label(lam)}" if lab != _lam_label(lam) else lab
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
            extent += _draw_obstacles(ax, obstacles, label=v == 0)
        _equal_3d(ax, np.vstack(extent))
        _xyz_labels(ax)
        ax.view_init(elev=elev, azim=azim)
        if abs(elev) == 90 or elev == 0:  # an axis seen edge-on: its ticks would pile up
            ax.set_proj_type("ortho")
            edge_on = ax.zaxis if abs(elev) == 90 else (ax.yaxis if azim % 180 else ax.xaxis)
            edge_on.set_ticklabels([])
            edge_on.label.set_visible(False)
    what = f"The optimal path {_tex(name)}" if name else "The path"
    fig.suptitle(title or f"{what} for several shape parameters and the CBC (black)")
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
    lams = _shapes(shapes)
    labels = _labels(labels, len(lams), [_lam_label(lam) for lam in lams])
    cols = _colors(colors, len(lams))
    cols = ["k" if not np.any(lam) else c for lam, c in zip(lams, cols, strict=True)]
    lengths = np.array([Curve(control_points, lam, domain="any").length() for lam in lams])
    fig = _figure((max(6.0, 1.1 * len(lams) + 2), 4.6))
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
    ax.set_xticks(x, [_tex(lab) if len(lab) < 14 else lab.replace(", ", ",\n") for lab in labels])
    ax.tick_params(axis="x", labelsize="x-small")
    lo, hi = float(lengths.min()), float(lengths.max())
    pad = max(hi - lo, 1e-9 * max(hi, 1.0))
    ax.set_ylim(lo - 1.2 * pad, hi + 0.6 * pad)  # the differences, not the common length
    ax.set_ylabel("path length L")
    what = f"the optimal path {_tex(name)}" if name else "the path"
    ax.set_title(title or f"Lengths of {what} for several λ and the CBC (black)")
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
    from scipy.cluster import hierarchy

    res = _result(result)
    if res.linkage is None or len(res.linkage) == 0:
        raise OpahError(f"result: no clustering to draw (the plan is {res.status})")
    z = np.asarray(res.linkage, dtype=float)
    fig = _figure((9.0, 4.8))
    ax = fig.add_subplot()
    k = None
    c = res.candidates
    if len(c.get("cluster", [])):
        k = len(np.unique(np.concatenate([c["cluster"], c["partner_cluster"]])))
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


# --- Figs. 15–20: surfaces -----------------------------------------------------------------


def plot_surface(surface, *, nv: int = 21, nt: int = 201, names=None, title: str | None = None):
    """Figs. 15–20: (a) a robot-pose ruled surface R(v, t), (b) its developability degree Δ(t).

    Args:
        surface: an :class:`opah.RuledSurface` (e.g. ``result.surface()`` or
            ``result.developable_surface()``).
        nv, nt: grid samples across the rulings and along the curves.
        names: the two directrices' names (e.g. ("r_4", "r_14")).

    Returns:
        The Figure with two axes: (a) the surface on the (v, t) grid and the directrices
        r_A, r_B as lines (``get_data_3d()`` = curve.evaluate(t)); (b) one line whose ydata
        is ``surface.developability(t)`` (length³) for t = linspace(0, 1, nt).
    """
    from .surface import RuledSurface

    if not isinstance(surface, RuledSurface):
        raise OpahError(f"surface: expected an opah.RuledSurface, got {type(surface).__name__}")
    v, t = _ts(nv, "nv"), _ts(nt, "nt")
    grid = surface.evaluate(v, t, grid=True)  # (nv, nt, 3)
    na, nb = names if names is not None else ("$r_A$", "$r_B$")
    na, nb = _tex(na), _tex(nb)
    fig = _figure((11.0, 4.8))
    ax = _axes3d(fig, 1, 2, 1)
    ax.plot_surface(
        grid[..., 0],
        grid[..., 1],
        grid[..., 2],
        cmap="viridis",
        alpha=0.75,
        linewidth=0.2,
        edgecolor="0.3",
        rstride=1,
        cstride=max(1, nt // 40),
    )
    ra, rb = surface.curve_a.evaluate(t), surface.curve_b.evaluate(t)
    if ra.shape[1] == 2:
        ra = np.column_stack([ra, np.zeros(len(t))])
        rb = np.column_stack([rb, np.zeros(len(t))])
    ax.plot(
        *ra.T, color="r", lw=2, label=f"{na}: {_lam_label(surface.curve_a.shape)}", gid="curve_a"
    )
    ax.plot(
        *rb.T,
        color="b",
        lw=2,
        ls="--",
        label=f"{nb}: {_lam_label(surface.curve_b.shape)}",
        gid="curve_b",
    )
    _equal_3d(ax, grid.reshape(-1, 3))
    _xyz_labels(ax)
    ax.set_title("(a) robot-pose ruled surface R(v, t)")
    ax.legend(fontsize="x-small", loc="upper left")
    ax2 = fig.add_subplot(1, 2, 2)
    delta = surface.developability(t)
    ax2.plot(t, delta, color="C3", lw=1.8, label="Δ(t)", gid="delta")
    ax2.axhline(0.0, color="0.6", lw=0.8)
    dev = surface.is_developable()
    mx = surface.max_developability()
    rel = surface.max_developability(normalized=True)
    if dev:
        # Δ ≡ 0 up to rounding (~1e-16 H): on a scale of 1e-6 H that reads as the zero it is.
        lim = max(1e-6 * surface.developability_bound, 1.5 * mx)
        ax2.set_ylim(-lim, lim)
    ax2.set_xlabel("t")
    ax2.set_ylabel("developability degree Δ(t)")
    ax2.set_title(
        f"(b) Δ(t) = det[$r_A'$, d, d'], d = $r_B - r_A$\nmax|Δ| = {mx:.3g}, "
        f"max|Δ|/H = {rel:.1e}: " + ("developable" if dev else "not developable")
    )
    ax2.legend(fontsize="small")
    kind = "developable " if dev else ""
    fig.suptitle(title or f"The {kind}robot-pose ruled surface of the pair {{{na}, {nb}}}")
    return fig


# --- Figs. 6, 9, 12: joint profiles --------------------------------------------------------


def _trajectory(traj, name: str):
    """(t (m,), q, qd, qdd (m, n)) from an object with attributes t, q, qd, qdd."""
    out = []
    for attr in ("t", "q", "qd", "qdd"):
        if not hasattr(traj, attr):
            raise OpahError(
                f"{name}: expected a joint trajectory with attributes t, q, qd, qdd; "
                f"{type(traj).__name__} has no {attr!r}"
            )
        a = np.asarray(getattr(traj, attr), dtype=float)
        if not np.all(np.isfinite(a)):
            raise OpahError(f"{name}.{attr}: contains NaN or inf")
        out.append(a)
    t, q, qd, qdd = out
    if t.ndim != 1 or len(t) < 2:
        raise ArrayShapeError(f"{name}.t: expected shape (m,) with m ≥ 2, got {t.shape}")
    for attr, a in zip(("q", "qd", "qdd"), (q, qd, qdd), strict=True):
        if a.ndim != 2 or a.shape[0] != len(t):
            raise ArrayShapeError(
                f"{name}.{attr}: expected shape ({len(t)}, joints), got {a.shape}"
            )
    if not (q.shape == qd.shape == qdd.shape):
        raise ArrayShapeError(f"{name}: q, qd, qdd differ in shape")
    return t, q, qd, qdd


def plot_joint_profiles(trajectory, partner=None, *, names=("path", "its pair"), title=None):
    """Figs. 6, 9, 12: joint position, velocity and acceleration along the chosen pair.

    Args:
        trajectory: a joint trajectory (e.g. ``opah.robot``'s JointTrajectory): any object with
            ``t`` (m,) in s and ``q``, ``qd``, ``qdd`` (m, n) in rad, rad/s, rad/s².
        partner: optionally the pair partner's trajectory (dashed, as in the paper).
        names: the two paths' names (e.g. ("r_4", "r_14")).

    Returns:
        The Figure with three axes (q, q̇, q̈); ``axes[r].lines[j]`` is joint j of
        ``trajectory``, ``axes[r].lines[n + j]`` joint j of ``partner``.
    """
    series = [_trajectory(trajectory, "trajectory")]
    if partner is not None:
        series.append(_trajectory(partner, "partner"))
        if series[1][1].shape[1] != series[0][1].shape[1]:
            raise ArrayShapeError(
                f"partner: has {series[1][1].shape[1]} joints, trajectory has "
                f"{series[0][1].shape[1]}"
            )
    names = [_tex(str(v)) for v in names]
    fig = _figure((9.0, 8.0))
    axes = fig.subplots(3, 1, sharex=True)
    ylabels = ("position q (rad)", "velocity q̇ (rad/s)", "acceleration q̈ (rad/s²)")
    for s, (t, *vals) in enumerate(series):
        ls = "-" if s == 0 else "--"
        for r, (ax, arr) in enumerate(zip(axes, vals, strict=True)):
            for j in range(arr.shape[1]):
                ax.plot(
                    t,
                    arr[:, j],
                    color=f"C{j % 10}",
                    ls=ls,
                    lw=1.3,
                    label=f"joint {j + 1}" if (s == 0 and r == 0) else None,
                    gid=f"{('trajectory', 'partner')[s]}:{j}",
                )
    for ax, lab in zip(axes, ylabels, strict=True):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    for s in range(len(series)):
        axes[0].plot([], [], color="0.2", ls="-" if s == 0 else "--", label=names[s])
    axes[0].legend(fontsize="x-small", ncol=5, loc="upper left")
    what = " and ".join(
        f"{nm} ({'solid' if s == 0 else 'dashed'})" for s, nm in enumerate(names[: len(series)])
    )
    fig.suptitle(title or f"Joint position, velocity and acceleration for the paths {what}")
    return fig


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
    from .examples import paper
    from .planner import plan

    if fmt not in FORMATS:
        raise OpahError(f"fmt: expected one of {FORMATS}, got {fmt!r}")
    if example not in _FIG_NUMBERS:
        raise OpahError(f"example: the paper has examples 1, 2 and 3, not {example!r}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    res = plan(paper(example), samples=samples, seed=seed) if result is None else _result(result)
    written: list[Path] = []

    def save(fig, stem):
        path = out / f"{stem}.{fmt}"
        fig.savefig(path, format=fmt, dpi=dpi)
        written.append(path)
        if progress is not None:
            progress(str(path))

    f_joint, f_paths, f_len = _FIG_NUMBERS[example]
    polys = res.scenario.polygons()
    poly = polys[res.pair.polygon] if res.pair is not None else polys[0]
    save(plot_basis(), "fig01_basis")
    save(plot_shape_effect(poly), "fig02_shape_effect")
    save(plot_curvature_torsion(poly), "fig03_curvature_torsion")
    save(plot_candidates(res), "fig04_candidates")
    pr = res.pair
    names = None
    if pr is not None:
        bp = pr.best is pr.partner
        names = (res.curve_name(pr.polygon, bp), res.curve_name(pr.polygon, not bp))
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
    if pr is not None:
        shapes = [pr.best.shape, pr.other.shape]
        labels = [f"{names[0]} (optimal)", f"{names[1]} (its pair)"]
        if res.refinement is not None and res.refinement.get("improved"):
            shapes.append(res.refinement["shape"])
            labels.append("refined")
        shapes.append((0.0, 0.0, 0.0))
        labels.append("CBC")
        colors = [*["r", "b", "g"][: len(shapes) - 1], "k"]
        kw = {"labels": labels, "name": names[0], "colors": colors}
        save(
            plot_paths(poly, shapes, obstacles=res.scenario.obstacles, **kw),
            f"fig{f_paths:02d}_paths_plan",
        )
        save(plot_lengths(poly, shapes, **kw), f"fig{f_len:02d}_lengths_plan")
    if res.linkage is not None and len(res.linkage):
        save(plot_dendrogram(res), "dendrogram")
    from .reproduce import polygon as paper_polygon
    from .surface import RuledSurface

    spec = PAPER_SURFACES[example]
    f_ruled, f_dev = spec["figures"]
    pp = paper_polygon(example, spec["curves"][0])
    for kind, fnum in (("ruled", f_ruled), ("developable", f_dev)):
        la, lb = spec[kind]
        s = RuledSurface(Curve(pp, la, domain="any"), Curve(pp, lb, domain="any"))
        stem = "surface" if kind == "ruled" else "developable"
        save(plot_surface(s, names=spec["curves"]), f"fig{fnum:02d}_{stem}_paper")
    if pr is not None:
        save(plot_surface(res.surface(), names=names), f"fig{f_ruled:02d}_surface_plan")
        dev = res.developable_surface()
        if dev is not None:
            save(
                plot_surface(dev, names=(names[0], f"{names[0]}′ (one λ changed)")),
                f"fig{f_dev:02d}_developable_plan",
            )
    return written
