"""turbenv/TurbulencePlunge-JSBSim-v0: the native env's contract on JSBSim's 737, and the sim-to-sim fidelity of
the FDR-derived fuzzy-model plant against it (``validation/sim_to_sim.py`` measures, these tests assert).

Default model and wind (the shipped flight's), as the native env's defaults. About 20 s.
"""

from __future__ import annotations

import inspect
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest

pytest.importorskip("jsbsim")
pytestmark = pytest.mark.jsbsim

import turbenv  # noqa: E402, F401  (registers the envs)
from turbenv.envs import JSBSIM_PLUNGE_ID as JSBSIM_ID  # noqa: E402
from turbenv.envs import MAX_EPISODE_STEPS, PLUNGE_ID  # noqa: E402
from turbenv.envs import kernel as K  # noqa: E402
from turbenv.envs.plunge import TurbulencePlungeEnv  # noqa: E402
from turbenv.jsbsim.env import TurbulencePlungeJSBSimEnv  # noqa: E402
from turbenv.jsbsim.state import FT  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "validation"))
import sim_to_sim  # noqa: E402
from _env_rollout import rollout  # noqa: E402


@pytest.fixture(scope="module")
def default_envs() -> tuple[TurbulencePlungeEnv, TurbulencePlungeJSBSimEnv]:
    jsbsim = TurbulencePlungeJSBSimEnv(randomize=False)
    yield TurbulencePlungeEnv(randomize=False), jsbsim
    jsbsim.close()


# ---------------------------------------------------------------------------------------------- API
def test_registered_with_an_entry_point_and_made_through_gymnasium() -> None:
    spec = gymnasium.registry[JSBSIM_ID]
    assert spec.entry_point == "turbenv.jsbsim.env:TurbulencePlungeJSBSimEnv"
    env = gymnasium.make(JSBSIM_ID)
    assert env.spec.max_episode_steps == MAX_EPISODE_STEPS
    obs, _ = env.reset(seed=1)
    assert obs.shape == env.observation_space.shape and obs.dtype == np.float32
    env.close()


def test_importing_turbenv_and_the_env_module_does_not_import_jsbsim() -> None:
    code = ("import sys, turbenv, gymnasium, turbenv.jsbsim.env; "
            f"assert {JSBSIM_ID!r} in gymnasium.registry; assert 'jsbsim' not in sys.modules, 'imported'")
    subprocess.run([sys.executable, "-c", code], check=True)
    without = ("import sys; sys.modules['jsbsim'] = None; import turbenv, gymnasium; "
               f"assert {JSBSIM_ID!r} not in gymnasium.registry; assert {PLUNGE_ID!r} in gymnasium.registry")
    subprocess.run([sys.executable, "-c", without], check=True)


def test_missing_jsbsim_is_a_clear_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "jsbsim", None)
    with pytest.raises(ModuleNotFoundError, match="jsbsim extra"):
        TurbulencePlungeJSBSimEnv()


def test_constructor_takes_the_native_config_and_keywords() -> None:
    native = dict(inspect.signature(TurbulencePlungeEnv.__init__).parameters)
    mine = dict(inspect.signature(TurbulencePlungeJSBSimEnv.__init__).parameters)
    assert mine.pop("heading_deg").default == 90.0  # in place of the native env's plant factory
    assert native.pop("plant_factory").default is None
    assert {k: (p.default, p.annotation, p.kind) for k, p in mine.items()} == {
        k: (p.default, p.annotation, p.kind) for k, p in native.items()}


@pytest.mark.parametrize("kwargs", [{}, {"controls": ("elevator", "spoiler", "throttle"), "preview_s": 2.0,
                                        "preview_points": 3},
                                    {"controls": ("aileron", "elevator"), "lateral": True}])
