"""Derives opah's Robotiq 2F-85 tool (python/opah/data/robotiq_2f85.json) from Robotiq's URDF
and collision meshes as Kinova ships them in ros_kortex
(``kortex_description/grippers/robotiq_2f_85``: ``urdf/robotiq_arg2f_85_model_macro.xacro``,
``urdf/robotiq_arg2f.xacro``, ``meshes/collision/*``; BSD-3-Clause, © ROS-Industrial).

Run: python tools/robotiq_2f85_geometry.py MESH_FOLDER  (the five collision meshes)

The gripper's base is fixed to the Gen3's flange (end_effector_link) turned 1.57 rad about z
(Kinova's gripper_base_joint); its TCP (tool_frame) is 0.120 m along the flange's z. The
fingers move with finger_joint θ ∈ [0, 0.8] rad (open → closed; the other knuckles mimic it
with multiplier 1, the inner fingers with −1). Every mesh vertex (and the pads' box corners)
is placed in the flange frame at 401 values of θ; between two of them no point moves more than
0.2 mm (levers ≤ 0.1 m, Δθ = 0.002 rad, both finger joints), so the capsules get 0.5 mm more.
Three capsules: the base, each finger assembly; each the smallest-volume one found along the
points' principal axes, its radius the largest distance of a point from its (rounded) segment
plus the margin, rounded up to 0.1 mm (it contains every point, as the arm's capsules contain
Kinova's meshes). The shipped vertex set is the convex
hull's vertices of each group's points (a capsule is convex: holding them holds the group),
at most 1500 per group (a seeded sample; the capsules are fitted to all of them).
"""

from __future__ import annotations

import json
import math
import re
import sys
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial import ConvexHull


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def dae_vertices(path: Path) -> np.ndarray:
    text = path.read_text()
    m = re.search(r'<float_array id="[^"]*positions-array" count="\d+">([^<]*)<', text)
    return np.array(m.group(1).split(), float).reshape(-1, 3) * 0.001  # the URDF's scale


def box_corners(size) -> np.ndarray:
    h = 0.5 * np.asarray(size)
    return np.array(
        [[sx, sy, sz] for sx in (-h[0], h[0]) for sy in (-h[1], h[1]) for sz in (-h[2], h[2])]
    )


def finger(meshes, theta, side):
    """(points in the gripper base frame) of one finger assembly at finger angle theta."""
    reflect = 1.0 if side == "left" else -1.0
    # outer knuckle: base → (0, ∓0.0306011, 0.054904), rpy (0, 0, π for left), about x by θ
    r_ok = (rot_z(math.pi) if side == "left" else np.eye(3)) @ rot_x(theta)
    p_ok = np.array([0.0, -0.0306011 * reflect, 0.054904])
    # outer finger: fixed (0, 0.0315, -0.0041) from the outer knuckle
    r_of, p_of = r_ok, p_ok + r_ok @ np.array([0.0, 0.0315, -0.0041])
    # inner knuckle: base → (0, -0.0127 reflect, 0.06142), rpy (0, 0, (1 + reflect) π / 2), x by θ
    r_ik = rot_z((1 + reflect) * math.pi / 2) @ rot_x(theta)
    p_ik = np.array([0.0, -0.0127 * reflect, 0.06142])
    # inner finger: (0, 0.0061, 0.0471) from the outer finger, about x by -θ
    r_if = r_of @ rot_x(-theta)
    p_if = p_of + r_of @ np.array([0.0, 0.0061, 0.0471])
    # pad: box 0.022 × 0.00635 × 0.0375 at (0, -0.0220203446692936, 0.03242) of the inner finger
    p_pad = p_if + r_if @ np.array([0.0, -0.0220203446692936, 0.03242])
    parts = [
        (r_ok, p_ok, meshes["outer_knuckle"]),
        (r_of, p_of, meshes["outer_finger"]),
        (r_ik, p_ik, meshes["inner_knuckle"]),
        (r_if, p_if, meshes["inner_finger"]),
        (r_if, p_pad, box_corners((0.022, 0.00635, 0.0375))),
    ]
    return np.vstack([v @ r.T + p for r, p, v in parts]), p_pad


def enclosing_capsule(points: np.ndarray, margin: float):
    """The smallest-volume capsule found along the 3 principal axes, trimming each end by a
    grid of amounts; its radius is the largest point distance from the rounded segment."""
    c = points.mean(axis=0)
    best = None
    for u in np.linalg.svd(points - c, full_matrices=False)[2]:
        t = (points - c) @ u
        for trim in np.linspace(0.0, 0.5 * (t.max() - t.min()), 60):
            a = np.round(c + (t.min() + trim) * u, 4)
            b = np.round(c + (t.max() - trim) * u, 4)
            ab = b - a
            s = np.clip(((points - a) @ ab) / max(float(ab @ ab), 1e-300), 0, 1)
            d = float(np.linalg.norm(points - (a + s[:, None] * ab), axis=1).max())
            r = math.ceil((d + margin) * 1e4) / 1e4
            vol = math.pi * r * r * float(np.linalg.norm(ab)) + 4.0 / 3.0 * math.pi * r**3
            if best is None or vol < best[0]:
                best = (vol, a, b, r)
    return best[1], best[2], best[3]


def main(folder: str) -> None:
    f = Path(folder)
    base = np.asarray(trimesh.load(f / "robotiq_arg2f_base_link.stl").vertices, float)
    meshes = {
        k: dae_vertices(f / f"robotiq_arg2f_85_{k}.dae")
        for k in ("outer_knuckle", "outer_finger", "inner_knuckle", "inner_finger")
    }
    to_flange = rot_z(1.57)  # gripper_base_joint
    thetas = np.linspace(0.0, 0.8, 401)
    groups = {"base": [base], "left_finger": [], "right_finger": []}
    pads = {}
    for side in ("left", "right"):
        for th in thetas:
            pts, pad = finger(meshes, th, side)
            groups[f"{side}_finger"].append(pts)
            pads.setdefault(side, []).append(pad)
    # Stroke: open, the pads' inner faces 85 mm apart; closed, they meet (a check of the chain).
    gap = [abs(pads["left"][k][1] - pads["right"][k][1]) - 0.00635 for k in (0, -1)]
    print(f"pad gap open {gap[0] * 1e3:.1f} mm, closed {gap[1] * 1e3:.1f} mm")
    out = {
        "source": "ros_kortex kortex_description/grippers/robotiq_2f_85 (collision meshes, "
        "robotiq_arg2f_85_model_macro.xacro, robotiq_arg2f.xacro), BSD-3-Clause, ROS-Industrial",
        "tcp": [0.0, 0.0, 0.12],
        "capsules": [],
        "vertices": {},
    }
    for name, parts in groups.items():
        pts = np.vstack(parts) @ to_flange.T
        hull = pts[ConvexHull(pts).vertices]
        a, b, r = enclosing_capsule(hull, 0.0005)  # holding the hull holds every point
        out["capsules"].append({"name": name, "a": a.tolist(), "b": b.tolist(), "radius": r})
        # Decimated for shipping: at most 1500 of the hull's vertices (seeded), in 0.1 µm.
        keep = np.random.default_rng(0).permutation(len(hull))[:1500]
        out["vertices"][name] = np.round(hull[np.sort(keep)], 7).tolist()
        print(name, len(pts), "points,", len(hull), "hull vertices, capsule", a, b, r)
    Path("robotiq_2f85.json").write_text(json.dumps(out, separators=(",", ":")) + "\n")


if __name__ == "__main__":
    main(sys.argv[1])
