"""Sim-to-sim: the FDR-derived fuzzy-model plant against JSBSim's 737, flying the same replayed wind.

Run ``python validation/sim_to_sim.py [--plot out.png] [--steps N]``. Prints

1. the trims of both plants at the same altitude and Mach, and the wind record's own start condition;
2. **fidelity**: both envs replay the default wind record (the shipped flight's estimate, as recorded: start
   0, scale 1, no flip, the whole record) with the stick fixed (action 0, the trim elevator), from the same
   start (each plant's trim carried by the wind at t = 0). The load-factor histories at the decision instants
   are compared: Pearson correlation, peak |Δn_z| of each (Δn_z from the plant's own trim), the relative
   difference of the peaks (native - JSBSim) / JSBSim, and the RMS difference of Δn_z;
3. **elevator step** in still air (40 Hz decisions, action 0.05 = 0.25° trailing edge down held): sign of the
   pitch rate and load factor, and the short period (natural frequency and damping of a damped sinusoid plus a
   drift fitted to q over 5 s), with the native plant's linearised short period;
4. the derivatives at each trim (native: the quasi-steady fuzzy models by central differences; JSBSim:
   :func:`turbenv.jsbsim.jsbsim_derivatives`, and the pitch-damping constants of its XML file);
5. steps/s of both envs through ``gymnasium.make`` (default arguments, constant action, best of repeats).

The test ``tests/test_env_jsbsim.py`` asserts the measured levels of 2 and 3 with these functions.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

import turbenv  # noqa: F401  (registers the envs)
from turbenv.envs import kernel as K
from turbenv.envs.linearize import linearize, short_period
from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.jsbsim.env import TurbulencePlungeJSBSimEnv
from turbenv.paths import DEFAULT_WIND

FT = 0.3048
STEP_ACTION = 0.05
"""Elevator step of the step response, action units (0.25° trailing edge down)."""
STEP_HZ = 40.0
STEP_SECONDS = 5.0


def stick_fixed(env: TurbulencePlungeEnv) -> tuple[np.ndarray, np.ndarray]:
    """Times and load factors at reset and after every zero-action step of one as-recorded episode."""
    _, info = env.reset(seed=0, options={"start_time": 0.0, "scale": 1.0, "flip_sign": False})
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    t, nz = [info["time_s"]], [info["nz"]]
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(action)
        t.append(info["time_s"])
        nz.append(info["nz"])
    return np.array(t), np.array(nz)


@dataclass(frozen=True)
class Fidelity:
    """The stick-fixed comparison (module text, item 2)."""

    duration_s: float
    correlation: float
    peak_native: float
    peak_jsbsim: float
    peak_relative_difference: float
    rms_difference: float


def fidelity(native: TurbulencePlungeEnv, jsbsim: TurbulencePlungeJSBSimEnv) -> tuple[Fidelity, dict[str, Any]]:
    """The stick-fixed comparison of two envs built on the same wind file; also returns the histories."""
    t, nz_n = stick_fixed(native)
    _, nz_j = stick_fixed(jsbsim)
    n = min(nz_n.size, nz_j.size)  # an episode that terminates early is compared over the common part
    dn = nz_n[:n] - native.trim.aux[K.A_NZ]
    dj = nz_j[:n] - jsbsim.trim.aux[K.A_NZ]
    peak_n, peak_j = float(np.max(np.abs(dn))), float(np.max(np.abs(dj)))
    result = Fidelity(float(t[n - 1]), float(np.corrcoef(nz_n[:n], nz_j[:n])[0, 1]), peak_n, peak_j,
                      (peak_n - peak_j) / peak_j, float(np.sqrt(np.mean((dn - dj) ** 2))))
    return result, {"time_s": t[:n], "dnz_native": dn, "dnz_jsbsim": dj}


@dataclass(frozen=True)
class StepResponse:
    """An elevator step (module text, item 3): q and Δn_z histories and the fitted short period."""

    time_s: np.ndarray
    q: np.ndarray
    dnz: np.ndarray
    theta_change: float
    wn: float
    zeta: float


def fit_short_period(t: np.ndarray, q: np.ndarray, guess_wn: float, guess_zeta: float) -> tuple[float, float]:
    """Natural frequency (rad/s) and damping of ``q(t) = c + d t + a exp(-σ t) sin(ω t + φ)`` fitted to ``q``."""

    def response(t, c, d, a, s, w, ph):
        return c + d * t + a * np.exp(-s * t) * np.sin(w * t + ph)

    p0 = [q[-1], 0.0, q.min(), guess_zeta * guess_wn, guess_wn * np.sqrt(1 - guess_zeta**2), 0.0]
    p, _ = curve_fit(response, t, q, p0=p0, maxfev=20000)
    wn = float(np.hypot(p[3], p[4]))
    return wn, float(p[3] / wn)


def step_response(env: TurbulencePlungeEnv, guess: tuple[float, float]) -> StepResponse:
    """Hold ``STEP_ACTION`` on the elevator from the still-air trim for ``STEP_SECONDS``; fit the short period."""
    if env.dt != 1.0 / STEP_HZ:
        raise ValueError(f"the step response needs decision_hz={STEP_HZ:g}")
    _, info0 = env.reset(seed=0, options={"start_time": 0.0, "scale": 0.0, "flip_sign": False})
    theta0 = env.x[6]
    action = np.full(env.action_space.shape, STEP_ACTION, dtype=np.float32)
    t, q, nz = [], [], []
    for _ in range(int(round(STEP_SECONDS * STEP_HZ))):
        _, _, terminated, truncated, info = env.step(action)
        t.append(info["time_s"])
        q.append(env.x[4])
        nz.append(info["nz"])
        if terminated or truncated:
            raise RuntimeError(f"the step response ended early: {info.get('reason', 'truncated')}")
    t_arr, q_arr = np.array(t), np.array(q)
    wn, zeta = fit_short_period(t_arr, q_arr, *guess)
    return StepResponse(t_arr, q_arr, np.array(nz) - info0["nz"], float(env.x[6] - theta0), wn, zeta)


def step_responses() -> dict[str, Any]:
    """Both plants' elevator step and the native plant's linearised short period."""
    native = TurbulencePlungeEnv(decision_hz=STEP_HZ, substeps=1, randomize=False)
    jsbsim = TurbulencePlungeJSBSimEnv(decision_hz=STEP_HZ, randomize=False)
    A, _, _, _ = linearize(native)
    linear = short_period(A)
    out = {"linear_native": linear, "native": step_response(native, linear), "jsbsim": step_response(jsbsim, linear)}
    jsbsim.close()
    return out


def jsbsim_pitch_damping() -> dict[str, float]:
    """The 737 model's pitch-damping constants, per (rad/s · c̄/2V): ``Cmq`` and ``Cmadot`` of its XML file."""
    import xml.etree.ElementTree as ET

    import jsbsim

    root = ET.parse(f"{jsbsim.get_default_root_dir()}/aircraft/737/737.xml").getroot()
    values = {fn.get("name"): fn.findtext("product/value") for fn in root.iter("function")}
    return {"Cm_q": float(values["aero/coefficient/Cmq"]), "Cm_alphadot": float(values["aero/coefficient/Cmadot"])}


