"""The thrust model and its scale calibration (method.md step 4)."""

from __future__ import annotations

import numpy as np
import pytest

from turbenv.aero.thrust import ThrustModel, calibrate_scale

G0 = 9.80665


def _cruise(n: int = 200, kappa: float = 0.83) -> dict[str, np.ndarray | float]:
    """Quasi-steady samples built from the body-axis balance m g n_x = T - D cos α + L sin α."""
    rng = np.random.default_rng(3)
    S, A, cd0, e = 125.0, 9.4, 0.021, 0.78
    mass = np.full(n, 60000.0)
    qbar = 11000.0 + 300.0 * rng.standard_normal(n)
    alpha = np.radians(2.5 + 0.3 * rng.standard_normal(n))
    nz = np.ones(n)
    cl = mass * G0 * nz / (qbar * S)
    drag = qbar * S * (cd0 + cl**2 / (np.pi * A * e))
    t_nom = 60000.0 + 2000.0 * rng.standard_normal(n)
    nx = (kappa * t_nom - drag * np.cos(alpha) + cl * qbar * S * np.sin(alpha)) / (mass * G0)
    return {"t_nom": t_nom, "nx": nx, "nz": nz, "qbar": qbar, "mass": mass, "S": S, "A": A, "alpha": alpha,
            "cd0": cd0, "e": e, "kappa": kappa}


def test_calibration_recovers_the_scale_with_the_lift_rotated_into_body_axes() -> None:
    c = _cruise()
    quasi = np.ones(c["nx"].size, dtype=bool)
    kappa, msg = calibrate_scale(c["t_nom"], c["nx"], c["nz"], c["qbar"], c["mass"], c["S"], c["A"], quasi,
                                 c["alpha"], c["cd0"], c["e"])
    assert kappa == pytest.approx(c["kappa"], rel=1e-12)
    assert "quasi-steady samples" in msg
    # without the rotation (α = 0) the lift's forward component L sin α is taken for thrust: far too high
    wrong, _ = calibrate_scale(c["t_nom"], c["nx"], c["nz"], c["qbar"], c["mass"], c["S"], c["A"], quasi,
                               0.0, c["cd0"], c["e"])
    assert wrong > 1.2 * c["kappa"]


def test_calibration_without_quasi_steady_samples_keeps_the_nominal_model() -> None:
    c = _cruise(10)
    kappa, msg = calibrate_scale(c["t_nom"], c["nx"], c["nz"], c["qbar"], c["mass"], c["S"], c["A"],
                                 np.zeros(10, dtype=bool), c["alpha"])
    assert kappa == 1.0 and "not identifiable" in msg


def test_fuel_flow_and_n1_thrust() -> None:
    model = ThrustModel(2, 100000.0, scale=0.9)
    # thrust = fuel flow / TSFC(M), scaled
    assert model.from_fuel_flow(np.array([1.0]), np.array([0.0]))[0] == pytest.approx(0.9 / 1.0e-5)
    assert model.from_n1(np.array([1.0]), np.array([0.0]), np.array([1.225]))[0] == pytest.approx(0.9 * 2e5)
    assert model.from_n1(np.array([0.25]), np.array([0.5]), np.array([0.4]))[0] == 0.0  # idle: no net thrust
    assert ThrustModel.from_dict(model.to_dict()) == model
