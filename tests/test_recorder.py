"""The recorder's ideal anti-alias option: content above a channel's Nyquist frequency is kept out of its
samples, content in the identification band passes (no JSBSim needed: a synthetic 40 Hz table)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from turbenv.synth.recorder import INTERNAL_RATE_HZ, channel_specs, record_fdr

DURATION_S = 60.0


def _internal() -> pd.DataFrame:
    t = np.arange(int(DURATION_S * INTERNAL_RATE_HZ) + 1) / INTERNAL_RATE_HZ
    table = {"time_s": t}
    for spec in channel_specs():
        table[spec.source] = np.full(t.size, 1.0)
    # the vane (4 Hz): 1 deg at 0.2 Hz, and 0.5 deg at 3.3 Hz, which 4 Hz sampling folds to 0.7 Hz
    table["alpha_aero_deg"] = np.sin(2 * np.pi * 0.2 * t) + 0.5 * np.sin(2 * np.pi * 3.3 * t)
    return pd.DataFrame(table)


def _amplitude(t: np.ndarray, x: np.ndarray, f_hz: float) -> float:
    """Amplitude of the f_hz sinusoid in samples x(t) by least squares (with a constant)."""
    w = 2 * np.pi * f_hz * t
    coef = np.linalg.lstsq(np.column_stack([np.ones_like(t), np.sin(w), np.cos(w)]), x, rcond=None)[0]
    return float(np.hypot(coef[1], coef[2]))


def _vane(anti_alias: bool) -> tuple[np.ndarray, np.ndarray]:
    fdr = record_fdr(_internal(), DURATION_S, DURATION_S, channel_specs(), seed=0, noise=False, quantize=False,
                     anti_alias=anti_alias)
    rows = fdr["aoa_deg"].notna() & fdr["time_s"].between(5.0, DURATION_S - 5.0)  # away from the filter's edges
    return fdr.loc[rows, "time_s"].to_numpy(), fdr.loc[rows, "aoa_deg"].to_numpy()


def test_exact_samples_alias_and_the_ideal_filter_does_not():
    t, x = _vane(anti_alias=False)
    assert _amplitude(t, x, 0.7) > 0.49  # the 3.3 Hz component, folded to 0.7 Hz at full amplitude
    t, x = _vane(anti_alias=True)
    assert _amplitude(t, x, 0.7) < 0.01  # 1.6 Hz zero-phase Butterworth: 3.3 Hz down by ~50 dB
    assert abs(_amplitude(t, x, 0.2) - 1.0) < 1e-3  # the band's content passes


def test_anti_alias_is_off_by_default():
    a = record_fdr(_internal(), DURATION_S, DURATION_S, channel_specs(), seed=0)
    b = record_fdr(_internal(), DURATION_S, DURATION_S, channel_specs(), seed=0, anti_alias=False)
    pd.testing.assert_frame_equal(a, b)
