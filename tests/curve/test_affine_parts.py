"""Curve.affine_parts: the core's power form split by λ, against the expansion written out by
hand (docs/design.md §1) and against the curve's own power coefficients."""

from __future__ import annotations

import numpy as np

import opah

# Power coefficients (t^0..t^4) of w_1 = t(1-t)^3, w_2 = (3/2) t^2 (1-t)^2, w_3 = t^3 (1-t),
# expanded by hand here, independently of the core.
W = np.array(
    [
        [0.0, 1.0, -3.0, 3.0, -1.0],
        [0.0, 0.0, 1.5, -3.0, 1.5],
        [0.0, 0.0, 0.0, 1.0, -1.0],
    ]
)


def test_affine_parts_are_the_lambda_expansion():
    rng = np.random.default_rng(3)
    for dim in (2, 3):
        p = rng.normal(size=(4, dim)) * 10
        base, terms = opah.Curve(p, (0.0, 0.0, 0.0)).affine_parts()
        assert base.shape == (5, dim) and terms.shape == (3, 5, dim)
        edges = np.diff(p, axis=0)  # E_1, E_2, E_3
        want = np.einsum("kj,kd->kjd", W, edges)
        np.testing.assert_allclose(terms, want, rtol=1e-15, atol=1e-13 * np.abs(p).max())
        np.testing.assert_allclose(base, opah.Curve(p, (0, 0, 0)).power_coefficients(), rtol=0)
        for lam in opah.sample_shapes(20, seed=4):
            c = opah.Curve(p, lam)
            np.testing.assert_allclose(
                base + np.einsum("k,kjd->jd", lam, terms),
                c.power_coefficients(),
                rtol=1e-14,
                atol=1e-13 * np.abs(p).max(),
            )
