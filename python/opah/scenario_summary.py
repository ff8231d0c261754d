"""The few lines :meth:`opah.Scenario.summary` prints (``opah check``, the report page)."""

from __future__ import annotations

from .control_region import region_of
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
    ]
    return "\n".join(lines)
