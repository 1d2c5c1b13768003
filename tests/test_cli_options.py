"""Numeric options out of their range are one error line and exit 2, before any work (click's ranges), for the
commands whose options were once passed through unchecked (a numpy, gymnasium or JSBSim traceback, or an empty
replay)."""

from __future__ import annotations

from pathlib import Path

import pytest

from turbenv.cli import main
from turbenv.paths import DEFAULT_FLIGHT, DEFAULT_WIND

FDR = ["--aircraft", str(DEFAULT_FLIGHT / "aircraft.json")]


@pytest.mark.parametrize(("argv", "option"), [
    (["fit-aero", str(DEFAULT_FLIGHT / "fdr.csv"), *FDR, "-o", "{out}/m.json", "--n-alpha-mf", "0"], "--n-alpha-mf"),
    (["fit-aero", str(DEFAULT_FLIGHT / "fdr.csv"), *FDR, "-o", "{out}/m.json", "--freeze", "qbr"], "--freeze"),
    (["replay", str(DEFAULT_WIND), "-o", "{out}/replay", "--seed", "-5"], "--seed"),
    (["replay", str(DEFAULT_WIND), "-o", "{out}/replay", "--max-steps", "0"], "--max-steps"),
])
def test_an_option_out_of_range_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                                            option: str) -> None:
    assert main([a.replace("{out}", str(tmp_path)) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"turbenv: error: Invalid value for '{option}'"), err
    assert not any(tmp_path.iterdir())
