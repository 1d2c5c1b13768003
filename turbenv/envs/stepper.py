"""The env's decision step compiled whole: one call steps N aircraft (the single env is N = 1).

A call of :func:`step_rows` does, for every row of the per-env buffer ``st`` (columns ``S_*``): the action clip,
the channel commands and the thrust target at the current Mach and density (:mod:`turbenv.envs.channels`,
:func:`turbenv.aero.thrust.throttle_thrust_scalar`), the airframe integration over the decision step, the
evaluation with damping at its end (the aux outputs, the next step's λ), the observation, the reward and the
termination of :mod:`turbenv.envs.reward`, and the values of ``info`` (columns ``O_*`` of ``out``). Python
builds only what Gymnasium needs from those buffers. :func:`step_parallel` is the same over chunks of rows in
a numba ``prange`` loop (the batched env); :func:`start_rows` starts episodes (the reset).

Integration schemes (``E_SCHEME``)
    ``SCHEME_EXACT`` (the default): the actuators in closed form (:func:`actuator_position`: a first-order lag
    with a rate limit, its command held over the step, is a ramp at the rate limit followed by an exponential
    approach), so the integrated state is the airframe's alone, 12 states whose fastest mode is far slower than
    the actuators' 20 s⁻¹; ``E_NAIR`` self-reference Lawson RK4 steps per decision step (Eqs. 20-25, λ_α, λ_β
    held), the surfaces at each stage's time exact, the first stage the rates kept from the last step's end.
    ``SCHEME_REFERENCE``: the actuators as states of the
    integration, ``E_NAIR`` Lawson RK4 steps of the 17-state system (the arithmetic of
    :func:`turbenv.envs.plant.plant_advance`; with 5 steps per decision step this is the scheme of earlier
    versions). ``benchmarks/bench_accuracy.py``
    measures both against a fine reference; ``docs/performance.md`` has the table that chose the default.
Failures
    A step whose state or aux is not finite (or whose evaluation divides by zero: a zero airspeed) keeps the
    last finite ones and reports the code :data:`CODE_NON_FINITE`.
"""

from __future__ import annotations

import math

import numpy as np

from turbenv.aero.thrust import throttle_thrust_scalar
from turbenv.dynamics import state as s6
from turbenv.dynamics._jit import HAVE_NUMBA, njit_cached
from turbenv.dynamics.integrators import lawson_component
from turbenv.envs import kernel as K
from turbenv.envs.reward import ALT_SCALE_M, FT, PITCH_SCALE, ROLL_SCALE
from turbenv.envs.trim import start_in_wind

if HAVE_NUMBA:
    from numba import prange
else:  # pragma: no cover - the pure-numpy path
    prange = range

MAX_CHANNELS = 5
# per-env buffer st: augmented state, aux, commands, throttle, steps taken, steps of the record, start altitude,
# wind track (index, episode time of its sample 0, gain, pieces), skip flag, step-succeeded flag, previous action
S_X, S_AUX, S_CMD = 0, K.N_AUG, K.N_AUG + K.N_AUX
S_THROTTLE = S_CMD + K.N_ACT
S_K, S_NSTEPS, S_ALT0, S_TRACK, S_T0, S_GAIN, S_PIECES, S_SKIP, S_OK = range(S_THROTTLE + 1, S_THROTTLE + 10)
S_PREV = S_OK + 1
# the airframe's rates at the end of the last step (the first stage of the next, exact scheme) and what they were
# evaluated at: time, wind track (episode time of its sample 0, gain, index) and the augmented state
S_FKEY = S_PREV + MAX_CHANNELS
S_F = S_FKEY + 4 + K.N_AUG
N_ST = S_F + 12

