"""The Takagi–Sugeno fuzzy model: accuracy, derivatives, exactness, ridge selection, pruning and its files."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from turbenv.aero import FuzzyModel, blocked_holdout, load_models, save_models
from turbenv.aero.membership import features
from turbenv.aero.ridge import contiguous_blocks, fit_ridge, normal_equations, ridge_path
from turbenv.errors import InputError

NAMES = ("a", "b", "c")


def analytic(n: int, seed: int, noise: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """y = sin(2a) + 0.5 a b + 0.3 c on a in [-1.5, 1.5], b, c in [-1, 1]."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(-1.5, 1.5, n), rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)])
    a, b, c = X.T
    return X, np.sin(2 * a) + 0.5 * a * b + 0.3 * c + noise * rng.standard_normal(n)


def analytic_gradient(X: np.ndarray) -> dict[str, np.ndarray]:
    a, b, _ = X.T
    return {"a": 2 * np.cos(2 * a) + 0.5 * b, "b": 0.5 * a, "c": np.full(len(X), 0.3)}


@pytest.fixture(scope="module")
def fitted() -> FuzzyModel:
    X, y = analytic(2000, seed=3)
    return FuzzyModel(NAMES, {"a": 5, "b": 2}).fit(X, y)


# ------------------------------------------------------------------------------------------- accuracy
@pytest.mark.parametrize("membership", ["triangular", "gaussian"])
def test_nonlinear_function_held_out_r2(membership: str) -> None:
    X, y = analytic(6000, seed=0)
    result = blocked_holdout(X, y, lambda: FuzzyModel(NAMES, membership=membership))
    assert result["r2_test"] > 0.9995  # measured 0.999985 (triangular), 0.999998 (gaussian) over 6 seeds
    assert result["r_test"] == pytest.approx(np.sqrt(result["r2_test"]))
    linear = blocked_holdout(X, y, lambda: FuzzyModel(NAMES, premise={}))
    assert linear["r2_test"] < 0.95  # measured 0.62: the premise memberships are what capture sin(2a)


def test_held_out_score_against_a_noise_free_reference() -> None:
    """A target with noise as large as its signal: its own R² is bounded near 0.5, the model's against the
    noise-free function is not (the model averages the noise out)."""
    X, y = analytic(6000, seed=3, noise=0.8)
    _, clean = analytic(6000, seed=3)
    result = blocked_holdout(X, y, lambda: FuzzyModel(NAMES, membership="gaussian"), reference=clean)
    assert result["r2_test"] < 0.6  # measured 0.455
    assert result["r2_test_reference"] > 0.97, result["r2_test_reference"]  # measured 0.995
    assert np.isnan(blocked_holdout(X, y, lambda: FuzzyModel(NAMES))["r2_test_reference"])
    with pytest.raises(ValueError, match="one value per row"):
        blocked_holdout(X, y, lambda: FuzzyModel(NAMES), reference=clean[:-1])


