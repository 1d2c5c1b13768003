"""turbenv.estimate.jackknife: the time-blocked jackknife that says whether a record identifies its derivatives."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner, Result

from turbenv.aircraft import load_aircraft
from turbenv.estimate.jackknife import (
    PITCH_DERIVATIVES,
    TOLERANCE,
    DerivativeSpread,
    block_edges,
    derivative_jackknife,
)
from turbenv.estimate.reconstruct import reconstruct
from turbenv.fdr import read_fdr
from turbenv.paths import DEFAULT_FLIGHT


def test_standard_error_and_verdict_of_known_blocks() -> None:
    d = DerivativeSpread(2.0, (1.0, 2.0, 3.0))
    assert d.se == pytest.approx(math.sqrt(2.0 / 3.0 * 2.0))
    assert d.relative_se == pytest.approx(d.se / 2.0)
    assert not d.identified() and d.identified(tolerance=1.2)
    assert DerivativeSpread(-5.0, (-5.1, -4.9, -5.0, -5.05)).identified()
    assert DerivativeSpread(0.0, (0.1, -0.1)).relative_se == math.inf
    # an input that never varies (a recorded elevator constant to the last digit): zero to rounding, said so
    assert DerivativeSpread(0.0, (0.0, 5e-18, -1.6e-17)).doubts() == [
        "its input never varies in the record"]


def test_an_unreliable_regressor_is_not_identified_however_small_the_spread() -> None:
    """A common attenuation is no spread: a regressor whose reliability bound is below 1 - tolerance fails."""
    assert DerivativeSpread(-5.0, (-5.0, -5.0, -5.0), reliability=0.85).identified()
    assert not DerivativeSpread(-5.0, (-5.0, -5.0, -5.0), reliability=0.5).identified()
    assert DerivativeSpread(-5.0, (-5.0, -5.0, -5.0), reliability=0.5).identified(tolerance=0.6)


def test_block_edges_cover_the_record_in_equal_blocks() -> None:
    t = np.arange(0.0, 300.0 + 1e-9, 0.125)
    edges = block_edges(t, 5)
    assert edges.size == 6 and edges[0] == 0.0 and edges[-1] > t[-1]
    np.testing.assert_allclose(np.diff(edges), 60.0)
    counts = np.histogram(t, edges)[0]
    assert counts.sum() == t.size
    with pytest.raises(ValueError, match="at least 2"):
        block_edges(t, 1)


@pytest.fixture(scope="module")
def shipped():
    return reconstruct(read_fdr(DEFAULT_FLIGHT / "fdr.csv"), load_aircraft(DEFAULT_FLIGHT / "aircraft.json"))


def test_the_shipped_flight_identifies_its_lift_slope_and_says_why_not_its_moment_derivatives(shipped) -> None:
    """Every block of the shipped record agrees on all three (se < 10 %), but its q is the 4 Hz pitch attitude
    differentiated, much of what the other regressors leave of it is noise, and the C_m derivatives are not
    called identified for that reason alone."""
    spread = derivative_jackknife(shipped)
    assert set(spread) == {"CL_alpha", "Cm_alpha", "Cm_elev"}
    for name, d in spread.items():
        assert len(d.blocks) == 5
        assert d.relative_se < 0.1, (name, d)
    assert spread["CL_alpha"].identified() and spread["CL_alpha"].reliability == 1.0
    for name in PITCH_DERIVATIVES:
        assert spread[name].reliability < 1.0 - TOLERANCE
        assert spread[name].doubts() == [f"its regressors' reliability {spread[name].reliability:.2f} < 0.80"]


def _jackknife_of(frame: pd.DataFrame, tmp_path: Path) -> tuple[Result, dict[str, str]]:
    """``fit-aero --quasi-steady --jackknife`` of an edited shipped record: the run and its derivative lines."""
    from turbenv.cli import cli

    frame.to_csv(tmp_path / "fdr.csv", index=False)
    result = CliRunner().invoke(cli, ["fit-aero", str(tmp_path / "fdr.csv"), "--aircraft",
                                       str(DEFAULT_FLIGHT / "aircraft.json"), "-o", str(tmp_path / "m.json"),
                                       "--quasi-steady", "--jackknife"])
    assert result.exit_code == 0, result.output
    return result, {line.split(":")[0].strip(): line for line in result.output.splitlines() if "jackknife se" in line}


def test_a_frozen_elevator_is_reported_as_not_identifying_cm_de(tmp_path: Path) -> None:
    # the shipped record with its elevator channel held at the median (plus 0.01° noise): nothing moves it
    frame = pd.read_csv(DEFAULT_FLIGHT / "fdr.csv")
    v = frame["elev_deg"].to_numpy()
    rows = np.isfinite(v)
    noise = 0.01 * np.random.default_rng(0).standard_normal(rows.sum())
    frame.loc[rows, "elev_deg"] = np.round(np.nanmedian(v) + noise, 3)
    result, lines = _jackknife_of(frame, tmp_path)
    assert "NOT identified" in lines["Cm_elev"] and "2 se = " in lines["Cm_elev"], result.output  # the spread
    assert "NOT identified" not in lines["CL_alpha"], result.output  # the lift slope needs no elevator


def test_surfaces_constant_to_the_last_digit_are_said_to_never_vary(tmp_path: Path) -> None:
    """The shipped record with its elevator, aileron and rudder words constant (a recorder's motionless surfaces,
    no noise): the low-passed columns are constant to rounding, the fit runs, and C_mδe's input never varies."""
    frame = pd.read_csv(DEFAULT_FLIGHT / "fdr.csv")
    for column in ("elev_deg", "ail_deg", "rud_deg"):
        rows = frame[column].notna()
        frame.loc[rows, column] = frame.loc[rows, column].iloc[0]
    result, lines = _jackknife_of(frame, tmp_path)
    assert lines["Cm_elev"].endswith("NOT identified by this record (its input never varies in the record)")
    assert "turbenv: warning: the elevator moves 0.000° RMS in the identification band" in result.stderr
    assert "NOT identified" not in lines["CL_alpha"], result.output


def test_alpha_derivatives_fitted_without_the_instrument_are_not_identified(tmp_path: Path) -> None:
    """The shipped record with 0.2 g of noise added to n_z: its C_Z model carries too little of α to be inverted
    (training R² < 0.8), α is fitted by least squares on the vane, and the α derivatives are flagged by their
    reliability bound (the C_Z R²), while C_mδe's bound is the pitch rate's alone."""
    from turbenv.estimate.identify import MIN_FUSION_R2

    frame = pd.read_csv(DEFAULT_FLIGHT / "fdr.csv")
    rows = np.isfinite(frame["nz_g"].to_numpy())
    frame.loc[rows, "nz_g"] += np.round(0.2 * np.random.default_rng(1).standard_normal(rows.sum()), 3)
    frame.to_csv(tmp_path / "fdr.csv", index=False)
    rec = reconstruct(read_fdr(tmp_path / "fdr.csv"), load_aircraft(DEFAULT_FLIGHT / "aircraft.json"))
    spread = derivative_jackknife(rec)
    for name in ("CL_alpha", "Cm_alpha"):
        assert spread[name].reliability < MIN_FUSION_R2 and not spread[name].identified(), (name, spread[name])
    from turbenv.estimate.identify import fit_aerodynamics

    q_reliability = fit_aerodynamics(rec, quasi_steady=True, holdout=False).metadata["q_reliability"]
    assert spread["Cm_elev"].reliability == pytest.approx(q_reliability)  # the pitch rate's, not the C_Z R²

