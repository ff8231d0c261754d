"""Everything about reproducing the paper (Bulut, Robotica 2022).

- :mod:`opah.paper.examples`: the scenarios of its Examples 1–3 (:func:`paper`) and the
  polygons of its curves r_k (:func:`polygon`);
- :mod:`opah.paper.reproduce`: its Tables I–VI recomputed (``opah reproduce``);
- :mod:`opah.paper.figures`: its figure set and the ``opah figures`` driver;
- :mod:`opah.paper.placements`: where each example sits in front of a Gen3
  (:func:`paper_placement`; the same data a scenario of an example's name gets as its
  :attr:`~opah.Scenario.placement`);
- :mod:`opah.paper.datafiles`: the shipped numbers (``opah/paper/data/*.json``).

Dependency rule: :mod:`opah.paper` may use the planner, the figures, the robot and the
surfaces; none of those imports :mod:`opah.paper`.
"""

from .examples import curve_number, paper, polygon, tables
from .placements import paper_placement

__all__ = ["curve_number", "paper", "paper_placement", "polygon", "tables"]
