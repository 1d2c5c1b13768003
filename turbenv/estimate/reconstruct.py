"""Steps 1-4 of the method: time base, bias analysis, flight-path reconstruction, coefficients, thrust.

:func:`reconstruct` turns an :class:`~turbenv.fdr.FdrRecord` and an :class:`~turbenv.aircraft.Aircraft` into a
:class:`Reconstruction`: a DataFrame on the base clock with every quantity the later steps need (SI, angles
in rad), the estimated biases with their uncertainty, and notes on what was assumed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from turbenv.aero.thrust import ThrustModel, calibrate_scale
from turbenv.aircraft.model import Aircraft
from turbenv.dynamics.frames import body_to_earth
from turbenv.errors import InputError
from turbenv.estimate.bias import BiasResult, calm_air_warning, vertical_channel
from turbenv.estimate.calm import CalmChoice, choose_level
from turbenv.estimate.flightpath import (
    AirData,
    air_data,
    body_rates,
    horizontal,
    moments,
    motion_angles,
    specific_force,
)
from turbenv.estimate.kinematics import reduced_frequency
from turbenv.estimate.liftprior import lift_prior_bias
from turbenv.estimate.timebase import Smoothed, smooth_channel
from turbenv.fdr.record import FdrRecord
from turbenv.units import G0

MIN_RECORD_S = 10.0
"""Shortest record the reconstruction takes: the calm-air weights of the vane bias are 10-s local variances
(:func:`~turbenv.estimate.bias.calm_weights`), and a shorter record holds no calm stretch to judge by."""
MIN_VANE_SAMPLES = 20
"""Fewest vane samples: a slow vane's instants are the identification's rows, and its regularisation is chosen by
5-fold cross-validation on the three quarters of them left after the time-blocked hold-out."""


@dataclass
class ReconstructionConfig:
    """Settings of the reconstruction (defaults are what the validation used).

    Attributes
    ----------
    drift_knot_s, drift_sigma_g
        Knot spacing and prior σ of the slowly varying normal-acceleration correction (bias analysis).
    alt_sigma_m
        Floor of the altitude noise σ used to weight the altitude residuals.
    nz_scale_factor
        Also estimate a normal-accelerometer scale factor.
    estimate_vane_bias
        Estimate the vane bias under the zero-mean-vertical-wind-in-calm-air assumption.
    horizontal_wind_smooth_s
        Time constant of the smoothing applied to the horizontal wind from the wind triangle.
    calm_intervals
        The analyst's calm air, (start, end) s: the vane bias rests on these alone (``--calm``).
    vane_bias_deg, vane_bias_sigma_deg
        A known vane calibration (``--vane-bias``): used instead of any estimate, with this 1-σ.
    lift_prior
        Use the aircraft file's ``lift_curve`` prior when it has one.
    """

    drift_knot_s: float = 30.0
    drift_sigma_g: float = 0.01
    alt_sigma_m: float = 0.5
    nz_scale_factor: bool = False
    estimate_vane_bias: bool = True
    horizontal_wind_smooth_s: float = 10.0
    calm_intervals: tuple[tuple[float, float], ...] = ()
    vane_bias_deg: float | None = None
    vane_bias_sigma_deg: float = 0.05
    lift_prior: bool = True


@dataclass
class Reconstruction:
    """Result of steps 1-4: the reconstructed flight on the base clock.

    Attributes
    ----------
    frame
        One row per base-clock tick; columns listed in :data:`FRAME_COLUMNS` (SI, rad).
    biases
        Estimated instrument biases and their 1-σ uncertainty.
    aircraft, thrust
        The aircraft used and the calibrated thrust model.
    smoothed
        The per-channel smoothing splines (continuous in time).
    notes
        What was assumed or repaired.
    warnings
        What the user should act on (e.g. a record or window without enough calm air for the vane bias).
    """

    frame: pd.DataFrame
    biases: BiasResult
    aircraft: Aircraft
    thrust: ThrustModel
    smoothed: dict[str, Smoothed]
    record: FdrRecord
    gravity: float = G0
    notes: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    calm: CalmChoice | None = None

    @property
    def t(self) -> np.ndarray:
        return self.frame["time_s"].to_numpy()


def check_length(record: FdrRecord) -> None:
    """Raise InputError (file, column, last line) when the record is too short for the method: under
    :data:`MIN_RECORD_S` or under :data:`MIN_VANE_SAMPLES` vane samples."""
    span = float(record.time_s[-1] - record.time_s[0])
    if span < MIN_RECORD_S:
        last = max(int(ch.rows[-1]) for ch in record.channels.values() if ch.rows.size)
        raise InputError(f"the record spans {record.time_s[0]:g} to {record.time_s[-1]:g} s ({span:g} s); the "
                         f"estimator needs at least {MIN_RECORD_S:g} s", record.path, column=record.time_column,
                         row=last)
    vane = record["aoa"]
    if vane.values.size < MIN_VANE_SAMPLES:
        raise InputError(f"{vane.values.size} samples in the record; the identification needs at least "
                         f"{MIN_VANE_SAMPLES}", record.path, column=vane.column, row=int(vane.rows[-1]))


def _thrust(record: FdrRecord, aircraft: Aircraft, sm: dict[str, Smoothed], t: np.ndarray, ad: AirData,
            nx: np.ndarray, nz: np.ndarray, alpha: np.ndarray, notes: list[str]) -> tuple[ThrustModel, np.ndarray]:
    """Step 4: the thrust model from fuel flow or N1, its level calibrated on the record's quasi-steady rows
    against the nominal drag polar (:func:`turbenv.aero.thrust.calibrate_scale`), and the thrust, N."""
    mach, rho, va, phi, qbar, mass = ad.mach, ad.rho, ad.va, ad.phi, ad.qbar, ad.mass
    n1 = record.engine_channels("n1")
    ffc = record.engine_channels("ff")
    thrust_model = ThrustModel(max(aircraft.engine_count, 1), aircraft.max_thrust_n)
    if ffc:
        t_nom = thrust_model.from_fuel_flow(sum(sm[c.name](t) for c in ffc), mach)
    elif n1 and aircraft.max_thrust_n > 0:
        t_nom = thrust_model.from_n1(sum(sm[c.name](t) for c in n1) / len(n1), mach, rho)
    else:
        t_nom = np.zeros_like(t)
        notes.append("no engine channels: thrust not modelled (C_X then includes thrust)")
    quasi = (np.abs(nz - 1.0) < 0.03) & (np.abs(np.gradient(va, t)) < 0.1) & (np.abs(phi) < 0.1)
    polar = aircraft.extra.get("drag_polar", {}) if isinstance(aircraft.extra.get("drag_polar"), dict) else {}
    if np.any(t_nom > 0):
        kappa, msg = calibrate_scale(
            t_nom, nx, nz, qbar, mass, aircraft.wing_area_m2, aircraft.span_m**2 / aircraft.wing_area_m2, quasi,
            alpha, float(polar.get("cd0", 0.020)), float(polar.get("oswald", 0.80)),
        )
        thrust_model.scale = kappa
        notes.append(msg)
        thrust = kappa * t_nom
    else:
        thrust = t_nom
    return thrust_model, thrust


def reconstruct(record: FdrRecord, aircraft: Aircraft, config: ReconstructionConfig | None = None) -> Reconstruction:
    """Run steps 1-4 of the method on a record (see the module docstring); a record too short for it is an
    InputError (:func:`check_length`)."""
    cfg = config or ReconstructionConfig()
    check_length(record)
    notes: list[str] = list(record.notes)
    warned: list[str] = []
    t = record.time_s
    dt = float(np.median(np.diff(t)))
    # accelerometers are never differentiated: interpolated, not smoothed (smoothing would cut real 8 Hz loads)
    sm = {name: smooth_channel(ch, lam=0.0 if name in ("nz", "nx", "ny") else None,
                               unwrap=(name in ("heading", "wind_dir"))) for name, ch in record.channels.items()}
    # interpolating splines of the attitudes: their second derivatives give unattenuated angular accelerations
    raw = {n: smooth_channel(record[n], lam=0.0, unwrap=(n == "heading")) for n in ("pitch", "roll", "heading")}
    ad = air_data(sm, t, aircraft, notes)
    biases = BiasResult()
    p, q, r, gyro = body_rates(record, sm, t, ad, biases)
    nx, ny, nz = specific_force(sm, t, ad, notes)
    nz = _vertical(record, sm, t, cfg, ad, nx, ny, nz, biases)  # bias analysis, vertical channel
    f_body = G0 * np.column_stack([nx, ny, -nz])

    # --- horizontal: ground velocity and horizontal wind, then the horizontal accelerometers' biases
    vane = sm["aoa"](t)
    v_air_nowind = ad.va[:, None] * np.column_stack([np.cos(vane), np.zeros_like(t), np.sin(vane)])
    v_air_e = np.einsum("nij,nj->ni", body_to_earth(ad.theta, ad.phi, ad.psi), v_air_nowind)
    vg_ne, wind_ne = horizontal(record, sm, t, dt, cfg.horizontal_wind_smooth_s, f_body, ad, v_air_e, biases,
                                notes)
    if "nx" in sm:
        nx = nx - biases.values.get("nx_bias", 0.0)
    if "ny" in sm:
        ny = ny - biases.values.get("ny_bias", 0.0)
    biases.vg_ne = vg_ne
    angles = motion_angles(vg_ne, biases.hdot, wind_ne, ad)

    # --- vane bias, thrust, then coefficients and moments (method.md steps 2-4)
    b_alpha, calm = _vane_level(record, aircraft, cfg, t, vane, angles["alpha_nowind"], nz, ad, biases, notes,
                                warned)
    alpha = vane - b_alpha
    thrust_model, thrust = _thrust(record, aircraft, sm, t, ad, nx, nz, alpha, notes)
    mom = moments(aircraft, t, p, q, r, raw, gyro, sm, biases, ad.qbar, thrust)
    frame = _frame(aircraft, sm, t, dt, ad, (p, q, r), (nx, ny, nz), alpha, angles, biases, vg_ne, wind_ne, thrust,
                   mom)
    return Reconstruction(frame, biases, aircraft, thrust_model, sm, record, ad.gravity, notes, warned, calm)


def _vertical(record: FdrRecord, sm: dict[str, Smoothed], t: np.ndarray, cfg: ReconstructionConfig, ad: AirData,
              nx: np.ndarray, ny: np.ndarray, nz: np.ndarray, biases: BiasResult) -> np.ndarray:
    """Step 2, vertical channel: altitude from the kinematic equations against the recorded altitude; the
    accelerometer's slowly varying correction, h, ḣ and their fit into ``biases``; the corrected n_z."""
    alt_ch = record["alt"]
    sigma_h = max(cfg.alt_sigma_m, sm["alt"].residual_rms)
    f_body = G0 * np.column_stack([nx, ny, -nz])
    vals, sig, hdot, h_fit, nz_corr, rms, hdot_sigma = vertical_channel(
        t, f_body, ad.theta, ad.phi, ad.psi, alt_ch.time_s, alt_ch.values, sigma_h, ad.gravity,
        cfg.drift_knot_s, cfg.drift_sigma_g, cfg.nz_scale_factor,
    )
    biases.values.update(vals)
    biases.sigma.update(sig)
    biases.hdot, biases.h, biases.nz_correction, biases.alt_residual_rms_m = hdot, h_fit, nz_corr, rms
    biases.hdot_sigma = hdot_sigma
    return nz - nz_corr


