"""Fuzzy models of the class the estimator fits, evaluated from one flat buffer per group.

The estimator fits each group of three models -- C_X, C_Z, C_m and C_Y, C_l, C_n -- on one premise input, the
total angle of attack α_t (the first input of both groups), with Gaussian membership functions and one premise
grid for the group (:mod:`turbenv.aero.fuzzy`). For that class every row the env's plant needs shares the rule
strengths of its group's row at α_t, except the rows at α_t ± δ: the rates α̇_t, β̇_t and the sideslip are not
premise inputs. :func:`lon_coefficients` and :func:`lat_coefficients` compute the rows of
:func:`turbenv.envs.kernel.plant_eval_into` from :func:`pack_group`'s buffer: the standardised inputs once, the
memberships once per α_t, and the rules' linear functions of the three models in one pass over the inputs, so
that nothing is handed from call to call but that buffer (a tuple of the models' arrays, passed by value, cost
more than the arithmetic).

The arithmetic is that of :func:`turbenv.aero.membership.row_features`,
:func:`~turbenv.aero.membership.row_output` and :func:`~turbenv.aero.membership.output_varied`, operation for
operation (each rule's linear function summed in input order, the strengths normalised as there), so the result
is the generic path's to the last bit; ``tests/test_env_stepper.py`` checks that on random states. A model of the
group that standardises its inputs otherwise (C_m fitted on weighted rows) but has the same premise grid in raw
α_t is first rewritten onto the group's standardisation (:func:`restandardise`), which moves it by round-off.

Layout of a buffer: ``[d, m, R, σ]``, then the inputs' means (d) and scales (d), the MF centres (m), the MF of
each rule (R), and the three models' coefficients ordered ``(d + 1, model, R)`` (input-major, so that one pass
over the inputs sums every rule's linear function).
"""

from __future__ import annotations

import numpy as np

from turbenv.aero.membership import MEMBERSHIP_KINDS, NO_FIRING, gaussian_memberships, gaussian_sigma
from turbenv.dynamics._jit import njit_cached

_D, _M, _R, _SIGMA, _BODY = 0, 1, 2, 3, 4
N_GROUP = 3
"""Models in a buffer."""


GRID_TOLERANCE = 1e-9
"""How far, as a fraction of the MF spacing, a model's premise grid may lie from its group's first model's and
still be taken as the same grid (:func:`restandardise`)."""


def restandardise(args: tuple, target: tuple) -> tuple | None:
    """The kernel arguments (``FuzzyModel._args``) of the model ``args``, rewritten to standardise its inputs
    with ``target``'s mean and scale, or None where its premise grid is not ``target``'s in raw units.

    A model fitted on weighted rows (C_m, weighted by the local reliability of q) standardises with weighted
    moments, so its standardised centres differ from its group's although they sit at the same raw α_t. With
    z = a z' + b (a = s'/s, b = (m' - m)/s) every rule's linear function θ · [1, z] is θ' · [1, z'] with
    θ'_k = a_k θ_k and θ'_0 = θ_0 + Σ b_k θ_k, and the Gaussian MFs are the same functions of α_t on the
    mapped centres (the spacing, hence σ, scales by the same a). The output is the same to round-off."""
    mean, scale, premise, centres, counts, kind, width, rules, coef = args
    t_mean, t_scale, t_premise, t_centres, t_counts, t_kind, t_width, t_rules, _ = target
    if not (np.array_equal(premise, t_premise) and np.array_equal(counts, t_counts) and kind == t_kind
            and width == t_width and np.array_equal(rules, t_rules) and mean.shape == t_mean.shape):
        return None
    a = t_scale / scale
    b = (t_mean - mean) / scale
    mapped = (centres - b[premise][:, None]) / a[premise][:, None]
    for i in range(premise.size):
        m = int(counts[i])
        spacing = (t_centres[i, m - 1] - t_centres[i, 0]) / max(m - 1, 1)
        if not np.all(np.abs(mapped[i, :m] - t_centres[i, :m]) <= GRID_TOLERANCE * abs(spacing)):
            return None
    body = coef[:, 1:]
    new = np.empty_like(coef)
    new[:, 0] = coef[:, 0] + body @ b
    new[:, 1:] = body * a
    return t_mean, t_scale, t_premise, t_centres, t_counts, t_kind, t_width, t_rules, new


