"""turbenv/TurbulencePlunge-v0: API checks, determinism, the wind geometry, integration accuracy, a soak, the
short-period response against the linearisation, and the guards.

Fixture: ``tests/data/env/model.json`` (six fuzzy models fitted to a 200 s JSBSim 737 flight at FL330, M 0.78)
and ``wind.csv`` (the vertical wind estimated from that flight, 8 Hz).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from _env_rollout import rollout
from scipy.interpolate import CubicSpline
from scipy.optimize import curve_fit

import turbenv  # noqa: F401  (registers the env)
from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.atmosphere import isa
from turbenv.dynamics.eom import sixdof_rhs
from turbenv.dynamics.frames import air_data, wind_ned
from turbenv.envs import MAX_EPISODE_STEPS, PLUNGE_ID
from turbenv.envs import kernel as K
from turbenv.envs.aeropack import PACK_ORDER, model_output
from turbenv.envs.linearize import linearize, short_period
from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.envs.scenario import WindTrack, read_wind_csv
from turbenv.envs.trim import in_steady_wind
from turbenv.errors import InputError

DATA = Path(__file__).parent / "data" / "env"
MODEL, WIND = DATA / "model.json", DATA / "wind.csv"


@pytest.fixture(scope="module")
def aero() -> FuzzyAerodynamics:
    return FuzzyAerodynamics.load(MODEL)


def make(aero: FuzzyAerodynamics, **kwargs) -> TurbulencePlungeEnv:
    return TurbulencePlungeEnv(model=aero, wind_files=kwargs.pop("wind_files", WIND), **kwargs)


# ---------------------------------------------------------------------------------------------- API
def test_importing_turbenv_registers_the_env(aero: FuzzyAerodynamics) -> None:
    assert PLUNGE_ID in gymnasium.registry
    env = gymnasium.make(PLUNGE_ID, model=aero, wind_files=str(WIND))
    assert env.spec.max_episode_steps == MAX_EPISODE_STEPS
    obs, _ = env.reset(seed=3)
    assert obs.shape == env.observation_space.shape and obs.dtype == np.float32
    env.close()


def test_gymnasium_env_checker_passes_without_warnings(aero: FuzzyAerodynamics) -> None:
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make(PLUNGE_ID, model=aero, wind_files=str(WIND), controls=("elevator", "dlc", "throttle"),
                             preview_s=2.0, preview_points=4, render_mode="rgb_array")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught if not issubclass(w.category, ResourceWarning)] == []


def test_stable_baselines3_env_checker_passes_without_warnings(aero: FuzzyAerodynamics) -> None:
    from stable_baselines3.common.env_checker import check_env

    env = make(aero, add_turbulence="dryden", add_gusts=1)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, warn=True)
    assert [str(w.message) for w in caught if not issubclass(w.category, ResourceWarning)] == []


def test_observation_layout_and_preview(aero: FuzzyAerodynamics) -> None:
    env = make(aero, controls=("elevator", "spoiler"), preview_s=3.0, preview_points=3)
    obs, _ = env.reset(seed=0, options={"start_time": 60.0, "scale": 1.0, "flip_sign": False})
    assert len(env.observation_names) == obs.size == 10 + 2 + 3
    assert obs[10] == pytest.approx(0.0) and obs[11] == pytest.approx(-1.0)  # trim elevator, spoiler retracted
    for _ in range(5):
        obs, *_ = env.step(np.array([0.5, 1.0], dtype=np.float32))
    expected = env.wind.at(env.t + np.array([1.0, 2.0, 3.0])) / 10.0
    np.testing.assert_allclose(obs[-3:], expected, rtol=1e-6, atol=1e-7)
    assert obs[10] > 0.0 and obs[11] > -1.0  # the surfaces move toward the command through their lag


# ------------------------------------------------------------------------------------ determinism
def test_same_seed_and_options_give_bit_identical_trajectories(aero: FuzzyAerodynamics) -> None:
    actions = np.random.default_rng(7).uniform(-0.3, 0.3, (120, 2)).astype(np.float32)
    options = {"add_turbulence": "von-karman", "turbulence_severity": "severe", "add_gusts": 2}
    runs = [rollout(make(aero, controls=("elevator", "dlc")), actions, seed=11, options=options) for _ in range(2)]
    assert np.array_equal(runs[0][0], runs[1][0])
    assert np.array_equal(runs[0][2], runs[1][2])
    assert [i["nz"] for i in runs[0][1]] == [i["nz"] for i in runs[1][1]]


@pytest.mark.parametrize("turbulence", [None, "dryden"])
def test_different_seeds_draw_different_winds(aero: FuzzyAerodynamics, turbulence: str | None) -> None:
    env = make(aero, add_turbulence=turbulence)
    winds = []
    for seed in range(4):
        env.reset(seed=seed)
        winds.append(env.wind.up_mps[:200].copy())
    for i in range(4):
        for j in range(i):
            assert not np.allclose(winds[i], winds[j])


def test_wind_file_is_chosen_by_np_random(aero: FuzzyAerodynamics, tmp_path: Path) -> None:
    text = WIND.read_text()
    (tmp_path / "a.csv").write_text(text)
    (tmp_path / "b.csv").write_text(text)
    env = make(aero, wind_files=tmp_path)
    chosen = set()
    for seed in range(12):
        env.reset(seed=seed)
        chosen.add(env.scenario.file_index)
    assert chosen == {0, 1}


# ---------------------------------------------------------------------------------- the wind geometry
def test_alpha_total_minus_alpha_m_is_the_replayed_wind_angle(aero: FuzzyAerodynamics) -> None:
    """Zero action, no added turbulence, through the strongest jolts of the record (60-90 s, |w| up to 14 m/s).

    info["alpha_total"] equals air_data() of the state and the replayed wind (same geometry: to 1e-12 rad);
    α_t - α_m equals atan(w cosθ cosφ / V) to 5e-4 rad (the small-angle form ignores the wind's component
    along the body x axis, w sin θ, a relative error of order α); the replayed wind at the decision times is
    the record's (the cubic tracks pass through the record's samples).
    """
    env = make(aero, randomize=False)
    _, infos, x = rollout(env, np.zeros((240, 1)), seed=0, options={"start_time": 60.0})
    assert len(infos) == 241 and "reason" not in infos[-1]
    w = np.array([i["wind_up"] for i in infos])
    alpha_t = np.array([i["alpha_total"] for i in infos])
    _, alpha_air, _ = air_data(x[:, :12], wind_ned(0.0, 0.0, w))
    np.testing.assert_allclose(alpha_t, alpha_air, rtol=0, atol=1e-12)
    approx = np.arctan(w * np.cos(x[:, 6]) * np.cos(x[:, 7]) / x[:, 0])
    assert np.max(np.abs(approx)) > 0.04  # the test flies through large wind angles
    np.testing.assert_allclose(alpha_t - x[:, 1], approx, rtol=0, atol=5e-4)
    rec = read_wind_csv(WIND)
    at_steps = CubicSpline(rec.time_s, rec.wind_up_mps)(60.0 + np.arange(241) / 8.0)
    np.testing.assert_allclose(w, at_steps, rtol=0, atol=1e-9)


def test_trim_is_an_equilibrium_in_still_and_steady_air(aero: FuzzyAerodynamics) -> None:
    env = make(aero)
    tp, plant = env.trim, env.plant
    assert tp.residual < 1e-8 and 0.0 < tp.throttle < 1.0
    nx, nz = tp.aux[K.A_NX], tp.aux[K.A_NZ]
    assert nx * np.sin(tp.state[6]) + nz * np.cos(tp.state[6]) == pytest.approx(1.0, abs=1e-9)  # weight carried
    x = in_steady_wind(tp.state, -6.0)
    va, at, _ = air_data(x[:12], wind_ned(0.0, 0.0, -6.0))
    assert va == pytest.approx(tp.airspeed, rel=1e-12) and at == pytest.approx(tp.alpha, abs=1e-12)
    dx = plant.rhs(0.0, x, tp.command, WindTrack.still(-6.0))
    np.testing.assert_allclose(dx[[0, 1, 2, 3, 4, 5, 6, 7]], 0.0, atol=1e-8)
    assert dx[11] == pytest.approx(6.0, rel=1e-9)  # z_e grows: the aircraft sinks with the air


@pytest.mark.parametrize("lateral", [False, True])
def test_kernel_rhs_is_sixdof_rhs_of_the_model_forces(aero: FuzzyAerodynamics, lateral: bool) -> None:
    """The compiled right-hand side against the same physics assembled in Python from the public pieces
    (air_data, isa, FuzzyAerodynamics.coefficients, sixdof_rhs) at a perturbed state in a changing updraft, and
    the α̇_t, β̇_t it solved for against central differences of air_data along that right-hand side."""
    env = make(aero, lateral=lateral)
    plant = env.plant
    x = env.trim.state.copy()
    x[[1, 3, 4, 5, 6, 7]] += [0.01, 0.02, -0.01, 0.005, -0.02, 0.1]
    x[2] = 0.01 if lateral else 0.0
    x[[K.ELEV, K.AIL, K.DLC, K.SPOILER]] += [0.01, 0.01 * lateral, 0.3, 0.2]
    cmd = env.trim.command
    wind = WindTrack(0.5, np.array([1.0, 3.0, 2.0, -1.0]))
    t = 0.7
    dx, aux = plant.evaluate(t, x, cmd, wind)
    w = float(wind.at(t))
    va, at, bt = air_data(x[:12], wind_ned(0.0, 0.0, w))
    atm = isa(-x[11])
    qbar, mach = 0.5 * atm.rho * va**2, va / atm.a
    inputs = {"alpha": at, "alpha_dot": aux[K.A_ALPHA_DOT], "q": x[4], "k1": 0.0, "beta": bt, "elev": x[K.ELEV],
              "mach": mach, "p": x[3], "qbar": qbar, "phi": x[7], "r": x[5], "k2": 0.0, "ail": x[K.AIL], "rud": 0.0,
              "beta_dot": aux[K.A_BETA_DOT]}
    c = {k: float(v[0]) for k, v in aero.coefficients(inputs).items()}
    cfg = plant.config
    dcl = cfg.dlc_cl * x[K.DLC] - cfg.spoiler_cl * x[K.SPOILER]
    dcd = cfg.dlc_cd * abs(x[K.DLC]) + cfg.spoiler_cd * x[K.SPOILER]
    qs = qbar * plant.wing_area
    on = 1.0 if lateral else 0.0
    forces = [(c["CX"] + dcl * np.sin(at) - dcd * np.cos(at)) * qs + x[K.THRUST], on * c["CY"] * qs,
              (c["CZ"] - dcl * np.cos(at) - dcd * np.sin(at)) * qs]
    moments = [on * c["Cl"] * qs * plant.span, c["Cm"] * qs * plant.chord, on * c["Cn"] * qs * plant.span]
    inertia = aero.metadata["aircraft"]["inertia_kgm2"]
    expected = sixdof_rhs(x[:12], np.array(forces), np.array(moments), plant.mass, inertia["ixx"], inertia["iyy"],
                          inertia["izz"], inertia["ixz"])
    np.testing.assert_allclose(dx[:12], expected, rtol=1e-6, atol=1e-9)
    assert aux[K.A_NZ] == pytest.approx(-forces[2] / (plant.mass * 9.80665), rel=1e-6)
    eps = 1e-5

    def angles(sign: float) -> np.ndarray:
        y = x[:12] + sign * eps * dx[:12]
        return np.array(air_data(y, wind_ned(0.0, 0.0, float(wind.at(t + sign * eps)))))

    rates = (angles(1.0) - angles(-1.0)) / (2 * eps)
    assert aux[K.A_ALPHA_DOT] == pytest.approx(rates[1], abs=1e-7)
    assert aux[K.A_BETA_DOT] == pytest.approx(rates[2], abs=1e-7)
    assert abs(rates[1]) > 1e-3  # the updraft's rate makes α̇_t differ from zero


def test_kernel_survives_non_finite_states(aero: FuzzyAerodynamics) -> None:
    env = make(aero)
    for i in (0, 1, 4, 6, 11, K.ELEV, K.THRUST):
        x = env.trim.state.copy()
        x[i] = np.nan
        dx = env.plant.rhs(0.0, x, env.trim.command, WindTrack.still())
        assert not np.all(np.isfinite(dx)) or not np.all(np.isfinite(x))
    x = env.trim.state.copy()
    x[0] = 0.0
    with pytest.raises(ZeroDivisionError):  # the env turns this into a "non-finite state" termination
        env.plant.rhs(0.0, x, env.trim.command, WindTrack.still())


def test_packed_models_reproduce_predict(aero: FuzzyAerodynamics) -> None:
    env = make(aero)
    rng = np.random.default_rng(1)
    for m, name in enumerate(PACK_ORDER):
        model = aero.models[name]
        X = aero.models[name]._state["mean"] + rng.standard_normal((6, len(model.input_names))) * 0.01
        np.testing.assert_array_equal(model_output(m, X, env.plant.floats, env.plant.ints), model.predict(X))


# ---------------------------------------------------------------------------------- integration
def test_halving_the_integration_step_changes_the_trajectory_little(aero: FuzzyAerodynamics) -> None:
    """30 s through the jolts with random elevator: 40 Hz against 80 Hz integration.

    Tolerances: n_z 1e-3 g, α 1e-4 rad, θ 2e-4 rad, altitude 0.5 m (measured: 3.9e-4 g, 4.5e-5 rad, 9.8e-5 rad,
    0.18 m; the forcing is the record's rough 8 Hz wind, so the error is far above RK4's h^4 for smooth input,
    while the n_z excursions are 0.3-0.7 g).
    """
    actions = np.random.default_rng(0).uniform(-0.3, 0.3, (240, 1)).astype(np.float32)
    runs = []
    for substeps in (5, 10):
        env = make(aero, substeps=substeps, randomize=False)
        _, infos, x = rollout(env, actions, seed=0, options={"start_time": 60.0})
        assert len(infos) == 241
        runs.append((np.array([i["nz"] for i in infos]), x))
    (nz1, x1), (nz2, x2) = runs
    assert np.max(np.abs(nz1 - nz2)) < 1e-3
    assert np.max(np.abs(x1[:, 1] - x2[:, 1])) < 1e-4
    assert np.max(np.abs(x1[:, 6] - x2[:, 6])) < 2e-4
    assert np.max(np.abs(x1[:, 11] - x2[:, 11])) < 0.5


def test_random_policy_soak_has_no_nan_or_exception(aero: FuzzyAerodynamics) -> None:
    env = gymnasium.make(PLUNGE_ID, model=aero, wind_files=str(WIND), controls=("elevator", "dlc", "throttle"),
                         add_turbulence="von-karman", turbulence_severity="severe", add_gusts=2, preview_s=2.0,
                         preview_points=2)
    env.action_space.seed(5)
    obs, _ = env.reset(seed=5)
    episodes, reasons = 0, set()
    for _ in range(20_000):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        if terminated or truncated:
            episodes += 1
            reasons.add(info.get("reason", "truncated").split(" ")[0])
            obs, _ = env.reset()
    assert episodes >= 5 and "non-finite" not in reasons


# ------------------------------------------------------------------------------- short period
def test_elevator_step_response_sign_and_short_period_frequency(aero: FuzzyAerodynamics) -> None:
    """A 0.25° trailing-edge-down elevator step in still air pitches the nose down and lowers n_z; the
    frequency of a damped sinusoid (plus a linear drift for the slow modes) fitted to q(t) over 5 s matches the
    short-period frequency of the linearisation's eigenvalues within 15 %."""
    env = make(aero, decision_hz=40.0, substeps=1, randomize=False)
    A, B, states, inputs = linearize(env)
    assert inputs == ["elevator"] and states[4] == "q"
    wn, zeta = short_period(A)
    assert 0.5 < wn < 5.0 and 0.05 < zeta < 0.9
    assert B[K.ELEV, 0] == pytest.approx(np.radians(5.0) / 0.05, rel=1e-6)  # the actuator lag's input
    _, infos, x = rollout(env, np.full((200, 1), 0.05), seed=0, options={"scale": 0.0})
    t = np.array([i["time_s"] for i in infos])[1:]
    q, nz = x[1:, 4], np.array([i["nz"] for i in infos])[1:]
    assert q[5] < 0.0 and x[-1, 6] < x[0, 6]  # nose down
    assert nz[80:].mean() < infos[0]["nz"] - 0.02  # load factor drops

    def response(t, c, d, a, s, w, ph):
        return c + d * t + a * np.exp(-s * t) * np.sin(w * t + ph)

    p, _ = curve_fit(response, t, q, p0=[q[-1], 0.0, q.min(), zeta * wn, wn, 0.0], maxfev=20000)
    assert np.hypot(p[3], p[4]) == pytest.approx(wn, rel=0.15)


