"""The residual (baseline + learned correction) policies, the reward shaping and their specs (agents/residual.py,
agents/spec.py)."""

from __future__ import annotations

from pathlib import Path

import _agents_common  # noqa: F401  (puts the repository on sys.path)
import gymnasium
import numpy as np
import pytest

from agents.envs import make_eval_env
from agents.lqr import LQRPolicy
from agents.metrics import run_episode
from agents.observation import ObservationMap
from agents.policy import StickFixed
from agents.train import train

pytestmark = pytest.mark.rl


def test_residual_with_zero_correction_is_the_lqr(env: gymnasium.Env) -> None:
    from agents.residual import ResidualAction, ResidualPolicy

    lqr = LQRPolicy.from_env(env)
    reference = run_episode(env, lqr, max_steps=80).trajectory
    wrapped = ResidualAction(env, LQRPolicy.from_env(env), scale=0.3)
    obs, _ = wrapped.reset(seed=0)
    got = [obs]
    for _ in range(80):
        obs, *_ = wrapped.step(np.zeros(1, dtype=np.float32))
        got.append(obs)
    np.testing.assert_array_equal(np.array(got)[:, 0], reference.dnz_g.to_numpy())
    zero = ResidualPolicy(LQRPolicy.from_env(env), StickFixed(1), 0.3)
    np.testing.assert_array_equal(run_episode(env, zero, max_steps=80).trajectory.dnz_g, reference.dnz_g)
    # the correction is bounded by the scale and the sum by the action space
    class Full:
        name = "full"

        def reset(self) -> None:
            return None

        def act(self, obs: np.ndarray) -> np.ndarray:
            return np.array([5.0], dtype=np.float32)

    push = ResidualPolicy(StickFixed(1), Full(), 0.3)
    np.testing.assert_array_equal(push.act(obs), np.array([0.3], dtype=np.float32))
    assert ResidualPolicy(lqr, Full(), 0.3).act(np.full_like(obs, -50.0)).item() <= 1.0


def test_shaped_reward_sums_to_the_peak_and_penalises_outside_the_band(env: gymnasium.Env) -> None:
    from agents.observation import FT
    from agents.spec import ShapedReward

    base, _ = _rewards(env)
    shaped, dnz = _rewards(ShapedReward(env, peak_weight=10.0))
    extra = base - shaped
    assert extra.sum() == pytest.approx(10.0 * (np.max(np.abs(dnz)) - abs(dnz[0])), rel=1e-9)
    assert np.all(extra >= -1e-12)
    inside, _ = _rewards(ShapedReward(env, band_weight=1.0, band_ft=1e6))  # nothing leaves a 10^6 ft band
    np.testing.assert_array_equal(inside, base)
    narrow, _ = _rewards(ShapedReward(env, band_weight=0.5, band_ft=2.0))  # a 2 ft band is left within seconds
    obs, _ = env.reset(seed=0)
    excess = []
    for k in range(len(base)):
        obs, *_ = env.step(np.array([0.3 * np.sin(0.2 * k)], dtype=np.float32))
        excess.append(max(0.0, abs(ObservationMap.from_env(env).get(obs, "altitude_dev")) / (2.0 * FT) - 1.0))
    np.testing.assert_allclose(base - narrow, 0.5 * np.square(excess), rtol=1e-9, atol=1e-12)
    assert max(excess) > 0.0


def test_load_term_is_the_power_of_each_steps_load(env: gymnasium.Env) -> None:
    from agents.spec import ShapedReward

    base, _ = _rewards(env)
    shaped, dnz = _rewards(ShapedReward(env, load_weight=0.5, load_power=6.0, load_ref_g=0.02))
    np.testing.assert_allclose(base - shaped, 0.5 * (np.abs(dnz[1:]) / 0.02) ** 6, rtol=1e-9, atol=1e-12)
    assert (base - shaped).max() > 1e-3  # the sine's loads reach the reference


