"""Rolling an env through a fixed action sequence (shared by the env tests)."""

from __future__ import annotations

from typing import Any

import numpy as np


def rollout(env: Any, actions: np.ndarray, **reset: Any) -> tuple[np.ndarray, list[dict], np.ndarray]:
    """Observations, infos and augmented states after each action (stops at the episode's end)."""
    obs, info = env.reset(**reset)
    out, infos, states = [obs], [info], [env.x.copy()]
    for a in actions:
        obs, _, terminated, truncated, info = env.step(a)
        out.append(obs)
        infos.append(info)
        states.append(env.x.copy())
        if terminated or truncated:
            break
    return np.array(out), infos, np.array(states)
