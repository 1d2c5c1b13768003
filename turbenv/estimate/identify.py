"""Step 5 on a reconstruction: identify the six fuzzy-logic models from the FDR-derived coefficients.

Identification data must not be biased by the smoothing that serves the kinematics: the coefficients are
computed from interpolated (unsmoothed) accelerations and attitude accelerations, and the inputs and outputs
are then filtered *alike*, so that a linear relation between them survives the filter exactly while the
noise of the regressors (vane quantisation above all, whose errors-in-variables would attenuate C_Zα) is cut:

* vane at ≥ 2 Hz: every base-clock row, all inputs and outputs low-passed by the same zero-phase filter at
  ``min(0.7 Hz, 0.4 x vane rate)``; α is the interpolated (bias-corrected) vane;
* slower vane (1 Hz): the vane's own sample instants, raw vane against simultaneous values of the rest -- a
  1 Hz vane interpolated to 8 Hz would alias the turbulence, its instants do not.

On the filtered base clock the moment coefficients are the reconstruction's ``*_raw`` ones
(:func:`~turbenv.estimate.kinematics.moment_coefficients`): the rates' rates by the derivative of an
interpolating spline, not by central differences, which would scale the target down (by 10 % at 1 Hz,
5 % at the 0.7 Hz cutoff) against regressors that keep their gain.

The estimator identifies in two passes (:func:`fit_two_pass`, :func:`refit_with_fusion`). The first is the
above, by least squares. The second takes α̇ and k₁ from the fused α (:mod:`turbenv.estimate.alpha`) and fits
by instrumental variables, α inverted from the normal force standing in for the vane, whose noise, small as it
is, attenuates least-squares α derivatives because the other inputs explain most of α in level flight
(:func:`instrument_frame`). With a slow vane the second pass keeps only C_Z on the vane's instants and fits the
other five on the 8 Hz clock with the fused α as their α (:func:`treatment` with ``own_alpha``). The fusion
is made through the C_Z of the pass before, and again through the C_Z it gives, until it stops moving
(:func:`fusion_fitter`): the first pass's C_Z, fitted on the noisy vane, is too flat.

Two choices serve C_m. The cutoff is 0.7 Hz, not 1 Hz: without rate gyros q is the pitch attitude
differentiated, whose noise grows in the band as the cube of the cutoff while the rigid-body pitching (short
period near 0.25 Hz on a jet transport in cruise) is inside either band; with the recorder's noise the
C_m derivatives moved toward JSBSim's on the validation flights and on fresh seeds, and without it they did not
depend on the cutoff (README). And the C_m model is fitted with a slow drift of time beside it and left out of
it (:data:`DRIFTING`, :func:`turbenv.aero.aerodynamics.drift_basis`): the moment about the c.g. drifts as the
c.g. moves with the fuel burned, the trim elevator drifts with it, and a model made to explain the drift by
the elevator takes the trim's change for control power (C_mδe 6-18 % low on noise-free JSBSim flights, -12 to
+1 % with the drift left out). Its rows are weighted by the local reliability of the pitch rate
(:func:`turbenv.estimate.reliability.excitation_weights`, :data:`WEIGHTED`), so that the calm stretches of a
long record, whose q is the attitude's noise alone, do not attenuate the derivatives.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
import pandas as pd

from turbenv.aero.aerodynamics import ALL_INPUTS, COEFFICIENTS, FuzzyAerodynamics
from turbenv.aircraft.loader import aircraft_to_dict
from turbenv.estimate.alpha import FusedAlpha, best_fusion, linear_fusion
from turbenv.estimate.kinematics import reduced_frequency
from turbenv.estimate.reconstruct import Reconstruction
from turbenv.estimate.reliability import (
    Treatment,
    elevator_motion,
    excitation_weights,
    rate_noise_variance,
    rate_reliability,
)
from turbenv.estimate.timebase import gcv_scores, smooth_channel

IDENTIFICATION_CUTOFF_HZ = 0.7  # the pitch attitude's noise, differentiated, grows as f^3 in q's band: README
MIN_FUSION_R2 = 0.8  # C_Z model R² (signal over noise of the normal force) needed to invert it for α
MAX_FUSIONS = 3  # the fusion through each pass's C_Z in turn (fusion_fitter); 1 Hz vanes converge at the second
FUSION_TOLERANCE_RAD = float(np.radians(0.001))  # RMS change of the fused α that ends the iteration
MIN_RATE_FOR_FILTERED_FIT_HZ = 2.0
EDGE_S = 2.0  # filter edge effects left out of the training rows
DRIFTING: tuple[str, ...] = ("Cm",)  # about the c.g., which moves with the fuel burned (not recorded)
WEIGHTED: tuple[str, ...] = ("Cm",)  # rows weighted by the local reliability of q (excitation_weights)


def vane_rows(rec: Reconstruction) -> tuple[np.ndarray, np.ndarray]:
    """Base-clock rows of the vane's own samples, and the (bias-corrected) vane values there."""
    vane = rec.record["aoa"]
    idx = np.clip(np.searchsorted(rec.t, vane.time_s - 1e-9), 0, rec.t.size - 1)
    rows, first = np.unique(idx, return_index=True)
    return rows, vane.values[first] - rec.biases.values.get("aoa_bias", 0.0)


