"""The estimate is bit-identical across fresh processes (different hash seeds, same input)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from _synthetic_flight import write_aircraft, write_flight


def test_estimate_is_bit_identical_across_processes(tmp_path: Path) -> None:
    fdr = write_flight(tmp_path / "flight.csv", 60.0, seed=11)
    aircraft = write_aircraft(tmp_path / "aircraft.json")
    runs = []
    for k in (1, 2):  # both at once: fresh interpreters, different string hashing
        out = tmp_path / f"run{k}" / "wind.csv"
        env = {**os.environ, "PYTHONHASHSEED": str(k)}
        argv = [sys.executable, "-m", "turbenv.cli", "estimate", str(fdr), "--aircraft", str(aircraft),
                "-o", str(out), "--no-progress"]
        proc = subprocess.Popen(argv, env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        runs.append((out, proc))
    for out, proc in runs:
        stdout, stderr = proc.communicate(timeout=600)  # a hang guard, not a speed check
        assert proc.returncode == 0, stderr.decode()
        assert f"wrote {out}".encode() in stdout
    (first, _), (second, _) = runs
    assert first.read_bytes() == second.read_bytes()
    assert len(first.read_bytes().splitlines()) == 481  # header + one row per FDR row
    meta = [json.loads(Path(f"{out}.meta.json").read_text(encoding="utf-8")) for out, _ in runs]
    assert meta[0]["biases"] == meta[1]["biases"] and meta[0]["aero_scores"] == meta[1]["aero_scores"]
