"""A self-contained, offline HTML report of a plan (``opah report RESULT.json``; plotly).

One file, no network: plotly.js is inlined once in the page's head (plotly's own bundle,
``plotly.offline.get_plotlyjs()``), there are no ``<script src=...>`` tags, no fonts, images
or styles from elsewhere, and MathJax is off. The page holds

- the 3-D scene (:func:`scene_figure`): the obstacles (points as markers, solids as meshes),
  every candidate polygon's CBC (faint), the chosen curve and its pair partner, their control
  polygon, and the robot-pose ruled surface of the pair as a mesh (the best developable one
  too, hidden until clicked in the legend);
- the table of the best pair candidates (as the paper's Table I) and the comparison of the
  optimal path with its pair and the CBC (as Tables II/IV/VI), then every polygon's CBC;
- the developability degree Δ(t) of the surface(s);
- the dendrogram of the clustering;
- the joint position, velocity and acceleration profiles when trajectories are given
  (captioned with the time law, placement, durations and limits), the time-optimal ones
  too, and the whole-arm clearance table when given.

Coordinates are in scenario units, joint angles in rad, time in s.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from . import _atomic
from .curve import Curve
from .errors import OpahError
from .planning.result import as_result
from .plot.joints import trajectory_arrays
from .style import PALETTE, html_name
from .surface import surface_summary
from .tessellation import obstacle_geometry

__all__ = [
    "dendrogram_figure",
    "profiles_caption",
    "profiles_figure",
    "report_html",
    "scene_figure",
    "surface_figure",
    "write_report",
]

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em auto;
       max-width: 1200px; color: #222; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.55em; text-align: right; }
th { background: #f2f2f2; } td.l, th.l { text-align: left; }
tr.chosen td { background: #fff3cd; font-weight: 600; }
.note { color: #555; font-size: 0.9em; } .bad { color: #b00; }
pre { background: #f7f7f7; padding: 0.6em; font-size: 0.8em; overflow-x: auto; }
"""


def _go():
    try:
        import plotly.graph_objects as go
    except ImportError:  # pragma: no cover - plotly is the optional "plot" extra
        raise OpahError("opah.report needs plotly (pip install 'opah[plot]')") from None
    return go


def _names(res) -> tuple[str, str]:
    """The names (r_k) of the optimal curve and of its pair (the plan has a pair)."""
    cmp_ = res.comparison()
    return str(cmp_.optimal.name), str(cmp_.pair.name)


_MISSING = object()


def _surfaces(res, developable=True, cache=None):
    """(ruled surface, developable surface or None) of the chosen pair, computed once.

    The developable partner is a 1-D search with clearance checks (≈ 0.5 s), so the page
    builders share one result through ``cache`` (a dict).
    """
    cache = {} if cache is None else cache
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
    e = 1.8 * side / np.linalg.norm(side) + np.array([0.0, 0.0, 0.8])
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
    go = _go()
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
    for k, poly in enumerate(sc.polygons()):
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
        name, other = _names(res)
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
        ruled, dev = _surfaces(res, developable, _cache)
        surfaces: list[tuple[str, Any, str, bool | str]] = [
            ("ruled surface", ruled, "#9ecae1", True)
        ]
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
        .developability(t)`` at t = linspace(0, 1, nt); None without a chosen pair.
    """
    go = _go()
    res = as_result(result)
    if res.pair is None:
        return None
    t = np.linspace(0.0, 1.0, int(nt))
    fig = go.Figure()
    ruled, dev = _surfaces(res, True, _cache)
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


def _as_pair(trajectories):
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

    go = _go()
    a, b = _as_pair(trajectories)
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
    from scipy.cluster import hierarchy

    go = _go()
    res = as_result(result)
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


def _fmt_limits(arr) -> str:
    arr = np.atleast_1d(np.asarray(arr, dtype=float))
    if np.allclose(arr, arr[0]):
        return f"{arr[0]:.4g}"
    return "(" + ", ".join(f"{v:.4g}" for v in arr) + ")"


def _law_text(traj) -> str:
    info = getattr(traj, "info", None) or {}
    law = getattr(traj, "law", None)
    if law == "trapezoidal":
        f = info.get("accel_fraction")
        return (
            "trapezoidal (as MATLAB's trapveltraj: accelerate, cruise, decelerate; stops at each "
            f"waypoint; acceleration time {f:.3g} of each segment)"
            if f is not None
            else "trapezoidal"
        )
    if law == "time_optimal":
        return "time-optimal (TOPP-RA along the spline through the IK solutions; no stops)"
    if law == "jerk_limited":
        return "jerk-limited (Ruckig, straight joint segments, stops at each waypoint)"
    return html.escape(str(law or "given"))


def profiles_caption(trajectories, names=("path", "its pair")) -> str:
    """One paragraph: time law, placement, durations and limits of the trajectories."""
    a, b = _as_pair(trajectories)
    info = getattr(a, "info", None) or {}
    parts = [f"Time law: {_law_text(a)}."]
    pl = info.get("placement")
    if pl is not None:
        parts.append(f"Placement of the scenario in the Gen3 base frame: {html.escape(repr(pl))}.")
    durs = [f"{html.escape(names[0])} {float(a.t[-1] - a.t[0]):.3f} s"]
    if b is not None:
        durs.append(f"{html.escape(names[1])} {float(b.t[-1] - b.t[0]):.3f} s")
    parts.append("Duration: " + ", ".join(durs) + ".")
    if "max_velocity" in info and "max_acceleration" in info:
        parts.append(
            f"Limits: |q̇| ≤ {_fmt_limits(info['max_velocity'])} rad/s, |q̈| ≤ "
            f"{_fmt_limits(info['max_acceleration'])} rad/s² per joint; peaks reached "
            f"{float(np.abs(a.qd).max()):.4f} rad/s, {float(np.abs(a.qdd).max()):.4f} rad/s²."
        )
    return "<p class='note'>" + " ".join(parts) + "</p>"


def _arm_table(arm) -> str:
    """The per-link clearance of the optimal path's motion (an ArmClearance)."""
    rows = [
        "<table><tr><th class='l'>link</th><th>min distance (mm)</th><th>certified bound (mm)"
        "</th><th>at t (s)</th><th>nearest obstacle (index)</th></tr>"
    ]
    near = arm.nearest.link
    for lc in arm.links:
        cls = " class='chosen'" if lc.link == near else ""
        ob = "–" if lc.obstacle_index is None else str(lc.obstacle_index)
        rows.append(
            f"<tr{cls}><td class='l'>{html.escape(lc.link)}</td><td>{lc.distance * 1e3:.2f}</td>"
            f"<td>{lc.lower_bound * 1e3:.2f}</td><td>{lc.time:.3f}</td><td>{ob}</td></tr>"
        )
    rows.append("</table>")
    return "".join(rows)


