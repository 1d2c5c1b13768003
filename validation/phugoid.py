"""The phugoid of a fuzzy-model plant against JSBSim's 737: stick fixed in calm air after an elevator pulse.

Run ``python validation/phugoid.py [--model MODEL.json ...] [--minutes M]``. Each plant (the env with the
shipped model and with every ``--model`` given, and after each JSBSim's 737 at that model's trim condition) is
trimmed, given a 1 s elevator pulse (action 0.3: 1.5° trailing edge down), then flown with the trim elevator
and throttle held through still air. Printed per plant: the largest airspeed change |ΔV_a| in each minute
(a growing sequence is a divergent phugoid, a shrinking one a damped phugoid), when the episode ended and why,
and for the fuzzy-model plants the linearised phugoid at the trim (:func:`turbenv.envs.linearize.phugoid`).
"""

from __future__ import annotations

import argparse
import tempfile
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pandas as pd

import turbenv  # registers the envs
from turbenv.envs.linearize import linearize, phugoid
from turbenv.errors import ModelWarning

PULSE_S = 1.0
PULSE_ACTION = 0.3


def calm_wind(path: Path, minutes: float) -> Path:
    """A still-air wind file of ``minutes`` (plus a margin) at 8 Hz."""
    t = np.arange(0.0, 60.0 * minutes + 10.0, 0.125)
    pd.DataFrame({"time_s": t, "wind_up_mps": np.zeros_like(t)}).to_csv(path, index=False)
    return path


def fly(env_id: str, wind: Path, minutes: float, **kwargs: object) -> tuple[list[float], str]:
    """The largest |ΔV_a| (m/s) of each minute and how the flight ended."""
    env = gymnasium.make(env_id, wind_files=str(wind), randomize=False, max_episode_steps=10**7, **kwargs)
    base = env.unwrapped
    env.reset(seed=0)
    hz = base.metadata["render_fps"]
    speed = base.observation_names.index("airspeed_dev")
    scale = base._scales[speed]
    dv, end = [], f"flew {minutes:g} min"
    for k in range(int(60 * minutes * hz)):
        action = np.full(env.action_space.shape, PULSE_ACTION if k < PULSE_S * hz else 0.0, dtype=np.float32)
        obs, _, terminated, truncated, info = env.step(action)
        dv.append(abs(float(obs[speed]) * scale))
        if terminated or truncated:
            end = f"ended at {(k + 1) / hz:.0f} s ({info.get('reason', 'end of record')})"
            break
    env.close()
    per_minute = int(60 * hz)
    return [max(dv[i : i + per_minute]) for i in range(0, len(dv), per_minute)], end


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", action="append", default=[], help="A model file (repeatable).")
    parser.add_argument("--minutes", type=float, default=6.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        wind = calm_wind(Path(tmp) / "calm.csv", args.minutes)
        for label, model in [("shipped model", None), *((m, m) for m in args.model)]:
            kwargs = {} if model is None else {"model": model}
            for plant, env_id in (("", "turbenv/TurbulencePlunge-v0"), ("JSBSim's 737 at its trim",
                                                                         "turbenv/TurbulencePlunge-JSBSim-v0")):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ModelWarning)  # the linearised mode is printed below
                    dv, end = fly(env_id, wind, args.minutes, **kwargs)
                    mode = linear_mode(model) if not plant else ""
                name = f"  {plant}" if plant else label
                print(f"{name}: max |ΔV_a| per minute, m/s: {', '.join(f'{v:.2f}' for v in dv)}; {end}{mode}")


def linear_mode(model: object) -> str:
    """The linearised phugoid of the env with ``model`` (None: the shipped one), as printed."""
    mode = phugoid(linearize(turbenv.TurbulencePlungeEnv(model=model))[0])
    if mode is None:
        return "; linearised: no oscillatory phugoid"
    wn, zeta = mode
    return f"; linearised phugoid: ω_n {wn:.4f} rad/s, damping ratio {zeta:+.3f}"


if __name__ == "__main__":
    main()
