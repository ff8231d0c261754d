"""The figure of a robot-pose ruled surface and its developability degree (Figs. 15–20)."""

from __future__ import annotations

import numpy as np

from ..curve.surface import RuledSurface
from ..errors import OpahError
from ..style import tex_name as tex
from ._base import axes3d, equal_3d, lam_label, new_figure, t_grid, xyz_labels

# --- Figs. 15–20: surfaces -----------------------------------------------------------------


def plot_surface(surface, *, nv: int = 21, nt: int = 201, names=None, title: str | None = None):
    """Figs. 15–20: (a) a robot-pose ruled surface R(v, t), (b) its developability degree Δ(t).

    Args:
        surface: an :class:`opah.RuledSurface` (e.g. ``result.surface()`` or
            ``result.developable_surface()``).
        nv, nt: grid samples across the rulings and along the curves.
        names: the two directrices' names (e.g. ("r_4", "r_14")).

    Returns:
        The Figure with three axes: (a) the surface on the (v, t) grid and the directrices
        r_A, r_B as lines (``get_data_3d()`` = curve.evaluate(t)), to scale; (b) one line
        whose ydata is ``surface.developability(t)`` (length³) for t = linspace(0, 1, nt);
        (c) the same ruled surface over a longer stretch of its rulings, v ∈ [½ − k/2,
        ½ + k/2] with k chosen so that the strip spans about 40 % of the curves' extent
        (the directrices are often so close that at scale (a) the strip is a line), shaded
        and coloured by v.
    """
    if not isinstance(surface, RuledSurface):
        raise OpahError(f"surface: expected an opah.RuledSurface, got {type(surface).__name__}")
    v, t = t_grid(nv, "nv"), t_grid(nt, "nt")
    grid = surface.evaluate(v, t, grid=True)  # (nv, nt, 3)
    na, nb = names if names is not None else ("$r_A$", "$r_B$")
    na, nb = tex(na), tex(nb)
    fig = new_figure((16.5, 5.2))
    ax = axes3d(fig, 1, 3, 1)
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
        *ra.T, color="r", lw=2, label=f"{na}: {lam_label(surface.curve_a.shape)}", gid="curve_a"
    )
    ax.plot(
        *rb.T,
        color="b",
        lw=2,
        ls="--",
        label=f"{nb}: {lam_label(surface.curve_b.shape)}",
        gid="curve_b",
    )
    equal_3d(ax, grid.reshape(-1, 3))
    xyz_labels(ax)
    ax.set_title("(a) robot-pose ruled surface R(v, t)")
    ax.legend(fontsize="x-small", loc="upper left")
    ax2 = fig.add_subplot(1, 3, 2)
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
    ax2.set_ylabel("developability degree Δ(t)" + _power_of_ten_axis(ax2))
    ax2.set_title(
        f"(b) Δ(t) = det[$r_A'$, d, d'], d = $r_B - r_A$\nmax|Δ| = {mx:.3g}, "
        f"max|Δ|/H = {rel:.1e}: " + ("developable" if dev else "not developable")
    )
    ax2.legend(fontsize="small")
    _stretched_panel(fig, surface, t, ra, rb, na, nb)
    kind = "developable " if dev else ""
    fig.suptitle(title or f"The {kind}robot-pose ruled surface of the pair {{{na}, {nb}}}")
    return fig


def _power_of_ten_axis(ax) -> str:
    """Writes the y ticks without matplotlib's offset text (the "1e-5" above the axis, where it
    runs into a two-line title): the ticks are divided by 10^e and the axis label says so.
    Returns the label's suffix, "" when the ticks need no factor."""
    import matplotlib as mpl
    from matplotlib.ticker import FuncFormatter

    lo, hi = ax.get_ylim()
    top = max(abs(lo), abs(hi))
    if not np.isfinite(top) or top == 0.0:
        return ""
    e = int(np.floor(np.log10(top)))
    low, high = mpl.rcParams["axes.formatter.limits"]
    if low < e < high:  # within these, matplotlib's ticks need no offset text
        return ""
    scale = 10.0**e
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _pos: f"{y / scale:g}"))
    return f" (×$10^{{{e}}}$)"


def _stretched_panel(fig, surface, t, ra, rb, na, nb, target: float = 0.4):
    """Panel (c): R(v, t) = r_A + v (r_B − r_A) for v around [0, 1], rulings stretched k×."""
    from matplotlib.colors import LightSource

    extent = float(np.ptp(np.vstack([ra, rb]), axis=0).max()) or 1.0
    width = float(np.linalg.norm(rb - ra, axis=1).max())
    k = 1.0 if width == 0 else max(1.0, target * extent / width)
    v = np.linspace(0.5 - k / 2, 0.5 + k / 2, 21)
    d = rb - ra
    grid = ra[None, :, :] + v[:, None, None] * d[None, :, :]  # (nv, nt, 3)
    ax = axes3d(fig, 1, 3, 3)
    ls = LightSource(azdeg=315, altdeg=45)
    import matplotlib as mpl

    cmap = mpl.colormaps["coolwarm"]
    colors = cmap((v - v.min()) / max(np.ptp(v), 1e-300))[:, None, :].repeat(len(t), axis=1)
    ax.plot_surface(
        grid[..., 0],
        grid[..., 1],
        grid[..., 2],
        facecolors=colors,
        lightsource=ls,
        shade=True,
        linewidth=0.0,
        rstride=1,
        cstride=max(1, len(t) // 60),
        antialiased=True,
        gid="stretched",
    )
    # Rulings every tenth of t, and the directrices where they lie (v = 0 and v = 1).
    for i in range(0, len(t), max(1, len(t) // 10)):
        ax.plot(*grid[[0, -1], i].T, color="0.25", lw=0.6)
    ax.plot(*ra.T, color="r", lw=1.8, label=f"{na} (v = 0)")
    ax.plot(*rb.T, color="b", lw=1.8, ls="--", label=f"{nb} (v = 1)")
    equal_3d(ax, grid.reshape(-1, 3))
    # No axes: the stretched strip is an illustration of the surface's shape, not to scale.
    ax.set_axis_off()
    # Look at the strip face-on: along its mean normal (r_A' × d, averaged over t).
    da = np.gradient(ra, t, axis=0)
    nrm = np.cross(da, d).sum(axis=0)
    if np.linalg.norm(nrm) > 0:
        nrm = nrm / np.linalg.norm(nrm)
        ax.view_init(
            elev=float(np.degrees(np.arcsin(np.clip(nrm[2], -1, 1)))),
            azim=float(np.degrees(np.arctan2(nrm[1], nrm[0]))),
        )
    ax.set_title(
        f"(c) the same surface, rulings stretched ×{k:.3g}\n(v ∈ [{v[0]:.3g}, {v[-1]:.3g}])"
    )
    ax.legend(fontsize="x-small", loc="upper left")
    ax.k_stretch = k
    return ax
