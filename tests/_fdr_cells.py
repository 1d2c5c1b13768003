"""A valid multi-rate FDR file as cells, and the one-line error of a bad one (shared by the FDR tests)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from turbenv.errors import InputError
from turbenv.fdr import read_fdr

KT = 1852.0 / 3600.0
FT = 0.3048

#: column -> (every k-th row holds a sample, value as a function of time)
CHANNELS: dict[str, tuple[int, Callable[[np.ndarray], np.ndarray]]] = {
    "nz_g": (1, lambda t: 1.0 + 0.05 * np.sin(t)),
    "aoa_deg": (2, lambda t: 2.0 + 0.5 * np.sin(t)),
    "pitch_deg": (2, lambda t: 3.0 + 0.5 * np.sin(t)),
    "roll_deg": (2, lambda t: 10.0 * np.cos(t)),
    "heading_deg": (4, lambda t: (90.0 + t) % 360.0),
    "alt_ft": (8, lambda t: 33000.0 + 10.0 * np.sin(t)),
    "mach": (4, lambda t: 0.78 + 0.0 * t),
    "tas_kt": (4, lambda t: 450.0 + 0.0 * t),
    "sat_c": (8, lambda t: -50.0 + 0.0 * t),
    "n1_1_pct": (8, lambda t: 85.0 + 0.0 * t),
    "ff_1_kgph": (8, lambda t: 1200.0 + 0.0 * t),
    "q_dps": (1, lambda t: 1.0 + 0.0 * t),
}


def fdr_cells(n: int = 32) -> dict[str, list[str]]:
    """The cells of a valid 8 Hz multi-rate file: ``time_s`` first, empty fields between slow samples."""
    t = np.arange(n) / 8.0
    cells = {"time_s": [repr(float(x)) for x in t]}
    for column, (every, value) in CHANNELS.items():
        v = value(t)
        cells[column] = [repr(float(v[i])) if i % every == 0 else "" for i in range(n)]
    return cells


def write_csv(path: Path, cells: dict[str, list[str]], header: list[str] | None = None) -> Path:
    """Write cells (column -> one text per row) as a CSV; ``header`` overrides the written names."""
    names = list(cells) if header is None else header
    rows = zip(*cells.values(), strict=True)
    path.write_text(",".join(names) + "\n" + "".join(",".join(row) + "\n" for row in rows), encoding="utf-8")
    return path


def write_fdr(path: Path, n: int = 32) -> Path:
    """A valid multi-rate 8 Hz FDR file of ``n`` rows."""
    return write_csv(path, fdr_cells(n))


def error_of(path: Path, mapping: object = None) -> str:
    with pytest.raises(InputError) as info:
        read_fdr(path, mapping=mapping)  # type: ignore[arg-type]
    return info.value.one_line()
