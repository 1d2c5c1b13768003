"""Shared set-up of the agents tests: the repository on sys.path (agents is not an installed package), a
training wind, and what the fixtures of both agents test modules return."""

from __future__ import annotations

import sys
from pathlib import Path

import gymnasium
import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # agents is a package of the repository, not of the installed turbenv
    sys.path.insert(0, str(REPO))

from agents.envs import TRAIN_WINDS, make_eval_env  # noqa: E402

WIND = TRAIN_WINDS / "cat_severe_s101.csv"


def short_wind_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The first 30 s of a training wind (a quick episode)."""
    frame = pd.read_csv(WIND)
    path = tmp_path_factory.mktemp("wind") / "short.csv"
    frame[frame.time_s <= 30.0].to_csv(path, index=False)
    return path


def training_wind_env() -> gymnasium.Env:
    """The evaluation env on :data:`WIND`."""
    return make_eval_env(WIND)
