"""The wind estimator on JSBSim jet transports other than the 737: one row per flight, as ``turbenv validate``.

Each flight is flown by :func:`turbenv.synth.fly` with ``model`` set and estimated by
:func:`turbenv.validation.validate_flight` (method 3 and classic; RMS of the vertical wind against
truth, both low-passed at 0.3 Hz; band coverage of the +-2 sigma band). Each aircraft flies at a cruise
condition of its own (:data:`turbenv.jsbsim.models.MODELS`).

The 787-8's and MD11's JSBSim inertias violate the rigid-body triangle inequality: the aircraft loader warns
about their ``aircraft.json`` and uses it as given.

    python validation/validate_models.py [--models A320,B747,MD11,787-8] [-o TABLE.md] [--only N] [--extra]
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings

import pandas as pd

from turbenv.jsbsim.models import aircraft_model
from turbenv.validation import print_table, validate_flight

#: (name, scenario, seed offset, options): cat-severe and Dryden moderate, pitch hold and stick fixed, 4 and 1 Hz vane
FLIGHTS: tuple[tuple[str, str, int, dict], ...] = (
    ("cat-severe", "cat-severe", 1, {}),
    ("cat-severe, 1 Hz AoA", "cat-severe", 2, {"aoa_rate_hz": 1.0}),
    ("cat-severe, stick fixed", "cat-severe", 3, {"stick_fixed": True}),
    ("dryden moderate", "dryden", 4, {}),
    ("dryden moderate, stick fixed, 1 Hz AoA", "dryden", 5, {"stick_fixed": True, "aoa_rate_hz": 1.0}),
)

#: harder cases (``--extra``): biased sensors, continuous von Karman, gyros, heading 270, CS-25 gusts, severe
EXTRA_FLIGHTS: tuple[tuple[str, str, int, dict], ...] = (
    ("cat-severe, biased sensors", "cat-severe", 11, {"vane_bias_deg": 0.5, "accel_bias_g": (0.003, 0.002, 0.01)}),
    ("von-karman moderate", "von-karman", 12, {}),
    ("cat-severe, rate gyros recorded", "cat-severe", 13, {"rates": True}),
    ("dryden moderate, heading 270", "dryden", 14, {"heading_deg": 270.0}),
    ("one-minus-cosine, 1 Hz AoA, biased", "one-minus-cosine", 15,
     {"aoa_rate_hz": 1.0, "vane_bias_deg": -0.4, "accel_bias_g": (0.0, 0.0, -0.008)}),
    ("dryden severe, 1 Hz AoA", "dryden", 16, {"severity": "severe", "aoa_rate_hz": 1.0}),
)

#: seed base per model (distinct from the 737 validation seeds 11-55)
SEED_BASE = {"A320": 100, "B747": 200, "787-8": 300, "MD11": 400}


def run(
    models: list[str],
    only: int | None = None,
    flights: tuple[tuple[str, str, int, dict], ...] = FLIGHTS,
) -> pd.DataFrame:
    """Fly and estimate every flight of every model; one row each (with the wall time of the row)."""
    rows = []
    for name in models:
        model = aircraft_model(name)
        condition = {"model": name, "altitude_ft": model.cruise_altitude_ft, "mach": model.cruise_mach}
        for k, (flight, scenario, offset, options) in enumerate(flights):
            if only is not None and k != only:
                continue
            seed = SEED_BASE[name] + offset
            start = time.perf_counter()
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # the 787-8's and MD11's inertia (module text)
                result = validate_flight(scenario, seed, {**condition, **options})
            row = {"aircraft": name, "flight": flight, "seed": seed, **result}
            print({**row, "wall_s": round(time.perf_counter() - start, 1)}, file=sys.stderr, flush=True)
            rows.append(row)
    return pd.DataFrame(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--models", default="A320,B747,MD11,787-8", help="comma-separated JSBSim models")
    parser.add_argument("--only", type=int, default=None, help="only the flight of this index")
    parser.add_argument("-o", "--output", default=None, help="also write the Markdown table here")
    parser.add_argument("--extra", action="store_true", help="the harder flights (EXTRA_FLIGHTS) instead")
    args = parser.parse_args()
    flights = EXTRA_FLIGHTS if args.extra else FLIGHTS
    print_table(run(args.models.split(","), args.only, flights), args.output)


if __name__ == "__main__":
    main()
