"""A slow, obviously-correct numpy reference of the curve mathematics.

Nothing here is used by opah's fast paths: the Rust core is tested against it (the parity-test
idea of dhermes/bezier). It builds each basis function *from its definition* (paper Eq. 1) as a
:class:`numpy.polynomial.Polynomial`, so derivatives come from polynomial arithmetic, not from
the power-form bookkeeping of the core. Integrals use scipy's adaptive QUADPACK (``quad``).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.polynomial import Polynomial as P
from scipy.integrate import quad

_T = P([0.0, 1.0])
_S = P([1.0, -1.0])  # 1 - t


def basis_polynomials(shape) -> list[P]:
    """The four basis functions b0..b3 of paper Eq. 1 as polynomials in t."""
    l1, l2, l3 = (float(v) for v in shape)
    return [
        _S**3 * (1 - l1 * _T),
        3 * _S**2 * _T * (1 + l1 / 3 * _S - l2 / 2 * _T),
        3 * _S * _T**2 * (1 + l2 / 2 * _S - l3 / 3 * _T),
        _T**3 * (1 + l3 * _S),
    ]


def basis(t, shape) -> np.ndarray:
    """(n, 4) basis values at t."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.stack([b(t) for b in basis_polynomials(shape)], axis=1)


class ReferenceCurve:
    """r(t) = Σ b_i(t) P_i with each coordinate a Polynomial; (4, d) control points."""

    def __init__(self, control_points, shape):
        self.p = np.asarray(control_points, dtype=float)
        self.shape = tuple(float(v) for v in shape)
        bs = basis_polynomials(self.shape)
        self.coords = [
            sum((bs[i] * self.p[i, j] for i in range(4)), P([0.0])) for j in range(self.p.shape[1])
        ]

    def derivative(self, t, order: int = 0) -> np.ndarray:
        """(n, d) values of the order-th derivative (order 0: the points)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return np.stack([c.deriv(order)(t) if order else c(t) for c in self.coords], axis=1)

    def _3d(self, t, order):
        v = self.derivative(t, order)
        if v.shape[1] == 2:
            v = np.concatenate([v, np.zeros((v.shape[0], 1))], axis=1)
        return v

    def curvature(self, t) -> np.ndarray:
        d1, d2 = self._3d(t, 1), self._3d(t, 2)
        return np.linalg.norm(np.cross(d1, d2), axis=1) / np.linalg.norm(d1, axis=1) ** 3

    def torsion(self, t) -> np.ndarray:
        d1, d2, d3 = self._3d(t, 1), self._3d(t, 2), self._3d(t, 3)
        c = np.cross(d1, d2)
        n2 = np.einsum("ij,ij->i", c, c)
        num = np.einsum("ij,ij->i", c, d3)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(n2 > 0, num / n2, 0.0)

    def _integral(self, f, eps=1e-13) -> float:
        val, _ = quad(
            lambda u: float(f(np.array([u]))[0]),
            0.0,
            1.0,
            epsabs=0.0,
            epsrel=max(eps, 2e-14),
            limit=1000,
        )
        return val

    def length(self, eps: float = 2e-14) -> float:
        return self._integral(lambda u: np.linalg.norm(self.derivative(u, 1), axis=1), eps)

    def arc_length(self, t: float, eps: float = 2e-14) -> float:
        val, _ = quad(
            lambda u: float(np.linalg.norm(self.derivative(np.array([u]), 1))),
            0.0,
            t,
            epsabs=0.0,
            epsrel=max(eps, 2e-14),
            limit=1000,
        )
        return val

    def jerk_energy(self) -> float:
        # ||r'''||² is a polynomial: integrate it exactly.
        sq = sum((c.deriv(3) ** 2 for c in self.coords), P([0.0]))
        integ = sq.integ()
        return float(integ(1.0) - integ(0.0))

    def curvature_energy(self) -> float:
        return self._integral(lambda u: self.curvature(u) ** 2, 1e-12)

    def mean_curvature(self) -> float:
        return self._integral(self.curvature, 1e-12)

    def mean_abs_torsion(self) -> float:
        return self._integral(lambda u: np.abs(self.torsion(u)), 1e-10)

    def distance_objective(self) -> float:
        def f(u):
            r = self.derivative(u, 0)
            return sum(np.linalg.norm(r - self.p[i], axis=1) for i in range(4))

        return self._integral(f, 1e-13)

    def metrics(self) -> dict[str, float]:
        return {
            "length": self.length(),
            "curvature_energy": self.curvature_energy(),
            "jerk_energy": self.jerk_energy(),
            "mean_curvature": self.mean_curvature(),
            "mean_abs_torsion": self.mean_abs_torsion(),
            "distance_objective": self.distance_objective(),
        }


def arc_length_table(curve, n: int, grid: int = 2048) -> np.ndarray:
    """Parameters t, shape (n,), of n points of constant arc-length spacing, by a numpy table.

    The method opah's trajectory code used before the core had its own table: 8-point
    Gauss–Legendre on ``grid`` equal intervals of t, inverted by linear interpolation and three
    Newton steps on the arc length. ``curve`` is anything with ``derivative(t, order)``
    returning shape (m, d) for t of shape (m,) (:class:`ReferenceCurve` or :class:`opah.Curve`).
    The ends are exactly t = 0 and t = 1.

    >>> t = arc_length_table(ReferenceCurve([[0, 0], [1, 0], [2, 0], [3, 0]], (0, 0, 0)), 3)
    >>> t.shape, float(t[0]), float(t[-1])
    ((3,), 0.0, 1.0)
    """
    x, w = np.polynomial.legendre.leggauss(8)

    def seg(a, b):
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        u = (mid[:, None] + half[:, None] * x[None, :]).ravel()
        speed = np.linalg.norm(curve.derivative(np.clip(u, 0, 1), 1), axis=1).reshape(len(a), -1)
        return half * (speed @ w)

    knots = np.linspace(0.0, 1.0, grid + 1)
    table = np.concatenate([[0.0], np.cumsum(seg(knots[:-1], knots[1:]))])
    s = np.linspace(0.0, table[-1], n)
    t = np.interp(s, table, knots)
    for _ in range(3):
        k = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, grid - 1)
        f = table[k] + seg(knots[k], t) - s
        t = np.clip(t - f / np.linalg.norm(curve.derivative(t, 1), axis=1), 0.0, 1.0)
    t[0], t[-1] = 0.0, 1.0
    return t


@lru_cache(maxsize=8)
def _unit_rule(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``nodes``-point Gauss–Legendre rule on [0, 1], (nodes,) nodes and weights, read-only.

    Cached: ``leggauss`` solves an eigenproblem, over a second at 1024 nodes, and tests call
    :func:`vectorized_metrics` per curve."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    t, w = 0.5 * (x + 1.0), 0.5 * w
    t.flags.writeable = w.flags.writeable = False
    return t, w


def vectorized_metrics(control_points, shapes, nodes: int = 64) -> dict[str, np.ndarray]:
    """The metrics of many λ at once with fixed Gauss–Legendre nodes, vectorised over samples.

    This is what a numpy user would naturally write (and what ``benches/compare_numpy.py``
    times against opah): evaluate the basis at ``nodes`` fixed nodes for every sample as
    (S, nodes, 3) arrays, then weight and sum. Accuracy is that of the fixed rule (no error
    control); memory is O(S × nodes).
    """
    p = np.asarray(control_points, dtype=float)
    if p.shape[1] == 2:
        p = np.concatenate([p, np.zeros((4, 1))], axis=1)
    lam = np.asarray(shapes, dtype=float)
    t, w = _unit_rule(int(nodes))
    l1, l2, l3 = (lam[:, k : k + 1] for k in range(3))  # (S, 1)
    s = 1.0 - t
    e1, e2, e3 = p[1] - p[0], p[2] - p[1], p[3] - p[2]
    cbc = (
        (s**3)[:, None] * p[0]
        + (3 * s**2 * t)[:, None] * p[1]
        + (3 * s * t**2)[:, None] * p[2]
        + (t**3)[:, None] * p[3]
    )

    def lam_terms(f1, f2, f3):
        return (
            l1[..., None] * f1[None, :, None] * e1
            + l2[..., None] * f2[None, :, None] * e2
            + l3[..., None] * f3[None, :, None] * e3
        )

    # The λ terms t(1-t)³, (3/2)t²(1-t)², t³(1-t) and their derivatives.
    g = [t * s**3, 1.5 * t**2 * s**2, t**3 * s]
    g1 = [s**3 - 3 * t * s**2, 1.5 * (2 * t * s**2 - 2 * t**2 * s), 3 * t**2 * s - t**3]
    g2 = [-6 * s**2 + 6 * t * s, 1.5 * (2 * s**2 - 8 * t * s + 2 * t**2), 6 * t * s - 6 * t**2]
    g3 = [18 * s - 6 * t, 1.5 * (-12 * s + 12 * t), 6 * s - 18 * t]
    c1 = 3 * ((s**2)[:, None] * e1 + (2 * s * t)[:, None] * e2 + (t**2)[:, None] * e3)
    c2 = 6 * (s[:, None] * (p[2] - 2 * p[1] + p[0]) + t[:, None] * (p[3] - 2 * p[2] + p[1]))
    c3 = 6 * (p[3] - 3 * p[2] + 3 * p[1] - p[0])
    r = cbc[None] + lam_terms(*g)
    d1 = c1[None] + lam_terms(*g1)
    d2 = c2[None] + lam_terms(*g2)
    d3 = c3[None, None] + lam_terms(*g3)
    speed = np.linalg.norm(d1, axis=2)
    cr = np.cross(d1, d2)
    crn2 = np.einsum("snk,snk->sn", cr, cr)
    kappa = np.sqrt(crn2) / speed**3
    with np.errstate(invalid="ignore", divide="ignore"):
        tau = np.where(crn2 > 0, np.einsum("snk,snk->sn", cr, d3) / crn2, 0.0)
    dsum = sum(np.linalg.norm(r - p[i], axis=2) for i in range(4))
    jerk = np.einsum("snk,snk->sn", d3, d3)
    return {
        "length": speed @ w,
        "curvature_energy": (kappa**2) @ w,
        "jerk_energy": jerk @ w,
        "mean_curvature": kappa @ w,
        "mean_abs_torsion": np.abs(tau) @ w,
        "distance_objective": dsum @ w,
    }


def _rot_axis(axis, angle) -> np.ndarray:
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


def _rot_rpy(rpy) -> np.ndarray:
    r, p, y = rpy
    return _rot_axis((0, 0, 1), y) @ _rot_axis((0, 1, 0), p) @ _rot_axis((1, 0, 0), r)


def link_frames(joints, q) -> list[tuple[np.ndarray, np.ndarray]]:
    """Frames (R (3, 3), p (3,)) of the base and after each moving joint, for a URDF joint
    list and one q (dof,): products of the URDF transforms written out in numpy."""
    rot, pos = np.eye(3), np.zeros(3)
    frames = [(rot.copy(), pos.copy())]
    k = 0
    for j in joints:
        pos = pos + rot @ np.asarray(j.xyz, float)
        rot = rot @ _rot_rpy(j.rpy)
        if j.type == "fixed":
            continue
        if j.type == "prismatic":
            pos = pos + rot @ (np.asarray(j.axis, float) / np.linalg.norm(j.axis)) * q[k]
        else:
            rot = rot @ _rot_axis(j.axis, q[k])
        k += 1
        frames.append((rot.copy(), pos.copy()))
    return frames


def end_frame(joints, q) -> tuple[np.ndarray, np.ndarray]:
    """(R (3, 3), p (3,)) after every joint, the fixed ones at the end included (a tool's
    TCP), for one q (dof,)."""
    rot, pos = link_frames(joints, q)[-1]
    last = max(i for i, j in enumerate(joints) if j.type != "fixed")
    for j in joints[last + 1 :]:
        pos = pos + rot @ np.asarray(j.xyz, float)
        rot = rot @ _rot_rpy(j.rpy)
    return rot, pos


def capsule_segments(robot, q) -> np.ndarray:
    """(k, 2, 3) end points of the robot's collision capsules in the base frame at q (dof,)."""
    frames = link_frames(robot.joints, q)
    out = []
    for c in robot.collision:
        rot, pos = frames[c.frame]
        out.append([rot @ np.asarray(c.a) + pos, rot @ np.asarray(c.b) + pos])
    return np.array(out)


