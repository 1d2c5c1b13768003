"""turbenv.estimate.reliability: the noise of the C_m model's pitch rate, measured against a JSBSim flight recorded
twice -- with the recorder's noise and without it -- whose difference is that noise exactly; and the row weights
it gives the C_m fit, on a made-up record and on a JSBSim gust with a long calm after it; and the vane's
resolution against α's motion, on made-up vanes and on the recorder's 11-bit one in light turbulence."""

from __future__ import annotations

import json
import warnings
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from turbenv.aircraft import load_aircraft
from turbenv.estimate import identify, reliability
from turbenv.estimate.identify import (
    IDENTIFICATION_CUTOFF_HZ,
    Treatment,
    fit_aerodynamics,
    identification_frame,
    treatment,
)
from turbenv.estimate.reconstruct import Reconstruction, reconstruct
from turbenv.estimate.reliability import excitation_weights, rate_noise_variance, rate_reliability, vane_resolution
from turbenv.fdr import Channel, read_fdr


def _flown(tmp: Path, scenario: str = "dryden", seed: int = 52, duration_s: float = 150.0,
           **options: object) -> Reconstruction:
    pytest.importorskip("jsbsim")
    from turbenv.synth import fly, write_flight

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        write_flight(fly(scenario, seed, duration_s=duration_s, **options), tmp)
        return reconstruct(read_fdr(tmp / "fdr.csv"), load_aircraft(tmp / "aircraft.json"))


@pytest.fixture(scope="module")
def flights(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Reconstruction]:
    return {name: _flown(tmp_path_factory.mktemp(name), **options) for name, options in
            (("noisy", {}), ("clean", {"noise": False, "quantize": False}), ("gyros", {"rates": True}))}


def test_excitation_weights_are_the_local_reliability_of_q(monkeypatch: pytest.MonkeyPatch) -> None:
    """White noise of a known variance everywhere, a pitching oscillation in the middle third: the weights are
    the floor in the calm (the noise alone), ``1 - noise / (noise + signal)`` where it pitches."""
    rate_hz, noise_sd, amp = 8.0, 0.002, 0.006
    t = np.arange(0.0, 600.0, 1.0 / rate_hz)
    pitching = (t >= 200.0) & (t < 400.0)
    q = np.random.default_rng(3).normal(0.0, noise_sd, t.size) + np.where(pitching, amp * np.sin(1.6 * t), 0.0)
    monkeypatch.setattr(reliability, "rate_noise_variance", lambda rec, how: noise_sd**2)
    rec = SimpleNamespace(t=t)
    w = excitation_weights(rec, pd.DataFrame({"q": q}), Treatment(np.arange(t.size), None))  # type: ignore[arg-type]
    lam = 1.0 - noise_sd**2 / (noise_sd**2 + amp**2 / 2)
    inside, calm = (t >= 240.0) & (t < 360.0), (t < 160.0) | (t >= 440.0)
    assert np.median(w[inside]) == pytest.approx(lam, abs=0.02)
    assert np.median(w[calm]) < 0.1 and w.min() >= reliability.WEIGHT_FLOOR and w.max() <= 1.0


@pytest.mark.jsbsim
def test_the_pitch_rate_noise_is_what_the_recorder_put_in(flights) -> None:
    noisy, clean = flights["noisy"], flights["clean"]
    how = treatment(noisy)
    true = float(np.var(how.apply(noisy, noisy.frame["q_raw"].to_numpy() - clean.frame["q_raw"].to_numpy())))
    assert rate_noise_variance(noisy, how) == pytest.approx(true, rel=0.25)


@pytest.mark.jsbsim
def test_without_gyros_the_pitch_rate_is_unreliable_and_with_them_it_is_not(flights) -> None:
    """Moderate turbulence under the autopilot: most of what the other regressors leave of the differentiated
    attitude is its noise; an 8 Hz gyro's noise is not differentiated. The identification reports it."""
    lam = {}
    for name in ("noisy", "gyros"):
        rec = flights[name]
        frame, _ = identification_frame(rec)
        how = treatment(rec)
        lam[name] = rate_reliability(rec, frame, how, excitation_weights(rec, frame, how))
        models = fit_aerodynamics(rec, quasi_steady=True, holdout=False)
        assert models.metadata["q_reliability"] == pytest.approx(lam[name])
    assert lam["noisy"] < 0.8 < lam["gyros"]


