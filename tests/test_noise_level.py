"""turbenv.estimate.timebase.noise_sd: a channel's white noise level under a smooth signal."""

from __future__ import annotations

import numpy as np
import pytest

from turbenv.estimate.timebase import noise_sd


@pytest.mark.parametrize("signal", ["none", "slow, not periodic", "fast", "both"])
def test_noise_level_of_a_4hz_channel(signal: str) -> None:
    t = np.arange(0.0, 300.0, 0.25)
    shapes = {"none": 0.0 * t, "slow, not periodic": np.sin(0.3 * t), "fast": 0.3 * np.sin(1.7 * t),
              "both": np.sin(0.3 * t) + 0.3 * np.sin(1.7 * t)}
    sd = 0.01
    y = shapes[signal] + np.random.default_rng(1).normal(0.0, sd, t.size)
    assert noise_sd(t, y) == pytest.approx(sd, rel=0.15)
