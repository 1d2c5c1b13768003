"""Benchmark: env-steps per second of the native batched env at N = 64, 256, 1024, against the single env, Pendulum
and SB3's SubprocVecEnv of the same env.

Run ``python benchmarks/bench_vector.py [--sizes 64 256 1024] [--seconds S] [--repeats R] [--subproc N]``. The
batched env is ``gymnasium.make_vec("turbenv/TurbulencePlunge-v0", num_envs=N, vectorization_mode=
"vector_entry_point")`` (default arguments: elevator only, the registered 960-step limit), stepped with uniformly
random actions drawn up front (seed 0), autoresetting as episodes end, with numba's default threads (one per
core, waiting passively between parallel regions) and with one thread, each in its own interpreter (its peak
resident memory is reported). The references, measured in the same run by the same random-action loop: the
single env and ``Pendulum-v1`` through ``gymnasium.make``, and stable-baselines3's ``SubprocVecEnv`` of
``--subproc`` single envs (one process each, the usual way to run many envs).

What bounds it: an aircraft-step is one row of the compiled step (:mod:`turbenv.envs.stepper`: 8 plant
evaluations and the step's arithmetic), then the env's array work (info arrays, autoresets in Python).
"""

from __future__ import annotations

import argparse
import sys
import time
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


def subproc_rate(n: int, seconds: float, repeats: int) -> float:
    """Best-of-``repeats`` env-steps/s of SB3's SubprocVecEnv of ``n`` single envs (gymnasium.make)."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = make_vec_env(PLUNGE_ID, n_envs=n, seed=0, vec_env_cls=SubprocVecEnv,
                        vec_env_kwargs={"start_method": "forkserver"})
    venv.reset()
    probe = time.perf_counter()
    for _ in range(5):  # the workers load the compiled step from numba's cache
        venv.step(np.array([venv.action_space.sample() for _ in range(n)]))
    per_step = max(time.perf_counter() - probe, 1e-4) / 5
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1.0, 1.0, (max(3, int(seconds / per_step)), n, 1)).astype(np.float32)

    def run() -> int:
        for a in actions:
            venv.step(a)
        return len(actions) * n

    rate = best_rate(run, repeats)
    venv.close()
    return rate


def child(config: str, seconds: float, repeats: int) -> None:
    if config in ("pendulum", "single"):
        env = gymnasium.make("Pendulum-v1" if config == "pendulum" else PLUNGE_ID)
        steps = 40000 if config == "pendulum" else 20000
        report({"rate": best_rate(step_loop(env, random_actions(env.action_space, steps)), repeats)})
    elif config.startswith("subproc"):
        report({"rate": subproc_rate(int(config.split(":")[1]), seconds, repeats)})
    else:
        n, threads = (int(v) for v in config.split(":"))
        report({"rate": batched_rate(n, threads or None, seconds, repeats)})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[64, 256, 1024])
    parser.add_argument("--seconds", type=float, default=3.0, help="stepping time per repeat and size")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--subproc", type=int, default=4, help="processes of the SubprocVecEnv reference (0: none)")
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
        print(f"{label:40s} {r['rate']:12.0f} steps/s      peak {r['peak_rss_mb']:6.0f} MB")
    print(f"single env / Pendulum-v1: {single['rate'] / pendulum['rate']:.2f} x (target 2 x)")
    rows = [(f"SB3 SubprocVecEnv, {args.subproc} processes", f"subproc:{args.subproc}")] if args.subproc else []
    for n in args.sizes:
        rows += [(f"batched N = {n}, default threads", f"{n}:0"), (f"batched N = {n}, 1 thread", f"{n}:1")]
    for label, config in rows:
        r = run_child(__file__, config, *common)
        print(f"{label:40s} {r['rate']:12.0f} env-steps/s  peak {r['peak_rss_mb']:6.0f} MB  "
              f"{r['rate'] / single['rate']:6.1f} x single, {r['rate'] / pendulum['rate']:6.2f} x Pendulum "
              f"(target 20 x), {r['rate'] / TARGET:.3f} x the 1e6 target")
    print(machine_report().splitlines()[1].replace("load average", "load average at the end"))


if __name__ == "__main__":
    main()
