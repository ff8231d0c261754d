"""``opah check``: validate and summarise a scenario file."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..scenario import Scenario
from .common import add_command

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.10 only
    import tomli as tomllib

#: What each optional key means when a file leaves it out.
DEFAULTS = {
    "obstacles": "none: nothing to avoid",
    "candidates": '"auto": the chord start→goal, then the paper\'s "pairs" of point obstacles',
    "margin": "0.5 (the paper's), scenario units",
    "tool_radius": "0: the end effector is a point",
    "shape_box": "the paper's λ box [[-2, -1, -1], [1, 2, 3]]",
    "weights": "[0.25, 0.25, 0.25, 0.25] (jerk, curvature, distance, length)",
    "normalize": '"chord": every objective term made dimensionless with the chord',
    "samples": "10000 (λ, λ*) pairs per polygon",
    "seed": "0",
    "tool": "none: the bare flange of the Gen3 (opah plan --tool gives one)",
    "tool_orientation": "none: position-only IK (opah plan --tool-axis holds one)",
}


def add_parser(sub) -> None:
    p = add_command(sub, "check", help="validate and summarise a scenario file")
    p.add_argument("scenario")
    p.set_defaults(func=run)


def run(args) -> int:
    sc = Scenario.from_file(args.scenario)  # a missing start or goal fails here, saying so
    print(sc.summary())
    given = _keys(args.scenario)
    unset = [k for k in DEFAULTS if k not in given]
    if unset:
        print("not in the file, so planned with:")
        for k in unset:
            print(f"  {k}: {DEFAULTS[k]}")
    print("ok")
    return 0


def _keys(path) -> set[str]:
    """The top-level keys of a scenario file that :meth:`Scenario.from_file` just read."""
    text = Path(path).read_text(encoding="utf-8")
    data = json.loads(text) if Path(path).suffix.lower() == ".json" else tomllib.loads(text)
    return set(data)
