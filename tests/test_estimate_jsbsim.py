"""The estimator against JSBSim, the independent truth (never against turbenv's own simulator).

Errors are RMS of the vertical wind against truth, both low-passed at 0.3 Hz (zero phase). The full table
over every scenario is ``turbenv validate`` (README); these tests fly a representative subset.
"""

from __future__ import annotations

import json
import re
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("jsbsim")

from turbenv.aircraft import load_aircraft
from turbenv.estimate.identify import fit_aerodynamics, fit_two_pass, trim_inputs
from turbenv.estimate.integrate import DampingGains, damping_coefficients, run_method
from turbenv.estimate.reconstruct import reconstruct
from turbenv.estimate.wind import EstimateConfig, estimate_wind
from turbenv.fdr import read_fdr
from turbenv.paths import DEFAULT_FLIGHT
from turbenv.validation import read_truth, truth_coefficients, validate_flight, wind_errors

pytestmark = pytest.mark.jsbsim


def _load(folder: Path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return read_fdr(folder / "fdr.csv"), load_aircraft(folder / "aircraft.json"), read_truth(folder / "truth.csv")


@pytest.fixture(scope="module")
def shipped():
    record, aircraft, truth = _load(DEFAULT_FLIGHT)
    est = estimate_wind(record, aircraft, EstimateConfig(method="3"))
    return record, aircraft, truth, est


def test_shipped_flight_wind_error_band_and_classic(shipped) -> None:
    record, aircraft, truth, est = shipped
    e3 = wind_errors(est.t, est.wind_up, truth, est.wind_lo, est.wind_hi)
    classic = estimate_wind(record, aircraft, EstimateConfig(method="classic"))
    ec = wind_errors(classic.t, classic.wind_up, truth)
    assert e3["rms_mps"] <= 0.3, e3  # measured 0.15 m/s (goal <= 1.0, aim <= 0.3)
    assert e3["rms_mps"] < ec["rms_mps"], (e3, ec)
    assert e3["band_coverage"] >= 0.90, e3
    assert e3["truth_rms_mps"] > 2.0  # the encounter is really there


def test_methods_one_and_two_drift_method_three_tracks(shipped) -> None:
    record, _, truth, est = shipped
    alt = np.interp(record.time_s, truth.time_s, truth.alt_ft) * 0.3048
    rec = est.reconstruction
    inputs = {c: rec.frame[c].to_numpy() for c in rec.frame.columns}
    inputs["alpha"] = est.alpha_total
    lam_a, lam_b = damping_coefficients(rec, est.aero.integrator_derivatives(inputs), DampingGains())
    err = {m: float(np.sqrt(np.mean((run_method(rec, m, lam_a, lam_b).altitude - alt) ** 2))) for m in (1, 2, 3)}
    assert err[3] < 3.0, err  # measured 0.3 m
    assert err[1] > 10 * err[3] and err[2] > err[3], err  # measured 971 m and 4.4 m


def test_reconstruction_against_truth(shipped) -> None:
    record, aircraft, truth, _ = shipped
    rec = reconstruct(record, aircraft)
    fr = rec.frame
    t = fr.time_s.to_numpy()

    def rms(a: np.ndarray, col: str) -> float:
        return float(np.sqrt(np.mean((a - np.interp(t, truth.time_s, truth[col])) ** 2)))

    # body rates and sideslip (no rate channels recorded): measured 0.06, 0.07, 0.11 deg/s and 0.15 deg
    assert rms(np.degrees(fr.p.to_numpy()), "p_dps") < 0.12
    assert rms(np.degrees(fr.q.to_numpy()), "q_dps") < 0.12
    assert rms(np.degrees(fr.r.to_numpy()), "r_dps") < 0.2
    assert rms(np.degrees(fr.beta.to_numpy()), "beta_aero_deg") < 0.3
    # the normal-force coefficient against JSBSim's own, through the encounter (measured R² 0.996)
    enc = (t > 85) & (t < 135)
    cz_true = np.interp(t, truth.time_s, truth.CZ_aero)
    r2 = 1 - np.sum((fr.CZ.to_numpy() - cz_true)[enc] ** 2) / np.sum((cz_true[enc] - cz_true[enc].mean()) ** 2)
    assert r2 >= 0.95, r2
    # the pitching moment from twice-differentiated 4 Hz attitudes: measured R² 0.88 (0.95 with gyros:
    # tests/test_coefficients_jsbsim.py)
    cm_true = np.interp(t, truth.time_s, truth.Cm_aero)
    r2m = 1 - np.sum((fr.Cm.to_numpy() - cm_true)[enc] ** 2) / np.sum((cm_true[enc] - cm_true[enc].mean()) ** 2)
    assert r2m >= 0.8, r2m


def test_quasi_steady_derivatives_match_jsbsim(shipped) -> None:
    """As the estimator identifies them (two passes, α from the normal force as the vane's instrument): measured
    C_Lα +0.6 %, C_mα +3.0 %, C_mδe +12.2 % of JSBSim's as flown (C_mα -2.3 % of the static one, without the
    C_mα̇ term's share: turbenv.jsbsim.jsbsim_derivatives); least squares on the vane alone: -8.9 %, -6.2 %,
    +1.2 % (the vane's noise attenuates the α derivatives: C_Lα is -7 to -18 % on the validation flights, +-5 %
    with the instrument; validation/validate_aero.py)."""
    record, aircraft, _, _ = shipped
    rec = reconstruct(record, aircraft)
    ref = json.loads((DEFAULT_FLIGHT / "meta.json").read_text())["derivatives_per_rad"]
    pairs = (("CL_alpha", "CL_alpha"), ("Cm_alpha", "Cm_alpha_motion"), ("Cm_elev", "Cm_de_motion"))
    for fit in (fit_two_pass, fit_aerodynamics):
        aero = fit(rec, quasi_steady=True, holdout=False)
        mine = {k: float(v[0]) for k, v in aero.stability_derivatives(trim_inputs(rec)).items()}
        for ours, theirs in pairs:
            assert mine[ours] == pytest.approx(ref[theirs], rel=0.20), (fit.__name__, ours, mine[ours], ref[theirs])
        if fit is fit_two_pass:
            assert mine["CL_alpha"] == pytest.approx(ref["CL_alpha"], rel=0.05)
        else:
            assert mine["CL_alpha"] < 0.95 * ref["CL_alpha"]  # the attenuation the instrument removes


def test_held_out_models_against_jsbsim_coefficients(shipped) -> None:
    """Held-out (time-blocked) R² of the fitted models against JSBSim's own coefficients treated alike: C_m
    0.955 where the FDR-derived C_m it was fitted to is itself at 0.78 against JSBSim (the 4 Hz pitch
    differentiated twice, in the 0.7 Hz band); validation/validate_aero.py has every validation flight."""
    record, aircraft, truth, _ = shipped
    rec = reconstruct(record, aircraft)
    aero = fit_two_pass(rec, reference=truth_coefficients(truth, rec.t, aircraft))
    s = aero.scores
    assert s["CZ"]["r2_test_reference"] >= 0.95, s["CZ"]  # measured 0.984 (0.989 against the FDR's C_Z)
    assert s["Cm"]["r2_test_reference"] >= 0.9, s["Cm"]  # measured 0.955 (0.791 against the FDR's C_m)
    assert s["Cm"]["r2_test"] < s["Cm"]["r2_test_reference"]


def test_slow_vane_second_pass_fits_on_the_fused_alpha(tmp_path: Path) -> None:
    """A 1 Hz vane: the first pass has only the vane's 160 instants (C_m against JSBSim 0.67, C_mα -42 %,
    C_mδe -35 %); the second keeps C_Z there and fits the others on the 8 Hz clock with the fused α (measured C_m
    0.978, derivatives +0.4 / -10.9 / -3.9 % of JSBSim's as flown)."""
    from turbenv.synth import fly, write_flight

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        write_flight(fly("cat-severe", 12, aoa_rate_hz=1.0, duration_s=160.0), tmp_path)
    record, aircraft, truth = _load(tmp_path)
    rec = reconstruct(record, aircraft)
    aero = fit_two_pass(rec, reference=truth_coefficients(truth, rec.t, aircraft))
    assert aero.scores["CZ"]["n_samples"] == 160  # C_Z on the vane's instants: not fitted to its own fusion
    assert aero.scores["Cm"]["n_samples"] > 1000
    assert aero.scores["Cm"]["r2_test_reference"] >= 0.9, aero.scores["Cm"]
    ref = json.loads((tmp_path / "meta.json").read_text())["derivatives_per_rad"]
    qs = fit_two_pass(rec, quasi_steady=True, holdout=False)
    mine = {k: float(v[0]) for k, v in qs.stability_derivatives(trim_inputs(rec)).items()}
    for ours, theirs in (("CL_alpha", "CL_alpha"), ("Cm_alpha", "Cm_alpha_motion"), ("Cm_elev", "Cm_de_motion")):
        assert mine[ours] == pytest.approx(ref[theirs], rel=0.20), (ours, mine[ours], ref[theirs])


def test_truth_coefficients_add_the_engines_moment_and_name_a_missing_column(tmp_path: Path) -> None:
    from turbenv.errors import InputError

    truth = read_truth(DEFAULT_FLIGHT / "truth.csv")
    aircraft = load_aircraft(DEFAULT_FLIGHT / "aircraft.json")
    t = truth.time_s.to_numpy()[::4]
    ref = truth_coefficients(truth, t, aircraft)
    engines = aircraft.thrust_point_m[2] * truth.thrust_n.to_numpy()[::4] / (
        truth.qbar_pa.to_numpy()[::4] * aircraft.wing_area_m2 * aircraft.chord_m)
    np.testing.assert_allclose(ref["Cm"] - truth.Cm_aero.to_numpy()[::4], engines, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(ref["CZ"], truth.CZ_aero.to_numpy()[::4])
    with pytest.raises(InputError, match="Cm_aero") as err:
        truth_coefficients(truth.drop(columns=["Cm_aero"]), t, aircraft, tmp_path / "truth.csv")
    assert "truth.csv" in str(err.value)


def test_fit_aero_cli_scores_against_the_truth(tmp_path: Path) -> None:
    from click.testing import CliRunner

    from turbenv.cli import cli

    out = tmp_path / "model.json"
    result = CliRunner().invoke(cli, ["fit-aero", str(DEFAULT_FLIGHT / "fdr.csv"), "--aircraft",
                                       str(DEFAULT_FLIGHT / "aircraft.json"), "-o", str(out), "--truth",
                                       str(DEFAULT_FLIGHT / "truth.csv")])
    assert result.exit_code == 0, result.output
    score = re.search(r"held-out R² (-?\d\.\d{3}) against the truth", result.output.splitlines()[2])
    assert score is not None, result.output
    assert float(score.group(1)) >= 0.95, result.output  # measured 0.955 (C_m, the shipped flight)
    assert "Cm: rows weighted by the local reliability of q" in result.output
    # a cruise at one altitude: Mach and qbar are collinear (variance inflation above 100 in C_X, C_Z, C_m)
    assert "warning: Mach and q̄ move together in this record" in result.stderr
    assert out.exists()
    speed = json.loads(out.read_text())["metadata"]["speed_vif"]
    assert set(speed) == {"CX", "CZ", "Cm"} and all(min(v.values()) > 50 for v in speed.values())


@pytest.mark.parametrize(
    ("scenario", "seed", "options", "duration", "max_ratio"),
    [
        ("cat-severe", 12, {"aoa_rate_hz": 1.0}, 160.0, 0.5),
        ("cat-severe", 14, {"vane_bias_deg": 0.5, "accel_bias_g": (0.003, 0.002, 0.01)}, 160.0, 1.0),
        ("dryden", 23, {"severity": "light", "stick_fixed": True}, 150.0, 1.0),
        ("one-minus-cosine", 42, {"aoa_rate_hz": 1.0, "vane_bias_deg": -0.4}, 150.0, 1.0),
        ("one-minus-cosine", 55, {"stick_fixed": True, "rates": True}, 150.0, 1.0),  # gyros recorded
        ("von-karman", 31, {}, None, 1.0),  # continuous turbulence, no calm air: measured ratio 0.87 (was 1.007)
    ],
)
def test_generated_flights(
    scenario: str, seed: int, options: dict, duration: float | None, max_ratio: float
) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = validate_flight(scenario, seed, options, duration_s=duration)
    assert r["rms_mps"] <= 1.0, r
    assert r["ratio"] < max_ratio, r
    assert r["band_coverage"] >= 0.9, r


def test_injected_biases_recovered_within_two_sigma(tmp_path: Path) -> None:
    from turbenv.synth import fly, write_flight

    injected = {"vane_bias_deg": 0.6, "accel_bias_g": (0.004, 0.0, 0.012)}
    est = {}
    for name, opts in (("clean", {}), ("biased", injected)):
        write_flight(fly("cat-severe", 5, duration_s=150.0, **opts), tmp_path / name)
        record, aircraft, _ = _load(tmp_path / name)
        est[name] = reconstruct(record, aircraft).biases
    # the same seed gives the same wind and noise: the bias estimates differ by the injected biases
    for key, value in (("aoa_bias", np.radians(0.6)), ("nz_bias", 0.012), ("nx_bias", 0.004)):
        diff = est["biased"].values[key] - est["clean"].values[key]
        sigma = est["biased"].sigma[key]
        assert abs(diff - value) <= 2 * sigma, (key, diff, value, sigma)


def test_wind_csv_contract(shipped, tmp_path: Path) -> None:
    from turbenv.cli import main

    out = tmp_path / "wind.csv"
    code = main(["estimate", str(DEFAULT_FLIGHT / "fdr.csv"), "--aircraft", str(DEFAULT_FLIGHT / "aircraft.json"),
                 "-o", str(out), "--no-progress"])
    assert code == 0
    df = pd.read_csv(out)
    fdr = pd.read_csv(DEFAULT_FLIGHT / "fdr.csv")
    assert len(df) == len(fdr) and np.array_equal(df.time_s.to_numpy(), fdr.time_s.to_numpy())
    for col in ("time_s", "wind_up_mps", "alpha_total_deg", "alpha_m_deg", "alpha_w1_deg", "alpha_w2_deg",
                "tas_mps", "alt_ft_model", "wind_up_lo_mps", "wind_up_hi_mps"):
        assert col in df.columns and df[col].notna().all(), col
    assert (df.wind_up_lo_mps <= df.wind_up_mps).all() and (df.wind_up_mps <= df.wind_up_hi_mps).all()
    assert json.loads(Path(str(out) + ".meta.json").read_text())["method"] == "3"


REQUIRED = ["time_s", "alt_ft", "aoa_deg", "pitch_deg", "roll_deg", "heading_deg", "nz_g"]


@pytest.mark.parametrize("variant", ["mach only", "cas only", "16 Hz base clock"])
def test_the_contract_minimum_and_another_clock_estimate_alike(shipped, tmp_path: Path, variant: str) -> None:
    """The shipped FDR with only the required channels and one airspeed (no n_x, n_y, surfaces, engines or wind
    channels), or on a 16 Hz clock with empty rows between the 8 Hz ones: the same wind within 0.05 m/s."""
    _record, aircraft, truth, est = shipped
    full = wind_errors(est.t, est.wind_up, truth)["rms_mps"]
    fdr = pd.read_csv(DEFAULT_FLIGHT / "fdr.csv")
    if variant == "mach only":
        fdr = fdr[[*REQUIRED, "mach"]]
    elif variant == "cas only":
        fdr = fdr[[*REQUIRED, "cas_kt"]]
    else:
        t = fdr.time_s.to_numpy()
        fdr = pd.concat([fdr, pd.DataFrame({"time_s": 0.5 * (t[:-1] + t[1:])})]).sort_values("time_s")
    fdr.to_csv(tmp_path / "fdr.csv", index=False)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        reduced = estimate_wind(read_fdr(tmp_path / "fdr.csv"), aircraft, EstimateConfig(method="3"))
    rms = wind_errors(reduced.t, reduced.wind_up, truth)["rms_mps"]
    assert abs(rms - full) <= 0.05, (variant, rms, full)
