"""Confidence intervals of the sweep's table: a paired two-stage bootstrap over winds and training seeds."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = ["bootstrap_means", "mean_ci"]


def bootstrap_means(values: Mapping[str, np.ndarray], n_boot: int = 10_000, seed: int = 0) -> dict[str, np.ndarray]:
    """Bootstrap replicates of each policy's mean over seeds and winds.

    Parameters
    ----------
    values
        Per policy, an array ``(n_seeds, n_winds)`` of a per-wind metric (one row for a deterministic
        baseline). Every array has the same winds, in the same order.
    n_boot
        Number of bootstrap replicates.
    seed
        Seed of the resampling.

    Returns
    -------
    dict
        Per policy, ``n_boot`` replicates of the mean. Each replicate draws one set of winds with replacement,
        shared by every policy (the comparison is paired on the winds), and, per policy, its training seeds with
        replacement: the interval covers both the spread over winds and the spread over seeds.
    """
    arrays = {k: np.atleast_2d(np.asarray(v, dtype=float)) for k, v in values.items()}
    counts = {a.shape[1] for a in arrays.values()}
    if len(counts) != 1:
        raise ValueError(f"every policy needs the same winds, got counts {sorted(counts)}")
    (n_winds,) = counts
    rng = np.random.default_rng(seed)
    winds = rng.integers(n_winds, size=(n_boot, n_winds))
    out = {}
    for name, a in arrays.items():
        seeds = rng.integers(a.shape[0], size=(n_boot, a.shape[0]))
        picked = a[seeds[:, :, None], winds[:, None, :]]  # (n_boot, n_seeds, n_winds)
        out[name] = picked.mean(axis=(1, 2))
    return out


def mean_ci(value: np.ndarray, replicates: np.ndarray, level: float = 0.95) -> tuple[float, float, float]:
    """(mean, low, high): the mean of ``value`` and the percentile interval of its bootstrap ``replicates``."""
    tail = 50.0 * (1.0 - level)
    low, high = np.percentile(replicates, [tail, 100.0 - tail])
    return float(np.mean(value)), float(low), float(high)
