"""The flight on the base clock, step by step of the reconstruction (method.md steps 1-3).

Each function is one step of :func:`turbenv.estimate.reconstruct.reconstruct`: the air data, the body rates
and the gyros' biases, the specific force, the horizontal channel (ground velocity and horizontal wind), the
angles of motion, and the moments of Eqs. (4)-(6).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from turbenv import atmosphere as atm
from turbenv.aircraft.model import Aircraft
from turbenv.dynamics.frames import angles_from_velocity, earth_to_body_vec
from turbenv.estimate.bias import BiasResult, horizontal_channel, weighted_mean_with_sigma
from turbenv.estimate.filters import low_pass_tau
from turbenv.estimate.kinematics import body_moments, euler_to_body_rates, moment_coefficients
from turbenv.estimate.timebase import Smoothed, smooth_channel
from turbenv.fdr.record import FdrRecord
from turbenv.units import G0

EARTH_RADIUS = 6356766.0

Splines = dict[str, Smoothed]


@dataclass(frozen=True)
class AirData:
    """Attitude, altitude and air data on the base clock (SI, rad); ``gravity`` is the local g of the record's
    mean altitude, used by every step."""

    theta: np.ndarray
    phi: np.ndarray
    psi: np.ndarray
    alt: np.ndarray
    rho: np.ndarray
    va: np.ndarray
    mach: np.ndarray
    qbar: np.ndarray
    mass: np.ndarray
    gravity: float


def _airspeed(sm: Splines, t: np.ndarray, alt: np.ndarray, dT: np.ndarray) -> np.ndarray:
    if "tas" in sm:
        return sm["tas"](t)
    if "mach" in sm:
        return atm.mach_to_tas(sm["mach"](t), alt, dT)
    return atm.cas_to_tas(sm["cas"](t), alt, dT)


def air_data(sm: Splines, t: np.ndarray, aircraft: Aircraft, notes: list[str]) -> AirData:
    """Attitudes, altitude, true airspeed, Mach, dynamic pressure and mass from the smoothed channels (ISA with
    the recorded temperature's deviation; the aircraft file's mass without a gross-weight channel)."""
    alt = sm["alt"](t)
    sat = sm["sat"](t) if "sat" in sm else atm.isa(alt).T
    dT = sat - atm.isa(alt).T
    if "sat" not in sm:
        notes.append("no sat_c channel: ISA temperature assumed")
    air = atm.isa(alt, dT)
    va = _airspeed(sm, t, alt, dT)
    mass = sm["gw"](t) if "gw" in sm else np.full_like(t, aircraft.mass_kg)
    gravity = float(G0 * (EARTH_RADIUS / (EARTH_RADIUS + np.mean(alt))) ** 2)
    return AirData(sm["pitch"](t), sm["roll"](t), sm["heading"](t), alt, air.rho, va, va / air.a,
                   0.5 * air.rho * va * va, mass, gravity)


def body_rates(record: FdrRecord, sm: Splines, t: np.ndarray, ad: AirData, biases: BiasResult
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """(p, q, r, gyros): the rates from the Euler-angle rates (inverse of Eqs. 7-9), the ones that reproduce the
    recorded attitudes when integrated, so kinematics and integration use them; and the recorded gyros, their
    biases against those rates into ``biases``, for the identification (their 8 Hz bandwidth helps there)."""
    p, q, r = euler_to_body_rates(ad.theta, ad.phi, sm["pitch"](t, 1), sm["roll"](t, 1), sm["heading"](t, 1))
    gyro: dict[str, np.ndarray] = {}
    for name, euler_rate in (("p", p), ("q", q), ("r", r)):
        if name in sm:
            ch = record[name]
            diff = ch.values - np.interp(ch.time_s, t, euler_rate)
            m, s = weighted_mean_with_sigma(diff, np.ones_like(diff), 1.0 / ch.rate_hz)
            biases.values[f"{name}_bias"], biases.sigma[f"{name}_bias"] = m, s
            gyro[name] = smooth_channel(ch, lam=0.0)(t) - m
    return p, q, r, gyro


def specific_force(sm: Splines, t: np.ndarray, ad: AirData, notes: list[str]
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(n_x, n_y, n_z), g, body axes: the accelerometers, n_x from sinθ + dV/dt / g and n_y = 0 where missing."""
    nz = sm["nz"](t)
    if "nx" in sm:
        nx = sm["nx"](t)
    else:
        nx = np.sin(ad.theta) + np.gradient(ad.va, t) / G0
        notes.append("no nx_g channel: longitudinal load factor taken as sinθ + dV/dt / g")
    if "ny" in sm:
        ny = sm["ny"](t)
    else:
        ny = np.zeros_like(t)
        notes.append("no ny_g channel: coordinated flight assumed (n_y = 0)")
    return nx, ny, nz