def pack_group(args: list[tuple]) -> np.ndarray | None:
    """The flat buffer of a group of three models (C_X, C_Z, C_m or C_Y, C_l, C_n) given their kernel
    arguments (``FuzzyModel._args``, whose standardisation and premise grid the caller has made the same,
    :func:`restandardise`), or None where they are not of the class evaluated here: one Gaussian premise
    input, the first (α_t), with at least two MFs."""
    mean, scale, premise, centres, counts, kind, width, rules, _ = args[0]
    if premise.size != 1 or premise[0] != 0 or kind != MEMBERSHIP_KINDS["gaussian"] or counts[0] < 2:
        return None
    m = int(counts[0])
    c = centres[0, :m]
    head = np.array([mean.size, m, rules.shape[0], gaussian_sigma(width, c, m)], dtype=np.float64)
    coefs = np.stack([a[-1] for a in args])  # (model, rule, input) -> (input, model, rule)
    return np.concatenate([head, mean, scale, c, rules[:, 0].astype(np.float64), coefs.transpose(2, 0, 1).ravel()])


@njit_cached(inline="always")
def _strengths(za: float, pk: np.ndarray, phi: np.ndarray) -> None:
    """Normalised rule strengths at the standardised α_t ``za`` into ``phi[:R]`` (``phi[R:R + m]``: the
    memberships)."""
    d, m, n_rules, sigma = int(pk[_D]), int(pk[_M]), int(pk[_R]), pk[_SIGMA]
    o_c = _BODY + 2 * d
    o_rule = o_c + m
    mu = phi[n_rules:]
    gaussian_memberships(za, pk[o_c:o_rule], m, sigma, mu)
    firing = 0.0
    for r in range(n_rules):
        phi[r] = mu[int(pk[o_rule + r])]
        firing += phi[r]
    if firing > NO_FIRING:
        for r in range(n_rules):
            phi[r] /= firing
        return
    best, best_d2 = 0, np.inf
    for r in range(n_rules):
        e = za - pk[o_c + int(pk[o_rule + r])]
        phi[r] = 0.0
        if e * e < best_d2:
            best, best_d2 = r, e * e
    phi[best] = 1.0


@njit_cached(inline="always")
def _linear(pk: np.ndarray, z: np.ndarray, k_a: int, z_a: float, k_b: int, z_b: float, n: int, lin_a: np.ndarray,
            lin_b: np.ndarray) -> None:
    """The linear functions of the first ``n`` of the models' rules (model-major) at the standardised row ``z``
    with entry ``k_a`` replaced by ``z_a`` (``k_a`` < 0: none) into ``lin_a``, and with entry ``k_b`` replaced by
    ``z_b`` into ``lin_b``, each summed in input order."""
    d, m, n_rules = int(pk[_D]), int(pk[_M]), int(pk[_R])
    o_coef = _BODY + 2 * d + m + n_rules
    width = N_GROUP * n_rules
    for i in range(n):
        lin_a[i] = 0.0
        lin_b[i] = 0.0
    for k in range(d + 1):
        za = z_a if k == k_a else z[k]
        zb = z_b if k == k_b else z[k]
        row = pk[o_coef + k * width : o_coef + k * width + n]
        for i in range(n):
            lin_a[i] += row[i] * za
            lin_b[i] += row[i] * zb


@njit_cached(inline="always")
def _weighted(phi: np.ndarray, lin: np.ndarray, n_rules: int, n_models: int, out: np.ndarray, slot: int) -> None:
    """The strength-weighted sums of the rules' linear functions of each model into ``out[slot + model]``."""
    for mm in range(n_models):
        y = 0.0
        for r in range(n_rules):
            if phi[r] != 0.0:
                y += phi[r] * lin[mm * n_rules + r]
        out[slot + mm] = y


@njit_cached(inline="always")
def _rows_at_alpha(pk: np.ndarray, inputs: np.ndarray, k_rate: int, hd: float, work: np.ndarray) -> None:
    """The group's standardised inputs (``work[0]``), the strengths at α_t (``work[1]``), and its three models at
    the row itself and with input ``k_rate`` (α̇_t) at ``hd`` (``work[4]``: 0-2 and 3-5); ``work[2:4]`` hold the
    rules' linear functions."""
    d, n_rules = int(pk[_D]), int(pk[_R])
    z, phi, lin, lin_var, res = work[0], work[1], work[2], work[3], work[4]
    z[0] = 1.0
    for k in range(d):
        z[k + 1] = (inputs[k] - pk[_BODY + k]) / pk[_BODY + d + k]
    z_rate = (hd - pk[_BODY + k_rate]) / pk[_BODY + d + k_rate]
    _strengths(z[1], pk, phi)
    _linear(pk, z, -1, 0.0, k_rate + 1, z_rate, N_GROUP * n_rules, lin, lin_var)
    _weighted(phi, lin, n_rules, N_GROUP, res, 0)
    _weighted(phi, lin_var, n_rules, N_GROUP, res, N_GROUP)


