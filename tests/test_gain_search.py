"""agents/gain_search.py: the batched whole-record flights are the evaluation's, and the search keeps its best."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from agents.evaluate import evaluate
from agents.gain_search import Harness, search

pytestmark = pytest.mark.rl


def test_zero_correction_flies_the_evaluation_of_the_autothrottle_preview_lqr(short_wind: Path) -> None:
    harness = Harness(short_wind, 2)
    rng = np.random.default_rng(0)
    flights = harness.fly(np.vstack([np.zeros(harness.n_obs), 0.05 * rng.standard_normal(harness.n_obs)]))
    table, _ = evaluate(["lqr-preview-throttle"], short_wind)
    assert flights.peak[0, 0] == pytest.approx(table["peak_dnz_g"].item(), rel=1e-6)
    assert flights.max_dh_ft[0, 0] == pytest.approx(table["peak_alt_dev_ft"].item(), rel=1e-4, abs=0.05)
    assert flights.peak[1, 0] != pytest.approx(flights.peak[0, 0], rel=1e-6)  # a correction changes the flight
    assert not flights.terminated.any()


def test_search_keeps_its_lowest_objective(short_wind: Path) -> None:
    harness = Harness(short_wind, 4)
    result = search(harness, generations=2, sigma=0.05, seed=1)
    assert len(result.history) == 2 and result.history[1] <= result.history[0] <= result.base.objective()[0]
    again = harness.fly(np.vstack([result.correction] * 4))
    assert again.objective()[0] == pytest.approx(result.history[-1], rel=1e-9)  # what was kept flies as scored
    with pytest.raises(ValueError, match="even"):
        search(Harness(short_wind, 3), generations=1)


def test_the_searched_law_as_a_policy_flies_what_the_search_scored(short_wind: Path) -> None:
    from agents.searched import SEARCHED_GAINS, load_correction

    harness = Harness(short_wind, 2)
    theta = load_correction(SEARCHED_GAINS, harness.n_obs)  # the shipped correction
    assert np.count_nonzero(theta) == harness.n_obs
    flights = harness.fly(np.vstack([np.zeros(harness.n_obs), theta]))
    table, _ = evaluate(["lqr-preview-throttle", "lqr-preview-searched"], short_wind)
    peaks = table.set_index("policy")["peak_dnz_g"]
    assert peaks["lqr-preview-searched"] == pytest.approx(flights.peak[1, 0], rel=1e-6)
    assert peaks["lqr-preview-searched"] != pytest.approx(peaks["lqr-preview-throttle"], rel=1e-4)
    assert peaks["lqr-preview-throttle"] == pytest.approx(flights.peak[0, 0], rel=1e-6)


def test_a_bad_gains_file_is_named(tmp_path: Path) -> None:
    from agents.searched import load_correction

    corrupt = tmp_path / "gains.npy"
    corrupt.write_bytes(b"not an array")
    with pytest.raises(ValueError, match=r"gains\.npy: not a readable"):
        load_correction(corrupt, 20)
    np.save(tmp_path / "short.npy", np.zeros(19))
    with pytest.raises(ValueError, match=r"short\.npy: expected 20 finite gains.*\(19,\)"):
        load_correction(tmp_path / "short.npy", 20)
    np.save(tmp_path / "nan.npy", np.full(20, np.nan))
    with pytest.raises(ValueError, match="finite"):
        load_correction(tmp_path / "nan.npy", 20)
