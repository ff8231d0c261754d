"""Time laws for joint paths: trapezoidal segments (as MATLAB's trapveltraj), jerk-limited
segments (Ruckig) and TOPP-RA.

Each returns a :class:`JointTrajectory`: samples t (m,) in s and q, qd, qdd (m, dof) in rad,
rad/s, rad/s² (m, m/s, m/s² for prismatic joints).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import _atomic
from .._validate import as_array, finite, positive
from ..curve import Curve
from ..errors import ArrayShapeError, OpahError, UnreachableError
from .model import gen3
from .placement import Placement


@dataclass(frozen=True)
class JointTrajectory:
    """A sampled joint trajectory.

    Attributes:
        t: (m,) times (s), increasing from 0.
        q, qd, qdd: (m, dof) positions, velocities, accelerations.
        joint_names: names of the dof columns.
        law: "trapezoidal", "jerk_limited" or "time_optimal".
        waypoint_times: (k,) times at which the waypoints are reached (the waypoint laws),
            or None.
        info: extra data (e.g. ``points`` (n, 3) path in the base frame, ``ik`` IKSolution,
            ``time_scale`` applied to keep sampled limits).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    joint_names: list[str]
    law: str
    waypoint_times: np.ndarray | None = None
    info: dict = field(default_factory=dict, repr=False)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def dof(self) -> int:
        return self.q.shape[1]

    def __len__(self) -> int:
        return self.t.shape[0]

    def peak_velocity(self) -> np.ndarray:
        """(dof,) max |qd| over the samples."""
        return np.abs(self.qd).max(axis=0)

    def peak_acceleration(self) -> np.ndarray:
        """(dof,) max |qdd| over the samples."""
        return np.abs(self.qdd).max(axis=0)

    def to_dict(self) -> dict:
        """Plain lists (JSON-ready): law, duration, joint_names, t, q, qd, qdd, waypoint_times."""
        return {
            "law": self.law,
            "duration": self.duration,
            "joint_names": list(self.joint_names),
            "t": self.t.tolist(),
            "q": self.q.tolist(),
            "qd": self.qd.tolist(),
            "qdd": self.qdd.tolist(),
            "waypoint_times": None if self.waypoint_times is None else self.waypoint_times.tolist(),
        }

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """Columns t, q_<joint>…, qd_<joint>…, qdd_<joint>… (SI units); one row per sample.

        Writes to ``path`` when given; returns the CSV text either way.
        """
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        names = self.joint_names
        w.writerow(
            ["t"]
            + [f"q_{n}" for n in names]
            + [f"qd_{n}" for n in names]
            + [f"qdd_{n}" for n in names]
        )
        data = np.column_stack([self.t, self.q, self.qd, self.qdd])
        for row in data:
            w.writerow([repr(float(v)) for v in row])
        text = buf.getvalue()
        if path is not None:
            _atomic.write_text(path, text)
        return text


def _limits(value, robot, attr: str, dof: int, name: str) -> np.ndarray:
    if value is None:
        if robot is None:
            raise OpahError(f"{name}: give {name} or a robot to take it from")
        value = getattr(robot, attr)
    arr = as_array(value, name)
    if not np.isfinite(arr).all():
        raise OpahError(f"{name}: every joint needs a finite limit, got {value}")
    if np.ndim(value) == 0:
        arr = np.full(dof, float(np.reshape(arr, -1)[0]))
    if arr.shape != (dof,):
        raise ArrayShapeError(f"{name}: expected a number or shape ({dof},), got {arr.shape}")
    if (arr <= 0).any():
        raise OpahError(f"{name}: every limit must be > 0, got {arr}")
    return arr


def _names(robot, dof: int) -> list[str]:
    if robot is not None and len(robot.joint_names) == dof:
        return list(robot.joint_names)
    return [f"joint_{i + 1}" for i in range(dof)]


def _time_grid(
    duration: float, n_samples: int | None, dt: float | None
) -> tuple[np.ndarray, float]:
    """Sample times and the time stretch c ≥ 1 applied to the law (t_law = t / c).

    ``n_samples`` (default 1000): exactly that many uniform samples on [0, duration], c = 1.
    ``dt``: samples k·dt, k = 0..K with K = ceil(duration / dt); the law is slowed uniformly
    by c = K·dt / duration so that it ends exactly on the last sample (slowing keeps every
    velocity and acceleration limit). Both are strictly increasing.
    """
    if dt is not None:
        if n_samples is not None:
            raise OpahError("n_samples, dt: give one of them, not both")
        dt = positive(dt, "dt")
        k = max(1, math.ceil(duration / dt - 1e-9))
        if k > 10_000_000:
            raise OpahError(f"dt: {k + 1} samples for a {duration:.6g} s motion; use a larger dt")
        t = np.arange(k + 1, dtype=float) * dt
        return t, (k * dt) / duration
    n = 1000 if n_samples is None else int(n_samples)
    if n < 2 or (n_samples is not None and n != n_samples):
        raise OpahError(f"n_samples: an integer ≥ 2, got {n_samples}")
    return np.linspace(0.0, duration, n), 1.0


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
    return np.maximum(t_v, t_a).max(axis=1)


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


