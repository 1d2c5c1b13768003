"""Benchmark: env-steps per second of the native batched env at N = 1, 64, 1024, against the single env and Pendulum.

Run ``python benchmarks/bench_vector.py [--sizes 1 64 1024] [--seconds S] [--repeats R]``. The batched env is
``gymnasium.make_vec("turbenv/TurbulencePlunge-v0", num_envs=N, vectorization_mode="vector_entry_point")``
(default arguments: elevator only, the registered 960-step limit), stepped with uniformly random actions drawn
up front (seed 0), autoresetting as episodes end. Each size runs with numba's default threads (one per core),
with those threads waiting passively between parallel regions (``OMP_WAIT_POLICY=PASSIVE``: GNU OpenMP's
spinning threads take the core other jobs need), and with one thread, each in its own interpreter (its peak
resident memory is reported). The references, measured in the same run by the same random-action loop: the
single env and ``Pendulum-v1`` through ``gymnasium.make``.

What bounds it: an aircraft-step is 21 evaluations of the fuzzy-model plant, compiled and allocation-free
(:func:`turbenv.envs.plant.plant_step_rows`, aircraft by aircraft; ``--rows`` prints its cost per
aircraft-step on one thread with no Python around it), then the env's array work (observation, reward,
termination, info) and the commands (one Python call per env and channel).
"""

from __future__ import annotations

import argparse
import sys
import time
from functools import partial
from pathlib import Path

import gymnasium
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import best_rate, machine_report, random_actions, report, run_child, step_loop

import turbenv  # noqa: F401  (registers the env)
from turbenv.envs import PLUNGE_ID

TARGET = 1_000_000


def batched_rate(n: int, threads: int | None, seconds: float, repeats: int) -> float:
    """Best-of-``repeats`` env-steps/s of the batched env over about ``seconds`` of stepping each."""
    venv = gymnasium.make_vec(PLUNGE_ID, num_envs=n, vectorization_mode="vector_entry_point", num_threads=threads)
    venv.reset(seed=0)
    probe = time.perf_counter()
    venv.step(venv.action_space.sample())  # compiles or loads the kernel
    venv.step(venv.action_space.sample())
    per_step = max(time.perf_counter() - probe, 1e-4) / 2
    actions = random_actions(venv.action_space, max(3, int(seconds / per_step)))

    def run() -> int:
        for a in actions:
            venv.step(a)
        return len(actions) * n

    return best_rate(run, repeats)


def rows_cost(sizes: tuple[int, ...]) -> dict[str, float]:
    """µs per aircraft-step of :func:`plant_step_rows` on one thread (no Python around it), by rows per call."""
    from turbenv.envs import kernel as K
    from turbenv.envs.plant import plant_step_rows

    env = gymnasium.make(PLUNGE_ID).unwrapped
    env.reset(seed=0)
    plant, table = env.plant, env.wind.table
    out = {}
    for n in sizes:
        x, cmd, lam = np.tile(env.x, (n, 1)), np.tile(env.cmd, (n, 1)), np.zeros((n, K.N_AUG))
        winds, pieces = np.ascontiguousarray(np.broadcast_to(table, (n, *table.shape))), np.full(n, table.shape[0])
        aux, t, x_out, ok = np.empty((n, K.N_AUX)), np.zeros(n), np.empty((n, K.N_AUG)), np.zeros(n, dtype=bool)
        call = partial(plant_step_rows, t, t + env.dt, x, cmd, lam, env.h, env.substeps, plant.prm, winds, pieces,
                       0.0, env.wind_dt, plant.atm, plant.floats, plant.ints, K.workspace(plant.ints), x_out, aux, ok)
        call()
        reps = max(3, 2000 // n)
        start = time.perf_counter()
        for _ in range(reps):
            call()
        out[str(n)] = (time.perf_counter() - start) / reps / n * 1e6
    return out


def child(config: str, seconds: float, repeats: int) -> None:
    if config in ("pendulum", "single"):
        env = gymnasium.make("Pendulum-v1" if config == "pendulum" else PLUNGE_ID)
        steps = 40000 if config == "pendulum" else 3000
        report({"rate": best_rate(step_loop(env, random_actions(env.action_space, steps)), repeats)})
    elif config == "rows":
        report({"rows_us": rows_cost((1, 8, 64, 256))})
    else:
        n, threads = (int(v) for v in config.split(":"))
        report({"rate": batched_rate(n, threads or None, seconds, repeats)})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1, 64, 1024])
    parser.add_argument("--seconds", type=float, default=3.0, help="stepping time per repeat and size")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rows", action="store_true", help="also the per-aircraft cost by rows per call")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    common = ("--seconds", str(args.seconds), "--repeats", str(args.repeats))
    if args.child:
        child(args.child, args.seconds, args.repeats)
        return
    print(machine_report())
    pendulum = run_child(__file__, "pendulum", *common)
    single = run_child(__file__, "single", *common)
    for label, r in (("Pendulum-v1 (gymnasium.make)", pendulum), ("TurbulencePlunge-v0 (gymnasium.make)", single)):
        print(f"{label:38s} {r['rate']:12.0f} steps/s      peak {r['peak_rss_mb']:6.0f} MB")
    passive = {"OMP_WAIT_POLICY": "PASSIVE"}
    runs = ((0, None, "default threads"), (0, passive, "OMP passive wait"), (1, None, "1 thread"))
    for n in args.sizes:
        for threads, env, how in runs:
            r = run_child(__file__, f"{n}:{threads}", *common, env=env)
            label = f"batched N = {n}, {how}"
            print(f"{label:38s} {r['rate']:12.0f} env-steps/s  peak {r['peak_rss_mb']:6.0f} MB  "
                  f"{r['rate'] / single['rate']:6.1f} x single, {r['rate'] / pendulum['rate']:5.2f} x Pendulum, "
                  f"{r['rate'] / TARGET:.3f} x the 1e6 target")
    if args.rows:
        for rows, us in run_child(__file__, "rows", *common)["rows_us"].items():
            print(f"    plant_step_rows, {rows:>4s} rows per call, one thread: {us:7.1f} µs per aircraft-step")
    print(machine_report().splitlines()[1].replace("load average", "load average at the end"))


if __name__ == "__main__":
    main()
