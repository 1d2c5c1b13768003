"""The measured angle of attack on the base clock: the vane, sharpened by the 8 Hz normal force.

A vane recorded at 1 Hz (or 4 Hz, quantised) carries little of the fast α variation that the 8 Hz normal
acceleration shows. The fitted normal-force model C_Z(α, ...) is inverted for α at every base-clock tick
(Newton from the smoothed vane: α_lift solves C_Z,model(α, inputs(t)) = C_Z,data(t)); the vane then fixes
what the model cannot: the smoothed residual (vane - α_lift) at the vane's own sample times is added back.
The result follows the vane at low frequency and the normal force at high frequency -- a complementary
fusion whose crossover the GCV smoothing of the residual sets from the residual's own spectrum. On the JSBSim
validation flights the residual is nearly white (0.07-0.12° at the vane samples, model error and vane noise)
and GCV keeps only its slow part: a crossover near 0.006 Hz, so the vane fixes the level and the trend and the
normal force everything faster. :attr:`FusedAlpha.gcv_rms` lets the caller check that this predicts a vane
sample left out at least as well as the vane's own smoothing.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.estimate.timebase import gcv_scores, smooth_channel
from turbenv.fdr.record import Channel


@dataclass
class FusedAlpha:
    """α_total on the base clock with its diagnostics."""

    alpha: np.ndarray
    alpha_lift: np.ndarray
    residual_rms: float  # RMS of (vane - α_lift) at the vane samples, rad
    correction_rms: float  # RMS of (smoothed residual - raw residual) at the vane samples: fusion error scale, rad
    gcv_rms: float  # √GCV of the residual's smoothing: RMS error of predicting a vane sample left out, rad


def fuse_alpha(
    frame: pd.DataFrame, aero: FuzzyAerodynamics, vane: Channel, vane_bias: float, iterations: int = 3
) -> FusedAlpha:
    """Invert the C_Z model for α on the base clock and tie it to the (bias-corrected) vane samples."""
    inputs = {c: frame[c].to_numpy() for c in frame.columns}
    alpha = frame["alpha"].to_numpy().copy()
    cz_data = frame["CZ"].to_numpy()
    for _ in range(iterations):
        inputs["alpha"] = alpha
        cz = aero.coefficient("CZ", inputs)
        cza = aero.derivative("CZ", "alpha", inputs)
        cza = np.where(cza < -0.5, cza, -0.5)  # C_Zα is strongly negative in attached flow; guard the Newton step
        alpha = alpha - np.clip((cz - cz_data) / cza, -0.05, 0.05)
    t = frame["time_s"].to_numpy()
    resid_samples = vane.values - vane_bias - np.interp(vane.time_s, t, alpha)
    resid_ch = Channel("aoa_residual", vane.column, vane.time_s, resid_samples, vane.rows)
    sm = smooth_channel(resid_ch)
    fused = alpha + sm(t)
    return FusedAlpha(
        alpha=fused,
        alpha_lift=alpha,
        residual_rms=float(np.sqrt(np.mean(resid_samples**2))),
        correction_rms=float(sm.residual_rms),
        gcv_rms=float(np.sqrt(gcv_scores(vane.time_s, resid_samples, np.array([sm.lam]))[0])),
    )