def test_linearisation_has_the_kinematic_entries(aero: FuzzyAerodynamics) -> None:
    env = make(aero)
    A, B, states, inputs = linearize(env.plant, env.trim)
    assert inputs == ["elevator_rad", "aileron_rad", "dlc", "spoiler", "throttle"]
    assert A[states.index("theta"), states.index("q")] == pytest.approx(1.0, abs=1e-6)  # Eq. (7)
    V = env.trim.state[0]
    assert A[states.index("z_e"), states.index("theta")] == pytest.approx(-V, rel=1e-3)  # Eq. (12)
    assert A[K.ELEV, K.ELEV] == pytest.approx(-1.0 / 0.05, rel=1e-6)
    assert B[K.THRUST, 4] > 0.0 and A[4, K.ELEV] < 0.0  # throttle -> thrust, TE down -> nose-down moment


# --------------------------------------------------------------------------------------- guards
def test_non_finite_action_raises(aero: FuzzyAerodynamics) -> None:
    env = make(aero)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or infinite"):
        env.step(np.array([np.nan], dtype=np.float32))
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(2, dtype=np.float32))


@pytest.mark.parametrize("failure", ["nan", "zero-division"])
def test_non_finite_state_terminates(aero: FuzzyAerodynamics, failure: str) -> None:
    env = make(aero)
    obs0, _ = env.reset(seed=0)
    if failure == "nan":
        env.x[1] = np.nan  # the compiled step's own buffer (env.x is a view of it)
    else:
        env.x[0] = 0.0  # zero airspeed: the plant divides by zero
    obs, reward, terminated, truncated, info = env.step(np.zeros(1, dtype=np.float32))
    assert terminated and not truncated and info["reason"] == "non-finite state"
    assert np.array_equal(obs, obs0) and reward == -env.weights.termination  # the last finite observation


