"""The HTML tables and captions of the report: best pairs, the optimal path against its pair
and the CBC, every polygon's CBC, the surfaces, a route's segments, the whole-arm clearance,
the joint profiles' time laws.
"""

from __future__ import annotations

import html

import numpy as np

from ..curve.surface import surface_summary
from ..planning.result import as_result
from ..style import html_name
from .figures import as_pair, pair_surfaces

__all__ = ["comparison_rows", "profiles_caption"]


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
        return "time-optimal (TOPP-RA along the PCHIP interpolant of the IK solutions; no stops)"
    if law == "jerk_limited":
        return "jerk-limited (Ruckig, straight joint segments, stops at each waypoint)"
    return html.escape(str(law or "given"))


def profiles_caption(trajectories, names=("path", "its pair")) -> str:
    """One paragraph: time law, placement, durations and limits of the trajectories."""
    a, b = as_pair(trajectories)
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


def arm_table(arm) -> str:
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


def pairs_table(res, top: int) -> str:
    c = res.candidates
    if not c.rows:
        return "<p class='note'>No valid pair was kept.</p>"
    rows = np.flatnonzero(c.is_candidate)[:top]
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
        k = int(c.polygon[i])
        cls = " class='chosen'" if i == chosen else ""
        body.append(
            f"<tr{cls}><td class='l'>{html_name(res.curve_name(k))}</td>"
            f"<td class='l'>{html_name(res.curve_name(k, True))}</td>"
            f"{_lam_cells(c.shape[i])}{_lam_cells(c.partner_shape[i])}"
            f"<td>{c.length[i]:.4f}</td><td>{c.partner_length[i]:.4f}</td>"
            f"<td>{c.op[i]:.4f}</td><td>{c.partner_op[i]:.4f}</td>"
            f"<td>{c.op_sum[i]:.4f}</td><td>{c.clearance[i]:.4f}</td>"
            f"<td>{c.partner_clearance[i]:.4f}</td></tr>"
        )
    n_cand = int(np.sum(c.is_candidate))
    caption = (
        f"<p class='note'>The {len(rows)} best of the {n_cand} pair candidates (both curves in "
        f"one cluster) among the {len(c.op_sum)} best valid pairs by OP_sum; the chosen "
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


def comparison_table(res) -> str:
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


def cbc_table(res) -> str:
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


def surface_table(res, cache) -> str:
    if res.pair is None:
        return ""
    out = []
    ruled, dev = pair_surfaces(res, True, cache)
    if ruled is None:
        return ""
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


def route_table(result) -> str:
    """A route's segments: start, end, λ, length and the joins' continuity."""
    path = as_result(result).path
    assert path is not None  # only for an ok route result
    rows = [
        "<table><tr><th>#</th><th>from</th><th>to</th><th>λ</th><th>length</th>"
        "<th>join after</th></tr>"
    ]
    joins = [*path.continuity, "—"]
    for i, seg in enumerate(path.segments):
        a, b = seg.control_points[0], seg.control_points[-1]
        cells = [
            str(i),
            "(" + ", ".join(f"{v:.6g}" for v in a) + ")",
            "(" + ", ".join(f"{v:.6g}" for v in b) + ")",
            "(" + ", ".join(f"{v:.4f}" for v in seg.shape) + ")",
            f"{seg.length():.6g}",
            joins[i],
        ]
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    rows.append("</table>")
    return "\n".join(rows)
