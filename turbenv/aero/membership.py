"""Membership functions and the Takagi–Sugeno evaluation kernel (the one implementation of the formulas).

A model's premise inputs each carry a grid of membership functions (MFs) whose centres span the input's
training range, in standardised units ``z = (x - mean) / scale``. Both kinds form a partition of unity on
every premise input, at every point, inside and outside the training range:

- ``triangular``: hat functions between neighbouring centres; the first and last are held at 1 beyond the
  ends, so the end rules' linear functions extrapolate.
- ``gaussian``: normalised Gaussians (a softmax of ``-(z - c_j)^2 / (2 sigma^2)``, ``sigma = width * spacing``),
  infinitely smooth, so central-difference derivatives of the model are smooth too.

A rule is one combination of MFs (one per premise input); its firing strength is the product of its MFs.
Strengths are normalised over the *kept* rules (pruning drops rules that no training data fire), so they
always sum to one. Where no kept rule fires at all (possible only with triangular MFs, in a pruned corner
of the premise grid far from the data), the rule whose centre is nearest takes the full weight.

The model output is ``y = sum_r phi_r(x) * (c_r0 + sum_k c_rk z_k)``. Everything here is compiled with numba;
the row functions are inlined into their callers (``inline="always"``), which spares the env's plant a call
with a dozen array arguments per row (their reference counts were most of a row's cost).
"""

from __future__ import annotations

import itertools

import numpy as np

from turbenv.dynamics._jit import njit_cached

MEMBERSHIP_KINDS: dict[str, int] = {"triangular": 0, "gaussian": 1}
"""The membership kinds and their kernel codes."""

GAUSSIAN_WIDTH = 1.0
"""Standard deviation of a Gaussian MF as a fraction of the centre spacing."""

NO_FIRING = 1e-200
"""Below this total rule strength the nearest rule takes the full weight."""


def grid_centres(lo: float, hi: float, count: int) -> np.ndarray:
    """``count`` equally spaced MF centres from ``lo`` to ``hi`` (one centre, at the middle, if count is 1)."""
    if count == 1:
        return np.array([0.5 * (lo + hi)])
    return np.linspace(lo, hi, count)


def full_rule_grid(counts: np.ndarray) -> np.ndarray:
    """Every combination of MF indices, shape ``(prod(counts), len(counts))``, C order (last input fastest)."""
    ranges = [range(int(c)) for c in counts]
    combos = list(itertools.product(*ranges))
    return np.array(combos, dtype=np.int64).reshape(len(combos), len(counts))