# env configuration ecfg
(E_DT, E_H, E_NAIR, E_SCHEME, E_NCH, E_NPREV, E_WIND_DT, E_THRUST_FULL, E_MAX_STEPS, E_N_FILES) = range(10)
E_W = 10  # 7 reward weights: nz, altitude, pitch, roll, control, control_rate, termination
E_LIM = 17  # 5 limits: nz_min, nz_max (g), alpha_max (deg), roll_max (deg), altitude_loss (ft)
E_REF = 22  # 10 offsets of the observation's fixed part
E_SCALE = 32  # 10 scales of the observation's fixed part
E_TRIM_THRUST = 42
E_CH = 43  # MAX_CHANNELS x (command index, centre, half range, low, high); command index 4 with E_CH_THROTTLE
E_TRIM = E_CH + 5 * MAX_CHANNELS  # 17: the trim state
E_TRIM_CMD = E_TRIM + K.N_AUG  # 5
E_TRIM_THROTTLE = E_TRIM_CMD + K.N_ACT
E_THROTTLE_CH = E_TRIM_THROTTLE + 1  # 1 where channel j is the throttle (MAX_CHANNELS entries)
E_PREVIEW = E_THROTTLE_CH + MAX_CHANNELS  # the preview times follow
SCHEME_REFERENCE, SCHEME_EXACT = 0, 1
PREVIEW_SCALE = 10.0
OBS_LIMIT = 100.0

# out: reward, termination code, terminated, truncated, then the values of info (INFO_KEYS)
O_REWARD, O_CODE, O_TERMINATED, O_TRUNCATED, O_INFO = range(5)
INFO_KEYS: tuple[str, ...] = ("time_s", "nz", "altitude_m", "wind_up", "alpha_total", "alpha_m", "theta",
                              "airspeed", *K.ACTUATOR_NAMES, "throttle")
N_OUT = O_INFO + len(INFO_KEYS)
CODE_NON_FINITE = 6
"""Termination codes: 0 none, 1-5 the limits in the order of :func:`turbenv.envs.reward.reason_message`, 6 a state
that is no longer finite."""

_STAGE = np.array((0.0, 0.5, 0.5, 1.0))
_OBSERVED = np.array([K.N_AUG + K.A_NZ, K.N_AUG + K.A_ALPHA_T, 1, 4, 6, 11, K.N_AUG + K.A_VA, 7, 3, 5])
"""Where the fixed part of the observation reads the row (state, then aux); entry 5 is the altitude (sign -1)."""


_compiled = njit_cached

@_compiled
def actuator_position(d0: float, cmd: float, tau: float, rate: float, s: float) -> float:
    """Exact position after ``s`` seconds of ``δ̇ = clip((cmd - δ)/τ, -rate, rate)`` from ``d0`` (cmd held)."""
    e = cmd - d0
    if e == 0.0:
        return cmd
    if s == 0.0:  # d0 itself (the lag's form below would round it), as the last step's end evaluated it
        return d0
    band = rate * tau
    if abs(e) > band:  # at the rate limit until |cmd - δ| = rate τ, then the lag
        sign = 1.0 if e > 0.0 else -1.0
        t1 = (abs(e) - band) / rate
        if s <= t1:
            return d0 + sign * rate * s
        return cmd - sign * band * math.exp(-(s - t1) / tau)
    return cmd - e * math.exp(-s / tau)


