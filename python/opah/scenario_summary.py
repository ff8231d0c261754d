"""The few lines :meth:`opah.Scenario.summary` prints (``opah check``, the report page)."""

from __future__ import annotations

from .control_region import region_of
from .robot.placement import placement_for, shipped_placement
from .via_points import route_summary


def scenario_summary(sc) -> str:
    """What the scenario ``sc`` (an :class:`opah.Scenario`) is, in a few lines."""
    kinds: dict[str, int] = {}
    for ob in sc.obstacles:
        kinds[ob.TYPE] = kinds.get(ob.TYPE, 0) + 1
    obs = ", ".join(f"{n} {k}" for k, n in kinds.items()) or "none"
    cand = sc.candidates if isinstance(sc.candidates, str) else f"{len(sc.candidates)} explicit"
    lines = [
        f"scenario: {sc.name or sc.source or '(in memory)'}",
        f"  start {sc.start.tolist()}  goal {sc.goal.tolist()}  chord D = {sc.chord:.6g}"
        + (f" {sc.units}" if sc.units else ""),
        f"  obstacles: {obs}",
        f"  candidate polygons: {len(sc.index_pairs())} ({cand})"
        + (f", A and B drawn per sample in the {region_of(sc).describe()}" * (cand == "free"))
        + route_summary(sc.via, bool(sc.index_pairs())),
        f"  margin {sc.margin:g}, tool radius {sc.tool_radius:g}",
        f"  λ box {sc.shape_box.as_list()}, {sc.samples} (λ, λ*) pairs per polygon, seed {sc.seed}",
        (
            f"  weights (jerk, curvature, distance, length) = {list(sc.weights)}"
            if not any(sc.smoothness_weights)
            else f"  weights {sc.objective.record()}"
        )
        + f", normalize = {sc.normalize!r}",
        f"  robot placement: {placement_line(sc)}",
    ]
    if sc.tool is not None or sc.tool_orientation is not None:
        lines.append(f"  arm cell: {cell_line(sc)}")
    return "\n".join(lines)


def cell_line(sc) -> str:
    """The tool on the flange and the orientation it holds, as the scenario gives them."""
    held = sc.tool_orientation
    tool = f"tool {sc.tool}" if sc.tool is not None else "the bare flange"
    if held is None:
        return f"{tool}, position-only IK"
    return f"{tool}, {held.describe()}"


def placement_line(sc) -> str:
    """Where the scenario sits in the robot's base frame, and where that placement comes from."""
    pl = placement_for(sc)
    if sc.placement is None:
        return f"{pl!r} (the default)"
    if sc.name and sc.placement == shipped_placement(sc.name):
        return f"{pl!r} (shipped for {sc.name!r})"
    return f"{pl!r} (the scenario's)"