def derivatives(native: TurbulencePlungeEnv, jsbsim: TurbulencePlungeJSBSimEnv) -> dict[str, tuple[float, float]]:
    """(native, JSBSim) derivatives at each plant's trim: static ones per rad, pitch damping per (rad/s · c̄/2V).

    Native: the quasi-steady fuzzy models by central differences (its α̇ input is frozen: Cm_α̇ = 0). JSBSim:
    :func:`turbenv.jsbsim.jsbsim_derivatives` on a plant trimmed at the env's condition (C_mα static and as flown,
    with the kinematic α̇ that a quasi-steady model of flight data folds into it), and the XML constants.
    """
    from turbenv.aero.aerodynamics import ALL_INPUTS
    from turbenv.jsbsim import JsbsimPlant, jsbsim_derivatives

    tr, aero = native.trim, native.plant.aero
    point = {name: np.zeros(1) for name in ALL_INPUTS}
    point.update(alpha=np.array([tr.alpha]), elev=np.array([tr.elevator]), mach=tr.aux[[K.A_MACH]],
                 qbar=tr.aux[[K.A_QBAR]])
    mine = {k: float(v[0]) for k, v in aero.stability_derivatives(point).items()}
    cl_de = -mine["CZ_elev"] * np.cos(tr.alpha) + float(aero.derivative("CX", "elev", point)[0]) * np.sin(tr.alpha)
    per_rate = 2.0 * tr.airspeed / native.plant.chord  # per rad/s -> per (rad/s · c̄/2V)
    with JsbsimPlant(jsbsim.plant.frame_dt) as plant:  # a plant of its own: the env's has no aircraft files left
        plant.trim(*jsbsim.plant.condition)
        ref = jsbsim_derivatives(plant)
    damping = jsbsim_pitch_damping()
    return {"CL_alpha": (mine["CL_alpha"], ref.CL_alpha), "Cm_alpha": (mine["Cm_alpha"], ref.Cm_alpha),
            "Cm_alpha as flown": (mine["Cm_alpha"], ref.Cm_alpha_motion),
            "CL_de": (float(cl_de), ref.CL_de), "Cm_de": (mine["Cm_elev"], ref.Cm_de),
            "Cm_q": (mine["Cm_q"] * per_rate, damping["Cm_q"]),
            "Cm_alphadot": (float(aero.derivative("Cm", "alpha_dot", point)[0]) * per_rate, damping["Cm_alphadot"])}


