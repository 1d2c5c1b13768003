"""``turbenv/TurbulencePlunge-v0``: keep a transport aircraft steady through a replayed turbulence encounter."""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING, Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.dynamics import state as s6
from turbenv.envs import kernel as K
from turbenv.envs.buffers import EnvBuffers
from turbenv.envs.channels import make_channels
from turbenv.envs.config import EnvConfig
from turbenv.envs.flight import Flight
from turbenv.envs.linearize import linearize, phugoid_warning
from turbenv.envs.plant import AircraftPlant, PlantConfig
from turbenv.envs.reward import FT, reason_message
from turbenv.envs.scenario import (
    ScenarioSpec,
    WindTrack,
    compose_wind,
    read_wind_csv,
    record_track,
    resolve_spec,
    wind_file_list,
)
from turbenv.envs.stepper import (
    INFO_KEYS,
    O_CODE,
    O_INFO,
    O_REWARD,
    O_TRUNCATED,
    OBS_LIMIT,
    S_ALT0,
    S_AUX,
    S_CMD,
    S_K,
    S_OK,
    S_SKIP,
    S_THROTTLE,
    S_X,
)
from turbenv.envs.stepper import rows as step_rows
from turbenv.envs.trim import TrimPoint, elevator_power, in_steady_wind, trim_level
from turbenv.errors import ModelWarning
from turbenv.paths import DEFAULT_MODEL, DEFAULT_WIND
from turbenv.units import RAD_PER_DEG

if TYPE_CHECKING:
    from turbenv.envs.render import LiveChart

#: (name, scale) of the fixed part of the observation: the value divided by the scale
BASE_OBSERVATION: tuple[tuple[str, float], ...] = (
    ("delta_nz_g", 1.0), ("alpha_total_dev", 5 * RAD_PER_DEG), ("alpha_m_dev", 5 * RAD_PER_DEG), ("q", 5 * RAD_PER_DEG),
    ("theta_dev", 5 * RAD_PER_DEG), ("altitude_dev", 100 * FT), ("airspeed_dev", 10.0), ("phi", 30 * RAD_PER_DEG),
    ("p", 10 * RAD_PER_DEG), ("r", 5 * RAD_PER_DEG),
)
PlantFactory = Callable[[AircraftPlant, TrimPoint, EnvConfig], tuple[Any, TrimPoint]]
"""(the fuzzy model's plant, its trim, the config) -> (the plant flown, its trim): a plant stepped outside the
compiled step, with ``evaluate``, ``thrust``, ``advance`` and ``close`` (:mod:`turbenv.jsbsim.env_plant`)."""