def segment_point_distance(a, b, p) -> np.ndarray:
    """Distances from points p (..., 3) to the segments a–b (..., 3), broadcast."""
    ab = b - a
    l2 = np.maximum((ab * ab).sum(-1), 1e-300)
    u = np.clip(((p - a) * ab).sum(-1) / l2, 0.0, 1.0)
    return np.linalg.norm(p - (a + u[..., None] * ab), axis=-1)


def segment_box_distance(a, b, center, half_extents, iterations: int = 80) -> np.ndarray:
    """Distances from the segments a–b (..., 3) to an axis-aligned box (0 inside), broadcast.

    The distance of a + u (b − a) to a convex set is convex in u, so a golden-section search
    over u ∈ [0, 1] finds its minimum; 80 steps shrink the bracket to 0.618⁸⁰ ≈ 2e-17 of the
    segment. A numpy reference for tests, independent of the core's closed form.
    """
    a, b = np.asarray(a, float), np.asarray(b, float)
    c, h = np.asarray(center, float), np.asarray(half_extents, float)

    def dist(u):
        p = a + u[..., None] * (b - a)
        return np.linalg.norm(np.maximum(np.abs(p - c) - h, 0.0), axis=-1)

    shape = np.broadcast_shapes(a.shape, b.shape)[:-1]
    lo, hi = np.zeros(shape), np.ones(shape)
    g = (np.sqrt(5.0) - 1.0) / 2.0
    for _ in range(iterations):
        x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(x1) <= dist(x2)  # a minimum lies in [lo, x2]
        hi, lo = np.where(left, x2, hi), np.where(left, lo, x1)
    u = 0.5 * (lo + hi)
    return np.minimum(dist(u), np.minimum(dist(np.zeros(shape)), dist(np.ones(shape))))
