"""The six fuzzy-logic models packed into two flat buffers, for evaluation inside the compiled plant kernel.

A Python call of :meth:`turbenv.aero.fuzzy.FuzzyModel.predict` costs tens of microseconds, almost all of it
argument checking and dispatch; the env evaluates the six models at every Runge-Kutta stage, so it calls the
same compiled kernel (:func:`turbenv.aero.membership.evaluate`) from inside its own compiled code instead.
The kernel's arguments of every model (standardisation, premise grid, rules, consequent coefficients) are
packed into one float64 and one int64 array; :func:`model_output` slices them back out, contiguous, so the
kernel runs with exactly the array types that :class:`FuzzyModel` itself uses. The plant calls the per-row
forms, :func:`model_features` and :func:`model_varied`, into buffers it allocates once: no allocation per
evaluation, and the rows that differ from a first one only in an input outside the premise (α̇_t, β̇_t, β)
share its rule strengths.

Layout: ``ints[HEADER * m : HEADER * (m + 1)]`` is the header of model m (order :data:`PACK_ORDER`): d (inputs),
P (premise inputs), C (max MFs per premise input), R (rules), the membership kind, and the offsets of mean,
scale, centres (P, C), coefficients (R, d + 1) in ``floats`` and of premise, counts, rules (R, P) in ``ints``;
``floats[m]`` is the Gaussian width of model m; ``ints[HEADER * 6 + g]`` is the offset in ``floats`` of group g's
flat buffer (:mod:`turbenv.envs.alphapack`; 0 where its models are not of that class).
"""

from __future__ import annotations

import numpy as np

from turbenv.aero.aerodynamics import COEFFICIENTS, FuzzyAerodynamics
from turbenv.aero.fuzzy import FuzzyModel
from turbenv.aero.membership import evaluate, output_varied, row_features, row_output
from turbenv.dynamics._jit import F, maybe_njit, njit_cached
from turbenv.envs.alphapack import pack_group, restandardise


def inline_njit(func: F) -> F:
    """``numba.njit(cache=True, inline="always")``: compiled into its callers (numba IR), so that the model tuple
    and buffers it is handed are not call arguments (measured: 1.4x per plant evaluation); without numba, the
    function itself."""
    return njit_cached(func, inline="always")

PACK_ORDER: tuple[str, ...] = ("CX", "CZ", "Cm", "CY", "Cl", "Cn")
"""Model order in the pack: the longitudinal models first (indices 0-2), then the lateral ones (3-5)."""
CX, CZ, CM, CY, CL, CN = range(6)
N_MODELS = len(PACK_ORDER)
HEADER = 13
_D, _P, _C, _R, _KIND, _O_MEAN, _O_SCALE, _O_CENT, _O_COEF, _O_PREM, _O_COUNT, _O_RULES, _SHARED = range(HEADER)
_GROUPS = HEADER * N_MODELS  # the offsets in floats of the two groups' flat buffers (0: none)
LON, LAT = 0, 1
"""The groups of :data:`PACK_ORDER`: models 0-2 and 3-5."""


def _kernel_arguments(model: FuzzyModel) -> tuple:
    """The arguments after ``X`` of :func:`~turbenv.aero.membership.evaluate` for ``model``.

    These are the model's own prepared kernel arguments (``FuzzyModel._args``: mean, scale, premise indices,
    standardised packed centres, counts, kind, width, rules, coefficients); ``tests/test_env_plunge.py``
    checks that the pack reproduces :meth:`FuzzyModel.predict`, so a change of that layout is caught.
    """
    if not model.fitted:
        raise ValueError("cannot pack an unfitted fuzzy model")
    return model._args


def _same_features(a: FuzzyModel, b: FuzzyModel) -> bool:
    """Whether two models give every input row the same standardised inputs and rule strengths (everything
    but the consequent coefficients equal)."""
    return all(np.array_equal(u, v) for u, v in zip(_kernel_arguments(a)[:-1], _kernel_arguments(b)[:-1], strict=True))