@njit_cached(inline="always")
def lon_coefficients(pk: np.ndarray, lon: np.ndarray, hd: float, dd: float, damping: bool, work: np.ndarray,
                     coef: np.ndarray) -> None:
    """C_X, C_Z, C_m into columns 0, 2, 4 of the plant's coefficient rows ``coef`` at the raw longitudinal
    inputs ``lon`` (α_t, α̇_t = 0, q, k₁, β_t, δ_e, M, p, q̄): row 0 (α̇_t = 0), row 1 (α̇_t = ``hd``), row 2 = row 0
    (β̇_t is not an input), and with ``damping`` rows 3, 4: C_X, C_Z at α_t ± ``dd``.

    ``pk`` is :func:`pack_group`'s buffer; ``work`` rows 0-4 are scratch of width ≥ d + 1, 3 R and R + m.
    """
    d, n_rules = int(pk[_D]), int(pk[_R])
    z, phi, lin, lin_var, res = work[0], work[1], work[2], work[3], work[4]
    _rows_at_alpha(pk, lon, 1, hd, work)  # α̇_t: input 1
    for mm in range(N_GROUP):
        coef[0, 2 * mm], coef[1, 2 * mm], coef[2, 2 * mm] = res[mm], res[N_GROUP + mm], res[mm]
    if damping:  # C_X, C_Z (the first 2 R linear functions) at α_t + δ and α_t - δ
        zp = (lon[0] + dd - pk[_BODY]) / pk[_BODY + d]
        zm = (lon[0] - dd - pk[_BODY]) / pk[_BODY + d]
        _linear(pk, z, 1, zp, 1, zm, 2 * n_rules, lin, lin_var)
        _strengths(zp, pk, phi)
        _weighted(phi, lin, n_rules, 2, res, 0)
        _strengths(zm, pk, phi)
        _weighted(phi, lin_var, n_rules, 2, res, 2)
        coef[3, 0], coef[3, 2], coef[4, 0], coef[4, 2] = res[0], res[1], res[2], res[3]


@njit_cached(inline="always")
def lat_coefficients(pk: np.ndarray, lat: np.ndarray, hd: float, dd: float, damping: bool, work: np.ndarray,
                     coef: np.ndarray) -> None:
    """C_Y, C_l, C_n into columns 1, 3, 5 of ``coef`` at the raw lateral inputs ``lat`` (α_t, β_t, φ, p, r, k₂,
    δ_a, δ_r, M, α̇_t = 0, β̇_t = 0): row 0, row 1 (α̇_t = ``hd``), row 2 (β̇_t = ``hd``), and with ``damping``
    rows 5, 6: C_Y at β_t ± ``dd``. All share the strengths of row 0 (β_t is not a premise input).

    ``pk`` is :func:`pack_group`'s buffer of the lateral group; ``work`` as :func:`lon_coefficients`'.
    """
    d, n_rules = int(pk[_D]), int(pk[_R])
    z, phi, lin, lin_var, res = work[0], work[1], work[2], work[3], work[4]
    _rows_at_alpha(pk, lat, 9, hd, work)  # α̇_t: input 9
    z_bd = (hd - pk[_BODY + 10]) / pk[_BODY + d + 10]  # β̇_t = h: input 10
    for mm in range(N_GROUP):
        coef[0, 2 * mm + 1], coef[1, 2 * mm + 1] = res[mm], res[N_GROUP + mm]
    zp = (lat[1] + dd - pk[_BODY + 1]) / pk[_BODY + d + 1]  # β_t + δ: input 1
    _linear(pk, z, 11, z_bd, 2, zp, N_GROUP * n_rules, lin, lin_var)
    _weighted(phi, lin, n_rules, N_GROUP, res, 0)
    for mm in range(N_GROUP):
        coef[2, 2 * mm + 1] = res[mm]
    if damping:
        zm = (lat[1] - dd - pk[_BODY + 1]) / pk[_BODY + d + 1]  # β_t - δ
        _weighted(phi, lin_var, n_rules, 1, res, 0)
        coef[5, 1] = res[0]
        _linear(pk, z, 2, zm, 2, zm, n_rules, lin, lin_var)
        _weighted(phi, lin, n_rules, 1, res, 0)
        coef[6, 1] = res[0]
