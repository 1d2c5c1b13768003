"""The compiled right-hand side of the env's aircraft plant, written against the paper's equations.

One call of :func:`plant_eval` gives the time derivative of the augmented state (the 12 states of
:mod:`turbenv.dynamics.state` and the five actuator states :data:`ELEV` ... :data:`THRUST`) and writes the air
data, load factors and integrator coefficients of :data:`AUX_NAMES` into a buffer. The 6-DOF part is the one
right-hand side, :func:`turbenv.dynamics.eom.sixdof_rhs` (its compiled form); the air data are
:mod:`turbenv.envs.airdata`'s, and the aerodynamic coefficients are the six fuzzy models, evaluated in the same
compiled call (:mod:`turbenv.envs.alphapack` for the estimator's model class, the generic rows of
:mod:`turbenv.envs.aeropack` otherwise).

Wind (Eqs. 16-17)
    The wind is vertical, ``W = (0, 0, -w_up)`` north-east-down, given as a C²-cubic of time
    (:class:`turbenv.envs.scenario.WindTrack`). The air-relative body velocity is the ground-relative one
    (V, α_m, β_m of the state, Eqs. 13-15) less ``R^T W``; V_a, α_t, β_t follow from it exactly as
    :func:`turbenv.dynamics.frames.air_data` computes them (a test checks the two agree along trajectories).
The implicit α̇ (Eqs. 20-22)
    The models take α̇_t and β̇_t (the rates of the aerodynamic angles) as inputs, while those rates follow
    from the forces. The forces are affine in (α̇_t, β̇_t) for the fuzzy models with premise on α only (every
    rule's function is linear in all inputs), so the models are evaluated at (0, 0), (h, 0) and (0, h) with
    ``h`` = :data:`P_RATE_STEP`; Eqs. (1)-(3) then make V̇, α̇_m, β̇_m affine in them, and so are the exact rates
    of the aerodynamic angles, ``α̇_t = (u_a ẇ_a - w_a u̇_a)/(u_a² + w_a²)``, ``β̇_t = d/dt asin(v_a/V_a)``, with
    the air velocity's rate ``d/dt(uvw) - (R^T Ẇ - ω × R^T W)``. The fixed point α̇_t = α̇_t(α̇_t, β̇_t) is a
    2×2 linear system: without wind and lateral coupling it is the paper's α̇ = f₁/(1 - Z_α̇). Its determinant
    is floored at :data:`P_MIN_DEN` (the estimator's guard of 1 - Z_α̇). For models not affine in the rates the
    solution is the secant one.
One aircraft per call, no allocation
    :func:`plant_eval_into` evaluates one aircraft into a work array made once (:func:`workspace`): the fuzzy
    models into preallocated rows (sharing rule strengths where only α̇_t, β̇_t or β differ) and the 6-DOF
    equations as scalar arithmetic. :func:`plant_eval` has its own buffers; time stepping: :mod:`turbenv.envs.plant`.
The integrating factor (Eqs. 21, 26)
    With ``damping`` the call also returns λ_α = f_α/(1 - Z_α̇) and λ_β = f_β/(1 - Y_β̇) (≤ 0, central
    differences of the models), the Lawson step's linear coefficients: they change what is integrated exactly.
Forces
    X = (C_X + ΔC_X) q̄S + T, Y = C_Y q̄S, Z = (C_Z + ΔC_Z) q̄S, L = C_l q̄Sb, M = C_m q̄Sc̄, N = C_n q̄Sb; the thrust
    acts along the body x axis through the c.g.; ΔC_X, ΔC_Z are the direct-lift increments ΔC_L, ΔC_D of the
    dlc and spoiler surfaces rotated from wind to body axes. With ``P_LATERAL = 0`` the lateral-directional
    models are not evaluated and Y = L = N = 0: a symmetric aircraft in a vertical wind then stays in
    symmetric flight (β = p = r = φ = ψ = y_e = 0 exactly). k₁ and k₂ are held at ``P_K1``, ``P_K2``.
Actuators: first-order lags with rate limits, ``δ̇ = clip((δ_cmd - δ)/τ, -rate, rate)`` (the thrust: a lag only).
"""

