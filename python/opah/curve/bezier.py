"""The cubic Bézier curve with three shape parameters (paper Eq. 2) and its batch metrics.

All arrays are C-contiguous float64. Control points are (4, 3) (or (4, 2) for planar
curves); parameters ``t`` lie in [0, 1]; lengths are in the units of the control points.
"""

from __future__ import annotations

import numpy as np

from .. import _core
from .._validate import as_array
from ..errors import OpahError
from .shape import DOMAINS

#: The columns of :func:`opah.batch_metrics` and keys of :meth:`Curve.metrics`, in order:
#: ("length", "curvature_energy", "jerk_energy", "mean_curvature", "mean_abs_torsion",
#: "distance_objective"), as the core names them (one list, in the binding).
METRICS: tuple[str, ...] = tuple(_core.METRIC_NAMES)


def check_domain(domain: str) -> str:
    if not isinstance(domain, str) or domain not in DOMAINS:
        raise OpahError(f"domain: unknown domain {domain!r}; expected one of {DOMAINS}")
    return domain


#: The accuracy tiers of :func:`batch_metrics` (docs/accuracy.md).
ACCURACIES = ("default", "fast")


def check_accuracy(accuracy) -> str:
    if not isinstance(accuracy, str) or accuracy not in ACCURACIES:
        raise OpahError(f"accuracy: unknown tier {accuracy!r}; expected one of {ACCURACIES}")
    return accuracy


def _ts(t, name: str = "t"):
    """(flat float64 array, scalar?) for a scalar or 1-D input."""
    arr = as_array(t, name)
    if arr.ndim == 0:
        return arr.reshape(1), True
    if arr.ndim != 1:
        raise OpahError(f"{name}: expected a number or a 1-D array, got shape {arr.shape}")
    return arr, False


def basis(t, shape) -> np.ndarray:
    """The four basis functions b0..b3 (paper Eq. 1).

    Args:
        t: parameters in [0, 1], a number or shape (n,).
        shape: λ = (λ1, λ2, λ3), any finite values.

    Returns:
        (n, 4) float64 (or (4,) for a scalar ``t``). Rows sum to 1; at λ = 0 they are the
        Bernstein cubics; on the non-negativity box every entry is ≥ 0.
    """
    ts, scalar = _ts(t)
    out = _core.basis(ts, as_array(shape, "shape"))
    return out[0] if scalar else out


