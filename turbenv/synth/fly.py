"""Fly a scenario in JSBSim and record it: :func:`fly` returns a :class:`SynthFlight`, :func:`write_flight` saves it.

The simulation runs at 120 Hz; the state is kept at 40 Hz (every third frame). Order of a frame ``n``: the
autopilot (plus doublets) computes the commands from the state of frame ``n - 1``, the wind at ``t_n`` and the
commands are set, JSBSim advances to ``t_n`` (see :mod:`turbenv.jsbsim.plant` for the timing). From the 40 Hz
record come ``truth.csv`` (at 40 Hz, or 20 Hz by decimation) and, through :mod:`turbenv.synth.recorder`, the
FDR at 8 Hz.

``truth.csv`` columns: the wind (north, east, up, m/s); ``alpha_aero_deg`` / ``beta_aero_deg`` (JSBSim's, relative
to the air), ``alpha_motion_deg`` (``atan2(w, u)`` of the ground-relative velocity in body axes) and that
velocity ``u_mps, v_mps, w_mps``; load factors ``nx_g, ny_g, nz_g`` (specific force / g0 at the CG, nz +1 at
1 g); ``alt_ft`` (pressure) and ``alt_geom_ft``; ``climb_mps``, ``tas_mps``, ``gs_mps`` (horizontal ground
speed), ``mach``, ``qbar_pa``; attitude and Earth-relative body rates; surfaces in the contract's signs;
``throttle``, ``thrust_n`` (total), ``mass_kg``; and JSBSim's aerodynamic coefficients in body axes,
``CX_aero = Fx/(q S)``, ``CY_aero``, ``CZ_aero``, ``Cl_aero = L/(q S b)``, ``Cm_aero = M/(q S c)``,
``Cn_aero = N/(q S b)`` — aerodynamic force and moment only (thrust excluded), the moment **about the
instantaneous centre of gravity** (JSBSim transfers the table moments from the aerodynamic reference point,
x = 625 in, z = 24 in, to the CG; the CG moves aft by about 1 cm per 500 kg of fuel burnt).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from turbenv.aircraft.loader import save_aircraft
from turbenv.aircraft.model import Aircraft
from turbenv.atmosphere import mach_to_tas
from turbenv.jsbsim.aircraft import AeroDerivatives, aircraft_from_jsbsim, jsbsim_derivatives
from turbenv.jsbsim.plant import JsbsimPlant
from turbenv.jsbsim.state import FT, KT, JsbsimTrim, PlantState
from turbenv.outputs import write_json
from turbenv.synth.autopilot import Autopilot, Doublets
from turbenv.synth.recorder import INTERNAL_RATE_HZ, channel_specs, channel_table, fdr_decimals, record_fdr, write_csv
from turbenv.synth.scenarios import SCENARIOS, WindContext, build_wind
from turbenv.wind.field import WindField

SIM_RATE_HZ = 120.0
_KEEP_EVERY = int(SIM_RATE_HZ / INTERNAL_RATE_HZ)

#: truth.csv columns and their decimals
TRUTH_DECIMALS: dict[str, int] = {
    "time_s": 3, "wind_north_mps": 4, "wind_east_mps": 4, "wind_up_mps": 4,
    "alpha_aero_deg": 6, "alpha_motion_deg": 6, "beta_aero_deg": 6, "u_mps": 4, "v_mps": 4, "w_mps": 4,
    "nx_g": 5, "ny_g": 5, "nz_g": 5, "alt_ft": 2, "alt_geom_ft": 2, "climb_mps": 4, "tas_mps": 4, "gs_mps": 4,
    "mach": 5, "qbar_pa": 2, "pitch_deg": 6, "roll_deg": 6, "heading_deg": 6, "p_dps": 5, "q_dps": 5, "r_dps": 5,
    "elev_deg": 5, "ail_deg": 5, "rud_deg": 5, "throttle": 5, "thrust_n": 1, "mass_kg": 2,
    "CX_aero": 6, "CY_aero": 6, "CZ_aero": 6, "Cl_aero": 6, "Cm_aero": 6, "Cn_aero": 6,
}  # fmt: skip


@dataclass
class SynthFlight:
    """A simulated flight: FDR table (8 Hz base, NaN where no sample), 40 Hz truth, aircraft, wind, metadata.

    ``model`` is the JSBSim aircraft flown; it is kept out of ``options`` so that a 737 flight's metadata is the
    same as before other models existed (``meta["aircraft_model"]`` names it).
    """

    scenario: str
    seed: int
    options: dict[str, Any]
    fdr: pd.DataFrame
    truth: pd.DataFrame
    aircraft: Aircraft
    wind: WindField
    trim: JsbsimTrim
    derivatives: AeroDerivatives
    meta: dict[str, Any] = field(default_factory=dict)
    model: str = "737"


def _internal_table(states: list[PlantState], aircraft: Aircraft) -> pd.DataFrame:
    """All recorded quantities at 40 Hz, in the units of their column names."""
    a = {f.name: np.array([getattr(s, f.name) for s in states], dtype=float) for f in fields(PlantState)}
    uvw, vned, pqr, wind, n = a["uvw_mps"], a["v_ned_mps"], a["pqr_rps"], a["wind_ned_mps"], a["n_g"]
    qs = a["qbar_pa"] * aircraft.wing_area_m2
    force, moment = a["aero_force_n"] / qs[:, None], a["aero_moment_nm"] / qs[:, None]
    gs = np.hypot(vned[:, 0], vned[:, 1])
    track = np.arctan2(vned[:, 1], vned[:, 0])
    deg = np.degrees
    table = {
        "time_s": np.round(a["time_s"] * INTERNAL_RATE_HZ) / INTERNAL_RATE_HZ,
        "wind_north_mps": wind[:, 0], "wind_east_mps": wind[:, 1], "wind_up_mps": -wind[:, 2],
        "alpha_aero_deg": deg(a["alpha_rad"]), "alpha_motion_deg": deg(np.arctan2(uvw[:, 2], uvw[:, 0])),
        "beta_aero_deg": deg(a["beta_rad"]), "u_mps": uvw[:, 0], "v_mps": uvw[:, 1], "w_mps": uvw[:, 2],
        "nx_g": n[:, 0], "ny_g": n[:, 1], "nz_g": n[:, 2],
        "alt_ft": a["alt_pressure_m"] / FT, "alt_geom_ft": a["alt_geom_m"] / FT, "climb_mps": -vned[:, 2],
        "tas_mps": a["tas_mps"], "gs_mps": gs, "mach": a["mach"], "qbar_pa": a["qbar_pa"],
        "pitch_deg": deg(a["theta_rad"]), "roll_deg": deg(a["phi_rad"]), "heading_deg": np.mod(deg(a["psi_rad"]), 360),
        "p_dps": deg(pqr[:, 0]), "q_dps": deg(pqr[:, 1]), "r_dps": deg(pqr[:, 2]),
        "elev_deg": deg(a["elevator_rad"]), "ail_deg": deg(a["aileron_rad"]), "rud_deg": deg(a["rudder_rad"]),
        "throttle": a["throttle"], "thrust_n": a["thrust_n"], "mass_kg": a["mass_kg"],
        "CX_aero": force[:, 0], "CY_aero": force[:, 1], "CZ_aero": force[:, 2],
        "Cl_aero": moment[:, 0] / aircraft.span_m, "Cm_aero": moment[:, 1] / aircraft.chord_m,
        "Cn_aero": moment[:, 2] / aircraft.span_m,
        # recorder-only quantities
        "tas_kt": a["tas_mps"] / KT, "cas_kt": a["cas_mps"] / KT, "gs_kt": gs / KT, "sat_c": a["sat_k"] - 273.15,
        "drift_deg": deg((track - a["psi_rad"] + np.pi) % (2 * np.pi) - np.pi),
        "wind_spd_kt": np.hypot(wind[:, 0], wind[:, 1]) / KT,
        "wind_dir_deg": np.mod(deg(np.arctan2(-wind[:, 1], -wind[:, 0])), 360.0), "gw_kg": a["mass_kg"],
    }  # fmt: skip
    for k in range(a["n1_pct"].shape[1]):
        table[f"n1_{k + 1}_pct"] = a["n1_pct"][:, k]
        table[f"ff_{k + 1}_kgph"] = a["fuel_flow_kgps"][:, k] * 3600.0
    return pd.DataFrame(table)


def fly(
    scenario: str,
    seed: int,
    *,
    duration_s: float | None = None,
    aoa_rate_hz: float = 4.0,
    stick_fixed: bool = False,
    vane_bias_deg: float = 0.0,
    accel_bias_g: tuple[float, float, float] = (0.0, 0.0, 0.0),
    noise: bool = True,
    quantize: bool = True,
    rates: bool = False,
    severity: str = "moderate",
    altitude_ft: float = 33000.0,
    mach: float = 0.78,
    heading_deg: float = 90.0,
    model: str = "737",
    anti_alias: bool = False,
    progress: Callable[[float], None] | None = None,
) -> SynthFlight:
    """Simulate ``scenario`` with ``seed`` and record it (module text).

    Parameters
    ----------
    scenario
        A key of :data:`~turbenv.synth.scenarios.SCENARIOS`.
    seed
        Seeds the wind, the doublets and the sensor noise (independent streams).
    duration_s
        Record length, s; the scenario's default if None. Up to the default, a shorter flight is an exact prefix.
    aoa_rate_hz
        Vane sampling rate, 4 or 1 Hz.
    stick_fixed
        Hold the trim surfaces and throttle (no autopilot, no doublets).
    vane_bias_deg, accel_bias_g
        Constant sensor biases added before noise and quantisation (accelerometer: x, y, z in g).
    noise, quantize
        Sensor noise / quantisation on or off.
    rates
        Record body rates p, q, r at 8 Hz.
    severity
        Turbulence severity of the ``dryden`` and ``von-karman`` scenarios.
    altitude_ft, mach, heading_deg
        Trim condition.
    model
        The JSBSim aircraft, a key of :data:`~turbenv.jsbsim.models.MODELS` (the autopilot's gains are the 737's).
    anti_alias
        Low-pass every channel before it is sampled (an ideal, zero-phase anti-alias filter:
        :func:`~turbenv.synth.recorder.anti_aliased`); off by default, as in a recorder that samples exact values.
    progress
        Called with the simulated seconds advanced, about once per simulated second.
    """
    spec = SCENARIOS.get(scenario)
    if spec is None:
        raise ValueError(f"unknown scenario {scenario!r}; choose from {', '.join(SCENARIOS)}")
    duration = float(spec.default_duration_s if duration_s is None else duration_s)
    if duration <= 0.0:
        raise ValueError("duration_s must be positive")
    horizon = max(duration, spec.default_duration_s)
    options = dict(
        duration_s=duration, aoa_rate_hz=aoa_rate_hz, stick_fixed=stick_fixed, vane_bias_deg=vane_bias_deg,
        accel_bias_g=list(accel_bias_g), noise=noise, quantize=quantize, rates=rates, severity=severity,
        altitude_ft=altitude_ft, mach=mach, heading_deg=heading_deg, anti_alias=anti_alias,
    )  # fmt: skip
    dt = 1.0 / SIM_RATE_HZ
    altitude_m = altitude_ft * FT
    ctx = WindContext(
        horizon, spec.default_duration_s, dt, float(mach_to_tas(mach, altitude_m)), altitude_m,
        np.radians(heading_deg), severity,
    )  # fmt: skip
    wind = build_wind(spec, np.random.default_rng([seed, 1]), ctx)
    doublets = Doublets.draw(np.random.default_rng([seed, 2]), horizon)

    with JsbsimPlant(dt, model) as plant:
        trim = plant.trim(altitude_ft, mach, heading_deg, wind_ned_mps=tuple(wind.ned_at(0.0)))
        aircraft = aircraft_from_jsbsim(plant)
        derivatives = jsbsim_derivatives(plant)
        pilot = Autopilot(trim, plant.state().alt_pressure_m, np.radians(heading_deg))
        states = [plant.state()]
        state = states[0]
        n_frames = int(round(duration * SIM_RATE_HZ))
        for n in range(1, n_frames + 1):
            if not stick_fixed:
                elevator, aileron, rudder, throttle = pilot.update(state, dt)
                extra = doublets.at(n * dt)
                plant.set_controls(
                    elevator_rad=elevator + extra[0], aileron_rad=aileron + extra[1], rudder_rad=rudder + extra[2],
                    throttle=throttle,
                )  # fmt: skip
            plant.set_wind(*(float(x) for x in (wind.north_mps[n], wind.east_mps[n], wind.up_mps[n])))
            plant.step()
            state = plant.state()
            if n % _KEEP_EVERY == 0:
                states.append(state)
            if progress is not None and n % int(SIM_RATE_HZ) == 0:
                progress(1.0)
        jsbsim_version = plant.jsbsim_version

    internal = _internal_table(states, aircraft)
    specs = channel_specs(aoa_rate_hz=aoa_rate_hz, rates=rates, n_engines=aircraft.engine_count)
    fdr = record_fdr(
        internal, duration, horizon, specs, seed, noise=noise, quantize=quantize, vane_bias_deg=vane_bias_deg,
        accel_bias_g=accel_bias_g, anti_alias=anti_alias,
    )  # fmt: skip
    meta = {
        "scenario": scenario,
        "scenario_description": spec.description,
        "seed": seed,
        "options": options,
        "horizon_s": horizon,
        "jsbsim_version": jsbsim_version,
        "aircraft_model": f"JSBSim aircraft/{model} (socket inputs removed)",
        "simulation_rate_hz": SIM_RATE_HZ,
        "internal_rate_hz": INTERNAL_RATE_HZ,
        "trim": {k: float(v) for k, v in vars(trim).items()},
        "derivatives_per_rad": {k: float(v) for k, v in vars(derivatives).items()},
        "peak_nz_g": {"truth_40hz": float(internal["nz_g"].max()), "fdr": float(np.nanmax(fdr["nz_g"]))},
        "min_nz_g": {"truth_40hz": float(internal["nz_g"].min()), "fdr": float(np.nanmin(fdr["nz_g"]))},
        "channels": [{k: v for k, v in c.items() if k not in ("source", "decimals")} for c in channel_table(specs)],
    }
    return SynthFlight(
        scenario, seed, options, fdr, internal[list(TRUTH_DECIMALS)], aircraft, wind, trim, derivatives, meta, model
    )


def synth_command(flight: SynthFlight, out_dir: str | Path, truth_rate_hz: float = 40.0) -> str:
    """The ``turbenv synth`` command line that regenerates ``flight`` into ``out_dir``."""
    o = flight.options
    parts = ["turbenv", "synth", "--scenario", flight.scenario, "--seed", str(flight.seed), "--out", str(out_dir)]
    parts += ["--duration", f"{o['duration_s']:g}"]
    if flight.model != "737":
        parts += ["--model", flight.model]
    defaults = dict(aoa_rate_hz=4.0, vane_bias_deg=0.0, severity="moderate", altitude_ft=33000.0, mach=0.78)
    flags = {"aoa_rate_hz": "--aoa-rate", "vane_bias_deg": "--vane-bias", "severity": "--severity",
             "altitude_ft": "--altitude", "mach": "--mach"}  # fmt: skip
    for key, flag in flags.items():
        if o[key] != defaults[key]:
            parts += [flag, f"{o[key]:g}" if isinstance(o[key], float) else str(o[key])]
    if o["heading_deg"] != 90.0:
        parts += ["--heading", f"{o['heading_deg']:g}"]
    if any(o["accel_bias_g"]):
        parts += ["--accel-bias", *(f"{b:g}" for b in o["accel_bias_g"])]
    for key, flag in (("stick_fixed", "--stick-fixed"), ("rates", "--rates"), ("anti_alias", "--anti-alias")):
        if o.get(key):
            parts.append(flag)
    for key, flag in (("noise", "--no-noise"), ("quantize", "--no-quantize")):
        if not o[key]:
            parts.append(flag)
    if truth_rate_hz != 40.0:
        parts += ["--truth-rate", f"{truth_rate_hz:g}"]
    return " ".join(parts)


def write_flight(flight: SynthFlight, out_dir: str | Path, *, truth_rate_hz: float = 40.0) -> dict[str, Path]:
    """Write ``fdr.csv``, ``truth.csv`` (40 or 20 Hz), ``aircraft.json`` and ``meta.json`` into ``out_dir``."""
    if truth_rate_hz not in (40.0, 20.0):
        raise ValueError(f"truth_rate_hz must be 40 or 20, got {truth_rate_hz}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {name: out / name for name in ("fdr.csv", "truth.csv", "aircraft.json", "meta.json")}
    specs = channel_specs(
        aoa_rate_hz=flight.options["aoa_rate_hz"], rates=flight.options["rates"], n_engines=flight.aircraft.engine_count
    )
    write_csv(paths["fdr.csv"], flight.fdr, fdr_decimals(specs))
    truth = flight.truth.iloc[:: int(INTERNAL_RATE_HZ / truth_rate_hz)]
    write_csv(paths["truth.csv"], truth, TRUTH_DECIMALS)
    save_aircraft(flight.aircraft, paths["aircraft.json"])
    meta = {"command": synth_command(flight, out_dir, truth_rate_hz), "truth_rate_hz": truth_rate_hz, **flight.meta}
    write_json(meta, paths["meta.json"])  # strict JSON: a quantity not measured is null
    return paths
