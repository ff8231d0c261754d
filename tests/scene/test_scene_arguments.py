"""``Scene`` and ``as_scene``: each bad argument named word for word (the array's name, the
entry by its index), every accepted form giving the same obstacles, a scene's dict and repr,
and a pickled scene answering as the original (the point-to-point distance, numpy)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from opah.errors import ArrayShapeError, OpahError
from opah.scene import Point, Scene, Sphere
from opah.scene.clearance import point_clearance
from opah.scene.scene import as_scene

SCENE = "scene: expected a Scene, an obstacle, a list of obstacles or an (n, 3) array of points"


@pytest.mark.parametrize(
    ("make", "cls", "message"),
    [
        (
            lambda: Scene(np.zeros((2, 2))),
            ArrayShapeError,
            "obstacles: expected an array of shape (n, 3), got (2, 2)",
        ),
        (
            lambda: Scene.from_points(np.zeros((2, 2))),
            ArrayShapeError,
            "points: expected an array of shape (n, 3), got (2, 2)",
        ),
        (
            lambda: Scene([Point([0, 0, 0]), 5]),
            OpahError,
            "obstacles[1]: expected an Obstacle or a dict, got int",
        ),
        (
            lambda: Scene([{"type": "sphere", "center": [0, 0, 0]}]),
            OpahError,
            "obstacles[0].radius: missing for an obstacle of type 'sphere'",
        ),
        (lambda: as_scene("abc"), OpahError, f"{SCENE}, got str"),
        (lambda: as_scene(5), OpahError, f"{SCENE}, got int"),
        (lambda: as_scene({"obstacles": []}), OpahError, f"{SCENE}, got dict"),
    ],
)
def test_a_bad_scene_argument_is_named(make, cls, message):
    with pytest.raises(OpahError) as e:
        make()
    assert type(e.value) is cls and str(e.value) == message


def test_every_form_of_a_scene_holds_the_same_obstacles():
    pts = np.array([[1.0, 2.0, 3.0], [-1.0, 0.5, 2.0]])
    want = [("point", list(p)) for p in pts]
    for scene in (
        Scene(pts),
        Scene.from_points(pts),
        Scene([Point(p) for p in pts]),
        Scene([{"type": "point", "at": list(p)} for p in pts]),
        as_scene(pts),
        as_scene([Point(p) for p in pts]),
        Scene.from_dict({"obstacles": [{"type": "point", "at": list(p)} for p in pts]}),
        Scene.from_dict([{"type": "point", "at": list(p)} for p in pts]),  # a bare list
    ):
        assert [(ob.TYPE, ob.at.tolist()) for ob in scene] == want
        assert len(scene) == 2 and scene[1].at.tolist() == list(pts[1])
    one = Sphere([0.0, 0.0, 0.0], 1.0)
    s = as_scene(one)
    assert isinstance(s, Scene) and s.obstacles == (one,)
    assert as_scene(s) is s
    assert len(Scene.from_dict({})) == 0 and len(Scene()) == 0


def test_a_scene_is_written_and_pickled_as_its_obstacles():
    s = Scene([Point([1.0, 2.0, 3.0]), Sphere([0.0, 0.0, 0.0], 0.5)])
    assert repr(Scene([Point([1, 2, 3])])) == "Scene([Point(at=[1.0, 2.0, 3.0])])"
    assert s.to_dict() == {
        "obstacles": [
            {"type": "point", "at": [1.0, 2.0, 3.0]},
            {"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.5},
        ]
    }
    back = pickle.loads(pickle.dumps(s))
    assert back.to_dict() == s.to_dict()
    # The rebuilt hierarchy answers: a point √20 − 0.5 from the sphere, √6 from the point
    # obstacle; the bound is certified (≤ the truth) and within 1e-9 × its scale of it.
    q = np.array([0.0, 4.0, 2.0])
    want = min(np.linalg.norm(q - [1, 2, 3]), np.linalg.norm(q) - 0.5)
    got = point_clearance(q, back)
    assert want - 1e-8 <= got <= want and got == point_clearance(q, s)
