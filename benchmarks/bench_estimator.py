"""Estimator speed and memory on a 1-hour 8 Hz record (issue: ≤ 10 s on one core).

The record is a JSBSim flight (``dryden`` moderate turbulence, the ``jsbsim`` extra) or, with
``--source kinematic``, the kinematically exact test flight. Prints the wall time of each stage (and the CPU
time of the whole estimate), the peak resident memory, and -- as the in-run reference that makes the figure
comparable across machines -- the time pandas takes to parse the same CSV.

    python benchmarks/bench_estimator.py [--duration 3600] [--source jsbsim|kinematic]
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
import warnings
from pathlib import Path

import pandas as pd
from threadpoolctl import threadpool_limits

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from kinematic_flight import write_flight as write_kinematic

from turbenv.aircraft import load_aircraft
from turbenv.estimate.identify import fit_aerodynamics
from turbenv.estimate.reconstruct import reconstruct
from turbenv.estimate.wind import EstimateConfig, estimate_wind
from turbenv.fdr import read_fdr
from turbenv.paths import DATA_DIR


def make_record(source: str, duration: float, folder: Path) -> tuple[Path, Path]:
    """Write the benchmark flight into ``folder``; returns (fdr.csv, aircraft.json)."""
    if source == "jsbsim":
        from turbenv.synth import fly, write_flight

        write_flight(fly("dryden", 1, duration_s=duration), folder)
        return folder / "fdr.csv", folder / "aircraft.json"
    path, _ = write_kinematic(folder, duration_s=duration)
    return path, DATA_DIR / "aircraft" / "generic_twinjet.json"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--source", choices=("jsbsim", "kinematic"), default="jsbsim")
    args = ap.parse_args()
    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        fdr, aircraft_path = make_record(args.source, args.duration, Path(tmp))
        t_make = time.perf_counter() - t0
        aircraft = load_aircraft(aircraft_path)
        t0 = time.perf_counter()
        pd.read_csv(fdr)
        t_ref = time.perf_counter() - t0
        t0 = time.perf_counter()
        record = read_fdr(fdr)
        t_read = time.perf_counter() - t0
        estimate_wind(record, aircraft)  # warm-up: numba kernels are compiled (or loaded from cache) once
        with threadpool_limits(limits=1, user_api="blas"):  # as estimate_wind runs them
            t0 = time.perf_counter()
            rec = reconstruct(record, aircraft)
            t_rec = time.perf_counter() - t0
            t0 = time.perf_counter()
            fit_aerodynamics(rec)
            t_fit = time.perf_counter() - t0
        t0, c0 = time.perf_counter(), time.process_time()
        est = estimate_wind(record, aircraft, EstimateConfig(method="3"))
        t_est, c_est = time.perf_counter() - t0, time.process_time() - c0
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(f"record: {args.source}, {args.duration:.0f} s at 8 Hz = {len(record.time_s)} rows (made in {t_make:.1f} s)")
    print(f"machine: {os.cpu_count()} cores; one core used by the estimator")
    print(f"read_fdr                 {t_read:7.2f} s")
    print(f"reconstruct (steps 1-4)  {t_rec:7.2f} s")
    print(f"fit 6 fuzzy models       {t_fit:7.2f} s")
    print(f"estimate_wind, all steps {t_est:7.2f} s   (target <= 10 s for 1 h on one core; notes: "
          f"{len(est.reconstruction.notes)})")
    print(f"  its CPU time           {c_est:7.2f} s   (what the core spent: the wall time above also holds the waits "
          f"of a loaded machine; load average {os.getloadavg()[0]:.1f})")
    print(f"peak resident memory     {peak_mb:7.0f} MB")
    print(f"reference: pandas.read_csv of the same file {t_ref:.3f} s -> estimate = {t_est / t_ref:.0f} x read_csv")


if __name__ == "__main__":
    main()
