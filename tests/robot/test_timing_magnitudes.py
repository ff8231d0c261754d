"""The time laws at hostile magnitudes: limits, joint positions, n_samples and dt outside their
documented ranges give a one-line OpahError naming the argument, and the corners of those
ranges give finite trajectories with no numpy warning (overflow, division by zero)."""

from __future__ import annotations

import itertools
import warnings

import numpy as np
import pytest

import opah
from opah.robot import gen3, jerk_limited, path_motion, time_optimal, trapezoidal
from opah.robot.model import JOINT_LIMIT_RANGE
from opah.robot.timing import MAX_DT, MAX_JOINT_POSITION, MAX_SAMPLES

ROBOT = gen3()
Q = ROBOT.home
STEP = np.array([Q, Q + 0.1])
PATH = np.array([Q, Q + 0.05, Q + 0.1])

# (argument named in the message, call) for values outside the ranges.
BAD = {
    "trapezoidal max_velocity 1e-300": ("max_velocity", lambda: trapezoidal(STEP, 1e-300, 1.0)),
    "trapezoidal max_acceleration 1e300": (
        "max_acceleration",
        lambda: trapezoidal(STEP, 1.0, 1e300),
    ),
    "trapezoidal waypoints 1e300": ("q_waypoints", lambda: trapezoidal(STEP * 1e300, 1.0, 1.0)),
    "trapezoidal dt 1e300": ("dt", lambda: trapezoidal(STEP, robot=ROBOT, dt=1e300)),
    "trapezoidal dt 1e-300": ("dt", lambda: trapezoidal(STEP, robot=ROBOT, dt=1e-300)),
    "trapezoidal n_samples 1e20": (
        "n_samples",
        lambda: trapezoidal(STEP, robot=ROBOT, n_samples=10**20),
    ),
    "trapezoidal n_samples text": (
        "n_samples",
        lambda: trapezoidal(STEP, robot=ROBOT, n_samples="many"),
    ),
    "jerk_limited max_jerk 1e-300": ("max_jerk", lambda: jerk_limited(STEP, 1, 1, 1e-300)),
    "jerk_limited all 1e20": ("max_velocity", lambda: jerk_limited(STEP, 1e20, 1e20, 1e20)),
    "jerk_limited waypoints 1e20": ("q_waypoints", lambda: jerk_limited(STEP * 1e20, 1, 1, 1)),
    "time_optimal path 1e300": ("path", lambda: time_optimal(PATH * 1e300, ROBOT)),
    "time_optimal max_velocity 1e-300": (
        "max_velocity",
        lambda: time_optimal(PATH, ROBOT, max_velocity=1e-300),
    ),
    "gen3 max_velocity 1e-300": ("max_velocity", lambda: gen3(max_velocity=1e-300)),
    "gen3 max_acceleration 1e300": ("max_acceleration", lambda: gen3(max_acceleration=1e300)),
}


@pytest.mark.parametrize("case", list(BAD))
def test_values_outside_the_ranges_are_one_line_errors_naming_the_argument(case):
    name, call = BAD[case]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(opah.OpahError) as err:
            call()
    text = str(err.value)
    assert text.startswith(f"{name}:") or text.startswith("jerk_limited:"), text
    assert "\n" not in text and len(text) < 300, text
    if text.startswith("jerk_limited:"):  # Ruckig's own failure: the limits were accepted
        assert case != "jerk_limited all 1e20"


def test_the_ranges_are_the_documented_numbers():
    assert JOINT_LIMIT_RANGE == (1e-6, 1e8)
    assert (MAX_JOINT_POSITION, MAX_SAMPLES, MAX_DT) == (1e6, 10_000_000, 1e9)
    # The edges themselves are accepted.
    lo, hi = JOINT_LIMIT_RANGE
    assert np.isfinite(gen3(max_velocity=lo, max_acceleration=hi).max_velocity).all()


@pytest.mark.parametrize("d", [1e-12, 1.0, MAX_JOINT_POSITION])
@pytest.mark.parametrize("law", ["trapezoidal", "jerk_limited", "time_optimal"])
def test_the_corners_of_the_ranges_give_finite_trajectories(law, d):
    # Every combination of the extreme limits, on the shortest and the longest move: a
    # finite, strictly increasing trajectory, or (Ruckig, TOPP-RA at the widest spreads of
    # limits) their one-line OpahError; never a numpy warning or another exception.
    lo, hi = JOINT_LIMIT_RANGE
    q = np.array([np.zeros(7) - (d if d == MAX_JOINT_POSITION else 0), np.zeros(7) + d])
    done = 0
    for v, a, j in itertools.product((lo, hi), repeat=3):
        if law == "time_optimal" and j != lo:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            try:
                if law == "trapezoidal":
                    traj = trapezoidal(q, v, a)
                elif law == "jerk_limited":
                    traj = jerk_limited(q, v, a, j)
                else:
                    path = np.array([q[0], (q[0] + q[1]) / 2, q[1]])
                    traj = time_optimal(path, max_velocity=v, max_acceleration=a)
            except opah.OpahError as exc:
                assert law != "trapezoidal", exc  # the closed-form law always succeeds
                assert str(exc).startswith(f"{law}:") and "\n" not in str(exc)
                continue
        for arr in (traj.t, traj.q, traj.qd, traj.qdd):
            assert np.isfinite(arr).all()
        assert (np.diff(traj.t) > 0).all()
        done += 1
    assert done >= 2


def test_path_motion_refuses_a_huge_dt_and_sample_count():
    curve = opah.Curve(np.array([[30.0, 0, 20], [35, 5, 25], [40, 10, 25], [45, 10, 20]]))
    with pytest.raises(opah.OpahError, match=r"^dt: at most 1e\+09 s"):
        path_motion(curve, ROBOT, dt=1e300)
    with pytest.raises(opah.OpahError, match=r"^n_samples: at most 10_000_000"):
        path_motion(curve, ROBOT, n_samples=10**20)
