"""The compiled step: fused model rows against the generic ones, the actuators' closed form, the integration schemes
against each other, cheap resets, the named interface and video recording."""

from __future__ import annotations

import warnings
from dataclasses import replace
from pathlib import Path

import gymnasium
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import turbenv  # noqa: F401  (registers the env)
from turbenv import fit_aero, load_aircraft, read_fdr
from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.aero.membership import evaluate
from turbenv.envs import PLUNGE_ID
from turbenv.envs import kernel as K
from turbenv.envs.aeropack import packed_groups
from turbenv.envs.alphapack import restandardise
from turbenv.envs.flight import Flight
from turbenv.envs.linearize import linearize, phugoid
from turbenv.envs.plant import AircraftPlant, PlantConfig
from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.envs.scenario import WindTrack
from turbenv.envs.stepper import INFO_KEYS, actuator_position
from turbenv.errors import ModelWarning
from turbenv.paths import DEFAULT_FLIGHT, DEFAULT_MODEL, DEFAULT_WIND


@pytest.fixture(scope="module")
def aero() -> FuzzyAerodynamics:
    return FuzzyAerodynamics.load(DEFAULT_MODEL)


@pytest.fixture(scope="module")
def refitted() -> FuzzyAerodynamics:
    """The shipped flight's quasi-steady models as ``turbenv fit-aero --quasi-steady`` fits them."""
    return fit_aero(read_fdr(DEFAULT_FLIGHT / "fdr.csv"), load_aircraft(DEFAULT_FLIGHT / "aircraft.json"),
                    quasi_steady=True)


@pytest.mark.filterwarnings("ignore::turbenv.errors.ModelWarning")  # the refit's phugoid: tested below
@pytest.mark.parametrize("lateral", [False, True])
@pytest.mark.parametrize("which", ["shipped", "refitted"])
def test_fused_model_rows_agree_with_the_generic_ones_on_random_states(aero: FuzzyAerodynamics,
                                                                       refitted: FuzzyAerodynamics, which: str,
                                                                       lateral: bool) -> None:
    """The shipped models share one standardisation per group; a refit of the shipped flight fits C_m on
    weighted rows, so its group's buffer holds C_m restandardised onto C_X's inputs."""
    aero = aero if which == "shipped" else refitted
    fused = AircraftPlant(aero, PlantConfig(lateral=lateral))
    generic = AircraftPlant(aero, PlantConfig(lateral=lateral, fused=False))
    assert fused.prm[K.P_FUSED] == 1.0 and generic.prm[K.P_FUSED] == 0.0
    assert packed_groups(fused.ints) == (True, True)  # both groups of the shipped model are of the fused class
    env = TurbulencePlungeEnv(model=aero, wind_files=DEFAULT_WIND, lateral=lateral)
    trim = env.trim
    rng = np.random.default_rng(7)
    wind = WindTrack(0.5, rng.normal(0.0, 3.0, 40))
    spread = np.array([5.0, 0.05, 0.02 * lateral, 0.05 * lateral, 0.05, 0.05 * lateral, 0.05, 0.1 * lateral,
                       0.1 * lateral, 100.0, 100.0 * lateral, 300.0, 0.03, 0.03 * lateral, 0.5, 0.5, 3000.0])
    worst = 0.0
    for _ in range(600):
        x = trim.state + spread * rng.uniform(-1.0, 1.0, K.N_AUG)
        cmd = trim.command + np.array([0.02, 0.0, 0.3, 0.3, 2000.0]) * rng.uniform(-1.0, 1.0, K.N_ACT)
        t = rng.uniform(0.0, 19.0)
        dx_f, aux_f = fused.evaluate(t, x, cmd, wind, damping=True)
        dx_g, aux_g = generic.evaluate(t, x, cmd, wind, damping=True)
        scale = np.maximum(np.abs(np.concatenate([dx_g, aux_g])), 1.0)
        worst = max(worst, float(np.max(np.abs(np.concatenate([dx_f - dx_g, aux_f - aux_g])) / scale)))
    if which == "shipped":
        assert worst == 0.0  # the same arithmetic, operation for operation
    else:
        assert 0.0 < worst <= 1e-14  # the restandardised C_m differs by round-off


