"""turbenv.estimate.reliability: the noise of the C_m model's pitch rate, measured against a JSBSim flight recorded
twice -- with the recorder's noise and without it -- whose difference is that noise exactly."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("jsbsim")

from turbenv.aircraft import load_aircraft
from turbenv.estimate.identify import fit_aerodynamics, identification_frame, treatment
from turbenv.estimate.reconstruct import Reconstruction, reconstruct
from turbenv.estimate.reliability import rate_noise_variance, rate_reliability
from turbenv.fdr import read_fdr

pytestmark = pytest.mark.jsbsim


def _flown(tmp: Path, **options: object) -> Reconstruction:
    from turbenv.synth import fly, write_flight

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        write_flight(fly("dryden", 52, duration_s=150.0, **options), tmp)
        return reconstruct(read_fdr(tmp / "fdr.csv"), load_aircraft(tmp / "aircraft.json"))


@pytest.fixture(scope="module")
def flights(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Reconstruction]:
    return {name: _flown(tmp_path_factory.mktemp(name), **options) for name, options in
            (("noisy", {}), ("clean", {"noise": False, "quantize": False}), ("gyros", {"rates": True}))}


def test_the_pitch_rate_noise_is_what_the_recorder_put_in(flights) -> None:
    noisy, clean = flights["noisy"], flights["clean"]
    how = treatment(noisy)
    true = float(np.var(how.apply(noisy, noisy.frame["q_raw"].to_numpy() - clean.frame["q_raw"].to_numpy())))
    assert rate_noise_variance(noisy, how) == pytest.approx(true, rel=0.25)


def test_without_gyros_the_pitch_rate_is_unreliable_and_with_them_it_is_not(flights) -> None:
    """Moderate turbulence under the autopilot: most of what the other regressors leave of the differentiated
    attitude is its noise; an 8 Hz gyro's noise is not differentiated. The identification reports it."""
    lam = {}
    for name in ("noisy", "gyros"):
        rec = flights[name]
        frame, _ = identification_frame(rec)
        lam[name] = rate_reliability(rec, frame, treatment(rec))
        models = fit_aerodynamics(rec, quasi_steady=True, holdout=False)
        assert models.metadata["q_reliability"] == pytest.approx(lam[name])
    assert lam["noisy"] < 0.8 < lam["gyros"]
