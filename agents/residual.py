"""Residual policies: a classical controller's action plus a bounded learned correction.

The env sees ``clip(u_base(obs) + scale · clip(a, -1, 1), -1, 1)``, with ``u_base`` a baseline of
:mod:`agents` (by default the tuned LQR) and ``a`` the agent's action. With ``a = 0`` the loop is the baseline's
exactly, so a freshly initialised PPO (its mean action is about zero) starts at the baseline's performance and
learns a correction on top; ``scale`` bounds what the correction can do (and its exploration noise).

- :class:`ResidualAction`, a Gymnasium wrapper for training: the agent's action is the correction;
- :class:`ResidualPolicy`, the same sum as a :class:`~agents.policy.Policy` for evaluation (a trained
  correction, e.g. an :class:`~agents.policy.SB3Policy`, on a freshly built baseline);
- :data:`BASES`, the baselines by name.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from agents.policy import Policy, clip_action


def _lqr(env: Any) -> Policy:
    from agents.lqr import LQRPolicy

    return LQRPolicy.from_env(env)


def _lqr_preview(env: Any) -> Policy:
    from agents.preview_lqr import PreviewLQRPolicy

    return PreviewLQRPolicy.from_env(env)


def _pid(env: Any) -> Policy:
    from agents.pid import PIDDamper

    return PIDDamper.from_env(env)


BASES: dict[str, Callable[[Any], Policy]] = {"lqr": _lqr, "lqr-preview": _lqr_preview, "pid": _pid}
"""Baseline name -> env -> the tuned baseline (``agents/gains.json``) for that env (``lqr-preview`` needs an
env with a wind preview)."""


def base_policy(name: str, env: Any) -> Policy:
    """The baseline ``name`` of :data:`BASES` built for ``env`` (ValueError if unknown)."""
    if name not in BASES:
        raise ValueError(f"unknown residual base {name!r} (known: {', '.join(BASES)})")
    return BASES[name](env)


def combine(base_action: np.ndarray, correction: np.ndarray, scale: float) -> np.ndarray:
    """``clip(base_action + scale · clip(correction, -1, 1), -1, 1)`` as float32."""
    u = np.asarray(base_action, dtype=np.float64)
    a = np.clip(np.asarray(correction, dtype=np.float64).reshape(u.shape), -1.0, 1.0)
    return clip_action(u + float(scale) * a, u.size)


class ResidualAction(gym.Wrapper):
    """The agent's action as a bounded correction to a baseline's (see the module docstring).

    Parameters
    ----------
    env
        A plunge env (any wrapper of one).
    base
        The baseline :class:`~agents.policy.Policy` (reset with the env, fed the env's observations), or a
        name of :data:`BASES`.
    scale
        Largest correction, in action units (> 0).
    """

    def __init__(self, env: gym.Env, base: Policy | str = "lqr", scale: float = 0.3) -> None:
        super().__init__(env)
        if not scale > 0:
            raise ValueError(f"the residual scale must be positive, got {scale}")
        self.base = base_policy(base, env) if isinstance(base, str) else base
        self.scale = float(scale)
        self._obs: np.ndarray | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.base.reset()
        self._obs = obs
        return obs, info

    def step(self, action: np.ndarray):
        if self._obs is None:
            raise RuntimeError("step() before reset()")
        applied = combine(self.base.act(self._obs), action, self.scale)
        obs, reward, terminated, truncated, info = self.env.step(applied)
        self._obs = obs
        return obs, reward, terminated, truncated, {**info, "applied_action": applied}


class ResidualPolicy:
    """``combine(base.act(obs), correction.act(obs), scale)`` as a :class:`~agents.policy.Policy`."""

    def __init__(self, base: Policy, correction: Policy, scale: float, name: str | None = None) -> None:
        self.base = base
        self.correction = correction
        self.scale = float(scale)
        self.name = name or f"{base.name}+{correction.name}"

    def reset(self) -> None:
        self.base.reset()
        self.correction.reset()

    def act(self, obs: np.ndarray) -> np.ndarray:
        return combine(self.base.act(obs), self.correction.act(obs), self.scale)
