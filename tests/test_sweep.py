"""The policy sweep: its held-out wind set, the bootstrap intervals, the headline table and the trial commands."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from agents.heldout_set import HELDOUT_SET, KEEP, class_of
from agents.stats import bootstrap_means, mean_ci
from agents.sweep import BASELINES, RECIPES, headline, train_command

REPO = Path(__file__).resolve().parents[1]


def _seeds_of(script: Path) -> set[int]:
    return {int(s) for s in re.findall(r"--seed (\d+)", script.read_text())}


def test_the_heldout_set_is_large_and_shares_no_seed_with_training_or_tuning() -> None:
    assert len(HELDOUT_SET) >= 40
    assert len({f.name for f in HELDOUT_SET}) == len(HELDOUT_SET)
    used = _seeds_of(REPO / "turbenv/data/winds/make_winds.sh")  # training and the small held-out set
    assert used and not used & {f.seed for f in HELDOUT_SET}
    assert {"cat-onset", "mountain-wave", "multi-level"} <= {f.scenario for f in HELDOUT_SET}  # never trained on


def test_every_heldout_wind_is_there_with_the_env_columns() -> None:
    folder = REPO / "agents/winds/sweep"
    for flight in HELDOUT_SET:
        frame = pd.read_csv(folder / f"{flight.name}.csv")
        assert list(frame.columns) == list(KEEP)
        assert frame.time_s.iloc[-1] == pytest.approx(flight.duration_s, abs=1.0)
        assert np.isfinite(frame.wind_up_mps).all()
    assert class_of("dryden_severe_fl250_s541") == "dryden_severe_fl250"


def test_bootstrap_intervals_cover_the_mean_and_widen_with_the_seed_spread() -> None:
    rng = np.random.default_rng(0)
    winds = rng.normal(0.3, 0.05, 40)
    tight = np.vstack([winds, winds, winds])
    loose = np.vstack([winds - 0.05, winds, winds + 0.05])
    reps = bootstrap_means({"tight": tight, "loose": loose, "base": winds}, n_boot=4000)
    for name, values in (("tight", tight), ("loose", loose)):
        mean, low, high = mean_ci(values, reps[name])
        assert low < mean < high and mean == pytest.approx(winds.mean())
    width = {k: np.subtract(*np.percentile(reps[k], [97.5, 2.5])) for k in ("tight", "loose")}
    assert width["loose"] > 1.2 * width["tight"]
    assert np.allclose(reps["tight"], reps["base"])  # the same winds are drawn for every policy (paired)
    with pytest.raises(ValueError, match="same winds"):
        bootstrap_means({"a": winds, "b": winds[:-1]})


def _table(peaks: dict[str, np.ndarray]) -> pd.DataFrame:
    rows = [{"wind": f"w{i}", "policy": p, "peak_dnz_g": v, "peak_alt_dev_ft": 100.0}
            for p, values in peaks.items() for i, v in enumerate(values)]
    return pd.DataFrame(rows)


def test_the_headline_reduces_against_the_best_classical_baseline_per_wind() -> None:
    rng = np.random.default_rng(1)
    best = rng.uniform(0.2, 0.5, 12)
    peaks = {"stick": 2.0 * best, "pid": 1.5 * best, "lqr": 1.4 * best, "lqr-preview": 1.1 * best,
             "lqr-throttle": 1.3 * best, "lqr-preview-throttle": best,
             "ppo_s0/best": 0.8 * best, "ppo_s1/best": 0.9 * best}
    summary = headline(_table(peaks), {"PPO": ["ppo_s0/best", "ppo_s1/best"]}, n_boot=2000).set_index("policy")
    assert summary.best_classical.iloc[0] == "lqr-preview-throttle"
    ppo = summary.loc["PPO"]
    assert ppo.seeds == 2 and ppo.reduction_vs_best_classical_mean == pytest.approx(0.15)
    assert ppo.reduction_vs_best_classical_low == pytest.approx(0.10)  # one seed drawn twice: -10 %
    assert ppo.reduction_vs_best_classical_high == pytest.approx(0.20)
    assert summary.loc["stick", "reduction_vs_stick_mean"] == 0.0
    assert summary.loc["lqr-preview-throttle", "reduction_vs_stick_mean"] == pytest.approx(0.5)
    assert list(summary.index[:len(BASELINES)]) == list(BASELINES)


def test_a_trial_runs_agents_train_with_its_recipe_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "ppo_s3"
    command = train_command("ppo", 3, out)
    assert command[command.index("--seed") + 1] == "3" and "--resume" not in command
    assert command[command.index("--steps") + 1] == str(RECIPES["ppo"][0])
    short = train_command("sac", 0, out, steps=5000)
    assert short[short.index("--eval-every") + 1] == "5000"  # a short run still validates at its end
    (out / "checkpoints").mkdir(parents=True)
    (out / "checkpoints" / "rl_model_100_steps.zip").write_bytes(b"")
    assert train_command("ppo", 3, out)[-1] == "--resume"