def test_same_spaces_observation_names_and_info_keys_as_the_native_env(kwargs: dict) -> None:
    native, jsbsim = TurbulencePlungeEnv(**kwargs), TurbulencePlungeJSBSimEnv(**kwargs)
    assert jsbsim.observation_space == native.observation_space
    assert jsbsim.action_space == native.action_space
    assert jsbsim.observation_names == native.observation_names
    assert jsbsim.metadata == native.metadata
    action = np.full(native.action_space.shape, 0.2, dtype=np.float32)
    keys = []
    for env in (native, jsbsim):
        _, info = env.reset(seed=2)
        _, reward, *_, info_step = env.step(action)
        assert np.isfinite(reward) and reward < 0.0
        keys.append((set(info), set(info_step)))
    assert keys[0] == keys[1]
    jsbsim.close()


def test_gymnasium_env_checker_passes_without_warnings() -> None:
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make(JSBSIM_ID, controls=("elevator", "spoiler", "throttle"), preview_s=2.0,
                             preview_points=4, render_mode="rgb_array")
        check_env(env.unwrapped)
    # a ResourceWarning is the garbage collector closing another test's file, not the checker's
    assert [str(w.message) for w in caught if not issubclass(w.category, ResourceWarning)] == []
    env.close()


def test_stable_baselines3_env_checker_passes_without_warnings() -> None:
    from stable_baselines3.common.env_checker import check_env

    env = TurbulencePlungeJSBSimEnv(add_turbulence="dryden", add_gusts=1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, warn=True)
    # a ResourceWarning is the garbage collector closing another test's file, not the checker's
    assert [str(w.message) for w in caught if not issubclass(w.category, ResourceWarning)] == []
    env.close()


# ------------------------------------------------------------------------------------ determinism
def test_same_seed_gives_bit_identical_trajectories_in_fresh_envs_and_after_an_episode() -> None:
    actions = np.random.default_rng(3).uniform(-0.4, 0.4, (80, 2)).astype(np.float32)
    options = {"add_turbulence": "von-karman", "turbulence_severity": "severe", "add_gusts": 2}
    envs = [TurbulencePlungeJSBSimEnv(controls=("elevator", "throttle")) for _ in range(2)]
    rollout(envs[1], actions[::-1], seed=99)  # a different episode first: nothing may carry over
    runs = [rollout(env, actions, seed=7, options=options) for env in envs]
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][2], runs[1][2])
    assert [i["nz"] for i in runs[0][1]] == [i["nz"] for i in runs[1][1]]
    other = rollout(envs[0], actions, seed=8, options=options)
    assert not np.array_equal(other[0], runs[0][0])
    for env in envs:
        env.close()


# ----------------------------------------------------------------------------- trim, start, wind
def test_trim_is_at_the_native_altitude_and_mach(default_envs) -> None:
    """Measured: α 2.615° (native 2.641°), δe -3.808° (-3.759°), TAS 234.04 (233.98) m/s, trim residual 2.7e-6."""
    native, jsbsim = default_envs
    assert jsbsim.trim.altitude == pytest.approx(native.trim.altitude, abs=1e-6)
    assert jsbsim.trim.aux[K.A_MACH] == pytest.approx(native.trim.aux[K.A_MACH], abs=1e-9)
    assert jsbsim.trim.residual < 1e-5
    assert abs(np.degrees(jsbsim.trim.alpha - native.trim.alpha)) < 0.05
    assert abs(np.degrees(jsbsim.trim.elevator - native.trim.elevator)) < 0.1
    assert jsbsim.trim.airspeed == pytest.approx(native.trim.airspeed, rel=5e-4)
    assert jsbsim.model_trim is not jsbsim.trim and jsbsim.model_trim.altitude == native.trim.altitude