def frame_with_alpha(rec: Reconstruction, alpha: np.ndarray) -> pd.DataFrame:
    """The reconstruction frame with α̇ and k₁ taken from another α history (e.g. the fused one)."""
    fr = rec.frame.copy()
    t = rec.t
    fr["alpha_dot"] = np.gradient(alpha, t)
    fr["k1"] = reduced_frequency(alpha, fr["alpha_dot"].to_numpy(), fr["V_a"].to_numpy(), rec.aircraft.chord_m,
                                 float(t[1] - t[0]))
    return fr


def treatment(rec: Reconstruction, own_alpha: bool = False) -> Treatment:
    """The identification's treatment (module docstring): a slow vane's own instants, raw; otherwise all rows
    low-passed at ``min(IDENTIFICATION_CUTOFF_HZ, 0.4 x vane rate)``, edges dropped. ``own_alpha``: α comes from
    an 8 Hz history (the fused α), not from the vane, so the filtered base clock is used at
    :data:`IDENTIFICATION_CUTOFF_HZ` whatever the vane's rate."""
    vane = rec.record["aoa"]
    t = rec.t
    if vane.rate_hz < MIN_RATE_FOR_FILTERED_FIT_HZ and not own_alpha:
        return Treatment(vane_rows(rec)[0], None)
    keep = np.flatnonzero((t >= t[0] + EDGE_S) & (t <= t[-1] - EDGE_S))
    return Treatment(keep, IDENTIFICATION_CUTOFF_HZ if own_alpha else min(IDENTIFICATION_CUTOFF_HZ, 0.4 * vane.rate_hz))


def treat_alike(rec: Reconstruction, columns: dict[str, np.ndarray], how: Treatment | None = None) -> pd.DataFrame:
    """Base-clock columns (e.g. a simulator's own coefficients) on the identification's rows, filtered alike."""
    how = how or treatment(rec)
    return pd.DataFrame({k: how.apply(rec, v) for k, v in columns.items()}, index=rec.frame.index[how.rows])


def identification_frame(
    rec: Reconstruction, alpha: np.ndarray | None = None, own_alpha: bool = False
) -> tuple[pd.DataFrame, str]:
    """The training samples of the six models (see the module docstring) and a one-line description.

    ``alpha`` (e.g. the fused α) gives α̇ and k₁; with ``own_alpha`` it is also the models' α, on the filtered
    base clock (:func:`treatment`) -- for a slow vane, whose own instants are otherwise the rows.
    """
    if own_alpha and alpha is None:
        raise ValueError("own_alpha needs an alpha history")
    fr = rec.frame if alpha is None else frame_with_alpha(rec, alpha)
    vane = rec.record["aoa"]
    how = treatment(rec, own_alpha)
    if how.cutoff_hz is None:
        train = fr.iloc[how.rows].copy()
        train["alpha"] = vane_rows(rec)[1]
        return train, f"{how.rows.size} vane instants ({vane.rate_hz:.2g} Hz vane)"
    t = rec.t
    train = fr.copy()
    if own_alpha:
        train["alpha"] = alpha
    else:
        train["alpha"] = smooth_channel(vane, lam=0.0)(t) - rec.biases.values.get("aoa_bias", 0.0)
    for k in ("p", "q", "r", "Cl", "Cm", "Cn"):  # unattenuated rates and moment coefficients
        train[k] = train[f"{k}_raw"]
    whole = Treatment(np.arange(t.size), how.cutoff_hz)
    for col in dict.fromkeys(ALL_INPUTS + tuple(COEFFICIENTS)):
        train[col] = whole.apply(rec, train[col].to_numpy())
    # α̇ and k₁ of the very α the models see (a rate of a differently smoothed α would masquerade as α)
    alpha_seen = train["alpha"].to_numpy()
    train["alpha_dot"] = np.gradient(alpha_seen, t)
    train["k1"] = reduced_frequency(alpha_seen, train["alpha_dot"].to_numpy(), train["V_a"].to_numpy(),
                                    rec.aircraft.chord_m, float(t[1] - t[0]))
    source = "the fused α" if own_alpha else "the vane"
    return train.iloc[how.rows], (f"{how.rows.size} base-clock rows, α from {source}, inputs and outputs "
                                  f"low-passed alike at {how.cutoff_hz:.2g} Hz")


