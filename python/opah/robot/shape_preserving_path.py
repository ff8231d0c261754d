"""The joint path that TOPP-RA times: a shape-preserving (PCHIP) interpolant of the IK points.

A cubic spline through points that sit on a joint limit (the IK clamps there) rings past it,
by up to ~1e-4 rad on a 200-point path. SciPy's :class:`~scipy.interpolate.PchipInterpolator`
(Fritsch–Butland slopes) is monotone on every interval, so each joint stays between the two
waypoints it joins: waypoints within the limits give a path within them. It is C¹ only: q''
jumps at the waypoints, which are all grid points. TOPP-RA's control u_i is the path
acceleration on the interval [s_i, s_i+1], and toppra's interpolation scheme bounds the joint
acceleration q' u_i + q'' x at both ends of it (x = ṡ², x_i at the start, x_i + 2 Δ_i u_i at
the end), taking q'' as the path evaluates it at each grid point: the next piece's at a
waypoint. The end of an interval therefore needs q'' from the left: that is the end row of
:class:`LeftAccelerationConstraint`. Inside an interval nothing bounds the acceleration: the
uniform slow-down of :func:`~opah.robot.time_optimal` brings every sample within the limits.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator
from toppra.constraint import JointAccelerationConstraint
from toppra.interpolator import AbstractGeometricPath


class ShapePreservingPath(AbstractGeometricPath):
    """PCHIP through ``q`` (k, dof) at path positions ``ss`` (k,) increasing; evaluates
    q (order 0), q' (1) and q'' (2) as (n, dof) at path positions (n,); ``left=True`` takes
    the piece to the left of a waypoint (the left-hand limit there)."""

    def __init__(self, ss: np.ndarray, q: np.ndarray):
        self._ss = np.asarray(ss, float)
        self._pp = [PchipInterpolator(self._ss, q, axis=0, extrapolate=False)]
        self._pp += [self._pp[0].derivative(1), self._pp[0].derivative(2)]
        self._dof = q.shape[1]

    def __call__(self, path_positions, order: int = 0, left: bool = False) -> np.ndarray:
        s = np.clip(np.asarray(path_positions, float), self._ss[0], self._ss[-1])
        if not left:
            return self._pp[order](s)
        pp = self._pp[order]
        # The piece ending at s for a waypoint s, else the piece holding s.
        i = np.clip(np.searchsorted(self._ss, s, side="left") - 1, 0, len(self._ss) - 2)
        x = (s - self._ss[i])[..., None]
        c = pp.c[:, i]  # (order+1 coefficients, n, dof), highest power first
        out = np.zeros(c.shape[1:])
        for coef in c:
            out = out * x + coef
        return out

    @property
    def dof(self) -> int:
        return self._dof

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self._ss[0], self._ss[-1]])

    @property
    def waypoints(self):
        return self._ss, self._pp[0](self._ss)


class _LeftLimits:
    """``path`` seen from the left of each grid point (what toppra's constraint asks of it)."""

    def __init__(self, path: ShapePreservingPath):
        self._path = path
        self.dof = path.dof

    def __call__(self, s, order: int = 0):
        return self._path(s, order, left=True)


class LeftAccelerationConstraint(JointAccelerationConstraint):
    """Joint acceleration limits ``alim`` (dof, 2) with q', q'' taken as left-hand limits at
    the grid points. With toppra's interpolation scheme its end rows bound the acceleration
    at the end of every grid interval with the q'' of that interval (the ordinary
    constraint's end rows take the next piece's q'' there). Its start rows pair the left-hand
    q'' at s_i with the control to the right of s_i: no acceleration the motion has, only a
    further restriction. Without them (start rows from the right only) the gripper cell of
    the tests took 1.028 s instead of 0.973 s (time_scale 1.052 instead of 1.021), so they
    are kept."""

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        return super().compute_constraint_params(_LeftLimits(path), gridpoints, *args, **kwargs)
