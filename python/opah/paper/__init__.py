"""Everything about reproducing the paper (Bulut, Robotica 2022): its figure set and the
``opah figures`` driver (:mod:`opah.paper.figures`).

Dependency rule: :mod:`opah.paper` may use the planner, the figures, the robot and the
surfaces; none of those imports :mod:`opah.paper`.
"""
