"""The identification's data treatment and its instrumental-variable pass, on a kinematically exact flight."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from kinematic_flight import write_flight

from turbenv.aircraft import load_aircraft
from turbenv.estimate.filters import low_pass
from turbenv.estimate.identify import (
    IDENTIFICATION_CUTOFF_HZ,
    fit_aerodynamics,
    identification_frame,
    instrument_frame,
    treat_alike,
    treatment,
)
from turbenv.estimate.reconstruct import reconstruct
from turbenv.estimate.timebase import smooth_channel
from turbenv.fdr import read_fdr
from turbenv.paths import DATA_DIR

AIRCRAFT = DATA_DIR / "aircraft" / "generic_twinjet.json"


@pytest.fixture(scope="module")
def rec(tmp_path_factory: pytest.TempPathFactory):
    path, _ = write_flight(tmp_path_factory.mktemp("kin"), duration_s=160.0)
    return reconstruct(read_fdr(path), load_aircraft(AIRCRAFT))


def test_treatment_filters_alike_and_drops_the_edges(rec) -> None:
    vane = rec.record["aoa"]
    how = treatment(rec)
    assert how.cutoff_hz == pytest.approx(min(IDENTIFICATION_CUTOFF_HZ, 0.4 * vane.rate_hz))
    t = rec.t[how.rows]
    assert t[0] >= rec.t[0] + 2.0 and t[-1] <= rec.t[-1] - 2.0
    train, _ = identification_frame(rec)
    # a column treated alike is exactly the training column built from the same base-clock data
    alike = treat_alike(rec, {"Cm": rec.frame["Cm_raw"].to_numpy(), "mach": rec.frame["mach"].to_numpy()})
    np.testing.assert_array_equal(alike["Cm"].to_numpy(), train["Cm"].to_numpy())
    np.testing.assert_array_equal(alike["mach"].to_numpy(), train["mach"].to_numpy())
    np.testing.assert_array_equal(alike.index, train.index)


def test_own_alpha_is_the_models_alpha(rec) -> None:
    with pytest.raises(ValueError, match="own_alpha needs"):
        identification_frame(rec, own_alpha=True)
    alpha = rec.frame["alpha"].to_numpy() + 0.01
    train, how = identification_frame(rec, alpha, own_alpha=True)
    rate = 1.0 / float(rec.t[1] - rec.t[0])
    np.testing.assert_allclose(train["alpha"].to_numpy(),
                               low_pass(alpha, rate, IDENTIFICATION_CUTOFF_HZ)[treatment(rec, True).rows])
    assert "fused α" in how


def test_instrument_frame_replaces_only_alpha_and_its_rates(rec) -> None:
    train, _ = identification_frame(rec)
    inst = instrument_frame(rec, train, 0.7 * rec.frame["alpha"].to_numpy())
    for col in ("alpha", "alpha_dot", "k1"):
        assert not np.allclose(inst[col].to_numpy(), train[col].to_numpy())
    others = [c for c in train.columns if c not in ("alpha", "alpha_dot", "k1")]
    np.testing.assert_array_equal(inst[others].to_numpy(), train[others].to_numpy())


def test_the_regressor_as_its_own_instrument_gives_least_squares(rec) -> None:
    """Instruments equal to the inputs make the instrumental-variable equations the normal equations."""
    vane_alpha = smooth_channel(rec.record["aoa"], lam=0.0)(rec.t) - rec.biases.values.get("aoa_bias", 0.0)
    ols = fit_aerodynamics(rec, quasi_steady=True, holdout=False)
    iv = fit_aerodynamics(rec, quasi_steady=True, holdout=False, alpha_instrument=vane_alpha)
    train, _ = identification_frame(rec)
    for coef in ("CZ", "Cm"):
        np.testing.assert_allclose(iv.coefficient(coef, train), ols.coefficient(coef, train), rtol=0, atol=1e-6)
    assert "instrumental variables" in iv.metadata["training"]


def test_a_left_out_time_block_leaves_its_rows_out(rec) -> None:
    whole = fit_aerodynamics(rec, quasi_steady=True, holdout=False)
    part = fit_aerodynamics(rec, quasi_steady=True, holdout=False, exclude_s=(40.0, 80.0))
    train, _ = identification_frame(rec)
    t = rec.t[train.index.to_numpy()]
    inside = int(((t >= 40.0) & (t < 80.0)).sum())
    assert inside > 0
    assert whole.scores["Cm"]["n_samples"] - part.scores["Cm"]["n_samples"] == inside
    assert "40-80 s left out" in part.metadata["training"]


def test_one_model_alone_is_the_full_fits_model(rec) -> None:
    """The fusion's intermediate passes fit C_Z alone: the same model as in a fit of all six, and no others."""
    alpha = smooth_channel(rec.record["aoa"], lam=0.0)(rec.t)
    full = fit_aerodynamics(rec, holdout=False, alpha_instrument=alpha)
    alone = fit_aerodynamics(rec, holdout=False, alpha_instrument=alpha, only=("CZ",))
    train, _ = identification_frame(rec)
    np.testing.assert_array_equal(alone.coefficient("CZ", train), full.coefficient("CZ", train))
    assert set(alone.models) == {"CZ"} and "q_reliability" not in alone.metadata
    assert "q_reliability" in full.metadata


