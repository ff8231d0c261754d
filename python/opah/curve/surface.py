"""Ruled and developable robot-pose surfaces from a pair of curves (paper §5, docs/design.md §3).

Two directrices r_A, r_B (cubic Bézier curves with shape parameters, same dimension) span the
ruled surface

    R(v, t) = (1 - v) r_A(t) + v r_B(t) = r_A(t) + v d(t),   d = r_B - r_A,   v, t ∈ [0, 1].

(The paper's Eq. 13 prints "(1 - t) r_A(t)": a typo; with (1 - t) the surface would not contain
r_A, and Eq. 12 with r = r_A, d = r_B - r_A gives (1 - v).)

It is developable iff its developability degree

    Δ(t) = det[r_A'(t), d(t), d'(t)] = r_A'(t) · (d(t) × d'(t))      (length³)

vanishes for every t (paper Eq. 14). Δ is a polynomial in t (r_A' has degree 3, d degree 4, d'
degree 3), so its maximum over [0, 1] is found exactly: at an end or at a real root of Δ'.

Curves of dimension 2 are embedded in the plane z = 0; every point array is (n, 3) float64.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import mesh_io
from .._validate import as_array, finite, positive
from ..errors import ArrayShapeError, DegenerateError, OpahError
from .bezier import Curve
from .polynomial import candidates, deriv, horner, max_norm, pad3, triple, weights

#: is_developable's default: max |Δ| ≤ RELATIVE_TOLERANCE × max||r_A'|| · max||d|| · max||d'||.
RELATIVE_TOLERANCE = 1e-10

_MAX_GRID = 10**8  # vertices; a larger mesh is almost surely a typo and would exhaust memory


# --- argument checks -------------------------------------------------------------------------


def _params(x, name: str) -> tuple[np.ndarray, bool]:
    """(flat float64 array in [0, 1], was it a scalar?) for a number or a 1-D array."""
    scalar = np.ndim(x) == 0
    arr = as_array(x, name)
    if arr.ndim > 1:
        raise ArrayShapeError(f"{name}: expected a number or a 1-D array, got shape {arr.shape}")
    arr = finite(arr.reshape(-1), name)
    bad = (arr < 0.0) | (arr > 1.0)
    if bad.any():
        i = int(np.argmax(bad))
        raise OpahError(f"{name}: {name}[{i}] = {arr[i]} is outside [0, 1]")
    return arr, scalar


def _grid_size(n, name: str) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
        raise OpahError(f"{name}: expected an integer ≥ 2, got {n!r}")
    if n < 2:
        raise OpahError(f"{name}: the grid needs at least 2 samples, got {n}")
    return int(n)


def _curve(c, name: str) -> Curve:
    if not isinstance(c, Curve):
        raise OpahError(f"{name}: expected an opah.Curve, got {type(c).__name__}")
    return c


# --- the surface -----------------------------------------------------------------------------


class RuledSurface:
    """The ruled surface R(v, t) = (1 - v) r_A(t) + v r_B(t), v, t ∈ [0, 1] (paper Eq. 13).

    The paper's Eq. 13 prints "(1 - t) r_A(t)"; that is a typo for (1 - v): only then is
    R(0, t) = r_A(t), R(1, t) = r_B(t) and R = r_A + v d with d = r_B - r_A (its Eq. 12).

    Args:
        curve_a: the directrix r_A (an :class:`opah.Curve`), the base curve at v = 0.
        curve_b: the directrix r_B at v = 1, of the same dimension (2 or 3) as ``curve_a``.

    Raises:
        OpahError if an argument is not a Curve; ArrayShapeError if the dimensions differ;
        DegenerateError if r_B ≡ r_A (d ≡ 0: the "surface" is a curve).

    Numerics: both curves are taken relative to P0 of ``curve_a`` (Δ, K and the rulings do not
    depend on translation, and this keeps rounding relative to the polygon's size, not to its
    distance from the origin). When both curves share one control polygon, d is built from
    the λ differences directly, d(t) = Σ_k (λ_B,k - λ_A,k) w_k(t) E_k (docs/design.md §1), so a
    one-parameter pair has d ∥ E_k to rounding and Δ ≈ 1e-16 × max||r_A'|| ||d|| ||d'||.

    Example:
        >>> import opah
        >>> P = [[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]]
        >>> a = opah.Curve(P, (0.5, -0.2, 1.0))
        >>> s = opah.RuledSurface(a, opah.developable_partner(a, 2, 1.5))
        >>> s.is_developable(), s.evaluate(0.5, 1.0).tolist()
        (True, [4.0, 0.0, 0.0])
    """

    __slots__ = (
        "_a",
        "_a1",
        "_a2",
        "_b",
        "_bound",
        "_curve_a",
        "_curve_b",
        "_d",
        "_d1",
        "_d2",
        "_delta",
        "_dl",
        "_edges",
        "_max",
        "_norms",
        "_origin",
        "_same",
    )

    def __init__(self, curve_a: Curve, curve_b: Curve):
        ca, cb = _curve(curve_a, "curve_a"), _curve(curve_b, "curve_b")
        if ca.dim != cb.dim:
            raise ArrayShapeError(
                f"curve_b: has dimension {cb.dim} but curve_a has dimension {ca.dim}; "
                "both directrices must be 2-D or both 3-D"
            )
        pa, pb = ca.control_points, cb.control_points
        o = pa[0].copy()
        self._curve_a, self._curve_b = ca, cb
        self._origin = pad3(o[None, :])[0]
        self._a = pad3(Curve(pa - o, ca.shape, domain="any").power_coefficients())
        self._b = pad3(Curve(pb - o, cb.shape, domain="any").power_coefficients())
        self._same = bool(np.array_equal(pa, pb))
        self._dl = np.subtract(cb.shape, ca.shape)
        self._edges = pad3(np.diff(pa, axis=0))  # rows E_1, E_2, E_3
        if self._same:
            # The core's λ parts w_k ⊗ E_k (translation-free), weighted by Δλ: one changed λ
            # gives coefficients that are exact multiples of one edge.
            self._d = pad3(np.einsum("k,kjd->jd", self._dl, ca.affine_parts()[1]))
        else:
            self._d = self._b - self._a
        if not np.any(self._d):
            raise DegenerateError(
                "curve_b: coincides with curve_a (d = r_B - r_A ≡ 0): the ruled surface is a curve"
            )
        self._a1 = deriv(self._a)
        self._a2 = deriv(self._a1)
        self._d1 = deriv(self._d)
        self._d2 = deriv(self._d1)
        self._delta = triple(self._a1, self._d, self._d1)
        self._norms = (max_norm(self._a1), max_norm(self._d), max_norm(self._d1))
        self._bound = self._norms[0] * self._norms[1] * self._norms[2]
        self._max: tuple[float, float] | None = None

    # -- basic properties -------------------------------------------------------------------

    @property
    def curve_a(self) -> Curve:
        return self._curve_a

    @property
    def curve_b(self) -> Curve:
        return self._curve_b

    @property
    def same_polygon(self) -> bool:
        """True when both directrices have the same control points (a pair of the planner)."""
        return self._same

    @property
    def changed_parameters(self) -> tuple[int, ...] | None:
        """The numbers k ∈ {1, 2, 3} with λ_A,k ≠ λ_B,k on a shared polygon; else None.

        One changed parameter ⇒ developable (a generalised cylinder, see
        :func:`developable_partner`).
        """
        if not self._same:
            return None
        return tuple(k + 1 for k in range(3) if self._curve_a.shape[k] != self._curve_b.shape[k])

    @property
    def scale(self) -> float:
        """The diameter (largest pairwise distance) of both control polygons, length units."""
        p = np.vstack([self._curve_a.control_points, self._curve_b.control_points])
        return float(np.max(np.linalg.norm(p[:, None, :] - p[None, :, :], axis=2)))

    @property
    def developability_bound(self) -> float:
        """H = max||r_A'|| · max||d|| · max||d'|| over t ∈ [0, 1] (length³).

        By Hadamard's inequality |Δ(t)| ≤ ||r_A'(t)|| ||d(t)|| ||d'(t)|| ≤ H, so
        max|Δ| / H ∈ [0, 1] is a scale-free developability measure.
        """
        return self._bound

    @property
    def default_tolerance(self) -> float:
        """:data:`RELATIVE_TOLERANCE` × :attr:`developability_bound` (length³).

        Why 1e-10 × H: Δ scales as length³ like H, so the verdict does not depend on units,
        translation or rotation, and max|Δ| / H ∈ [0, 1] is the quantity compared. For a
        one-parameter pair (exactly developable) the computed max|Δ| / H is rounding only:
        ≤ 6e-17 over 500 random polygons (sizes 0.01..100, offsets up to 1000, λ in the
        paper box). For pairs differing in two or three λ (|Δλ| ≥ 0.1) it was ≥ 5e-6
        (median 1e-2) over the same 500 polygons, and 1.5e-2, 9.5e-4 and 3.4e-3 for the
        paper's Figs. 15, 17, 19. 1e-10 sits six orders above the first and over four below
        the second. Caveat: for two curves on *different* polygons d is a difference of
        power coefficients with absolute rounding ≈ 1e-15 × the polygon size; when max||d||
        falls below ~1e-5 × :attr:`scale` that rounding can exceed the tolerance — pass
        ``tol`` explicitly there.
        """
        return RELATIVE_TOLERANCE * self._bound

    # -- evaluation ---------------------------------------------------------------------------

    def _dvec(self, ts: np.ndarray, order: int) -> np.ndarray:
        """d^(order)(t), (n, 3): Σ_k Δλ_k w_k^(order)(t) E_k on a shared polygon, else Horner."""
        if self._same:
            return (self._dl[:, None] * weights(ts, order)).T @ self._edges
        return horner((self._d, self._d1, self._d2)[order], ts)

    def _pairs(self, v, t, grid: bool):
        """Flat (v, t) arrays and the output leading shape."""
        vs, v_scalar = _params(v, "v")
        ts, t_scalar = _params(t, "t")
        if grid:
            shape: tuple[int, ...] = (vs.size, ts.size)
            return np.repeat(vs, ts.size), np.tile(ts, vs.size), shape
        try:
            (n,) = np.broadcast_shapes(vs.shape, ts.shape)
        except ValueError:
            raise ArrayShapeError(
                f"v, t: expected matching lengths (or a number), got {vs.size} and {ts.size}"
            ) from None
        shape = () if (v_scalar and t_scalar) else (n,)
        return np.broadcast_to(vs, (n,)).copy(), np.broadcast_to(ts, (n,)).copy(), shape

    def evaluate(self, v, t, *, grid: bool = False) -> np.ndarray:
        """Points R(v, t) = r_A(t) + v d(t).

        Args:
            v: position across the rulings, in [0, 1] (0 → r_A, 1 → r_B); a number or (n,).
            t: curve parameter in [0, 1]; a number or (n,).
            grid: False: v and t are paired element-wise (equal lengths, or one is a number);
                True: every v with every t.

        Returns:
            (n, 3) float64 (grid: (nv, nt, 3); both numbers: (3,)), length units.
        """
        vs, ts, shape = self._pairs(v, t, grid)
        pts = self._origin + horner(self._a, ts) + vs[:, None] * self._dvec(ts, 0)
        return pts.reshape((*shape, 3))

    __call__ = evaluate

    def rulings(self, t) -> np.ndarray:
        """The ruling segments [r_A(t), r_B(t)]: (n, 2, 3) float64 ((2, 3) for a number t)."""
        ts, scalar = _params(t, "t")
        out = np.stack(
            [self._origin + horner(self._a, ts), self._origin + horner(self._b, ts)], axis=1
        )
        return out[0] if scalar else out

    def developability(self, t, *, normalized: bool = False):
        """The developability degree Δ(t) = det[r_A'(t), d(t), d'(t)] (paper Eq. 14).

        Args:
            t: in [0, 1], a number or (n,).
            normalized: False: Δ in length³. True: the scale-free
                Δ / (||r_A'|| ||d|| ||d'||) ∈ [-1, 1] — the signed volume spanned by the three
                unit vectors — and 0 where one of the norms is exactly 0 (e.g. at t = 0 and
                t = 1 for a pair on one polygon, where d = 0). Near such points it is a ratio of
                small numbers and only as accurate as they are; for a verdict use
                :meth:`max_developability` with ``normalized=True`` (divides by the global
                bound, well-conditioned).

        Returns:
            (n,) float64, or a float for a number t.
        """
        ts, scalar = _params(t, "t")
        a1, d, d1 = horner(self._a1, ts), self._dvec(ts, 0), self._dvec(ts, 1)
        out = np.einsum("ij,ij->i", a1, np.cross(d, d1))
        if normalized:
            den = (
                np.linalg.norm(a1, axis=1) * np.linalg.norm(d, axis=1) * np.linalg.norm(d1, axis=1)
            )
            out = np.divide(out, den, out=np.zeros_like(out), where=den > 0.0)
        return float(out[0]) if scalar else out

    @property
    def developability_polynomial(self) -> np.polynomial.Polynomial:
        """Δ(t) as a numpy Polynomial in the power basis (degree ≤ 10, length³)."""
        return np.polynomial.Polynomial(self._delta)

    def _extremum(self) -> tuple[float, float]:
        if self._max is None:
            t = candidates(self._delta)
            vals = np.abs(self.developability(t))
            i = int(np.argmax(vals))
            self._max = (float(t[i]), float(vals[i]))
        return self._max

    def max_developability(self, *, normalized: bool = False) -> float:
        """max_{t ∈ [0, 1]} |Δ(t)|, exact up to rounding (length³).

        Δ is a polynomial, so its maximum is at t = 0, t = 1 or a real root of Δ'; those are
        found from Δ's power coefficients and each candidate is evaluated by the triple
        product. ``normalized=True`` divides by :attr:`developability_bound` (result in
        [0, 1]).
        """
        m = self._extremum()[1]
        if normalized:
            return m / self._bound if self._bound > 0.0 else 0.0
        return m

    def argmax_developability(self) -> float:
        """The t ∈ [0, 1] where |Δ| is largest."""
        return self._extremum()[0]

    def is_developable(self, tol=None) -> bool:
        """max|Δ| ≤ tol (length³; default :attr:`default_tolerance` = 1e-10 × H)."""
        tol = self.default_tolerance if tol is None else positive(tol, "tol", allow_zero=True)
        return self.max_developability() <= tol

    def gaussian_curvature(self, v, t, *, grid: bool = False) -> np.ndarray | float:
        """Gaussian curvature K(v, t) (1/length²) from the two fundamental forms.

        With R_v = d, R_t = r_A' + v d', R_vv = 0, R_vt = d', R_tt = r_A'' + v d'' and the unit
        normal n = R_v × R_t / ||R_v × R_t||: E = R_v·R_v, F = R_v·R_t, G = R_t·R_t,
        L = R_vv·n = 0, M = R_vt·n, N = R_tt·n and K = (LN - M²) / (EG - F²) = -M² / (EG - F²).
        (EG - F² is computed as ||R_v × R_t||², which equals it without the cancellation.)
        Since M = d'·(d × R_t)/||·|| = -Δ(t) / ||R_v × R_t||, K = -Δ² / ||R_v × R_t||⁴: K ≤ 0,
        and K ≡ 0 iff the surface is developable.

        Singular points — where R_v × R_t = 0, e.g. the pinched ends t = 0 and t = 1 of a pair
        on one polygon (d = 0 there), or the edge of regression — have no tangent plane and no
        curvature: K is NaN there (||R_v × R_t|| ≤ 1e-10 × max||d|| (max||r_A'|| + max||d'||)).
        Use ``np.isnan`` to mask them.

        Args and shapes as for :meth:`evaluate`: (n,), (nv, nt) with ``grid``, or a float.
        """
        vs, ts, shape = self._pairs(v, t, grid)
        d, d1, d2 = (self._dvec(ts, k) for k in range(3))
        a1, a2 = horner(self._a1, ts), horner(self._a2, ts)
        r_v, r_t = d, a1 + vs[:, None] * d1
        r_vv = np.zeros_like(r_v)
        r_vt, r_tt = d1, a2 + vs[:, None] * d2
        w = np.cross(r_v, r_t)
        eg_f2 = np.einsum("ij,ij->i", w, w)
        wn = np.sqrt(eg_f2)
        singular = wn <= 1e-10 * self._norms[1] * (self._norms[0] + self._norms[2])
        with np.errstate(divide="ignore", invalid="ignore"):
            n = w / wn[:, None]
            ell = np.einsum("ij,ij->i", r_vv, n)
            m = np.einsum("ij,ij->i", r_vt, n)
            nn = np.einsum("ij,ij->i", r_tt, n)
            k = (ell * nn - m * m) / eg_f2
        k[singular] = np.nan
        k = k.reshape(shape)
        return float(k) if shape == () else k

    # -- meshes -------------------------------------------------------------------------------

    def to_mesh(self, nv: int = 21, nt: int = 201) -> tuple[np.ndarray, np.ndarray]:
        """A triangle mesh on the uniform (v, t) grid.

        Args:
            nv: samples across the rulings (≥ 2; the rulings are straight, so 2 already lies
                on the surface along v, more resolves the twist of each quad).
            nt: samples along the curves (≥ 2).

        Returns:
            vertices: (nv·nt, 3) float64, vertex i·nt + j = R(v_i, t_j), v_i = i/(nv-1),
                t_j = j/(nt-1).
            faces: (m, 3) int64, two triangles per grid cell, oriented so the right-hand
                normal is R_v × R_t. Triangles of exactly zero area (at the pinched ends of a
                pair on one polygon all v meet in one point) are left out, so
                m ≤ 2 (nv-1)(nt-1) (= 2 (nv-1)(nt-2) for such a pair), and a vertex used only
                by such triangles stays in ``vertices`` unreferenced, keeping the grid layout.
        """
        nv, nt = _grid_size(nv, "nv"), _grid_size(nt, "nt")
        if nv * nt > _MAX_GRID:
            raise OpahError(f"nv, nt: {nv} × {nt} vertices exceed the limit of {_MAX_GRID}")
        verts = self.evaluate(np.linspace(0.0, 1.0, nv), np.linspace(0.0, 1.0, nt), grid=True)
        verts = np.ascontiguousarray(verts.reshape(-1, 3))
        i, j = np.meshgrid(np.arange(nv - 1), np.arange(nt - 1), indexing="ij")
        a = (i * nt + j).ravel()
        b, c, e = a + 1, a + nt + 1, a + nt  # (i, j+1), (i+1, j+1), (i+1, j)
        faces = np.stack([np.stack([a, e, c], 1), np.stack([a, c, b], 1)], 1).reshape(-1, 3)
        p = verts[faces]
        area2 = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        faces = faces[np.any(area2 != 0.0, axis=1)]
        return verts, np.ascontiguousarray(faces, dtype=np.int64)

    def to_obj(self, nv: int = 21, nt: int = 201) -> str:
        """The mesh of :meth:`to_mesh` as Wavefront OBJ text (17 significant digits)."""
        return mesh_io.obj_text(*self.to_mesh(nv, nt), comment=self._comment())

    def export(self, path, nv: int = 21, nt: int = 201) -> Path:
        """Write the mesh of :meth:`to_mesh` to ``path``: .obj, .stl or .ply by extension.

        OBJ and PLY (binary, double vertices) are written by opah and keep float64 exactly;
        STL is written by trimesh and, by the format, holds float32 triangles. Returns the path.
        """
        verts, faces = self.to_mesh(nv, nt)
        return mesh_io.write_mesh(path, verts, faces, comment=self._comment())

    def _comment(self) -> str:
        return (
            "opah ruled surface R(v,t) = (1-v) r_A(t) + v r_B(t)\n"
            f"r_A: lambda = {list(self._curve_a.shape)}\n"
            f"r_B: lambda = {list(self._curve_b.shape)}\n"
            f"max |Delta| = {self.max_developability():.6g}, developable = {self.is_developable()}"
        )

    def summary(self, tol=None) -> dict:
        """See :func:`surface_summary`."""
        t_max, m = self._extremum()
        tol_v = self.default_tolerance if tol is None else positive(tol, "tol", allow_zero=True)
        changed = self.changed_parameters
        return {
            "max_abs_developability": m,
            "t_at_max": t_max,
            "relative_developability": self.max_developability(normalized=True),
            "developability_bound": self._bound,
            "tolerance": tol_v,
            "relative_tolerance": tol_v / self._bound if self._bound > 0.0 else None,
            "developable": bool(m <= tol_v),
            "same_polygon": self._same,
            "changed_parameters": None if changed is None else list(changed),
            "shape_a": list(self._curve_a.shape),
            "shape_b": list(self._curve_b.shape),
            "scale": self.scale,
        }

    def __repr__(self) -> str:
        return f"RuledSurface(curve_a={self._curve_a!r}, curve_b={self._curve_b!r})"

    def __reduce__(self):
        return (RuledSurface, (self._curve_a, self._curve_b))


def surface_summary(surface: RuledSurface, tol=None) -> dict:
    """What a report or the CLI prints about a ruled surface, as JSON-ready plain values.

    Keys: ``max_abs_developability`` (max|Δ|, length³), ``t_at_max``,
    ``relative_developability`` (max|Δ| / H ∈ [0, 1], scale-free), ``developability_bound``
    (H = max||r_A'|| max||d|| max||d'||), ``tolerance`` (length³; default 1e-10 H),
    ``relative_tolerance``, ``developable`` (max|Δ| ≤ tolerance), ``same_polygon``,
    ``changed_parameters`` (list of k with λ_A,k ≠ λ_B,k, or None), ``shape_a``, ``shape_b``,
    ``scale`` (diameter of the control polygons).
    """
    if not isinstance(surface, RuledSurface):
        raise OpahError(f"surface: expected an opah.RuledSurface, got {type(surface).__name__}")
    return surface.summary(tol)


__all__ = ["RELATIVE_TOLERANCE", "RuledSurface", "surface_summary"]
