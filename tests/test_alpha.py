"""α_total on the base clock: the vane sharpened by the normal force (turbenv.estimate.alpha)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from turbenv.estimate.alpha import LinearNormalForce, best_fusion, fuse_alpha, linear_fusion
from turbenv.fdr.record import Channel

CZ0, CZA, CZE = -0.40, -4.3, -0.35  # C_Z at trim, per rad of α, per rad of elevator


def _flight(vane_hz: float = 1.0, seed: int = 0) -> tuple[pd.DataFrame, Channel, np.ndarray]:
    """8 Hz base clock with gusty α, C_Z exactly linear in it, and a noisy biased vane at ``vane_hz``."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 240.0, 0.125)
    gust = np.where((t > 80) & (t < 160), 0.02 * np.sin(2 * np.pi * 0.7 * t) + 0.01 * np.sin(2 * np.pi * 1.3 * t), 0)
    alpha = 0.045 + 0.002 * np.sin(2 * np.pi * t / 60.0) + gust
    elev = -0.06 + 0.01 * np.sin(2 * np.pi * t / 20.0)
    frame = pd.DataFrame({"time_s": t, "q": np.zeros_like(t), "elev": elev, "mach": np.full_like(t, 0.78)})
    frame["CZ"] = CZ0 + CZA * (alpha - 0.045) + CZE * (elev + 0.06) + 0.002 * rng.standard_normal(t.size)
    tv = np.arange(0.0, 240.0, 1.0 / vane_hz)
    vane_values = np.interp(tv, t, alpha) + 0.01 + np.radians(0.05) * rng.standard_normal(tv.size)
    vane = Channel("aoa", "aoa_deg", tv, vane_values, np.arange(tv.size) + 2)
    frame["alpha"] = np.interp(t, tv, vane_values) - 0.01  # the bias-corrected vane, interpolated
    return frame, vane, alpha


class _FlatModel:
    """A C_Z model whose lift slope is a third of the true one (the diluted fit of calm-air rules)."""

    def coefficient(self, name: str, inputs: dict[str, np.ndarray]) -> np.ndarray:
        return CZ0 + CZA / 3 * (np.asarray(inputs["alpha"]) - 0.045) + CZE * (np.asarray(inputs["elev"]) + 0.06)

    def derivative(self, name: str, x: str, inputs: dict[str, np.ndarray]) -> np.ndarray:
        return np.full(np.shape(inputs["alpha"]), CZA / 3)


def test_linear_normal_force_recovers_the_slopes_and_ignores_constant_inputs() -> None:
    frame, vane, _ = _flight()
    model = LinearNormalForce(frame, vane, 0.01)
    assert model.coef[1] == pytest.approx(CZA, rel=0.07)  # vane noise attenuates it only slightly: α varies
    assert model.coef[3] == pytest.approx(CZE, rel=0.25)
    assert model.coef[4] == pytest.approx(0.0, abs=1e-12)  # Mach constant: centred to zero, min-norm coefficient
    inputs = {c: frame[c].to_numpy() for c in frame.columns}
    np.testing.assert_allclose(model.derivative("CZ", "alpha", inputs), model.coef[1])
    with pytest.raises(ValueError, match="C_Z only"):
        model.coefficient("Cm", inputs)


def test_fusion_follows_the_normal_force_between_sparse_vane_samples() -> None:
    frame, vane, alpha = _flight(vane_hz=1.0)
    fused = fuse_alpha(frame, LinearNormalForce(frame, vane, 0.01), vane, 0.01)
    vane_error = np.sqrt(np.mean((frame["alpha"].to_numpy() - alpha) ** 2))
    fused_error = np.sqrt(np.mean((fused.alpha - alpha) ** 2))
    assert fused_error < 0.3 * vane_error, (fused_error, vane_error)


def test_best_fusion_prefers_the_model_that_predicts_left_out_vane_samples() -> None:
    frame, vane, alpha = _flight(vane_hz=4.0)
    fused, source = best_fusion(frame, _FlatModel(), vane, 0.01, linear_fusion(frame, vane, 0.01))  # type: ignore[arg-type]
    flat = fuse_alpha(frame, _FlatModel(), vane, 0.01)
    assert source == "linear" and fused.gcv_rms < flat.gcv_rms
    assert np.sqrt(np.mean((fused.alpha - alpha) ** 2)) < np.sqrt(np.mean((flat.alpha - alpha) ** 2))


def test_without_a_linear_fusion_the_fuzzy_one_is_kept() -> None:
    """A C_Z without lift slope offers no linear fusion (None), and best_fusion then keeps the fuzzy model's."""
    frame, vane, _ = _flight(vane_hz=4.0)
    flat = frame.assign(CZ=CZ0 + 0.0 * frame["CZ"])
    assert linear_fusion(flat, vane, 0.01) is None
    kept, source = best_fusion(frame, _FlatModel(), vane, 0.01, None)  # type: ignore[arg-type]
    assert source == "fuzzy"
    np.testing.assert_array_equal(kept.alpha, fuse_alpha(frame, _FlatModel(), vane, 0.01).alpha)  # type: ignore[arg-type]