def test_models_without_a_hold_out_save_and_load(rec, tmp_path: Path) -> None:
    """Scores that were not measured (NaN) are written as null and come back as NaN."""
    from turbenv.aero.aerodynamics import FuzzyAerodynamics

    aero = fit_aerodynamics(rec, quasi_steady=True, holdout=False)
    assert np.isnan(aero.scores["CZ"]["r2_test"])
    aero.save(tmp_path / "m.json")
    back = FuzzyAerodynamics.load(tmp_path / "m.json")
    assert np.isnan(back.scores["CZ"]["r2_test"]) and back.scores["CZ"]["r2_train"] == aero.scores["CZ"]["r2_train"]
    train, _ = identification_frame(rec)
    np.testing.assert_array_equal(back.coefficient("Cm", train), aero.coefficient("Cm", train))


def test_row_weights_reach_only_their_model(rec) -> None:
    """``fit_frame(weights=)``: uniform weights change nothing (the fit is a weighted mean), uneven ones change
    the weighted model and no other; the identification reports the C_m model's weights."""
    from turbenv.aero.aerodynamics import FuzzyAerodynamics

    train, _ = identification_frame(rec)
    n = len(train)

    def fit(weights: dict[str, np.ndarray] | None) -> FuzzyAerodynamics:
        return FuzzyAerodynamics.fit_frame(train, quasi_steady=True, holdout=False, weights=weights,
                                           only=("CZ", "Cm"))

    plain = fit(None)
    uniform = fit({"Cm": np.full(n, 0.3)})
    uneven = fit({"Cm": np.linspace(0.05, 1.0, n)})
    for coef in ("CZ", "Cm"):
        np.testing.assert_allclose(uniform.coefficient(coef, train), plain.coefficient(coef, train), atol=1e-10)
    np.testing.assert_array_equal(uneven.coefficient("CZ", train), plain.coefficient("CZ", train))
    assert np.max(np.abs(uneven.coefficient("Cm", train) - plain.coefficient("Cm", train))) > 1e-6
    weights = fit_aerodynamics(rec, quasi_steady=True, holdout=False).metadata["row_weights"]["Cm"]
    assert 0.0 < weights["mean"] <= 1.0 and 0.0 <= weights["below_half"] <= 1.0


def test_an_input_constant_to_rounding_is_a_constant_column() -> None:
    """An elevator that never moves (stick fixed, recorded without noise), low-passed like every input, is constant
    up to rounding: its variance inflation is inf, as an exactly constant column's, and the others' are finite
    (the correlations of rounding had made the SVD fail on such a JSBSim record)."""
    from turbenv.aero.aerodynamics import variance_inflation

    rng = np.random.default_rng(2)
    t = np.arange(0.0, 180.0, 0.125)
    elevator = low_pass(np.full(t.size, -0.0670123), 8.0, 0.7)
    X = np.column_stack([rng.normal(size=t.size), elevator, rng.normal(size=t.size), np.full(t.size, 3.0)])
    vif = variance_inflation(X)
    assert np.isinf(vif[1]) and np.isinf(vif[3])
    assert np.all(np.isfinite(vif[[0, 2]])) and np.all(vif[[0, 2]] < 1.1)


@pytest.mark.parametrize("collinear", [False, True])
def test_mach_and_qbar_moving_together_are_said_to(collinear: bool) -> None:
    """At one altitude q̄ follows M (the shipped cruise: variance inflation above 100); through a climb it
    does not. Only the first gets the warning, whose factors are those of the training data."""
    from turbenv.aero.aerodynamics import ALL_INPUTS, COEFFICIENTS, FuzzyAerodynamics

    rng = np.random.default_rng(3)
    n = 800
    frame = {name: rng.normal(0.0, 0.01, n) for name in ALL_INPUTS}
    frame["alpha"] = 0.05 + rng.normal(0.0, 0.01, n)
    frame["mach"] = 0.78 + rng.normal(0.0, 0.003, n)
    frame["qbar"] = (11200.0 * (frame["mach"] / 0.78) ** 2 + rng.normal(0.0, 5.0, n) if collinear
                     else 11200.0 + rng.normal(0.0, 80.0, n))
    frame["time_s"] = np.arange(n) / 8.0
    for coef in COEFFICIENTS:
        frame[coef] = 0.1 * frame["alpha"] + rng.normal(0.0, 1e-4, n)
    aero = FuzzyAerodynamics.fit_frame(pd.DataFrame(frame), n_alpha_mf=2, holdout=False)
    assert set(aero.metadata["speed_vif"]) == {"CX", "CZ", "Cm"}
    warning = aero.speed_warning()
    if collinear:
        assert warning is not None and warning.startswith("Mach and q̄ move together in this record")
        assert min(aero.metadata["speed_vif"]["CX"].values()) > 10.0
    else:
        assert warning is None and max(aero.metadata["speed_vif"]["CX"].values()) < 2.0