@_compiled
def _wind_table(row: np.ndarray, ecfg: np.ndarray, tables: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """The cubic pieces of a row's wind track (a record's, or the row's own in ``extra``)."""
    track, pieces = int(row[S_TRACK]), int(row[S_PIECES])
    n_files = int(ecfg[E_N_FILES])
    return tables[track, :pieces] if track < n_files else extra[track - n_files, :pieces]


@_compiled
def _command(a: np.ndarray, row: np.ndarray, ecfg: np.ndarray) -> None:
    """The channels' commands of the (clipped) action ``a``, and the thrust target from the throttle's lapse."""
    for j in range(int(ecfg[E_NCH])):
        c = E_CH + 5 * j
        value = min(max(ecfg[c + 1] + ecfg[c + 2] * a[j], ecfg[c + 3]), ecfg[c + 4])
        if ecfg[E_THROTTLE_CH + j] != 0.0:
            row[S_THROTTLE] = value
        else:
            row[S_CMD + int(ecfg[c])] = value
    aux = row[S_AUX:S_AUX + K.N_AUX]
    row[S_CMD + K.CMD_THRUST] = throttle_thrust_scalar(row[S_THROTTLE], aux[K.A_MACH], aux[K.A_RHO],
                                                       ecfg[E_THRUST_FULL])


@_compiled
def _physics(row: np.ndarray, prm: np.ndarray, ecfg: np.ndarray, wind: np.ndarray, atm: np.ndarray,
             floats: np.ndarray, ints: np.ndarray, work: np.ndarray) -> bool:
    """The airframe over one decision step (the scheme of ``E_SCHEME``) and the evaluation with damping at its
    end, into the row; False (the row unchanged) where the result is not finite.

    One loop over the evaluations (4 per Lawson-RK4 step, then the one with damping), so that the compiled
    plant evaluation appears once in the compiled code. In the exact scheme the first stage is the last step's
    end, whose airframe rates the row keeps (:func:`_remember_rates`): they do not depend on the new commands,
    because the actuators' positions are states, so n steps cost 4 n evaluations, the last with damping.
    """
    try:
        return _integrate(row, prm, ecfg, wind, atm, floats, ints, work)
    except Exception:  # numba raises ZeroDivisionError (a zero airspeed): the state is not finite alike
        return False


@_compiled
def _remember_rates(row: np.ndarray, t: float, f: np.ndarray) -> None:
    """Keep the airframe's rates ``f[:12]`` at time ``t`` and the row's state (the first stage of the next step)."""
    row[S_FKEY], row[S_FKEY + 1], row[S_FKEY + 2], row[S_FKEY + 3] = t, row[S_T0], row[S_GAIN], row[S_TRACK]
    for i in range(K.N_AUG):
        row[S_FKEY + 4 + i] = row[S_X + i]
    for i in range(12):
        row[S_F + i] = f[i]


@_compiled
def _remembered_rates(row: np.ndarray, t: float, f: np.ndarray) -> bool:
    """Whether the kept rates were evaluated at time ``t``, in the row's wind and at its state (bit for bit); if
    so, they are copied into ``f[:12]``. The airframe's rates depend on nothing else (not on the commands: the
    actuators' positions are states), so they are the rates a new evaluation would give."""
    if not (row[S_FKEY] == t and row[S_FKEY + 1] == row[S_T0] and row[S_FKEY + 2] == row[S_GAIN]
            and row[S_FKEY + 3] == row[S_TRACK]):
        return False
    for i in range(K.N_AUG):
        if row[S_FKEY + 4 + i] != row[S_X + i]:
            return False
    for i in range(12):
        f[i] = row[S_F + i]
    return True


@_compiled
def _integrate(row: np.ndarray, prm: np.ndarray, ecfg: np.ndarray, wind: np.ndarray, atm: np.ndarray,
               floats: np.ndarray, ints: np.ndarray, work: np.ndarray) -> bool:
    """:func:`_physics` without its guard."""
    dt, h, n_air, exact = ecfg[E_DT], ecfg[E_H], int(ecfg[E_NAIR]), ecfg[E_SCHEME] == SCHEME_EXACT
    t = row[S_K] * dt
    x, aux, cmd = row[S_X:S_X + K.N_AUG], row[S_AUX:S_AUX + K.N_AUX], row[S_CMD:S_CMD + K.N_ACT]
    t0, gain, wind_dt = row[S_T0], row[S_GAIN], ecfg[E_WIND_DT]
    lam_a, lam_b = aux[K.A_LAM_A], aux[K.A_LAM_B]
    e_a, e_b = math.exp(0.5 * h * lam_a), math.exp(0.5 * h * lam_b)
    k, f, aux_new = work[K.WK_STAGES:K.WK_F], work[K.WK_F, :K.N_AUG], work[K.WK_SPARE, :K.N_AUX]
    start, point, nxt = work[K.WK_START, :K.N_AUG], work[K.WK_POINT, :K.N_AUG], work[K.WK_NEXT, :K.N_AUG]
    n_int = 12 if exact else K.N_AUG  # the integrated states (exact: the actuators are in closed form)
    point[:] = x
    n_eval = 4 * n_air + 1
    t_end = (row[S_K] + 1.0) * dt  # the next step's start, bit for bit
    for e in range(n_eval):
        last, stage = e == n_eval - 1, e % 4
        s = dt if last else (e // 4 + _STAGE[stage]) * h
        if exact:
            for i in range(K.N_ACT):
                point[K.ELEV + i] = actuator_position(x[K.ELEV + i], cmd[i], prm[K.P_TAU + i], prm[K.P_RATE + i], s)
        if last:
            for i in range(K.N_AUG):
                if not math.isfinite(point[i]):
                    return False
        elif stage == 0:
            start[:] = point
        if not (e == 0 and exact and _remembered_rates(row, t, f)):  # the last step's end: evaluated there
            K.plant_eval_into(t_end if last else t + s, point, cmd, prm, wind, t0, wind_dt, gain, atm, floats, ints,
                              last, work, f, aux_new)
        if last:
            break
        for i in range(n_int):
            lam_i, e_i = (lam_a, e_a) if i == 1 else ((lam_b, e_b) if i == 2 else (0.0, 1.0))
            nxt[i] = lawson_component(stage, h, lam_i, e_i, start[i], start[i], point[i], f[i], k, i)
        point, nxt = nxt, point
    for i in range(K.N_AUX):
        if not math.isfinite(aux_new[i]):
            return False
    x[:] = point
    aux[:] = aux_new
    if exact:
        _remember_rates(row, t_end, f)
    return True


@_compiled
def _observe(row: np.ndarray, ecfg: np.ndarray, wind: np.ndarray, obs: np.ndarray) -> None:
    """The observation of the row's state (module :mod:`turbenv.envs.plunge` documents its entries)."""
    for e in range(_OBSERVED.shape[0]):
        v = row[_OBSERVED[e]]
        v = (-v - row[S_ALT0]) if e == 5 else v - ecfg[E_REF + e]
        obs[e] = min(max(v / ecfg[E_SCALE + e], -OBS_LIMIT), OBS_LIMIT)
    n = _OBSERVED.shape[0]
    for j in range(int(ecfg[E_NCH])):
        c = E_CH + 5 * j
        if ecfg[E_THROTTLE_CH + j] != 0.0:
            v = row[S_X + K.THRUST] / ecfg[E_TRIM_THRUST] - 1.0
        else:
            v = (row[S_X + K.ELEV + int(ecfg[c])] - ecfg[c + 1]) / ecfg[c + 2]
        obs[n + j] = min(max(v, -OBS_LIMIT), OBS_LIMIT)
    n += int(ecfg[E_NCH])
    t = row[S_K] * ecfg[E_DT]
    for j in range(int(ecfg[E_NPREV])):
        v = row[S_GAIN] * K.wind_sample(t + ecfg[E_PREVIEW + j], wind, row[S_T0], ecfg[E_WIND_DT])[0]
        obs[n + j] = min(max(v / PREVIEW_SCALE, -OBS_LIMIT), OBS_LIMIT)


@_compiled
def termination_code(nz: float, alpha_t: float, phi: float, dh_m: float, ecfg: np.ndarray) -> int:
    """Which limit of :class:`turbenv.envs.reward.Limits` the state breaks first (0: none; see
    :func:`turbenv.envs.reward.reason_message`)."""
    if nz < ecfg[E_LIM]:
        return 1
    if nz > ecfg[E_LIM + 1]:
        return 2
    if alpha_t * (180.0 / math.pi) > ecfg[E_LIM + 2]:
        return 3
    if abs(phi * (180.0 / math.pi)) > ecfg[E_LIM + 3]:
        return 4
    if -dh_m / FT > ecfg[E_LIM + 4]:
        return 5
    return 0


@_compiled
def _outcome(a: np.ndarray, row: np.ndarray, ecfg: np.ndarray, ok: bool, out: np.ndarray) -> None:
    """Reward, termination and truncation of a step that ended in the row's state (module reward.py)."""
    x, aux, w = row[S_X:S_X + K.N_AUG], row[S_AUX:S_AUX + K.N_AUX], ecfg[E_W:E_W + 7]
    dh = -x[s6.ZE] - row[S_ALT0]
    code = termination_code(aux[K.A_NZ], aux[K.A_ALPHA_T], x[s6.PHI], dh, ecfg) if ok else CODE_NON_FINITE
    if code:
        reward = -w[6]
    else:
        dnz, dth = aux[K.A_NZ] - ecfg[E_REF], (x[s6.THETA] - ecfg[E_TRIM + s6.THETA]) / PITCH_SCALE
        cost = (w[0] * dnz * dnz + w[1] * (dh / ALT_SCALE_M) ** 2 + w[2] * dth * dth
                + w[3] * (x[s6.PHI] / ROLL_SCALE) ** 2)
        control, rate = 0.0, 0.0
        for j in range(int(ecfg[E_NCH])):
            da = a[j] - row[S_PREV + j]
            control += a[j] * a[j]
            rate += da * da
        reward = -(cost + w[4] * control + w[5] * rate)
    for j in range(int(ecfg[E_NCH])):
        row[S_PREV + j] = a[j]
    out[O_REWARD], out[O_CODE], out[O_TERMINATED] = reward, code, 1.0 if code else 0.0
    out[O_TRUNCATED] = 1.0 if code == 0 and (row[S_K] >= row[S_NSTEPS] or row[S_K] >= ecfg[E_MAX_STEPS]) else 0.0


@_compiled
def _info(row: np.ndarray, ecfg: np.ndarray, out: np.ndarray) -> None:
    """The values of :data:`INFO_KEYS` of the row's state into ``out[O_INFO:]``."""
    x, aux = row[S_X:S_X + K.N_AUG], row[S_AUX:S_AUX + K.N_AUX]
    out[O_INFO], out[O_INFO + 1], out[O_INFO + 2] = row[S_K] * ecfg[E_DT], aux[K.A_NZ], -x[s6.ZE]
    out[O_INFO + 3], out[O_INFO + 4], out[O_INFO + 5] = aux[K.A_WIND], aux[K.A_ALPHA_T], x[s6.ALPHA]
    out[O_INFO + 6], out[O_INFO + 7] = x[s6.THETA], aux[K.A_VA]
    for i in range(K.N_ACT):
        out[O_INFO + 8 + i] = x[K.ELEV + i]
    out[O_INFO + 8 + K.N_ACT] = row[S_THROTTLE]


@_compiled
def rows(lo: int, hi: int, phase: int, actions: np.ndarray, st: np.ndarray, tables: np.ndarray, extra: np.ndarray,
         prm: np.ndarray, ecfg: np.ndarray, atm: np.ndarray, floats: np.ndarray, ints: np.ndarray, obs: np.ndarray,
         out: np.ndarray, work: np.ndarray) -> None:
    """Decision steps of rows ``lo..hi-1`` of ``st`` (those without ``S_SKIP``) under ``actions`` (clipped here).

    ``phase`` 0: the whole step; 1: only the commands (a plant stepped outside, e.g. JSBSim, then writes the
    state, aux and ``S_OK`` into the row); 2: only what follows the physics (observation, reward, termination,
    info). ``work`` is a :func:`turbenv.envs.kernel.workspace`. Results: ``st`` updated, ``obs`` (float32),
    ``out`` (``O_*``); a row whose action is not finite is
    left as it was, with the code -1.
    """
    b = K.borrowed
    prm, ecfg, atm, tables, extra, work = b(prm), b(ecfg), b(atm), b(tables), b(extra), b(work)
    floats, ints = b(floats), b(ints)
    st, obs, out, actions = b(st), b(obs), b(out), b(actions)
    a = np.empty(MAX_CHANNELS)
    for i in range(lo, hi):
        row = st[i]
        if row[S_SKIP] != 0.0:
            continue
        finite = True
        for j in range(int(ecfg[E_NCH])):
            finite = finite and math.isfinite(actions[i, j])
            a[j] = min(max(actions[i, j], -1.0), 1.0)
        if not finite:  # refused: the caller raises
            out[i, O_CODE] = -1.0
            continue
        wind = _wind_table(row, ecfg, tables, extra)
        if phase != 2:
            _command(a, row, ecfg)
            if phase == 1:
                continue
            row[S_OK] = 1.0 if _physics(row, prm, ecfg, wind, atm, floats, ints, work) else 0.0
        row[S_K] += 1.0
        if row[S_OK] != 0.0:
            _observe(row, ecfg, wind, obs[i])
        _outcome(a, row, ecfg, row[S_OK] != 0.0, out[i])
        _info(row, ecfg, out[i])


@njit_cached(parallel=True)
def step_parallel(chunk: int, actions: np.ndarray, st: np.ndarray, tables: np.ndarray, extra: np.ndarray,
                  prm: np.ndarray, ecfg: np.ndarray, atm: np.ndarray, floats: np.ndarray, ints: np.ndarray,
                  obs: np.ndarray, out: np.ndarray) -> None:
    """:func:`rows` (the whole step) on chunks of ``chunk`` rows in parallel (numba threads)."""
    n = st.shape[0]
    for c in prange((n + chunk - 1) // chunk):
        rows(c * chunk, min((c + 1) * chunk, n), 0, actions, st, tables, extra, prm, ecfg, atm, floats, ints, obs,
             out, K.workspace(ints))


@_compiled
def start_rows(mask: np.ndarray, evaluate: bool, st: np.ndarray, tables: np.ndarray, extra: np.ndarray,
               prm: np.ndarray, ecfg: np.ndarray, atm: np.ndarray, floats: np.ndarray, ints: np.ndarray,
               obs: np.ndarray, out: np.ndarray, work: np.ndarray) -> None:
    """Start the episodes of the ``mask`` rows, whose wind track (``S_TRACK``, ``S_T0``, ``S_GAIN``, ``S_PIECES``)
    and length ``S_NSTEPS`` are set: the trim carried by the wind at t = 0, trim commands, its evaluation with
    damping (``evaluate``; else the state and aux are in the row already), the observation and info."""
    b = K.borrowed
    st, obs, out, work, floats, ints = b(st), b(obs), b(out), b(work), b(floats), b(ints)
    for i in range(st.shape[0]):
        if not mask[i]:
            continue
        row = st[i]
        wind = _wind_table(row, ecfg, tables, extra)
        row[S_K], row[S_SKIP], row[S_OK] = 0.0, 0.0, 1.0
        row[S_THROTTLE] = ecfg[E_TRIM_THROTTLE]
        for j in range(MAX_CHANNELS):
            row[S_PREV + j] = 0.0
        x, aux = row[S_X:S_X + K.N_AUG], row[S_AUX:S_AUX + K.N_AUX]
        cmd = row[S_CMD:S_CMD + K.N_ACT]
        cmd[:] = ecfg[E_TRIM_CMD:E_TRIM_CMD + K.N_ACT]
        if evaluate:
            w0 = row[S_GAIN] * K.wind_sample(0.0, wind, row[S_T0], ecfg[E_WIND_DT])[0]
            start_in_wind(ecfg[E_TRIM:E_TRIM + K.N_AUG], w0, x)
            K.plant_eval_into(0.0, x, cmd, prm, wind, row[S_T0], ecfg[E_WIND_DT], row[S_GAIN], atm, floats, ints,
                              True, work, work[K.WK_F, :K.N_AUG], aux)
            _remember_rates(row, 0.0, work[K.WK_F, :K.N_AUG])
        else:
            row[S_FKEY] = np.nan  # nothing kept: the first stage is evaluated
        row[S_ALT0] = -x[s6.ZE]
        _observe(row, ecfg, wind, obs[i])
        out[i, :O_INFO] = 0.0
        _info(row, ecfg, out[i])
