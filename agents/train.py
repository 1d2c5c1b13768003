"""Train a stable-baselines3 agent on the plunge env: ``python -m agents.train --algo ppo --steps N --out runs/NAME``.

The training env is :func:`agents.envs.make_train_env` (randomised replay of the training winds with added
turbulence and gusts), vectorised by ``make_vec_env`` (``SubprocVecEnv`` for ``--n-envs`` > 1, else
``DummyVecEnv``; ``--vec native``: all ``--n-envs`` in the batched env, :mod:`agents.vec_train`, 5 times the
steps per second), optionally ``VecFrameStack`` (``--frame-stack K``: the policy sees its last K observations,
oldest first), under ``VecNormalize`` (observations and rewards). ``--residual BASE`` makes the network's action
a bounded correction of a tuned baseline's (:mod:`agents.residual`), ``--preview-s/--preview-points`` give the
policy the wind ahead, ``--peak-weight/--band-weight`` shape the reward (:class:`~agents.spec.AgentSpec`,
recorded in ``run.json``, ``best.json`` and ``final.json``), ``--hp NAME=JSON`` overrides a constructor argument
(e.g. a linear actor with state-dependent exploration, as in agents/README.md). Written to ``--out``:

=====================================  =====================================================================
``checkpoints/rl_model_<N>_steps.zip``  every ``--checkpoint-every`` steps, with ``rl_model_vecnormalize_<N>_steps.pkl``
                                        (and the replay buffer for SAC/TD3)
``best.zip``, ``best_vecnormalize.pkl`` the model with the best validation return so far (each training wind as
                                        recorded, deterministic, every ``--eval-every`` steps); ``best.json``
``final.zip``, ``final_vecnormalize.pkl`` the model at the end; ``final.json``
``logs/from_<N>/progress.csv``          SB3's CSV log of the segment that started at step N (TensorBoard
                                        events in ``tb/`` when tensorboard is installed); episode monitors in
                                        ``monitor/from_<N>/``; validation returns in ``logs/from_<N>/evaluations.npz``
``run.json``                            the command's settings and the wall time of each segment
=====================================  =====================================================================

``--resume`` continues from the newest checkpoint in ``--out`` (model, VecNormalize statistics, replay buffer)
with ``reset_num_timesteps=False``: the step counter goes on from the checkpoint's, up to ``--steps`` in all.
"""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # python agents/train.py: the clone's root

import warnings

import click

from agents import envs
from agents.bases import BASES
from agents.checkpoints import CHECKPOINT_PREFIX, latest_checkpoint
from agents.envs import TRAIN_WINDS, wind_files
from agents.hyperparameters import ALGOS, HYPERPARAMETERS, hyperparameters, parse_overrides
from agents.spec import AgentSpec
from agents.vec_train import make_native_train_env
from turbenv.envs.channels import check_controls
from turbenv.outputs import json_text

# before torch (imported in train()) starts its OpenMP runtime: spinning worker threads steal the envs' core
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


def stacked(venv: Any, frame_stack: int) -> Any:
    """``venv`` under ``VecFrameStack`` when ``frame_stack`` > 1."""
    from stable_baselines3.common.vec_env import VecFrameStack

    return VecFrameStack(venv, frame_stack) if frame_stack > 1 else venv


def agent_env(maker: str, agent: dict[str, Any], **kwargs: Any) -> Any:
    """``agents.envs.<maker>(**kwargs)`` with the agent's preview, reward shaping and residual action
    (:class:`~agents.spec.AgentSpec` given as its dict, which pickles into subprocesses)."""

    spec = AgentSpec.from_dict(agent)
    return spec.build(lambda: getattr(envs, maker)(**spec.env_kwargs(), **kwargs))