def _collinear_noisy(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """y = 2a + b + 0.5c + 0.3 sin 2a with b mostly a (collinear, as q̄ and δe follow α in level flight); a is
    observed with noise of 15 % of its spread, and an instrument sees 0.7 a with independent small noise."""
    rng = np.random.default_rng(seed)
    n = 4000
    a = np.cumsum(rng.normal(size=n)) * 0.05
    a -= a.mean()
    b = 0.8 * a + 0.2 * rng.normal(size=n)
    c = rng.uniform(-1, 1, n)
    y = 2.0 * a + b + 0.5 * c + 0.3 * np.sin(2 * a) + 0.01 * rng.normal(size=n)
    noisy = np.column_stack([a + rng.normal(0, 0.15 * a.std(), n), b, c])
    inst = np.column_stack([0.7 * a + rng.normal(0, 0.05 * a.std(), n), b, c])
    return np.column_stack([a, b, c]), noisy, inst, y


@pytest.mark.parametrize("seed", [0, 2, 3])
def test_instrumental_variables_undo_the_attenuation_of_a_noisy_input(seed: int) -> None:
    _, noisy, inst, y = _collinear_noisy(seed)
    origin = np.zeros((1, 3))
    fits = {}
    for premise in ({"a": 5}, {}):
        for how, kw in (("ols", {}), ("iv", {"instruments": inst})):
            model = FuzzyModel(NAMES, premise, membership="gaussian").fit(noisy, y, **kw)
            fits[how, bool(premise)] = (model.derivative(origin, "a")[0], model.derivative(origin, "b")[0])
    # true slopes at the origin: dy/da = 2 + 0.6 = 2.6, dy/db = 1. Measured (seeds 0, 2, 3): fuzzy dy/da
    # OLS 1.20 / 1.50 / 1.73, IV 2.50 / 2.30 / 2.58; linear dy/db OLS 2.12 / 2.25 / 1.65, IV 1.02 / 1.03 / 0.97
    assert fits["ols", True][0] < 2.0
    assert fits["iv", True][0] == pytest.approx(2.6, rel=0.15)
    assert fits["ols", False][1] > 1.25
    assert fits["iv", False][1] == pytest.approx(1.0, rel=0.05)


def test_instruments_equal_to_the_inputs_give_least_squares() -> None:
    X, _, _, y = _collinear_noisy(2)
    for ridge in (None, 1e-3, 1.0):
        ols = FuzzyModel(NAMES, {"a": 5}, membership="gaussian", ridge=ridge).fit(X, y)
        iv = FuzzyModel(NAMES, {"a": 5}, membership="gaussian", ridge=ridge).fit(X, y, instruments=X)
        assert iv.ridge_ == ols.ridge_
        np.testing.assert_allclose(iv.predict(X), ols.predict(X), atol=1e-5)
    with pytest.raises(ValueError, match="shape"):
        FuzzyModel(NAMES).fit(X, y, instruments=X[:, :2])


def test_smooth_model_derivatives_match_analytic_partials() -> None:
    X, y = analytic(6000, seed=1)
    model = FuzzyModel(NAMES, {"a": 7}, membership="gaussian").fit(X, y)
    Xt, _ = analytic(2000, seed=2)
    inner = np.abs(Xt[:, 0]) < 1.2  # the end rules extrapolate linearly near the range ends
    truth = analytic_gradient(Xt)
    # measured over 6 seeds, interior max / rms: a 0.018 / 0.012 (slope amplitude 2.5), b 0.0026 / 0.0018,
    # c 0.0001 / 0.0002; triangular memberships miss the tolerance on a by 20x (kinks between rules)
    for name, tol in (("a", 0.04), ("b", 0.01), ("c", 0.002)):
        err = model.derivative(Xt, name) - truth[name]
        assert np.abs(err[inner]).max() < tol, name
        assert np.sqrt(np.mean(err**2)) < tol, name


def test_derivative_step_and_smoothness() -> None:
    X, y = analytic(3000, seed=4)
    model = FuzzyModel(NAMES, {"a": 7}, membership="gaussian").fit(X, y)
    a = np.linspace(-1.4, 1.4, 561)
    grid = np.column_stack([a, np.full_like(a, 0.2), np.zeros_like(a)])
    d_default = model.derivative(grid, "a")
    d_small = model.derivative(grid, "a", step=1e-5)
    np.testing.assert_allclose(d_default, d_small, atol=2e-3)
    assert np.abs(np.diff(d_default, 2)).max() < 0.01  # smooth: no kinks between the rules


# ------------------------------------------------------------------------------------------ exactness
@settings(max_examples=25, deadline=None)
@given(
    coef=st.lists(st.floats(-5, 5), min_size=4, max_size=4),
    premise=st.sampled_from([{}, {"a": 1}, {"a": 3}, {"a": 6}, {"b": 4}, {"a": 5, "c": 3}, {"a": 2, "b": 2}]),
    membership=st.sampled_from(["triangular", "gaussian"]),
    ridge=st.sampled_from([None, 0.0, 10.0]),
)
def test_linear_function_reproduced_exactly(
    coef: list[float], premise: dict[str, int], membership: str, ridge: float | None
) -> None:
    X, _ = analytic(400, seed=5)
    X = X * [2.0, 30.0, 0.01] + [5.0, -100.0, 0.3]  # badly scaled raw inputs
    def f(Z: np.ndarray) -> np.ndarray:
        return coef[0] + Z @ np.array(coef[1:])
    model = FuzzyModel(NAMES, premise, membership, ridge=ridge).fit(X, f(X))
    Xt = X[:50] * 1.5 - [4.0, -30.0, 0.2]  # partly outside the training range
    np.testing.assert_allclose(model.predict(Xt), f(Xt), rtol=0, atol=1e-8 * (1 + np.abs(coef).sum()))


# ------------------------------------------------------------------------------------------------ ridge
def test_cv_picks_small_ridge_on_clean_data_and_larger_on_noisy() -> None:
    X, clean = analytic(600, seed=6)
    noisy = clean + 0.3 * np.random.default_rng(7).standard_normal(len(clean))
    m_clean = FuzzyModel(NAMES, {"a": 7, "b": 3}).fit(X, clean)
    m_noisy = FuzzyModel(NAMES, {"a": 7, "b": 3}).fit(X, noisy)
    assert m_clean.ridge_ <= 1e-5  # measured 1e-8 .. 1e-6 over 8 seeds
    assert m_noisy.ridge_ >= 1e-4  # measured 3e-3 .. 1e-2
    assert m_noisy.ridge_ >= 100 * m_clean.ridge_
    assert m_noisy.ridge_ == m_noisy.ridge_grid[np.argmin(m_noisy.cv_mse_)]


def reference_ridge(z1: np.ndarray, phi: np.ndarray, y: np.ndarray, ridge: float) -> np.ndarray:
    """Direct augmented least squares in (beta, delta): sum (y - yhat)^2 / n + ridge |delta|^2."""
    n, p0 = z1.shape
    design = (phi[:, :, None] * z1[:, None, :]).reshape(n, -1)
    top = np.hstack([z1, design]) / np.sqrt(n)
    penalty = np.hstack([np.zeros((design.shape[1], p0)), np.sqrt(ridge) * np.eye(design.shape[1])])
    sol = np.linalg.lstsq(np.vstack([top, penalty]), np.r_[y / np.sqrt(n), np.zeros(design.shape[1])])[0]
    return sol[p0:].reshape(phi.shape[1], p0) + sol[:p0]


def test_ridge_path_and_blocked_cv_match_direct_solves(fitted: FuzzyModel) -> None:
    X, y = analytic(900, seed=8, noise=0.1)
    z1, phi = features(X, *fitted._args[:-1])
    ridges = np.array([1e-6, 1e-3, 1.0])
    _, _, cv_mse = fit_ridge(z1, phi, y, np.ones(len(y)), None, 3, ridges)
    blocks = contiguous_blocks(len(y), 3)
    assert blocks == [(0, 300), (300, 600), (600, 900)]
    expected = np.zeros(len(ridges))
    for j, lam in enumerate(ridges):
        for a, b in blocks:
            train = np.r_[0:a, b : len(y)]
            theta = reference_ridge(z1[train], phi[train], y[train], lam)
            pred = np.einsum("ir,ik,rk->i", phi[a:b], z1[a:b], theta)
            expected[j] += np.sum((y[a:b] - pred) ** 2) / len(y)
    np.testing.assert_allclose(cv_mse, expected, rtol=1e-6)
    theta = ridge_path(normal_equations(z1, phi, y, np.ones(len(y))), phi.shape[1], ridges)
    for j, lam in enumerate(ridges):
        # predictions, not coefficients: directions the data hardly fix (Gram eigenvalue < 1e-10 of the
        # largest) are cut by the pseudo-inverse; they move coefficients but not fitted values
        ours = np.einsum("ir,ik,rk->i", phi, z1, theta[:, :, j])
        ref = np.einsum("ir,ik,rk->i", phi, z1, reference_ridge(z1, phi, y, lam))
        np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-6)