def test_load_options_are_recorded_in_the_spec(monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    from click.testing import CliRunner

    from agents import train as train_module

    seen: list = []
    monkeypatch.setattr(train_module, "train", lambda *a, **k: seen.append(a[-1]) or SimpleNamespace(num_timesteps=1))
    result = CliRunner().invoke(train_module.main, ["--steps", "1", "--out", "unused", "--load-weight", "0.03",
                                                    "--load-power", "4", "--load-ref-g", "0.2"])
    assert result.exit_code == 0, result.output
    assert (seen[0].load_weight, seen[0].load_power, seen[0].load_ref_g) == (0.03, 4.0, 0.2)
    from agents.spec import AgentSpec

    assert AgentSpec.from_dict(seen[0].as_dict()) == seen[0]


def test_band_ft_option_is_recorded_in_the_spec(monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    from click.testing import CliRunner

    from agents import train as train_module

    seen: list = []
    monkeypatch.setattr(train_module, "train", lambda *a, **k: seen.append(a[-1]) or SimpleNamespace(num_timesteps=1))
    result = CliRunner().invoke(train_module.main, ["--steps", "1", "--out", "unused", "--band-ft", "110"])
    assert result.exit_code == 0, result.output
    assert seen[0].band_ft == 110.0


def _rewards(env: gymnasium.Env, steps: int = 120) -> tuple[np.ndarray, np.ndarray]:
    """Rewards of a fixed elevator sine, and Δn_z from the reset on (g)."""
    omap = ObservationMap.from_env(env)
    obs, _ = env.reset(seed=0)
    rewards, dnz = [], [omap.get(obs, "delta_nz_g")]
    for k in range(steps):
        obs, reward, *_ = env.step(np.array([0.3 * np.sin(0.2 * k)], dtype=np.float32))
        rewards.append(reward)
        dnz.append(omap.get(obs, "delta_nz_g"))
    return np.array(rewards), np.array(dnz)


def test_residual_preview_model_loads_back_and_acts_identically(tmp_path: Path, short_wind: Path) -> None:
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    from agents.evaluate import policy_factory
    from agents.residual import ResidualPolicy, combine
    from agents.spec import AgentSpec, spec_of_model

    agent = AgentSpec(residual="lqr", residual_scale=0.2, preview_s=1.0, preview_points=4, peak_weight=5.0)
    model = train("ppo", 1024, seed=4, out=tmp_path, n_envs=1, checkpoint_every=1024, eval_every=10**9,
                  agent=agent)
    assert spec_of_model(tmp_path / "final.zip") == agent
    _, build = policy_factory(str(tmp_path / "final.zip"))
    kwargs = build.env_kwargs
    assert kwargs == {"preview_s": 1.0, "preview_points": 4}
    env = make_eval_env(short_wind, **kwargs)
    assert env.observation_space.shape == (15,)
    policy = build(env)
    assert isinstance(policy, ResidualPolicy) and policy.scale == 0.2
    # the model in memory behind the training normalisation, summed with a fresh LQR by hand
    vec = VecNormalize.load(str(tmp_path / "final_vecnormalize.pkl"), DummyVecEnv([lambda: make_eval_env(
        short_wind, **kwargs)]))
    vec.training = False
    lqr = LQRPolicy.from_env(env)
    policy.reset()
    obs, _ = env.reset(seed=0)
    for _ in range(60):
        a_rl, _ = model.predict(vec.normalize_obs(obs[None]), deterministic=True)
        expected = combine(lqr.act(obs), a_rl[0], 0.2)
        got = policy.act(obs)
        np.testing.assert_array_equal(got, expected)
        obs, *_ = env.step(got)
    # a model without a recorded spec is a plain policy of the default env
    assert spec_of_model(tmp_path / "a" / "b" / "model.zip") == AgentSpec()


def test_base_difference_subtracts_the_base_alone_in_the_same_episode() -> None:
    """With no correction the difference reward is exactly 0 (the shadow flies the same episode: same random
    start, scale, turbulence and gusts); with one, it is the env's reward minus the base's alone in that episode."""
    from agents.spec import AgentSpec
    from agents.train import agent_env

    spec = AgentSpec(residual="lqr", residual_scale=0.3, peak_weight=10.0, base_difference=True)
    env = agent_env("make_train_env", spec.as_dict())
    plain = agent_env("make_train_env", AgentSpec(residual="lqr", residual_scale=0.3, peak_weight=10.0).as_dict())
    env.reset(seed=3)
    for _ in range(80):
        _, reward, terminated, _, info = env.step(np.zeros(1, dtype=np.float32))
        assert reward == 0.0 and not terminated and info["base_reward"] < 0
    env.reset()  # the next episode: another draw, still the same for both
    episode_wind = env.unwrapped.wind
    rewards, bases = [], []
    for _ in range(80):
        *_, reward, _, _, info = env.step(np.ones(1, dtype=np.float32))
        rewards.append(reward)
        bases.append(info["base_reward"])
    np.testing.assert_array_equal(env.shadow.unwrapped.wind.at(np.arange(0.0, 10.0, 0.5)),
                                  episode_wind.at(np.arange(0.0, 10.0, 0.5)))
    assert np.sum(rewards) < 0  # a full nose-down correction costs against the base
    # the base alone in the same episode, flown separately, earns the shadow's rewards
    seed = int(np.random.default_rng([3, 0xBA5E]).integers(2**31 - 1, size=2)[1])
    plain.reset(seed=seed)
    alone = [plain.step(np.zeros(1, dtype=np.float32))[1] for _ in range(80)]
    np.testing.assert_allclose(bases, alone, rtol=0, atol=0)
    with pytest.raises(ValueError, match="residual"):
        AgentSpec(base_difference=True).build(lambda: plain)


def test_log_std_init_option_reaches_train(monkeypatch: pytest.MonkeyPatch) -> None:
    from types import SimpleNamespace

    from click.testing import CliRunner

    from agents import train as train_module

    seen: list = []
    monkeypatch.setattr(train_module, "train", lambda *a, **k: seen.append(k) or SimpleNamespace(num_timesteps=1))
    result = CliRunner().invoke(train_module.main, ["--steps", "1", "--out", "unused", "--log-std-init", "-2.5"])
    assert result.exit_code == 0, result.output
    assert seen[0]["log_std_init"] == -2.5
