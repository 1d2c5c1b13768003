"""``turbenv fit-aero``: step 5, the six fuzzy-logic aerodynamic models of a record."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from turbenv.commands._common import fdr_arguments, load_inputs


@click.command("fit-aero")
@fdr_arguments
@click.option("-o", "--output", required=True, type=click.Path(dir_okay=False), help="Model file (JSON).")
@click.option("--plots", type=click.Path(file_okay=False), default=None, help="Folder for the Fig. 1-2 plots.")
@click.option("--n-alpha-mf", type=click.IntRange(min=1), default=5, show_default=True,
              help="Membership functions on alpha.")
@click.option("--quasi-steady", is_flag=True, help="Leave out the unsteady inputs (alpha-dot, k1, beta-dot, k2).")
@click.option("--single-pass", is_flag=True,
              help="Least squares on the vane's α only (no second pass with α from the normal force as instrument).")
@click.option("--freeze", default="", metavar="NAMES",
              help="Comma-separated model inputs to leave out of every model that has them, e.g. qbar where the "
                   "record flew at one altitude and q̄ follows Mach (fit-aero warns then).")
@click.option("--truth", "truth_path", type=click.Path(exists=True, dir_okay=False), default=None,
              help="A synthetic flight's truth.csv: also score the held-out predictions against its coefficients.")
@click.option("--jackknife", is_flag=True,
              help="Also print the quasi-steady C_Lα, C_mα, C_mδe at the opening trim with their time-blocked "
                   "jackknife standard errors, and whether the record identifies them (2 se within 20 % and "
                   "the reliability of the vane and of the pitch rate at least 0.8), and if not why; and the "
                   "vane's quantisation step against α's motion in the identification band.")
def fit_aero(fdr: str, aircraft_path: str, mapping: str | None, window: tuple[float, float] | None, output: str,
             plots: str | None, n_alpha_mf: int, quasi_steady: bool, single_pass: bool, freeze: str,
             truth_path: str | None, jackknife: bool) -> None:
    """Fit the fuzzy-logic models C_X, C_Y, C_Z, C_l, C_m, C_n to FDR and write OUTPUT.

    The models are identified as the estimator does (two passes: the second takes α̇ and k₁ from the fused α
    and fits by instrumental variables, α from the normal force standing in for the noisy vane). Prints the
    multiple correlation coefficient R on the training data and on time-blocked held-out data; with --truth,
    also the held-out R² against the simulator's own coefficients (treated like the FDR's).
    """
    from turbenv.aero.aerodynamics import ALL_INPUTS, unknown_inputs  # deferred: CLI start-up
    from turbenv.estimate.identify import fit_aerodynamics, fit_two_pass  # deferred: CLI start-up
    from turbenv.estimate.reconstruct import reconstruct  # deferred: CLI start-up
    from turbenv.validation import read_truth, truth_coefficients  # deferred: CLI start-up

    frozen = tuple(name.strip() for name in freeze.split(",") if name.strip())
    unknown = unknown_inputs(frozen)
    if unknown:
        raise click.BadParameter(f"{', '.join(unknown)} is not a model input ({', '.join(ALL_INPUTS)})",
                                 param_hint="'--freeze'")
    record, aircraft = load_inputs(fdr, aircraft_path, mapping, window)
    rec = reconstruct(record, aircraft)
    reference = (truth_coefficients(read_truth(truth_path), rec.t, aircraft, truth_path)
                 if truth_path else None)
    fit = fit_aerodynamics if single_pass else fit_two_pass
    aero = fit(rec, n_alpha_mf, quasi_steady=quasi_steady, reference=reference, freeze=frozen)
    aero.save(output)
    from turbenv.estimate.reliability import MIN_ELEVATOR_MOTION_RAD  # deferred: CLI start-up

    motion = aero.metadata["elevator_motion_rad"]
    if motion < MIN_ELEVATOR_MOTION_RAD:
        click.echo(f"turbenv: warning: the elevator moves {np.degrees(motion):.3f}° RMS in the identification band "
                   f"(under {np.degrees(MIN_ELEVATOR_MOTION_RAD):g}°): C_mδe is the recorder's noise, not the "
                   "aircraft's, and the models are no plant for the env's elevator", err=True)
    speed = aero.speed_warning()
    if speed is not None:
        click.echo(f"turbenv: warning: {speed}", err=True)
    for coef, s in aero.scores.items():
        against = f", held-out R² {s['r2_test_reference']:.3f} against the truth" if reference else ""
        click.echo(f"{coef:>2}: R train {s['R_train']:.3f}  R held-out {s['R_test']:.3f}  "
                   f"(R² {s['r2_train']:.3f} / {s['r2_test']:.3f}, {s['n_samples']} samples{against})")
    for coef, w in aero.metadata.get("row_weights", {}).items():
        click.echo(f"{coef:>2}: rows weighted by the local reliability of q, mean {w['mean']:.2f}, "
                   f"{100 * w['below_half']:.0f} % of them below 0.5 (calm stretches count less)")
    if jackknife:
        from turbenv.estimate.identify import IDENTIFICATION_CUTOFF_HZ  # deferred: CLI start-up
        from turbenv.estimate.jackknife import N_BLOCKS, derivative_jackknife  # deferred: CLI start-up
        from turbenv.estimate.reliability import vane_resolution  # deferred: CLI start-up

        click.echo(f"pitch rate: partial reliability {aero.metadata['q_reliability']:.2f} in the C_m model"
                   + ("" if "q" in rec.record.channels else " (no q_dps channel: the pitch attitude differentiated)"))
        res = vane_resolution(rec.record["aoa"], IDENTIFICATION_CUTOFF_HZ)
        if res.step_rad > 0.0:
            click.echo(f"vane: {res.distinct} distinct values, step {np.degrees(res.step_rad):.3f}°; α moves "
                       f"{res.band_rms_steps:.2f} steps RMS in the identification band"
                       + (" -- under one step: the α derivatives rest on how the noise dithers the vane's quantiser"
                          if res.below_resolution else ""))
        for name, d in derivative_jackknife(rec, n_alpha_mf=n_alpha_mf).items():
            doubts = d.doubts()
            verdict = "identified" if not doubts else f"NOT identified by this record ({'; '.join(doubts)})"
            click.echo(f"{name:>8}: {d.value:+.4f} /rad, jackknife se {d.se:.4f} ({100 * d.relative_se:.1f} %, "
                       f"{N_BLOCKS} time blocks): {verdict}")
    if plots:
        from turbenv.estimate.plots import plot_coefficients  # deferred: CLI start-up

        for path in plot_coefficients(rec, aero, Path(plots)):
            click.echo(f"wrote {path}")
    click.echo(f"wrote {output}")
