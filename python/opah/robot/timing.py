"""Time laws for joint paths: trapezoidal segments (as MATLAB's trapveltraj), jerk-limited
segments (Ruckig) and TOPP-RA.

Each returns a :class:`JointTrajectory`: samples t (m,) in s and q, qd, qdd (m, dof) in rad,
rad/s, rad/s² (m, m/s, m/s² for prismatic joints).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validate import as_array, finite
from ..curve.bezier import Curve
from ..errors import ArrayShapeError, OpahError
from .joint_path import curve_joint_path
from .joint_trajectory import JointTrajectory
from .law_inputs import MAX_DT as MAX_DT
from .law_inputs import MAX_JOINT_POSITION as MAX_JOINT_POSITION
from .law_inputs import MAX_SAMPLES as MAX_SAMPLES
from .law_inputs import (
    check_joint_positions,
    end_at_rest,
    joint_limits,
    joint_names_of,
    limits_of,
    time_grid,
    waypoints_of,
)
from .model import gen3
from .tool import tool_record

#: Default fraction of each trapezoidal segment spent accelerating (and as long decelerating),
#: as MATLAB's trapveltraj.
DEFAULT_ACCEL_FRACTION = 1.0 / 3.0


def _trapezoid_durations(q: np.ndarray, vmax, amax, f: float) -> np.ndarray:
    """(k-1,) segment durations: the shortest T with the fixed shape (acceleration time f·T)
    that keeps every joint within its limits. The normalised profile s(τ) ∈ [0, 1] has peak
    rate ṡ = 1 / ((1 - f) T) and acceleration s̈ = 1 / (f (1 - f) T²); joint j moves by
    |Δq_j| s, so |Δq_j| ṡ ≤ v_j and |Δq_j| s̈ ≤ a_j give the two lower bounds on T."""
    d = np.abs(np.diff(q, axis=0))
    t_v = d / (vmax * (1.0 - f))
    t_a = np.sqrt(d / (amax * f * (1.0 - f)))
    # 1e-14 longer: the sampled peaks then stay ≤ the limits after rounding (a few ulps).
    return np.maximum(t_v, t_a).max(axis=1) * (1.0 + 1e-14)


def _trapezoid_profile(tau: np.ndarray, T: float, f: float):
    """Normalised three-phase profile (s, ṡ, s̈) at times tau ∈ [0, T] of a segment."""
    ta = f * T
    V = 1.0 / ((1.0 - f) * T)
    A = V / ta
    tau = np.clip(tau, 0.0, T)
    s = np.empty_like(tau)
    sd = np.empty_like(tau)
    sdd = np.zeros_like(tau)
    acc = tau < ta
    dec = tau > T - ta
    cru = ~(acc | dec)
    s[acc] = 0.5 * A * tau[acc] ** 2
    sd[acc] = A * tau[acc]
    sdd[acc] = A
    s[cru] = 0.5 * A * ta**2 + V * (tau[cru] - ta)
    sd[cru] = V
    r = T - tau[dec]
    s[dec] = 1.0 - 0.5 * A * r**2
    sd[dec] = A * r
    sdd[dec] = -A
    return s, sd, sdd


def _along_segments(q: np.ndarray, law_t: np.ndarray, starts, durations, profile):
    """(Q, QD, QDD) (m, dof) of the straight joint segments q_i → q_{i+1} timed by ``profile``.

    ``law_t`` (m,) are the law's sample times, ``starts`` (k,) and ``durations`` (k-1,) its
    segments'; ``profile(i, tau)`` gives the normalised (s, ṡ, s̈) of segment i at the times
    tau (n,) since its start, each (n,). A segment of zero duration (no joint moves) holds its
    end; the last sample is the goal exactly, at rest.
    """
    k, dof = q.shape
    Q = np.empty((len(law_t), dof))
    QD = np.zeros((len(law_t), dof))
    QDD = np.zeros((len(law_t), dof))
    # Segment of each sample: the last one starting at or before t (zero-length ones skipped).
    seg_of = np.clip(np.searchsorted(starts, law_t, side="right") - 1, 0, k - 2)
    for i in range(k - 1):
        idx = np.nonzero(seg_of == i)[0]
        if idx.size == 0:
            continue
        if durations[i] == 0.0:
            Q[idx] = q[i + 1]
            continue
        dq = q[i + 1] - q[i]
        s, sd, sdd = profile(i, law_t[idx] - starts[i])
        Q[idx] = q[i] + s[:, None] * dq
        QD[idx] = sd[:, None] * dq
        QDD[idx] = sdd[:, None] * dq
    Q[-1], QD[-1], QDD[-1] = q[-1], 0.0, 0.0
    return Q, QD, QDD


def _waypoint_trajectory(t, qs, robot, **kw) -> JointTrajectory:
    Q, QD, QDD = qs
    end_at_rest(QD, QDD)
    if robot is not None:  # the arm that runs it, tool included (the export check's)
        kw["info"]["tool"] = tool_record(robot)
    return JointTrajectory(
        t=t, q=Q, qd=QD, qdd=QDD, joint_names=joint_names_of(robot, Q.shape[1]), **kw
    )


def trapezoidal(
    q_waypoints,
    max_velocity=None,
    max_acceleration=None,
    *,
    robot=None,
    accel_fraction: float = DEFAULT_ACCEL_FRACTION,
    n_samples: int | None = None,
    dt: float | None = None,
) -> JointTrajectory:
    """Trapezoidal velocity profiles through joint waypoints, as MATLAB's ``trapveltraj``.

    Each segment q_i → q_{i+1} has three phases: it accelerates for ``accel_fraction`` of
    the segment's duration T (default 1/3, as trapveltraj), cruises, and decelerates for as
    long, starting and ending at rest (the arm stops at every waypoint). All joints share
    the segment's duration and one normalised profile s(τ) ∈ [0, 1],
    q = q_i + s(τ) (q_{i+1} − q_i), so they reach each waypoint together and move along the
    straight joint-space segment. T is the shortest with that shape that keeps every joint
    within ``max_velocity`` and ``max_acceleration`` (see :func:`_trapezoid_durations`): the
    slowest joint reaches one of its limits. ``accel_fraction = 0.5`` gives triangles.
    Repeated waypoints take no time.

    Args:
        q_waypoints: (k, dof) joint positions, k ≥ 2.
        max_velocity, max_acceleration: a number or (dof,) (rad/s, rad/s²); default from
            ``robot``.
        robot: a :class:`Robot` for default limits and joint names.
        accel_fraction: acceleration time / segment time, in (0, 0.5].
        n_samples: exactly this many uniform samples (default 1000), or
        dt: samples every dt s; the motion is then slowed uniformly (``info["time_scale"]``
            ≥ 1) to end on a sample.

    Returns:
        :class:`JointTrajectory` with strictly increasing ``t`` and ``waypoint_times`` (k,)
        (the waypoints need not fall on samples). ``info``: limits, ``accel_fraction``,
        ``q_waypoints``, ``segment_durations``, ``time_scale``.
    """
    q = waypoints_of(q_waypoints)
    vmax, amax = joint_limits(robot, q.shape[1], max_velocity, max_acceleration)
    return trapezoid_law(q, vmax, amax, accel_fraction, robot, n_samples, dt)


def trapezoid_law(q, vmax, amax, accel_fraction, robot, n_samples, dt) -> JointTrajectory:
    """:func:`trapezoidal` on checked values: ``q`` as :func:`moving_waypoints` gives it,
    ``vmax``, ``amax`` as :func:`joint_limits` does."""
    f = float(accel_fraction)
    if not 0.0 < f <= 0.5:
        raise OpahError(f"accel_fraction: expected a number in (0, 0.5], got {accel_fraction!r}")
    durations = _trapezoid_durations(q, vmax, amax, f)
    total = float(durations.sum())
    t, c = time_grid(total, n_samples, dt)
    durations = durations * c  # slowing uniformly: every segment by the same factor
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    starts[-1] = t[-1]  # the same number, without the rounding of the sum
    Q, QD, QDD = _along_segments(
        q, t, starts, durations, lambda i, tau: _trapezoid_profile(tau, durations[i], f)
    )
    return _waypoint_trajectory(
        t,
        (Q, QD, QDD),
        robot,
        law="trapezoidal",
        waypoint_times=starts,
        info={
            "max_velocity": vmax,
            "max_acceleration": amax,
            "accel_fraction": f,
            "q_waypoints": q,
            "segment_durations": durations,
            "time_scale": c,
        },
    )


def jerk_limited(
    q_waypoints,
    max_velocity=None,
    max_acceleration=None,
    max_jerk=None,
    *,
    robot=None,
    n_samples: int | None = None,
    dt: float | None = None,
) -> JointTrajectory:
    """Jerk-limited, time-optimal rest-to-rest motion through joint waypoints (Ruckig).

    Each segment q_i → q_{i+1} is Ruckig's time-optimal profile of the segment's path
    parameter under the tightest of the joints' velocity, acceleration and jerk limits: all
    joints share one normalised profile, so, as with :func:`trapezoidal`, the arm moves
    along the straight joint-space segment and stops at each waypoint. With an unbounded jerk it becomes the
    fastest trapezoid (the textbook d/v + v/a for one joint).

    Args:
        q_waypoints: (k, dof) joint positions, k ≥ 2.
        max_velocity, max_acceleration: a number or (dof,); default from ``robot``.
        max_jerk: a number or (dof,) (rad/s³). Kinova publishes no jerk limit for the Gen3:
            the default is ``DEFAULT_JERK_PER_ACCELERATION`` × the acceleration limit
            (full acceleration reached in 0.1 s).
        n_samples, dt: output sampling, as :func:`trapezoidal`.

    Requires the ``ruckig`` package (``pip install 'opah[jerk]'``).
    """
    _ruckig()
    q = waypoints_of(q_waypoints)
    vmax, amax = joint_limits(robot, q.shape[1], max_velocity, max_acceleration)
    return jerk_law(q, vmax, amax, max_jerk, robot, n_samples, dt)


def _ruckig():
    try:
        from ruckig import InputParameter, Result, Ruckig, Trajectory
    except ImportError:  # pragma: no cover - ruckig is in the `jerk` extra
        raise OpahError("jerk_limited needs ruckig: pip install 'opah[jerk]'") from None
    return InputParameter, Result, Ruckig, Trajectory


def jerk_law(q, vmax, amax, max_jerk, robot, n_samples, dt) -> JointTrajectory:
    """:func:`jerk_limited` on checked values: ``q`` as :func:`moving_waypoints` gives it,
    ``vmax``, ``amax`` as :func:`joint_limits` does; ``max_jerk`` as given (or None)."""
    InputParameter, Result, Ruckig, Trajectory = _ruckig()
    k, dof = q.shape
    if max_jerk is None:
        jmax = DEFAULT_JERK_PER_ACCELERATION * amax
    else:
        jmax = limits_of(max_jerk, None, "max_jerk", dof, "max_jerk")
    # One degree of freedom per segment: the path parameter σ ∈ [0, 1] of
    # q = q_i + σ (q_{i+1} − q_i), whose limits are the tightest of the joints' (|Δq_j| σ̇ ≤ v_j,
    # and so on). This keeps the straight joint segment exactly; Ruckig's own multi-DOF phase
    # synchronisation falls back to time synchronisation (curved joint paths) on some inputs.
    otg = Ruckig(1)
    segments: list[Any] = []  # a ruckig Trajectory per segment; None where no joint moves
    for i in range(k - 1):
        d = np.abs(q[i + 1] - q[i])
        moving = d > 0
        if not moving.any():
            segments.append(None)
            continue
        inp = InputParameter(1)
        inp.current_position = [0.0]
        inp.target_position = [1.0]
        inp.max_velocity = [float(np.min(vmax[moving] / d[moving]))]
        inp.max_acceleration = [float(np.min(amax[moving] / d[moving]))]
        inp.max_jerk = [float(np.min(jmax[moving] / d[moving]))]
        traj = Trajectory(1)
        try:
            result = otg.calculate(inp, traj)
        except Exception as exc:  # RuckigError (a multi-line dump of its input)
            raise OpahError(
                f"jerk_limited: Ruckig failed on segment {i} ({type(exc).__name__}); limits "
                "this far apart in magnitude are beyond its numerics"
            ) from None
        if result not in (Result.Working, Result.Finished):
            raise OpahError(f"jerk_limited: Ruckig failed on segment {i} ({result})")
        segments.append(traj)
    durations = np.array([0.0 if s is None else float(s.duration) for s in segments])
    t, c = time_grid(float(durations.sum()), n_samples, dt)
    starts = np.concatenate([[0.0], np.cumsum(durations)])

    def profile(i, tau):
        pva = [segments[i].at_time(min(x, durations[i])) for x in tau]
        return tuple(np.array([s[j][0] for s in pva]) for j in range(3))

    Q, QD, QDD = _along_segments(q, t / c, starts, durations, profile)
    QD /= c
    QDD /= c  # twice, not by c²: c can be 1e200 when dt dwarfs the motion
    QDD /= c
    return _waypoint_trajectory(
        t,
        (Q, QD, QDD),
        robot,
        law="jerk_limited",
        waypoint_times=starts * c,
        info={
            "max_velocity": vmax,
            "max_acceleration": amax,
            "max_jerk": jmax,
            "q_waypoints": q,
            "segment_durations": durations * c,
            "time_scale": c,
        },
    )


#: Default jerk limit of :func:`jerk_limited`, per unit of acceleration limit (1/s).
DEFAULT_JERK_PER_ACCELERATION = 10.0


def _toppra_joint(
    q_path: np.ndarray,
    ss: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
    gridpoints: int,
    n_samples: int | None,
    dt: float | None,
):
    try:
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:  # pragma: no cover - toppra is in the `motion` extra
        raise OpahError("time_optimal needs toppra: pip install 'opah[motion]'") from None
    from .shape_preserving_path import LeftAccelerationConstraint, ShapePreservingPath

    path = ShapePreservingPath(ss, q_path)
    vlim = np.column_stack([-vmax, vmax])
    alim = np.column_stack([-amax, amax])
    pc_vel = constraint.JointVelocityConstraint(vlim)
    pc_acc = constraint.JointAccelerationConstraint(alim)
    pc_left = LeftAccelerationConstraint(alim)
    # Every waypoint is a grid point (q'' jumps there), each interval split evenly.
    m = max(1, round((int(gridpoints) - 1) / (len(ss) - 1)))
    grid = np.append((ss[:-1, None] + np.diff(ss)[:, None] * (np.arange(m) / m)).ravel(), ss[-1])
    inst = algo.TOPPRA(
        [pc_vel, pc_acc, pc_left], path, gridpoints=grid, parametrizer="ParametrizeConstAccel"
    )
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise OpahError("time_optimal: TOPP-RA found no feasible parameterisation of the path")
    raw = float(traj.duration)
    # TOPP-RA enforces the limits at its grid points; between them (and at the sampled times)
    # they can be exceeded by a hair. Slow the whole trajectory uniformly by the factor that
    # brings every sample within the limits (t → c t, qd → qd / c, qdd → qdd / c²), measured
    # on a dense grid first, then on the output grid, whose stretch (for dt) only slows more.
    dense = np.linspace(0.0, raw, max(2000, 4 * int(gridpoints)))
    c = max(
        1.0,
        float(np.max(np.abs(traj(dense, 1)) / vmax)),
        float(np.sqrt(np.max(np.abs(traj(dense, 2)) / amax))),
    )
    for _ in range(4):  # the output samples can still exceed by a hair: slow a little more
        t, c_grid = time_grid(raw * c, n_samples, dt)
        scale = c * c_grid
        law_t = np.minimum(t / scale, raw)
        # The PCHIP keeps each joint between the waypoints it joins; this undoes the rounding
        # of its evaluation (≤ a few ulps), so waypoints within the limits give samples within.
        q = np.clip(np.asarray(traj(law_t), dtype=float), q_path.min(0), q_path.max(0))
        qd = np.asarray(traj(law_t, 1), dtype=float) / scale
        qdd = np.asarray(traj(law_t, 2), dtype=float) / scale / scale  # scale² can overflow
        if (np.abs(qd) <= vmax).all() and (np.abs(qdd) <= amax).all():
            break  # compared as stored: no peak one ulp over
        over = max(float(np.max(np.abs(qd) / vmax)), float(np.sqrt(np.max(np.abs(qdd) / amax))))
        c *= max(over, 1.0) * (1.0 + 1e-12)
    else:  # pragma: no cover - the factor converges in one step
        raise OpahError("time_optimal: could not bring the samples within the limits")
    return t, q, qd, qdd, {"toppra_duration": raw, "time_scale": scale}


#: Largest ``gridpoints`` :func:`time_optimal` takes: TOPP-RA's work and memory grow with
#: the grid (a QP per grid point), and 20 000 already resolves a path far beyond the 1 ms
#: sampling a controller takes.
MAX_GRIDPOINTS = 20_000


def _gridpoints(value) -> int | None:
    """``gridpoints`` checked: None or an integer in [3, MAX_GRIDPOINTS] (a path from rest
    to rest needs a grid point between its ends)."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise OpahError(f"gridpoints: expected an integer, got {value!r}")
    if not 3 <= value <= MAX_GRIDPOINTS:
        raise OpahError(f"gridpoints: expected 3 ≤ gridpoints ≤ {MAX_GRIDPOINTS}, got {value}")
    return int(value)