def _group_arguments(aero: FuzzyAerodynamics, g: int) -> list[tuple] | None:
    """The kernel arguments of group ``g``'s three models, each standardised as the first
    (:func:`~turbenv.envs.alphapack.restandardise`), or None where their premise grids differ."""
    lead, *others = (aero.models[name] for name in PACK_ORDER[3 * g : 3 * g + 3])
    first = _kernel_arguments(lead)
    group = [first]
    for model in others:
        args = _kernel_arguments(model)
        group.append(args if _same_features(lead, model) else restandardise(args, first))
    return None if any(args is None for args in group) else group


def pack_models(aero: FuzzyAerodynamics) -> tuple[np.ndarray, np.ndarray]:
    """Pack the six models of ``aero`` into ``(floats, ints)`` (see the module docstring)."""
    floats: list[np.ndarray] = [np.zeros(len(PACK_ORDER))]
    ints: list[np.ndarray] = [np.zeros(HEADER * len(PACK_ORDER) + 2, dtype=np.int64)]
    n_float, n_int = len(PACK_ORDER), HEADER * len(PACK_ORDER) + 2
    for m, name in enumerate(PACK_ORDER):
        model = aero.models[name]
        if tuple(model.input_names) != COEFFICIENTS[name]:
            raise ValueError(f"model {name} has inputs {list(model.input_names)}, expected {list(COEFFICIENTS[name])}")
        mean, scale, premise, centres, counts, kind, width, rules, coef = _kernel_arguments(model)
        head = ints[0][HEADER * m : HEADER * (m + 1)]
        head[_D], head[_P], head[_C], head[_R] = mean.size, premise.size, centres.shape[1], rules.shape[0]
        head[_KIND] = kind
        head[_SHARED] = m % 3 > 0 and _same_features(aero.models[PACK_ORDER[m - 1]], model)
        floats[0][m] = width
        for slot, arr in ((_O_MEAN, mean), (_O_SCALE, scale), (_O_CENT, centres), (_O_COEF, coef)):
            head[slot] = n_float
            floats.append(np.ravel(arr).astype(np.float64))
            n_float += arr.size
        for slot, arr in ((_O_PREM, premise), (_O_COUNT, counts), (_O_RULES, rules)):
            head[slot] = n_int
            ints.append(np.ravel(arr).astype(np.int64))
            n_int += arr.size
    for g in (LON, LAT):
        group = _group_arguments(aero, g)
        group = None if group is None else pack_group(group)
        if group is not None:
            ints[0][_GROUPS + g] = n_float
            floats.append(group)
            n_float += group.size
    return np.ascontiguousarray(np.concatenate(floats)), np.ascontiguousarray(np.concatenate(ints))


@maybe_njit
def _unpack(m: int, floats: np.ndarray, ints: np.ndarray) -> tuple:
    """The kernel arguments of packed model ``m`` (views of the buffers, no copies)."""
    h = ints[HEADER * m : HEADER * (m + 1)]
    d, p, c, r = h[_D], h[_P], h[_C], h[_R]
    mean = floats[h[_O_MEAN] : h[_O_MEAN] + d]
    scale = floats[h[_O_SCALE] : h[_O_SCALE] + d]
    centres = floats[h[_O_CENT] : h[_O_CENT] + p * c].reshape((p, c))
    coef = floats[h[_O_COEF] : h[_O_COEF] + r * (d + 1)].reshape((r, d + 1))
    premise = ints[h[_O_PREM] : h[_O_PREM] + p]
    counts = ints[h[_O_COUNT] : h[_O_COUNT] + p]
    rules = ints[h[_O_RULES] : h[_O_RULES] + r * p].reshape((r, p))
    return mean, scale, premise, centres, counts, h[_KIND], floats[m], rules, coef


