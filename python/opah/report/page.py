"""The report page: one self-contained HTML file of a plan (see :mod:`opah.report`)."""

from __future__ import annotations

import html
import json
from pathlib import Path

from .. import _atomic
from ..planning.result import as_result
from ..style import html_name
from .fallback import fallback_png, scene_html
from .figures import (
    dendrogram_figure_of,
    pair_names,
    profiles_figure,
    scene_figure,
    surface_figure_of,
)
from .pareto import pareto_section
from .tables import (
    arm_table,
    cbc_table,
    comparison_table,
    pairs_table,
    profiles_caption,
    route_table,
    surface_table,
)

__all__ = ["report_html", "write_report"]

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em auto;
       max-width: 1200px; color: #222; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.55em; text-align: right; }
th { background: #f2f2f2; } td.l, th.l { text-align: left; }
tr.chosen td { background: #fff3cd; font-weight: 600; }
.note { color: #555; font-size: 0.9em; } .bad { color: #b00; }
pre { background: #f7f7f7; padding: 0.6em; font-size: 0.8em; overflow-x: auto;
      white-space: pre-wrap; overflow-wrap: anywhere; }
"""


def report_html(
    result,
    trajectories=None,
    *,
    time_optimal=None,
    arm=None,
    top: int = 10,
    title: str | None = None,
    front=None,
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
        name, other = pair_names(res)
        parts.append(
            f"<p>Status: <b>{status}</b>. Optimal path {html_name(name)} (polygon "
            f"{res.pair.polygon + 1}), its pair {html_name(other)}; OP_sum = "
            f"{res.pair.op_sum:.4f}.</p>"
        )
    elif res.ok and res.path is not None:  # the route stage: one path, no pair
        path = res.path
        joins = f", joins {'/'.join(path.continuity)}" if len(path) > 1 else ""
        parts.append(
            f"<p>Status: <b>{status}</b>. A route of {len(path)} segment(s) (family "
            f"{html.escape(repr(res.settings.get('family', 'route')))}), length "
            f"{path.length():.6g}{joins}.</p>"
        )
    else:
        parts.append(
            f"<p class='bad'>Status: <b>{status}</b> — {html.escape(res.reason or '')}</p>"
        )
    route = res.pair is None and res.route_path is not None
    if arm is not None:
        # The arm's verdict beside the plan's: a plan can be ok for the end effector while a
        # link touches an obstacle.
        if arm.collides or arm.ok is False:
            parts.append(f"<p class='bad'>Whole arm: <b>{html.escape(arm.reason())}</b></p>")
        else:
            parts.append(f"<p>Whole arm: {html.escape(arm.reason())}.</p>")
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
    scene = scene_figure(res, _cache=cache)
    eye = scene.layout.scene.camera.eye.to_plotly_json()
    parts.append(scene_html(scene, fallback_png(res, eye), "scene3d", config))
    if route:
        parts.append("<h2>Route segments</h2>")
        parts.append(route_table(res))
    if res.ok and not route:
        parts.append("<h2>Optimal path against the CBC (as the paper's Tables II, IV, VI)</h2>")
        parts.append(comparison_table(res))
    if not route:
        parts.append("<h2>Best pairs (as the paper's Table I)</h2>")
        parts.append(pairs_table(res, top))
        parts.append("<h2>Every polygon's classical curve</h2>")
        parts.append(cbc_table(res))
    if res.ok and not route:
        parts.append("<h2>Robot-pose ruled surfaces</h2>")
        parts.append(surface_table(res, cache))
        developability = surface_figure_of(res, cache=cache)
        if developability is not None:  # None for the chord, whose pair spans no surface
            parts.append(fig_div(developability, "developability"))
    dendro = dendrogram_figure_of(res)
    if dendro is not None:
        parts.append("<h2>Clustering of the best pairs (dendrogram)</h2>")
        parts.append(
            "<p class='note'>Ward linkage of the kept curves' feature vectors (mean curvature, "
            "mean |torsion|, length); a pair whose two curves fall in one cluster at the cut "
            "is a pair candidate.</p>"
        )
        parts.append(fig_div(dendro, "dendrogram"))
    names = ("route", "") if route else pair_names(res) if res.ok else ("path", "its pair")
    if front is not None:
        parts.extend(pareto_section(res, front, fig_div))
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
        tools = sorted({lc.link.split(":")[1] for lc in arm.links if lc.link.startswith("tool:")})
        tool = f" and of the tool on its flange ({', '.join(tools)})" if tools else ""
        parts.append(
            "<p class='note'>"
            + html.escape(
                f"Signed distance of every Kinova Gen3 link{tool} (capsules containing the "
                "collision meshes; negative: the link enters an obstacle by that depth) from "
                f"the obstacles over the {'route' if route else 'optimal path'}'s motion: "
                "measured minimum and certified bound between the samples (conservative "
                "advancement), in mm. "
                f"{arm.reason()}{verdict}."
            )
            + "</p>"
        )
        parts.append(arm_table(arm))
    parts.append("<h2>Scenario</h2>")
    parts.append(f"<pre>{html.escape(sc.summary())}</pre>")
    parts.append(
        f"<p class='note'>Written by opah; the scenario as JSON:</p><pre>"
        f"{html.escape(json.dumps(sc.to_dict()))}</pre>"
    )
    parts.append("</body></html>")
    return "\n".join(parts)


def write_report(
    result,
    path,
    trajectories=None,
    *,
    time_optimal=None,
    arm=None,
    top: int = 10,
    title=None,
    front=None,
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
        front: a sweep's Pareto front (``opah.sweep(...).pareto``), optional: its 2-D
            projections and parallel coordinates, the chosen pair marked.

    Returns:
        The path written. An infeasible result gives a page with the scene and the reason.
    """
    text = report_html(
        result,
        trajectories,
        time_optimal=time_optimal,
        arm=arm,
        top=top,
        title=title,
        front=front,
    )
    return _atomic.write_text(Path(path), text)