def test_blocked_holdout_uses_contiguous_blocks() -> None:
    X, y = analytic(1000, seed=9)
    result = blocked_holdout(pd.DataFrame(X, columns=NAMES), y, lambda: FuzzyModel(NAMES), 0.2, 4)
    blocks = result["test_blocks"]
    assert len(blocks) == 4
    assert all(0 <= a < b <= 1000 for a, b in blocks)
    assert all(b1 < a2 for (_, b1), (a2, _) in itertools.pairwise(blocks))
    assert sum(b - a for a, b in blocks) == result["n_test"] == 200
    assert result["n_train"] == 800 and result["model"].n_samples_ == 800
    assert [a for a, _ in blocks] == [100, 350, 600, 850]  # the middle of each quarter


# ------------------------------------------------------------------------------------------------ pruning
def test_pruning_removes_rules_without_data() -> None:
    X, y = analytic(3000, seed=10)
    empty_corner = (X[:, 0] > 0.0) & (X[:, 1] > 0.0)  # triangular MF 2 of 3 lives on (0, max]
    full = FuzzyModel(NAMES, {"a": 3, "b": 3}).fit(X, y)
    pruned = FuzzyModel(NAMES, {"a": 3, "b": 3}).fit(X[~empty_corner], y[~empty_corner])
    assert full.n_rules_ == 9
    assert pruned.n_rules_ == 8
    assert [2, 2] not in pruned.to_dict()["rules"]
    corner = np.array([[1.4, 0.9, 0.0], [0.7, 0.5, 0.1], [9.0, 9.0, 0.0], [0.5, -0.5, 0.0]])
    assert np.all(np.isfinite(pruned.predict(corner)))
    assert np.all(np.isfinite(pruned.derivative(corner, "a")))
    # the kept rules' strengths are renormalised, so a linear target is still reproduced everywhere
    linear = FuzzyModel(NAMES, {"a": 3, "b": 3}).fit(X[~empty_corner], X[~empty_corner] @ [1.0, -2.0, 0.5])
    assert linear.n_rules_ == 8
    np.testing.assert_allclose(linear.predict(corner), corner @ [1.0, -2.0, 0.5], atol=1e-9)


