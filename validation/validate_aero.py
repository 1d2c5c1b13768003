"""The fuzzy aerodynamic models on JSBSim flights: held-out R² and derivatives against JSBSim's own.

For the shipped flight and every flight of ``turbenv validate`` (:data:`VALIDATION_FLIGHTS`, flown again here by
:func:`turbenv.synth.fly`), the models identified as the estimator does (:func:`turbenv.estimate.identify.fit_two_pass`;
``--single-pass``: least squares on the vane's α alone), one row each:

* held-out R² (time-blocked, :func:`turbenv.aero.holdout.blocked_holdout`) of the C_Z and C_m models against the
  FDR-derived coefficient they were fitted to (``*_fdr``) and against JSBSim's own coefficient treated alike
  (``*_jsbsim``; :func:`turbenv.validation.truth_coefficients`). The first is bounded by the noise
  of the FDR-derived target; ``Cm_fdr_vs_jsbsim`` is that target's own R² against JSBSim on the same
  held-out rows -- what the FDR carries;
* the quasi-steady C_Lα, C_mα, C_mδe at the opening trim against :func:`turbenv.jsbsim.jsbsim_derivatives`
  (JSBSim's model perturbed in α through the wind and in elevator at that trim), in %: C_mα and C_mδe *as
  flown* (``Cm_alpha_motion``, ``Cm_de_motion``: with the α̇ that the perturbation's own accelerations give,
  which is what a quasi-steady model of flight data can hold, JSBSim's α̇ being the kinematic one), and
  ``Cm_alpha_static_err_pct`` against the static C_mα (α̇ terms removed);
* ``ols_*``: the same derivatives by least squares of JSBSim's *own* states and coefficients over the flight
  (C_m and C_Z linear in α, q c/2V, δe, Mach, with the slow drift of the identification beside them,
  :func:`turbenv.aero.aerodynamics.drift_basis`): how far a linear model of this flight departs from the
  trim-point derivative even with perfect data.

C_mδe is not compared (NaN) where the elevator does not move (stick-fixed flights: its identification-band
standard deviation below 0.1°, the recorder's noise and 13-bit steps).

* ``*_jk_pct``: each derivative's time-blocked jackknife standard error in % of its value
  (:mod:`turbenv.estimate.jackknife`); ``identified``: every compared derivative has 2 se within 20 % (and, for
  the α derivatives of a record fitted without the instrument, a C_Z model R² of at least 0.8: the jackknife's
  reliability bound), i.e. the record itself says its derivatives are determined to the accuracy asked;
  ``within_20pct_identified`` is ``within_20pct`` over the identified derivatives only, ``*_identified`` says
  which those are.

``q_reliability`` is the partial reliability ratio of the C_m model's pitch-rate regressor
(:mod:`turbenv.estimate.reliability`); below 0.8 the C_m derivatives are not called identified.

``--models A320,B747,MD11,787-8`` flies instead the five flights per aircraft of ``validate_models.py`` (each at
its own cruise condition; the derivatives are JSBSim's for that aircraft and trim). ``--seed-offset K`` flies the
validation flights with their seeds plus K (other turbulence, doublets and noise in the same settings: flights
that no choice of the identification was made on; the shipped flight is then left out). ``--anti-alias`` flies
them with the recorder's ideal anti-alias filter (:func:`turbenv.synth.recorder.anti_aliased`; the shipped
flight is then left out): how much of each error the channels' aliasing makes. Its rows with a 1 Hz vane are not
comparable (the filter smooths such a vane at 0.4 Hz, and their identification takes its samples as instantaneous).
``--duration S`` flies every flight for S seconds instead of its scenario's default (140-300 s; the shipped
flight is then left out): how the errors and the jackknife's standard errors go with the record's length.
``--noise-free`` records them without the recorder's noise and quantisation (the same flights, the same channel
rates; the shipped flight is then left out): what is left of each error when the recorder's words are exact.

    python validation/validate_aero.py [-o TABLE.md] [--only N] [--single-pass] [--models A320,...] [--seed-offset K]
                                       [--anti-alias] [--duration S] [--noise-free]
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from turbenv.aero.aerodynamics import drift_basis
from turbenv.aircraft import load_aircraft
from turbenv.estimate.identify import fit_aerodynamics, fit_two_pass, trim_inputs
from turbenv.estimate.jackknife import derivative_jackknife
from turbenv.estimate.reconstruct import reconstruct
from turbenv.estimate.reliability import MIN_ELEVATOR_MOTION_RAD
from turbenv.fdr import read_fdr
from turbenv.paths import DEFAULT_FLIGHT
from turbenv.validation import VALIDATION_FLIGHTS, markdown_table, read_truth, truth_coefficients

DERIVATIVES = (("CL_alpha", "CL_alpha"), ("Cm_alpha", "Cm_alpha_motion"), ("Cm_elev", "Cm_de_motion"))


def jsbsim_least_squares(truth: pd.DataFrame, chord_m: float) -> dict[str, float]:
    """C_Lα (from C_Z), C_mα, C_mδe of a linear fit to JSBSim's own states and coefficients over the flight
    (a drift of time beside them, as the identification's C_m has)."""
    a = np.radians(truth["alpha_aero_deg"].to_numpy())
    qc = np.radians(truth["q_dps"].to_numpy()) * chord_m / (2.0 * truth["tas_mps"].to_numpy())
    de = np.radians(truth["elev_deg"].to_numpy())
    design = np.column_stack([np.ones_like(a), a, qc, de, truth["mach"].to_numpy(),
                              drift_basis(truth["time_s"].to_numpy())])
    cz = np.linalg.lstsq(design, truth["CZ_aero"].to_numpy(), rcond=None)[0]
    cm = np.linalg.lstsq(design, truth["Cm_aero"].to_numpy(), rcond=None)[0]
    return {"CL_alpha": -cz[1], "Cm_alpha_motion": cm[1], "Cm_de_motion": cm[3]}


def flight_row(folder: Path, single_pass: bool = False) -> dict[str, object]:
    """Fit and score the models of one flight folder (fdr.csv, aircraft.json, truth.csv, meta.json)."""
    fit = fit_aerodynamics if single_pass else fit_two_pass
    rec = reconstruct(read_fdr(folder / "fdr.csv"), load_aircraft(folder / "aircraft.json"))
    truth = read_truth(folder / "truth.csv")
    reference = truth_coefficients(truth, rec.t, rec.aircraft, folder / "truth.csv")
    aero = fit(rec, reference=reference)
    row: dict[str, object] = {}
    for coef in ("CZ", "Cm"):
        s = aero.scores[coef]
        row[f"{coef}_fdr"], row[f"{coef}_jsbsim"] = s["r2_test"], s["r2_test_reference"]
    row["Cm_fdr_vs_jsbsim"] = aero.scores["Cm"]["r2_test_target_reference"]
    row["q_reliability"] = aero.metadata["q_reliability"]
    spread = None if single_pass else derivative_jackknife(rec)  # its whole-record fit is the estimator's own
    if spread is None:
        qs = fit(rec, quasi_steady=True, holdout=False)
        mine = {k: float(v[0]) for k, v in qs.stability_derivatives(trim_inputs(rec)).items()}
    else:
        mine = {k: d.value for k, d in spread.items()}
    theirs = json.loads((folder / "meta.json").read_text())["derivatives_per_rad"]
    ols = jsbsim_least_squares(truth, rec.aircraft.chord_m)
    moving = aero.metadata["elevator_motion_rad"] >= MIN_ELEVATOR_MOTION_RAD
    for ours, jsb in DERIVATIVES:
        compared = moving or ours != "Cm_elev"
        row[f"{ours}_err_pct"] = 100.0 * (mine[ours] / theirs[jsb] - 1.0) if compared else float("nan")
        row[f"ols_{ours}_err_pct"] = 100.0 * (ols[jsb] / theirs[jsb] - 1.0) if compared else float("nan")
    row["Cm_alpha_static_err_pct"] = 100.0 * (mine["Cm_alpha"] / theirs["Cm_alpha"] - 1.0)
    errors = [float(row[f"{o}_err_pct"]) for o, _ in DERIVATIVES]  # type: ignore[arg-type]
    row["within_20pct"] = all(abs(e) <= 20.0 for e in errors if np.isfinite(e))
    if spread is not None:  # the jackknife of the estimator's own (two-pass) identification
        kept = []
        for (ours, _), e in zip(DERIVATIVES, errors, strict=True):
            row[f"{ours}_jk_pct"] = 100.0 * spread[ours].relative_se if np.isfinite(e) else float("nan")
            row[f"{ours}_identified"] = bool(np.isfinite(e) and spread[ours].identified())
            if row[f"{ours}_identified"]:
                kept.append(e)
        row["identified"] = len(kept) == sum(np.isfinite(e) for e in errors)
        row["within_20pct_identified"] = all(abs(e) <= 20.0 for e in kept)
    return row


def run(only: int | None = None, single_pass: bool = False, models: list[str] | None = None,
        seed_offset: int = 0, anti_alias: bool = False, duration_s: float | None = None,
        noise_free: bool = False) -> pd.DataFrame:
    """One row for the shipped flight, then one per validation flight (or per flight of each of ``models``; with
    a ``seed_offset``, ``anti_alias``, ``duration_s`` or ``noise_free``, the validation flights' seeds plus the
    offset and no shipped flight)."""
    from turbenv.synth import fly, write_flight

    if models:
        from validate_models import FLIGHTS, SEED_BASE  # the sibling script's flights

        from turbenv.jsbsim.models import aircraft_model

        cases = []
        for model in models:
            spec = aircraft_model(model)
            condition = {"model": model, "altitude_ft": spec.cruise_altitude_ft, "mach": spec.cruise_mach}
            cases += [(f"{model} {name}", scenario, SEED_BASE[model] + offset, {**condition, **options})
                      for name, scenario, offset, options in FLIGHTS]
        rows = []
    elif seed_offset or anti_alias or noise_free or duration_s is not None:
        cases = [(name, scenario, seed + seed_offset, options) for name, scenario, seed, options in VALIDATION_FLIGHTS]
        rows = []
    else:
        cases = list(VALIDATION_FLIGHTS)
        rows = [{"flight": "shipped (turbenv/data/flights/cat_severe_737)", "seed": 4,
                 **flight_row(DEFAULT_FLIGHT, single_pass)}]
    for name, scenario, seed, options in cases[:only]:
        t0 = time.perf_counter()
        with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            write_flight(fly(scenario, seed, anti_alias=anti_alias, duration_s=duration_s, noise=not noise_free,
                             quantize=not noise_free, **options), Path(tmp))
            rows.append({"flight": name, "seed": seed, **flight_row(Path(tmp), single_pass)})
        print(f"{name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    table = pd.DataFrame(rows)
    first = ["flight", "seed", "CZ_fdr", "CZ_jsbsim", "Cm_fdr", "Cm_jsbsim", "Cm_fdr_vs_jsbsim",
             *(f"{o}_err_pct" for o, _ in DERIVATIVES), "within_20pct"]
    return table[first + [c for c in table.columns if c not in first]]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", help="also write the table (Markdown) here")
    parser.add_argument("--only", type=int, default=None, help="only the first N validation flights")
    parser.add_argument("--single-pass", action="store_true", help="least squares on the vane's α alone")
    parser.add_argument("--models", default=None, help="comma-separated JSBSim models (validate_models.py's flights)")
    parser.add_argument("--seed-offset", type=int, default=0, help="fly the validation flights with seeds + K")
    parser.add_argument("--anti-alias", action="store_true", help="the recorder's ideal anti-alias filter on")
    parser.add_argument("--duration", type=float, default=None, help="fly every flight for this many seconds")
    parser.add_argument("--noise-free", action="store_true", help="record without the recorder's noise and steps")
    args = parser.parse_args()
    table = run(args.only, args.single_pass, args.models.split(",") if args.models else None, args.seed_offset,
                args.anti_alias, args.duration, args.noise_free)
    text = markdown_table(table, digits=3)
    print(text)
    if args.output:
        Path(args.output).write_text(text + "\n")


if __name__ == "__main__":
    main()
