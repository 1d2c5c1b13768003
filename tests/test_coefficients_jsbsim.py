"""Reconstructed aerodynamic coefficients against JSBSim's own (issue: estimator part 1).

The flight records the rate gyros (8 Hz): the pitching moment then comes from the gyro rate differentiated once.
Measured on this flight (150 s, seed 51): C_Z R² 0.997, C_m R² 0.951 through the encounter; on 300-s flights with
seeds 51, 61, 71: C_m 0.951, 0.943, 0.932. Without gyros (the shipped flight) C_m R² is 0.88: see the README.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("jsbsim")

from turbenv.aircraft import load_aircraft
from turbenv.estimate.reconstruct import reconstruct
from turbenv.fdr import read_fdr

ENCOUNTER = (85.0, 135.0)


@pytest.fixture(scope="module")
def gyro_flight(tmp_path_factory: pytest.TempPathFactory):
    from turbenv.synth import fly, write_flight

    path = tmp_path_factory.mktemp("gyro")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        write_flight(fly("cat-severe", 51, duration_s=150.0, rates=True), path)
        rec = reconstruct(read_fdr(path / "fdr.csv"), load_aircraft(path / "aircraft.json"))
    return rec, pd.read_csv(path / "truth.csv")


def _r2(frame: pd.DataFrame, truth: pd.DataFrame, name: str) -> float:
    t = frame.time_s.to_numpy()
    enc = (t >= ENCOUNTER[0]) & (t <= ENCOUNTER[1])
    y = np.interp(t, truth.time_s, truth[f"{name}_aero"])
    return float(1 - np.sum((frame[name].to_numpy() - y)[enc] ** 2) / np.sum((y[enc] - y[enc].mean()) ** 2))


def test_coefficients_with_gyros_match_jsbsim(gyro_flight) -> None:
    rec, truth = gyro_flight
    assert _r2(rec.frame, truth, "CZ") >= 0.99
    assert _r2(rec.frame, truth, "Cm") >= 0.94  # measured 0.951


def test_thrust_moment_removed_from_the_pitching_moment(gyro_flight) -> None:
    """JSBSim's C_m is aerodynamic only: the engines' moment (thrust line 0.125 m below the c.g.) is removed."""
    rec, truth = gyro_flight
    fr = rec.frame
    t = fr.time_s.to_numpy()
    y = np.interp(t, truth.time_s, truth.Cm_aero)
    engines = rec.aircraft.thrust_point_m[2] * fr.thrust / (fr.qbar * rec.aircraft.wing_area_m2 * rec.aircraft.chord_m)
    offset = float(np.mean(fr.Cm - y))
    # the remaining offset is the error of the thrust level (unidentifiable from accelerometers), well below the
    # engines' moment itself
    assert abs(offset) < 0.4 * float(np.mean(engines)), (offset, float(np.mean(engines)))