def _vane_level(record: FdrRecord, aircraft: Aircraft, cfg: ReconstructionConfig, t: np.ndarray, vane: np.ndarray,
                alpha_nowind: np.ndarray, nz: np.ndarray, ad: AirData, biases: BiasResult, notes: list[str],
                warned: list[str]) -> tuple[float, CalmChoice | None]:
    """Step 2, the vane bias: zero vertical wind in calm air (:func:`_vane_bias`), or the analyst's
    calibration; (bias, rad; the calm-air choice, None when given)."""
    b_alpha, calm = 0.0, None
    if cfg.vane_bias_deg is not None:
        b_alpha, s_alpha = np.radians(cfg.vane_bias_deg), np.radians(cfg.vane_bias_sigma_deg)
        biases.values["aoa_bias"], biases.sigma["aoa_bias"] = b_alpha, s_alpha
        notes.append(f"vane bias given: {cfg.vane_bias_deg:+.3f} ± {cfg.vane_bias_sigma_deg:.3f}°")
    elif cfg.estimate_vane_bias:
        calm = _vane_bias(record, aircraft, cfg, t, vane, alpha_nowind, nz, ad.mass, ad.qbar, float(np.median(ad.va)))
        b_alpha = calm.bias_rad
        biases.values["aoa_bias"], biases.sigma["aoa_bias"] = b_alpha, calm.sigma_rad
        warned.extend(calm.warnings)
        warning = calm_air_warning(calm.sigma_rad, float(np.median(ad.va)))
        if warning:
            warned.append(warning)
    return b_alpha, calm


