"""Benchmark: real-time factor (simulated seconds per wall second) of the native plunge env against JSBSim's 737.

Run ``python benchmarks/bench_jsbsim_rtf.py [--seconds S] [--batch N] [--repeats R]``. Both fly the same wind,
stick fixed, from their trims at the same altitude and Mach: the default wind record as recorded (start 0,
scale 1, no flip, no added turbulence), the episode track of the native env, for ``S`` simulated seconds
(default: the whole record).

* native: :class:`turbenv.envs.plunge.TurbulencePlungeEnv` stepped at 8 Hz with action 0 (the trim elevator;
  the default integration), the whole env step (observation, reward, info) timed;
* native batched: N such aircraft in :class:`turbenv.envs.plunge_vector.TurbulencePlungeVectorEnv` (aggregate:
  N times the simulated time per wall second);
* JSBSim: :class:`turbenv.jsbsim.plant.JsbsimPlant` (the 737, 120 Hz frames), trimmed straight and level in still
  air and restarted in the start wind, the vertical wind set before every frame (``set_wind`` then ``step``;
  the wind values are sampled from the same track up front), controls untouched.

Each runs in its own interpreter (peak resident memory reported); best of R runs after a warm-up.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_report, report, run_child

import turbenv  # noqa: F401  (registers the env)
from turbenv.envs import kernel as K
from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.envs.plunge_vector import TurbulencePlungeVectorEnv
from turbenv.envs.stepper import S_NSTEPS

AS_RECORDED = {"start_time": 0.0, "scale": 1.0, "flip_sign": False}
FT = 0.3048


def native(seconds: float | None, repeats: int) -> dict:
    env = TurbulencePlungeEnv(randomize=False)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    best, simulated = 0.0, 0.0
    for _ in range(repeats + 1):  # the first run is the warm-up
        env.reset(seed=0, options=AS_RECORDED)
        steps = env._n_steps if seconds is None else min(env._n_steps, int(round(seconds / env.dt)))
        start = time.perf_counter()
        for _ in range(steps):
            env.step(action)
        simulated = steps * env.dt
        best = max(best, simulated / (time.perf_counter() - start))
    return {"rtf": best, "simulated_s": simulated}


def batched(n: int, seconds: float | None, repeats: int) -> dict:
    venv = TurbulencePlungeVectorEnv(n, randomize=False)
    actions = np.zeros(venv.action_space.shape, dtype=np.float32)
    best, simulated = 0.0, 0.0
    for _ in range(repeats + 1):
        venv.reset(seed=0, options=AS_RECORDED)
        steps = (int(venv.buffers.st[:, S_NSTEPS].min()) if seconds is None
                 else int(round(seconds / venv.env.dt)))
        start = time.perf_counter()
        for _ in range(steps):
            venv.step(actions)
        simulated = steps * venv.env.dt
        best = max(best, n * simulated / (time.perf_counter() - start))
    return {"rtf": best, "simulated_s": simulated, "n": n}


def jsbsim(seconds: float | None, repeats: int) -> dict:
    from turbenv.jsbsim.plant import JsbsimPlant

    env = TurbulencePlungeEnv(randomize=False)
    env.reset(seed=0, options=AS_RECORDED)
    duration = env._n_steps * env.dt if seconds is None else seconds
    frames = int(round(duration * 120.0))
    wind = env.wind.at(np.arange(1, frames + 1) / 120.0).tolist()
    altitude_ft, mach = env.trim.altitude / FT, float(env.trim.aux[K.A_MACH])
    best = 0.0
    for _ in range(repeats + 1):
        with JsbsimPlant(1.0 / 120.0) as plant:
            plant.trim(altitude_ft, mach, 90.0, wind_ned_mps=(0.0, 0.0, -float(env.wind.at(0.0))))
            start = time.perf_counter()
            for up in wind:
                plant.set_wind(0.0, 0.0, up)
                plant.step()
            elapsed = time.perf_counter() - start
        best = max(best, frames / 120.0 / elapsed)
    return {"rtf": best, "simulated_s": frames / 120.0}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=None, help="simulated seconds (default: the record)")
    parser.add_argument("--batch", type=int, default=64, help="aircraft of the batched run")
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        if args.child == "native":
            report(native(args.seconds, args.repeats))
        elif args.child == "jsbsim":
            report(jsbsim(args.seconds, args.repeats))
        else:
            report(batched(int(args.child), args.seconds, args.repeats))
        return
    print(machine_report())
    common = ["--repeats", str(args.repeats)] + ([] if args.seconds is None else ["--seconds", str(args.seconds)])
    jsb = run_child(__file__, "jsbsim", *common)
    results = {"JSBSim 737 (JsbsimPlant, 120 Hz)": jsb,
               "native env (8 Hz steps, 2 RK4 each)": run_child(__file__, "native", *common),
               f"native batched, N = {args.batch} (aggregate)": run_child(__file__, str(args.batch), *common)}
    for label, r in results.items():
        print(f"{label:40s} RTF {r['rtf']:9.0f}  ({r['simulated_s']:.0f} s simulated)  peak {r['peak_rss_mb']:5.0f} MB"
              f"  {r['rtf'] / jsb['rtf']:6.1f} x JSBSim (target 10 x)")
    print(machine_report().splitlines()[1].replace("load average", "load average at the end"))


if __name__ == "__main__":
    main()
