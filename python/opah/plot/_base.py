"""Shared plumbing of the figures: matplotlib without global state, argument checks, styles.

Every figure is a :class:`matplotlib.figure.Figure` on an Agg canvas of its own (no pyplot),
so drawing never switches the global backend nor leaks figures between calls.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import ArrayShapeError, OpahError
from ..scene.tessellation import obstacle_geometry

NAMED_COLORS = {
    "magenta": "m",
    "red": "r",
    "blue": "b",
    "cyan": "c",
    "green": "g",
    "CBC": "k",
}
LINESTYLES = ("-", "--", ":", "-.")


# --- matplotlib without global state --------------------------------------------------------


def new_figure(figsize=(6.4, 4.8)):
    """A Figure on its own Agg canvas: no pyplot, no global backend switch."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - matplotlib is the optional "plot" extra
        raise OpahError("opah.plot needs matplotlib (pip install 'opah[plot]')") from None
    fig = Figure(figsize=figsize, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def axes3d(fig, *args, **kw):
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the "3d" projection)

    return fig.add_subplot(*args, projection="3d", **kw)


def lam_label(shape) -> str:
    # Four decimals, never rounded to an integer: λ3 = 2.9999 is not λ3 = 3 (where the curve's
    # end behaves differently), and 4 significant digits would print "3".
    return "λ = (" + ", ".join(f"{float(v):.4f}" for v in shape) + ")"


def as_shapes(shapes, name="shapes") -> np.ndarray:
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


def t_grid(n: int, name: str = "n") -> np.ndarray:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise OpahError(f"{name}: expected an integer ≥ 2, got {n!r}")
    return np.linspace(0.0, 1.0, int(n))


def as_labels(labels, n: int, default: Sequence[str], name="labels") -> list[str]:
    if labels is None:
        return list(default)
    labels = [str(v) for v in labels]
    if len(labels) != n:
        raise OpahError(f"{name}: expected {n} labels, got {len(labels)}")
    return labels


def as_colors(colors, n: int) -> list:
    if colors is None:
        return [f"C{i % 10}" for i in range(n)]
    colors = [NAMED_COLORS.get(c, c) for c in colors]
    if len(colors) != n:
        raise OpahError(f"colors: expected {n} colours, got {len(colors)}")
    return colors


def equal_3d(ax, pts: np.ndarray):
    """Equal scale on the three axes around the points (n, 3)."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    c, r = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-12)
    ax.set_xlim(c[0] - r, c[0] + r)
    ax.set_ylim(c[1] - r, c[1] + r)
    ax.set_zlim(c[2] - r, c[2] + r)
    ax.set_box_aspect((1, 1, 1))


def xyz_labels(ax):
    # Padded: the tick labels of a 3-D axis otherwise run into its label.
    ax.set_xlabel("x", labelpad=8)
    ax.set_ylabel("y", labelpad=8)
    ax.set_zlabel("z", labelpad=4)


def draw_obstacles(ax, scene, label=True) -> list[np.ndarray]:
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