def _frame(aircraft: Aircraft, sm: dict[str, Smoothed], t: np.ndarray, dt: float, ad: AirData,
           rates: tuple[np.ndarray, np.ndarray, np.ndarray], loads: tuple[np.ndarray, np.ndarray, np.ndarray],
           alpha: np.ndarray, angles: dict[str, np.ndarray], biases: BiasResult, vg_ne: np.ndarray,
           wind_ne: np.ndarray, thrust: np.ndarray, mom: dict[str, np.ndarray]) -> pd.DataFrame:
    """Step 3: the reconstruction's frame, with the force and moment coefficients (method.md step 3)."""
    (p, q, r), (nx, ny, nz) = rates, loads
    S, b, c = aircraft.wing_area_m2, aircraft.span_m, aircraft.chord_m
    qs = ad.qbar * S
    mass, va, beta_air = ad.mass, ad.va, angles["beta_air"]
    alpha_dot = sm["aoa"](t, 1)
    frame = pd.DataFrame(
        {
            "time_s": t, "V_a": va, "mach": ad.mach, "rho": ad.rho, "qbar": ad.qbar, "mass": mass, "alt": ad.alt,
            "theta": ad.theta, "phi": ad.phi, "psi": ad.psi, "p": p, "q": q, "r": r,
            "p_raw": mom["p_raw"], "q_raw": mom["q_raw"], "r_raw": mom["r_raw"],
            "L_dyn": mom["L_dyn"], "M_dyn": mom["M_dyn"], "N_dyn": mom["N_dyn"],
            "nx": nx, "ny": ny, "nz": nz, "alpha": alpha, "alpha_dot": alpha_dot,
            "beta": beta_air, "beta_dot": np.gradient(beta_air, t),
            "alpha_m_kin": angles["alpha_m_kin"], "beta_m_kin": angles["beta_m_kin"], "V_g": angles["V_g"],
            "hdot": biases.hdot, "h_fit": biases.h,
            "vg_n": vg_ne[:, 0], "vg_e": vg_ne[:, 1], "wind_n": wind_ne[:, 0], "wind_e": wind_ne[:, 1],
            "thrust": thrust,
            "CX": (mass * G0 * nx - thrust) / qs, "CY": mass * G0 * ny / qs, "CZ": -mass * G0 * nz / qs,
            "Cl": mom["L_rep"] / (qs * b), "Cm": mom["M_rep"] / (qs * c), "Cn": mom["N_rep"] / (qs * b),
            "Cl_raw": mom["Cl_raw"], "Cm_raw": mom["Cm_raw"], "Cn_raw": mom["Cn_raw"],
            "k1": reduced_frequency(alpha, alpha_dot, va, c, dt),
            "k2": reduced_frequency(ad.phi, sm["roll"](t, 1), va, b, dt),
        }
    )
    for name in ("elev", "ail", "rud", "stab"):
        frame[name] = sm[name](t) if name in sm else 0.0
    return frame


