"""Time laws for joint paths: trapezoidal segments (as MATLAB's trapveltraj) and TOPP-RA.

Both return a :class:`JointTrajectory`: samples t (m,) in s and q, qd, qdd (m, dof) in rad,
rad/s, rad/s² (m, m/s, m/s² for prismatic joints).
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass, field

import numpy as np

from .. import _atomic
from .._validate import as_array, finite, positive
from ..errors import ArrayShapeError, OpahError, UnreachableError


@dataclass(frozen=True)
class JointTrajectory:
    """A sampled joint trajectory.

    Attributes:
        t: (m,) times (s), increasing from 0.
        q, qd, qdd: (m, dof) positions, velocities, accelerations.
        joint_names: names of the dof columns.
        law: "trapezoidal" or "time_optimal".
        waypoint_times: (k,) times at which the waypoints are reached (trapezoidal), or None.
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


def _sample_times(
    duration: float, n_samples: int | None, dt: float | None, extra: np.ndarray
) -> np.ndarray:
    if dt is not None:
        dt = positive(dt, "dt")
        base = np.arange(0.0, duration, dt)
    else:
        n = 1000 if n_samples is None else int(n_samples)
        if n < 2:
            raise OpahError(f"n_samples: at least 2, got {n_samples}")
        base = np.linspace(0.0, duration, n)
    return np.unique(np.concatenate([base, extra, [0.0, duration]]))


def trapezoidal(
    q_waypoints,
    max_velocity=None,
    max_acceleration=None,
    *,
    robot=None,
    n_samples: int | None = None,
    dt: float | None = None,
) -> JointTrajectory:
    """Trapezoidal velocity profiles through joint waypoints, in the manner of MATLAB's trapveltraj.

    Each segment q_i → q_{i+1} accelerates, cruises and decelerates, and starts and ends at
    rest (as trapveltraj: the arm stops at every waypoint, so q and qd are continuous and qd = 0
    at each waypoint). All joints share the segment's duration and one normalised profile
    s(τ) ∈ [0, 1], q = q_i + s(τ) (q_{i+1} - q_i), so they reach each waypoint together and move
    along the straight joint-space segment. The profile is the fastest such one: its peak rate
    and acceleration are the largest with |Δq_j| ṡ ≤ v_j and |Δq_j| s̈ ≤ a_j for every joint j,
    so the slowest joint sets the segment's time (a triangle when the cruise speed is not
    reached). Repeated waypoints take no time.

    Args:
        q_waypoints: (k, dof) joint positions, k ≥ 2.
        max_velocity, max_acceleration: a number or (dof,) (rad/s, rad/s²); default from
            ``robot``.
        robot: a :class:`Robot` for default limits and joint names.
        n_samples: uniform samples (default 1000) or ``dt`` (s); the waypoint and switching
            times are always added.

    Returns:
        :class:`JointTrajectory` with ``waypoint_times`` (k,).
    """
    q = finite(as_array(q_waypoints, "q_waypoints"), "q_waypoints")
    if q.ndim != 2 or q.shape[0] < 2:
        raise ArrayShapeError(f"q_waypoints: expected shape (k, dof) with k ≥ 2, got {q.shape}")
    k, dof = q.shape
    vmax = _limits(max_velocity, robot, "max_velocity", dof, "max_velocity")
    amax = _limits(max_acceleration, robot, "max_acceleration", dof, "max_acceleration")

    # Per segment: duration T, blend time ta, peak normalised rate V and acceleration A.
    segs = []
    for i in range(k - 1):
        d = np.abs(q[i + 1] - q[i])
        moving = d > 0
        if not moving.any():
            segs.append((0.0, 0.0, 0.0, 0.0))
            continue
        v_star = float(np.min(vmax[moving] / d[moving]))
        a_star = float(np.min(amax[moving] / d[moving]))
        if v_star * v_star / a_star >= 1.0:  # triangle: the cruise rate is never reached
            ta = 1.0 / np.sqrt(a_star)
            segs.append((2.0 * ta, ta, a_star * ta, a_star))
        else:
            ta = v_star / a_star
            segs.append((1.0 / v_star + ta, ta, v_star, a_star))
    durations = np.array([s[0] for s in segs])
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    total = float(starts[-1])
    if total == 0.0:
        raise OpahError("q_waypoints: all waypoints are equal; there is no motion to time")
    switch = np.concatenate(
        [starts, starts[:-1] + [s[1] for s in segs], starts[1:] - [s[1] for s in segs]]
    )
    t = _sample_times(total, n_samples, dt, switch)

    m = t.shape[0]
    Q = np.empty((m, dof))
    QD = np.zeros((m, dof))
    QDD = np.zeros((m, dof))
    # Segment of each sample: the last segment starting at or before t (zero-length ones skipped).
    seg_of = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, k - 2)
    for i, (T, ta, V, A) in enumerate(segs):
        idx = np.nonzero(seg_of == i)[0]
        if idx.size == 0:
            continue
        dq = q[i + 1] - q[i]
        if T == 0.0:
            Q[idx] = q[i + 1]
            continue
        tau = np.clip(t[idx] - starts[i], 0.0, T)
        s = np.empty_like(tau)
        sd = np.empty_like(tau)
        sdd = np.empty_like(tau)
        acc = tau < ta
        dec = tau > T - ta
        cru = ~(acc | dec)
        s[acc] = 0.5 * A * tau[acc] ** 2
        sd[acc] = A * tau[acc]
        sdd[acc] = A
        s[cru] = 0.5 * A * ta**2 + V * (tau[cru] - ta)
        sd[cru] = V
        sdd[cru] = 0.0
        r = T - tau[dec]
        s[dec] = 1.0 - 0.5 * A * r**2
        sd[dec] = A * r
        sdd[dec] = -A
        Q[idx] = q[i] + s[:, None] * dq
        QD[idx] = sd[:, None] * dq
        QDD[idx] = sdd[:, None] * dq
    # Waypoints exactly (the profile reaches s = 1 to rounding).
    wi = np.searchsorted(t, starts)
    Q[wi] = q
    QD[wi] = 0.0
    return JointTrajectory(
        t=t,
        q=Q,
        qd=QD,
        qdd=QDD,
        joint_names=_names(robot, dof),
        law="trapezoidal",
        waypoint_times=starts,
        info={"max_velocity": vmax, "max_acceleration": amax},
    )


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
    import logging

    logging.getLogger("toppra").setLevel(logging.WARNING)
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
    t = _sample_times(raw, n_samples, dt, np.array([]))
    q = np.asarray(traj(t), dtype=float)
    qd = np.asarray(traj(t, 1), dtype=float)
    qdd = np.asarray(traj(t, 2), dtype=float)
    # TOPP-RA enforces the limits at its grid points; between them (and at the sampled times)
    # they can be exceeded by a hair. Slow the whole trajectory uniformly by the factor that
    # brings every sample within the limits (t → c t, qd → qd / c, qdd → qdd / c²).
    c = max(1.0, float(np.max(np.abs(qd) / vmax)), float(np.sqrt(np.max(np.abs(qdd) / amax))))
    return t * c, q, qd / c, qdd / (c * c), {"toppra_duration": raw, "time_scale": c}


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
    from ..curve import Curve
    from .model import gen3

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


