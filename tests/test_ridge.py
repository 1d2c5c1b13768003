"""turbenv.aero.ridge: the instrumental-variable ridge path on a rank-deficient system (frozen inputs); a drift left
out of a fit (nuisance columns)."""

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


def _drifting_data(n: int = 2400) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A target 2 a - 1.5 e + 0.4 (an offset drifting over the record); the input e (a 'trim elevator') carries
    half of the same drift beside its own motion, so least squares can explain the drift by e."""
    rng = np.random.default_rng(3)
    t = np.arange(n) * 0.125
    drift = 2.0 * t / t[-1] - 1.0
    a = rng.normal(size=n)
    e = 0.3 * rng.normal(size=n) + 0.5 * drift
    y = 2.0 * a - 1.5 * e + 0.4 * drift + 0.01 * rng.normal(size=n)
    return t, np.column_stack([a, e]), y


def test_a_drift_left_out_is_not_taken_for_an_input_effect() -> None:
    from turbenv.aero.aerodynamics import drift_basis
    from turbenv.aero.fuzzy import FuzzyModel

    t, X, y = _drifting_data()
    plain = FuzzyModel(("a", "e"), premise={"a": 3}).fit(X, y)
    drifting = FuzzyModel(("a", "e"), premise={"a": 3}).fit(X, y, nuisance=drift_basis(t))
    at = np.zeros((1, 2))
    assert abs(plain.derivative(at, "e")[0] + 1.5) > 0.3  # the drift's share went to e
    np.testing.assert_allclose(drifting.derivative(at, "e"), -1.5, rtol=0.01)
    np.testing.assert_allclose(drifting.derivative(at, "a"), 2.0, rtol=0.01)
    # the constant is the drift's mean over the rows: the model's mean prediction is the target's mean
    assert abs(drifting.predict(X).mean() - y.mean()) < 0.01


def test_a_drift_the_data_do_not_carry_changes_nothing() -> None:
    """A nuisance column orthogonal to everything (the drift of a target without one) leaves the fit where least
    squares puts it, to the noise."""
    from turbenv.aero.aerodynamics import drift_basis
    from turbenv.aero.fuzzy import FuzzyModel

    t, X, _ = _drifting_data()
    X[:, 1] = np.random.default_rng(4).normal(size=len(t))
    y = 2.0 * X[:, 0] - 1.5 * X[:, 1]
    fitted = FuzzyModel(("a", "e"), premise={"a": 3}).fit(X, y, nuisance=drift_basis(t))
    np.testing.assert_allclose(fitted.predict(X), y, atol=0.02)


def test_drift_basis_has_a_degree_per_ten_minutes() -> None:
    from turbenv.aero.aerodynamics import drift_basis

    assert drift_basis(np.linspace(0.0, 300.0, 2401)).shape == (2401, 1)
    basis = drift_basis(np.linspace(0.0, 3600.0, 28801))
    assert basis.shape == (28801, 6)
    np.testing.assert_allclose(basis.mean(axis=0), 0.0, atol=1e-3)  # Legendre: no constant among them


def test_a_bad_nuisance_is_named() -> None:
    from turbenv.aero.fuzzy import FuzzyModel

    _, X, y = _drifting_data(200)
    bad = np.ones((200, 1))
    bad[17, 0] = np.nan
    with pytest.raises(ValueError, match="nuisance has a NaN or infinite value at row 17"):
        FuzzyModel(("a", "e"), premise={"a": 3}).fit(X, y, nuisance=bad)
    with pytest.raises(ValueError, match=r"one row per sample \(200\)"):
        FuzzyModel(("a", "e"), premise={"a": 3}).fit(X, y, nuisance=np.ones((199, 1)))


def test_the_held_out_prediction_of_a_drifting_model_carries_its_drift() -> None:
    """The model leaves the drift out, the held-out target does not: the held-out score adds the drift fitted
    beside the model at the held-out rows (interpolated: the blocks lie inside the record), and the target's noise
    (0.01 on a spread of ~2.6) is then all that is left; the model alone misses the drift's 0.4 on those rows."""
    from turbenv.aero.aerodynamics import drift_basis
    from turbenv.aero.fuzzy import FuzzyModel
    from turbenv.aero.holdout import blocked_holdout, r_squared

    t, X, y = _drifting_data()
    ho = blocked_holdout(X, y, lambda: FuzzyModel(("a", "e"), premise={"a": 3}), nuisance=drift_basis(t),
                         sample_weight=np.linspace(0.5, 1.0, len(t)))
    assert ho["r2_test"] > 0.9999
    test = np.zeros(len(t), dtype=bool)
    for a, b in ho["test_blocks"]:
        test[a:b] = True
    alone = r_squared(y[test], ho["model"].predict(X[test]))
    assert alone < ho["r2_test"] - 0.01