@maybe_njit
def model_output(m: int, X: np.ndarray, floats: np.ndarray, ints: np.ndarray) -> np.ndarray:
    """Output of packed model ``m`` at every row of ``X`` (raw inputs in the model's input order)."""
    mean, scale, premise, centres, counts, kind, width, rules, coef = _unpack(m, floats, ints)
    return evaluate(X, mean, scale, premise, centres, counts, kind, width, rules, coef)


@maybe_njit
def unpack_group(floats: np.ndarray, ints: np.ndarray, group: int) -> tuple:
    """``(models, shared)``: the kernel arguments of the three packed models of ``group`` (:data:`LON`,
    :data:`LAT`; views), and per model whether it shares the standardised inputs and rule strengths of the model
    before it in its group (the shipped models do: one premise grid on α for all three of a group)."""
    m = 3 * group
    models = (_unpack(m, floats, ints), _unpack(m + 1, floats, ints), _unpack(m + 2, floats, ints))
    shared = (ints[m * HEADER + _SHARED] != 0, ints[(m + 1) * HEADER + _SHARED] != 0,
              ints[(m + 2) * HEADER + _SHARED] != 0)
    return models, shared


@inline_njit
def model_rows(model: tuple, x: np.ndarray, shared: bool, ks: tuple[int, int, int],
               values: tuple[float, float, float], n: int, work: np.ndarray, out: np.ndarray) -> None:
    """One model at one raw input row ``x`` and at up to three rows varied from it, without allocating.

    ``out[0]`` is the output at ``x``, ``out[1 + i]`` (i < n) the output with input ``ks[i]`` set to
    ``values[i]`` (:func:`turbenv.aero.membership.output_varied`: rule strengths shared unless the input is a
    premise input). ``model`` is one entry of :func:`unpack_group`'s models; ``work`` rows 0-3 hold ``z1 = [1, z]``,
    the strengths and their varied copies, rows 4.. the memberships (sizes: :func:`work_sizes`). With
    ``shared``, rows 0-1 already hold the features of ``x`` (the previous model of the group evaluated it).
    """
    mean, scale, premise, centres, counts, kind, width, rules, coef = model
    z1, phi, z1v, phiv, mu = work[0], work[1], work[2], work[3], work[4:]
    if not shared:
        row_features(x, mean, scale, premise, centres, counts, kind, width, rules, mu, z1, phi)
    out[0] = row_output(z1, phi, coef)
    for i in range(n):
        out[1 + i] = output_varied(x, ks[i], values[i], mean, scale, premise, centres, counts, kind, width, rules,
                                   coef, z1, phi, mu, z1v, phiv)


@maybe_njit
def work_sizes(ints: np.ndarray) -> tuple[int, int]:
    """``(width, rows)`` of the work array of :func:`model_rows` and of
    :func:`turbenv.envs.alphapack.lon_coefficients` for every packed model (width ≥ d + 1, 3 × rules,
    rules + MFs per input; 5 rows and one per premise input)."""
    width, n_premise = 4, 1
    for m in range(N_MODELS):
        h = ints[HEADER * m : HEADER * (m + 1)]
        width = max(width, h[_D] + 1, 3 * h[_R], h[_R] + h[_C])
        n_premise = max(n_premise, h[_P])
    return width, 5 + n_premise


@maybe_njit
def group_pack(floats: np.ndarray, ints: np.ndarray, group: int) -> np.ndarray:
    """The flat buffer of :func:`turbenv.envs.alphapack.pack_group` of ``group`` (:data:`LON`, :data:`LAT`)
    inside ``floats`` (a view; empty where the group's models are not of its class)."""
    start = ints[_GROUPS + group]
    return floats[start:] if start > 0 else floats[:0]


def packed_groups(ints: np.ndarray) -> tuple[bool, bool]:
    """Whether the longitudinal and the lateral models carry the flat buffers of :mod:`turbenv.envs.alphapack`."""
    return bool(ints[_GROUPS + LON] > 0), bool(ints[_GROUPS + LAT] > 0)
