"""Goodness of fit, and a time-blocked hold-out evaluation of a model on a time series."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from turbenv.aero.ridge import contiguous_blocks, nuisance_columns

if TYPE_CHECKING:
    from turbenv.aero.fuzzy import ArrayLike, FuzzyModel


def r_squared(y: np.ndarray, yhat: np.ndarray) -> float:
    """``1 - SS_res / SS_tot``; NaN when ``y`` is constant (R^2 is then undefined)."""
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return float("nan") if ss_tot == 0.0 else 1.0 - float(np.sum((y - yhat) ** 2)) / ss_tot


def multiple_correlation(r2: float) -> float:
    """The multiple correlation coefficient ``sqrt(R^2)``, 0 for a negative held-out R^2."""
    return float(np.sqrt(max(r2, 0.0))) if np.isfinite(r2) else float("nan")


def holdout_blocks(n: int, holdout_fraction: float = 0.25, n_blocks: int = 4) -> list[tuple[int, int]]:
    """The held-out ``(start, stop)`` row ranges of :func:`blocked_holdout`: the middle of each of ``n_blocks``."""
    blocks = []
    for a, b in contiguous_blocks(n, n_blocks):
        length = max(1, round(holdout_fraction * (b - a)))
        start = a + (b - a - length) // 2
        blocks.append((start, start + length))
    return blocks


def blocked_holdout(
    X: ArrayLike,
    y: Any,
    model_factory: Callable[[], FuzzyModel],
    holdout_fraction: float = 0.25,
    n_blocks: int = 4,
    reference: Any = None,
    instruments: ArrayLike | None = None,
    nuisance: Any = None,
    sample_weight: Any = None,
) -> dict[str, Any]:
    """Fit on most of a time series and score on ``n_blocks`` contiguous held-out blocks.

    The record is cut into ``n_blocks`` equal segments; the middle ``holdout_fraction`` of each segment is
    held out, so the test data are contiguous stretches spread over the record, never scattered samples
    (neighbouring samples of a time series are nearly copies of each other).

    ``reference`` (optional, one value per row) is what ``y`` measures, without its measurement noise -- on a
    synthetic flight, the simulator's own coefficient treated like ``y``. The held-out predictions are then
    also scored against it (``r2_test_reference``): ``r2_test`` is bounded by the noise of ``y`` itself, this
    one is not. ``instruments``, ``nuisance`` and ``sample_weight`` (rows as ``X``) are passed to the model's
    ``fit``: the training rows' part. The scores are unweighted. With a ``nuisance`` the held-out prediction is the
    model's plus the drift fitted beside it, at the held-out rows: the target drifts (a moment about a c.g. that
    moves with the fuel burned), the model alone does not, and on a long record the drift would otherwise be most
    of the held-out error.

    Returns
    -------
    dict
        ``r2_train``, ``r2_test``, ``r2_test_reference`` and ``r2_test_target_reference`` (the target's own
        R² against the reference on the held-out rows: what the data carry; NaN without a reference),
        ``r_train``, ``r_test`` (multiple correlation), ``n_train``, ``n_test``, ``test_blocks`` (list of
        ``(start, stop)`` row ranges) and the fitted ``model``.
    """
    n = len(X)
    if not 0.0 < holdout_fraction < 1.0:
        raise ValueError(f"holdout_fraction must lie strictly between 0 and 1, got {holdout_fraction}")
    if n_blocks < 1 or n < 2 * n_blocks:
        raise ValueError(f"need n_blocks >= 1 and at least 2 rows per block, got {n_blocks} blocks, {n} rows")
    blocks = holdout_blocks(n, holdout_fraction, n_blocks)
    test = np.zeros(n, dtype=bool)
    for start, stop in blocks:
        test[start:stop] = True

    def rows(data: Any, mask: np.ndarray) -> Any:
        return data.iloc[mask] if isinstance(data, pd.DataFrame | pd.Series) else np.asarray(data)[mask]

    inst = {} if instruments is None else {"instruments": rows(instruments, ~test)}
    if nuisance is not None:
        inst["nuisance"] = rows(nuisance, ~test)
    if sample_weight is not None:
        inst["sample_weight"] = rows(sample_weight, ~test)
    model = model_factory().fit(rows(X, ~test), rows(y, ~test), **inst)
    y_all = np.asarray(y, dtype=float)
    fitted = model.predict(rows(X, ~test))
    r2_train = r_squared(y_all[~test], fitted)
    predicted = model.predict(rows(X, test))
    if nuisance is not None:  # the drift fitted beside the model, at the held-out rows' times
        w_train = None if sample_weight is None else np.asarray(sample_weight, dtype=float)[~test]
        predicted = predicted + _drift_at(nuisance_columns(nuisance, n), test, y_all[~test] - fitted, w_train)
    r2_test = r_squared(y_all[test], predicted)
    r2_ref = r2_target_ref = float("nan")
    if reference is not None:
        ref = np.asarray(reference, dtype=float)
        if ref.shape != (n,):
            raise ValueError(f"reference must have one value per row ({n}), got shape {ref.shape}")
        r2_ref = r_squared(ref[test], predicted)
        r2_target_ref = r_squared(ref[test], y_all[test])
    return {
        "r2_train": r2_train,
        "r2_test": r2_test,
        "r2_test_reference": r2_ref,
        "r2_test_target_reference": r2_target_ref,
        "r_train": multiple_correlation(r2_train),
        "r_test": multiple_correlation(r2_test),
        "n_train": int((~test).sum()),
        "n_test": int(test.sum()),
        "test_blocks": blocks,
        "model": model,
    }


def _drift_at(nuisance: np.ndarray, test: np.ndarray, residual: np.ndarray, w: np.ndarray | None) -> np.ndarray:
    """The drift a model was fitted beside, at the held-out rows: the training residual regressed on the
    (weighted-centred) nuisance columns -- the drift's coefficients of the joint fit (Frisch-Waugh-Lovell; the
    model's constant is the drift's mean over the training rows)."""
    train = nuisance[~test]
    w = np.ones(len(train)) if w is None else w
    mean = (w @ train) / w.sum()
    root = np.sqrt(w)[:, None]
    coef = np.linalg.lstsq((train - mean) * root, residual * root[:, 0], rcond=None)[0]
    return (nuisance[test] - mean) @ coef