# --- tables --------------------------------------------------------------------------------


def _lam_cells(lam) -> str:
    return "".join(f"<td>{float(v):.4f}</td>" for v in lam)


def _pairs_table(res, top: int) -> str:
    c = res.candidates
    if not len(c.get("op_sum", [])):
        return "<p class='note'>No valid pair was kept.</p>"
    rows = np.flatnonzero(c["is_candidate"])[:top]
    chosen = None
    if res.pair is not None and len(rows):
        chosen = int(rows[0])
    head = (
        "<tr><th class='l'>R</th><th class='l'>R*</th><th>λ1</th><th>λ2</th><th>λ3</th>"
        "<th>λ1*</th><th>λ2*</th><th>λ3*</th><th>L(R)</th><th>L(R*)</th><th>OP(R)</th>"
        "<th>OP(R*)</th><th>OP_sum</th><th>clearance(R)</th><th>clearance(R*)</th></tr>"
    )
    body = []
    for i in rows:
        k = int(c["polygon"][i])
        cls = " class='chosen'" if i == chosen else ""
        body.append(
            f"<tr{cls}><td class='l'>{html_name(res.curve_name(k))}</td>"
            f"<td class='l'>{html_name(res.curve_name(k, True))}</td>"
            f"{_lam_cells(c['shape'][i])}{_lam_cells(c['partner_shape'][i])}"
            f"<td>{c['length'][i]:.4f}</td><td>{c['partner_length'][i]:.4f}</td>"
            f"<td>{c['op'][i]:.4f}</td><td>{c['partner_op'][i]:.4f}</td>"
            f"<td>{c['op_sum'][i]:.4f}</td><td>{c['clearance'][i]:.4f}</td>"
            f"<td>{c['partner_clearance'][i]:.4f}</td></tr>"
        )
    n_cand = int(np.sum(c["is_candidate"]))
    caption = (
        f"<p class='note'>The {len(rows)} best of the {n_cand} pair candidates (both curves in "
        f"one cluster) among the {len(c['op_sum'])} best valid pairs by OP_sum; the chosen "
        "pair is highlighted.</p>"
    )
    return caption + f"<table id='pairs'>{head}{''.join(body)}</table>"


def comparison_rows(result) -> list[dict]:
    """The rows of the CBC comparison (as the paper's Tables II/IV/VI) of a plan.

    Returns:
        A list of dicts with label, shape (3,), length, op, clearance: the rows of
        :meth:`opah.PlanResult.comparison` (empty without a chosen pair).
    """
    cmp_ = as_result(result).comparison()
    return [] if cmp_ is None else [r.to_dict() for r in cmp_.rows]


