"""The FDR interchange CSV reader: multi-rate channels, units, and every malformed case (mappings: test_fdr_mapping)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from _fdr_cells import CHANNELS, FT, KT, error_of, fdr_cells, write_csv, write_fdr

from turbenv.cli import main
from turbenv.fdr import Channel, FdrRecord, read_fdr
from turbenv.fdr.mapping import contract_channel, from_si

# -- a valid file ---------------------------------------------------------------------------------------------


def test_multi_rate_channels_keep_their_own_times(tmp_path: Path) -> None:
    record = read_fdr(write_fdr(tmp_path / "f.csv", n=32))
    assert isinstance(record, FdrRecord)
    assert record.base_rate_hz == pytest.approx(8.0)
    np.testing.assert_allclose(record.time_s, np.arange(32) / 8.0)
    for column, (every, _) in CHANNELS.items():
        name = contract_channel(column)[0]  # type: ignore[index]
        channel = record[name]
        assert isinstance(channel, Channel)
        assert channel.column == column
        np.testing.assert_allclose(channel.time_s, np.arange(0, 32, every) / 8.0)
        np.testing.assert_array_equal(channel.rows, np.arange(0, 32, every) + 2)
        assert channel.values.size == channel.time_s.size == 32 // every
        assert channel.rate_hz == pytest.approx(8.0 / every)
    assert record.notes == []
    assert record.extra == {}
    assert [c.name for c in record.engine_channels("n1")] == ["n1_1"]


def test_units_are_converted_to_si(tmp_path: Path) -> None:
    cells = fdr_cells(16)
    cells["gw_kg"] = ["61000.0"] + [""] * 15
    cells["p_dps"] = ["-2.0"] * 16
    record = read_fdr(write_csv(tmp_path / "f.csv", cells))
    assert record["alt"].values[0] == pytest.approx(33000.0 * FT)
    assert record["aoa"].values[0] == pytest.approx(np.deg2rad(2.0))
    assert record["roll"].values[0] == pytest.approx(np.deg2rad(10.0))
    assert record["heading"].values[1] == pytest.approx(np.deg2rad(90.5))
    assert record["tas"].values[0] == pytest.approx(450.0 * KT)
    assert record["sat"].values[0] == pytest.approx(223.15)
    assert record["n1_1"].values[0] == pytest.approx(0.85)
    assert record["ff_1"].values[0] == pytest.approx(1200.0 / 3600.0)
    assert record["nz"].values[0] == pytest.approx(1.0)
    assert record["mach"].values[0] == pytest.approx(0.78)
    assert record["p"].values[0] == pytest.approx(np.deg2rad(-2.0))
    assert record["gw"].values[0] == pytest.approx(61000.0)
    assert record["gw"].time_s.tolist() == [0.0]


def test_units_round_trip_to_the_file_unit(tmp_path: Path) -> None:
    record = read_fdr(write_fdr(tmp_path / "f.csv"))
    for channel in record.channels.values():
        raw = CHANNELS[channel.column][1](channel.time_s)
        np.testing.assert_allclose(from_si(channel.values, channel.unit, channel.name), raw, rtol=1e-12)


def test_unknown_columns_are_kept_on_the_base_clock(tmp_path: Path) -> None:
    cells = fdr_cells(16)
    cells["flight_phase"] = ["CRUISE", "", "3.5"] + [""] * 13
    cells["n1_0_pct"] = ["1"] * 16  # engines are numbered from 1: not a channel
    record = read_fdr(write_csv(tmp_path / "f.csv", cells))
    assert set(record.extra) == {"flight_phase", "n1_0_pct"}
    np.testing.assert_array_equal(record.extra["flight_phase"], [np.nan, np.nan, 3.5] + [np.nan] * 13)
    assert "flight_phase" not in record.channels


def test_optional_channel_without_samples_is_not_a_channel(tmp_path: Path) -> None:
    cells = fdr_cells(16)
    cells["elev_deg"] = [""] * 16
    cells["tas_kt"] = [""] * 16  # mach carries the airspeed
    record = read_fdr(write_csv(tmp_path / "f.csv", cells))
    assert not record.has("elev") and not record.has("tas")
    assert np.isnan(record.extra["elev_deg"]).all() and record.extra["elev_deg"].size == 16


def test_columns_in_any_order_blanks_crlf_and_bom(tmp_path: Path) -> None:
    cells = fdr_cells(16)
    names = ["time_s", *reversed([c for c in cells if c != "time_s"])]
    lines = [" , ".join(names)] + [",".join(f" {cells[c][i]} " for c in names) for i in range(16)]
    path = tmp_path / "f.csv"
    path.write_bytes(b"\xef\xbb\xbf" + "\r\n".join(lines).encode() + b"\r\n\r\n\n")
    record = read_fdr(path)
    assert record.time_s.size == 16
    assert record["alt"].values[1] == pytest.approx((33000.0 + 10.0 * np.sin(1.0)) * FT)
    assert record["aoa"].time_s.tolist() == [0.25 * k for k in range(8)]


def test_one_hour_at_8_hz(tmp_path: Path) -> None:
    """A 1-hour 8 Hz file reads whole (its read time is measured by benchmarks/bench_estimator.py)."""
    record = read_fdr(write_fdr(tmp_path / "hour.csv", n=28800))
    assert record["alt"].values.size == 3600 and record["nz"].values.size == 28800


# -- malformed files: one exact one-line message each, and exit status 2 from the command line -----------------


def _cells_with(edit: Callable[[dict[str, list[str]]], None], n: int = 16) -> dict[str, list[str]]:
    cells = fdr_cells(n)
    edit(cells)
    return cells


def _set(column: str, row: int, text: str) -> Callable[[dict[str, list[str]]], None]:
    """An edit putting ``text`` in ``column`` on the data row at file line ``row``."""

    def edit(cells: dict[str, list[str]]) -> None:
        cells[column][row - 2] = text

    return edit


def _rename(old: str, new: str) -> Callable[[dict[str, list[str]]], None]:
    def edit(cells: dict[str, list[str]]) -> None:
        cells[new] = cells.pop(old)

    return edit


def _drop(*columns: str) -> Callable[[dict[str, list[str]]], None]:
    def edit(cells: dict[str, list[str]]) -> None:
        for column in columns:
            del cells[column]

    return edit


def _swap_first(cells: dict[str, list[str]]) -> None:
    time_cells = cells.pop("time_s")
    cells["time_s"] = time_cells


def _thin(column: str) -> Callable[[dict[str, list[str]]], None]:
    def edit(cells: dict[str, list[str]]) -> None:
        cells[column] = [cells[column][0]] + [""] * (len(cells[column]) - 1)

    return edit


CELL_CASES: list[tuple[str, Callable[[dict[str, list[str]]], None], str]] = [
    ("time-not-first", _swap_first, "column 'time_s', line 1: 'time_s' must be the first column"),
    ("no-time", _drop("time_s"), "column 'time_s', line 1: no time column"),
    (
        "time-misnamed",
        _rename("time_s", "Time_sec"),
        "column 'Time_sec', line 1: unknown column, did you mean 'time_s'? (the time column)",
    ),
    ("required-missing", _drop("pitch_deg"), "column 'pitch_deg', line 1: required channel is missing"),
    (
        "required-misnamed",
        _rename("aoa_deg", "AOA_dg"),
        "column 'AOA_dg', line 1: unknown column, did you mean 'aoa_deg'? (a required channel)",
    ),
    ("no-airspeed", _drop("mach", "tas_kt"), "line 1: no airspeed channel (need one of mach, tas_kt, cas_kt)"),
    (
        "airspeed-misnamed",
        lambda c: (_drop("mach")(c), _rename("tas_kt", "tas_kts")(c)),
        "column 'tas_kts', line 1: unknown column, did you mean 'tas_kt'? (an airspeed)",
    ),
    ("not-a-number", _set("aoa_deg", 6, "abc"), "column 'aoa_deg', line 6: 'abc' is not a number"),
    ("nan-text", _set("nz_g", 5, "NaN"), "column 'nz_g', line 5: 'NaN' is not a finite number"),
    ("inf-text", _set("alt_ft", 10, "-inf"), "column 'alt_ft', line 10: '-inf' is not a finite number"),
    ("quoted-decimal-comma", _set("nz_g", 3, '"1,02"'), "column 'nz_g', line 3: decimal comma in '1,02' (use '.')"),
    ("time-not-number", _set("time_s", 4, "x"), "column 'time_s', line 4: 'x' is not a number"),
    ("time-empty", _set("time_s", 7, ""), "column 'time_s', line 7: no time value"),
    ("time-back", _set("time_s", 5, "0.1"), "column 'time_s', line 5: time does not increase (0.1 s after 0.25 s)"),
    ("time-repeat", _set("time_s", 5, "0.5"), "column 'time_s', line 6: time does not increase (0.5 s after 0.5 s)"),
    (
        "time-uneven",
        _set("time_s", 9, "0.9"),
        "column 'time_s', line 9: time step 0.15 s differs from the usual 0.125 s by more than 1 %",
    ),
    (
        "roll",
        _set("roll_deg", 4, "180.5"),
        "column 'roll_deg', line 4: 180.5 deg is outside -180..180 deg (impossible)",
    ),
    ("pitch", _set("pitch_deg", 2, "-95"), "column 'pitch_deg', line 2: -95 deg is outside -90..90 deg (impossible)"),
    (
        "heading",
        _set("heading_deg", 6, "-1"),
        "column 'heading_deg', line 6: -1 deg is outside 0..360 deg (impossible)",
    ),
    ("aoa", _set("aoa_deg", 8, "91"), "column 'aoa_deg', line 8: 91 deg is outside -90..90 deg (impossible)"),
    ("mach", _set("mach", 6, "5.5"), "column 'mach', line 6: 5.5 is outside 0..5 (impossible)"),
    ("tas", _set("tas_kt", 2, "-3"), "column 'tas_kt', line 2: -3 kt is outside 0..1500 kt (impossible)"),
    (
        "cas",
        lambda c: c.update(cas_kt=["250"] * 15 + ["1600"]),
        "column 'cas_kt', line 17: 1600 kt is outside 0..1500 kt (impossible)",
    ),
    (
        "gs",
        lambda c: c.update(gs_kt=[""] * 15 + ["-1"]),
        "column 'gs_kt', line 17: -1 kt is outside 0..1500 kt (impossible)",
    ),
    ("nz", _set("nz_g", 12, "10.5"), "column 'nz_g', line 12: 10.5 g is outside -10..10 g (impossible)"),
    ("nx", lambda c: c.update(nx_g=["-11"] * 16), "column 'nx_g', line 2: -11 g is outside -10..10 g (impossible)"),
    (
        "ny",
        lambda c: c.update(ny_g=["0"] * 15 + ["12"]),
        "column 'ny_g', line 17: 12 g is outside -10..10 g (impossible)",
    ),
    ("alt", _set("alt_ft", 10, "60001"), "column 'alt_ft', line 10: 60001 ft is outside -2000..60000 ft (impossible)"),
    ("sat", _set("sat_c", 2, "-101"), "column 'sat_c', line 2: -101 degC is outside -100..60 degC (impossible)"),
    ("n1", _set("n1_1_pct", 10, "131"), "column 'n1_1_pct', line 10: 131 % is outside 0..130 % (impossible)"),
    ("ff", _set("ff_1_kgph", 2, "-5"), "column 'ff_1_kgph', line 2: -5 kg/h is below 0 kg/h (impossible)"),
    (
        "gw",
        lambda c: c.update(gw_kg=["", "0"] + [""] * 14),
        "column 'gw_kg', line 3: 0 kg must be above 0 kg (impossible)",
    ),
    ("one-sample", _thin("alt_ft"), "column 'alt_ft', line 2: 1 sample; a required channel needs at least 2"),
    (
        "no-sample",
        lambda c: c.update(roll_deg=[""] * 16),
        "column 'roll_deg': 0 samples; a required channel needs at least 2",
    ),
    (
        "airspeed-one-sample",
        lambda c: (_thin("mach")(c), _drop("tas_kt")(c)),
        "column 'mach', line 2: 1 sample; a required channel needs at least 2",
    ),
    ("duplicate", lambda c: c.update(extra=c["roll_deg"]), "column 'roll_deg', line 1: duplicate column name"),
]


def _write_case(tmp_path: Path, case: str, edit: Callable[[dict[str, list[str]]], None]) -> Path:
    cells = _cells_with(edit)
    header = list(cells)
    if case == "duplicate":
        header[header.index("extra")] = "roll_deg"
    return write_csv(tmp_path / "bad.csv", cells, header)


@pytest.mark.parametrize(("case", "edit", "expected"), CELL_CASES, ids=[c[0] for c in CELL_CASES])
def test_malformed_cells(tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, edit, expected: str) -> None:
    path = _write_case(tmp_path, case, edit)
    assert error_of(path) == f"{path}: {expected}"
    assert main(["check-fdr", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.err == f"turbenv: error: {path}: {expected}\n" and captured.out == ""


def _text(content: str | bytes) -> Callable[[Path], Path]:
    def make(path: Path) -> Path:
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
        return path

    return make


GOOD = "time_s,alt_ft,aoa_deg,pitch_deg,roll_deg,heading_deg,nz_g,mach\n"
ROW = "{t},30000,2,3,0,90,1,0.8\n"
RAW_CASES: list[tuple[str, Callable[[Path], Path], str]] = [
    ("missing-file", lambda p: p, "file not found"),
    ("directory", lambda p: (p.mkdir(), p)[1], "cannot read the file (Is a directory)"),
    ("empty-file", _text(""), "file is empty"),
    ("blank-file", _text("\n \n"), "file is empty"),
    ("header-only", _text(GOOD), "no data rows after the header"),
    ("header-and-blanks", _text(GOOD + "\n\n"), "no data rows after the header"),
    ("blank-header", _text("\n" + GOOD), "line 1: the header line is empty"),
    (
        "semicolons",
        _text(GOOD.replace(",", ";") + ROW.format(t=0).replace(",", ";")),
        "line 1: not comma separated (the header uses ';')",
    ),
    (
        "tabs",
        _text(GOOD.replace(",", "\t") + ROW.format(t=0).replace(",", "\t")),
        "line 1: not comma separated (the header uses tabs)",
    ),
    ("empty-name", _text(GOOD.replace(",mach", ",,mach")), "line 1: column 8 has no name"),
    (
        "decimal-comma",
        _text(GOOD + ROW.format(t=0) + ROW.format(t=0.125).replace("0.8", "0,8")),
        "line 3: line has 9 fields, the header has 8 (decimal commas? use '.')",
    ),
    (
        "too-few-fields",
        _text(GOOD + ROW.format(t=0) + "0.125,30000,2\n"),
        "line 3: line has 3 fields, the header has 8",
    ),
    (
        "quoted-too-many",
        _text(GOOD + ROW.format(t=0) + '"0.125",1,2,3,4,5,6,7,8\n'),
        "line 3: line has 9 fields, the header has 8 (decimal commas? use '.')",
    ),
    (
        "unclosed-quote",
        _text(GOOD + ROW.format(t=0) + ROW.format(t=0.125) + '"0.25,1\n' + ROW.format(t=0.375)),
        "line 4: a quote is never closed",
    ),
    (
        "no-final-newline",
        _text(GOOD + ROW.format(t=0) + ROW.format(t=0.125).replace("30000", "x").rstrip()),
        "column 'alt_ft', line 3: 'x' is not a number",
    ),
    ("blank-line", _text(GOOD + ROW.format(t=0) + "\n" + ROW.format(t=0.25)), "line 3: empty line"),
    ("not-utf8", _text(GOOD.encode() + b"0,30000,2,3,0,90,1,0.8\xb0\n"), "line 2: not UTF-8 text (byte 0xb0)"),
    (
        "time-first-needs-2",
        _text(GOOD + ROW.format(t=0)),
        "column 'alt_ft', line 2: 1 sample; a required channel needs at least 2",
    ),
]


@pytest.mark.parametrize(("case", "make", "expected"), RAW_CASES, ids=[c[0] for c in RAW_CASES])
def test_malformed_files(tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str, make, expected: str) -> None:
    path = make(tmp_path / "bad.csv")
    assert error_of(path) == f"{path}: {expected}"
    assert main(["check-fdr", str(path)]) == 2
    assert capsys.readouterr().err == f"turbenv: error: {path}: {expected}\n"



def test_impossible_value_is_checked_in_the_mapped_unit(tmp_path: Path) -> None:
    cells = fdr_cells(16)
    cells["roll_deg"] = ["0.1" if text else "" for text in cells["roll_deg"]]
    _set("roll_deg", 4, "3.2")(cells)
    path = write_csv(tmp_path / "f.csv", cells)
    message = error_of(path, {"columns": {"roll_deg": {"name": "roll", "unit": "rad"}}})
    assert message == f"{path}: column 'roll_deg', line 4: 3.2 rad is outside -3.14159..3.14159 rad (impossible)"
