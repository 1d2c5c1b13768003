"""RL on the standard tools: RL Zoo's hyperparameter files train and replay the plunge env, and RLlib's PPO
runs an iteration on local Ray (each needs its extra: ``turbenv[zoo]``, ``turbenv[rllib]``)."""

from __future__ import annotations

import inspect
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
HYPERPARAMS = REPO / "agents" / "hyperparams"
ENV_ID = "turbenv/TurbulencePlunge-v0"
#: the keys of a zoo hyperparameter file that are the zoo's, not the algorithm's constructor arguments
ZOO_KEYS = {"env_kwargs", "env_wrapper", "n_envs", "n_timesteps", "policy", "normalize"}


def _run(args: list[str], timeout: float = 900) -> str:  # a hang guard, not a speed check
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, *args], cwd=REPO, capture_output=True, text=True, timeout=timeout,
                          env=env)
    assert done.returncode == 0, (done.stdout[-2000:], done.stderr[-3000:])
    return done.stdout


@pytest.mark.rl
@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_zoo_files_hold_the_agents_settings(algo: str) -> None:
    """Each file is the zoo's format for the env and says what ``agents.train`` trains with."""
    import stable_baselines3 as sb3

    from agents.hyperparameters import HYPERPARAMETERS

    settings = yaml.safe_load((HYPERPARAMS / f"{algo}.yml").read_text(encoding="utf-8"))[ENV_ID]
    constructor = set(inspect.signature(getattr(sb3, algo.upper())).parameters)
    assert set(settings) - ZOO_KEYS <= constructor
    policy_kwargs = eval(settings["policy_kwargs"], {"dict": dict})  # the zoo evaluates this string so
    ours = HYPERPARAMETERS[algo]
    assert policy_kwargs == ours["policy_kwargs"]
    assert {k: settings[k] for k in ours if k != "policy_kwargs"} == {k: v for k, v in ours.items()
                                                                      if k != "policy_kwargs"}
    assert Path(REPO, settings["env_kwargs"]["wind_files"]).is_dir() and settings["env_kwargs"]["randomize"]
    assert eval(settings["normalize"]) == {"norm_obs": True, "norm_reward": True, "clip_obs": 10.0}


@pytest.mark.rl
@pytest.mark.slow
def test_the_zoo_trains_and_replays_with_ppo_yml(tmp_path: Path) -> None:
    pytest.importorskip("rl_zoo3")
    common = ["--algo", "ppo", "--env", ENV_ID, "--gym-packages", "turbenv", "-f", str(tmp_path)]
    _run(["-m", "rl_zoo3.train", *common, "-conf", str(HYPERPARAMS / "ppo.yml"), "-n", "256", "--seed", "1",
          "--eval-freq", "-1", "-params", "n_steps:64", "batch_size:32", "n_epochs:1", "n_envs:1"])
    run = tmp_path / "ppo" / "turbenv-TurbulencePlunge-v0_1"
    assert (run / "turbenv-TurbulencePlunge-v0.zip").is_file()
    assert (run / "turbenv-TurbulencePlunge-v0" / "vecnormalize.pkl").is_file()
    out = _run(["-m", "rl_zoo3.enjoy", *common, "--exp-id", "1", "-n", "40", "--no-render", "--deterministic"])
    assert "Loading" in out


@pytest.mark.rl
def test_rllib_trains_an_iteration_on_local_ray() -> None:
    pytest.importorskip("ray.rllib")
    out = _run([str(REPO / "examples" / "train_rllib.py"), "--iterations", "1", "--env-runners", "1",
                "--steps-per-runner", "64", "--minibatch", "32", "--epochs", "1", "--episode-steps", "32",
                "--num-cpus", "2"])
    found = re.search(r"iteration 1: mean episode return (-?\d+\.\d+) \((\d+) env steps\)", out)
    assert found is not None, out
    assert int(found[2]) >= 64


@pytest.mark.rl
def test_the_sweep_trains_its_trials_on_ray_tune(tmp_path: Path) -> None:
    """A one-trial sweep on local Ray Tune: the trial runs agents.train and its best model is published."""
    pytest.importorskip("ray.tune")
    out = _run(["-m", "agents.sweep", "--stage", "train", "--algos", "sac", "--seeds", "0", "--steps", "sac=640",
                "--runs", str(tmp_path / "runs"), "--models", str(tmp_path / "models"), "--concurrent", "1"])
    assert "sac" in out
    assert sorted(p.name for p in (tmp_path / "models" / "sac_s0").iterdir()) == sorted(
        ["best.zip", "best_vecnormalize.pkl", "best.json", "run.json"])
