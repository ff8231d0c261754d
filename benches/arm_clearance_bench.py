"""Whole-arm clearance of Gen3 motions (8 capsules, 20 obstacles; target ≤ 50 ms per call for
trajectories of ≤ 10⁴ samples), checked against a dense numpy sweep in the same run.

Motions: a joint path through 5 configurations near the home pose, timed time-optimally at
10⁴ and at 6 samples (the coarse one makes the deviation term dominate) and trapezoidally at
10⁴ samples. Obstacles: 20 balls (radius 5–30 mm) placed beside the links' axes at chosen
configurations of the motion, 1–60 mm from the capsules' surfaces, 3 of them inside a capsule
(penetrating) — near misses keep the subdivision busy. Each call is timed in min mode
(tolerance 0.1 mm) and margin mode (0 and 10 mm); the median and the slowest of --repeat calls
are printed.

The check: numpy forward kinematics (opah.curve.reference.capsule_segments) at 10⁴ configurations
of each motion's path (the 10⁴-sample motion's own samples; for the 6-sample one, the same law
sampled at 10⁴), signed ball–capsule distances from numpy point–segment distances; every
certified bound over the whole motion (min mode, links proved in margin mode) must be ≤ that
dense minimum, no link the dense sweep finds within the margin may be proved clear, and in min
mode the measured distance of the 10⁴-sample motions must be within 1e-6 m + the tolerance of
it.

Run: python benches/arm_clearance_bench.py
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from opah.curve.reference import capsule_segments, segment_point_distance
from opah.robot import Placement, arm_clearance, gen3, time_optimal, trapezoidal
from opah.scene import Scene, Sphere

TARGET_MS = 50.0


def joint_path(robot) -> np.ndarray:
    offsets = np.array(
        [
            [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [-0.5, 0.3, 0.2, 0.3, -0.4, 0.2, 0.5],
            [0.0, 0.5, -0.2, 0.6, 0.3, -0.3, 1.0],
            [0.6, 0.2, 0.3, 0.2, 0.6, 0.3, 0.2],
            [1.0, -0.1, 0.0, -0.2, 0.0, 0.4, -0.5],
        ]
    )
    return robot.home + offsets


def obstacles(robot, q_dense: np.ndarray, rng) -> Scene:
    """20 balls beside the links at configurations the motion visits."""
    balls = []
    radii = np.array([c.radius for c in robot.collision])
    for k in range(20):
        q = q_dense[rng.integers(len(q_dense))]
        seg = capsule_segments(robot, q)
        c = rng.integers(1, len(robot.collision))  # not the base: it does not move
        a, b = seg[c]
        on_axis = a + rng.uniform(0.2, 0.8) * (b - a)
        axis = (b - a) / np.linalg.norm(b - a)
        side = np.cross(axis, rng.normal(size=3))
        side /= np.linalg.norm(side)
        r = rng.uniform(0.005, 0.03)
        gap = -0.01 if k < 3 else rng.uniform(0.001, 0.06)  # 3 penetrate
        balls.append(Sphere(on_axis + side * (radii[c] + r + gap), r))
    return Scene(balls)


def dense_minimum(robot, q: np.ndarray, scene: Scene) -> np.ndarray:
    """(k,) per-capsule minimum signed distance over the configurations q (n, dof), numpy."""
    seg = np.array([capsule_segments(robot, row) for row in q])  # (n, k, 2, 3)
    radii = np.array([c.radius for c in robot.collision])
    best = np.full(len(radii), np.inf)
    for ob in scene:
        d = segment_point_distance(seg[:, :, 0], seg[:, :, 1], np.asarray(ob.center))
        best = np.minimum(best, (d - radii - ob.radius).min(axis=0))
    return best


def timed(robot, traj, scene, repeat: int, **kw):
    arm_clearance(robot, traj, scene, Placement("m"), **kw)  # warm-up
    times, res = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        res = arm_clearance(robot, traj, scene, Placement("m"), **kw)
        times.append(time.perf_counter() - t0)
    return 1e3 * np.array(times), res


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--samples", type=int, default=10_000)
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    robot = gen3()
    path = joint_path(robot)
    n = args.samples
    fine = time_optimal(path, robot=robot, n_samples=n)
    motions = {
        f"time-optimal, {n} samples": (fine, fine.q),
        "time-optimal, 6 samples": (time_optimal(path, robot=robot, n_samples=6), fine.q),
        f"trapezoidal, {n} samples": (trapezoidal(path, robot=robot, n_samples=n), None),
    }
    scene = obstacles(robot, fine.q, np.random.default_rng(args.seed))
    worst = 0.0
    failures = []
    print(f"{len(robot.collision)} capsules, {len(scene)} obstacles; target ≤ {TARGET_MS:.0f} ms")
    for name, (traj, q_dense) in motions.items():
        if q_dense is None:
            q_dense = traj.q
        want = dense_minimum(robot, q_dense, scene)
        for label, kw in (
            ("min", {"tolerance": 1e-4}),
            ("margin 0", {"margin": 0.0}),
            ("margin 10 mm", {"margin": 0.01}),
        ):
            ms, res = timed(robot, traj, scene, args.repeat, **kw)
            worst = max(worst, float(np.median(ms)))
            bound = np.array([lc.lower_bound for lc in res.links])
            # Min mode and proved links bound the whole motion; a failing link's bound covers
            # the motion up to its failure, and it must not be a false "clear".
            whole = np.array([lc.valid is not False for lc in res.links])
            if (bound[whole] > want[whole] + 1e-12).any():
                failures.append(f"{name}, {label}: a bound exceeds the dense minimum")
            if "margin" in kw:
                proved = np.array([bool(lc.valid) for lc in res.links])
                if ((want < kw["margin"]) | (want <= 0))[proved].any():
                    failures.append(f"{name}, {label}: a link the dense sweep fails is proved")
            meas = np.array([lc.distance for lc in res.links])
            capped = sum(lc.capped for lc in res.links)
            extra = ""
            if label == "min":
                gap = float(np.max(np.abs(meas - want)))
                extra = f", max |distance − dense| {gap:.1e} m"
                if len(traj.t) == n and gap > 1e-6 + 1e-4:
                    failures.append(f"{name}: measured minimum {gap:.1e} m from the dense one")
            print(
                f"{name:28s} {label:13s} median {np.median(ms):7.2f} ms, max {ms.max():7.2f} ms,"
                f" {res.evaluations:7d} evaluations, {capped} capped, ok={res.ok}{extra}"
            )
    print(f"slowest median {worst:.2f} ms (target ≤ {TARGET_MS:.0f} ms)")
    if failures:
        raise SystemExit("; ".join(failures))


if __name__ == "__main__":
    main()