def _vane_bias(record: FdrRecord, aircraft: Aircraft, cfg: ReconstructionConfig, t: np.ndarray, vane: np.ndarray,
               alpha_nowind: np.ndarray, nz: np.ndarray, mass: np.ndarray, qbar: np.ndarray,
               airspeed: float) -> CalmChoice:
    """The vane bias from calm air (:func:`~turbenv.estimate.calm.choose_level`), with the lift-curve prior when
    the aircraft file has one; declared calm intervals outside the record are an InputError."""
    aoa = record["aoa"]
    resid = aoa.values - np.interp(aoa.time_s, t, alpha_nowind)  # the wind proxy α_vane - θ + γ, at the vane
    for a, b in cfg.calm_intervals:
        if not (b > a and np.count_nonzero((aoa.time_s >= a) & (aoa.time_s <= b)) >= 2):
            raise InputError(f"--calm {a:g} {b:g} holds fewer than 2 vane samples (the record spans "
                             f"{t[0]:g} to {t[-1]:g} s)", record.path, column=aoa.column)
    prior = None
    curve = aircraft.extra.get("lift_curve")
    if cfg.lift_prior and isinstance(curve, dict):
        prior = lift_prior_bias(curve, t, nz, mass, qbar, aircraft.wing_area_m2, aoa.time_s, aoa.values,
                                1.0 / aoa.rate_hz)
    return choose_level(t, nz, vane - alpha_nowind, airspeed, aoa.time_s, resid, 1.0 / aoa.rate_hz,
                        declared=list(cfg.calm_intervals) or None, prior=prior)
