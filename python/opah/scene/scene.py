"""A scene: a fixed collection of obstacles with the core's bounding-volume hierarchy."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping

import numpy as np

from .. import _core
from .._validate import points as _points
from ..errors import OpahError
from .kinds import Obstacle, Point

__all__ = ["Scene", "as_scene"]


class Scene:
    """A fixed collection of obstacles with a bounding-volume hierarchy (parry's BVH).

    Args:
        obstacles: any mix of :class:`Obstacle` objects (or their dicts), or an (n, 3)
            array of points (each a :class:`Point`). An obstacle's index in this list is
            the ``obstacle_index`` that clearance results report.

    The hierarchy is built once, here; a query costs about log(#leaves) per curve piece,
    not #leaves (scenes of ≤ 48 leaves are scanned directly, which is faster).
    """

    __slots__ = ("_core", "_obstacles")

    def __init__(self, obstacles: Iterable = ()):
        if isinstance(obstacles, np.ndarray):
            obstacles = [Point(p) for p in _points(obstacles, "obstacles")]
        items = []
        for i, ob in enumerate(obstacles):
            if isinstance(ob, Mapping):
                try:
                    ob = Obstacle.from_dict(ob)
                except OpahError as exc:
                    raise type(exc)(f"obstacles[{i}].{exc}") from None
            if not isinstance(ob, Obstacle):
                raise OpahError(
                    f"obstacles[{i}]: expected an Obstacle or a dict, got {type(ob).__name__}"
                )
            items.append(ob)
        self._obstacles = tuple(items)
        # Built now so a bad scene fails here, not at its first query.
        self._core = _core.SceneCore([ob._spec() for ob in self._obstacles])

    @classmethod
    def from_points(cls, pts) -> Scene:
        """A scene of point obstacles, one per row of ``pts`` (n, 3)."""
        return cls([Point(p) for p in _points(pts, "points")])

    @property
    def obstacles(self) -> tuple[Obstacle, ...]:
        return self._obstacles

    @property
    def core(self) -> _core.SceneCore:
        """The Rust scene with its hierarchy."""
        return self._core

    def __len__(self) -> int:
        return len(self._obstacles)

    def __iter__(self) -> Iterator[Obstacle]:
        return iter(self._obstacles)

    def __getitem__(self, i) -> Obstacle:
        return self._obstacles[i]

    def to_dict(self) -> dict:
        """``{"obstacles": [obstacle.to_dict(), ...]}``."""
        return {"obstacles": [ob.to_dict() for ob in self._obstacles]}

    @classmethod
    def from_dict(cls, d: Mapping) -> Scene:
        """The inverse of :meth:`to_dict`; also accepts a bare list of obstacle dicts."""
        obs = d.get("obstacles", []) if isinstance(d, Mapping) else d
        return cls(obs)

    def __repr__(self) -> str:
        return f"Scene({list(self._obstacles)!r})"

    def __reduce__(self):
        # The Rust hierarchy is rebuilt from the obstacles on unpickling.
        return (Scene, (self._obstacles,))


def as_scene(scene) -> Scene:
    """``scene`` as a :class:`Scene` (also accepts one obstacle, a list or an (n, 3) array)."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, Obstacle):
        return Scene([scene])
    if isinstance(scene, (str, bytes, Mapping)) or not isinstance(scene, (Iterable, np.ndarray)):
        raise OpahError(
            "scene: expected a Scene, an obstacle, a list of obstacles or an (n, 3) array of "
            f"points, got {type(scene).__name__}"
        )
    return Scene(scene)
