"""The env's configuration dataclasses and the gymnasium.make keywords that map onto them."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

import turbenv  # noqa: F401  (registers the env)
from turbenv.envs.config import KEYWORDS, EnvConfig
from turbenv.envs.plunge import TurbulencePlungeEnv


def test_every_keyword_names_a_field_of_its_section() -> None:
    config = EnvConfig()
    for name, (section, attr) in KEYWORDS.items():
        assert attr in {f.name for f in dataclasses.fields(getattr(config, section))}, name


def test_keywords_land_in_their_sections_and_round_trip() -> None:
    config = EnvConfig.from_kwargs(add_turbulence="dryden", preview_s=2.0, preview_points=4, decision_hz=10.0,
                                   controls=["elevator", "throttle"], reward_weights={"nz": 2.0},
                                   limits={"nz_max": 2.0})
    assert config.randomisation.turbulence == "dryden" and config.preview.points == 4
    assert config.plant.decision_hz == 10.0 and config.controls.controls == ("elevator", "throttle")
    assert config.reward.nz == 2.0 and config.reward.altitude == EnvConfig().reward.altitude
    assert config.limits.nz_max == 2.0
    assert EnvConfig.from_kwargs(**config.as_kwargs()) == config


def test_a_config_and_the_same_keywords_build_the_same_env() -> None:
    kwargs = {"preview_s": 2.0, "preview_points": 8, "controls": ("elevator", "throttle"), "randomize": False}
    by_config = TurbulencePlungeEnv(EnvConfig.from_kwargs(**kwargs))
    by_make = gym.make("turbenv/TurbulencePlunge-v0", **kwargs)
    assert by_config.observation_space == by_make.observation_space
    obs = [env.reset(seed=5)[0] for env in (by_config, by_make)]
    for _ in range(20):
        action = np.array([0.3, -0.2], dtype=np.float32)
        obs = [env.step(action)[0] for env in (by_config, by_make)]
    assert np.array_equal(*obs)


def test_keywords_override_a_given_config() -> None:
    base = EnvConfig.from_kwargs(preview_s=1.0, preview_points=2)
    env = TurbulencePlungeEnv(base, preview_points=4)
    assert env.config.preview.points == 4 and env.config.preview.seconds == 1.0
    assert base.preview.points == 2  # the given config is not changed


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"preview_point": 3}, TypeError, "preview_point"),
    ({"reward_weights": {"altitud": 1.0}}, ValueError, "altitud"),
    ({"integrator": "euler"}, ValueError, "integrator"),
    ({"preview_points": 2}, ValueError, "preview_s"),
    ({"controls": ("aileron",)}, ValueError, "lateral=True"),
    ({"wind_dt": 0.0}, ValueError, "wind_dt"),
])
def test_a_wrong_setting_is_refused_by_name(kwargs: dict, error: type[Exception], match: str) -> None:
    with pytest.raises(error, match=match):
        EnvConfig.from_kwargs(**kwargs)


def test_a_factory_s_fuzzy_plant_is_the_one_the_compiled_step_flies() -> None:
    """A plant factory may hand back another fuzzy plant (here: slower elevator actuators); the env flies that
    plant in its compiled step, as an env built with those plant options does."""
    from dataclasses import replace

    from turbenv.envs.plant import AircraftPlant, PlantConfig
    from turbenv.envs.trim import trim_level

    slow = replace(PlantConfig(), tau_s=(0.4, 0.05, 0.05, 0.1, 1.5))

    def factory(model_plant: AircraftPlant, model_trim: object, config: EnvConfig) -> tuple:
        plant = AircraftPlant(model_plant.aero, slow)
        return plant, trim_level(plant)

    built = [TurbulencePlungeEnv(randomize=False, plant_factory=factory),
             TurbulencePlungeEnv(randomize=False, plant_config=slow), TurbulencePlungeEnv(randomize=False)]
    assert built[0].compiled
    obs = [env.reset(seed=0)[0] for env in built]
    for _ in range(16):
        obs = [env.step(np.array([0.5], dtype=np.float32))[0] for env in built]
    assert np.array_equal(obs[0], obs[1]) and not np.array_equal(obs[0], obs[2])
    for env in built:
        env.close()
