"""Air data of the env's plant: the wind of a cubic track, the tabulated atmosphere, the air-relative velocity
and angles (Eqs. 13-17), and the exact rates of the aerodynamic angles (Eqs. 1-3, 13-15).

Compiled scalar arithmetic on one aircraft, called by :func:`turbenv.envs.kernel.plant_eval_into` once per
evaluation; :func:`air_data` writes its results into the row ``air`` of the plant's work array (indices
:data:`W_UP` ... :data:`CS`), with the sines and cosines of the state's angles computed once.
"""

from __future__ import annotations

import math

import numpy as np

from turbenv.dynamics import state as s6
from turbenv.dynamics._jit import maybe_njit


@maybe_njit
def wind_sample(t: float, table: np.ndarray, t0: float, dt: float) -> tuple[float, float]:
    """Vertical wind (positive up) and its rate at ``t`` from cubic pieces ``table[i] = (c3, c2, c1, c0)``.

    Piece i covers ``[t0 + i dt, t0 + (i + 1) dt]``; outside the covered span the end values are held.
    """
    n = table.shape[0]
    s = (t - t0) / dt
    if not s > 0.0:
        return table[0, 3], 0.0
    if s >= n:
        c = table[n - 1]
        return ((c[0] * dt + c[1]) * dt + c[2]) * dt + c[3], 0.0
    i = int(s)
    c = table[i]
    u = t - (t0 + i * dt)
    return ((c[0] * u + c[1]) * u + c[2]) * u + c[3], (3.0 * c[0] * u + 2.0 * c[1]) * u + c[2]


@maybe_njit
def atmosphere(h: float, table: np.ndarray, h0: float, dh: float) -> tuple[float, float]:
    """Density and speed of sound at altitude ``h`` by linear interpolation of ``table[k] = (rho, a)``.

    Held at the ends of the table; a NaN altitude reads the first row (the NaN reaches the outputs through the
    state anyway, and the index must stay valid).
    """
    s = (h - h0) / dh
    if not s > 0.0:
        s = 0.0
    s = min(s, table.shape[0] - 1.000001)
    k = int(s)
    f = s - k
    return table[k, 0] + f * (table[k + 1, 0] - table[k, 0]), table[k, 1] + f * (table[k + 1, 1] - table[k, 1])


@maybe_njit
def angle_rates(x: np.ndarray, dx: np.ndarray, air: np.ndarray) -> tuple[float, float]:
    """α̇_t and β̇_t for the rigid-body rates ``dx`` (Eqs. 1-3, 13-15), given the air data ``air`` (the body
    wind's rate, the air velocity, the sines and cosines of the state's angles)."""
    V = x[s6.V]
    sa, ca, sb, cb = air[SA], air[CA], air[SB], air[CB]
    ua, va, wa, ddx, ddy, ddz = air[UA], air[VA], air[WA], air[DDX], air[DDY], air[DDZ]
    dV, da, db = dx[0], dx[1], dx[2]
    du = dV * cb * ca - V * sb * ca * db - V * cb * sa * da - ddx
    dv = dV * sb + V * cb * db - ddy
    dw = dV * cb * sa - V * sb * sa * db + V * cb * ca * da - ddz
    uw2 = ua * ua + wa * wa
    va2 = uw2 + va * va
    dva = (ua * du + va * dv + wa * dw) / math.sqrt(va2)
    return (ua * dw - wa * du) / uw2, (math.sqrt(va2) * dv - va * dva) / (math.sqrt(va2) * math.sqrt(uw2))


# air data of plant_eval_into, then the sines and cosines of the state's angles α_m, β_m, θ, φ, ψ
(W_UP, W_DOT, DDX, DDY, DDZ, UA, VA, WA, V_AIR, ALPHA_T, BETA_T, RHO, QBAR, MACH, SA, CA, SB, CB, ST, CT, SP, CP,
 SS, CS) = range(24)
N_AIR = 24


@maybe_njit
def air_data(t: float, x: np.ndarray, atm_h0: float, atm_dh: float, wind: np.ndarray, wind_t0: float, wind_dt: float,
              wind_gain: float, atm: np.ndarray, air: np.ndarray) -> None:
    """The wind (``wind_gain`` times the track's), its body-axis rate and the air data of one aircraft into
    ``air`` (Eqs. 13-17), with the sines and cosines of the angles (computed once per evaluation)."""
    V, al, be, p, q, r, th, ph = x[s6.V], x[s6.ALPHA], x[s6.BETA], x[s6.P], x[s6.Q], x[s6.R], x[s6.THETA], x[s6.PHI]
    sa, ca, sb, cb = math.sin(al), math.cos(al), math.sin(be), math.cos(be)
    st, ct, sp, cp = math.sin(th), math.cos(th), math.sin(ph), math.cos(ph)
    air[SA], air[CA], air[SB], air[CB], air[ST], air[CT], air[SP], air[CP] = sa, ca, sb, cb, st, ct, sp, cp
    air[SS], air[CS] = math.sin(x[s6.PSI]), math.cos(x[s6.PSI])
    w_up, w_up_dot = wind_sample(t, wind, wind_t0, wind_dt)
    w_up, w_up_dot = wind_gain * w_up, wind_gain * w_up_dot
    # Eqs. (16)-(17): R^T W with W = (0, 0, -w_up) north-east-down (R: the matrix of Eqs. 10-12)
    wbx, wby, wbz = st * w_up, -sp * ct * w_up, -cp * ct * w_up
    rbx, rby, rbz = st * w_up_dot, -sp * ct * w_up_dot, -cp * ct * w_up_dot
    air[DDX], air[DDY], air[DDZ] = rbx - (q * wbz - r * wby), rby - (r * wbx - p * wbz), rbz - (p * wby - q * wbx)
    ua = V * cb * ca - wbx  # Eqs. (13)-(15) less the wind
    va = V * sb - wby
    wa = V * cb * sa - wbz
    v_air = math.sqrt(ua * ua + va * va + wa * wa)
    air[ALPHA_T], air[BETA_T] = math.atan2(wa, ua), math.asin(min(max(va / v_air, -1.0), 1.0))
    rho, sound = atmosphere(-x[s6.ZE], atm, atm_h0, atm_dh)
    air[W_UP], air[W_DOT], air[UA], air[VA], air[WA], air[V_AIR] = w_up, w_up_dot, ua, va, wa, v_air
    air[RHO], air[QBAR], air[MACH] = rho, 0.5 * rho * v_air * v_air, v_air / sound
