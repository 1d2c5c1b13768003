"""FDR column mappings: an export read as it is through a JSON/YAML mapping, and the mapping's own errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from _fdr_cells import KT, error_of, fdr_cells, write_csv, write_fdr

from turbenv.errors import InputError
from turbenv.fdr import FdrMapping, FdrRecord, load_mapping, read_fdr
from turbenv.fdr.mapping import contract_channel, contract_column, internal_unit, is_channel

MAPPING = {
    "time": {"column": "TIME", "unit": "ms"},
    "columns": {
        "ALT_STD": {"name": "alt", "unit": "m"},
        "AOA": {"name": "aoa", "unit": "rad"},
        "VRTG": {"name": "nz", "unit": "m/s^2"},
        "LONG": {"name": "nx"},
        "N1_L": {"name": "n1_1", "unit": "pct"},
        "CAS": "cas_kt",
        "SAT": {"name": "sat_c", "unit": "K"},
    },
}


def _export(tmp_path: Path) -> Path:
    """A decoded export: its own names and units, time last and in milliseconds."""
    n = 16
    cells = {
        "ALT_STD": ["10000.0"] * n,
        "AOA": ["0.05"] * n,
        "pitch_deg": ["3.0"] * n,
        "roll_deg": ["0.0"] * n,
        "heading_deg": ["180.0"] * n,
        "VRTG": ["9.80665"] * n,
        "LONG": ["0.1"] * n,
        "N1_L": ["80.0"] * n,
        "CAS": ["280.0"] * n,
        "SAT": ["220.0"] * n,
        "TIME": [str(125 * i) for i in range(n)],
    }
    return write_csv(tmp_path / "export.csv", cells)


def _check_export(record: FdrRecord) -> None:
    np.testing.assert_allclose(record.time_s, np.arange(16) * 0.125)
    assert record["alt"].values[0] == pytest.approx(10000.0)
    assert record["alt"].unit == "m" and record["alt"].column == "ALT_STD"
    assert record["aoa"].values[0] == pytest.approx(0.05)
    assert record["nz"].values[0] == pytest.approx(1.0)
    assert record["nx"].values[0] == pytest.approx(0.1)
    assert record["n1_1"].values[0] == pytest.approx(0.8)
    assert record["cas"].values[0] == pytest.approx(280.0 * KT)
    assert record["sat"].values[0] == pytest.approx(220.0)
    assert record["pitch"].values[0] == pytest.approx(np.deg2rad(3.0))


@pytest.mark.parametrize("suffix", [".json", ".yaml"])
def test_mapping_file_reads_an_export_as_it_is(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"map{suffix}"
    path.write_text(json.dumps(MAPPING) if suffix == ".json" else yaml.safe_dump(MAPPING), encoding="utf-8")
    _check_export(read_fdr(_export(tmp_path), mapping=path))
    assert load_mapping(path).columns["CAS"].unit == "kt"


def test_mapping_as_dict_or_object(tmp_path: Path) -> None:
    _check_export(read_fdr(_export(tmp_path), mapping=MAPPING))
    fmap = load_mapping(_write_mapping(tmp_path, MAPPING))
    assert isinstance(fmap, FdrMapping)
    _check_export(read_fdr(_export(tmp_path), mapping=fmap))


def test_mapping_names_absent_columns_and_default_time(tmp_path: Path) -> None:
    record = read_fdr(write_fdr(tmp_path / "f.csv"), mapping={"columns": {"RUDDER": {"name": "rud"}}})
    assert record.has("alt") and not record.has("rud")
    assert read_fdr(write_fdr(tmp_path / "f.csv"), mapping={"time": "time_s"}).time_s.size == 32


def _write_mapping(tmp_path: Path, content: object, name: str = "map.json") -> Path:
    path = tmp_path / name
    path.write_text(content if isinstance(content, str) else json.dumps(content), encoding="utf-8")
    return path


MAPPING_ERRORS: list[tuple[str, object, str]] = [
    (
        "aoa-in-metres",
        {"columns": {"AOA": {"name": "aoa", "unit": "m"}}},
        "column 'AOA': unit 'm' does not fit channel 'aoa' (e.g. 'deg')",
    ),
    (
        "mach-in-degrees",
        {"columns": {"M": {"name": "mach", "unit": "deg"}}},
        "column 'M': unit 'deg' does not fit channel 'mach' (dimensionless)",
    ),
    ("unknown-unit", {"columns": {"AOA": {"name": "aoa", "unit": "wombats"}}}, "column 'AOA': unknown unit 'wombats'"),
    (
        "time-unit",
        {"time": {"column": "T", "unit": "ft"}},
        "column 'time': unit 'ft' does not fit channel 'time' (e.g. 's')",
    ),
    ("unknown-channel", {"columns": {"X": "wombat"}}, "column 'X': 'wombat' is not a channel turbenv knows"),
    ("no-name", {"columns": {"X": {"unit": "m"}}}, "column 'X': entry has no 'name'"),
    (
        "bad-entry-key",
        {"columns": {"X": {"name": "alt", "scale": "2"}}},
        "column 'X': unknown key 'scale' (allowed: name, unit)",
    ),
    ("entry-not-object", {"columns": {"X": 3}}, "column 'X': entry must be a name or an object"),
    ("entry-not-text", {"columns": {"X": {"name": "alt", "unit": 3}}}, "column 'X': names and units must be strings"),
    ("unknown-top-key", {"colums": {}}, "column 'colums': unknown key (expected 'time' and 'columns')"),
    ("columns-not-object", {"columns": ["alt"]}, "column 'columns': 'columns' must map file columns to channels"),
    ("twice", {"columns": {"A": "alt_ft", "B": {"name": "alt"}}}, "column 'B': channel 'alt' is also mapped from 'A'"),
    (
        "time-twice",
        {"time": "A", "columns": {"A": "alt_ft"}},
        "column 'A': the time column is also mapped to a channel",
    ),
    ("not-object", ["alt"], "a mapping file must hold an object with 'columns' (and optionally 'time')"),
    ("bad-json", '{"columns": {\n "A": }', "line 2: not valid JSON: Expecting value"),
]


@pytest.mark.parametrize(("case", "content", "expected"), MAPPING_ERRORS, ids=[c[0] for c in MAPPING_ERRORS])
def test_mapping_errors(tmp_path: Path, case: str, content: object, expected: str) -> None:
    path = _write_mapping(tmp_path, content)
    fdr = write_fdr(tmp_path / "f.csv")
    assert error_of(fdr, path) == f"{path}: {expected}"


def test_mapping_file_errors_yaml_and_missing(tmp_path: Path) -> None:
    bad = _write_mapping(tmp_path, "columns:\n  A: [1,\n", name="map.yaml")
    assert error_of(write_fdr(tmp_path / "f.csv"), bad).startswith(f"{bad}: line 3: not valid YAML:")
    missing = tmp_path / "none.yaml"
    assert error_of(tmp_path / "f.csv", missing) == f"{missing}: mapping file not found"
    with pytest.raises(InputError, match="cannot read the mapping file"):
        load_mapping(tmp_path)


def test_name_helpers() -> None:
    assert contract_channel("ff_12_kgph") == ("ff_12", "kg/h")
    assert contract_channel("ff_1_pct") is None and contract_channel("aoa") is None
    assert contract_column("n1_3") == "n1_3_pct" and contract_column("sat") == "sat_c"
    assert internal_unit("ff_2") == "kg/s" and internal_unit("aoa") == "rad"
    assert is_channel("n1_2") and not is_channel("n1_x")
    with pytest.raises(KeyError):
        contract_column("wombat")
    with pytest.raises(KeyError):
        internal_unit("wombat")



def test_channel_given_twice_through_a_mapping(tmp_path: Path) -> None:
    cells = fdr_cells(16)
    cells["ALT"] = cells["alt_ft"]
    path = write_csv(tmp_path / "f.csv", cells)
    expected = f"{path}: column 'ALT', line 1: channel 'alt' is also given by 'alt_ft'"
    assert error_of(path, {"columns": {"ALT": "alt_ft"}}) == expected
