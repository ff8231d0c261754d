"""A self-contained, offline HTML report of a plan (``opah report RESULT.json``; plotly).

One file, no network: plotly.js is inlined once in the page's head (plotly's own bundle,
``plotly.offline.get_plotlyjs()``), there are no ``<script src=...>`` tags, no fonts, images
or styles from elsewhere, and MathJax is off. The page holds

- the 3-D scene (:func:`scene_figure`): the obstacles (points as markers, solids as meshes),
  every candidate polygon's CBC (faint), the chosen curve and its pair partner, their control
  polygon, and the robot-pose ruled surface of the pair as a mesh (the best developable one
  too, hidden until clicked in the legend). plotly draws it with WebGL; a browser without
  WebGL (or without JavaScript) shows a matplotlib image of the same scene instead, embedded
  as a PNG data URI (:mod:`opah.report.fallback`);
- the table of the best pair candidates (as the paper's Table I) and the comparison of the
  optimal path with its pair and the CBC (as Tables II/IV/VI), then every polygon's CBC;
- the developability degree Δ(t) of the surface(s);
- the dendrogram of the clustering;
- the joint position, velocity and acceleration profiles when trajectories are given
  (captioned with the time law, placement, durations and limits), the time-optimal ones
  too, and the whole-arm clearance table when given.

Coordinates are in scenario units, joint angles in rad, time in s.
"""

from .figures import dendrogram_figure, profiles_figure, scene_figure, surface_figure
from .page import report_html, write_report
from .tables import comparison_rows as comparison_rows  # the rows as dicts, kept for callers
from .tables import profiles_caption

__all__ = [
    "dendrogram_figure",
    "profiles_caption",
    "profiles_figure",
    "report_html",
    "scene_figure",
    "surface_figure",
    "write_report",
]
