"""The in-memory FDR record: every channel on its own sample times, in SI units."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

#: contract column -> (internal name, SI unit of the internal values)
#: internal angles are radians, speeds m/s, altitude m, temperature K, load factors in g (a ratio),
#: engine N1 as a fraction of 100 %, fuel flow kg/s.
CANONICAL: dict[str, tuple[str, str]] = {
    "alt_ft": ("alt", "m"),
    "aoa_deg": ("aoa", "rad"),
    "pitch_deg": ("pitch", "rad"),
    "roll_deg": ("roll", "rad"),
    "heading_deg": ("heading", "rad"),
    "nz_g": ("nz", "g"),
    "nx_g": ("nx", "g"),
    "ny_g": ("ny", "g"),
    "mach": ("mach", "1"),
    "tas_kt": ("tas", "m/s"),
    "cas_kt": ("cas", "m/s"),
    "sat_c": ("sat", "K"),
    "elev_deg": ("elev", "rad"),
    "ail_deg": ("ail", "rad"),
    "rud_deg": ("rud", "rad"),
    "stab_deg": ("stab", "rad"),
    "gw_kg": ("gw", "kg"),
    "gs_kt": ("gs", "m/s"),
    "drift_deg": ("drift", "rad"),
    "wind_spd_kt": ("wind_spd", "m/s"),
    "wind_dir_deg": ("wind_dir", "rad"),
    "p_dps": ("p", "rad/s"),
    "q_dps": ("q", "rad/s"),
    "r_dps": ("r", "rad/s"),
}
#: engine channels are numbered: n1_<k>_pct -> n1_<k> (fraction), ff_<k>_kgph -> ff_<k> (kg/s)
REQUIRED: tuple[str, ...] = ("alt", "aoa", "pitch", "roll", "heading", "nz")
AIRSPEED_ANY: tuple[str, ...] = ("mach", "tas", "cas")


@dataclass(frozen=True)
class Channel:
    """One recorded channel.

    Attributes
    ----------
    name
        Internal name (``"aoa"``, ``"n1_1"``, ...).
    column
        The column it was read from (``"aoa_deg"``), as named in the file.
    time_s
        The channel's own sample times, strictly increasing, s.
    values
        Samples in SI (see :data:`CANONICAL`), same length as ``time_s``.
    rows
        The 1-based file line of each sample (header is line 1), for error messages.
    unit
        The unit of the values in the file, as a pint string (``"deg"``, ``"ft"``, ``"g"`` for load factors,
        ``""`` for Mach); :func:`turbenv.fdr.mapping.from_si` converts ``values`` back to it.
    """

    name: str
    column: str
    time_s: np.ndarray
    values: np.ndarray
    rows: np.ndarray
    unit: str = ""

    @property
    def rate_hz(self) -> float:
        """Median sample rate."""
        if self.time_s.size < 2:
            return float("nan")
        return float(1.0 / np.median(np.diff(self.time_s)))


@dataclass
class FdrRecord:
    """A multi-rate flight-data record.

    Attributes
    ----------
    path
        The file it came from.
    time_s
        The base clock (the file's ``time_s`` column), uniform.
    channels
        Internal name -> :class:`Channel`; no channel is forward-filled.
    extra
        Unknown columns, kept as read (raw floats on the base clock, NaN where empty).
    notes
        Repairs and remarks made while reading (also written into outputs' metadata).
    time_column
        The time column as named in the file (``time_s``, or a mapping's), for error messages.
    """

    path: Path
    time_s: np.ndarray
    channels: dict[str, Channel]
    extra: dict[str, np.ndarray] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    time_column: str = "time_s"

    @property
    def base_rate_hz(self) -> float:
        return float(1.0 / np.median(np.diff(self.time_s)))

    def has(self, name: str) -> bool:
        return name in self.channels

    def __getitem__(self, name: str) -> Channel:
        return self.channels[name]

    def engine_channels(self, kind: str) -> list[Channel]:
        """All ``n1`` or ``ff`` channels, ordered by engine number."""
        found = [c for n, c in self.channels.items() if n.startswith(kind + "_") and n[len(kind) + 1 :].isdigit()]
        return sorted(found, key=lambda c: int(c.name.split("_")[1]))
