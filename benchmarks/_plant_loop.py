"""One plant evaluation timed in a compiled loop (for ``bench_env.py``'s breakdown)."""

from __future__ import annotations

import time

import numpy as np

from turbenv.dynamics._jit import njit_cached
from turbenv.envs import kernel as K
from turbenv.envs import stepper as S


@njit_cached
def _evaluations(n: int, x: np.ndarray, cmd: np.ndarray, prm: np.ndarray, wind: np.ndarray, t0: float, wind_dt: float,
                 atm: np.ndarray, floats: np.ndarray, ints: np.ndarray, damping: bool, work: np.ndarray) -> float:
    """``n`` plant evaluations in a compiled loop (the state nudged each time, so none is skipped)."""
    dx, aux = np.empty(K.N_AUG), np.empty(K.N_AUX)
    total = 0.0
    for _ in range(n):
        x[0] += 1e-9
        K.plant_eval_into(0.1, x, cmd, prm, wind, t0, wind_dt, 1.0, atm, floats, ints, damping, work, dx, aux)
        total += dx[1]
    return total


def evaluation_us(env, damping: bool, n: int = 100_000) -> float:
    """Time (µs) of one plant evaluation of ``env``'s current state, in a compiled loop."""
    b = env._buffers
    x, cmd = b.st[0, S.S_X:S.S_X + K.N_AUG].copy(), b.st[0, S.S_CMD:S.S_CMD + K.N_ACT].copy()
    args = (x, cmd, b.prm, b.tables[0], float(b.st[0, S.S_T0]), float(b.ecfg[S.E_WIND_DT]), b.atm, b.floats, b.ints,
            damping, b.work)
    _evaluations(10, *args)
    start = time.perf_counter()
    _evaluations(n, *args)
    return (time.perf_counter() - start) / n * 1e6