def _comparison_table(res) -> str:
    cmp_ = res.comparison()
    if cmp_ is None:
        return ""
    head = (
        "<tr><th class='l'>curve</th><th>λ1</th><th>λ2</th><th>λ3</th><th>length</th>"
        "<th>OP</th><th>clearance</th></tr>"
    )
    body = []
    for r in cmp_.rows:
        if r.name is not None:
            lab_html = html_name(r.name) + html.escape(r.label.removeprefix(r.name))
        else:
            lab_html = html.escape(r.label)
        cls = " class='chosen'" if r is cmp_.optimal else ""
        body.append(
            f"<tr{cls}><td class='l'>{lab_html}</td>{_lam_cells(r.shape)}"
            f"<td>{r.length:.4f}</td><td>{r.op:.4f}</td><td>{r.clearance:.4f}</td></tr>"
        )
    note = ""
    if not cmp_.cbc_valid:
        note = "<p class='bad'>The CBC of this polygon violates the clearance margin.</p>"
    return f"<table id='comparison'>{head}{''.join(body)}</table>{note}"


def _cbc_table(res) -> str:
    cbc = res.cbc
    if not len(cbc.get("length", [])):
        return ""
    counts = res.counts
    head = (
        "<tr><th class='l'>polygon</th><th class='l'>curves</th><th>CBC length</th>"
        "<th>CBC OP</th><th>CBC clearance</th><th class='l'>CBC valid</th>"
        "<th>valid curves</th><th>valid pairs</th></tr>"
    )
    body = []
    for k in range(len(cbc["length"])):
        vc = counts.get("valid_curves")
        vp = counts.get("valid_pairs")
        body.append(
            f"<tr><td class='l'>{k + 1}</td><td class='l'>{html_name(res.curve_name(k))}, "
            f"{html_name(res.curve_name(k, True))}</td><td>{cbc['length'][k]:.4f}</td>"
            f"<td>{cbc['op'][k]:.4f}</td><td>{cbc['clearance'][k]:.4f}</td>"
            f"<td class='l'>{'yes' if cbc['valid'][k] else 'no'}</td>"
            f"<td>{'' if vc is None else int(vc[k])}</td><td>{'' if vp is None else int(vp[k])}</td></tr>"
        )
    return f"<table id='cbc'>{head}{''.join(body)}</table>"


def _surface_summary(res, cache) -> str:
    if res.pair is None:
        return ""
    out = []
    ruled, dev = _surfaces(res, True, cache)
    for label, s in (("ruled", ruled), ("developable", dev)):
        if s is None:
            out.append(f"<li>{label}: no developable partner clears the obstacles</li>")
            continue
        d = surface_summary(s)
        out.append(
            f"<li>{label} surface: λ_A = ({', '.join(f'{v:.4f}' for v in d['shape_a'])}), "
            f"λ_B = ({', '.join(f'{v:.4f}' for v in d['shape_b'])}); max |Δ| = "
            f"{d['max_abs_developability']:.4e} at t = {d['t_at_max']:.4f}; max |Δ| / H = "
            f"{d['relative_developability']:.3e}; developable: "
            f"{'yes' if d['developable'] else 'no'}</li>"
        )
    return "<ul>" + "".join(out) + "</ul>"


# --- the page ------------------------------------------------------------------------------