def trims(native: TurbulencePlungeEnv, jsbsim: TurbulencePlungeJSBSimEnv) -> list[tuple[str, float, float]]:
    """(quantity, native, JSBSim) at the two trims."""
    rows = []
    for name, get in (("altitude ft", lambda tp: tp.altitude / FT), ("TAS m/s", lambda tp: tp.airspeed),
                      ("Mach", lambda tp: tp.aux[K.A_MACH]), ("qbar Pa", lambda tp: tp.aux[K.A_QBAR]),
                      ("alpha deg", lambda tp: np.degrees(tp.alpha)),
                      ("elevator deg", lambda tp: np.degrees(tp.elevator)), ("throttle", lambda tp: tp.throttle),
                      ("thrust kN", lambda tp: tp.state[K.THRUST] / 1e3), ("n_z g", lambda tp: tp.aux[K.A_NZ])):
        rows.append((name, float(get(native.trim)), float(get(jsbsim.trim))))
    return rows


def plot(path: str, histories: dict[str, Any], steps: dict[str, Any]) -> None:
    """Strip charts of the stick-fixed Δn_z and of the step responses' q."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, figsize=(11, 7))
    a.plot(histories["time_s"], histories["dnz_native"], label="native (fuzzy model)", lw=0.8)
    a.plot(histories["time_s"], histories["dnz_jsbsim"], label="JSBSim 737", lw=0.8)
    a.set(xlabel="time, s", ylabel="Δn_z, g", title="stick fixed, default wind record")
    for name in ("native", "jsbsim"):
        b.plot(steps[name].time_s, np.degrees(steps[name].q), label=name)
    b.set(xlabel="time, s", ylabel="q, deg/s", title=f"elevator step {STEP_ACTION * 5:g}° TE down")
    for ax in (a, b):
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    from _common import best_rate, random_actions, step_loop  # the benchmarks' shared random-action loop

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="write strip charts to this PNG")
    parser.add_argument("--steps", type=int, default=2000, help="steps of each steps/s run")
    args = parser.parse_args()
    native, jsbsim = TurbulencePlungeEnv(randomize=False), TurbulencePlungeJSBSimEnv(randomize=False)
    print(f"{'trim':14s} {'native':>11s} {'JSBSim':>11s}")
    for name, a, b in trims(native, jsbsim):
        print(f"{name:14s} {a:11.4f} {b:11.4f}")
    record = pd.read_csv(DEFAULT_WIND, nrows=1)
    if {"tas_mps", "alt_ft_model"} <= set(record.columns):
        print(f"wind record at its start: TAS {record.tas_mps[0]:.3f} m/s, altitude {record.alt_ft_model[0]:.1f} ft")
    print(f"\n{'derivative':17s} {'native':>9s} {'JSBSim':>9s} {'ratio':>7s}")
    for name, (a, b) in derivatives(native, jsbsim).items():
        print(f"{name:17s} {a:9.4f} {b:9.4f} {a / b if b else float('nan'):7.3f}")
    fid, histories = fidelity(native, jsbsim)
    print(f"\nstick fixed, {DEFAULT_WIND.name}, {fid.duration_s:.0f} s: correlation {fid.correlation:.4f}; "
          f"peak |Δn_z| native {fid.peak_native:.4f} g, JSBSim {fid.peak_jsbsim:.4f} g "
          f"({100 * fid.peak_relative_difference:+.1f} %); RMS difference {fid.rms_difference:.4f} g")
    steps = step_responses()
    wn_lin, zeta_lin = steps["linear_native"]
    print(f"\nelevator step {STEP_ACTION * 5:g}° TE down (native linearisation: wn {wn_lin:.3f} rad/s, "
          f"zeta {zeta_lin:.3f})")
    for name in ("native", "jsbsim"):
        s = steps[name]
        print(f"{name:7s} q(0.1 s) {np.degrees(s.q[3]):+.4f} deg/s, min Δn_z {s.dnz.min():+.4f} g, "
              f"Δθ(5 s) {np.degrees(s.theta_change):+.3f} deg; fitted wn {s.wn:.3f} rad/s "
              f"({s.wn / (2 * np.pi):.3f} Hz), zeta {s.zeta:.3f}")
    print()
    for env_id in ("turbenv/TurbulencePlunge-v0", "turbenv/TurbulencePlunge-JSBSim-v0"):
        env = gymnasium.make(env_id)
        rate = best_rate(step_loop(env, random_actions(env.action_space, args.steps)), 2)
        print(f"{env_id:36s} {rate:8.0f} steps/s")
        env.close()
    if args.plot:
        plot(args.plot, histories, steps)
    jsbsim.close()


if __name__ == "__main__":
    main()