def time_optimal(
    path,
    robot=None,
    placement=None,
    *,
    n_points: int = 200,
    max_velocity=None,
    max_acceleration=None,
    orientation=None,
    q0=None,
    ss=None,
    gridpoints: int | None = None,
    n_samples: int | None = None,
    dt: float | None = None,
    ik_options: dict | None = None,
) -> JointTrajectory:
    """Time-optimal motion along a path under joint velocity and acceleration limits (TOPP-RA).

    Args:
        path: an :class:`opah.Curve` (scenario coordinates: sampled at ``n_points`` points of
            constant arc-length spacing, mapped by ``placement``, solved by seeded IK), or a
            (k, dof) joint path (then the path is its PCHIP interpolant).
        robot: default :func:`gen3`; placement: default ``Placement()`` (cm, no offset).
        max_velocity, max_acceleration: a number or (dof,); default the robot's limits.
        orientation, q0, ik_options: passed to :meth:`Robot.ik`.
        ss: (k,) path parameter of a joint path, increasing (default: normalised cumulative
            joint-space distance); a curve uses its normalised arc length.
        gridpoints: about this many TOPP-RA grid points, an integer in
            [3, :data:`MAX_GRIDPOINTS`] (default max(200, 2 k)): every waypoint is one and
            each interval is split evenly, so at least k.
        n_samples, dt: output sampling (default 1000 uniform samples).

    The path is the PCHIP interpolant of the joint path (:mod:`.shape_preserving_path`): each
    joint stays between the two waypoints of every interval, so waypoints within the position
    limits (as IK gives them, on a limit included) give samples within them. The motion starts
    and ends at rest. Every sample is within the velocity and acceleration limits: TOPP-RA
    bounds the acceleration at both ends of each grid interval (with the interval's own q''
    at a waypoint, where it jumps: :mod:`.shape_preserving_path`), not inside it, and the
    result is slowed uniformly by ``info["time_scale"]`` ≥ 1 (1.0008 on the paper's Example 1
    at dt = 1 ms, 1.021 on a gripper cell) so that every sample is within them.
    """
    gridpoints = _gridpoints(gridpoints)
    needs_robot = isinstance(path, Curve) or max_velocity is None or max_acceleration is None
    robot = gen3() if robot is None and needs_robot else robot
    info = {}
    if isinstance(path, Curve):
        q_path, s_norm, info = curve_joint_path(
            path, robot, placement, n_points, orientation, q0, ik_options
        )
        ss = s_norm
    else:
        q_path = finite(as_array(path, "path"), "path")
        if q_path.ndim != 2 or q_path.shape[0] < 2:
            raise ArrayShapeError(
                f"path: expected a Curve or a (k, dof) joint path, got shape {q_path.shape}"
            )
        check_joint_positions(q_path, "path")
        if ss is None:
            seg = np.linalg.norm(np.diff(q_path, axis=0), axis=1)
            if (seg == 0).any():
                raise OpahError("path: consecutive joint waypoints must differ (or pass ss)")
            ss = np.concatenate([[0.0], np.cumsum(seg)])
            ss /= ss[-1]
        else:
            ss = finite(as_array(ss, "ss"), "ss")
            if ss.shape != (q_path.shape[0],) or (np.diff(ss) <= 0).any():
                raise OpahError(f"ss: expected ({q_path.shape[0]},) strictly increasing")
    vmax, amax = joint_limits(robot, q_path.shape[1], max_velocity, max_acceleration)
    return toppra_law(q_path, ss, vmax, amax, gridpoints, robot, n_samples, dt, info)


def toppra_law(
    q_path, ss, vmax, amax, gridpoints, robot, n_samples, dt, info: dict
) -> JointTrajectory:
    """:func:`time_optimal` on checked values: ``q_path`` (k, dof) and ``ss`` (k,) increasing
    (a curve's IK solution and normalised arc length, say), ``vmax``, ``amax`` as
    :func:`joint_limits` gives them; ``info`` goes into the result's."""
    dof = q_path.shape[1]
    grid = max(200, 2 * q_path.shape[0]) if gridpoints is None else int(gridpoints)
    t, q, qd, qdd, extra = _toppra_joint(
        q_path, np.asarray(ss, float), vmax, amax, grid, n_samples, dt
    )
    info.update(extra, max_velocity=vmax, max_acceleration=amax, q_path=q_path)
    if robot is not None:
        info.setdefault("tool", tool_record(robot))
    end_at_rest(qd, qdd)
    return JointTrajectory(
        t=t,
        q=q,
        qd=qd,
        qdd=qdd,
        joint_names=joint_names_of(robot, dof),
        law="time_optimal",
        info=info,
    )