def test_a_divergent_phugoid_is_said_and_the_shipped_one_is_not(aero: FuzzyAerodynamics,
                                                                 refitted: FuzzyAerodynamics) -> None:
    """The refit's speed derivatives make its phugoid double in under a minute; the shipped model's is close to
    neutral, as JSBSim's 737 (which the flight was flown on) is."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModelWarning)
        shipped = TurbulencePlungeEnv(model=aero)
    wn, zeta = phugoid(linearize(shipped)[0])
    assert 0.05 < wn < 0.08 and -0.05 < zeta < 0.05
    with pytest.warns(ModelWarning, match=r"phugoid diverges \(damping ratio -0\.\d+.*doubling in \d+ s"):
        TurbulencePlungeEnv(model=refitted)


def test_freezing_qbar_gives_the_refit_a_damped_phugoid() -> None:
    """Mach and q̄ move together in the shipped cruise; fitted without q̄ (``fit-aero --freeze qbar``) the refit's
    phugoid is damped (measured +0.075) instead of doubling in under a minute."""
    frozen = fit_aero(read_fdr(DEFAULT_FLIGHT / "fdr.csv"), load_aircraft(DEFAULT_FLIGHT / "aircraft.json"),
                      quasi_steady=True, freeze=("qbar",))
    assert all("qbar" in frozen.metadata["frozen_inputs"][c] for c in ("CX", "CZ", "Cm"))
    assert frozen.speed_warning() is None  # fitted without q̄: no slope left to split
    with warnings.catch_warnings():
        warnings.simplefilter("error", ModelWarning)
        env = TurbulencePlungeEnv(model=frozen)
    wn, zeta = phugoid(linearize(env)[0])
    assert 0.05 < wn < 0.08 and 0.03 < zeta < 0.15


def test_restandardised_models_give_the_same_outputs(refitted: FuzzyAerodynamics) -> None:
    cx, cm = refitted.models["CX"], refitted.models["Cm"]
    assert restandardise(cx._args, cx._args) is not None
    assert all(np.array_equal(u, v) for u, v in zip(restandardise(cx._args, cx._args), cx._args, strict=True))
    moved = restandardise(cm._args, cx._args)
    assert moved is not None and moved[0] is cx._args[0]
    rng = np.random.default_rng(5)
    mean, scale, centres = cx._args[0][0], cx._args[1][0], cx._args[3]
    lo, hi = np.min(centres) * scale + mean, np.max(centres) * scale + mean
    X = np.tile(cm._args[0], (500, 1)) + rng.normal(0.0, 1.0, (500, cm._args[0].size)) * cm._args[1]
    X[:, 0] = rng.uniform(lo - 0.02, hi + 0.02, 500)
    assert np.allclose(evaluate(X, *moved), cm.predict(X), rtol=1e-12, atol=1e-14)
    shifted = list(cx._args)
    shifted[3] = shifted[3] + 0.01  # another premise grid: not the same model on C_X's inputs
    assert restandardise(cm._args, tuple(shifted)) is None


@pytest.mark.parametrize(("d0", "cmd", "tau", "rate"), [(0.0, 0.3, 0.05, 0.7), (0.2, -0.3, 0.05, 0.7),
                                                        (0.0, 0.01, 0.05, 0.7), (5e4, 6e4, 1.5, np.inf)])
def test_actuator_closed_form_is_the_lag_with_its_rate_limit(d0: float, cmd: float, tau: float, rate: float) -> None:
    sol = solve_ivp(lambda _t, d: np.clip((cmd - d) / tau, -rate, rate), (0.0, 0.2), [d0], rtol=1e-12,
                    atol=1e-12 * max(abs(d0), abs(cmd), 1.0), dense_output=True, max_step=1e-3)
    for s in np.linspace(0.0, 0.2, 41):
        assert actuator_position(d0, cmd, tau, rate, s) == pytest.approx(sol.sol(s)[0], rel=1e-9, abs=1e-9)


def test_exact_actuators_follow_the_reference_scheme(aero: FuzzyAerodynamics) -> None:
    """The default scheme and the reference scheme at a fine step fly the same random-action episode (the
    accuracy benchmark has the figures)."""
    rng = np.random.default_rng(3)
    actions = rng.uniform(-1.0, 1.0, (160, 1)).astype(np.float32)
    nz = {}
    for integrator, substeps in (("exact", None), ("reference", 20)):
        env = TurbulencePlungeEnv(model=aero, wind_files=DEFAULT_WIND, randomize=False, integrator=integrator,
                                  substeps=substeps)
        env.reset(seed=0)
        nz[integrator] = np.array([env.step(a)[4]["nz"] for a in actions])
    assert np.max(np.abs(nz["exact"] - nz["reference"])) < 2e-3
    assert np.ptp(nz["reference"]) > 0.1  # the actions move the aircraft


def test_reset_replays_the_records_track_without_building_one(aero: FuzzyAerodynamics) -> None:
    env = TurbulencePlungeEnv(model=aero, wind_files=DEFAULT_WIND)
    env.reset(seed=1, options={"start_time": 10.0, "scale": 0.8, "flip_sign": True})
    assert env.wind.table is env.tracks[0].table and env.wind.gain == -0.8
    rec = env.records[0]
    t = np.array([0.0, 1.3, 7.7])
    np.testing.assert_allclose(env.wind.at(t), -0.8 * np.interp(10.0 + t, rec.time_s - rec.time_s[0],
                                                                rec.wind_up_mps), atol=0.05)
    env.reset(seed=1, options={"add_turbulence": "dryden"})
    assert env.wind.table is not env.tracks[0].table  # turbulence: a track of its own


def test_info_is_flat_and_the_flight_reads_by_name(aero: FuzzyAerodynamics) -> None:
    env = TurbulencePlungeEnv(model=aero, wind_files=DEFAULT_WIND, controls=("elevator", "throttle"))
    _, info = env.reset(seed=0)
    assert tuple(info) == INFO_KEYS and all(isinstance(v, float) for v in info.values())
    _, _, _, _, info = env.step(np.array([0.5, 0.2], dtype=np.float32))
    flight = env.flight
    assert info["elevator_rad"] == flight.elevator_rad == env.x[K.ELEV]
    assert info["nz"] == flight.nz and info["altitude_m"] == flight.altitude_m == -flight.z_e
    assert info["throttle"] == pytest.approx(env.trim.throttle + 0.2 * 0.3)
    assert Flight(env.trim.state, env.trim.aux).alpha_t == env.trim.aux[K.A_ALPHA_T]
    with pytest.raises(AttributeError):
        _ = flight.no_such_quantity


def test_gymnasium_records_an_episode_as_video(tmp_path: Path, aero: FuzzyAerodynamics) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gymnasium.make(PLUNGE_ID, model=aero, wind_files=str(DEFAULT_WIND), render_mode="rgb_array",
                         max_episode_steps=24)
    env = RecordVideo(env, str(tmp_path), episode_trigger=lambda _: True, disable_logger=True)
    env.reset(seed=0)
    frame = env.unwrapped.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        done = terminated or truncated
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert len(videos) == 1 and videos[0].stat().st_size > 1000


def test_plant_config_fused_is_a_plant_option(aero: FuzzyAerodynamics) -> None:
    plant = AircraftPlant(aero, replace(PlantConfig(), fused=False))
    assert plant.prm[K.P_FUSED] == 0.0


def test_models_outside_the_fused_class_take_the_generic_rows(aero: FuzzyAerodynamics) -> None:
    """A group whose models do not share one Gaussian premise on α_t has no flat buffer; its plant evaluates the
    generic rows and gives what a plant built with ``fused=False`` gives."""
    other = FuzzyAerodynamics.load(DEFAULT_MODEL)
    cz = other.models["CZ"]
    args = list(cz._args)
    args[5] = 0  # the membership kind: triangular
    cz._args = tuple(args)
    plant = AircraftPlant(other, PlantConfig())
    assert packed_groups(plant.ints) == (False, True)
    generic = AircraftPlant(other, PlantConfig(fused=False))
    env = TurbulencePlungeEnv(model=aero, wind_files=DEFAULT_WIND)
    wind = WindTrack(0.5, np.linspace(-2.0, 2.0, 40))
    x = env.trim.state.copy()
    x[1] += 0.01
    dx, aux = plant.evaluate(3.0, x, env.trim.command, wind, damping=True)
    dx_g, aux_g = generic.evaluate(3.0, x, env.trim.command, wind, damping=True)
    assert np.array_equal(dx, dx_g) and np.array_equal(aux, aux_g)
    dx_0, _ = AircraftPlant(aero, PlantConfig()).evaluate(3.0, x, env.trim.command, wind, damping=True)
    assert not np.array_equal(dx, dx_0)  # the triangular C_Z is a different model


def test_the_kept_first_stage_is_the_one_a_new_evaluation_gives() -> None:
    """Each step's first stage reuses the rates of the last step's end; forcing a new evaluation instead (as after
    a state written from outside) flies the same batched episodes to the last bit, autoresets included."""
    from turbenv.envs import stepper as S
    from turbenv.envs.plunge_vector import TurbulencePlungeVectorEnv

    def fly(forget: bool) -> tuple[np.ndarray, np.ndarray]:
        venv = TurbulencePlungeVectorEnv(16, randomize=True)
        venv.reset(seed=4)
        rng = np.random.default_rng(2)
        rewards, states = [], []
        for _ in range(200):
            if forget:
                venv.buffers.st[:, S.S_FKEY] = np.nan
            _, r, *_ = venv.step(rng.uniform(-1.0, 1.0, (16, 1)).astype(np.float32))
            rewards.append(r)
            states.append(venv.buffers.st[:, S.S_X:S.S_X + K.N_AUG].copy())
        return np.array(rewards), np.array(states)

    kept, new = fly(False), fly(True)
    assert np.array_equal(kept[0], new[0]) and np.array_equal(kept[1], new[1])


def test_a_state_written_from_outside_is_evaluated_anew() -> None:
    from turbenv.envs import stepper as S

    env = TurbulencePlungeEnv(randomize=False)
    env.reset(seed=0)
    env.step(np.zeros(1, dtype=np.float32))
    row = env._buffers.st[0]
    assert row[S.S_FKEY] == row[S.S_K] * env.dt  # kept for the next step
    twin = TurbulencePlungeEnv(randomize=False)
    twin.reset(seed=0)
    twin.step(np.zeros(1, dtype=np.float32))
    row[S.S_X + K.ELEV] += 1e-3  # e.g. a disturbance injected between steps
    twin._buffers.st[0, S.S_X + K.ELEV] += 1e-3
    twin._buffers.st[0, S.S_FKEY] = np.nan
    a = np.full(1, 0.3, dtype=np.float32)
    assert np.array_equal(env.step(a)[0], twin.step(a)[0])
