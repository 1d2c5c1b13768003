"""Test configuration: hypothesis runs derandomized under CI, so a CI run is reproducible; the agents tests' fixtures
(imported lazily: the agents need the ``rl`` extra)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")


@pytest.fixture(scope="module")
def short_wind(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The agents tests' quick episode: the first 30 s of a training wind."""
    from _agents_common import short_wind_file

    return short_wind_file(tmp_path_factory)


@pytest.fixture(scope="module")
def env():
    """The agents tests' evaluation env on a training wind."""
    from _agents_common import training_wind_env

    return training_wind_env()
