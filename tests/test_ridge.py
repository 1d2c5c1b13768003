"""turbenv.aero.ridge: the instrumental-variable ridge path on a rank-deficient system (frozen inputs)."""

from __future__ import annotations

import numpy as np
import pytest

from turbenv.aero.ridge import NormalEquations, ridge_path_iv


def _frozen_system() -> tuple[NormalEquations, np.ndarray]:
    """Two rules of (1, z_a, z_frozen): the frozen input's rows and columns are zero, as fit_frame leaves them."""
    rng = np.random.default_rng(0)
    n = 200
    z1 = np.column_stack([np.ones(n), rng.normal(size=n), np.zeros(n)])
    phi = np.column_stack([np.full(n, 0.5), np.full(n, 0.5)])
    design = np.hstack([phi[:, [r]] * z1 for r in range(2)])
    y = 0.3 + 2.0 * z1[:, 1]
    return NormalEquations(design.T @ design, design.T @ y, float(n)), y


def test_iv_ridge_path_solves_a_system_with_a_frozen_input() -> None:
    eq, _ = _frozen_system()
    theta = ridge_path_iv(eq, 2, np.array([1e-3]))[:, :, 0]
    np.testing.assert_allclose(theta[:, :2], [[0.3, 2.0], [0.3, 2.0]], atol=1e-3)
    np.testing.assert_allclose(theta[:, 2], 0.0, atol=1e-12)  # the frozen input's coefficient: minimum norm


def test_iv_ridge_path_falls_back_when_the_svd_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    """LAPACK's SVD least squares failed to converge on such a system in a jackknife fit (validation flight 41):
    the path then solves it by QR with column pivoting, to the same answer."""
    eq, _ = _frozen_system()
    expected = ridge_path_iv(eq, 2, np.array([1e-3, 1.0]))

    def fail(*args: object, **kwargs: object) -> None:
        raise np.linalg.LinAlgError("SVD did not converge in Linear Least Squares")

    monkeypatch.setattr(np.linalg, "lstsq", fail)
    np.testing.assert_allclose(ridge_path_iv(eq, 2, np.array([1e-3, 1.0])), expected, rtol=1e-8, atol=1e-10)