def make_envs(n_envs: int, seed: int, winds: str, monitor_dir: Path | None, vec: str = "auto",
              env_kwargs: dict[str, Any] | None = None, frame_stack: int = 1, agent: AgentSpec | None = None,
              recorded: bool = False) -> Any:
    """The vectorised training env (not yet normalised); ``env_kwargs`` go to the env's constructor.
    ``recorded``: the wind files as recorded, in turn (:func:`agents.envs.make_validation_env`), not randomised."""
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    if vec == "native":  # all envs in one batched env (agents.vec_train)

        if frame_stack > 1:
            raise click.UsageError("--vec native does not stack frames (--frame-stack 1)")
        if monitor_dir is not None:
            monitor_dir.mkdir(parents=True, exist_ok=True)
        return make_native_train_env(n_envs, seed, agent or AgentSpec(), winds,
                                     None if monitor_dir is None else str(monitor_dir), recorded,
                                     **(env_kwargs or {}))
    subproc = vec == "subproc" or (vec == "auto" and n_envs > 1)
    kwargs = {"start_method": "fork"} if subproc else None
    spec = (agent or AgentSpec()).as_dict()
    maker = "make_validation_env" if recorded else "make_train_env"
    venv = make_vec_env(agent_env, n_envs=n_envs, seed=seed,
                        env_kwargs={"maker": maker, "agent": spec, "winds": winds, **(env_kwargs or {})},
                        monitor_dir=str(monitor_dir) if monitor_dir else None,
                        vec_env_cls=SubprocVecEnv if subproc else DummyVecEnv, vec_env_kwargs=kwargs)
    return stacked(venv, frame_stack)


