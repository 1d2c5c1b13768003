"""The moment coefficients the identification is fitted to: rates' rates that keep their gain in the band."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from kinematic_flight import write_flight

from turbenv.aircraft import load_aircraft
from turbenv.estimate.identify import identification_frame, moment_coefficients, spline_rate, treatment
from turbenv.estimate.reconstruct import reconstruct
from turbenv.estimate.validation import low_pass
from turbenv.fdr import read_fdr

AIRCRAFT = Path(__file__).resolve().parents[1] / "data" / "aircraft" / "generic_twinjet.json"
RATE_HZ = 8.0


def _pitching_record(q: np.ndarray, t: np.ndarray) -> SimpleNamespace:
    """What :func:`moment_coefficients` reads of a reconstruction: a pure pitching motion ``q`` (rad/s)."""
    zero = np.zeros_like(t)
    frame = pd.DataFrame({"p_raw": zero, "q_raw": q, "r_raw": zero, "qbar": np.full_like(t, 1.0e4)})
    aircraft = SimpleNamespace(ixx=1.0e6, iyy=2.0e6, izz=3.0e6, ixz=0.0, wing_area_m2=100.0, span_m=30.0, chord_m=4.0)
    return SimpleNamespace(frame=frame, t=t, aircraft=aircraft)


@pytest.mark.parametrize("f_hz", [0.25, 0.5, 1.0])
def test_the_spline_rate_keeps_its_gain_to_the_cutoff(f_hz: float) -> None:
    t = np.arange(0.0, 120.0, 1.0 / RATE_HZ)
    w = 2 * np.pi * f_hz
    inner = slice(16, -16)
    exact = w * np.cos(w * t)
    np.testing.assert_allclose(spline_rate(np.sin(w * t), t)[inner], exact[inner], atol=0.005 * w)
    if f_hz == 1.0:  # what central differences do there: sin(wΔ)/(wΔ) = 0.90
        gain = np.gradient(np.sin(w * t), t)[inner] @ exact[inner] / (exact[inner] @ exact[inner])
        assert gain == pytest.approx(np.sin(w / RATE_HZ) / (w / RATE_HZ), abs=1e-3) and gain < 0.91


def test_a_pitching_moment_slope_is_not_attenuated_by_the_differentiation() -> None:
    """C_m = a·α with α spread evenly over 0.05-1 Hz (the identification's band) and the pitch rate its exact
    integral (I_yy q̇ = q̄ S c̄ C_m): the slope fitted on the identification's 1 Hz filter is a to 1 %, where
    central differences lose 3 % of it."""
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 600.0, 1.0 / RATE_HZ)
    w = 2 * np.pi * rng.uniform(0.05, 1.0, 80)
    phase = rng.uniform(0.0, 2 * np.pi, 80)
    alpha = 0.002 * np.cos(np.outer(t, w) + phase).sum(axis=1)
    a = -1.2
    rec = _pitching_record(np.zeros_like(t), t)
    ac = rec.aircraft
    gain = a * 1.0e4 * ac.wing_area_m2 * ac.chord_m / ac.iyy  # q̇ = gain·α
    rec.frame["q_raw"] = gain * 0.002 * (np.sin(np.outer(t, w) + phase) / w).sum(axis=1)
    keep = slice(80, -80)

    def slope(cm: np.ndarray) -> float:
        x, y = low_pass(alpha, RATE_HZ, 1.0)[keep], low_pass(cm, RATE_HZ, 1.0)[keep]
        return float(x @ y / (x @ x))

    assert slope(moment_coefficients(rec)["Cm"]) == pytest.approx(a, rel=0.01)
    assert slope(moment_coefficients(rec, np.gradient)["Cm"]) > 0.975 * a  # attenuated: |slope| 3 % short


@pytest.fixture(scope="module")
def rec(tmp_path_factory: pytest.TempPathFactory):
    path, _ = write_flight(tmp_path_factory.mktemp("kin"), duration_s=160.0)
    return reconstruct(read_fdr(path), load_aircraft(AIRCRAFT))


def test_central_differences_give_the_reconstructions_raw_coefficients(rec) -> None:
    """The moment equations are the reconstruction's: with its differentiation they give its ``*_raw`` columns."""
    same = moment_coefficients(rec, np.gradient)
    for k in ("Cl", "Cm", "Cn"):
        np.testing.assert_allclose(same[k], rec.frame[f"{k}_raw"].to_numpy(), rtol=1e-12, atol=1e-15)


def test_the_identification_frame_carries_the_spline_rate_moments(rec) -> None:
    train, _ = identification_frame(rec)
    how = treatment(rec)
    cm = moment_coefficients(rec)["Cm"]
    expect = low_pass(cm, RATE_HZ, how.cutoff_hz)[how.rows]
    np.testing.assert_allclose(train["Cm"].to_numpy(), expect, rtol=1e-10, atol=1e-12)
