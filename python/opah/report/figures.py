"""The plotly figures of the report: the 3-D scene, the developability degree Δ(t) of the
surfaces, the joint profiles and the dendrogram of the clustering.

Coordinates are in scenario units, joint angles in rad, time in s.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np

from ..curve.bezier import Curve
from ..errors import OpahError
from ..planning.free_family import cbc_polygons
from ..planning.result import PlanResult, as_result
from ..plot.joints import trajectory_arrays
from ..scene.tessellation import obstacle_geometry
from ..style import PALETTE, html_name

__all__ = ["dendrogram_figure", "profiles_figure", "scene_figure", "surface_figure"]


def plotly_go():
    try:
        import plotly.graph_objects as go
    except ImportError:  # pragma: no cover - plotly is the optional "plot" extra
        raise OpahError("opah.report needs plotly (pip install 'opah[plot]')") from None
    return go


def pair_names(res) -> tuple[str, str]:
    """The names (r_k) of the optimal curve and of its pair (the plan has a pair)."""
    cmp_ = res.comparison()
    return str(cmp_.optimal.name), str(cmp_.pair.name)


_MISSING = object()


def pair_surfaces(res, developable=True, cache=None):
    """(ruled surface, developable surface or None) of the chosen pair, computed once;
    (None, None) when the pair is one curve twice (the chord).

    The developable partner is a 1-D search with clearance checks (≈ 0.5 s), so the page
    builders share one result through ``cache`` (a dict).
    """
    cache = {} if cache is None else cache
    if res.pair.curve == res.pair.partner:
        return None, None  # the chord's pair is one curve twice: it spans no surface
    if "ruled" not in cache:
        cache["ruled"] = res.surface()
    if developable and cache.get("developable", _MISSING) is _MISSING:
        cache["developable"] = res.developable_surface()
    return cache["ruled"], cache.get("developable") if developable else None


def _line(go, pts, **kw):
    return go.Scatter3d(x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="lines", **kw)


def _mesh(go, v, f, **kw):
    """A Mesh3d trace of vertices (n, 3) and triangle faces (m, 3)."""
    return go.Mesh3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2], **kw)


def _eye(chord: np.ndarray) -> dict:
    """A camera looking across the start–goal chord (plotly's default can look along it)."""
    u = chord / np.linalg.norm(chord)
    side = np.cross(u, [0.0, 0.0, 1.0])
    if np.linalg.norm(side) < 1e-6:
        side = np.array([1.0, 0.0, 0.0])
    # Far enough out that the box and its axis titles stay inside the figure.
    e = 2.3 * side / np.linalg.norm(side) + np.array([0.0, 0.0, 1.0])
    return {"x": float(e[0]), "y": float(e[1]), "z": float(e[2])}


def scene_figure(result, *, n: int = 201, surface_grid=(11, 101), developable=True, _cache=None):
    """The 3-D plotly figure of a plan (the report's scene).

    Args:
        result: an :class:`opah.PlanResult`.
        n: samples of t per curve.
        surface_grid: (nv, nt) of the surface meshes.
        developable: also add the best developable partner's surface (hidden at first).

    Returns:
        A ``plotly.graph_objects.Figure``. Traces are named: "obstacles" (points),
        "obstacle k (type)" (meshes), "CBC (each polygon)" then "CBC r_k" (one per
        polygon, in order, legendgroup "cbc"), "optimal r<sub>k</sub>", "partner r<sub>k</sub>",
        "control polygon", "ruled surface", "developable surface", "start", "goal". The
        curve traces hold Curve.evaluate(linspace(0, 1, n)), the ruled surface trace the
        vertices and faces of ``result.surface().to_mesh(*surface_grid)``.
    """
    go = plotly_go()
    res = as_result(result)
    sc = res.scenario
    t = np.linspace(0.0, 1.0, int(n))
    traces = []
    pts = []
    for k, ob in enumerate(sc.obstacles):
        g = obstacle_geometry(ob)
        if g[0] == "points":
            pts.append(g[1])
        else:
            v, f = g[1], g[2]
            traces.append(
                _mesh(
                    go,
                    v,
                    f,
                    color="#888",
                    opacity=0.35,
                    name=f"obstacle {k} ({ob.TYPE})",
                    legendgroup="obstacles",
                    showlegend=True,
                )
            )
    if pts:
        p = np.vstack(pts)
        traces.append(
            go.Scatter3d(
                x=p[:, 0],
                y=p[:, 1],
                z=p[:, 2],
                mode="markers",
                marker={"size": 3 if len(p) > 200 else 5, "color": "#222"},
                name="obstacles",
                legendgroup="obstacles",
            )
        )
    for k, poly in enumerate(cbc_polygons(res)):
        r = Curve(poly, (0.0, 0.0, 0.0), domain="any").evaluate(t)
        traces.append(
            _line(
                go,
                r,
                line={"color": "#7f7f7f", "width": 2},
                opacity=0.35,
                name="CBC (each polygon)" if k == 0 else f"CBC {res.curve_name(k)}",
                legendgroup="cbc",
                showlegend=k == 0,
                hovertext=f"CBC {res.curve_name(k)}",
                hoverinfo="text",
            )
        )
    if res.pair is not None:
        pr = res.pair
        name, other = pair_names(res)
        traces.append(
            _line(
                go,
                pr.best.evaluate(t),
                line={"color": "#d62728", "width": 7},
                name=f"optimal {html_name(name)}",
            )
        )
        traces.append(
            _line(
                go,
                pr.other.evaluate(t),
                line={"color": "#1f77b4", "width": 5, "dash": "dash"},
                name=f"partner {html_name(other)}",
            )
        )
        cp = pr.best.control_points
        traces.append(
            go.Scatter3d(
                x=cp[:, 0],
                y=cp[:, 1],
                z=cp[:, 2],
                mode="lines+markers",
                line={"color": "#999", "width": 2, "dash": "dot"},
                marker={"size": 3, "color": "#999"},
                name="control polygon",
            )
        )
        ruled, dev = pair_surfaces(res, developable, _cache)
        surfaces: list[tuple[str, Any, str, bool | str]] = (
            [] if ruled is None else [("ruled surface", ruled, "#9ecae1", True)]
        )
        if dev is not None:
            surfaces.append(("developable surface", dev, "#a1d99b", "legendonly"))
        for label, surf, color, visible in surfaces:
            v, f = surf.to_mesh(*surface_grid)
            traces.append(
                _mesh(
                    go,
                    v,
                    f,
                    color=color,
                    opacity=0.55,
                    name=label,
                    showlegend=True,
                    visible=visible,
                    flatshading=True,
                )
            )
    elif res.path is not None:  # a route: its segments, the via points marked
        u = np.linspace(0.0, 1.0, max(int(n), 50 * len(res.path)))
        traces.append(
            _line(go, res.path.evaluate(u), line={"color": "#d62728", "width": 7}, name="route")
        )
        vp = res.path.via_points
        traces.append(
            go.Scatter3d(
                x=vp[:, 0],
                y=vp[:, 1],
                z=vp[:, 2],
                mode="markers",
                marker={"size": 4, "color": "#999"},
                name="via points",
            )
        )
    for label, q, color in (("start", sc.start, "#2ca02c"), ("goal", sc.goal, "#d62728")):
        traces.append(
            go.Scatter3d(
                x=[q[0]],
                y=[q[1]],
                z=[q[2]],
                mode="markers+text",
                marker={"size": 6, "color": color, "symbol": "diamond"},
                text=[label],
                textposition="top center",
                name=label,
                showlegend=False,
            )
        )
    fig = go.Figure(traces)
    fig.update_layout(
        height=700,
        margin={"l": 0, "r": 0, "t": 30, "b": 0},
        scene={
            "aspectmode": "data",
            "xaxis_title": "x",
            "yaxis_title": "y",
            "zaxis_title": "z",
            "camera": {"eye": _eye(sc.goal - sc.start)},
        },
        legend={"itemsizing": "constant"},
        title={"text": html.escape(sc.name or "scenario"), "x": 0.02},
    )
    return fig


def surface_figure(result, *, nt: int = 201, _cache=None):
    """Δ(t) of the chosen pair's ruled surface (and of the developable one), plotly 2-D.

    Returns:
        A plotly Figure whose trace "ruled surface" has y = ``result.surface()
        .developability(t)`` at t = linspace(0, 1, nt); None without a chosen pair (or for
        the chord, whose pair spans no surface).
    """
    return surface_figure_of(as_result(result), nt=nt, cache=_cache)


def surface_figure_of(res: PlanResult, *, nt: int = 201, cache=None):
    """:func:`surface_figure` of a result already checked (the report page's)."""
    go = plotly_go()
    if res.pair is None:
        return None
    t = np.linspace(0.0, 1.0, int(nt))
    fig = go.Figure()
    ruled, dev = pair_surfaces(res, True, cache)
    if ruled is None:
        return None
    fig.add_trace(go.Scatter(x=t, y=ruled.developability(t), name="ruled surface"))
    if dev is not None:
        fig.add_trace(go.Scatter(x=t, y=dev.developability(t), name="developable surface"))
    fig.update_layout(
        height=340,
        margin={"l": 60, "r": 10, "t": 30, "b": 40},
        xaxis_title="t",
        yaxis_title="developability degree Δ(t)",
        title={"text": "Developability degree Δ(t) = det[r_A′, d, d′]", "x": 0.02},
    )
    # Wide tick labels (1e-17 for a developable surface) must push the axis title inward,
    # not out of the figure: plotly's automargin grows the left margin to fit both.
    fig.update_yaxes(automargin=True, title_standoff=8)
    return fig


def as_pair(trajectories):
    if trajectories is None:
        return None
    if isinstance(trajectories, (tuple, list)):
        if not 1 <= len(trajectories) <= 2:
            raise OpahError(
                f"trajectories: expected one trajectory or (trajectory, partner), got "
                f"{len(trajectories)} items"
            )
        tr = list(trajectories) + [None] * (2 - len(trajectories))
        return tr[0], tr[1]
    return trajectories, None


def profiles_figure(trajectories, names=("path", "its pair")):
    """Joint q, q̇, q̈ (rows) of a trajectory and optionally its pair partner (dashed).

    Args:
        trajectories: a joint trajectory (attributes t (m,), q, qd, qdd (m, n)) or a pair
            (trajectory, partner).
        names: the two paths' names.

    Returns:
        A plotly Figure; trace "{name} joint j" holds that joint's values.
    """
    from plotly.subplots import make_subplots

    go = plotly_go()
    a, b = as_pair(trajectories)
    series = [(names[0], trajectory_arrays(a, "trajectory"), "solid")]
    if b is not None:
        series.append((names[1], trajectory_arrays(b, "partner"), "dash"))
    fig = make_subplots(
        rows=3,
        cols=1,
        shared_xaxes=True,
        vertical_spacing=0.05,
        subplot_titles=("position q (rad)", "velocity q̇ (rad/s)", "acceleration q̈ (rad/s²)"),
    )
    for name, (t, *vals), dash in series:
        for row, arr in enumerate(vals, start=1):
            for j in range(arr.shape[1]):
                fig.add_trace(
                    go.Scatter(
                        x=t,
                        y=arr[:, j],
                        mode="lines",
                        line={"color": PALETTE[j % len(PALETTE)], "dash": dash},
                        name=f"{name} joint {j + 1}",
                        legendgroup=f"{name}",
                        showlegend=row == 1,
                    ),
                    row=row,
                    col=1,
                )
    fig.update_xaxes(title_text="time (s)", row=3, col=1)
    fig.update_yaxes(automargin=True)
    fig.update_layout(height=800, margin={"l": 60, "r": 10, "t": 40, "b": 40})
    return fig


def dendrogram_figure(result, *, truncate: int | None = None):
    """The planner's hierarchical clustering as a plotly dendrogram (scipy's layout).

    Returns:
        A plotly Figure whose "merge" traces are scipy's ``dendrogram(result.linkage,
        truncate_mode="lastp", p=...)`` U-shapes (icoord, dcoord) and, when the cut is known,
        a dashed "cut" line between the merge heights; None without a linkage.
    """
    return dendrogram_figure_of(as_result(result), truncate=truncate)


def dendrogram_figure_of(res: PlanResult, *, truncate: int | None = None):
    """:func:`dendrogram_figure` of a result already checked (the report page's)."""
    from scipy.cluster import hierarchy

    go = plotly_go()
    if res.linkage is None or len(res.linkage) == 0:
        return None
    z = np.asarray(res.linkage, dtype=float)
    c = res.candidates
    k = None
    if len(c.get("cluster", [])):
        k = len(np.unique(np.concatenate([c["cluster"], c["partner_cluster"]])))
    if truncate is None:
        truncate = k if k is not None and 2 <= k <= 80 else 30
    p = max(2, min(int(truncate), len(z) + 1))
    d = hierarchy.dendrogram(z, truncate_mode="lastp", p=p, no_plot=True)
    fig = go.Figure()
    for n, (xs, ys) in enumerate(zip(d["icoord"], d["dcoord"], strict=True)):
        fig.add_trace(
            go.Scatter(
                x=xs,
                y=ys,
                mode="lines",
                line={"color": "#1f77b4", "width": 1.2},
                name="merge",
                showlegend=n == 0,
                legendgroup="merge",
                hoverinfo="y",
            )
        )
    if k is not None and 1 < k <= len(z):
        heights = np.sort(z[:, 2])
        cut = 0.5 * (heights[-k] + heights[-k + 1])
        lo, hi = min(min(x) for x in d["icoord"]), max(max(x) for x in d["icoord"])
        fig.add_trace(
            go.Scatter(
                x=[lo, hi],
                y=[cut, cut],
                mode="lines",
                name=f"cut ({k} clusters)",
                line={"color": "#d62728", "dash": "dash"},
            )
        )
    ticks = [5 + 10 * i for i in range(len(d["ivl"]))]
    fig.update_xaxes(
        tickvals=ticks, ticktext=d["ivl"], title_text="curves (leaf counts in brackets)"
    )
    fig.update_yaxes(title_text="linkage distance", automargin=True)
    fig.update_layout(height=380, margin={"l": 60, "r": 10, "t": 30, "b": 60})
    return fig