def make_callbacks(out: Path, log_dir: Path, algo: str, n_envs: int, checkpoint_every: int, eval_every: int,
                   winds: str, seed: int, total: int, env_kwargs: dict[str, Any] | None = None,
                   frame_stack: int = 1, agent: AgentSpec | None = None, monitored: bool = False) -> list[Any]:
    """Checkpoints, validation with best-model saving, and the progress bar. ``monitored``: the training env is
    under ``VecMonitor`` (``--vec native``), and the validation env gets one too (SB3 syncs the normalisation
    statistics through wrapper stacks of the same shape)."""
    from stable_baselines3.common.callbacks import BaseCallback, CheckpointCallback, EvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize
    from tqdm.auto import tqdm  # deferred: only a progress bar needs it


    class SaveBest(BaseCallback):
        """On a new best validation return: best.zip, best_vecnormalize.pkl, best.json."""

        def _on_step(self) -> bool:
            score = float(self.parent.best_mean_reward)
            self.model.save(out / "best.zip")
            self.model.get_vec_normalize_env().save(str(out / "best_vecnormalize.pkl"))
            (out / "best.json").write_text(json_text({"algo": algo, "steps": int(self.model.num_timesteps),
                                                      "validation_return": score, "agent": spec}))
            return True

    class Progress(BaseCallback):
        """A tqdm bar over the whole run (it starts at the step counter of a resumed run)."""

        def _on_training_start(self) -> None:
            self.bar = tqdm(total=total, initial=int(self.model.num_timesteps), unit="step", smoothing=0.05,
                            mininterval=2.0)

        def _on_step(self) -> bool:
            self.bar.update(self.training_env.num_envs)
            return True

        def _on_training_end(self) -> None:
            self.bar.close()

    spec = (agent or AgentSpec()).as_dict()
    n_val = len(wind_files(winds))
    val = make_vec_env(agent_env, n_envs=1, seed=seed + 10_000,
                       env_kwargs={"maker": "make_validation_env", "agent": spec, "winds": winds, **(env_kwargs or {})})
    if monitored:

        from stable_baselines3.common.vec_env import VecMonitor

        with warnings.catch_warnings():  # its episodes' Monitor statistics are not used
            warnings.filterwarnings("ignore", "The environment is already wrapped with a `Monitor`")
            val = VecMonitor(val)
    val = VecNormalize(stacked(val, frame_stack), training=False, norm_reward=False)
    evaluation = EvalCallback(val, n_eval_episodes=n_val, eval_freq=max(eval_every // n_envs, 1), deterministic=True,
                              callback_on_new_best=SaveBest(), log_path=str(log_dir), verbose=0)
    best = out / "best.json"
    if best.is_file():  # a resumed run keeps its best so far
        evaluation.best_mean_reward = float(json.loads(best.read_text())["validation_return"])
    checkpoints = CheckpointCallback(save_freq=max(checkpoint_every // n_envs, 1), save_path=str(out / "checkpoints"),
                                     name_prefix=CHECKPOINT_PREFIX, save_vecnormalize=True,
                                     save_replay_buffer=algo != "ppo")
    return [checkpoints, evaluation, Progress()]


def build_model(algo: str, venv: Any, seed: int, out: Path, resume_from: tuple[Path, int] | None,
                hp: dict[str, Any] | None = None) -> Any:
    """A new model, or the checkpoint's with its VecNormalize statistics and replay buffer."""
    import stable_baselines3 as sb3  # deferred: the rl extra (torch) only when training
    from stable_baselines3.common.vec_env import VecNormalize  # deferred: as above

    cls = getattr(sb3, algo.upper())
    hp = hp or HYPERPARAMETERS[algo]
    if resume_from is None:  # the reward normalisation discounts as the algorithm does (an --hp gamma too)
        env = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=hp["gamma"])
        return cls("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **hp)
    path, steps = resume_from
    stats = path.with_name(f"{CHECKPOINT_PREFIX}_vecnormalize_{steps}_steps.pkl")
    env = VecNormalize.load(str(stats), venv)
    env.training = True
    model = cls.load(str(path), env=env, device="cpu")
    buffer = path.with_name(f"{CHECKPOINT_PREFIX}_replay_buffer_{steps}_steps.pkl")
    if algo != "ppo" and buffer.is_file():
        model.load_replay_buffer(str(buffer))
    return model


def configure_logger(model: Any, out: Path) -> Path:
    """CSV (and TensorBoard when installed) logs of this segment, in ``logs/from_<step>``."""
    from stable_baselines3.common.logger import configure

    folder = out / "logs" / f"from_{int(model.num_timesteps)}"
    logger = configure(str(folder), ["csv"])
    try:  # one TensorBoard folder for the whole run: its steps continue on resume
        import tensorboard  # noqa: F401
        from stable_baselines3.common.logger import TensorBoardOutputFormat

        logger.output_formats.append(TensorBoardOutputFormat(str(out / "tb")))
    except ImportError:
        pass
    model.set_logger(logger)
    return folder


def train(algo: str, steps: int, seed: int, out: Path, n_envs: int = 2, resume: bool = False,
          checkpoint_every: int = 50_000, eval_every: int = 50_000, winds: str | None = None,
          vec: str = "auto", reward_weights: dict[str, float] | None = None, frame_stack: int = 1,
          agent: AgentSpec | None = None, log_std_init: float | None = None, n_steps: int | None = None,
          batch_size: int | None = None, overrides: dict[str, Any] | None = None, recorded: bool = False) -> Any:
    """Train (or resume) and save; returns the model. See the module docstring.

    ``reward_weights`` override the env's reward weights (``turbenv.envs.reward.RewardWeights``) in training
    and validation; ``agent`` sets the residual base, the preview and the reward shaping
    (:class:`~agents.spec.AgentSpec`); ``recorded`` trains on the wind files as recorded. A resumed run keeps
    those and the ``frame_stack`` it was started with.
    """
    import torch  # deferred: the rl extra


    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    torch.set_num_threads(1)  # small networks: one thread is faster, and leaves the other core to the envs
    winds = str(winds or TRAIN_WINDS)
    out.mkdir(parents=True, exist_ok=True)
    run_file = out / "run.json"
    run = json.loads(run_file.read_text()) if run_file.is_file() else {}
    resume_from = latest_checkpoint(out) if resume else None
    if resume and resume_from is None:
        click.echo(f"no checkpoint in {out / 'checkpoints'}: starting afresh", err=True)
    if resume_from is not None and run.get("algo", algo) != algo:
        raise click.UsageError(f"{out} holds a {run['algo']} run, not {algo}")
    if resume_from is not None:
        reward_weights = run.get("reward_weights") or None
        frame_stack = int(run.get("frame_stack", 1))
        recorded = run.get("train_winds") == "recorded"
        agent = AgentSpec.from_dict(run.get("agent"))
    agent = agent or AgentSpec()
    env_kwargs = {"reward_weights": reward_weights} if reward_weights else {}
    first = 0 if resume_from is None else resume_from[1]
    venv = make_envs(n_envs, seed + first, winds, out / "monitor" / f"from_{first}", vec, env_kwargs, frame_stack,
                     agent, recorded)
    hp = hyperparameters(algo, log_std_init, n_steps, batch_size, overrides)
    model = build_model(algo, venv, seed, out, resume_from, hp)
    log_dir = configure_logger(model, out)
    start = int(model.num_timesteps)
    run.update({"algo": algo, "steps": steps, "seed": seed, "n_envs": n_envs, "vec": vec, "winds": winds,
                "reward_weights": reward_weights or {}, "frame_stack": frame_stack, "agent": agent.as_dict(),
                "train_winds": "recorded" if recorded else "randomized",
                "hyperparameters": run.get("hyperparameters", hp) if resume_from else hp,
                "checkpoint_every": checkpoint_every,
                "eval_every": eval_every})
    segments = run.setdefault("segments", [])
    t0 = time.perf_counter()
    if steps > start:
        callbacks = make_callbacks(out, log_dir, algo, n_envs, checkpoint_every, eval_every, winds, seed, steps,
                                   env_kwargs, frame_stack, agent, monitored=vec == "native")
        model.learn(total_timesteps=steps - start, callback=callbacks, reset_num_timesteps=False)
    wall = time.perf_counter() - t0
    segments.append({"from_step": start, "to_step": int(model.num_timesteps), "wall_s": round(wall, 1),
                     "log": str(log_dir)})
    run["wall_s_total"] = round(sum(s["wall_s"] for s in segments), 1)
    model.save(out / "final.zip")
    model.get_vec_normalize_env().save(str(out / "final_vecnormalize.pkl"))
    (out / "final.json").write_text(json_text({"algo": algo, "steps": int(model.num_timesteps),
                                               "agent": agent.as_dict()}))
    run_file.write_text(json_text(run))
    model.get_env().close()
    model.logger.close()  # its CSV (and TensorBoard) files
    return model


@click.command()
@click.option("--algo", type=click.Choice(ALGOS), default="ppo", show_default=True)
@click.option("--steps", type=int, required=True, help="Total environment steps (a resumed run counts on).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--out", type=click.Path(file_okay=False), required=True, help="Run folder, e.g. runs/ppo.")
@click.option("--n-envs", type=int, default=2, show_default=True, help="Parallel envs.")
@click.option("--resume", is_flag=True, help="Continue from the newest checkpoint in --out.")
@click.option("--checkpoint-every", type=int, default=50_000, show_default=True, help="Steps between checkpoints.")
@click.option("--eval-every", type=int, default=50_000, show_default=True, help="Steps between validations.")
@click.option("--winds", default=None, help="Training wind files (default: turbenv's winds/train).")
@click.option("--train-winds", type=click.Choice(["randomized", "recorded"]), default="randomized", show_default=True,
              help="Training episodes: drawn with turbulence and gusts, or each wind file in turn as recorded.")
@click.option("--vec", type=click.Choice(["auto", "dummy", "subproc", "native"]), default="auto", show_default=True,
              help="VecEnv class (auto: SubprocVecEnv for more than one env; native: the batched env, "
                   "agents.vec_train).")
@click.option("--reward-weight", "reward_weight", multiple=True, metavar="NAME=VALUE",
              help="Override one of the env's reward weights (nz, altitude, pitch, roll, control, control_rate).")
@click.option("--frame-stack", type=click.IntRange(min=1), default=1, show_default=True,
              help="Observations the policy sees (VecFrameStack).")
@click.option("--residual", type=click.Choice(list(BASES)), default=None,
              help="Learn a correction to this tuned baseline's action (agents.residual).")
@click.option("--residual-scale", type=click.FloatRange(min=0.0, min_open=True), default=0.3, show_default=True,
              help="Largest correction, action units.")
@click.option("--preview-s", type=click.FloatRange(min=0.0), default=0.0, show_default=True,
              help="Wind preview horizon, s (a forward-looking lidar; with --preview-points).")
@click.option("--preview-points", type=click.IntRange(min=0), default=0, show_default=True,
              help="Wind samples ahead in the observation.")
@click.option("--peak-weight", type=float, default=0.0, show_default=True,
              help="Reward shaping: weight on the growth of the episode's peak |dnz| (g).")
@click.option("--band-weight", type=float, default=0.0, show_default=True,
              help="Reward shaping: weight on (|dh|/band - 1)^2 outside the altitude band.")
@click.option("--band-ft", type=click.FloatRange(min=0.0, min_open=True), default=150.0, show_default=True,
              help="Reward shaping: half-width of the altitude band, ft (below 150: the term starts before the limit).")
@click.option("--load-weight", type=click.FloatRange(min=0.0), default=0.0, show_default=True,
              help="Reward shaping: weight on (|dnz|/load-ref-g)^load-power every step (a stand-in for the peak).")
@click.option("--load-power", type=click.FloatRange(min=1.0), default=6.0, show_default=True,
              help="Reward shaping: the power of the load term.")
@click.option("--load-ref-g", type=click.FloatRange(min=0.0, min_open=True), default=0.1, show_default=True,
              help="Reward shaping: the load term's reference |dnz|, g.")
@click.option("--controls", default="elevator", show_default=True,
              help="The env's action channels, comma separated (e.g. elevator,throttle: an autothrottle too).")
@click.option("--residual-channels", default=None,
              help="With --residual: the channels the network corrects, comma separated (default: all of --controls).")
@click.option("--log-std-init", type=float, default=None,
              help="PPO: the initial log standard deviation of the actions (default -1, HYPERPARAMETERS).")
@click.option("--n-steps", type=click.IntRange(min=1), default=None,
              help="PPO: rollout steps per env (default 1024, HYPERPARAMETERS).")
@click.option("--batch-size", type=click.IntRange(min=1), default=None, help="Minibatch size (default 256).")
@click.option("--hp", "hp_items", multiple=True, metavar="NAME=JSON",
              help='Override a constructor argument, e.g. --hp use_sde=true --hp \'policy_kwargs={"net_arch": []}\'.')
@click.option("--base-difference", is_flag=True,
              help="With --residual: train on the reward minus the base's own in the same episode (a shadow env).")
def main(algo: str, steps: int, seed: int, out: str, n_envs: int, resume: bool, checkpoint_every: int,
         eval_every: int, winds: str | None, vec: str, reward_weight: tuple[str, ...], frame_stack: int,
         residual: str | None, residual_scale: float, preview_s: float, preview_points: int, peak_weight: float,
         band_weight: float, band_ft: float, controls: str, residual_channels: str | None,
         base_difference: bool, log_std_init: float | None, n_steps: int | None, batch_size: int | None,
         load_weight: float, load_power: float, load_ref_g: float, hp_items: tuple[str, ...], train_winds: str) -> None:
    """Train a stable-baselines3 agent on the plunge env (see the module docstring for what is written)."""
    weights = {}
    for item in reward_weight:
        name, sep, value = item.partition("=")
        try:
            weights[name.strip()] = float(value)
        except ValueError:
            sep = ""
        if not sep:
            raise click.BadParameter(f"{item!r} is not NAME=VALUE", param_hint="--reward-weight")

    try:
        channels = check_controls(c.strip() for c in controls.split(",") if c.strip())
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--controls") from None
    corrected = None
    if residual_channels is not None:
        corrected = tuple(c.strip() for c in residual_channels.split(",") if c.strip())
        if residual is None or not corrected or any(c not in channels for c in corrected):
            raise click.BadParameter(f"needs --residual and names among --controls ({', '.join(channels)}), got "
                                     f"{residual_channels!r}", param_hint="--residual-channels")
    if base_difference and residual is None:
        raise click.BadParameter("needs --residual", param_hint="--base-difference")
    agent = AgentSpec(residual, residual_scale, preview_s, preview_points, peak_weight, band_weight, band_ft,
                      channels, corrected, base_difference, load_weight, load_power, load_ref_g)
    t0 = time.perf_counter()
    model = train(algo, steps, seed, Path(out), n_envs, resume, checkpoint_every, eval_every, winds, vec,
                  weights or None, frame_stack, agent, log_std_init=log_std_init, n_steps=n_steps,
                  batch_size=batch_size, overrides=parse_overrides(algo, hp_items), recorded=train_winds == "recorded")
    click.echo(f"{algo}: {model.num_timesteps} steps in {Path(out)} ({time.perf_counter() - t0:.0f} s wall)")


if __name__ == "__main__":
    main()
