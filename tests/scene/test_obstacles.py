"""Obstacle classes: validation (errors naming the argument or file), serialisation, meshes."""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import opah
from opah.scene import (
    Box,
    Capsule,
    ConvexHull,
    Mesh,
    Obstacle,
    Point,
    PointCloud,
    Scene,
    Sphere,
)

trimesh = pytest.importorskip("trimesh")


@pytest.mark.parametrize(
    ("make", "exc", "name"),
    [
        (lambda: Sphere([0, 0, 0], 0.0), opah.OpahError, "radius"),
        (lambda: Sphere([0, 0, 0], -1.0), opah.OpahError, "radius"),
        (lambda: Sphere([0, np.nan, 0], 1.0), opah.NonFiniteError, "center"),
        (lambda: Point([0, 0]), opah.ArrayShapeError, "at"),
        (lambda: Point([0, np.inf, 0]), opah.NonFiniteError, "at"),
        (lambda: Box([0, 0, 0], [1, 0, 1]), opah.OpahError, "half_extents"),
        (lambda: Box([0, 0, 0], [1, 1, 1], np.diag([1.0, 1.0, -1.0])), opah.OpahError, "rotation"),
        (lambda: Box([0, 0, 0], [1, 1, 1], np.ones((3, 3))), opah.OpahError, "rotation"),
        (lambda: Box([0, 0, 0], [1, 1, 1], [0, 0, 0, 0]), opah.OpahError, "rotation"),
        (lambda: Box([0, 0, 0], [1, 1, 1], [1, 2]), opah.ArrayShapeError, "rotation"),
        (lambda: Capsule([0, 0, 0], [1, 0, 0], 0), opah.OpahError, "radius"),
        (lambda: ConvexHull(np.eye(3)), opah.DegenerateError, "points"),
        (
            lambda: ConvexHull([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]),
            opah.DegenerateError,
            "points",
        ),
        (lambda: Mesh(np.zeros((0, 3)), np.zeros((0, 3), int)), opah.DegenerateError, "vertices"),
        (lambda: Mesh(np.eye(3), np.zeros((0, 3), int)), opah.DegenerateError, "faces"),
        (lambda: Mesh(np.zeros((3, 3)), [[0, 1, 2]]), opah.DegenerateError, "faces"),
        (lambda: Mesh(np.eye(3), [[0, 1, 3]]), opah.OpahError, "faces"),
        (lambda: Mesh(np.eye(3), [[0.5, 1, 2]]), opah.OpahError, "faces"),
        (lambda: PointCloud(np.zeros((0, 3))), opah.DegenerateError, "points"),
        (lambda: PointCloud([[0, 0, np.nan]]), opah.NonFiniteError, "points"),
    ],
)
def test_bad_input_names_the_argument(make, exc, name):
    with pytest.raises(exc, match=name):
        make()
    assert issubclass(exc, ValueError)