def horizontal(record: FdrRecord, sm: Splines, t: np.ndarray, dt: float, smooth_s: float, f_body: np.ndarray,
               ad: AirData, v_air_e: np.ndarray, biases: BiasResult, notes: list[str]
               ) -> tuple[np.ndarray, np.ndarray]:
    """Ground velocity and horizontal wind (north, east) on the base clock, from the ground speed and track (with
    the horizontal accelerometers' biases into ``biases``), else from a recorded wind, else no wind."""
    if "gs" in sm:
        gs_ch = record["gs"]
        track_s = sm["heading"](gs_ch.time_s) + (sm["drift"](gs_ch.time_s) if "drift" in sm else 0.0)
        if "drift" not in sm:
            notes.append("no drift_deg channel: track taken as heading")
        vg_samples = gs_ch.values[:, None] * np.column_stack([np.cos(track_s), np.sin(track_s)])
        if "nx" in sm and "ny" in sm:
            hv, hs = horizontal_channel(t, f_body, ad.theta, ad.phi, ad.psi, gs_ch.time_s, vg_samples, 0.5)
            biases.values.update(hv)
            biases.sigma.update(hs)
        track = sm["heading"](t) + (sm["drift"](t) if "drift" in sm else 0.0)
        vg_ne = sm["gs"](t)[:, None] * np.column_stack([np.cos(track), np.sin(track)])
        wind_ne = low_pass_tau(vg_ne - v_air_e[:, :2], dt, smooth_s)
    elif "wind_spd" in sm and "wind_dir" in sm:
        frm = sm["wind_dir"](t)  # direction the wind blows FROM
        wind_ne = -sm["wind_spd"](t)[:, None] * np.column_stack([np.cos(frm), np.sin(frm)])
        vg_ne = v_air_e[:, :2] + wind_ne
        notes.append("no gs_kt channel: ground velocity from the recorded wind and the air velocity")
    else:
        wind_ne = np.zeros((t.size, 2))
        vg_ne = v_air_e[:, :2]
        notes.append("no ground speed and no wind channels: horizontal wind assumed zero")
    return vg_ne, wind_ne


def motion_angles(vg_ne: np.ndarray, hdot: np.ndarray, wind_ne: np.ndarray, ad: AirData) -> dict[str, np.ndarray]:
    """The angles of the ground velocity (the motion: ``V_g``, ``alpha_m_kin``, ``beta_m_kin``) and of the air
    velocity without vertical wind (``alpha_nowind``, ``beta_air``)."""
    v_e = np.column_stack([vg_ne, -hdot])
    vg, alpha_kin, beta_kin = angles_from_velocity(earth_to_body_vec(v_e, ad.theta, ad.phi, ad.psi))
    w_ned = np.column_stack([wind_ne, np.zeros_like(hdot)])
    _, alpha_nowind, beta_air = angles_from_velocity(earth_to_body_vec(v_e - w_ned, ad.theta, ad.phi, ad.psi))
    return {"V_g": vg, "alpha_m_kin": alpha_kin, "beta_m_kin": beta_kin, "alpha_nowind": alpha_nowind,
            "beta_air": beta_air}


def moments(aircraft: Aircraft, t: np.ndarray, p: np.ndarray, q: np.ndarray, r: np.ndarray,
            raw: Splines, gyro: dict[str, np.ndarray], sm: Splines, biases: BiasResult,
            qbar: np.ndarray, thrust: np.ndarray) -> dict[str, np.ndarray]:
    """The moments of the integration (``L_dyn`` ...), the identification's rates and moment coefficients
    (``p_raw`` ..., ``Cl_raw`` ...) and the reported moments (``L_rep`` ...; terms of Eqs. 4-6)."""

    def lmn(p: np.ndarray, q: np.ndarray, r: np.ndarray,
            rates: tuple[np.ndarray, ...] | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """L, M, N from the body rates and their rates (by differences unless given): the terms of Eqs. (4)-(6)."""
        pd_, qd_, rd_ = rates if rates is not None else (np.gradient(p, t), np.gradient(q, t), np.gradient(r, t))
        return body_moments(aircraft, p, q, r, pd_, qd_, rd_)

    # the reconstructed moments (and the integration) use the smoothed kinematic rates; the identification needs
    # unattenuated ones (*_raw): from the interpolating attitude splines (the fuzzy fit filters them alike)
    L_dyn, M_dyn, N_dyn = lmn(p, q, r)
    p_i, q_i, r_i = euler_to_body_rates(raw["pitch"](t), raw["roll"](t), raw["pitch"](t, 1), raw["roll"](t, 1),
                                        raw["heading"](t, 1))
    p_i, q_i, r_i = gyro.get("p", p_i), gyro.get("q", q_i), gyro.get("r", r_i)
    # the identification's moment coefficients: the same rates, their rates from splines (central differences would
    # attenuate the target against the regressors near the identification's cutoff)
    Cl_i, Cm_i, Cn_i = moment_coefficients(p_i, q_i, r_i, t, qbar, aircraft)
    # the reported coefficients Cl, Cm, Cn (method.md step 3): aerodynamic moments about the c.g., as JSBSim
    # reports them -- the engines' moment r_T x (T, 0, 0) removed where the aircraft file gives the thrust point
    # -- from the recorded gyros where there are any (GCV-smoothed 8 Hz rates differentiated once beat a 4 Hz
    # attitude differentiated twice). The integration keeps L_dyn, M_dyn, N_dyn (the rates that reproduce the
    # attitudes) and the identification the *_raw columns: the env's thrust acts through the c.g., so the
    # identified C_m carries the engines' moment.
    L_rep, M_rep, N_rep = L_dyn, M_dyn, N_dyn
    if gyro:
        kin = {"p": p, "q": q, "r": r}
        rep = [sm[k](t) - biases.values[f"{k}_bias"] if k in gyro else kin[k] for k in "pqr"]
        rep_dot = [sm[k](t, 1) if k in gyro else np.gradient(kin[k], t) for k in "pqr"]
        L_rep, M_rep, N_rep = lmn(*rep, rates=tuple(rep_dot))
    arm = aircraft.thrust_point_m
    if arm is not None:
        M_rep, N_rep = M_rep - arm[2] * thrust, N_rep + arm[1] * thrust
    return {"L_dyn": L_dyn, "M_dyn": M_dyn, "N_dyn": N_dyn, "p_raw": p_i, "q_raw": q_i, "r_raw": r_i,
            "Cl_raw": Cl_i, "Cm_raw": Cm_i, "Cn_raw": Cn_i, "L_rep": L_rep, "M_rep": M_rep, "N_rep": N_rep}
