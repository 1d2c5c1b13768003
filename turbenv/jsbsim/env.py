"""``turbenv/TurbulencePlunge-JSBSim-v0``: the plunge env with JSBSim's 737 as the plant (sim-to-sim evaluation)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from turbenv.envs import kernel as K
from turbenv.envs.config import EnvConfig
from turbenv.envs.plant import AircraftPlant
from turbenv.envs.plunge import TurbulencePlungeEnv
from turbenv.envs.trim import TrimPoint
from turbenv.jsbsim.env_plant import JsbsimEnvPlant, frames_per_step

UNSUPPORTED_CHANNELS = {"dlc": "the JSBSim 737 has no direct-lift control surface"}


class TurbulencePlungeJSBSimEnv(TurbulencePlungeEnv):
    """Plunge mitigation flown by JSBSim's Boeing 737 through the same replayed vertical-wind record.

    ## Description
    The independent-truth twin of ``turbenv/TurbulencePlunge-v0`` (:class:`~turbenv.envs.plunge.TurbulencePlungeEnv`):
    the same arguments, observation and action spaces, reward, termination, truncation, reset options and
    ``info`` keys, produced by the native env's own ``reset``, ``step``, observation and info code, with the
    fuzzy-model plant swapped for JSBSim's bundled 737 (:class:`turbenv.jsbsim.env_plant.JsbsimEnvPlant`, a
    6-DOF table model on a round rotating Earth, 120 Hz frames). A policy trained on the FDR-derived model is
    evaluated here against the aircraft the shipped flight was simulated with.

    It is the native env class composed with another plant (:class:`JsbsimPlantFactory`): the env builds the
    fuzzy model's plant and trim first (:attr:`model_plant`, :attr:`model_trim`), and that trim fixes the flight
    condition. JSBSim is trimmed
    straight and level in still air at the same altitude and Mach (the fuzzy model's ``metadata["trim"]``, the
    recorded flight's quasi-steady start; for the default files also the wind record's ``tas_mps`` and
    ``alt_ft_model`` at its start within 0.5 m/s and 2 ft), heading ``heading_deg``, gear, flaps and spoilers
    retracted, then restarted in the wind met at the episode's start with the same air-relative state (ground
    velocity = air velocity + wind): no start-up transient, as in the native env.

    The wind is the native env's episode track (:func:`turbenv.envs.scenario.compose_wind`: the record,
    randomisation, turbulence and gusts, the same draws from ``np_random``), set as JSBSim's
    ``atmosphere/wind-down-fps`` = -w_up before every 1/120 s frame at the instant that frame ends on; no
    horizontal wind. The recorded wind is replayed identically; added turbulence and gusts, frozen fields carried
    past at the trim airspeed, are stretched by JSBSim's 0.02 % higher true airspeed at the same Mach (≤ 0.01 m/s
    apart). A decision step holds the action over ``120 / decision_hz`` frames (15 at 8 Hz).

    ## Action Space
    As the native env's, scaled around JSBSim's trim (:mod:`turbenv.envs.channels`): elevator δe_trim ±
    ``elevator_range_deg`` (+ = trailing edge down), aileron ± ``aileron_range_deg`` (needs ``lateral=True``),
    throttle trim ± ``throttle_range`` clipped to [0, 1], spoiler -1 retracted to +1 fully out (the 737's flight
    spoilers, ``fcs/speedbrake-cmd-norm``). ``dlc`` is refused: the 737 has no such surface. JSBSim's own
    actuator dynamics stay: the 737's FCS moves elevator and aileron instantly (no lag, no rate limit; native:
    0.05 s lag, 40°/s), clipped at ±17.2° and ±20.1°; the flight spoilers travel fully in 0.6 s and multiply the
    lift by 0.85 from 10 % out on (native: ΔC_L = -0.20 at full); the engines follow JSBSim's turbine spool-up
    (native: a 1.5 s thrust lag). The rudder stays at its trim command with the model's yaw damper.

    ## Observation Space, Rewards, Episode End
    As the native env's (its docstring), from JSBSim's state (:mod:`turbenv.jsbsim.env_plant` maps it):
    n_z is the body-axis specific force of the current frame over g0 (0.9926 at the trim: gravity at altitude and
    the Earth's rotation; Δn_z is relative to the trim's own), α_total JSBSim's ``aero/alpha-rad``, α_m the
    angle of the ground-relative velocity, altitude the geometric height. Actuator positions and the throttle
    channel's thrust are JSBSim's. Truncated at the end of the record; ``gymnasium.make`` adds 960 steps.

    ## Arguments
    Those of the native env (a :class:`~turbenv.envs.config.EnvConfig` and keyword overrides). ``model`` and
    ``plant_config`` define the fuzzy plant whose trim condition is used; ``substeps`` and
    ``integrator`` set only that plant's integration (JSBSim's frames are fixed); ``lateral`` only enables the
    aileron channel (JSBSim always flies 6-DOF: its full trim banks -0.13° (observation 7 starts at -0.004, not
    0), and in a vertical wind the bank stays within 0.03° of that through the default record, stick fixed);
    ``decision_hz`` must divide 120. Added: ``heading_deg`` (90: the shipped flight's).

    ## Version History
    * v0: initial version (jsbsim 1.3.3).
    """

    def __init__(self, config: EnvConfig | None = None, render_mode: str | None = None, *,
                 heading_deg: float = 90.0, **kwargs: Any) -> None:
        super().__init__(config, render_mode, plant_factory=JsbsimPlantFactory(float(heading_deg)), **kwargs)
        self.frames_per_step = frames_per_step(self.config.plant.decision_hz)


@dataclass(frozen=True)
class JsbsimPlantFactory:
    """The plunge env's :data:`~turbenv.envs.plunge.PlantFactory` of JSBSim's 737: trimmed at the fuzzy model's
    altitude and Mach, heading ``heading_deg``; refuses the channels the 737 does not have."""

    heading_deg: float = 90.0

    def __call__(self, model_plant: AircraftPlant, model_trim: TrimPoint, config: EnvConfig
                 ) -> tuple[JsbsimEnvPlant, TrimPoint]:
        refused = [f"{c!r} ({UNSUPPORTED_CHANNELS[c]})" for c in config.controls.controls if c in UNSUPPORTED_CHANNELS]
        if refused:
            raise ValueError(f"channel {', '.join(refused)} is not available in the JSBSim env")
        frames_per_step(config.plant.decision_hz)  # ValueError unless the decision rate divides JSBSim's frame rate
        try:
            plant = JsbsimEnvPlant(model_trim.altitude, float(model_trim.aux[K.A_MACH]), self.heading_deg)
        except ModuleNotFoundError as exc:
            raise ModuleNotFoundError(f"{exc}: the JSBSim env needs the jsbsim extra "
                                      "(pip install 'turbenv[jsbsim]')") from exc
        return plant, plant.trim
