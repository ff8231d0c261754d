"""What the figures (:mod:`opah.plot`, matplotlib) and the HTML report (:mod:`opah.report`,
plotly) share, so that both name and colour things alike.

* The paper's curve names: ``r_14`` (optionally followed by text, as in ``"r_14 (optimal)"``)
  written as mathtext ``$r_{14}$`` for matplotlib and as ``r<sub>14</sub>`` for HTML.
* :data:`PALETTE`: matplotlib's default colour cycle (``C0`` … ``C9``, "tab10") as hex, for
  plotly. The matplotlib figures keep the ``Cn`` names, which follow the user's style sheet.
"""

from __future__ import annotations

import html
import re

#: matplotlib's default property cycle ("tab10"): PALETTE[k] is the colour of "Ck".
PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)

_CURVE_NAME = re.compile(r"^r_(\d+)(.*)$", re.DOTALL)


def split_curve_name(name: str) -> tuple[str, str] | None:
    """``"r_14 (optimal)"`` -> ``("14", " (optimal)")``; None for text that is not r_k."""
    m = _CURVE_NAME.match(name)
    return (m.group(1), m.group(2)) if m else None


def tex_name(name: str) -> str:
    """r_14 -> mathtext ``$r_{14}$`` (the paper's curve names); other text is kept."""
    parts = split_curve_name(name)
    return f"$r_{{{parts[0]}}}${parts[1]}" if parts else name


def html_name(name: str) -> str:
    """r_14 -> ``r<sub>14</sub>``; the rest of the text, or any other text, HTML-escaped."""
    parts = split_curve_name(name)
    if parts is None:
        return html.escape(name)
    return f"r<sub>{parts[0]}</sub>{html.escape(parts[1])}"
