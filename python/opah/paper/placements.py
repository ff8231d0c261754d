"""Where the paper's examples sit in front of a Kinova Gen3 (``paper/data/paper_placements.json``).

The placements are data: a scenario named "paper example 1|2|3" (as
:func:`opah.examples.paper` names them) gets its example's placement when it is built
(:attr:`opah.Scenario.placement`, from :func:`opah.robot.shipped_placement`, which reads the
same file), so :func:`opah.robot.placement_for` finds it whatever has been imported.
"""

from __future__ import annotations

from ..errors import OpahError
from ..robot.placement import Placement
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