class Curve:
    """A cubic Bézier curve with three shape parameters, r(t) = Σ b_i(t; λ) P_i, t ∈ [0, 1].

    Args:
        control_points: (4, 3) or (4, 2) float64, the polygon P0..P3. P0 = P3 is an error.
        shape: λ = (λ1, λ2, λ3). Default (0, 0, 0): the classical cubic Bézier (CBC).
        domain: which λ are accepted: ``"nonnegative"`` (default; λ1 ∈ (-3, 1],
            λ2 ∈ [-2, 2], λ3 ∈ [-1, 3), where the basis stays ≥ 0), ``"paper"`` (the
            paper's open box) or ``"any"`` (every finite λ; the convex-hull property is lost).

    Raises:
        ArrayShapeError, NonFiniteError, DomainError, DegenerateError (all ValueError).

    Example:
        >>> c = Curve([[0, 0, 0], [1, 2, 0], [3, 2, 1], [4, 0, 0]], shape=(0.5, -0.2, 1.0))
        >>> c.evaluate(1.0)
        array([4., 0., 0.])
    """

    __slots__ = ("_core", "_cp", "_domain", "_shape")

    def __init__(self, control_points, shape=(0.0, 0.0, 0.0), *, domain: str = "nonnegative"):
        cp = as_array(control_points, "control_points")
        lam = as_array(shape, "shape")
        self._core = _core.CurveCore(cp, lam, check_domain(domain))
        self._cp = cp.copy()
        self._cp.flags.writeable = False
        self._shape = (float(lam[0]), float(lam[1]), float(lam[2]))
        self._domain = domain

    @classmethod
    def of_checked(
        cls, control_points: np.ndarray, shape: np.ndarray, domain: str = "nonnegative"
    ) -> Curve:
        """The curve of values already checked: ``control_points`` (4, d) and ``shape`` (3,)
        float64 arrays (the core still checks the values, but nothing converts or checks
        them in Python first), ``domain`` a valid domain name. For stages that hold a
        validated scenario's polygons and λ rows."""
        cp = np.ascontiguousarray(control_points, dtype=np.float64)
        lam = np.ascontiguousarray(shape, dtype=np.float64)
        core = _core.CurveCore(cp, lam, domain)
        return cls.of_core(core, cp, (float(lam[0]), float(lam[1]), float(lam[2])), domain)

    @classmethod
    def of_core(
        cls,
        core: _core.CurveCore,
        control_points: np.ndarray,
        shape: tuple[float, float, float],
        domain: str = "nonnegative",
    ) -> Curve:
        """The curve of a core curve already built, without checking its values again.

        ``core`` must be ``_core.CurveCore(control_points, shape, domain)`` (the core checked
        them then); ``control_points``: (4, d) C-contiguous float64 (copied); ``shape``: λ as
        three floats. For stages that build many candidates from validated values and keep
        a few.
        """
        c = cls.__new__(cls)
        c._core = core
        c._cp = control_points.copy()
        c._cp.flags.writeable = False
        c._shape = shape
        c._domain = domain
        return c

    @classmethod
    def classical(cls, control_points) -> Curve:
        """The classical cubic Bézier curve (CBC, λ = 0) of ``control_points``."""
        return cls(control_points, (0.0, 0.0, 0.0))

    def with_shape(self, shape, *, domain: str | None = None) -> Curve:
        """The curve on the same control points with another λ."""
        return Curve(self._cp, shape, domain=domain or self._domain)

    @property
    def control_points(self) -> np.ndarray:
        """(4, d) float64, read-only."""
        return self._cp

    @property
    def shape(self) -> tuple[float, float, float]:
        """λ = (λ1, λ2, λ3)."""
        return self._shape

    @property
    def domain(self) -> str:
        return self._domain

    @property
    def dim(self) -> int:
        """2 or 3."""
        return self._cp.shape[1]

    def evaluate(self, t) -> np.ndarray:
        """Points r(t): (n, d) for t of shape (n,), (d,) for a scalar t."""
        ts, scalar = _ts(t)
        out = self._core.evaluate(ts)
        return out[0] if scalar else out

    __call__ = evaluate

    def derivative(self, t, order: int = 1) -> np.ndarray:
        """d^k r / dt^k for ``order`` k in 1..4: (n, d), or (d,) for a scalar t."""
        if not isinstance(order, (int, np.integer)) or isinstance(order, bool):
            raise OpahError(f"order: expected an integer 1..4, got {order!r}")
        if not 1 <= order <= 4:  # before the core, which takes an unsigned byte
            raise OpahError(f"order: expected an integer 1..4, got {order}")
        ts, scalar = _ts(t)
        out = self._core.derivative(ts, int(order))
        return out[0] if scalar else out

    def curvature(self, t):
        """κ(t) = ||r' × r''|| / ||r'||³ (1/length units): (n,) or a float.

        +inf where the speed ||r'|| is exactly 0 (a stationary point: κ is unbounded there).
        """
        ts, scalar = _ts(t)
        out = self._core.curvature(ts)
        return float(out[0]) if scalar else out

    def torsion(self, t):
        """τ(t) = (r' × r'')·r''' / ||r' × r''||² (1/length units): (n,) or a float.

        τ is undefined where r' × r'' = 0 (straight pieces, inflection points) and 0 for
        every planar or 2-D curve; opah returns 0 there, never NaN.
        """
        ts, scalar = _ts(t)
        out = self._core.torsion(ts)
        return float(out[0]) if scalar else out

    def length(self) -> float:
        """L = ∫₀¹ ||r'(u)|| du.

        Adaptive Gauss–Kronrod (15/31-point pairs, QUADPACK's error estimate) to 1e-13
        relative; tests check ≤ 1e-12 relative against scipy's adaptive quad at
        epsrel=1e-14.
        """
        return float(self._core.length())

    def arc_length(self, t):
        """s(t) = ∫₀ᵗ ||r'(u)|| du: (n,) or a float, same accuracy as :meth:`length`."""
        ts, scalar = _ts(t)
        out = self._core.arc_length(ts)
        return float(out[0]) if scalar else out

    def parameter_at_length(self, s):
        """The inverse of :meth:`arc_length`: t with s(t) = s, for s in [0, L].

        Safeguarded Newton to |s(t) - s| ≤ 1e-13 L. Use it for constant-speed sampling:
        ``c.parameter_at_length(np.linspace(0, c.length(), n))``.
        """
        ss, scalar = _ts(s, "s")
        out = self._core.parameter_at_length(ss)
        return float(out[0]) if scalar else out

    def arc_length_points(self, n_points: int) -> tuple[np.ndarray, np.ndarray]:
        """(t (n,), s (n,)): n points of constant arc-length spacing, s = i/(n−1) normalised.

        t_0 = 0 and t_{n−1} = 1; every t_i has |s(t_i) − s_i L| ≤ 1e-13 L, as
        :meth:`parameter_at_length`, but the core finds them in one increasing sweep, each
        integral covering only the step from the previous point (about n short quadratures
        instead of n from 0). OpahError for n < 2 or a curve of zero length.
        """
        if isinstance(n_points, bool) or not isinstance(n_points, (int, np.integer)):
            raise OpahError(f"n_points: expected an integer, got {n_points!r}")
        if n_points < 2:
            raise OpahError(f"n_points: at least 2, got {n_points}")
        return self._core.arc_length_points(int(n_points))

    def jerk_energy(self) -> float:
        """O_J = ∫₀¹ ||r'''(u)||² du, exact (r''' is linear in u)."""
        return float(self._core.jerk_energy())

    def jerk_matrix(self) -> np.ndarray:
        """(4, 4) M with O_J(λ) = [1, λ1, λ2, λ3] M [1, λ1, λ2, λ3]ᵀ for this polygon."""
        return self._core.jerk_matrix()

    def curvature_energy(self) -> float:
        """O_κ = ∫₀¹ κ(u)² du, adaptive quadrature to 1e-11 relative."""
        return float(self.metrics()["curvature_energy"])

    def metrics(self) -> dict[str, float]:
        """All integrated metrics, as in :func:`batch_metrics`, at tighter accuracy."""
        return {k: float(v) for k, v in self._core.metrics().items()}

    def affine_parts(self) -> tuple[np.ndarray, np.ndarray]:
        """The power form split by λ (docs/design.md §1), from the core.

        Returns:
            ``(base, terms)``: base (5, d) the coefficients c_0..c_4 of the CBC, terms
            (3, 5, d) those of the three λ parts w_k(t) E_k (E_k = P_k - P_{k-1}), so that
            r(t; λ) = Σ_j (base_j + Σ_k λ_k terms[k, j]) t^j for every λ on this polygon.
        """
        return self._core.affine_parts()

    def power_coefficients(self) -> np.ndarray:
        """(5, d) float64 c_0..c_4 with r(t) = Σ_k c_k t^k (the curve has degree 4)."""
        return self._core.power_coefficients()

    def __repr__(self) -> str:
        lam = ", ".join(f"{v:.6g}" for v in self._shape)
        return f"Curve(control_points={self._cp.tolist()}, shape=({lam}))"

    def __eq__(self, other) -> bool:
        if not isinstance(other, Curve):
            return NotImplemented
        return self._shape == other._shape and np.array_equal(self._cp, other._cp)

    def __hash__(self) -> int:
        return hash((self._shape, self._cp.tobytes()))

    def __reduce__(self):
        return (_rebuild, (self._cp.tolist(), self._shape, self._domain))


def _rebuild(cp, shape, domain):
    return Curve(cp, shape, domain=domain)