def pack_centres(centres: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Centres per premise input as a padded ``(P, max count)`` array and the counts ``(P,)``."""
    counts = np.array([len(c) for c in centres], dtype=np.int64)
    packed = np.zeros((len(centres), max(counts, default=1)))
    for i, c in enumerate(centres):
        packed[i, : len(c)] = c
    return packed, counts


@njit_cached(always=True, nogil=True, inline="always")
def _memberships(z: float, c: np.ndarray, m: int, kind: int, width: float, out: np.ndarray) -> None:
    """Memberships of one standardised value ``z`` in the ``m`` MFs centred at ``c[:m]``, into ``out[:m]``."""
    for j in range(m):
        out[j] = 0.0
    if m == 1:
        out[0] = 1.0
        return
    if kind == 0:
        if z <= c[0]:
            out[0] = 1.0
        elif z >= c[m - 1]:
            out[m - 1] = 1.0
        else:
            j = 0
            while z >= c[j + 1]:
                j += 1
            t = (z - c[j]) / (c[j + 1] - c[j])
            out[j] = 1.0 - t
            out[j + 1] = t
        return
    gaussian_memberships(z, c, m, gaussian_sigma(width, c, m), out)


@njit_cached(always=True, nogil=True, inline="always")
def gaussian_sigma(width: float, c: np.ndarray, m: int) -> float:
    """The standard deviation of the Gaussian MFs centred at ``c[:m]`` (m ≥ 2): ``width`` × their spacing."""
    return width * (c[m - 1] - c[0]) / (m - 1)


@njit_cached(always=True, nogil=True, inline="always")
def gaussian_memberships(z: float, c: np.ndarray, m: int, sigma: float, out: np.ndarray) -> None:
    """The normalised Gaussian memberships (standard deviation ``sigma``) of ``z`` in the ``m`` MFs centred at
    ``c[:m]``, into ``out[:m]``: a softmax of ``-(z - c_j)^2 / (2 sigma^2)``, shifted by its largest term."""
    top = -np.inf
    for j in range(m):
        d = (z - c[j]) / sigma
        out[j] = -0.5 * d * d
        top = max(top, out[j])
    total = 0.0
    for j in range(m):
        out[j] = np.exp(out[j] - top)
        total += out[j]
    for j in range(m):
        out[j] /= total


@njit_cached(always=True, nogil=True, inline="always")
def row_features(x, mean, scale, premise, centres, counts, kind, width, rules, mu, z1, phi) -> None:
    """Standardised inputs ``z1 = [1, z]`` and normalised rule strengths ``phi`` of one raw input row ``x``."""
    d = x.shape[0]
    z1[0] = 1.0
    for k in range(d):
        z1[k + 1] = (x[k] - mean[k]) / scale[k]
    n_premise = premise.shape[0]
    for p in range(n_premise):
        _memberships(z1[premise[p] + 1], centres[p], counts[p], kind, width, mu[p])
    total = 0.0
    for r in range(rules.shape[0]):
        w = 1.0
        for p in range(n_premise):
            w *= mu[p, rules[r, p]]
        phi[r] = w
        total += w
    if total > NO_FIRING:
        for r in range(rules.shape[0]):
            phi[r] /= total
        return
    best, best_d2 = 0, np.inf
    for r in range(rules.shape[0]):
        d2 = 0.0
        for p in range(n_premise):
            e = z1[premise[p] + 1] - centres[p, rules[r, p]]
            d2 += e * e
        phi[r] = 0.0
        if d2 < best_d2:
            best, best_d2 = r, d2
    phi[best] = 1.0


@njit_cached(always=True, nogil=True, inline="always")
def row_output(z1: np.ndarray, phi: np.ndarray, coef: np.ndarray) -> float:
    """The model output for one row: the strength-weighted mean of the rules' linear functions."""
    y = 0.0
    for r in range(coef.shape[0]):
        if phi[r] == 0.0:
            continue
        lin = 0.0
        for k in range(coef.shape[1]):
            lin += coef[r, k] * z1[k]
        y += phi[r] * lin
    return y


@njit_cached(always=True, nogil=True, inline="always")
def output_varied(x, k, value, mean, scale, premise, centres, counts, kind, width, rules, coef, z1, phi, mu, z1v,
                  phiv) -> float:
    """The output at the row ``x`` with input ``k`` set to ``value``, given ``z1, phi`` of ``x`` itself.

    The strengths depend on the premise inputs only: where ``k`` is not one, the row shares ``phi`` and only
    its standardised input ``z_k`` changes (the same arithmetic as evaluating the row afresh, at a fraction of
    the cost); where it is, the row is evaluated afresh. ``z1v``, ``phiv`` (and ``mu``) are work buffers; ``x``
    is left as it was.
    """
    for p in range(premise.shape[0]):
        if premise[p] == k:
            saved = x[k]
            x[k] = value
            row_features(x, mean, scale, premise, centres, counts, kind, width, rules, mu, z1v, phiv)
            x[k] = saved
            return row_output(z1v, phiv, coef)
    for j in range(x.shape[0] + 1):
        z1v[j] = z1[j]
    z1v[k + 1] = (value - mean[k]) / scale[k]
    return row_output(z1v, phi, coef)


@njit_cached(always=True, nogil=True)
def features(X, mean, scale, premise, centres, counts, kind, width, rules):
    """``(z1, phi)`` for every row of the raw input matrix ``X``: shapes ``(n, d + 1)`` and ``(n, rules)``."""
    n, d = X.shape
    z1 = np.empty((n, d + 1))
    phi = np.empty((n, rules.shape[0]))
    mu = np.empty((premise.shape[0], max(1, centres.shape[1])))
    for i in range(n):
        row_features(X[i], mean, scale, premise, centres, counts, kind, width, rules, mu, z1[i], phi[i])
    return z1, phi


@njit_cached(always=True, nogil=True)
def evaluate(X, mean, scale, premise, centres, counts, kind, width, rules, coef):
    """The model output for every row of the raw input matrix ``X``, shape ``(n,)``."""
    n, d = X.shape
    out = np.empty(n)
    z1 = np.empty(d + 1)
    phi = np.empty(rules.shape[0])
    mu = np.empty((premise.shape[0], max(1, centres.shape[1])))
    for i in range(n):
        row_features(X[i], mean, scale, premise, centres, counts, kind, width, rules, mu, z1, phi)
        out[i] = row_output(z1, phi, coef)
    return out


@njit_cached(always=True, nogil=True)
def central_difference(X, k, h, mean, scale, premise, centres, counts, kind, width, rules, coef):
    """``(f(x + h e_k) - f(x - h e_k)) / (x_k+ - x_k-)`` for every row of ``X``, shape ``(n,)``."""
    n, d = X.shape
    out = np.empty(n)
    x = np.empty(d)
    z1 = np.empty(d + 1)
    phi = np.empty(rules.shape[0])
    mu = np.empty((premise.shape[0], max(1, centres.shape[1])))
    for i in range(n):
        x[:] = X[i]
        x[k] = X[i, k] + h
        up = x[k]
        row_features(x, mean, scale, premise, centres, counts, kind, width, rules, mu, z1, phi)
        f_up = row_output(z1, phi, coef)
        x[k] = X[i, k] - h
        row_features(x, mean, scale, premise, centres, counts, kind, width, rules, mu, z1, phi)
        out[i] = (f_up - row_output(z1, phi, coef)) / (up - x[k])
    return out