from __future__ import annotations

import math

import numpy as np

from turbenv.dynamics import state as s6
from turbenv.dynamics._jit import HAVE_NUMBA, maybe_njit
from turbenv.dynamics.eom import sixdof_trig
from turbenv.envs.aeropack import LAT, LON, group_pack, inline_njit, model_rows, unpack_group, work_sizes
from turbenv.envs.airdata import (
    ALPHA_T,
    BETA_T,
    CA,
    CB,
    CP,
    CS,
    CT,
    MACH,
    N_AIR,
    QBAR,
    RHO,
    SA,
    SB,
    SP,
    SS,
    ST,
    V_AIR,
    W_DOT,
    W_UP,
    air_data,
    angle_rates,
    wind_sample,
)
from turbenv.envs.alphapack import lat_coefficients, lon_coefficients

if HAVE_NUMBA:
    from numba import types
    from numba.core import cgutils
    from numba.core.extending import intrinsic

    @intrinsic
    def borrowed(typingctx, arr):  # a numba intrinsic: the typing context and the argument's type
        """A view of the array ``arr`` without its reference count (compiled code only; see below)."""
        if not isinstance(arr, types.Array):
            return None

        def codegen(context, builder, signature, args):
            view = cgutils.create_struct_proxy(arr)(context, builder, value=args[0])
            view.meminfo = cgutils.get_null_value(view.meminfo.type)
            view.parent = cgutils.get_null_value(view.parent.type)
            return view._getvalue()

        return arr(arr), codegen
else:  # pragma: no cover - the pure-numpy path

    def borrowed(arr: np.ndarray) -> np.ndarray:
        """The array itself (reference counts are numba's)."""
        return arr


BORROWING = """Numba counts the references of every array it passes, views and extracts from tuples, with an
atomic increment and decrement each time; for the plant's small arrays those atomics were measured at three
quarters of an evaluation's time (``perf``: ``lock incq`` / ``lock decq`` in ``NRT_incref`` / ``NRT_decref``).
The compiled entry points therefore hand their array arguments down as :func:`borrowed` views, whose null
reference count makes every count below them a no-op. Only arguments (and buffers of the caller) are borrowed,
never arrays allocated in the borrowing function: arguments outlive the call."""

# augmented state: 12 rigid-body states, then the actuators
ELEV, AIL, DLC, SPOILER, THRUST = range(12, 17)
N_AUG = 17
N_ACT = 5
CMD_THRUST = THRUST - ELEV  # commands: one per actuator, in the same order (the thrust's is its target, N)
ACTUATOR_NAMES: tuple[str, ...] = ("elevator_rad", "aileron_rad", "dlc", "spoiler", "thrust_n")

# parameter vector
(P_MASS, P_IXX, P_IYY, P_IZZ, P_IXZ, P_G, P_S, P_B, P_C, P_LATERAL, P_RATE_STEP, P_MIN_DEN, P_RUDDER, P_K1, P_K2,
 P_DLC_CL, P_DLC_CD, P_SPOILER_CL, P_SPOILER_CD, P_ATM_H0, P_ATM_DH, P_DIFF_STEP) = range(22)
P_TAU = 22  # 5 actuator time constants, s
P_RATE = 27  # 5 actuator rate limits, unit/s (inf: none)
P_FUSED = 32  # 1: evaluate the groups of models that have one from their flat buffers (turbenv.envs.alphapack)
N_PARAMS = 33

# auxiliary outputs
AUX_NAMES: tuple[str, ...] = (
    "V_a", "alpha_t", "beta_t", "nx", "ny", "nz", "qbar", "mach", "rho", "alpha_dot_t", "beta_dot_t",
    "wind_up", "wind_up_dot", "lam_alpha", "lam_beta",
)
N_AUX = len(AUX_NAMES)
(A_VA, A_ALPHA_T, A_BETA_T, A_NX, A_NY, A_NZ, A_QBAR, A_MACH, A_RHO, A_ALPHA_DOT, A_BETA_DOT, A_WIND, A_WIND_DOT,
 A_LAM_A, A_LAM_B) = range(N_AUX)


