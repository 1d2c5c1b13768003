"""Benchmark: steps per second of ``turbenv/TurbulencePlunge-v0`` against ``Pendulum-v1``, both via gymnasium.make.

Run ``python benchmarks/bench_env.py [--steps N] [--repeats R] [--model MODEL.json]`` (``--model``: a model
file of ``turbenv fit-aero`` instead of the shipped one, for every turbenv variant). Every env runs the same
loop: uniformly random actions drawn up front from its action space (seed 0), reset when an episode ends (the
resets are timed too), the best of R runs after a warm-up run (which also compiles the step, or loads it from
numba's cache). Each configuration runs in its own interpreter, which reports its peak resident memory.

Variants: the default env (elevator only, symmetric flight), three channels with a 4-point gust preview, the
reference integration scheme (``integrator="reference"``, the scheme of earlier versions) and the full 6-DOF
plant (``lateral=True``; with the shipped model's lateral-directional derivatives, identified from a record
without lateral motion, that plant diverges within seconds, so its figure includes many resets).

A decision step is one compiled call (:mod:`turbenv.envs.stepper`): commands, 2 Lawson-RK4 steps of the
airframe with the actuators in closed form (7 plant evaluations: the first stage is the previous step's end),
one evaluation with damping, observation, reward, termination and info values. The default variant's
breakdown times that call alone (and with its row skipped: the call and its arguments), the env's step
without Gymnasium's wrappers, the reset (a record's track reused; with added turbulence a track is built),
and one plant evaluation without and with damping in a compiled loop, with the time of each of its parts
alone. A no-op env with the same spaces and ``info`` (``_floor.py``) gives the Python a step costs whatever
its physics, and what the 2 x target leaves for the compiled call.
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

VARIANTS: dict[str, dict] = {
    "default": {},
    "preview": {"controls": ("elevator", "dlc", "throttle"), "preview_s": 2.0, "preview_points": 4},
    "reference": {"integrator": "reference"},
    "lateral": {"lateral": True},
}
LABELS = {"default": "TurbulencePlunge-v0 (default)", "preview": "  elevator+dlc+throttle, preview 4",
          "reference": "  integrator='reference' (5 steps)", "lateral": "  lateral=True (6-DOF)"}


def child(config: str, steps: int, repeats: int, model: str | None) -> None:
    if config == "pendulum":
        env = gymnasium.make("Pendulum-v1")
    elif config == "floor":
        from _floor import FLOOR_ID, register_floor

        register_floor()
        env = gymnasium.make(FLOOR_ID)
    else:
        env = gymnasium.make("turbenv/TurbulencePlunge-v0", **VARIANTS[config], **({"model": model} if model else {}))
    rate = best_rate(step_loop(env, random_actions(env.action_space, steps)), repeats)
    result = {"steps_per_s": rate}
    if config == "default":
        from _plant_loop import function_ns

        result["breakdown_us"] = breakdown(env.unwrapped)
        result["functions_ns"] = function_ns()
    report(result)


def breakdown(env) -> dict[str, float]:
    """Per-call time (µs) of the step's parts and of resets."""
    from _plant_loop import PARTS, evaluation_us  # imported here: the Pendulum child stays without numba

    from turbenv.envs import stepper as S

    action = np.zeros(env.action_space.shape, dtype=np.float32)

    def skipped() -> None:  # the compiled call with its row skipped: the call and its arguments alone
        env._buffers.st[0, S.S_SKIP] = 1.0
        env._buffers.rows(0, 1, 0)
        env._buffers.st[0, S.S_SKIP] = 0.0

    parts = {
        "compiled step alone (stepper.rows)": lambda: env._buffers.rows(0, 1, 0),
        "  of which the call, its row skipped": skipped,
        "env.step (unwrapped)": lambda: env.step(action),
        "env.reset (record's track reused)": lambda: env.reset(),
        "env.reset with Dryden turbulence": lambda: env.reset(options={"add_turbulence": "dryden"}),
    }
    out = {}
    for name, fn in parts.items():
        env.reset(seed=1)
        fn()
        n = 200 if "turbulence" in name else 2000
        start = time.perf_counter()
        for k in range(n):
            if k % 400 == 399 and "reset" not in name:
                env.reset()
            fn()
        out[name] = (time.perf_counter() - start) / n * 1e6
    env.reset(seed=1)
    out["one plant evaluation (compiled loop)"] = evaluation_us(env, False)
    for part in range(1, len(PARTS)):
        out[f"  {PARTS[part]}"] = evaluation_us(env, False, part)
    out["one plant evaluation with damping"] = evaluation_us(env, True)
    out["  fuzzy coefficients (with the rows at α ± δ)"] = evaluation_us(env, True, 2)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--model", default=None, help="A model file instead of the shipped one.")
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        steps = 10 * args.steps if args.child in ("pendulum", "floor") else args.steps
        child(args.child, steps, args.repeats, args.model)
        return
    print(machine_report())
    model = ["--model", args.model] if args.model else []
    if args.model:
        print(f"model: {args.model}")
    pendulum = run_child(__file__, "pendulum", "--steps", str(args.steps), "--repeats", str(args.repeats))
    print(f"{'Pendulum-v1':36s} {pendulum['steps_per_s']:10.0f} steps/s  peak {pendulum['peak_rss_mb']:5.0f} MB")
    floor = run_child(__file__, "floor", "--steps", str(args.steps), "--repeats", str(args.repeats))
    budget = 1e6 / (2.0 * pendulum["steps_per_s"]) - 1e6 / floor["steps_per_s"]
    print(f"{'  no-op env, same spaces and info':36s} {floor['steps_per_s']:10.0f} steps/s  "
          f"({1e6 / floor['steps_per_s']:.1f} µs a step; 2 x Pendulum-v1 leaves {budget:.1f} µs for the physics)")
    for config in VARIANTS:
        r = run_child(__file__, config, "--steps", str(args.steps), "--repeats", str(args.repeats), *model)
        print(f"{LABELS[config]:36s} {r['steps_per_s']:10.0f} steps/s  peak {r['peak_rss_mb']:5.0f} MB  "
              f"({r['steps_per_s'] / pendulum['steps_per_s']:.3f} x Pendulum-v1; target 2 x)")
        for name, us in r.get("breakdown_us", {}).items():
            print(f"    {name:44s} {us:8.2f} µs")
        for name, ns in r.get("functions_ns", {}).items():
            print(f"    {'one scalar ' + name + ' (compiled loop)':44s} {ns:8.1f} ns")
    print(machine_report().splitlines()[1].replace("load average", "load average at the end"))


if __name__ == "__main__":
    main()
