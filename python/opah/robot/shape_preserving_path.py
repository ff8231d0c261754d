"""The joint path that TOPP-RA times: a shape-preserving (PCHIP) interpolant of the IK points.

A cubic spline through points that sit on a joint limit (the IK clamps there) rings past it,
by up to ~1e-4 rad on a 200-point path. SciPy's :class:`~scipy.interpolate.PchipInterpolator`
(Fritsch–Butland slopes) is monotone on every interval, so each joint stays between the two
waypoints it joins: waypoints within the limits give a path within them. It is C¹ only: q''
jumps at the waypoints, so the acceleration constraint is also imposed with the left-hand
limits of q'' (:class:`LeftAccelerationConstraint`) on a grid that holds every waypoint.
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
    the grid points; with the ordinary constraint it bounds both sides of a waypoint."""

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        return super().compute_constraint_params(_LeftLimits(path), gridpoints, *args, **kwargs)