# rows of the work array (see workspace): the model inputs and outputs, the air data, the coefficient rows, the
# forces and moments and the rigid-body rates of the rate rows; the integrator's stages, derivative, start, stage
# points and a spare derivative (turbenv.envs.plant); then model_rows' work rows
WK_LON, WK_LAT, WK_OUT, WK_AIR, WK_COEF, WK_FORCE, WK_RIG = 0, 1, 2, 3, 4, 11, 14
WK_STAGES, WK_F, WK_START, WK_POINT, WK_NEXT, WK_DX, WK_SPARE, WK_MODEL = 17, 21, 22, 23, 24, 25, 26, 28
"""WK_SPARE, WK_SPARE + 1: rows free for the callers of plant_eval_into (turbenv.envs.stepper)."""


@maybe_njit
def workspace(ints: np.ndarray) -> np.ndarray:
    """The work array of :func:`plant_eval_into` and the plant's stepping for the packed models ``ints``
    (allocate once per caller, reuse)."""
    width, rows = work_sizes(ints)
    return np.zeros((WK_MODEL + rows, max(width, N_AUG, N_AIR)))


@inline_njit
def _lon_inputs(air: np.ndarray, x: np.ndarray, prm: np.ndarray, work: np.ndarray) -> np.ndarray:
    """The longitudinal models' raw inputs (α_t, α̇_t = 0, q, k₁, β_t, δ_e, M, p, q̄) in the work array."""
    lon = work[WK_LON, :9]
    lon[0], lon[1], lon[2], lon[3] = air[ALPHA_T], 0.0, x[s6.Q], prm[P_K1]
    lon[4], lon[5], lon[6], lon[7], lon[8] = air[BETA_T], x[ELEV], air[MACH], x[s6.P], air[QBAR]
    return lon


@inline_njit
def _coefficients(air: np.ndarray, x: np.ndarray, prm: np.ndarray, floats: np.ndarray, ints: np.ndarray,
                  lateral: bool, damping: bool, work: np.ndarray, coef: np.ndarray) -> None:
    """C_X, C_Y, C_Z, C_l, C_m, C_n (columns of ``coef``) at the rows the solve and λ need.

    Row 0: α̇_t = β̇_t = 0; row 1: α̇_t = h; row 2: β̇_t = h; with ``damping`` rows 3, 4: C_X, C_Z at α_t ± δ and
    rows 5, 6: C_Y at β_t ± δ (rates 0; the other entries of these rows are not used and not computed). Without
    ``lateral`` the lateral columns are 0. With ``P_FUSED`` a group of models of the estimator's class is
    evaluated from its flat buffer (:mod:`turbenv.envs.alphapack`), otherwise by the generic rows
    (:func:`_group_rows`); β̇_t is not an input of the longitudinal models, so their row 2 is row 0.
    """
    hd, dd = prm[P_RATE_STEP], prm[P_DIFF_STEP]
    scratch = work[WK_MODEL:]
    fused = prm[P_FUSED] != 0.0
    lon = _lon_inputs(air, x, prm, work)
    pk = group_pack(floats, ints, LON)
    if fused and pk.shape[0] > 0:
        lon_coefficients(pk, lon, hd, dd, damping, scratch, coef)
    else:
        _group_rows(floats, ints, LON, lon, hd, dd, damping, work, coef)
    if not lateral:
        for r in range(3):
            coef[r, 1] = coef[r, 3] = coef[r, 5] = 0.0
        return
    lat = work[WK_LAT, :11]  # alpha beta phi p r k2 ail rud mach alpha_dot beta_dot
    lat[0], lat[1], lat[2], lat[3], lat[4], lat[5] = air[ALPHA_T], air[BETA_T], x[s6.PHI], x[s6.P], x[s6.R], prm[P_K2]
    lat[6], lat[7], lat[8], lat[9], lat[10] = x[AIL], prm[P_RUDDER], air[MACH], 0.0, 0.0
    pk = group_pack(floats, ints, LAT)
    if fused and pk.shape[0] > 0:
        lat_coefficients(pk, lat, hd, dd, damping, scratch, coef)
    else:
        _group_rows(floats, ints, LAT, lat, hd, dd, damping, work, coef)