def test_start_in_a_steady_downdraft_has_no_jolt(tmp_path: Path) -> None:
    """Trimmed, then restarted in a -10 m/s downdraft with the same air-relative state: the first step's Δn_z is
    the sinking's density rise (measured 1.5e-4 g, native 1.4e-4 g), not the 0.9 g of a 2.4° angle-of-attack jump."""
    wind = tmp_path / "down.csv"
    wind.write_text("time_s,wind_up_mps\n0,-10\n100,-10\n")
    env = TurbulencePlungeJSBSimEnv(wind_files=wind, randomize=False)
    obs, info = env.reset(seed=0)
    assert info["wind_up"] == pytest.approx(-10.0, abs=1e-12)
    assert info["alpha_total"] == pytest.approx(env.trim.alpha, abs=1e-12)
    assert info["alpha_m"] - info["alpha_total"] == pytest.approx(np.arctan(10.0 / env.trim.airspeed), rel=1e-3)
    assert abs(obs[0]) < 1e-12 and abs(obs[6]) < 1e-6  # Δn_z, airspeed deviation
    _, _, _, _, info1 = env.step(np.zeros(1, dtype=np.float32))
    assert 0.0 < info1["nz"] - info["nz"] < 3e-4
    assert info1["altitude_m"] - info["altitude_m"] == pytest.approx(-10.0 / 8.0, rel=0.01)  # sinks with the air
    env.close()


def test_the_native_episode_wind_is_replayed_every_frame() -> None:
    """Same seed: the same scenario and, without added turbulence, the identical wind track; with turbulence and
    gusts (frozen fields carried past at each trim's airspeed, JSBSim's 0.02 % higher) within 0.02 m/s (measured
    0.0096 of 16 m/s). The wind JSBSim reports after a step is the track at that instant."""
    native, jsbsim = TurbulencePlungeEnv(), TurbulencePlungeJSBSimEnv()
    for options, tol in (({}, 0.0), ({"add_turbulence": "dryden", "add_gusts": 2}, 0.02)):
        native.reset(seed=4, options=options)
        jsbsim.reset(seed=4, options=options)
        assert native.scenario == jsbsim.scenario
        assert np.max(np.abs(native.wind.up_mps - jsbsim.wind.up_mps)) <= tol
    for _ in range(20):
        *_, info = jsbsim.step(np.zeros(1, dtype=np.float32))
        assert info["wind_up"] == pytest.approx(float(jsbsim.wind.at(info["time_s"])), abs=1e-12)
    assert jsbsim.plant.jsb.time_s == pytest.approx(20 / 8.0, abs=1e-9)  # 15 frames of 1/120 s per step
    jsbsim.close()


# ------------------------------------------------------------------------------------ actions
def test_actions_move_jsbsim_surfaces_with_its_own_actuator_dynamics() -> None:
    env = TurbulencePlungeJSBSimEnv(controls=("elevator", "aileron", "spoiler", "throttle"), lateral=True,
                                    randomize=False)
    env.reset(seed=0, options={"scale": 0.0})
    obs, *_, info = env.step(np.array([1.0, 0.5, 1.0, -1.0], dtype=np.float32))
    s = info  # the actuator positions are flat keys of info
    assert s["elevator_rad"] == pytest.approx(env.trim.elevator + np.radians(5.0), abs=1e-12)  # no lag
    assert s["aileron_rad"] == pytest.approx(np.radians(5.0), abs=1e-12)
    assert s["spoiler"] == pytest.approx(0.125 / 0.6, rel=1e-6)  # full travel in 0.6 s
    assert env.plant.jsb["fcs/throttle-cmd-norm[1]"] == pytest.approx(env.trim.throttle - 0.3, abs=1e-12)
    assert s["thrust_n"] < env.trim.state[K.THRUST]  # the engines spool down
    np.testing.assert_allclose(obs[10:13], [1.0, 0.5, 2 * s["spoiler"] - 1.0], atol=1e-6)
    assert obs[13] == pytest.approx(s["thrust_n"] / env.trim.state[K.THRUST] - 1.0, abs=1e-6)
    env.close()


