"""``turbenv/TurbulencePlunge-v0``: keep a transport aircraft steady through a replayed turbulence encounter."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.envs import kernel as K
from turbenv.envs.channels import make_channels
from turbenv.envs.plant import AircraftPlant, PlantConfig
from turbenv.envs.reward import FT, Limits, RewardWeights, step_cost, termination_reason, with_overrides
from turbenv.envs.scenario import (
    Randomisation,
    ScenarioSpec,
    WindTrack,
    compose_wind,
    read_wind_csv,
    resolve_spec,
    wind_file_list,
)
from turbenv.envs.trim import elevator_power, in_steady_wind, trim_level

DEG = math.pi / 180.0
#: (name, scale) of the fixed part of the observation: the value divided by the scale
BASE_OBSERVATION: tuple[tuple[str, float], ...] = (
    ("delta_nz_g", 1.0), ("alpha_total_dev", 5 * DEG), ("alpha_m_dev", 5 * DEG), ("q", 5 * DEG),
    ("theta_dev", 5 * DEG), ("altitude_dev", 100 * FT), ("airspeed_dev", 10.0), ("phi", 30 * DEG),
    ("p", 10 * DEG), ("r", 5 * DEG),
)
_OBSERVED = np.array([K.N_AUG + K.A_NZ, K.N_AUG + K.A_ALPHA_T, 1, 4, 6, 11, K.N_AUG + K.A_VA, 7, 3, 5])
"""Where the fixed part of the observation reads ``concatenate([x, aux])`` (the altitude with sign -1)."""
_ALTITUDE_ENTRY = 5
_SIGNS = np.where(np.arange(len(BASE_OBSERVATION)) == _ALTITUDE_ENTRY, -1.0, 1.0)
PREVIEW_SCALE = 10.0
OBS_LIMIT = 100.0
"""Observations are clipped to ±OBS_LIMIT (scaled units: e.g. 10,000 ft of altitude deviation)."""


class TurbulencePlungeEnv(gym.Env):
    """Plunge mitigation: fly a trimmed transport through a replayed vertical-wind record.

    ## Description
    A twin-jet transport cruises trimmed at the condition of a recorded turbulence encounter (airspeed,
    altitude and mass of the record's quasi-steady start) while the vertical wind that
    ``turbenv estimate`` recovered from the flight-data recorder is replayed along time. The aircraft is the
    six fuzzy-logic aerodynamic models identified from that record, with thrust, first-order actuators with
    rate limits, and the 6-DOF equations of Lan's paper (:mod:`turbenv.envs.kernel`), integrated by the
    integrating-factor RK4 in its self-reference form. The agent moves the elevator (and optionally direct lift,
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
    ``model`` (fuzzy-model file or FuzzyAerodynamics; default the shipped flight's), ``wind_files`` (a
    wind-estimate CSV, a list of them, or a folder), ``controls``, ``decision_hz`` (8), ``substeps`` (5:
    integration at 40 Hz), ``elevator_range_deg``, ``aileron_range_deg``, ``throttle_range``, ``preview_s``,
    ``preview_points``, ``randomize``, ``scale_range``, ``flip_probability``, ``min_episode_s``,
    ``add_turbulence``, ``turbulence_severity``, ``add_gusts``, ``wind_dt`` (0.0125 s: the spacing of the wind
    samples the plant's cubic wind track passes through, independent of the integration step),
    ``reward_weights``, ``limits`` (mappings of overrides), ``lateral`` (False: symmetric flight, the
    lateral models unused), ``plant_config``, ``render_mode``.

    ``info`` holds ``time_s``, ``nz`` (g), ``altitude_m``, ``wind_up`` (m/s), ``alpha_total``, ``alpha_m``,
    ``theta`` (rad), ``airspeed`` (m/s), ``surfaces`` (all five actuator positions: elevator and aileron in rad,
    dlc, spoiler, thrust in N) and, on termination, ``reason``.

    ## Version History
    * v0: initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 8}

    def __init__(
        self,
        model: str | Path | FuzzyAerodynamics | None = None,
        wind_files: str | Path | Sequence[str | Path] | None = None,
        controls: Sequence[str] = ("elevator",),
        decision_hz: float = 8.0,
        substeps: int = 5,
        elevator_range_deg: float = 5.0,
        aileron_range_deg: float = 10.0,
        throttle_range: float = 0.3,
        preview_s: float = 0.0,
        preview_points: int = 0,
        randomize: bool = True,
        scale_range: tuple[float, float] = (0.75, 1.25),
        flip_probability: float = 0.5,
        min_episode_s: float = 30.0,
        add_turbulence: str | None = None,
        turbulence_severity: str | float = "moderate",
        add_gusts: int = 0,
        wind_dt: float = 0.0125,
        reward_weights: Mapping[str, float] | None = None,
        limits: Mapping[str, float] | None = None,
        lateral: bool = False,
        plant_config: PlantConfig | None = None,
        render_mode: str | None = None,
    ) -> None:
        from turbenv.paths import DEFAULT_MODEL, DEFAULT_WIND

        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        if not (decision_hz > 0 and int(substeps) == substeps and substeps >= 1):
            raise ValueError("decision_hz must be positive and substeps an integer >= 1")
        if preview_points < 0 or (preview_points > 0 and not preview_s > 0):
            raise ValueError("preview_points must be >= 0, and preview_s > 0 when there are preview points")
        if "aileron" in controls and not lateral:
            raise ValueError("the aileron channel needs lateral=True (the lateral-directional models)")
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": float(decision_hz)}
        aero = model if isinstance(model, FuzzyAerodynamics) else FuzzyAerodynamics.load(model or DEFAULT_MODEL)
        self.plant = AircraftPlant(aero, replace(plant_config or PlantConfig(), lateral=bool(lateral)))
        self.trim = trim_level(self.plant)
        power = elevator_power(self.plant, self.trim.state, self.trim.command)
        if not power < 0.0:
            raise ValueError(f"the model's elevator pitches the wrong way or not at all (dq̇/dδe = {power:+.3g} 1/s² "
                             "at trim; trailing edge down must pitch the nose down): were its models fitted on a "
                             "record whose elevator hardly moved? (`turbenv fit-aero --jackknife` says whether the "
                             "record identifies C_mδe)")
        self.channels = make_channels(controls, self.trim.elevator, self.trim.throttle, elevator_range_deg,
                                      aileron_range_deg, throttle_range)
        self.records = [read_wind_csv(p) for p in wind_file_list(wind_files or DEFAULT_WIND)]
        self.randomisation = Randomisation(bool(randomize), tuple(scale_range), float(flip_probability),
                                           float(min_episode_s), add_turbulence, turbulence_severity, int(add_gusts))
        self.weights = with_overrides(RewardWeights(), reward_weights, "reward weight(s)")
        self.limits = with_overrides(Limits(), limits, "limit(s)")
        self.dt = 1.0 / float(decision_hz)
        self.substeps = int(substeps)
        self.h = self.dt / self.substeps
        if not wind_dt > 0:
            raise ValueError(f"wind_dt must be positive, got {wind_dt}")
        self.wind_dt = float(wind_dt)
        self._preview = np.arange(1, preview_points + 1) * (preview_s / max(preview_points, 1))
        self._scales = np.array([s for _, s in BASE_OBSERVATION])
        self.observation_names = ([n for n, _ in BASE_OBSERVATION] + [f"{c.name}_position" for c in self.channels]
                                  + [f"wind_ahead_{tau:.3g}s" for tau in self._preview])
        n_obs = len(self.observation_names)
        self.observation_space = spaces.Box(-OBS_LIMIT, OBS_LIMIT, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self.channels),), np.float32)
        self._ref = self.trim.aux[[K.A_NZ, K.A_ALPHA_T, K.A_VA]]
        self._window = None
        self.history: dict[str, list[float]] = {}

    # ------------------------------------------------------------------ gymnasium API
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.scenario, self.wind, self._n_steps, self.x = self.draw_episode(self.np_random, options)
        self.cmd = self.trim.command.copy()
        self._throttle = self.trim.throttle
        self.t, self._k = 0.0, 0
        self._previous = np.zeros(len(self.channels))
        _, self.aux = self.plant.evaluate(0.0, self.x, self.cmd, self.wind, damping=True)
        self.altitude0 = -self.x[11]
        self._obs = self._observation()
        self.history = {k: [] for k in ("time_s", "wind_up_mps", "nz_g", "altitude_ft", "elevator_deg")}
        self._record()
        if self.render_mode == "human":
            self.render()
        return self._obs.copy(), self._info(None)

    def step(self, action):
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (len(self.channels),):
            raise ValueError(f"action must have shape ({len(self.channels)},), got {np.shape(action)}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action {np.asarray(action).tolist()} has a NaN or infinite entry")
        a = np.minimum(np.maximum(a, -1.0), 1.0)  # = np.clip for finite a, at a fraction of its call cost
        cmd = self.cmd
        for ch, ai in zip(self.channels, a, strict=True):
            if ch.name == "throttle":
                self._throttle = ch.command(ai)
            else:
                cmd[ch.command_index] = ch.command(ai)
        cmd[K.CMD_THRUST] = self.plant.thrust(self._throttle, self.aux[K.A_MACH], self.aux[K.A_RHO])  # lapse follows
        reason = None
        try:
            with np.errstate(all="ignore"):
                x = self.plant.advance(self.t, self.x, cmd, self.wind, self.h, self.substeps,
                                       (self.aux[K.A_LAM_A], self.aux[K.A_LAM_B]))
                finite = bool(np.isfinite(x).all())
                if finite:
                    _, aux = self.plant.evaluate(self.t + self.dt, x, cmd, self.wind, damping=True)
                    finite = bool(np.isfinite(aux).all())
        except ArithmeticError:
            finite = False
        self._k += 1
        self.t = self._k * self.dt
        if finite:
            self.x, self.aux = x, aux
            self._obs = self._observation()
            dh = -x[11] - self.altitude0
            reason = termination_reason(aux[K.A_NZ], aux[K.A_ALPHA_T], x[7], dh, self.limits)
            reward = -step_cost(aux[K.A_NZ] - self._ref[0], dh, x[6] - self.trim.state[6], x[7], a,
                                self._previous, self.weights)
        else:
            reason = "non-finite state"
        terminated = reason is not None
        if terminated:
            reward = -self.weights.termination
        self._previous = a
        self._record()
        if self.render_mode == "human":
            self.render()
        truncated = not terminated and self._k >= self._n_steps
        return self._obs.copy(), float(reward), terminated, truncated, self._info(reason)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode (pass render_mode='rgb_array' or 'human')")
            return None
        from turbenv.envs.render import HumanWindow, strip_chart, to_rgb

        rgb = to_rgb(strip_chart(self.history, title=f"t = {self.t:.1f} s"))
        if self.render_mode == "rgb_array":
            return rgb
        if self._window is None:
            self._window = HumanWindow()
        self._window.show(rgb, self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
            self._window = None

    # ------------------------------------------------------------------ shared with the batched env
    def draw_episode(self, rng: np.random.Generator, options: dict[str, Any] | None
                     ) -> tuple[ScenarioSpec, WindTrack, int, np.ndarray]:
        """A new episode drawn from ``rng``: its scenario, wind track, number of steps and start state."""
        spec = resolve_spec(options, self.randomisation, rng, [r.duration_s for r in self.records])
        wind = compose_wind(self.records[spec.file_index], spec, self.wind_dt, self.trim.airspeed,
                            self.trim.altitude, rng)
        n_steps = max(int(math.floor(wind.duration_s / self.dt + 1e-9)), 1)
        return spec, wind, n_steps, in_steady_wind(self.trim.state, float(wind.at(0.0)))

    def observe(self, x: np.ndarray, aux: np.ndarray, altitude0: np.ndarray | float,
                ahead: np.ndarray) -> np.ndarray:
        """The observation(s) of states ``x`` (17,) or (N, 17) with ``aux`` (15,) or (N, 15), start altitudes
        ``altitude0`` and the vertical wind ahead ``ahead`` (preview_points,) or (N, preview_points), m/s."""
        ref, trim = self._ref, self.trim.state  # the trim's (a subclass may fly another plant's trim)
        deviation = np.concatenate([x, aux], axis=-1)[..., _OBSERVED] * _SIGNS - np.array(
            (ref[0], ref[1], trim[1], 0.0, trim[6], 0.0, ref[2], 0.0, 0.0, 0.0))
        deviation[..., _ALTITUDE_ENTRY] -= altitude0
        positions = [ch.position(x.T, trim[K.THRUST]) for ch in self.channels]
        obs = np.concatenate([deviation / self._scales, np.stack(positions, axis=-1), ahead / PREVIEW_SCALE], axis=-1)
        return np.minimum(np.maximum(obs, -OBS_LIMIT), OBS_LIMIT).astype(np.float32)

    @staticmethod
    def info_values(x: np.ndarray, aux: np.ndarray) -> dict[str, Any]:
        """The flight entries of ``info`` for states ``x`` (..., 17) and ``aux`` (..., 15), as arrays."""
        return {"nz": aux[..., K.A_NZ], "altitude_m": -x[..., 11], "wind_up": aux[..., K.A_WIND],
                "alpha_total": aux[..., K.A_ALPHA_T], "alpha_m": x[..., 1], "theta": x[..., 6],
                "airspeed": aux[..., K.A_VA],
                "surfaces": {name: x[..., K.ELEV + i] for i, name in enumerate(K.ACTUATOR_NAMES)}}

    # ------------------------------------------------------------------ helpers
    def _observation(self) -> np.ndarray:
        ahead = (K.wind_ahead(self.t, self._preview, self.wind.table, self.wind.t0, self.wind.dt)
                 if self._preview.size else self._preview)
        return self.observe(self.x, self.aux, self.altitude0, ahead)

    def _info(self, reason: str | None) -> dict[str, Any]:
        values = self.info_values(self.x, self.aux)
        info: dict[str, Any] = {"time_s": self.t}
        info.update((k, float(v)) for k, v in values.items() if k != "surfaces")
        info["surfaces"] = {k: float(v) for k, v in values["surfaces"].items()}
        if reason is not None:
            info["reason"] = reason
        return info

    def _record(self) -> None:
        if self.render_mode is None:
            return
        h = self.history
        h["time_s"].append(self.t)
        h["wind_up_mps"].append(float(self.aux[K.A_WIND]))
        h["nz_g"].append(float(self.aux[K.A_NZ]))
        h["altitude_ft"].append(float(-self.x[11] / FT))
        h["elevator_deg"].append(float(np.degrees(self.x[K.ELEV])))