@maybe_njit
def _group_rows(floats: np.ndarray, ints: np.ndarray, group: int, inputs: np.ndarray, hd: float, dd: float,
                damping: bool, work: np.ndarray, coef: np.ndarray) -> None:
    """The columns of one group (:data:`~turbenv.envs.aeropack.LON`: C_X, C_Z, C_m; ``LAT``: C_Y, C_l, C_n) of
    :func:`_coefficients` by the generic row evaluation (any premise): the fallback of
    :mod:`turbenv.envs.alphapack` and its test oracle. Each model is evaluated at row 0 and the other rows varied
    from it (:func:`~turbenv.envs.aeropack.model_rows`)."""
    models, shared = unpack_group(floats, ints, group)
    out, scratch = work[WK_OUT], work[WK_MODEL:]
    if group == LON:  # static model indices: a runtime index of the tuple copies it
        for_damping = (inputs[0] + dd, inputs[0] - dd) if damping else (0.0, 0.0)  # C_X, C_Z at α_t ± δ
        _lon_model(models[0], shared[0], 0, inputs, hd, damping, for_damping, scratch, out, coef)
        _lon_model(models[1], shared[1], 2, inputs, hd, damping, for_damping, scratch, out, coef)
        _lon_model(models[2], shared[2], 4, inputs, hd, False, for_damping, scratch, out, coef)
    else:
        _lat_model(models[0], shared[0], 1, inputs, hd, dd, damping, scratch, out, coef)
        _lat_model(models[1], shared[1], 3, inputs, hd, dd, False, scratch, out, coef)
        _lat_model(models[2], shared[2], 5, inputs, hd, dd, False, scratch, out, coef)


@maybe_njit
def _lon_model(model: tuple, shared: bool, col: int, lon: np.ndarray, hd: float, damping: bool,
               alphas: tuple[float, float], scratch: np.ndarray, out: np.ndarray, coef: np.ndarray) -> None:
    """Column ``col`` of :func:`_coefficients` for a longitudinal model: rows 0-2, and 3-4 (α_t = ``alphas``) with
    ``damping``."""
    n = 3 if damping else 1
    model_rows(model, lon, shared, (1, 0, 0), (hd, alphas[0], alphas[1]), n, scratch, out)
    coef[0, col], coef[1, col], coef[2, col] = out[0], out[1], out[0]
    if damping:
        coef[3, col], coef[4, col] = out[2], out[3]


@maybe_njit
def _lat_model(model: tuple, shared: bool, col: int, lat: np.ndarray, hd: float, dd: float, damping: bool,
               scratch: np.ndarray, out: np.ndarray, coef: np.ndarray) -> None:
    """Column ``col`` of :func:`_coefficients` for a lateral model: rows 0-2, and 5-6 (β_t ± δ) with ``damping``."""
    n = 3 if damping else 2
    model_rows(model, lat, shared, (9, 10, 1), (hd, hd, lat[1] + dd), n, scratch, out)
    coef[0, col], coef[1, col], coef[2, col] = out[0], out[1], out[2]
    if damping:
        coef[5, col] = out[3]
        model_rows(model, lat, True, (1, 0, 0), (lat[1] - dd, 0.0, 0.0), 1, scratch, out)
        coef[6, col] = out[1]