def report_html(
    result,
    trajectories=None,
    *,
    time_optimal=None,
    arm=None,
    top: int = 10,
    title: str | None = None,
) -> str:
    """The report page as one HTML string (see :func:`write_report`)."""
    import plotly.io as pio
    from plotly.offline import get_plotlyjs

    res = as_result(result)
    sc = res.scenario
    title = title or f"opah plan — {sc.name or 'scenario'}"
    config = {"displaylogo": False, "responsive": True}

    def fig_div(fig, div_id):
        return pio.to_html(
            fig,
            include_plotlyjs=False,
            include_mathjax=False,
            full_html=False,
            div_id=div_id,
            config=config,
        )

    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title><style>{_CSS}</style>",
        # plotly.js inlined: the page fetches nothing.
        f"<script type='text/javascript'>{get_plotlyjs()}</script>",
        "</head><body>",
        f"<h1>{html.escape(title)}</h1>",
    ]
    status = html.escape(res.status)
    if res.ok and res.pair is not None:
        name, other = _names(res)
        parts.append(
            f"<p>Status: <b>{status}</b>. Optimal path {html_name(name)} (polygon "
            f"{res.pair.polygon + 1}), its pair {html_name(other)}; OP_sum = "
            f"{res.pair.op_sum:.4f}.</p>"
        )
    else:
        parts.append(
            f"<p class='bad'>Status: <b>{status}</b> — {html.escape(res.reason or '')}</p>"
        )
    s = res.settings
    parts.append(
        "<p class='note'>"
        + html.escape(
            f"{s.get('curves', 0):,} curves ({s.get('samples', '?')} pairs per polygon, seed "
            f"{s.get('seed', '?')}), clearance margin {sc.margin:g}, tool radius "
            f"{sc.tool_radius:g}, weights α = {tuple(sc.weights)}, normalisation "
            f"{sc.normalize}; {res.timings.get('total', 0.0):.2f} s."
        )
        + "</p>"
    )
    parts.append("<h2>Scene</h2>")
    parts.append(
        "<p class='note'>Obstacles, every polygon's classical curve (CBC, faint), the optimal "
        "curve (red), its pair (blue, dashed), their control polygon and the robot-pose ruled "
        "surface between them. Click legend entries to show or hide them.</p>"
    )
    cache: dict = {}
    parts.append(fig_div(scene_figure(res, _cache=cache), "scene3d"))
    if res.ok:
        parts.append("<h2>Optimal path against the CBC (as the paper's Tables II, IV, VI)</h2>")
        parts.append(_comparison_table(res))
    parts.append("<h2>Best pairs (as the paper's Table I)</h2>")
    parts.append(_pairs_table(res, top))
    parts.append("<h2>Every polygon's classical curve</h2>")
    parts.append(_cbc_table(res))
    if res.ok:
        parts.append("<h2>Robot-pose ruled surfaces</h2>")
        parts.append(_surface_summary(res, cache))
        parts.append(fig_div(surface_figure(res, _cache=cache), "developability"))
    dendro = dendrogram_figure(res)
    if dendro is not None:
        parts.append("<h2>Clustering of the best pairs (dendrogram)</h2>")
        parts.append(
            "<p class='note'>Ward linkage of the kept curves' feature vectors (mean curvature, "
            "mean |torsion|, length); a pair whose two curves fall in one cluster at the cut "
            "is a pair candidate.</p>"
        )
        parts.append(fig_div(dendro, "dendrogram"))
    names = _names(res) if res.ok else ("path", "its pair")
    if trajectories is not None:
        parts.append("<h2>Joint profiles</h2>")
        parts.append(profiles_caption(trajectories, names))
        parts.append(fig_div(profiles_figure(trajectories, names), "joints"))
    if time_optimal is not None:
        parts.append("<h2>Time-optimal joint profiles</h2>")
        parts.append(profiles_caption(time_optimal, names))
        parts.append(fig_div(profiles_figure(time_optimal, names), "joints_time_optimal"))
    if arm is not None:
        parts.append("<h2>Whole-arm clearance</h2>")
        verdict = "" if arm.margin is None else (" — keeps the margin" if arm.ok else " — violates")
        parts.append(
            "<p class='note'>"
            + html.escape(
                "Distance of every Kinova Gen3 link (capsules containing Kinova's collision "
                "meshes) from the obstacles over the optimal path's motion, certified between "
                "the samples (conservative advancement); metres in the robot's base frame. "
                f"{arm.reason()}{verdict}."
            )
            + "</p>"
        )
        parts.append(_arm_table(arm))
    parts.append("<h2>Scenario</h2>")
    parts.append(f"<pre>{html.escape(sc.summary())}</pre>")
    parts.append(
        f"<p class='note'>Written by opah; the scenario as JSON:</p><pre>"
        f"{html.escape(json.dumps(sc.to_dict()))}</pre>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(
    result, path, trajectories=None, *, time_optimal=None, arm=None, top: int = 10, title=None
) -> Path:
    """Writes the offline HTML report of a plan.

    Args:
        result: an :class:`opah.PlanResult` (read a file ``opah plan --out`` wrote with
            :meth:`opah.PlanResult.from_json`).
        path: the HTML file to write (its directory must exist).
        trajectories: the chosen pair's joint trajectories, optional: a JointTrajectory (any
            object with ``t`` (m,), ``q``, ``qd``, ``qdd`` (m, n)) or a pair (the optimal
            curve's, its partner's).
        time_optimal: the same for the time-optimal law (its own section), optional.
        arm: an :class:`opah.robot.ArmClearance` of the optimal path's motion, optional.
        top: rows of the best-pairs table.
        title: the page title (default from the scenario's name).

    Returns:
        The path written. An infeasible result gives a page with the scene and the reason.
    """
    p = Path(path)
    _atomic.write_text(
        p,
        report_html(result, trajectories, time_optimal=time_optimal, arm=arm, top=top, title=title),
    )
    return p
