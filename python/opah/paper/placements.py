"""Where the paper's examples sit in front of a Kinova Gen3 (``paper/data/paper_placements.json``).

Importing :mod:`opah.paper` registers them with :func:`opah.robot.register_placement`, so
:func:`opah.robot.placement_for` (the default of :func:`opah.plan`'s arm stage and of
:meth:`opah.PlanResult.joint_trajectory`) finds them by the scenario's name.
"""

from __future__ import annotations

from functools import partial

from ..errors import OpahError
from ..robot.placement import Placement, register_placement
from .datafiles import load

__all__ = ["paper_placement"]


def paper_placement(example) -> Placement:
    """The shipped placement of paper example 1, 2 or 3 in front of a Kinova Gen3.

    Under it, every point of the convex hull of the example's start, goal and obstacle points
    (so every candidate curve with λ in the non-negativity box, in particular the paper's
    optimal path) is reachable by :func:`opah.robot.gen3` within its joint limits by seeded IK
    from the home pose. See ``opah/paper/data/paper_placements.json`` for how it was chosen.
    """
    key = str(example)
    data = load("paper_placements.json")["examples"]
    if key not in data:
        raise OpahError(f"example: expected one of {sorted(data)}, got {example!r}")
    return Placement.from_dict(data[key])


for _k in ("1", "2", "3"):
    register_placement(f"paper example {_k}", partial(paper_placement, _k))