def test_quaternion_is_w_first_and_matches_matrix():
    # 90° about z: (w, x, y, z) = (cos 45°, 0, 0, sin 45°).
    s = np.sqrt(0.5)
    b = Box([0, 0, 0], [2, 1, 1], [s, 0, 0, s])
    assert np.allclose(b.rotation, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    # The box's long axis now lies along world y: a point at (0, 1.9, 0) is inside.
    curve = opah.Curve([[0, 1.9, -3], [0, 1.9, -1], [0, 1.9, 1], [0, 1.9, 3]])
    assert opah.clearance(curve, [b]).distance == 0.0
    curve = opah.Curve([[1.5, 0, -3], [1.5, 0, -1], [1.5, 0, 1], [1.5, 0, 3]])
    assert opah.clearance(curve, [b]).distance == pytest.approx(0.5, abs=1e-12)


def box_mesh(tmp_path=None):
    return trimesh.creation.box(extents=[2.0, 1.0, 0.5])


def test_round_trip_dicts(tmp_path):
    m = box_mesh()
    path = tmp_path / "box.stl"
    m.export(path)
    obs = [
        Point([1, 2, 3]),
        Sphere([0, 0, 1], 0.5),
        Box([1, 1, 1], [0.5, 0.2, 0.1], [0.9, 0.1, 0.3, 0.2]),
        Capsule([0, 0, 0], [1, 1, 1], 0.2),
        ConvexHull(np.random.default_rng(0).normal(size=(10, 3))),
        Mesh(m.vertices, m.faces),
        Mesh.from_file(path),
        PointCloud(np.random.default_rng(1).normal(size=(50, 3))),
    ]
    scene = Scene(obs)
    d = scene.to_dict()
    text = json.dumps(d)  # plain values only
    back = Scene.from_dict(json.loads(text))
    assert len(back) == len(scene)
    for a, b in zip(scene, back, strict=True):
        assert type(a) is type(b)
        assert a == b or isinstance(a, Mesh)
    assert d["obstacles"][6] == {"type": "mesh", "file": str(path), "solid": True}
    assert back[6].solid and np.allclose(back[6].vertices, obs[6].vertices)
    with pytest.raises(opah.OpahError, match="type"):
        Obstacle.from_dict({"type": "torus"})
    with pytest.raises(opah.OpahError, match="radius"):
        Obstacle.from_dict({"type": "sphere", "center": [0, 0, 0]})
    with pytest.raises(opah.OpahError, match=r"obstacles\[1\]"):
        Scene([Point([0, 0, 0]), {"type": "sphere", "center": [0, 0, 0], "radius": -1}])


def test_mesh_files(tmp_path):
    m = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    for ext in ("stl", "obj", "ply"):
        path = tmp_path / f"ball.{ext}"
        m.export(path)
        mesh = Mesh.from_file(path)
        assert mesh.solid and len(mesh.faces) == len(m.faces)
    with pytest.raises(OSError, match=r"nope\.stl"):
        Mesh.from_file(tmp_path / "nope.stl")
    unknown = tmp_path / "ball.xyzzy"
    unknown.write_text("hello")
    with pytest.raises(opah.OpahError, match=r"ball\.xyzzy"):
        Mesh.from_file(unknown)
    bad = tmp_path / "bad.stl"
    bad.write_bytes(b"solid junk\n this is not an stl\n")
    with pytest.raises(ValueError, match=r"bad\.stl"):
        Mesh.from_file(bad)
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    with pytest.raises(ValueError, match=r"empty\.obj"):
        Mesh.from_file(empty)


def test_point_cloud_files(tmp_path):
    pts = np.random.default_rng(2).normal(size=(100, 3))
    np.save(tmp_path / "c.npy", pts)
    np.savetxt(tmp_path / "c.xyz", pts)
    np.savetxt(tmp_path / "c.csv", pts, delimiter=",")
    for name in ("c.npy", "c.xyz", "c.csv"):
        cloud = PointCloud.from_file(tmp_path / name)
        assert np.allclose(cloud.points, pts, atol=1e-15 if name == "c.npy" else 1e-12)
    with pytest.raises(OSError):
        PointCloud.from_file(tmp_path / "missing.npy")
    (tmp_path / "bad.xyz").write_text("1 2\n3 4\n")
    with pytest.raises(opah.OpahError, match=r"bad\.xyz"):
        PointCloud.from_file(tmp_path / "bad.xyz")


def sample_curve(curve, n=4001):
    return curve.evaluate(np.linspace(0.0, 1.0, n))


@pytest.mark.parametrize("seed", range(6))
def test_mesh_against_trimesh_closest_point(seed):
    rng = np.random.default_rng(seed)
    tm = trimesh.creation.icosphere(subdivisions=3, radius=1.5)
    tm.apply_translation([5.0, 5.0, 5.0])
    mesh = Mesh(tm.vertices, tm.faces, solid=False)  # surface only: as trimesh measures
    cp = rng.uniform(0, 10, size=(4, 3))
    curve = opah.Curve(cp, (rng.uniform(-2, 1), rng.uniform(-1, 2), rng.uniform(-1, 2.9)))
    res = opah.clearance(curve, Scene([mesh]))
    ts = np.linspace(0.0, 1.0, 4001)
    _, d, _ = trimesh.proximity.closest_point(tm, sample_curve(curve))
    # Certified minimum ≤ every sampled distance (trimesh's closest points are exact to
    # ~1e-12; the tolerance covers the rest).
    assert res.distance <= d.min() + res.tolerance
    # opah's nearest point, measured by trimesh: the same distance (to rounding).
    at_opah = float(trimesh.proximity.closest_point(tm, res.point[None, :])[1][0])
    assert abs(at_opah - res.distance) <= 1e-12
    inside = tm.contains(sample_curve(curve))
    if np.any(inside != inside[0]):
        # The curve crosses the (closed) surface: the true minimum is 0.
        assert res.distance <= res.tolerance
    else:
        # Refine trimesh's distance around its best sample (bounded Brent).
        i = int(np.argmin(d))
        refined = minimize_scalar(
            lambda x: float(trimesh.proximity.closest_point(tm, curve.evaluate([x]))[1][0]),
            bounds=(ts[max(i - 1, 0)], ts[min(i + 1, 4000)]),
            method="bounded",
            options={"xatol": 1e-13},
        ).fun
        assert res.distance <= refined + res.tolerance
        assert abs(res.distance - refined) <= res.tolerance + 1e-9
    # The solid version agrees outside and is 0 for a curve starting inside.
    solid = Mesh(tm.vertices, tm.faces)
    assert solid.solid
    inside = opah.Curve([[5, 5, 5], [5.2, 5, 5], [5.4, 5, 5], [5.5, 5.1, 5]])
    assert opah.clearance(inside, [solid]).distance == 0.0
    assert opah.clearance(inside, [mesh]).distance > 0.3  # the surface is ≥ ~0.9 away


def test_hull_inside_and_cloud_scene_index():
    rng = np.random.default_rng(9)
    pts = rng.normal(size=(30, 3))
    hull = ConvexHull(pts)
    curve = opah.Curve([pts.mean(axis=0), [3, 3, 3], [4, 4, 4], [9, 9, 9]])
    res = opah.clearance(curve, [Point([50, 50, 50]), hull])
    assert res.distance == 0.0 and res.obstacle_index == 1
    scene = Scene([Point([50, 50, 50]), PointCloud(rng.normal(size=(5000, 3)) + 20)])
    res = opah.clearance(opah.Curve([[0, 0, 0], [10, 1, 0], [12, 5, 1], [20, 20, 20]]), scene)
    assert res.obstacle_index == 1 and res.obstacle is scene[1]


# --- the one declaration of each obstacle's fields ------------------------------------------


def _one_of_each(tmp_path):
    m = box_mesh()
    path = tmp_path / "box.stl"
    m.export(path)
    np.save(tmp_path / "c.npy", np.random.default_rng(3).normal(size=(20, 3)))
    return [
        Point([1, 2, 3]),
        Sphere([0, 0, 1], 0.5),
        Box([1, 1, 1], [0.5, 0.2, 0.1]),
        Capsule([0, 0, 0], [1, 1, 1], 0.2),
        ConvexHull(np.random.default_rng(0).normal(size=(10, 3))),
        Mesh(m.vertices, m.faces),
        Mesh.from_file(path),
        PointCloud.from_file(tmp_path / "c.npy"),
    ]


def test_fields_drive_dicts_specs_and_reading(tmp_path):
    from opah.scene import OBSTACLE_KEYS

    for ob in _one_of_each(tmp_path):
        cls = type(ob)
        keys = {f.name for f in cls.FIELDS}
        assert OBSTACLE_KEYS[cls.TYPE] == keys
        d = ob.to_dict()
        assert d["type"] == cls.TYPE and set(d) - {"type"} <= keys
        # The Rust scene gets exactly the core fields, as arrays and numbers.
        spec = ob._spec()
        assert set(spec) - {"type"} == {f.name for f in cls.FIELDS if f.core}
        assert len(Scene([ob]).core) == 1
        back = Obstacle.from_dict(d)
        assert type(back) is cls and (back == ob or isinstance(ob, Mesh))
        # Every declared key is read strictly, however the dict arrives.
        first = next(f for f in cls.FIELDS if f.kind in ("numbers", "file") and f.name in d)
        with pytest.raises(opah.OpahError, match=rf"{first.name}: expected"):
            Obstacle.from_dict({**d, first.name: 5 if first.kind == "file" else "1, 2, 3"})
        with pytest.raises(opah.OpahError, match="bogus: unknown key"):
            Obstacle.from_dict({**d, "bogus": 1})


def test_strict_types_without_a_scenario():
    with pytest.raises(opah.OpahError, match=r"at\[0\]: expected a number, got True"):
        Scene([{"type": "point", "at": [True, 0, 1]}])
    with pytest.raises(opah.OpahError, match="solid: expected true or false"):
        Obstacle.from_dict(
            {"type": "mesh", "vertices": np.eye(3), "faces": [[0, 1, 2]], "solid": 1}
        )
    with pytest.raises(opah.OpahError, match=r"faces\[0\]\[0\]: expected an integer"):
        Obstacle.from_dict({"type": "mesh", "vertices": np.eye(3).tolist(), "faces": [[0.0, 1, 2]]})
    # An optional field given as None is absent (the identity rotation).
    b = Obstacle.from_dict(
        {"type": "box", "center": [0, 0, 0], "half_extents": [1, 1, 1], "rotation": None}
    )
    assert np.array_equal(b.rotation, np.eye(3))
