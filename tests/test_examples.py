"""The example scripts run end to end at reduced size (each in its own interpreter, as a user runs them)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
EXAMPLES = REPO / "examples"


def run(script: str, *args: str, timeout: float = 600) -> str:  # a hang guard, not a speed check
    done = subprocess.run([sys.executable, str(EXAMPLES / script), *args], cwd=REPO, capture_output=True,
                          text=True, timeout=timeout)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def test_estimate_wind(tmp_path: Path) -> None:
    out = run("estimate_wind.py", "--duration", "60", "--out", str(tmp_path))
    wind = pd.read_csv(tmp_path / "wind.csv")
    assert wind.time_s.iloc[-1] == pytest.approx(60.0) and wind.wind_up_mps.notna().all()
    assert (tmp_path / "wind.png").stat().st_size > 10_000
    assert "RMS error against the truth" in out


def test_replay_gust(tmp_path: Path) -> None:
    out = run("replay_gust.py", "--policy", "pid", "--duration", "20", "--out", str(tmp_path))
    traj = pd.read_csv(tmp_path / "trajectory.csv")
    assert len(traj) == 161 and traj.time_s.iloc[-1] == pytest.approx(20.0)
    assert (tmp_path / "replay.png").stat().st_size > 10_000
    assert out.startswith("pid on cat_severe_s201.csv, 20 s")


@pytest.mark.rl
def test_train_ppo(tmp_path: Path) -> None:
    out = run("train_ppo.py", "--steps", "1024", "--n-envs", "1", "--duration", "20", "--out", str(tmp_path))
    assert (tmp_path / "final.zip").is_file() and (tmp_path / "final_vecnormalize.pkl").is_file()
    assert "trained 1024 steps" in out and f"{tmp_path.name}/final" in out


def test_compare_controllers(tmp_path: Path) -> None:
    out = run("compare_controllers.py", "--duration", "20", "--out", str(tmp_path))
    table = pd.read_csv(tmp_path / "results.csv")
    assert list(table.policy) == ["stick", "pid", "lqr", "lqr-preview", "lqr-preview-throttle"]
    assert (tmp_path / "figures" / "native_cat_severe_s201.png").is_file()
    assert "peak_reduction_vs_stick" in out
