"""Gymnasium environments: ``turbenv/TurbulencePlunge-v0`` (plunge mitigation in a replayed turbulence field).

Importing :mod:`turbenv` registers the environments (:func:`register_envs`), so that
``gymnasium.make("turbenv/TurbulencePlunge-v0", ...)`` works after ``import turbenv``, and
``gymnasium.make_vec(..., vectorization_mode="vector_entry_point")`` builds the native batched env
(:mod:`turbenv.envs.plunge_vector`).
"""

from __future__ import annotations

PLUNGE_ID = "turbenv/TurbulencePlunge-v0"
MAX_EPISODE_STEPS = 960
"""120 s at the default 8 Hz decision rate."""


JSBSIM_PLUNGE_ID = "turbenv/TurbulencePlunge-JSBSim-v0"
"""The same env on JSBSim's 737 (registered when the jsbsim package is installed; imported on construction)."""


def register_envs() -> None:
    """Register the turbenv environments with Gymnasium (idempotent)."""
    import importlib.util  # deferred: registration runs once, when turbenv is imported

    import gymnasium  # deferred: as above

    if JSBSIM_PLUNGE_ID not in gymnasium.registry and importlib.util.find_spec("jsbsim") is not None:
        gymnasium.register(
            id=JSBSIM_PLUNGE_ID,
            entry_point="turbenv.jsbsim.env:TurbulencePlungeJSBSimEnv",
            max_episode_steps=MAX_EPISODE_STEPS,
        )
    if PLUNGE_ID in gymnasium.registry:
        return
    gymnasium.register(
        id=PLUNGE_ID,
        entry_point="turbenv.envs.plunge:TurbulencePlungeEnv",
        vector_entry_point="turbenv.envs.plunge_vector:TurbulencePlungeVectorEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )


__all__ = ["JSBSIM_PLUNGE_ID", "MAX_EPISODE_STEPS", "PLUNGE_ID", "register_envs"]