@maybe_njit
def _finish(x: np.ndarray, cmd: np.ndarray, air: np.ndarray, coef: np.ndarray, forces: np.ndarray,
            rig: np.ndarray, prm: np.ndarray, lateral: bool, damping: bool, dx: np.ndarray, aux: np.ndarray) -> None:
    """dx/dt and aux of one aircraft from its coefficient rows, forces and rigid-body rates (Eqs. 20-22, 26-27)."""
    hd, dd = prm[P_RATE_STEP], prm[P_DIFF_STEP]
    # the consistent aerodynamic-angle rates: (a, b) = g0 + G (a, b) / h
    g0a, g0b = angle_rates(x, rig[0], air)
    g1a, g1b = angle_rates(x, rig[1], air)
    g2a, g2b = angle_rates(x, rig[2], air) if lateral else (g0a, g0b)
    m11, m12 = 1.0 - (g1a - g0a) / hd, -(g2a - g0a) / hd
    m21, m22 = -(g1b - g0b) / hd, 1.0 - (g2b - g0b) / hd
    det = max(m11 * m22 - m12 * m21, prm[P_MIN_DEN])
    a = (g0a * m22 - m12 * g0b) / det
    b = (m11 * g0b - m21 * g0a) / det
    ka, kb = a / hd, b / hd
    for c in range(12):
        dx[c] = rig[0, c] + (rig[1, c] - rig[0, c]) * ka
        if lateral:
            dx[c] += (rig[2, c] - rig[0, c]) * kb
    for k in range(N_ACT):
        rate = (cmd[k] - x[12 + k]) / prm[P_TAU + k]
        dx[12 + k] = min(max(rate, -prm[P_RATE + k]), prm[P_RATE + k])

    wg = prm[P_MASS] * prm[P_G]
    aux[A_VA], aux[A_ALPHA_T], aux[A_BETA_T] = air[V_AIR], air[ALPHA_T], air[BETA_T]
    for j in range(3):  # load factors of the consistent forces, positive forward, right, up
        total = forces[0, j] + (forces[1, j] - forces[0, j]) * ka
        if lateral:
            total += (forces[2, j] - forces[0, j]) * kb
        aux[A_NX + j] = (-total if j == 2 else total) / wg
    aux[A_QBAR], aux[A_MACH], aux[A_RHO] = air[QBAR], air[MACH], air[RHO]
    aux[A_ALPHA_DOT], aux[A_BETA_DOT], aux[A_WIND], aux[A_WIND_DOT] = a, b, air[W_UP], air[W_DOT]
    if damping:  # Eqs. (21)-(22) and (26)-(27), as the estimator's damping_coefficients
        kq = air[QBAR] * prm[P_S] / (prm[P_MASS] * x[s6.V])
        sa, ca, cb = air[SA], air[CA], air[CB]
        cxa, cza = (coef[3, 0] - coef[4, 0]) / (2 * dd), (coef[3, 2] - coef[4, 2]) / (2 * dd)
        cxad, czad = (coef[1, 0] - coef[0, 0]) / hd, (coef[1, 2] - coef[0, 2]) / hd
        f_alpha = kq * (cza * ca - cxa * sa) / cb
        z_adot = kq * (-cxad * sa + czad * ca) / cb
        aux[A_LAM_A] = min(f_alpha / max(1.0 - z_adot, prm[P_MIN_DEN]), 0.0)
        aux[A_LAM_B] = 0.0
        if lateral:
            f_beta = kq * (coef[5, 1] - coef[6, 1]) / (2 * dd) * cb
            y_bdot = kq * (coef[2, 1] - coef[0, 1]) / hd * cb
            aux[A_LAM_B] = min(f_beta / max(1.0 - y_bdot, prm[P_MIN_DEN]), 0.0)
    else:
        aux[A_LAM_A] = aux[A_LAM_B] = 0.0


@inline_njit
def _forces_and_rates(x: np.ndarray, air: np.ndarray, prm: np.ndarray, lateral: bool, work: np.ndarray) -> None:
    """Forces and moments of the coefficient rows (with the direct-lift increments and the thrust) and the
    6-DOF rates of each rate row (Eqs. 1-12, :func:`turbenv.dynamics.eom.sixdof_trig`), into the work array."""
    coef, frc, rig = work[WK_COEF:WK_FORCE], work[WK_FORCE:WK_RIG], work[WK_RIG:WK_MODEL]
    alpha_t = air[ALPHA_T]
    qs = air[QBAR] * prm[P_S]
    dcl = prm[P_DLC_CL] * x[DLC] - prm[P_SPOILER_CL] * x[SPOILER]
    dcd = prm[P_DLC_CD] * abs(x[DLC]) + prm[P_SPOILER_CD] * x[SPOILER]
    dcx = dcl * math.sin(alpha_t) - dcd * math.cos(alpha_t)
    dcz = -dcl * math.cos(alpha_t) - dcd * math.sin(alpha_t)
    for r in range(3 if lateral else 2):  # without lateral models, β̇_t = h changes no force
        c, f = coef[r], frc[r]
        f[0] = (c[0] + dcx) * qs + x[THRUST]
        f[1] = c[1] * qs
        f[2] = (c[2] + dcz) * qs
        f[3] = c[3] * qs * prm[P_B]
        f[4] = c[4] * qs * prm[P_C]
        f[5] = c[5] * qs * prm[P_B]
        g = rig[r]
        g[0], g[1], g[2], g[3], g[4], g[5], g[6], g[7], g[8], g[9], g[10], g[11] = sixdof_trig(
            x[s6.V], air[SA], air[CA], air[SB], air[CB], x[s6.P], x[s6.Q], x[s6.R], air[ST], air[CT], air[SP], air[CP],
            air[SS], air[CS], f[0], f[1], f[2], f[3], f[4], f[5], prm[P_MASS], prm[P_IXX], prm[P_IYY], prm[P_IZZ],
            prm[P_IXZ], prm[P_G])


