"""The env refuses a plant whose elevator cannot fly it: the C_m model of a record whose elevator hardly moved
(stick fixed) carries the recorder's noise as C_mδe, of either sign -- on the validation's Dryden light record
+3.0 per rad, which made the env pitch nose up for a trailing-edge-down elevator."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.envs.trim import elevator_power
from turbenv.paths import DEFAULT_MODEL


def _with_cm_elevator(tmp_path: Path, factor: float) -> FuzzyAerodynamics:
    """The default models with the C_m model's elevator coefficients (every rule) multiplied by ``factor``."""
    d = json.loads(DEFAULT_MODEL.read_text())
    cm = d["models"]["Cm"]
    k = 1 + cm["input_names"].index("elev")  # the intercept comes first
    coefficients = np.asarray(cm["coefficients"], dtype=float)
    coefficients[:, k] *= factor
    cm["coefficients"] = coefficients.tolist()
    path = tmp_path / f"models_{factor:g}.json"
    path.write_text(json.dumps(d))
    return FuzzyAerodynamics.load(path)


def test_the_default_models_elevator_pitches_the_nose_down() -> None:
    env = TurbulencePlungeEnv()
    assert elevator_power(env.plant, env.trim.state, env.trim.command) < -0.5  # 1/s² per rad


def test_a_reversed_elevator_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="the model's elevator pitches the wrong way or not at all"):
        TurbulencePlungeEnv(model=_with_cm_elevator(tmp_path, -1.0))


def test_an_elevator_without_effect_is_refused(tmp_path: Path) -> None:
    """Trimmed by α and the thrust line's moment, or not at all: either way the message names the elevator."""
    with pytest.raises((ValueError, RuntimeError), match=r"elevator pitches the wrong way or not at all|"
                                                          r"does not move with the elevator \(C_mδe = 0"):
        TurbulencePlungeEnv(model=_with_cm_elevator(tmp_path, 0.0))