class TurbulencePlungeEnv(gym.Env):
    """Plunge mitigation: fly a trimmed transport through a replayed vertical-wind record.

    ## Description
    A twin-jet transport cruises trimmed at the condition of a recorded turbulence encounter (airspeed,
    altitude and mass of the record's quasi-steady start) while the vertical wind that
    ``turbenv estimate`` recovered from the flight-data recorder is replayed along time. The aircraft is the
    six fuzzy-logic aerodynamic models identified from that record, with thrust, first-order actuators with
    rate limits, and the 6-DOF equations of Lan's paper (:mod:`turbenv.envs.kernel`): the actuators in closed
    form, the airframe integrated by the integrating-factor RK4 in its self-reference form, the whole decision
    step one compiled call (:mod:`turbenv.envs.stepper`). The agent moves the elevator (and optionally direct lift,
    spoilers, throttle, aileron) to keep the load factor, altitude and attitude steady.

    ## Action Space
    ``Box(-1, 1, (n,), float32)``, one entry per channel of ``controls`` in that order (default
    ``("elevator",)``); actions outside [-1, 1] are clipped, a non-finite one raises ValueError.
    Elevator: δe_trim ± ``elevator_range_deg`` (5°; positive = trailing edge down = nose down). Aileron:
    ± ``aileron_range_deg`` (10°; needs ``lateral=True``). dlc: ΔC_L = ±0.10. spoiler: -1 retracted (trim) to +1
    fully out (ΔC_L = -0.20). Throttle: trim ± ``throttle_range`` (0.3), clipped to [0, 1]; the engine's thrust target
    follows the throttle (held at the trim's when not a channel) through the thrust model at the current Mach
    and density. Commands are held over the decision step (:mod:`turbenv.envs.channels`).

    ## Observation Space
    ``Box(-100, 100, (10 + n + preview_points,), float32)``, each value divided by its scale (and clipped to
    ±100, which only a climb of 10,000 ft or similar reaches):

    ====  ====================================================  ==========
    0     Δn_z = n_z - n_z,trim (body axis, positive up), g     1 g
    1     α_total - α_trim (aerodynamic angle)                  5°
    2     α_m - α_trim (angle of attack due to motion)          5°
    3     pitch rate q                                          5°/s
    4     θ - θ_trim                                            5°
    5     altitude - altitude at reset                          100 ft
    6     airspeed V_a - V_a,trim                               10 m/s
    7     bank φ                                                30°
    8     roll rate p                                           10°/s
    9     yaw rate r                                            5°/s
    10..  actuator positions of the ``controls``, action units  (channels)
    ..    vertical wind ahead, w_up(t + k preview_s/N),         10 m/s
          k = 1..N = ``preview_points`` (a forward-looking lidar)
    ====  ====================================================  ==========

    ## Rewards
    ``-(w_nz Δn_z² + w_alt (Δh/100 ft)² + w_pitch (Δθ/5°)² + w_roll (φ/30°)² + w_control |a|² +
    w_rate |Δa|²)`` per step, weights (``reward_weights``) nz 1.0, altitude 0.02, pitch 0.05, roll 0.05,
    control 0.01, control_rate 0.1; a terminating step gives ``-termination`` (100) instead
    (:mod:`turbenv.envs.reward`).

    ## Starting State
    The record's trim (level flight in still air, solved once by least squares) carried by the replayed wind
    at the start time: the air-relative motion is the trim's and the ground velocity includes the wind, an
    exact equilibrium in a steady wind. Each reset draws from ``np_random`` the wind file (when several), and
    with ``randomize`` the start time, a scale factor in ``scale_range`` and a sign flip; optional Dryden or
    von Kármán turbulence and CS-25 1-cos gusts are drawn from it too. ``reset(options=...)`` may fix any of
    ``wind_file`` (index), ``start_time`` (s), ``scale``, ``flip_sign``, ``add_turbulence``,
    ``turbulence_severity``, ``add_gusts`` (count, or ``(time_s, gradient_m, sign)`` triples).

    ## Episode End
    Terminated when n_z < -1 g or > 2.5 g, α_total > 12°, |φ| > 60°, the altitude loss exceeds 1000 ft
    (``limits``), or the state is no longer finite (``info["reason"]`` says which). Truncated at the end of
    the wind record; ``gymnasium.make`` adds ``max_episode_steps`` = 960 (120 s at 8 Hz).

    ## Arguments
    ``config`` (:class:`turbenv.envs.config.EnvConfig`: plant, wind scenario, randomisation, controls, preview,
    reward weights, limits) and ``render_mode``; any ``gymnasium.make`` keyword overrides a field of the config
    (:data:`turbenv.envs.config.KEYWORDS`): ``model`` (fuzzy-model file or FuzzyAerodynamics; default the shipped
    flight's), ``wind_files`` (a wind-estimate CSV, a list of them, or a folder), ``controls``, ``decision_hz``
    (8), ``integrator`` ("exact": actuators in closed form, the airframe by ``substeps`` Lawson-RK4 steps per
    decision step, default 2; "reference": actuators integrated with the airframe, default 5 steps, the scheme of
    earlier versions; ``docs/performance.md`` has the accuracy of both), ``substeps``, ``elevator_range_deg``,
    ``aileron_range_deg``, ``throttle_range``, ``preview_s``, ``preview_points``, ``randomize``, ``scale_range``,
    ``flip_probability``, ``min_episode_s``, ``add_turbulence``, ``turbulence_severity``, ``add_gusts``,
    ``wind_dt`` (0.0125 s: the spacing of the wind samples the plant's cubic wind track passes through,
    independent of the integration step), ``reward_weights``, ``limits`` (mappings of overrides), ``lateral``
    (False: symmetric flight, the lateral models unused), ``plant_config`` (actuators). ``plant_factory``
    flies another plant at the fuzzy model's trim condition (:data:`PlantFactory`; the JSBSim env's).

    A model whose elevator pitches the wrong way or not at all at the trim raises ValueError; one whose phugoid
    doubles in amplitude faster than MIL-F-8785C's Level 3 allows (55 s) is flown with a
    :class:`turbenv.errors.ModelWarning` (:func:`turbenv.envs.linearize.phugoid_warning`).

    ``info`` holds ``time_s``, ``nz`` (g), ``altitude_m``, ``wind_up`` (m/s), ``alpha_total``, ``alpha_m``,
    ``theta`` (rad), ``airspeed`` (m/s), the five actuator positions ``elevator_rad``, ``aileron_rad``, ``dlc``,
    ``spoiler``, ``thrust_n`` (N), the ``throttle`` setting (0..1) and, on termination, ``reason``
    (:data:`turbenv.envs.stepper.INFO_KEYS`).

    ## Version History
    * v0: initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 8}

    def __init__(self, config: EnvConfig | None = None, render_mode: str | None = None, *,
                 plant_factory: PlantFactory | None = None, **kwargs: Any) -> None:
        config = EnvConfig.from_kwargs(config, **kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.config = config
        self.render_mode = render_mode
        spec, controls = config.plant, config.controls
        self.metadata = {**self.metadata, "render_fps": float(spec.decision_hz)}
        aero = (spec.model if isinstance(spec.model, FuzzyAerodynamics)
                else FuzzyAerodynamics.load(spec.model or DEFAULT_MODEL))
        self.model_plant = AircraftPlant(aero, replace(spec.actuators or PlantConfig(), lateral=spec.lateral))
        self.model_trim = trim_level(self.model_plant)
        power = elevator_power(self.model_plant, self.model_trim.state, self.model_trim.command)
        if not power < 0.0:
            raise ValueError(f"the model's elevator pitches the wrong way or not at all (dq̇/dδe = {power:+.3g} 1/s² "
                             "at trim; trailing edge down must pitch the nose down): were its models fitted on a "
                             "record whose elevator hardly moved? (`turbenv fit-aero --jackknife` says whether the "
                             "record identifies C_mδe)")
        divergent = phugoid_warning(linearize(self.model_plant, self.model_trim)[0])
        if divergent is not None:
            warnings.warn(divergent, ModelWarning, stacklevel=2)
        # the plant flown: the fuzzy model's own, or another one at its trim condition (JSBSim's)
        self.plant, self.trim = ((self.model_plant, self.model_trim) if plant_factory is None
                                 else plant_factory(self.model_plant, self.model_trim, config))
        self.compiled = isinstance(self.plant, AircraftPlant)  # stepped in the compiled step, else by its advance
        self.channels = make_channels(controls.controls, self.trim.elevator, self.trim.throttle,
                                      controls.elevator_range_deg, controls.aileron_range_deg, controls.throttle_range)
        self.records = [read_wind_csv(p) for p in wind_file_list(config.wind.wind_files or DEFAULT_WIND)]
        self.wind_dt = float(config.wind.wind_dt)
        self.tracks = [record_track(r, self.wind_dt) for r in self.records]  # once per file: resets reuse them
        self.randomisation = config.randomisation
        self.weights = config.reward
        self.limits = config.limits
        self.dt = 1.0 / float(spec.decision_hz)
        self.substeps = spec.steps_per_decision
        self.h = self.dt / self.substeps
        self.integrator = spec.integrator
        preview = config.preview
        self._preview = np.arange(1, preview.points + 1) * (preview.seconds / max(preview.points, 1))
        self._scales = np.array([s for _, s in BASE_OBSERVATION])
        self.observation_names = ([n for n, _ in BASE_OBSERVATION] + [f"{c.name}_position" for c in self.channels]
                                  + [f"wind_ahead_{tau:.3g}s" for tau in self._preview])
        n_obs = len(self.observation_names)
        self.observation_space = spaces.Box(-OBS_LIMIT, OBS_LIMIT, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.channels),), np.float32)
        self._ref = self.trim.aux[[K.A_NZ, K.A_ALPHA_T, K.A_VA]]
        self._window = None
        self._chart: LiveChart | None = None
        self.history: dict[str, list[float]] = {}
        self._buffers: EnvBuffers | None = None  # built at the first reset
        self._action_shape = self.action_space.shape
        self._step_arguments: tuple = ()

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        buf = self._buffers = self._buffers or EnvBuffers(self, 1)
        self.scenario, self.wind, self._n_steps = self.draw_wind(self.np_random, options)
        buf.set_wind(0, self.wind, self._n_steps)
        self._step_arguments = (0, 1, 0, *buf.arguments())
        if not self.compiled:  # a plant stepped outside the compiled step (JSBSim): it gives the start state and aux
            x = in_steady_wind(self.trim.state, float(self.wind.at(0.0)))
            buf.st[0, S_X:S_X + K.N_AUG] = x
            buf.st[0, S_AUX:S_AUX + K.N_AUX] = self.plant.evaluate(0.0, x, self.trim.command, self.wind,
                                                                   damping=True)[1]
        buf.start(np.ones(1, dtype=bool), self.compiled)
        self.history = {k: [] for k in ("time_s", "wind_up_mps", "nz_g", "altitude_ft", "elevator_deg")}
        self._chart = None
        self._record()
        if self.render_mode == "human":
            self.render()
        return buf.obs[0].copy(), dict(zip(INFO_KEYS, buf.out[0, O_INFO:].tolist(), strict=True))

    def step(self, action):
        buf = self._buffers
        well_formed = type(action) is np.ndarray and action.shape == self._action_shape  # skips np.shape
        if not well_formed and np.shape(action) != self._action_shape:
            raise ValueError(f"action must have shape {self._action_shape}, got {np.shape(action)}")
        buf.actions[0] = action
        if self.compiled:
            step_rows(*self._step_arguments)
        else:
            self._step_outside(buf)
        values = buf.out[0].tolist()
        code = int(values[O_CODE])
        if code < 0:
            raise ValueError(f"action {np.asarray(action).tolist()} has a NaN or infinite entry")
        info = dict(zip(INFO_KEYS, values[O_INFO:], strict=False))  # lengths fixed by N_OUT; a check costs 0.8 µs
        if code:
            x = buf.st[0]
            info["reason"] = reason_message(code, info["nz"], info["alpha_total"], float(x[S_X + s6.PHI]),
                                            info["altitude_m"] - float(x[S_ALT0]), self.limits)
        self._record()
        if self.render_mode == "human":
            self.render()
        return buf.obs[0].copy(), values[O_REWARD], code != 0, bool(values[O_TRUNCATED]), info

    def _step_outside(self, buf: EnvBuffers) -> None:
        """A step of a plant that is not compiled (JSBSim): the compiled commands, the plant's own thrust and
        time stepping, then the compiled observation, reward and termination."""
        buf.out[0, O_CODE] = 0.0
        buf.rows(0, 1, 1)
        row = buf.st[0]
        if row[S_SKIP] != 0.0 or int(buf.out[0, O_CODE]) < 0:
            return
        cmd = row[S_CMD:S_CMD + K.N_ACT].copy()
        aux = row[S_AUX:S_AUX + K.N_AUX]
        cmd[K.CMD_THRUST] = self.plant.thrust(float(row[S_THROTTLE]), float(aux[K.A_MACH]), float(aux[K.A_RHO]))
        row[S_CMD:S_CMD + K.N_ACT] = cmd
        t = float(row[S_K]) * self.dt
        ok = True
        try:
            with np.errstate(all="ignore"):
                x = self.plant.advance(t, row[S_X:S_X + K.N_AUG].copy(), cmd, self.wind, self.h, self.substeps,
                                       (float(aux[K.A_LAM_A]), float(aux[K.A_LAM_B])))
                ok = bool(np.isfinite(x).all())
                if ok:
                    aux_new = self.plant.evaluate(t + self.dt, x, cmd, self.wind, damping=True)[1]
                    ok = bool(np.isfinite(aux_new).all())
        except ArithmeticError:
            ok = False
        if ok:
            row[S_X:S_X + K.N_AUG], row[S_AUX:S_AUX + K.N_AUX] = x, aux_new
        row[S_OK] = float(ok)
        buf.rows(0, 1, 2)

    # state of the current episode (views of the compiled step's buffer)
    @property
    def x(self) -> np.ndarray:
        """The augmented state (17,) (:data:`turbenv.envs.plant.STATE_NAMES`)."""
        return self._buffers.st[0, S_X:S_X + K.N_AUG]

    @property
    def aux(self) -> np.ndarray:
        """The aux outputs (15,) (:data:`turbenv.envs.kernel.AUX_NAMES`)."""
        return self._buffers.st[0, S_AUX:S_AUX + K.N_AUX]

    @property
    def cmd(self) -> np.ndarray:
        """The actuator commands held over the last step (thrust as its target, N)."""
        return self._buffers.st[0, S_CMD:S_CMD + K.N_ACT]

    @property
    def flight(self) -> Flight:
        """The current state and aux by name (:class:`turbenv.envs.flight.Flight`)."""
        return Flight(self.x, self.aux)

    @property
    def _k(self) -> int:
        return int(self._buffers.st[0, S_K])

    @property
    def t(self) -> float:
        """Episode time, s."""
        return self._k * self.dt

    @property
    def altitude0(self) -> float:
        return float(self._buffers.st[0, S_ALT0])

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode (pass render_mode='rgb_array' or 'human')")
            return None
        from turbenv.envs.render import HumanWindow  # deferred: matplotlib only when rendering

        if self._chart is None:
            self._chart = self._new_chart()
        rgb = self._chart.frame(self.history, f"t = {self.t:.1f} s")
        if self.render_mode == "rgb_array":
            return rgb
        if self._window is None:
            self._window = HumanWindow()
        self._window.show(rgb, self.metadata["render_fps"])
        return None

    def _new_chart(self) -> LiveChart:
        """The episode's strip chart, its axes spanning the episode and the ranges the limits allow."""
        from turbenv.envs.render import LiveChart  # deferred: matplotlib only when rendering

        duration = self._n_steps * self.dt
        wind = np.abs(self.wind.at(np.linspace(0.0, duration, 401)))
        w = 1.1 * float(wind.max()) + 0.5
        alt0_ft, loss = self.altitude0 / FT, self.limits.altitude_loss_ft
        elevator = next((c for c in self.channels if c.name == "elevator"), None)
        span = np.degrees(elevator.half_range if elevator is not None else 5 * RAD_PER_DEG) * 1.1
        de = np.degrees(self.trim.elevator)
        limits = {"wind_up_mps": (-w, w), "nz_g": (self.limits.nz_min, self.limits.nz_max),
                  "altitude_ft": (alt0_ft - loss, alt0_ft + loss), "elevator_deg": (de - span, de + span)}
        return LiveChart(duration, limits)

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None
        if not self.compiled:  # a plant of its own (JSBSim's FDM)
            self.plant.close()

    # ------------------------------------------------------------------ shared with the batched env
    def draw_wind(self, rng: np.random.Generator, options: dict[str, Any] | None
                  ) -> tuple[ScenarioSpec, WindTrack, int]:
        """A new episode drawn from ``rng``: its scenario, wind track (a view of the record's track unless
        turbulence or gusts are added) and number of steps."""
        spec = resolve_spec(options, self.randomisation, rng, [r.duration_s for r in self.records])
        wind = compose_wind(self.records[spec.file_index], spec, self.wind_dt, self.trim.airspeed,
                            self.trim.altitude, rng, self.tracks[spec.file_index])
        return spec, wind, max(int(math.floor(wind.duration_s / self.dt + 1e-9)), 1)

    # ------------------------------------------------------------------ helpers
    def _record(self) -> None:
        if self.render_mode is None:
            return
        h = self.history
        h["time_s"].append(self.t)
        h["wind_up_mps"].append(float(self.aux[K.A_WIND]))
        h["nz_g"].append(float(self.aux[K.A_NZ]))
        h["altitude_ft"].append(float(-self.x[s6.ZE] / FT))
        h["elevator_deg"].append(float(np.degrees(self.x[K.ELEV])))