_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


def _speed_integral(curve, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """∫_a^b ||r'(u)|| du for arrays a, b, by 8-point Gauss–Legendre on each [a, b]."""
    mid, half = 0.5 * (a + b), 0.5 * (b - a)
    u = (mid[:, None] + half[:, None] * _GL_X[None, :]).ravel()
    speed = np.linalg.norm(curve.derivative(np.clip(u, 0.0, 1.0)), axis=1).reshape(len(a), -1)
    return half * (speed @ _GL_W)


def arc_length_points(
    curve, n_points: int, *, exact: bool = False, grid: int = 2048
) -> tuple[np.ndarray, np.ndarray]:
    """(t (n,), s (n,) normalised arc length) for n points of constant arc-length spacing.

    ``exact=True`` calls ``curve.parameter_at_length`` (≈ 1e-14 relative, but it costs tens of
    ms per point). The default tabulates s(t) on ``grid`` intervals with 8-point
    Gauss–Legendre each (the speed is smooth: the rule is exact to rounding on intervals of
    width 1/2048 unless the curve nearly stops) and refines each t by three Newton steps on
    s(t) - s = 0 with the same rule, so both agree to ~1e-12 relative (tested).
    """
    n = int(n_points)
    if n < 2:
        raise OpahError(f"n_points: at least 2, got {n_points}")
    if exact:
        length = curve.length()
        s = np.linspace(0.0, length, n)
        t = np.asarray(curve.parameter_at_length(s), dtype=float)
        return t, s / length
    knots = np.linspace(0.0, 1.0, int(grid) + 1)
    table = np.concatenate([[0.0], np.cumsum(_speed_integral(curve, knots[:-1], knots[1:]))])
    length = table[-1]
    if not length > 0:
        raise OpahError("curve: zero length")
    s = np.linspace(0.0, length, n)
    t = np.interp(s, table, knots)
    for _ in range(3):
        k = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
        f = table[k] + _speed_integral(curve, knots[k], t) - s
        speed = np.linalg.norm(curve.derivative(t), axis=1)
        step = np.where(speed > 0, f / np.maximum(speed, 1e-300), 0.0)
        t = np.clip(t - step, 0.0, 1.0)
    t[0], t[-1] = 0.0, 1.0
    return t, s / length


def _curve_joint_path(
    curve, robot, placement, n_points, orientation, q0, ik_options, exact_arc_length=False
):
    from .placement import Placement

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