def test_structural_limit_terminates_with_a_reason(aero: FuzzyAerodynamics) -> None:
    env = make(aero, limits={"nz_max": 1.2}, randomize=False)
    env.reset(seed=0, options={"scale": 0.0})
    for _ in range(40):
        _, reward, terminated, _, info = env.step(np.array([-1.0], dtype=np.float32))  # full nose-up
        if terminated:
            break
    assert terminated and info["reason"].startswith("load factor") and info["nz"] > 1.2
    assert reward == -100.0


def test_end_of_record_truncates(aero: FuzzyAerodynamics) -> None:
    env = make(aero, randomize=False)
    env.reset(seed=0, options={"start_time": 195.0, "scale": 0.0})
    steps, truncated = 0, False
    while not truncated:
        _, _, terminated, truncated, _ = env.step(np.zeros(1, dtype=np.float32))
        assert not terminated
        steps += 1
    assert steps == int((199.875 - 195.0) * 8)


def test_bad_options_and_arguments_are_refused(aero: FuzzyAerodynamics) -> None:
    env = make(aero)
    with pytest.raises(ValueError, match="unknown reset option"):
        env.reset(options={"gusts": 1})
    with pytest.raises(ValueError, match="start_time"):
        env.reset(options={"start_time": 500.0})
    with pytest.raises(ValueError, match="add_turbulence"):
        env.reset(options={"add_turbulence": "kolmogorov"})
    with pytest.raises(ValueError, match="lateral=True"):
        make(aero, controls=("aileron",))
    with pytest.raises(ValueError, match="controls"):
        make(aero, controls=("flaps",))
    with pytest.raises(ValueError, match="unknown reward weight"):
        make(aero, reward_weights={"speed": 1.0})