def fit_aerodynamics(
    rec: Reconstruction,
    n_alpha_mf: int = 5,
    alpha: np.ndarray | None = None,
    quasi_steady: bool = False,
    holdout: bool = True,
    reference: dict[str, np.ndarray] | None = None,
    alpha_instrument: np.ndarray | None = None,
    exclude_s: tuple[float, float] | None = None,
    only: tuple[str, ...] | None = None,
    freeze: tuple[str, ...] = (),
) -> FuzzyAerodynamics:
    """The six fuzzy models of a reconstruction; ``alpha`` (e.g. the fused α) gives α̇ and k₁ when given.

    ``quasi_steady`` leaves the unsteady inputs out, ``holdout=False`` skips the held-out scores (see
    :meth:`FuzzyAerodynamics.fit_frame`). ``reference`` (coefficient name -> values on the base clock, e.g.
    :func:`turbenv.validation.truth_coefficients` of a synthetic flight) is treated like the
    identification targets and scores the held-out predictions against it too. ``alpha_instrument`` (on the
    base clock; e.g. :attr:`turbenv.estimate.alpha.FusedAlpha.alpha_lift`, α from the normal force alone) fits
    by instrumental variables against the vane's noise (:func:`instrument_frame`). ``exclude_s = (t0, t1)``
    leaves the training rows with t0 <= t < t1 out (a time block, for :mod:`turbenv.estimate.jackknife`).
    ``only``: fit these models alone (:meth:`FuzzyAerodynamics.fit_frame`; no pitch-rate reliability unless C_m
    is among them). ``freeze``: inputs frozen out of every model (:meth:`FuzzyAerodynamics.fit_frame`).
    """
    slow_vane = rec.record["aoa"].rate_hz < MIN_RATE_FOR_FILTERED_FIT_HZ
    # with a slow vane and an 8 Hz α history, only C_Z stays on the vane's instants (fitted on the fused α it
    # would reproduce the fusion's own C_Z): the other five see the fused α on the filtered 8 Hz clock
    split = slow_vane and alpha is not None
    train, how = identification_frame(rec, alpha)
    frames: dict[str, tuple[pd.DataFrame, Treatment]] = {c: (train, treatment(rec)) for c in COEFFICIENTS}
    if split:
        fused_frame, how_f = identification_frame(rec, alpha, own_alpha=True)
        frames.update({c: (fused_frame, treatment(rec, own_alpha=True)) for c in COEFFICIENTS if c != "CZ"})
        how = f"C_Z: {how}; the others: {how_f}"
    if only is not None:
        frames = {c: frames[c] for c in only}
    # weights of the whole record's rows, before a jackknife block is left out (a row's weight is its minute's)
    noise_var = {c: rate_noise_variance(rec, frames[c][1]) for c in dict.fromkeys((*WEIGHTED, "Cm")) if c in frames}
    weights = {c: pd.Series(excitation_weights(rec, *frames[c], noise_var=noise_var[c]), index=frames[c][0].index)
               for c in WEIGHTED if c in frames}
    fr = rec.frame
    meta = {
        "aircraft": aircraft_to_dict(rec.aircraft),
        "thrust": rec.thrust.to_dict(),
        "source": str(rec.record.path),
        "training": how,
        "trim": {k: float(fr[k].iloc[: max(8, len(fr) // 20)].median())
                 for k in ("V_a", "alt", "mach", "alpha", "theta", "elev", "mass", "qbar")},
        "alpha_instrumented": alpha_instrument is not None,
        "elevator_motion_rad": elevator_motion(train),  # whether the record can determine C_mδe at all
    }
    ref = {c: treat_alike(rec, reference, t) for c, (_, t) in frames.items()} if reference else None
    inst = None
    if alpha_instrument is not None:
        inst = {c: instrument_frame(rec, f, alpha_instrument, t) for c, (f, t) in frames.items()}
        meta["training"] += "; instrumental variables: α from the normal force as the vane's instrument"
    meta["row_weights"] = {c: {"mean": round(float(w.mean()), 4), "below_half": round(float((w < 0.5).mean()), 4)}
                           for c, w in weights.items()}
    if exclude_s is None:  # of the whole record's rows (a jackknife block's fit has no use for it)
        if "Cm" in frames:
            meta["q_reliability"] = rate_reliability(rec, *frames["Cm"], weights.get("Cm"), noise_var["Cm"])
    else:
        t0, t1 = exclude_s
        frames = {c: (_outside(rec, f, t0, t1), t) for c, (f, t) in frames.items()}
        ref = {c: _outside(rec, f, t0, t1) for c, f in ref.items()} if ref else None
        inst = {c: _outside(rec, f, t0, t1) for c, f in inst.items()} if inst else None
        weights = {c: w.loc[frames[c][0].index] for c, w in weights.items()}
        meta["training"] += f"; rows of {t0:g}-{t1:g} s left out"
    return FuzzyAerodynamics.fit_frame({c: f for c, (f, _) in frames.items()}, None, n_alpha_mf=n_alpha_mf,
                                       metadata=meta, quasi_steady=quasi_steady, holdout=holdout, reference=ref,
                                       instruments=inst, drifting=DRIFTING, only=only, freeze=freeze,
                                       weights={c: w.to_numpy() for c, w in weights.items()})


def _outside(rec: Reconstruction, frame: pd.DataFrame, t0: float, t1: float) -> pd.DataFrame:
    """The rows of an identification frame (indexed by base-clock row) outside t0 <= t < t1."""
    t = rec.t[frame.index.to_numpy()]
    return frame[(t < t0) | (t >= t1)]


Fitter = Callable[..., FuzzyAerodynamics]
"""A final fit with the passes before it done: keyword arguments ``holdout``, ``reference``, ``exclude_s`` of
:func:`fit_aerodynamics`."""


def vane_linear_fusion(rec: Reconstruction) -> FusedAlpha | None:
    """The record's :func:`~turbenv.estimate.alpha.linear_fusion` (its frame, vane and vane bias)."""
    return linear_fusion(rec.frame, rec.record["aoa"], rec.biases.values.get("aoa_bias", 0.0))


def fusion_fitter(rec: Reconstruction, first: FuzzyAerodynamics, n_alpha_mf: int = 5,
                  quasi_steady: bool = False, *, linear: FusedAlpha | None,
                  freeze: tuple[str, ...] = ()) -> tuple[Fitter, FusedAlpha]:
    """The second pass's fit, α fused through a C_Z model (:func:`turbenv.estimate.alpha.best_fusion`) giving α̇
    and k₁ and α from the normal force alone as the vane's instrument; and the fusion.

    The fusion is iterated to its fixed point: first through ``first``'s C_Z, then through the C_Z of the fit it
    gives, until the fused α moves by less than :data:`FUSION_TOLERANCE_RAD` (RMS) or after
    :data:`MAX_FUSIONS`. The first pass's C_Z is fitted by least squares on the vane and its slope is
    attenuated by the vane's noise; inverted, it makes α from the normal force too large by as much. With a
    4 Hz vane that does not matter (α from the normal force is only the vane's instrument, whose scale the
    instrumental-variable fit does not see); with a 1 Hz vane the other five models take the fused α as their
    α, and their α derivatives came out low by the attenuation (C_mα -17 to -26 % on the 1 Hz cat-severe and
    1-cos records, -3 to -20 % through the second pass's instrumented C_Z; README). ``linear``: the record's
    :func:`vane_linear_fusion`, the same in every round.
    """
    vane, bias = rec.record["aoa"], rec.biases.values.get("aoa_bias", 0.0)

    def fit_with(fusion: FusedAlpha) -> Fitter:
        return partial(fit_aerodynamics, rec, n_alpha_mf, alpha=fusion.alpha, quasi_steady=quasi_steady,
                       alpha_instrument=fusion.alpha_lift, freeze=freeze)

    fused, _ = best_fusion(rec.frame, first, vane, bias, linear)
    for _ in range(MAX_FUSIONS - 1):
        again, _ = best_fusion(rec.frame, fit_with(fused)(holdout=False, only=("CZ",)), vane, bias, linear)
        moved = float(np.sqrt(np.mean((again.alpha - fused.alpha) ** 2)))
        fused = again
        if moved < FUSION_TOLERANCE_RAD:
            break
    return fit_with(fused), fused


def refit_with_fusion(
    rec: Reconstruction,
    first: FuzzyAerodynamics,
    n_alpha_mf: int = 5,
    quasi_steady: bool = False,
    holdout: bool = True,
    reference: dict[str, np.ndarray] | None = None,
    *,
    linear: FusedAlpha | None,
) -> tuple[FuzzyAerodynamics, FusedAlpha]:
    """The second identification pass (:func:`fusion_fitter`; ``linear`` its record's :func:`vane_linear_fusion`):
    the models and the fusion."""
    fit, fused = fusion_fitter(rec, first, n_alpha_mf, quasi_steady, linear=linear)
    return fit(holdout=holdout, reference=reference), fused


def two_pass_fitter(rec: Reconstruction, n_alpha_mf: int = 5, quasi_steady: bool = False,
                    freeze: tuple[str, ...] = ()) -> Fitter:
    """The estimator's final fit with the first pass done: the second pass (:func:`fusion_fitter`) when the first
    pass's C_Z carries α (training R² >= :data:`MIN_FUSION_R2`), else the first pass again (vane α, least squares)."""
    first = fit_aerodynamics(rec, n_alpha_mf, quasi_steady=quasi_steady, holdout=False, freeze=freeze)
    if first.scores["CZ"]["r2_train"] < MIN_FUSION_R2:
        return partial(fit_aerodynamics, rec, n_alpha_mf, quasi_steady=quasi_steady, freeze=freeze)
    return fusion_fitter(rec, first, n_alpha_mf, quasi_steady, linear=vane_linear_fusion(rec), freeze=freeze)[0]


def fit_two_pass(
    rec: Reconstruction,
    n_alpha_mf: int = 5,
    quasi_steady: bool = False,
    holdout: bool = True,
    reference: dict[str, np.ndarray] | None = None,
    freeze: tuple[str, ...] = (),
) -> FuzzyAerodynamics:
    """The models as the estimator identifies them (:func:`two_pass_fitter`)."""
    return two_pass_fitter(rec, n_alpha_mf, quasi_steady, freeze)(holdout=holdout, reference=reference)


def instrument_frame(
    rec: Reconstruction, train: pd.DataFrame, alpha_instrument: np.ndarray, how: Treatment | None = None
) -> pd.DataFrame:
    """The instruments of an identification frame's rows: α (and its α̇, k₁) replaced by ``alpha_instrument``.

    The vane's noise attenuates every α derivative fitted by least squares (errors-in-variables), the more so
    as the other inputs explain most of α (q̄, Mach and the elevator follow it in level flight). α inverted
    from the normal force needs no vane: its errors (accelerometer noise, the C_Z model's misfit) are
    independent of the vane's, and a wrong scale of it does not matter to the instrumental-variable fit. All
    other inputs are their own instruments. ``how``: the frame's :class:`Treatment` (default the vane's).
    """
    how = how or treatment(rec)
    t = rec.t
    whole = Treatment(np.arange(t.size), how.cutoff_hz)
    a = whole.apply(rec, alpha_instrument)
    a_dot = np.gradient(a, t)
    k1 = reduced_frequency(a, a_dot, rec.frame["V_a"].to_numpy(), rec.aircraft.chord_m, float(t[1] - t[0]))
    inst = train.copy()
    inst["alpha"], inst["alpha_dot"], inst["k1"] = a[how.rows], a_dot[how.rows], k1[how.rows]
    return inst


def trim_inputs(rec: Reconstruction, rows: int = 400) -> dict[str, np.ndarray]:
    """Model inputs at the record's opening trim: medians of its first ``rows`` base-clock rows (50 s at 8 Hz),
    rates, sideslip, bank, lateral controls and the unsteady inputs zero -- where a stability-derivative table
    (or :func:`turbenv.jsbsim.jsbsim_derivatives` at the synthetic flight's trim) gives its derivatives."""
    fr = rec.frame
    point = {c: np.array([float(np.median(fr[c].iloc[:rows]))]) for c in fr.columns}
    for k in ("alpha_dot", "q", "k1", "beta", "p", "r", "phi", "k2", "ail", "rud", "beta_dot"):
        point[k] = np.zeros(1)
    return point


@dataclass
class Identification:
    """Step 5's result: the fuzzy models, the frame they were fitted on, α_total and its 1-σ error (rad; an
    array where it varies along the record); what was decided about α_total is in the reconstruction's notes."""

    aero: FuzzyAerodynamics
    frame: pd.DataFrame
    alpha_total: np.ndarray
    sigma_alpha: float | np.ndarray


def identify(rec: Reconstruction, n_alpha_mf: int = 5, quasi_steady: bool = False,
             fuse: bool = True) -> Identification:
    """The six fuzzy models of ``rec`` and α_total: the vane sharpened by the normal force where that predicts a
    left-out vane sample at least as well as the vane's own smoothing (GCV), else the vane alone; ``fuse``
    False takes the vane alone without trying. The models are scored held-out in either case."""
    fr = rec.frame
    aero = fit_aerodynamics(rec, n_alpha_mf, quasi_steady=quasi_steady, holdout=not fuse)
    vane = rec.record["aoa"]
    alpha_total, sigma = fr.alpha.to_numpy(), max(rec.smoothed["aoa"].residual_rms, 1e-5)
    notes = rec.notes
    cz_r2 = aero.scores["CZ"]["r2_train"]
    if fuse and cz_r2 < MIN_FUSION_R2:
        notes.append(f"C_Z varies too little above its noise to sharpen the vane (R² {cz_r2:.2f} < "
                     f"{MIN_FUSION_R2}): vane used alone")
    elif fuse:
        # refit with α̇ and k₁ from the fused α, α from the normal force as the vane's instrument
        linear = vane_linear_fusion(rec)  # fr_f differs from rec.frame in α̇ and k₁ only, which it does not use
        aero_f, fused = refit_with_fusion(rec, aero, n_alpha_mf, quasi_steady, linear=linear)
        fr_f = frame_with_alpha(rec, fused.alpha)
        fused, source = best_fusion(fr_f, aero_f, vane, rec.biases.values.get("aoa_bias", 0.0), linear)
        # the fusion must predict a vane sample left out at least as well as the vane's own smoothing does (GCV:
        # in-sample scatter would favour the vane spline, which spends far more degrees of freedom on the samples)
        vane_gcv = float(np.sqrt(gcv_scores(vane.time_s, vane.values, np.array([rec.smoothed["aoa"].lam]))[0]))
        if fused.gcv_rms <= vane_gcv:
            aero, fr, alpha_total = aero_f, fr_f, fused.alpha
            # the fusion's error scale, local where it is larger (inside turbulence) than over the whole record
            sigma = np.maximum(max(fused.correction_rms, 1e-5), fused.correction_local)
            notes.append(f"α_total: the vane sharpened by the normal force through the {source} C_Z model "
                         f"(GCV error {np.degrees(fused.gcv_rms):.3f}° vs the vane's own {np.degrees(vane_gcv):.3f}°)")
        else:
            notes.append(f"the normal-force model does not sharpen the vane (GCV error "
                         f"{np.degrees(fused.gcv_rms):.3f}° > the vane's own {np.degrees(vane_gcv):.3f}°): "
                         "vane used alone")
    if np.isnan(aero.scores["CZ"]["r2_test"]):  # the vane is used alone: score the kept models held-out
        aero = fit_aerodynamics(rec, n_alpha_mf, quasi_steady=quasi_steady)
    return Identification(aero, fr, alpha_total, sigma)
