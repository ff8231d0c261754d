"""Writes the five scenes beyond the paper into python/opah/data/scenes/ (run once; the files are
committed). Coordinates in metres, in the Kinova Gen3's base frame for the shelf.

    python benches/peers/make_scenes.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[2] / "python" / "opah" / "data" / "scenes"


def _box(lo, hi) -> dict:
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    return {
        "center": ((lo + hi) / 2).round(6).tolist(),
        "half_extents": ((hi - lo) / 2).round(6).tolist(),
    }


def _fmt(v) -> str:
    return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"


# The arm cell the shelf is planned for: the Gen3 with its usual gripper, pointing into the
# shelf (+x of the base frame) all the way, the roll free, within 2° (0.0349066 rad).
SHELF_CELL = [
    "",
    "# The arm cell: the Robotiq 2F-85 on the Gen3's flange, its fingertips pointing into the",
    "# shelf (+x) all the way, within 2 degrees (tolerance in rad).",
    'tool = "robotiq_2f85"',
    "tool_orientation = { axis = [1, 0, 0], tolerance = 0.0349066 }",
]


def _write(
    name: str,
    title: str,
    hard: str,
    start,
    goal,
    margin: float,
    obstacles: list[dict],
    cell: list[str] = (),
) -> None:
    lines = [f"# {title}", f"# What makes it hard: {hard}", "# Units: metres.", ""]
    lines += [f'name = "{name}"', f"start = {_fmt(start)}", f"goal = {_fmt(goal)}"]
    lines += [f"margin = {margin:g}", 'units = "m"', *cell, ""]
    for ob in obstacles:
        lines.append("[[obstacles]]")
        for k, v in ob.items():
            lines.append(
                f'{k} = "{v}"'
                if isinstance(v, str)
                else f"{k} = {_fmt(v) if isinstance(v, list) else f'{v:.6g}'}"
            )
        lines.append("")
    (OUT / f"{name}.toml").write_text("\n".join(lines))


def _boxes(spec) -> list[dict]:
    return [{"type": "box", **_box(lo, hi)} for lo, hi in spec]


def wall_with_hole(t=0.02, half=0.6, hole=(0.25, 0.2), h=0.08) -> list[dict]:
    hy, hz = hole
    return _boxes(
        [
            ((-t, -half, -half), (t, half, hz - h)),  # below the hole
            ((-t, -half, hz + h), (t, half, half)),  # above
            ((-t, -half, hz - h), (t, hy - h, hz + h)),  # beside, -y
            ((-t, hy + h, hz - h), (t, half, hz + h)),  # beside, +y
        ]
    )


def slot(t=0.02, half=0.6, z=0.25, w=0.03, y=0.3) -> list[dict]:
    return _boxes(
        [
            ((-t, -half, -half), (t, half, z - w)),
            ((-t, -half, z + w), (t, half, half)),
            ((-t, -half, z - w), (t, -y, z + w)),
            ((-t, y, z - w), (t, half, z + w)),
        ]
    )


def spheres(seed=7, n=50, start=(-0.5, 0, 0), goal=(0.5, 0, 0), margin=0.02) -> list[dict]:
    rng = np.random.default_rng(seed)
    s, g = np.asarray(start), np.asarray(goal)
    out = [{"type": "sphere", "center": [0.0, 0.0, 0.0], "radius": 0.06}]  # one on the chord
    while len(out) < n:
        c = rng.uniform((-0.35, -0.25, -0.25), (0.35, 0.25, 0.25))
        r = float(rng.uniform(0.03, 0.07))
        if min(np.linalg.norm(c - s), np.linalg.norm(c - g)) < r + 3 * margin:
            continue
        out.append({"type": "sphere", "center": c.round(4).tolist(), "radius": round(r, 4)})
    return out


def bug_trap(t=0.02) -> list[dict]:
    # A cup open towards -x: bottom at x = 0.2, walls to x = -0.3.
    return _boxes(
        [
            ((0.2, -0.2, -0.2), (0.2 + t, 0.2, 0.2)),  # bottom, between start and goal
            ((-0.3, 0.2, -0.2), (0.2 + t, 0.2 + t, 0.2)),  # +y wall
            ((-0.3, -0.2 - t, -0.2), (0.2 + t, -0.2, 0.2)),  # -y wall
            ((-0.3, -0.2 - t, 0.2), (0.2 + t, 0.2 + t, 0.2 + t)),  # lid
            ((-0.3, -0.2 - t, -0.2 - t), (0.2 + t, 0.2 + t, -0.2)),  # floor
        ]
    )


def shelf(t=0.02) -> list[dict]:
    # Two compartments in front of the arm: x 0.65..0.95, y -0.3..0.3, boards at z 0, 0.3, 0.6.
    # The front edge is where a Gen3 with a Robotiq 2F-85 still reaches with the gripper
    # horizontal (pointing +x) at the height of the middle board; nearer, joint 4 is at its
    # limit before the TCP gets round the board.
    x0, x1, y = 0.65, 0.95, 0.3
    return _boxes(
        [
            ((x0, -y, -t), (x1, y, 0.0)),  # bottom board
            ((x0, -y, 0.3 - t / 2), (x1, y, 0.3 + t / 2)),  # middle board
            ((x0, -y, 0.6), (x1, y, 0.6 + t)),  # top board
            ((x0, -y - t, -t), (x1, -y, 0.6 + t)),  # side, -y
            ((x0, y, -t), (x1, y + t, 0.6 + t)),  # side, +y
            ((x1, -y - t, -t), (x1 + t, y + t, 0.6 + t)),  # back
        ]
    )


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    _write(
        "wall_hole",
        "A wall with a square hole off the chord.",
        "the chord hits the wall; the only short way is a 16 cm hole 32 cm off the chord.",
        (-0.5, 0, 0),
        (0.5, 0, 0),
        0.02,
        wall_with_hole(),
    )
    _write(
        "narrow_slot",
        "A wall with a narrow horizontal slot.",
        "the slot leaves 2 cm of free corridor after the margin, 25 cm above the chord.",
        (-0.5, 0, 0),
        (0.5, 0, 0),
        0.02,
        slot(),
    )
    _write(
        "random_spheres",
        "50 spheres (numpy seed 7; one on the chord) between start and goal.",
        "many small gaps, none on the chord; the clear corridors twist around the spheres.",
        (-0.5, 0, 0),
        (0.5, 0, 0),
        0.02,
        spheres(),
    )
    _write(
        "bug_trap",
        "A bug trap: start inside a cup whose opening faces away from the goal.",
        "every direct path hits the cup's bottom; the path must leave backwards and turn around.",
        (0.1, 0, 0),
        (0.5, 0, 0),
        0.02,
        bug_trap(),
    )
    _write(
        "shelf",
        "A two-level shelf in front of a Kinova Gen3 (base frame, metres).",
        "the middle board separates start and goal; the path leaves one compartment and enters the other.",
        (0.8, 0.1, 0.45),
        (0.8, -0.1, 0.15),
        0.1,
        shelf(),
        SHELF_CELL,
    )


if __name__ == "__main__":
    main()
