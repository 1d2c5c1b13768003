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


def _scaled_file(tmp_path: Path, coefficient: str, factor: float, column: str | None = None) -> Path:
    """The default models' file with one model's rule coefficients (of one input ``column``, or all of them)
    multiplied by ``factor``."""
    d = json.loads(DEFAULT_MODEL.read_text())
    model = d["models"][coefficient]
    coefficients = np.asarray(model["coefficients"], dtype=float)
    if column is None:
        coefficients *= factor
    else:
        coefficients[:, 1 + model["input_names"].index(column)] *= factor  # the intercept comes first
    model["coefficients"] = coefficients.tolist()
    path = tmp_path / f"models_{coefficient}_{column}_{factor:g}.json"
    path.write_text(json.dumps(d))
    return path


def _with_cm_elevator(tmp_path: Path, factor: float) -> FuzzyAerodynamics:
    """The default models with the C_m model's elevator coefficients (every rule) multiplied by ``factor``."""
    return FuzzyAerodynamics.load(_scaled_file(tmp_path, "Cm", factor, "elev"))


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


@pytest.mark.parametrize(("coefficient", "factor", "column", "says"), [
    ("Cm", -1.0, "elev", "the model's elevator pitches the wrong way or not at all"),
    ("CZ", 0.01, None, "no level trim at V_a"),  # a hundredth of the lift: no α holds the weight
])
def test_replay_of_a_model_that_cannot_fly_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], coefficient: str, factor: float, column: str | None,
    says: str,
) -> None:
    from turbenv.cli import main
    from turbenv.paths import DEFAULT_WIND

    model = _scaled_file(tmp_path, coefficient, factor, column)
    out = tmp_path / "replay"
    assert main(["replay", str(DEFAULT_WIND), "--model", str(model), "-o", str(out), "--max-steps", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"turbenv: error: {says}"), err
    assert not out.exists()
