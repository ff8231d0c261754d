"""The Pareto front of a sweep as figures a reader can scan: the six 2-D projections of the
four objectives (O_J, O_κ, O_d, O_L) and a parallel-coordinates view, with the chosen pair
marked (plotly).

The front is a :class:`opah.engine.Front` (``opah.sweep(...).pareto``: the ε-dominance
archive by default, or the exact front). Marked curves are given by their objectives, e.g.
:func:`pair_objectives` of a plan's chosen pair, computed the way a sweep computes them, so
a chosen curve that lies on the front sits on one of its points. O_J and O_κ span decades, so
their axes are logarithmic where every value is positive.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from ..engine.reducers.front import OBJECTIVES
from ..evaluate import batch_metrics
from .figures import plotly_go

LABELS = ("O_J (jerk)", "O_κ (curvature)", "O_d (distance)", "O_L (length)")


def pair_objectives(result) -> tuple[np.ndarray, tuple[str, str]]:
    """((2, 4) objectives of the chosen pair's optimal curve and partner, (their names)).

    ``result``: an :class:`opah.PlanResult` with a pair. The metrics come from
    :func:`opah.batch_metrics` on the pair's own polygon, as in a sweep.
    """
    from .figures import pair_names

    pair = result.pair
    cp = np.ascontiguousarray(pair.best.control_points, dtype=np.float64)  # its polygon
    shapes = np.array([pair.best.shape, pair.other.shape], dtype=float)
    met = batch_metrics(cp, shapes, domain="any")
    return np.stack([met[n] for n in OBJECTIVES], axis=1), pair_names(result)


def _log_axis(values: np.ndarray) -> bool:
    v = values[np.isfinite(values)]
    return len(v) > 1 and bool((v > 0).all()) and v.max() / v.min() > 100


def pareto_figure(front, marked=None, names=("chosen", "its pair")):
    """A plotly Figure: the 2-D projections of the front on every pair of objectives (2 × 3
    panels), the ``marked`` curves ((k, 4) objectives, named by ``names``) as stars."""
    from plotly.subplots import make_subplots

    go = plotly_go()
    obj = np.asarray(front.objectives, dtype=float).reshape(-1, 4)
    mk = None if marked is None else np.asarray(marked, dtype=float).reshape(-1, 4)
    pairs = list(combinations(range(4), 2))
    fig = make_subplots(rows=2, cols=3, horizontal_spacing=0.08, vertical_spacing=0.14)
    kind = "ε-dominance archive" if getattr(front, "widths", None) is not None else "exact front"
    hover = [
        f"polygon {p + 1}, sample {s}, side {'λ*' if d else 'λ'}"
        for p, s, d in zip(front.polygon, front.sample, front.side, strict=True)
    ]
    both = obj if mk is None else np.concatenate([obj, mk])
    for n, (i, j) in enumerate(pairs):
        row, col = n // 3 + 1, n % 3 + 1
        fig.add_trace(
            go.Scattergl(
                x=obj[:, i],
                y=obj[:, j],
                mode="markers",
                marker={"size": 4, "color": "#4c72b0", "opacity": 0.6},
                name=f"front ({kind}, {len(obj):,} curves)",
                legendgroup="front",
                showlegend=n == 0,
                text=hover,
                hoverinfo="text+x+y",
            ),
            row=row,
            col=col,
        )
        if mk is not None:
            for m in range(len(mk)):
                fig.add_trace(
                    go.Scatter(
                        x=mk[m : m + 1, i],
                        y=mk[m : m + 1, j],
                        mode="markers",
                        marker={
                            "size": 13,
                            "symbol": "star",
                            "color": ("#d62728", "#1f77b4")[m % 2],
                            "line": {"width": 1, "color": "black"},
                        },
                        name=names[m] if m < len(names) else f"marked {m + 1}",
                        legendgroup=f"marked{m}",
                        showlegend=n == 0,
                    ),
                    row=row,
                    col=col,
                )
        fig.update_xaxes(
            title_text=LABELS[i],
            type="log" if _log_axis(both[:, i]) else "linear",
            row=row,
            col=col,
        )
        fig.update_yaxes(
            title_text=LABELS[j],
            type="log" if _log_axis(both[:, j]) else "linear",
            row=row,
            col=col,
        )
    fig.update_layout(
        height=720,
        title="Pareto front of the valid curves: every pair of objectives (all minimised)",
        legend={"orientation": "h", "y": -0.08},
        margin={"l": 60, "r": 20, "t": 60, "b": 60},
    )
    return fig


def parallel_figure(front, marked=None, names=("chosen", "its pair")):
    """A plotly Figure: parallel coordinates of the front's four objectives (each axis from
    its own min to max), the ``marked`` curves drawn in red on top."""
    go = plotly_go()
    obj = np.asarray(front.objectives, dtype=float).reshape(-1, 4)
    mk = np.zeros((0, 4)) if marked is None else np.asarray(marked, dtype=float).reshape(-1, 4)
    allv = np.concatenate([obj, mk])
    flag = np.concatenate([np.zeros(len(obj)), np.ones(len(mk))])
    dims = [
        {
            "label": LABELS[d],
            "values": np.log10(allv[:, d]) if _log_axis(allv[:, d]) else allv[:, d],
        }
        for d in range(4)
    ]
    for d in range(4):
        if _log_axis(allv[:, d]):
            dims[d]["label"] += " [log10]"
    fig = go.Figure(
        go.Parcoords(
            line={
                "color": flag,
                "colorscale": [[0, "rgba(76,114,176,0.25)"], [1, "#d62728"]],
                "cmin": 0,
                "cmax": 1,
            },
            dimensions=dims,
        )
    )
    marked_text = ", ".join(names[: len(mk)]) if len(mk) else "none"
    fig.update_layout(
        height=420,
        title=f"Parallel coordinates of the front ({len(obj):,} curves; red: {marked_text})",
        margin={"l": 60, "r": 40, "t": 80, "b": 30},
    )
    return fig


def pareto_section(result, front, fig_div) -> list[str]:
    """The report page's HTML parts for ``front``: a heading, a note, both figures."""
    import html

    marked, names = (None, ("chosen", "its pair"))
    if result.ok and result.pair is not None:
        marked, names = pair_objectives(result)
    if front.widths is not None:
        eps = ", ".join(f"{w:.3g}" for w in front.widths)
        what = (
            f"an ε-dominance archive (ε = {eps} in O_J, O_κ, O_d, O_L): every front curve is "
            "within ε of one shown, and none shown is dominated"
        )
    else:
        what = "the exact non-dominated set"
    note = (
        f"{len(front):,} valid curves of a sweep of this scenario, {what}. Stars: the chosen "
        "curve (red) and its pair (blue), which need not lie on the front: the plan ranks by "
        "OP, a weighted sum."
    )
    return [
        "<h2>Pareto front of the valid curves</h2>",
        f"<p class='note'>{html.escape(note)}</p>",
        fig_div(pareto_figure(front, marked, names), "pareto"),
        fig_div(parallel_figure(front, marked, names), "parcoords"),
    ]
