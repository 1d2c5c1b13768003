"""A no-op env with the plunge env's spaces and ``info``: the Python a step through ``gymnasium.make`` costs
whatever its physics (``bench_env.py`` prints its rate as the floor the physics adds to)."""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from turbenv.envs.stepper import INFO_KEYS, O_INFO, O_REWARD

FLOOR_ID = "benchmarks/PlungeFloor-v0"


class PlungeFloorEnv(gymnasium.Env):
    """Steps in no time: the action's shape check and copy into a buffer, the output row's ``tolist``, the
    ``info`` dict of :data:`turbenv.envs.stepper.INFO_KEYS` and the observation's copy, as the plunge env's
    ``step`` does them; nothing else."""

    def __init__(self, n_obs: int = 11, n_act: int = 1) -> None:
        self.observation_space = spaces.Box(-100.0, 100.0, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (n_act,), np.float32)
        self._obs = np.zeros((1, n_obs), dtype=np.float32)
        self._actions = np.zeros((1, n_act))
        self._out = np.zeros((1, O_INFO + len(INFO_KEYS)))
        self._shape = self.action_space.shape

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        return self._obs[0].copy(), {}

    def step(self, action):
        if not (type(action) is np.ndarray and action.shape == self._shape) and np.shape(action) != self._shape:
            raise ValueError(f"action must have shape {self._shape}")
        self._actions[0] = action
        values = self._out[0].tolist()
        info = dict(zip(INFO_KEYS, values[O_INFO:], strict=False))
        return self._obs[0].copy(), values[O_REWARD], False, False, info


def register_floor() -> None:
    """Register :data:`FLOOR_ID` with the plunge env's episode limit (960 steps)."""
    if FLOOR_ID not in gymnasium.registry:
        gymnasium.register(FLOOR_ID, entry_point=PlungeFloorEnv, max_episode_steps=960)