@maybe_njit
def plant_eval_into(t: float, x: np.ndarray, cmd: np.ndarray, prm: np.ndarray, wind: np.ndarray, wind_t0: float,
                    wind_dt: float, wind_gain: float, atm: np.ndarray, floats: np.ndarray, ints: np.ndarray,
                    damping: bool, work: np.ndarray, dx: np.ndarray, aux: np.ndarray) -> None:
    """dx/dt (17,) of one aircraft's augmented state ``x`` under commands ``cmd`` (5,) into ``dx``, its aux outputs
    (:data:`AUX_NAMES`; λ only with ``damping``) into ``aux``, in the wind of cubic pieces ``wind`` times
    ``wind_gain``.

    Allocation-free: ``floats, ints`` are the packed models (:func:`~turbenv.envs.aeropack.pack_models`),
    ``work`` is :func:`workspace`'s array. The 6-DOF right-hand side is :func:`turbenv.dynamics.eom.sixdof_trig`,
    at the rate rows (α̇_t = β̇_t = 0; α̇_t = h; β̇_t = h with the lateral models). Raises ZeroDivisionError at a
    zero airspeed.
    """
    lateral = prm[P_LATERAL] != 0.0
    air, coef = work[WK_AIR], work[WK_COEF:WK_FORCE]
    air_data(t, x, prm[P_ATM_H0], prm[P_ATM_DH], wind, wind_t0, wind_dt, wind_gain, atm, air)
    _coefficients(air, x, prm, floats, ints, lateral, damping, work, coef)
    _forces_and_rates(x, air, prm, lateral, work)
    _finish(x, cmd, air, coef, work[WK_FORCE:WK_RIG], work[WK_RIG:WK_MODEL], prm, lateral, damping, dx, aux)


@maybe_njit
def plant_eval(t: float, x: np.ndarray, cmd: np.ndarray, prm: np.ndarray, wind: np.ndarray, wind_t0: float,
               wind_dt: float, wind_gain: float, atm: np.ndarray, floats: np.ndarray, ints: np.ndarray, damping: bool,
               work: np.ndarray, aux: np.ndarray) -> np.ndarray:
    """Time derivative (17,) of one aircraft's augmented state ``x`` under commands ``cmd`` (5,).

    :func:`plant_eval_into` on the packed models, with the caller's :func:`workspace` ``work``; the aux outputs
    are written into ``aux`` (length :data:`N_AUX`).
    """
    dx = np.empty(N_AUG)
    plant_eval_into(t, borrowed(x), borrowed(cmd), borrowed(prm), borrowed(wind), wind_t0, wind_dt, wind_gain,
                    borrowed(atm), borrowed(floats), borrowed(ints), damping, borrowed(work), borrowed(dx),
                    borrowed(aux))
    return dx


@maybe_njit
def wind_ahead(t: float, taus: np.ndarray, wind: np.ndarray, wind_t0: float, wind_dt: float,
               wind_gain: float) -> np.ndarray:
    """The vertical wind at ``t + taus`` (the observation's preview), m/s, as :func:`wind_sample` reads it."""
    out = np.empty(taus.shape[0])
    for j in range(taus.shape[0]):
        out[j] = wind_gain * wind_sample(t + taus[j], wind, wind_t0, wind_dt)[0]
    return out