@pytest.mark.parametrize(
    ("text", "column", "row", "match"),
    [
        ("time_s,tas_mps\n0,1\n1,1\n", "wind_up_mps", None, "no such column"),
        ("wind_up_mps\n1\n2\n", "time_s", None, "no such column"),
        ("time_s,wind_up_mps\n0,1\n0.125,nan\n0.25,1\n", "wind_up_mps", 3, "not a finite number"),
        ("time_s,wind_up_mps\n0,1\n0.125,\n", "wind_up_mps", 3, "not a finite number"),
        ("time_s,wind_up_mps\n0,1\n0.25,1\n0.125,1\n", "time_s", 4, "strictly increasing"),
        # blank lines count (the header is line 1): a NaN on file line 5 is reported on line 5
        ("time_s,wind_up_mps\n0,1\n\n0.125,1\n0.25,nan\n", "wind_up_mps", 5, "not a finite number"),
        ("\ntime_s,wind_up_mps\r\n0,1\r\n  \r\n\r\n0.125,1\r\n0.25,x\r\n", "wind_up_mps", 7, "not a finite number"),
        ("time_s,wind_up_mps\n0,1\n\n0.25,1\n\n0.125,1\n", "time_s", 6, "strictly increasing"),
    ],
)
def test_bad_wind_files_raise_input_error(tmp_path: Path, text: str, column: str, row: int | None,
                                          match: str) -> None:
    path = tmp_path / "wind.csv"
    path.write_text(text)
    with pytest.raises(InputError, match=match) as err:
        read_wind_csv(path)
    assert (err.value.path, err.value.column, err.value.row) == (str(path), column, row)


def test_render_rgb_array_is_a_strip_chart(aero: FuzzyAerodynamics) -> None:
    env = make(aero, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(16):
        env.step(np.array([0.3], dtype=np.float32))
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 10.0  # not a blank canvas
    assert len(env.history["nz_g"]) == 17
