"""Scenes beyond the paper, shipped with the package: ``opah.examples.scene("wall_hole")``.

Five scenario files (``opah/data/scenes/*.toml``, metres) in which the straight start–goal
segment (the chord) is blocked, so that a planner has to go around something:

========================  ============================================================
``wall_hole``             a wall with a 16 cm square hole 32 cm off the chord
``narrow_slot``           a wall with a horizontal slot leaving a 2 cm corridor
``random_spheres``        50 spheres (numpy seed 7), one of them on the chord
``bug_trap``              the start inside a cup whose opening faces away from the goal
``shelf``                 a two-level shelf in front of a Kinova Gen3 (base frame)
========================  ============================================================

Each file's first comment lines say what makes it hard; ``data/scenes/README.md`` lists
them too. ``benches/peers/make_scenes.py`` in the source tree wrote them.
"""

from __future__ import annotations

from importlib import resources

from .errors import OpahError
from .scenario import Scenario

__all__ = ["SCENES", "scene", "scene_path"]

#: The names of the shipped scenes, in the order of the table above.
SCENES = ("wall_hole", "narrow_slot", "random_spheres", "bug_trap", "shelf")


def scene_path(name: str):
    """The ``importlib.resources`` path of a shipped scene's TOML file."""
    if name not in SCENES:
        raise OpahError(f"scene: unknown scene {name!r}; expected one of {', '.join(SCENES)}")
    return resources.files("opah").joinpath("data").joinpath("scenes").joinpath(f"{name}.toml")


def scene(name: str, **changes) -> Scenario:
    """The :class:`opah.Scenario` of a shipped scene (``changes`` override fields).

    Example:
        >>> sc = scene("shelf")
        >>> sc.units, len(sc.obstacles), sc.margin
        ('m', 6, 0.1)
    """
    with resources.as_file(scene_path(name)) as p:
        sc = Scenario.from_file(p)
    sc = sc.replace(source=None)
    return sc.replace(**changes) if changes else sc