# ----------------------------------------------------------------------------------------------- inputs
def test_predict_inputs(fitted: FuzzyModel) -> None:
    X, _ = analytic(20, seed=11)
    batch = fitted.predict(X)
    assert batch.shape == (20,)
    assert fitted.predict(X[3])[0] == batch[3]
    assert fitted.derivative(X[3], "b")[0] == fitted.derivative(X, "b")[3]
    frame = pd.DataFrame(X[:, ::-1], columns=NAMES[::-1])
    np.testing.assert_array_equal(fitted.predict(frame), batch)
    with pytest.raises(ValueError, match=r"must have 3 columns \(a, b, c\), got shape \(20, 2\)"):
        fitted.predict(X[:, :2])
    bad = X.copy()
    bad[4, 1] = np.nan
    with pytest.raises(ValueError, match=r"NaN or infinite value in column 'b' \(row 4\)"):
        fitted.predict(bad)
    with pytest.raises(ValueError, match="column 'b'"):
        fitted.derivative(bad, "a")
    with pytest.raises(ValueError, match="lacks the input column"):
        fitted.predict(frame.drop(columns="c"))
    with pytest.raises(ValueError, match="not among the inputs"):
        fitted.derivative(X, "d")
    with pytest.raises(RuntimeError, match="not fitted"):
        FuzzyModel(NAMES).predict(X)


def test_score_is_multiple_correlation(fitted: FuzzyModel) -> None:
    X, y = analytic(500, seed=12)
    assert fitted.score(X, y) == pytest.approx(np.sqrt(fitted.r2(X, y)))
    assert fitted.score(X, y) > 0.99
    assert fitted.score(X, -10 * y) == 0.0  # negative R^2 held out: R is reported as 0


# ------------------------------------------------------------------------------------------------- files
def test_save_load_round_trip_is_exact(fitted: FuzzyModel, tmp_path: Path) -> None:
    X, _ = analytic(300, seed=13)
    fitted.save(tmp_path / "m.json")
    again = FuzzyModel.load(tmp_path / "m.json")
    np.testing.assert_array_equal(again.predict(X), fitted.predict(X))
    np.testing.assert_array_equal(again.derivative(X, "a"), fitted.derivative(X, "a"))
    assert (again.ridge_, again.n_rules_, again.premise) == (fitted.ridge_, fitted.n_rules_, fitted.premise)
    smooth = FuzzyModel(NAMES, membership="gaussian").fit(*analytic(500, seed=14))
    save_models(tmp_path / "set.json", {"CZ": fitted, "Cm": smooth}, {"aircraft": "twin", "hz": 8})
    models, meta = load_models(tmp_path / "set.json")
    assert list(models) == ["CZ", "Cm"] and meta == {"aircraft": "twin", "hz": 8}
    np.testing.assert_array_equal(models["Cm"].predict(X), smooth.predict(X))
    assert models["Cm"].membership == "gaussian"


def _drop(*keys: str):
    def mutate(doc: dict[str, Any]) -> None:
        node = doc
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]

    return mutate


def _set(value: Any, *keys: str):
    def mutate(doc: dict[str, Any]) -> None:
        node = doc
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value(node[keys[-1]]) if callable(value) else value

    return mutate