def test_refusals() -> None:
    with pytest.raises(ValueError, match="direct-lift"):
        TurbulencePlungeJSBSimEnv(controls=("elevator", "dlc"))
    with pytest.raises(ValueError, match="divide"):
        TurbulencePlungeJSBSimEnv(decision_hz=7.0)
    with pytest.raises(ValueError, match="lateral=True"):
        TurbulencePlungeJSBSimEnv(controls=("aileron",))
    env = TurbulencePlungeJSBSimEnv()
    env.reset(seed=0)
    env.x[6] += 0.01  # a state JSBSim did not produce (x is a view of the env's state)
    with pytest.raises(ValueError, match="continues from the state it last returned"):
        env.step(np.zeros(1, dtype=np.float32))
    env.close()


# ----------------------------------------------------------------------------------- fidelity
def test_stick_fixed_load_factor_of_the_fuzzy_model_follows_jsbsim(default_envs) -> None:
    """The default wind record (300 s through the encounter), stick fixed, from the same start.

    Target: correlation ≥ 0.9, peak |Δn_z| within 15 %. Measured: correlation 0.953; peak |Δn_z| native 0.900 g,
    JSBSim 0.800 g (+12.4 %, the -0.9 g dip at 104 s), RMS difference 0.032 g. The native model's short period is
    less damped (test below): it overshoots the jolts.
    """
    fid, histories = sim_to_sim.fidelity(*default_envs)
    assert fid.duration_s == pytest.approx(299.875, abs=0.2)  # the whole record, no termination
    assert fid.peak_jsbsim > 0.7  # the encounter is flown
    assert fid.correlation >= 0.94
    assert 0.0 < fid.peak_relative_difference <= 0.15
    assert fid.rms_difference <= 0.04
    assert np.argmax(np.abs(histories["dnz_native"])) == pytest.approx(
        np.argmax(np.abs(histories["dnz_jsbsim"])), abs=2)  # the same jolt, within 1/4 s


def test_elevator_step_sign_and_short_period_of_both_plants() -> None:
    """0.25° trailing edge down in still air: both pitch nose down and lose load factor.

    Measured short period (damped sinusoid fitted to q over 5 s): native 1.525 rad/s, ζ 0.233 (its linearisation
    1.513, 0.240); JSBSim 1.670 rad/s, ζ 0.366. The native model's Cm_q is -17 per c̄/2V against the 737's
    -27 - 16 (Cm_q + Cm_α̇, α̇ frozen out of the quasi-steady model), its C_Lα 11 % and C_mα 15 % low. The
    first instant differs in sign: JSBSim's C_Lδe is +0.20 (the tail's lift adds: n_z rises 0.002 g before
    the nose drops), the fuzzy model's -0.23.
    """
    r = sim_to_sim.step_responses()
    native, jsbsim = r["native"], r["jsbsim"]
    for s in (native, jsbsim):
        assert s.q[4] < 0.0 and s.theta_change < -np.radians(0.3) and s.dnz.min() < -0.03
    assert native.wn == pytest.approx(r["linear_native"][0], rel=0.05)
    assert jsbsim.wn == pytest.approx(1.67, rel=0.05)
    assert native.wn / jsbsim.wn == pytest.approx(0.913, abs=0.04)
    assert 0.31 < jsbsim.zeta < 0.42 and 0.19 < native.zeta < 0.28
    assert jsbsim.dnz[0] > 0.001 and native.dnz[0] < 0.0


def test_altitude_is_the_geometric_height_and_info_matches_the_state(default_envs) -> None:
    _, jsbsim = default_envs
    _, infos, x = rollout(jsbsim, np.zeros((16, 1), dtype=np.float32), seed=0)
    assert infos[-1]["altitude_m"] == pytest.approx(jsbsim.plant.jsb["position/h-sl-ft"] * FT, abs=1e-9)
    assert [i["theta"] for i in infos] == x[:, 6].tolist()
    assert [i["alpha_m"] for i in infos] == x[:, 1].tolist()
