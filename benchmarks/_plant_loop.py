"""One plant evaluation, and each of its parts, timed in a compiled loop (for ``bench_env.py``'s breakdown)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from turbenv.dynamics._jit import njit_cached
from turbenv.envs import kernel as K
from turbenv.envs import stepper as S
from turbenv.envs.airdata import ALPHA_T, air_data

PARTS: tuple[str, ...] = ("the whole evaluation", "air data, sines and cosines", "fuzzy coefficients",
                          "forces, moments, 6-DOF rates", "angle-rate solve, dx/dt, aux")
"""What :func:`evaluation_us` times: ``part`` 0 is :func:`turbenv.envs.kernel.plant_eval_into`, 1-4 its steps."""


def _per_call(run: Callable[[int], float], n: int) -> float:
    """Seconds per iteration of ``run(n)`` (a compiled loop of n iterations), after a warm-up ``run(10)``."""
    run(10)
    start = time.perf_counter()
    run(n)
    return (time.perf_counter() - start) / n


@njit_cached
def _evaluations(part: int, n: int, x: np.ndarray, cmd: np.ndarray, prm: np.ndarray, wind: np.ndarray, t0: float,
                 wind_dt: float, atm: np.ndarray, floats: np.ndarray, ints: np.ndarray, damping: bool,
                 work: np.ndarray) -> float:
    """``n`` evaluations of ``part`` in a compiled loop (the state nudged each time, so none is skipped)."""
    dx, aux = np.empty(K.N_AUG), np.empty(K.N_AUX)
    lateral = prm[K.P_LATERAL] != 0.0
    air, coef = work[K.WK_AIR], work[K.WK_COEF:K.WK_FORCE]
    forces, rig = work[K.WK_FORCE:K.WK_RIG], work[K.WK_RIG:K.WK_MODEL]
    K.plant_eval_into(0.1, x, cmd, prm, wind, t0, wind_dt, 1.0, atm, floats, ints, damping, work, dx, aux)
    total = 0.0
    for _ in range(n):
        x[0] += 1e-9
        if part == 0:
            K.plant_eval_into(0.1, x, cmd, prm, wind, t0, wind_dt, 1.0, atm, floats, ints, damping, work, dx, aux)
        elif part == 1:
            air_data(0.1, x, prm[K.P_ATM_H0], prm[K.P_ATM_DH], wind, t0, wind_dt, 1.0, atm, air)
        elif part == 2:
            K._coefficients(air, x, prm, floats, ints, lateral, damping, work, coef)
        elif part == 3:
            K._forces_and_rates(x, air, prm, lateral, work)
        else:
            K._finish(x, cmd, air, coef, forces, rig, prm, lateral, damping, dx, aux)
        total += dx[1] + air[ALPHA_T] + coef[0, 0] + rig[0, 1]
    return total


def evaluation_us(env, damping: bool, part: int = 0, n: int = 100_000) -> float:
    """Time (µs) of one evaluation of ``PARTS[part]`` at ``env``'s current state, in a compiled loop."""
    b = env._buffers
    x, cmd = b.st[0, S.S_X:S.S_X + K.N_AUG].copy(), b.st[0, S.S_CMD:S.S_CMD + K.N_ACT].copy()
    args = (x, cmd, b.prm, b.tables[0], float(b.st[0, S.S_T0]), float(b.ecfg[S.E_WIND_DT]), b.atm, b.floats, b.ints,
            damping, b.work)
    return _per_call(lambda k: _evaluations(part, k, *args), n) * 1e6


@njit_cached
def _functions(kind: int, n: int) -> float:
    """``n`` calls of one math function (0 exp, 1 sin, 2 atan2) on a moving argument, in a compiled loop."""
    total, x = 0.0, 0.1
    for _ in range(n):
        x += 1e-9
        if kind == 0:
            total += math.exp(-x)
        elif kind == 1:
            total += math.sin(x)
        else:
            total += math.atan2(x, 1.3)
    return total


def function_ns(n: int = 2_000_000) -> dict[str, float]:
    """Time (ns) of one scalar exp, sin and atan2 in a compiled loop: what an evaluation's transcendental
    functions cost one at a time (numba vectorises them only with a vector math library, SVML)."""
    return {name: _per_call(lambda k, kind=kind: _functions(kind, k), n) * 1e9
            for kind, name in enumerate(("exp", "sin", "atan2"))}