def _waypoints(q_waypoints) -> np.ndarray:
    q = finite(as_array(q_waypoints, "q_waypoints"), "q_waypoints")
    if q.ndim != 2 or q.shape[0] < 2:
        raise ArrayShapeError(f"q_waypoints: expected shape (k, dof) with k ≥ 2, got {q.shape}")
    if not (np.abs(np.diff(q, axis=0)) > 0).any():
        raise OpahError("q_waypoints: all waypoints are equal; there is no motion to time")
    return q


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
    q = _waypoints(q_waypoints)
    k, dof = q.shape
    vmax = _limits(max_velocity, robot, "max_velocity", dof, "max_velocity")
    amax = _limits(max_acceleration, robot, "max_acceleration", dof, "max_acceleration")
    f = float(accel_fraction)
    if not 0.0 < f <= 0.5:
        raise OpahError(f"accel_fraction: expected a number in (0, 0.5], got {accel_fraction!r}")
    durations = _trapezoid_durations(q, vmax, amax, f)
    total = float(durations.sum())
    t, c = _time_grid(total, n_samples, dt)
    durations = durations * c  # slowing uniformly: every segment by the same factor
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    starts[-1] = t[-1]  # the same number, without the rounding of the sum
    Q = np.empty((len(t), dof))
    QD = np.zeros((len(t), dof))
    QDD = np.zeros((len(t), dof))
    # Segment of each sample: the last one starting at or before t (zero-length ones skipped).
    seg_of = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, k - 2)
    for i in range(k - 1):
        idx = np.nonzero(seg_of == i)[0]
        if idx.size == 0:
            continue
        dq = q[i + 1] - q[i]
        if durations[i] == 0.0:
            Q[idx] = q[i + 1]
            continue
        s, sd, sdd = _trapezoid_profile(t[idx] - starts[i], durations[i], f)
        Q[idx] = q[i] + s[:, None] * dq
        QD[idx] = sd[:, None] * dq
        QDD[idx] = sdd[:, None] * dq
    Q[-1], QD[-1], QDD[-1] = q[-1], 0.0, 0.0  # the goal exactly, at rest
    return JointTrajectory(
        t=t,
        q=Q,
        qd=QD,
        qdd=QDD,
        joint_names=_names(robot, dof),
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
    try:
        from ruckig import InputParameter, Result, Ruckig, Trajectory
    except ImportError:  # pragma: no cover - ruckig is in the `jerk` extra
        raise OpahError("jerk_limited needs ruckig: pip install 'opah[jerk]'") from None
    q = _waypoints(q_waypoints)
    k, dof = q.shape
    vmax = _limits(max_velocity, robot, "max_velocity", dof, "max_velocity")
    amax = _limits(max_acceleration, robot, "max_acceleration", dof, "max_acceleration")
    if max_jerk is None:
        jmax = DEFAULT_JERK_PER_ACCELERATION * amax
    else:
        jmax = _limits(max_jerk, None, "max_jerk", dof, "max_jerk")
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
        result = otg.calculate(inp, traj)
        if result not in (Result.Working, Result.Finished):
            raise OpahError(f"jerk_limited: Ruckig failed on segment {i} ({result})")
        segments.append(traj)
    durations = np.array([0.0 if s is None else float(s.duration) for s in segments])
    t, c = _time_grid(float(durations.sum()), n_samples, dt)
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    law_t = t / c
    seg_of = np.clip(np.searchsorted(starts, law_t, side="right") - 1, 0, k - 2)
    Q = np.empty((len(t), dof))
    QD = np.zeros((len(t), dof))
    QDD = np.zeros((len(t), dof))
    for n, (tt, i) in enumerate(zip(law_t, seg_of, strict=True)):
        if segments[i] is None:
            Q[n] = q[i + 1]
            continue
        p, v, a = segments[i].at_time(min(tt - starts[i], durations[i]))
        dq = q[i + 1] - q[i]
        Q[n], QD[n], QDD[n] = q[i] + p[0] * dq, v[0] * dq, a[0] * dq
    QD /= c
    QDD /= c * c
    Q[-1], QD[-1], QDD[-1] = q[-1], 0.0, 0.0
    return JointTrajectory(
        t=t,
        q=Q,
        qd=QD,
        qdd=QDD,
        joint_names=_names(robot, dof),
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
        import toppra
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:  # pragma: no cover - toppra is in the `motion` extra
        raise OpahError("time_optimal needs toppra: pip install 'opah[motion]'") from None
    path = toppra.SplineInterpolator(ss, q_path)
    vlim = np.column_stack([-vmax, vmax])
    alim = np.column_stack([-amax, amax])
    pc_vel = constraint.JointVelocityConstraint(vlim)
    pc_acc = constraint.JointAccelerationConstraint(alim)
    grid = np.linspace(ss[0], ss[-1], int(gridpoints))
    inst = algo.TOPPRA(
        [pc_vel, pc_acc], path, gridpoints=grid, parametrizer="ParametrizeConstAccel"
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
        t, c_grid = _time_grid(raw * c, n_samples, dt)
        scale = c * c_grid
        law_t = np.minimum(t / scale, raw)
        q = np.asarray(traj(law_t), dtype=float)
        qd = np.asarray(traj(law_t, 1), dtype=float) / scale
        qdd = np.asarray(traj(law_t, 2), dtype=float) / (scale * scale)
        over = max(float(np.max(np.abs(qd) / vmax)), float(np.sqrt(np.max(np.abs(qdd) / amax))))
        if over <= 1.0:
            break
        c *= over * (1.0 + 1e-12)
    else:  # pragma: no cover - the factor converges in one step
        raise OpahError("time_optimal: could not bring the samples within the limits")
    return t, q, qd, qdd, {"toppra_duration": raw, "time_scale": scale}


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
            (k, dof) joint path (then the path is the cubic spline through it).
        robot: default :func:`gen3`; placement: default ``Placement()`` (cm, no offset).
        max_velocity, max_acceleration: a number or (dof,); default the robot's limits.
        orientation, q0, ik_options: passed to :meth:`Robot.ik`.
        ss: (k,) path parameter of a joint path, increasing (default: normalised cumulative
            joint-space distance); a curve uses its normalised arc length.
        gridpoints: TOPP-RA grid size (default max(200, 2 k)).
        n_samples, dt: output sampling (default 1000 uniform samples).

    The spline through the joint path starts and ends at rest. Every sample of the result is
    within the limits: TOPP-RA satisfies them at its grid points and the result is slowed
    uniformly by ``info["time_scale"]`` ≥ 1 (typically 1 + 1e-4) so that every sample does.
    """
    needs_robot = isinstance(path, Curve) or max_velocity is None or max_acceleration is None
    robot = gen3() if robot is None and needs_robot else robot
    info = {}
    if isinstance(path, Curve):
        q_path, s_norm, info = _curve_joint_path(
            path, robot, placement, n_points, orientation, q0, ik_options
        )
        ss = s_norm
    else:
        q_path = finite(as_array(path, "path"), "path")
        if q_path.ndim != 2 or q_path.shape[0] < 2:
            raise ArrayShapeError(
                f"path: expected a Curve or a (k, dof) joint path, got shape {q_path.shape}"
            )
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
    dof = q_path.shape[1]
    vmax = _limits(max_velocity, robot, "max_velocity", dof, "max_velocity")
    amax = _limits(max_acceleration, robot, "max_acceleration", dof, "max_acceleration")
    grid = max(200, 2 * q_path.shape[0]) if gridpoints is None else int(gridpoints)
    t, q, qd, qdd, extra = _toppra_joint(
        q_path, np.asarray(ss, float), vmax, amax, grid, n_samples, dt
    )
    info.update(extra, max_velocity=vmax, max_acceleration=amax, q_path=q_path)
    return JointTrajectory(
        t=t, q=q, qd=qd, qdd=qdd, joint_names=_names(robot, dof), law="time_optimal", info=info
    )


def arc_length_points(
    curve, n_points: int, *, exact: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """(t (n,), s (n,) normalised arc length) for n points of constant arc-length spacing.

    The default is the core's one-sweep table (:meth:`opah.Curve.arc_length_points`: each
    point to 1e-13 relative in s). ``exact=True`` calls ``curve.parameter_at_length`` for each
    point instead (the same tolerance, one integral from 0 per Newton step).
    """
    n = int(n_points)
    if n < 2:
        raise OpahError(f"n_points: at least 2, got {n_points}")
    if exact:
        length = curve.length()
        s = np.linspace(0.0, length, n)
        t = np.asarray(curve.parameter_at_length(s), dtype=float)
        return t, s / length
    return curve.arc_length_points(n)


def _curve_joint_path(
    curve, robot, placement, n_points, orientation, q0, ik_options, exact_arc_length=False
):
    placement = Placement() if placement is None else placement
    t, s_norm = arc_length_points(curve, n_points, exact=exact_arc_length)
    pts = curve.evaluate(t)
    if pts.shape[1] == 2:  # a planar scenario lies in z = 0
        pts = np.column_stack([pts, np.zeros(len(pts))])
    base = placement.apply(pts)
    try:
        sol = robot.ik(base, orientation, q0, **(ik_options or {}))
    except UnreachableError as exc:
        # Say where on the curve: the index alone means little to a caller holding a Curve.
        i = exc.index
        p = pts[i]
        err = UnreachableError(
            f"path point {i} of {len(pts)} (curve t = {t[i]:.6f}, scenario point "
            f"({p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}), {placement!r}): {exc}"
        )
        err.index, err.reason, err.t = i, exc.reason, float(t[i])
        raise err from None
    return sol.q, s_norm, {"points": base, "ik": sol, "t_curve": t, "placement": placement}
