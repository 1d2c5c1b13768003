"""Benchmark: accuracy of the env's integration schemes against a fine reference (the table that chose the default).

Run ``python benchmarks/bench_accuracy.py [--steps N] [--winds FILE ...]``. Every scheme flies the same episodes as
the reference -- the scheme of earlier versions (actuators integrated with the airframe, Lawson RK4) at 3.125 ms,
40 steps per 0.125 s decision step -- from the same start: each wind file replayed from its start at scale 1,
once stick-fixed (action 0) and once under uniformly random full-range elevator actions (seed 0, drawn up front,
the same for every scheme). Printed per scheme (a Markdown table): evaluations of the plant per decision step,
and the largest |Δn_z| (g) and altitude error (m) against the reference over all winds, stick-fixed and random;
an episode is compared up to the first termination of either run. The target for the default: max |Δn_z| ≤ 1e-3 g
on the random-action episodes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import machine_report

from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.paths import DATA_DIR, DEFAULT_WIND

REFERENCE = ("reference", 40)
SCHEMES = (("exact", 1), ("exact", 2), ("exact", 3), ("exact", 4), ("reference", 5), ("reference", 10))
TARGET_G = 1e-3


def fly(integrator: str, substeps: int, wind: Path, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """n_z (g) and altitude (m) after every step of one episode (cut at a termination)."""
    env = TurbulencePlungeEnv(wind_files=wind, randomize=False, integrator=integrator, substeps=substeps)
    env.reset(seed=0)
    nz, alt = [], []
    for a in actions:
        _, _, terminated, truncated, info = env.step(a)
        nz.append(info["nz"])
        alt.append(info["altitude_m"])
        if terminated or truncated:
            break
    return np.array(nz), np.array(alt)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=480, help="decision steps per episode (8 per second)")
    parser.add_argument("--winds", type=Path, nargs="+",
                        default=[DEFAULT_WIND, *sorted((DATA_DIR / "winds" / "heldout").glob("*.csv"))])
    args = parser.parse_args()
    print(machine_report())
    rng = np.random.default_rng(0)
    cases = {"stick-fixed": np.zeros((args.steps, 1), dtype=np.float32),
             "random": rng.uniform(-1.0, 1.0, (args.steps, 1)).astype(np.float32)}
    reference = {(w, c): fly(*REFERENCE, w, a) for w in args.winds for c, a in cases.items()}
    print(f"winds: {', '.join(w.name for w in args.winds)}; {args.steps} steps each; reference: "
          f"{REFERENCE[0]} scheme, {REFERENCE[1]} steps per decision step (3.125 ms)\n")
    print("| scheme | steps per decision step | evaluations per step | max abs dnz stick-fixed, g | "
          "max abs dnz random, g | altitude error stick-fixed, m | altitude error random, m |")
    print("|---|---|---|---|---|---|---|")
    for integrator, substeps in SCHEMES:
        worst = {c: [0.0, 0.0] for c in cases}
        for w in args.winds:
            for c, a in cases.items():
                nz, alt = fly(integrator, substeps, w, a)
                nz_ref, alt_ref = reference[w, c]
                n = min(nz.size, nz_ref.size)
                worst[c][0] = max(worst[c][0], float(np.max(np.abs(nz[:n] - nz_ref[:n]))))
                worst[c][1] = max(worst[c][1], float(np.max(np.abs(alt[:n] - alt_ref[:n]))))
        evaluations = 4 * substeps + (integrator != "exact")  # exact: the first stage is the last step's end
        print(f"| {integrator} | {substeps} | {evaluations} | {worst['stick-fixed'][0]:.2e} | "
              f"{worst['random'][0]:.2e} | {worst['stick-fixed'][1]:.2e} | {worst['random'][1]:.2e} |")
    print(f"\ntarget for the default: max |dnz| <= {TARGET_G:g} g on random actions")


if __name__ == "__main__":
    main()