CORRUPTIONS = [
    ("wrong format", _set("turbenv.thrust", "format"), "format", "format is 'turbenv.thrust'"),
    ("wrong version", _set(2, "version"), "version", "format version 2 is not supported"),
    ("no models", _set({}, "models"), "models", "holds no models"),
    ("missing coefficients", _drop("models", "CZ", "coefficients"), "models.CZ.coefficients", "missing"),
    ("missing mean", _drop("models", "CZ", "mean"), "models.CZ.mean", "missing"),
    ("short coefficients", _set(lambda c: c[:-1], "models", "CZ", "coefficients"), "models.CZ.coefficients",
     r"has shape \(9, 4\), expected \(10, 4\)"),
    ("short rows", _set(lambda c: [r[:-1] for r in c], "models", "CZ", "coefficients"),
     "models.CZ.coefficients", r"has shape \(10, 3\), expected \(10, 4\)"),
    ("ragged", _set(lambda c: [c[0][:-1], *c[1:]], "models", "CZ", "coefficients"), "models.CZ.coefficients",
     "list of numbers of one shape"),
    ("nan coefficient", _set(lambda c: [[float("nan"), *c[0][1:]], *c[1:]], "models", "CZ", "coefficients"),
     "models.CZ.coefficients", "contains NaN"),
    ("text coefficient", _set(lambda c: [["x", *c[0][1:]], *c[1:]], "models", "CZ", "coefficients"),
     "models.CZ.coefficients", "list of numbers"),
    ("numeric string", _set(lambda c: [["1.5", *c[0][1:]], *c[1:]], "models", "CZ", "coefficients"),
     "models.CZ.coefficients", "list of numbers"),
    ("fractional rule", _set(lambda r: [[0.5, 0], *r[1:]], "models", "CZ", "rules"), "models.CZ.rules",
     "list of integers"),
    ("huge count", _set(10**400, "models", "CZ", "n_samples"), "models.CZ.n_samples", "finite number"),
    ("mean too long", _set(lambda m: [*m, 0.0], "models", "CZ", "mean"), "models.CZ.mean",
     r"has shape \(4,\), expected \(3\)"),
    ("zero scale", _set([1.0, 0.0, 1.0], "models", "CZ", "scale"), "models.CZ.scale", "positive"),
    ("bad rule", _set(lambda r: [[5, 0], *r[1:]], "models", "CZ", "rules"), "models.CZ.rules", "does not exist"),
    ("centres", _set([0.0, 1.0], "models", "CZ", "centres", "a"), "models.CZ.centres.a",
     r"has shape \(2,\), expected \(5\)"),
    ("unknown premise", _set({"q": 3}, "models", "CZ", "premise"), "models.CZ.premise", "'q' is not among"),
    ("membership", _set("bell", "models", "CZ", "membership"), "models.CZ.membership", "unknown membership"),
    ("model format", _set(3, "models", "CZ", "format"), "models.CZ.format", "expected str"),
]


@pytest.mark.parametrize(("label", "mutate", "column", "message"), CORRUPTIONS, ids=[c[0] for c in CORRUPTIONS])
def test_corrupt_model_set_raises_input_error(
    fitted: FuzzyModel, tmp_path: Path, label: str, mutate: Any, column: str, message: str
) -> None:
    path = tmp_path / "models.json"
    save_models(path, {"CZ": fitted}, {})
    doc = json.loads(path.read_text())
    mutate(doc)
    path.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=message) as info:
        load_models(path)
    assert info.value.column == column
    assert info.value.path == str(path)
    assert "\n" not in info.value.one_line()


@pytest.mark.parametrize(
    ("content", "message"),
    [
        (None, "truncated or corrupt at line"),
        (b"PK\x03\x04\x14\x00\x00\x00\x08\x00\xff\xfe", "binary content"),
        (b"model: CZ\n", "not a valid JSON model file"),
        (b"[1, 2, 3]", "expected a JSON object"),
        (b"", "truncated or corrupt"),
    ],
    ids=["truncated", "binary", "yaml", "array", "empty"],
)
def test_unreadable_files_raise_input_error(
    fitted: FuzzyModel, tmp_path: Path, content: bytes | None, message: str
) -> None:
    path = tmp_path / "models.json"
    save_models(path, {"CZ": fitted}, {})
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2] if content is None else content)
    with pytest.raises(InputError, match=message):
        load_models(path)
    with pytest.raises(InputError, match=message):
        FuzzyModel.load(path)


def test_npz_missing_and_mismatched_files(fitted: FuzzyModel, tmp_path: Path) -> None:
    np.savez(tmp_path / "m.npz", coefficients=np.zeros(3))
    with pytest.raises(InputError, match="binary content"):
        FuzzyModel.load(tmp_path / "m.npz")
    with pytest.raises(InputError, match="cannot read the model file"):
        load_models(tmp_path / "absent.json")
    fitted.save(tmp_path / "one.json")
    with pytest.raises(InputError, match=r"a single-model file: use FuzzyModel\.load"):
        load_models(tmp_path / "one.json")
    with pytest.raises(ValueError, match="not plain JSON"):
        save_models(tmp_path / "x.json", {"CZ": fitted}, {"bad": np.float32(1.0)})
