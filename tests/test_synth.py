"""The JSBSim truth: the shipped default flight, the plant's conventions, the scenarios and the recorder."""

from __future__ import annotations

import json
import shlex
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("jsbsim")

from turbenv.aircraft.loader import load_aircraft
from turbenv.cli import main
from turbenv.fdr import read_fdr
from turbenv.jsbsim import JsbsimPlant, aircraft_from_jsbsim, jsbsim_derivatives
from turbenv.jsbsim.state import FT
from turbenv.paths import DATA_DIR
from turbenv.synth import SCENARIOS, fly, write_flight

pytestmark = pytest.mark.jsbsim

SHIPPED = DATA_DIR / "flights" / "cat_severe_737"
FILES = ("fdr.csv", "truth.csv", "aircraft.json")


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The shipped flight regenerated with the command its meta.json records (full length, ~5 s)."""
    out = tmp_path_factory.mktemp("regenerated")
    argv = shlex.split(json.loads((SHIPPED / "meta.json").read_text())["command"])
    assert argv[:2] == ["turbenv", "synth"]
    argv[argv.index("--out") + 1] = str(out)
    assert main(argv[1:]) == 0
    return out


def test_shipped_flight_regenerates_bit_identically(regenerated: Path):
    for name in FILES:
        assert (regenerated / name).read_bytes() == (SHIPPED / name).read_bytes(), name
    ours, shipped = (json.loads((d / "meta.json").read_text()) for d in (regenerated, SHIPPED))
    ours.pop("command"), shipped.pop("command")
    assert ours == shipped


def test_shipped_fdr_reads_by_the_contract_with_its_peak_load():
    record = read_fdr(SHIPPED / "fdr.csv")
    nz = record["nz"].values
    assert 1.6 <= nz.max() <= 1.9
    assert record["nz"].rate_hz == pytest.approx(8.0)
    assert record["aoa"].rate_hz == pytest.approx(4.0)
    assert record["alt"].rate_hz == pytest.approx(1.0)
    peak_time = record["nz"].time_s[np.argmax(nz)]
    assert 90.0 + 12.0 <= peak_time <= 90.0 + 14.0  # the first up-jolt, as the downdraft ends
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # its extra keys (source, thrust point) are turbenv's own: no warning
        aircraft = load_aircraft(SHIPPED / "aircraft.json")
    assert aircraft.engine_count == 2
    assert "engines.thrust_point_body_m" in aircraft.extra


def _n2b(phi: np.ndarray, theta: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """NED -> body rotation matrices (3-2-1 Euler angles), shape (n, 3, 3)."""
    cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(theta), np.sin(theta), np.cos(psi), np.sin(psi)
    rows = [
        [ct * cp, ct * sp, -st],
        [sf * st * cp - cf * sp, sf * st * sp + cf * cp, sf * ct],
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def test_truth_angle_of_attack_geometry():
    """alpha_aero against the ground-relative motion and the wind.

    The air velocity in body axes is ``v_a = v_g - T_bn W`` with ``W = (w_N, w_E, -w_up)``. A vertical wind
    alone maps to ``-w_up (-sin theta, sin phi cos theta, cos phi cos theta)`` in body axes, so with ``(u_h, w_h)``
    the air velocity after the horizontal wind alone:

        alpha_aero = atan2(w_h + w_up cos(theta) cos(phi), u_h - w_up sin(theta))        (exact)
                   ~ alpha_h + atan(w_up cos(theta) cos(phi) / V_a)                     (first order)

    with ``alpha_h = alpha_motion + alpha_w1`` (Lan's Eqs. 16-19). Exact to the CSV rounding (1e-4 deg) over
    the whole record; first order to 0.03 deg through the encounter, 85-120 s (measured 0.016 deg).
    """
    tr = pd.read_csv(SHIPPED / "truth.csv")
    phi, theta, psi = (np.radians(tr[c].to_numpy()) for c in ("roll_deg", "pitch_deg", "heading_deg"))
    t_bn = _n2b(phi, theta, psi)
    v_g = tr[["u_mps", "v_mps", "w_mps"]].to_numpy()
    w_up = tr["wind_up_mps"].to_numpy()
    horizontal = np.stack([tr["wind_north_mps"], tr["wind_east_mps"], np.zeros(len(tr))], axis=-1)
    v_h = v_g - np.einsum("nij,nj->ni", t_bn, horizontal)
    u_a, w_a = v_h[:, 0] - w_up * np.sin(theta), v_h[:, 2] + w_up * np.cos(theta) * np.cos(phi)
    alpha = tr["alpha_aero_deg"].to_numpy()
    np.testing.assert_allclose(np.degrees(np.arctan2(w_a, u_a)), alpha, rtol=0, atol=1e-4)
    v_a = np.sqrt(u_a**2 + (v_h[:, 1] + w_up * np.sin(phi) * np.cos(theta)) ** 2 + w_a**2)
    np.testing.assert_allclose(v_a, tr["tas_mps"], rtol=0, atol=1e-3)
    first_order = np.degrees(np.arctan2(v_h[:, 2], v_h[:, 0]) + np.arctan(w_up * np.cos(theta) * np.cos(phi) / v_a))
    encounter = (tr["time_s"] > 85.0) & (tr["time_s"] < 120.0)
    assert np.abs(first_order - alpha)[encounter].max() < 0.03
    assert np.abs(w_up[encounter]).max() > 10.0  # the relation was exercised by big vertical gusts


@pytest.mark.parametrize(("scenario", "duration"), [("cat-severe", 10), ("dryden", 10), ("von-karman", 10),
                                                     ("one-minus-cosine", 22)])  # fmt: skip
def test_short_flight_of_each_scenario(scenario: str, duration: float, tmp_path: Path):
    flight = fly(scenario, 5, duration_s=duration)
    paths = write_flight(flight, tmp_path)
    record = read_fdr(paths["fdr.csv"])
    assert record.time_s.size == 8 * duration + 1
    for name, rate in (("nz", 8), ("aoa", 4), ("pitch", 4), ("elev", 4), ("mach", 1), ("n1_1", 1), ("gw", 1)):
        assert record[name].rate_hz == pytest.approx(rate), name
    truth = pd.read_csv(paths["truth.csv"])
    assert truth["time_s"].iloc[-1] == pytest.approx(duration)
    assert np.all(np.diff(truth["time_s"]) == pytest.approx(0.025))
    np.testing.assert_allclose(truth["wind_up_mps"], flight.wind.at(truth["time_s"].to_numpy())[:, 2], atol=1e-4)
    assert abs(truth["nz_g"].iloc[0] - 0.9926) < 0.002  # trimmed start, no jolt
    if scenario == "one-minus-cosine":  # the 9 m gust at t = 20 s: a sharp, short load
        assert truth.loc[truth["time_s"] > 19.9, "nz_g"].max() > 1.15
    meta = json.loads(paths["meta.json"].read_text())
    assert meta["scenario"] == scenario and meta["seed"] == 5
    assert meta["command"].startswith(f"turbenv synth --scenario {scenario} --seed 5 --out ")


def test_seeded_flights_are_reproducible_prefix_stable_and_distinct():
    a = fly("dryden", 3, duration_s=6.0)
    b = fly("dryden", 3, duration_s=6.0)
    longer = fly("dryden", 3, duration_s=12.0)
    other = fly("dryden", 4, duration_s=6.0)
    pd.testing.assert_frame_equal(a.fdr, b.fdr)
    pd.testing.assert_frame_equal(a.truth, b.truth)
    pd.testing.assert_frame_equal(a.fdr, longer.fdr.iloc[: len(a.fdr)])
    pd.testing.assert_frame_equal(a.truth, longer.truth.iloc[: len(a.truth)])
    assert not np.allclose(a.truth["wind_up_mps"], other.truth["wind_up_mps"])


def test_recorder_samples_exact_values_at_each_channels_instants():
    bias = (0.01, -0.02, 0.03)
    f = fly("dryden", 2, duration_s=6.0, noise=False, quantize=False, aoa_rate_hz=1, rates=True,
            vane_bias_deg=0.5, accel_bias_g=bias)  # fmt: skip
    truth = f.truth.set_index(np.rint(f.truth["time_s"] * 40).astype(int))

    def check(column: str, source: str, times: np.ndarray, offset: float = 0.0) -> None:
        rows = f.fdr[f.fdr[column].notna()]
        np.testing.assert_allclose(rows["time_s"], times)
        np.testing.assert_allclose(
            rows[column], truth.loc[np.rint(times * 40).astype(int), source] + offset, atol=1e-12
        )

    check("aoa_deg", "alpha_aero_deg", np.arange(0.5, 6.0, 1.0), 0.5)
    check("nz_g", "nz_g", np.arange(0.0, 6.01, 0.125), bias[2])
    check("nx_g", "nx_g", np.arange(0.125, 6.0, 0.25), bias[0])
    check("pitch_deg", "pitch_deg", np.arange(0.0, 6.01, 0.25))
    check("q_dps", "q_dps", np.arange(0.0, 6.01, 0.125))
    noisy = fly("dryden", 2, duration_s=6.0)
    step = np.diff(np.unique(noisy.fdr["aoa_deg"].dropna()))
    np.testing.assert_allclose(step / (360 / 2048), np.rint(step / (360 / 2048)), atol=1e-9)  # quantised


def test_trimmed_still_air_flight_stays_level():
    with JsbsimPlant() as plant:
        plant.trim(33000.0, 0.78, 45.0)
        s0 = plant.state()
        nz = []
        for _ in range(20 * 120):
            plant.step()
            nz.append(plant.state().nz)
        s1 = plant.state()
    assert abs(s1.alt_pressure_m - s0.alt_pressure_m) < 15 * FT
    assert abs(np.degrees(s1.theta_rad - s0.theta_rad)) < 0.15
    assert abs(np.degrees(s1.phi_rad - s0.phi_rad)) < 0.1
    assert abs(s1.tas_mps - s0.tas_mps) < 0.3
    assert np.max(np.abs(np.array(nz) - s0.nz)) < 2e-3


def test_restart_in_wind_keeps_the_air_state_without_jolt():
    with JsbsimPlant() as still:
        ref = still.trim(33000.0, 0.78, 90.0)
        s_ref = still.state()
    with JsbsimPlant() as plant:
        plant.trim(33000.0, 0.78, 90.0, wind_ned_mps=(0.0, 30.0, -4.0))  # tailwind 30 m/s, updraft 4 m/s
        s0 = plant.state()
        assert s0.alpha_rad == pytest.approx(ref.alpha_rad, abs=1e-9)
        assert s0.tas_mps == pytest.approx(s_ref.tas_mps, abs=1e-6)
        assert np.hypot(*s0.v_ned_mps[:2]) == pytest.approx(s_ref.tas_mps + 30.0, abs=0.05)
        assert s0.climb_mps == pytest.approx(4.0, abs=0.05)  # moving with the rising air
        plant.set_wind(0.0, 30.0, 4.0)
        nz = [s0.nz]
        for _ in range(120):
            plant.step()
            nz.append(plant.state().nz)
        # no jolt: the first frames change as little as the later ones (nz then falls smoothly, 6e-4 g/s, as the
        # aircraft rises with the air into thinner air); without the work-around the first step jumps by 2e-4 g
        assert s0.nz == pytest.approx(s_ref.nz, abs=1e-9)
        assert np.max(np.abs(np.diff(nz))) < 1e-5
        plant.set_wind(0.0, 30.0, 9.0)  # 5 m/s more updraft: alpha rises by atan(5 / V)
        before = plant.state().alpha_rad
        plant.step()
        assert plant.state().alpha_rad - before == pytest.approx(np.arctan(5.0 / s_ref.tas_mps), rel=0.02)


@pytest.mark.parametrize(("surface", "axis"), [("elevator", 1), ("aileron", 0), ("rudder", 2)])
def test_controls_follow_the_contract_signs(surface: str, axis: int):
    """+1 deg elevator (TE down) pitches nose down; aileron (right TE down) rolls left; rudder (TE left) yaws left."""
    with JsbsimPlant() as plant:
        trim = plant.trim()
        base = plant.state()
        plant.set_controls(**{f"{surface}_rad": getattr(trim, f"{surface}_rad") + np.radians(1.0)})
        plant.step()
        s = plant.state()
    assert np.degrees(getattr(s, f"{surface}_rad") - getattr(base, f"{surface}_rad")) == pytest.approx(1.0, abs=0.02)
    assert s.aero_moment_nm[axis] - base.aero_moment_nm[axis] < -1e4


def test_aircraft_from_jsbsim_matches_the_model_and_its_dynamics():
    with JsbsimPlant() as plant:
        plant.trim()
        aircraft = aircraft_from_jsbsim(plant)
        assert aircraft.mass_kg == pytest.approx(107000 * 0.45359237, rel=1e-6)  # JSBSim: 1 slug = 32.174 lb
        assert aircraft.wing_area_m2 == pytest.approx(1171.0 * FT**2)
        assert aircraft.span_m == pytest.approx(94.7 * FT)
        assert aircraft.chord_m == pytest.approx(12.31 * FT)
        assert (aircraft.engine_count, aircraft.max_thrust_n) == (2, pytest.approx(20000 * 4.4482216152605))
        rates0 = np.array([plant[f"accelerations/{a}dot-rad_sec2"] for a in "pqr"])
        moment0 = np.array(plant.state().aero_moment_nm)
        plant.set_controls(aileron_rad=np.radians(-2.0))
        plant.step()
        rates = np.array([plant[f"accelerations/{a}dot-rad_sec2"] for a in "pqr"])
        moment = np.array(plant.state().aero_moment_nm)
    expected = np.linalg.solve(aircraft.inertia, moment - moment0)
    np.testing.assert_allclose(rates - rates0, expected, rtol=0.01, atol=1e-4 * np.abs(expected).max())
    assert (rates - rates0)[2] / (rates - rates0)[0] == pytest.approx(aircraft.ixz / aircraft.izz, rel=0.05)


def _model_coefficients(alpha: float, de: float, mach: float, cg_in: tuple[float, float]) -> tuple[float, float]:
    """C_L and C_m about the CG from the 737.xml tables (linear pieces valid near cruise, q = alpha-dot = 0)."""
    cl = 0.2 + alpha / 0.23 + 0.2 * de
    cd = 0.021 + 0.021 / 0.26 * alpha + 0.043 * cl**2 + 0.059 * abs(de)
    cm_rp = -0.6 * alpha + (-1.2 + 0.45 * mach) * de
    cx, cz = -cd * np.cos(alpha) + cl * np.sin(alpha), -cd * np.sin(alpha) - cl * np.cos(alpha)
    rx, rz = (cg_in[0] - 625.0) / 12.0, (cg_in[1] - 24.0) / 12.0  # CG -> aero reference point, body axes, ft
    return cl, cm_rp + (rz * cx - rx * cz) / 12.31


def test_derivatives_match_the_model_tables():
    with JsbsimPlant() as plant:
        trim = plant.trim()
        d = jsbsim_derivatives(plant)
        cg = (plant["inertia/cg-x-in"], plant["inertia/cg-z-in"])
    a, de, h = trim.alpha_rad, trim.elevator_rad, 1e-4
    up, dn = _model_coefficients(a + h, de, d.mach, cg), _model_coefficients(a - h, de, d.mach, cg)
    assert d.CL_alpha == pytest.approx(1 / 0.23, rel=1e-6)
    assert d.Cm_alpha == pytest.approx((up[1] - dn[1]) / (2 * h), rel=2e-3)
    up, dn = _model_coefficients(a, de + h, d.mach, cg), _model_coefficients(a, de - h, d.mach, cg)
    assert d.CL_de == pytest.approx(0.2, rel=1e-6)
    assert d.Cm_de == pytest.approx((up[1] - dn[1]) / (2 * h), rel=2e-3)


def test_as_flown_pitch_derivatives_add_the_kinematic_alpha_dot_term():
    """JSBSim's C_malpha-dot term (-16 c/2V per rad/s on the 737) acts on the kinematic alpha-dot, which an alpha
    perturbation changes through the normal force: d(alpha-dot)/d(alpha) = -q S (C_L_alpha + C_D) / (m V) at fixed
    q. The as-flown C_m_alpha is the static one plus that term; the elevator's through C_L_de alike."""
    with JsbsimPlant() as plant:
        plant.trim()
        d = jsbsim_derivatives(plant)
        per_rate = -16.0 * plant["aero/ci2vel"]
        qs = plant["aero/qbar-psf"] * plant["metrics/Sw-sqft"]
        k = qs / (plant["inertia/mass-slugs"] * plant["velocities/vt-fps"])
        cd = plant["forces/fwx-aero-lbs"] / qs
    assert d.Cm_alpha_motion - d.Cm_alpha == pytest.approx(per_rate * -k * (d.CL_alpha + abs(cd)), rel=0.03)
    assert d.Cm_de_motion - d.Cm_de == pytest.approx(per_rate * -k * d.CL_de, rel=0.1)
    assert abs(d.Cm_alpha_motion) < 0.96 * abs(d.Cm_alpha)  # 5 % on the 737 at cruise


def test_scenario_table_is_complete():
    assert set(SCENARIOS) == {"cat-severe", "dryden", "von-karman", "one-minus-cosine", "cat-onset", "mountain-wave",
                              "cruise-encounters", "multi-level"}
    with pytest.raises(ValueError, match="unknown scenario"):
        fly("calm", 1, duration_s=1.0)


@pytest.mark.parametrize(("args", "says"), [
    (["--seed", "1", "--duration", "0"], "Invalid value for '--duration'"),
    (["--seed", "-1"], "Invalid value for '--seed'"),
    (["--seed", "1", "--mach", "3"], "Invalid value for '--mach'"),
    (["--seed", "1", "--mach", "0.95", "--altitude", "45000", "--duration", "5"], "JSBSim trim failed at 45000.0 ft"),
])
def test_synth_refuses_what_it_cannot_fly_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                      args: list[str], says: str) -> None:
    out = tmp_path / "flight"
    assert main(["synth", "--scenario", "dryden", *args, "--out", str(out)]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert err[-1].lstrip().startswith("turbenv: error: ") and says in err[-1], err
    assert not out.exists()
