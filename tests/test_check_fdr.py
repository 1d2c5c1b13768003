"""``turbenv check-fdr``: one line per channel, values in the file's unit; defects exit with status 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from turbenv.cli import main

HEADER = "time_s,nz_g,aoa_deg,pitch_deg,roll_deg,heading_deg,alt_ft,cas_kt,sat_c,gw_kg,remark\n"


def _row(i: int) -> str:
    """Row ``i`` of an 8 Hz file: nz every row, attitudes every 2nd, alt every 8th, gw once."""
    every_2 = f"{2 + i / 8},3,{-i},{100 + i}" if i % 2 == 0 else ",,,"
    every_8 = f"{31000 + 100 * i},250,{-40 - i}" if i % 8 == 0 else ",,"
    gw = "62000" if i == 3 else ""
    return f"{i / 8},{1 + i / 100},{every_2},{every_8},{gw},x\n"


@pytest.fixture
def fdr(tmp_path: Path) -> Path:
    path = tmp_path / "flight.csv"
    path.write_text(HEADER + "".join(_row(i) for i in range(16)), encoding="utf-8")
    return path


def _fields(line: str) -> list[str]:
    return line.split()


def test_one_line_per_channel_in_the_file_unit(fdr: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check-fdr", str(fdr)]) == 0
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert [_fields(line)[0] for line in lines] == HEADER.strip().split(",")[1:-1]
    table = {_fields(line)[0]: _fields(line)[1:] for line in lines}
    assert table["nz_g"] == ["8", "Hz", "16", "samples", "min", "1", "max", "1.15", "g"]
    assert table["aoa_deg"] == ["4", "Hz", "8", "samples", "min", "2", "max", "3.75", "deg"]
    assert table["roll_deg"] == ["4", "Hz", "8", "samples", "min", "-14", "max", "0", "deg"]
    assert table["heading_deg"] == ["4", "Hz", "8", "samples", "min", "100", "max", "114", "deg"]
    assert table["alt_ft"] == ["1", "Hz", "2", "samples", "min", "31000", "max", "31800", "ft"]
    assert table["cas_kt"] == ["1", "Hz", "2", "samples", "min", "250", "max", "250", "kt"]
    assert table["sat_c"] == ["1", "Hz", "2", "samples", "min", "-48", "max", "-40", "degC"]
    assert table["gw_kg"] == ["-", "Hz", "1", "samples", "min", "62000", "max", "62000", "kg"]
    assert err == ("turbenv: ignored columns (unknown or empty): remark\n"
                   f"turbenv: warning: {fdr}: column 'time_s', line 17: the record spans 0 to 1.875 s (1.875 s); the "
                   "estimator needs at least 10 s (the file is valid; the estimator cannot use it)\n")


def test_mapping_option(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    lines = ["T,ALT,aoa_deg,pitch_deg,roll_deg,heading_deg,nz_g,MACH"]
    lines += [f"{i},{9000 + i},2,3,0,90,1,0.7{i}" for i in range(4)]
    fdr = tmp_path / "export.csv"
    fdr.write_text("\n".join(lines) + "\n", encoding="utf-8")
    mapping = tmp_path / "map.json"
    mapping.write_text(json.dumps({"time": "T", "columns": {"ALT": {"name": "alt", "unit": "m"}, "MACH": "mach"}}))
    assert main(["check-fdr", str(fdr), "--mapping", str(mapping)]) == 0
    out, err = capsys.readouterr()
    table = {_fields(line)[0]: _fields(line)[1:] for line in out.splitlines()}
    assert table["ALT"] == ["1", "Hz", "4", "samples", "min", "9000", "max", "9003", "m"]
    assert table["MACH"] == ["1", "Hz", "4", "samples", "min", "0.7", "max", "0.73"]
    assert "T" not in table
    assert err == (f"turbenv: warning: {fdr}: column 'T', line 5: the record spans 0 to 3 s (3 s); the estimator "
                   "needs at least 10 s (the file is valid; the estimator cannot use it)\n")


def test_bad_mapping_exits_2(fdr: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mapping = tmp_path / "map.yaml"
    mapping.write_text("columns:\n  nz_g: {name: nz, unit: kg}\n", encoding="utf-8")
    assert main(["check-fdr", str(fdr), "--mapping", str(mapping)]) == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err == f"turbenv: error: {mapping}: column 'nz_g': unit 'kg' does not fit channel 'nz' (e.g. 'g')\n"


def test_bad_file_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "f.csv"
    path.write_text(HEADER + "".join(_row(i) for i in range(16)).replace("250,-48", "250,-148"), encoding="utf-8")
    assert main(["check-fdr", str(path)]) == 2
    expected = f"{path}: column 'sat_c', line 10: -148 degC is outside -100..60 degC (impossible)"
    assert capsys.readouterr().err == f"turbenv: error: {expected}\n"