@pytest.mark.jsbsim
def test_weighting_the_pitching_rows_helps_the_gust_of_a_long_calm_record(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ten minutes with one 1-cos gust under the autopilot, no gyros: most rows' q is the attitude's noise, and the
    unweighted C_m derivatives are attenuated (C_mα -38 %, C_mδe -39 % against JSBSim's as flown on this record).
    Weighted by the local reliability of q both come nearer JSBSim's, and the weighted reliability is higher."""
    rec = _flown(tmp_path, "one-minus-cosine", 41, 600.0)
    truth = json.loads((tmp_path / "meta.json").read_text())["derivatives_per_rad"]
    at = identify.trim_inputs(rec)
    err, lam = {}, {}
    for label, weighted in (("plain", ()), ("weighted", ("Cm",))):
        monkeypatch.setattr(identify, "WEIGHTED", weighted)
        models = identify.fit_two_pass(rec, quasi_steady=True, holdout=False)
        d = models.stability_derivatives(at)
        err[label] = (abs(d["Cm_alpha"][0] / truth["Cm_alpha_motion"] - 1),
                      abs(d["Cm_elev"][0] / truth["Cm_de_motion"] - 1))
        lam[label] = models.metadata["q_reliability"]
    assert err["weighted"][0] < err["plain"][0] and err["weighted"][1] < err["plain"][1], err
    assert lam["weighted"] > lam["plain"]


def _vane(amplitude_steps: float, step: float | None, seed: int = 5) -> Channel:
    """A 4 Hz vane over 5 minutes: a slow oscillation (0.1 Hz) of the given RMS in steps, white noise of 0.3
    step, quantised to ``step`` (None: not quantised)."""
    q = np.radians(360.0 / 2048.0)
    t = np.arange(0.0, 300.0, 0.25)
    x = 0.05 + amplitude_steps * q * np.sqrt(2.0) * np.sin(2 * np.pi * 0.1 * t)
    x = x + np.random.default_rng(seed).normal(0.0, 0.3 * q, t.size)
    if step is not None:
        x = step * np.round(x / step)
    return Channel("aoa", "aoa_deg", t, x, np.arange(t.size) + 2, "deg")


def test_vane_resolution_finds_the_step_and_alphas_motion_in_steps_of_it() -> None:
    q = np.radians(360.0 / 2048.0)
    small, large = (vane_resolution(_vane(a, q), IDENTIFICATION_CUTOFF_HZ) for a in (0.3, 3.0))
    assert small.step_rad == pytest.approx(q) and large.step_rad == pytest.approx(q)
    assert small.below_resolution and not large.below_resolution
    assert small.distinct < large.distinct
    assert large.band_rms_steps == pytest.approx(3.0, rel=0.15)  # the noise is out of the band, the signal in it
    plain = vane_resolution(_vane(0.3, None), IDENTIFICATION_CUTOFF_HZ)
    assert plain.step_rad == 0.0 and not plain.below_resolution


@pytest.mark.jsbsim
def test_light_turbulence_moves_alpha_less_than_one_vane_step(tmp_path: Path, flights) -> None:
    """The validation's Dryden light setting (stick fixed; 90 s here): its 11-bit vane takes a few values and α's
    motion in the band is a third of a step; moderate turbulence under the autopilot moves it by more than one."""
    light = _flown(tmp_path, "dryden", 23, 90.0, severity="light", stick_fixed=True)
    res = {k: vane_resolution(r.record["aoa"], IDENTIFICATION_CUTOFF_HZ) for k, r in (("light", light),
                                                                                      ("moderate", flights["noisy"]))}
    assert res["light"].below_resolution and res["light"].distinct <= 6
    assert not res["moderate"].below_resolution
