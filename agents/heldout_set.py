"""The large held-out wind set of the policy sweep: ``python -m agents.heldout_set --out agents/winds/sweep``.

Each wind is what ``turbenv estimate`` recovers from a JSBSim flight (``turbenv synth``) through a known wind,
as for the training winds (``turbenv/data/winds/make_winds.sh``), but with seeds and scenario mixes that no
policy, gain search or hyperparameter choice has seen:

- seeds 501-576, disjoint from the training (101-132) and the small held-out set (201-231);
- scenario classes never trained on (``cat-onset``, ``mountain-wave``, ``multi-level``, light Dryden
  turbulence) next to new seeds of the trained ones;
- other flight conditions than the training flights' FL330 / M0.78 / heading 090 with a 4 Hz vane: FL250 at
  M0.70, FL370 at M0.80, heading 270 with a 1 Hz vane.

:data:`HELDOUT_SET` lists every flight. Only the env's columns of each wind estimate are kept, rounded to
6 significant digits.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # python agents/heldout_set.py: the clone's root

import click
import pandas as pd

from turbenv.outputs import atomic_write

KEEP = ("time_s", "wind_up_mps", "alpha_total_deg", "alpha_m_deg", "alpha_w1_deg", "alpha_w2_deg", "tas_mps",
        "alt_ft_model")
"""The wind-estimate columns the env replays (docs/formats.md)."""


@dataclass(frozen=True)
class HeldoutFlight:
    """One flight of the set: a ``turbenv synth`` scenario, seed, length and flight condition."""

    scenario: str
    seed: int
    duration_s: float
    severity: str | None = None
    altitude_ft: float | None = None
    mach: float | None = None
    heading_deg: float | None = None
    aoa_rate_hz: int | None = None

    @property
    def name(self) -> str:
        parts = [self.scenario.replace("-", "_")]
        if self.severity:
            parts.append(self.severity)
        if self.altitude_ft is not None:
            parts.append(f"fl{int(self.altitude_ft) // 100}")
        if self.heading_deg is not None:
            parts.append(f"hdg{int(self.heading_deg):03d}")
        return "_".join([*parts, f"s{self.seed}"])

    def synth_args(self) -> list[str]:
        """The ``turbenv synth`` options of this flight (without ``--out``)."""
        args = ["--scenario", self.scenario, "--seed", str(self.seed), "--duration", f"{self.duration_s:g}"]
        for option, value in (("--severity", self.severity), ("--altitude", self.altitude_ft),
                              ("--mach", self.mach), ("--heading", self.heading_deg), ("--aoa-rate", self.aoa_rate_hz)):
            if value is not None:
                args += [option, f"{value:g}" if isinstance(value, float) else str(value)]
        return args


def _series(scenario: str, seeds: range, duration_s: float, **condition: object) -> list[HeldoutFlight]:
    return [HeldoutFlight(scenario, seed, duration_s, **condition) for seed in seeds]  # type: ignore[arg-type]


HELDOUT_SET: tuple[HeldoutFlight, ...] = tuple(
    _series("cat-severe", range(501, 507), 240.0)
    + _series("cat-onset", range(511, 517), 150.0)
    + _series("mountain-wave", range(521, 527), 240.0)
    + _series("multi-level", range(531, 535), 600.0)
    + _series("dryden", range(541, 547), 180.0, severity="severe", altitude_ft=25000.0, mach=0.70)
    + _series("von-karman", range(551, 557), 180.0, severity="severe", heading_deg=270.0, aoa_rate_hz=1)
    + _series("dryden", range(561, 565), 180.0, severity="light")
    + _series("one-minus-cosine", range(571, 577), 150.0, altitude_ft=37000.0, mach=0.80)
)
"""The 44 flights of the sweep's held-out set."""


def class_of(name: str) -> str:
    """The scenario class of a held-out wind file's stem (its name without the seed)."""
    return name.rsplit("_s", 1)[0]


def make_wind(flight: HeldoutFlight, out_dir: Path, scratch: Path) -> Path:
    """Fly ``flight`` in JSBSim, estimate its wind and write the env's columns to ``out_dir/<name>.csv``."""
    work = scratch / flight.name
    target = out_dir / f"{flight.name}.csv"
    steps = (["turbenv", "synth", *flight.synth_args(), "--out", str(work)],
             ["turbenv", "estimate", str(work / "fdr.csv"), "--aircraft", str(work / "aircraft.json"),
              "-o", str(work / "wind.csv"), "--no-progress"])
    for command in steps:
        done = subprocess.run(command, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"{flight.name}: {' '.join(command[:2])} failed: {done.stderr.strip()[-400:]}")
    wind = pd.read_csv(work / "wind.csv")[list(KEEP)]
    return atomic_write(target, lambda tmp: wind.to_csv(tmp, index=False, float_format="%.6g"))


@click.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("agents/winds/sweep"),
              show_default=True, help="Folder of the wind files.")
@click.option("--jobs", type=click.IntRange(min=1), default=2, show_default=True, help="Flights at a time.")
@click.option("--force", is_flag=True, help="Remake files that exist.")
def main(out: Path, jobs: int, force: bool) -> None:
    """Make the sweep's held-out wind set (JSBSim flights, then their wind estimates)."""
    out.mkdir(parents=True, exist_ok=True)
    todo = [f for f in HELDOUT_SET if force or not (out / f"{f.name}.csv").exists()]
    with tempfile.TemporaryDirectory(prefix="turbenv-heldout-") as scratch, ThreadPoolExecutor(jobs) as pool:
        for path in pool.map(lambda f: make_wind(f, out, Path(scratch)), todo):
            click.echo(f"wrote {path}")
    click.echo(f"{len(HELDOUT_SET)} winds in {out} ({len(todo)} made)")


if __name__ == "__main__":
    main()
