"""The JSBSim 737 behind the interface of the env's fuzzy-model plant, so that the native env's reset and step
run unchanged on it.

:class:`JsbsimEnvPlant` wraps :class:`turbenv.jsbsim.plant.JsbsimPlant` (trim, wind, controls, state; its
conventions are verified in that module) and offers the three calls :class:`turbenv.envs.plunge.TurbulencePlungeEnv`
makes of its plant, in the same units and state layout (:mod:`turbenv.envs.kernel`):

``evaluate(t, x, cmd, wind)``
    ``(None, aux)``: the aux vector (:data:`~turbenv.envs.kernel.AUX_NAMES`) of the FDM's current state. JSBSim
    integrates its own state, so ``x`` must be the state this plant last returned, or the plant's trim carried
    by the wind at ``t`` (what the env's reset passes, :func:`turbenv.envs.trim.in_steady_wind`): that one
    *starts* the FDM, a fresh one trimmed in still air and restarted in that wind (:meth:`JsbsimPlant.trim`).
    No state derivative is returned (the env does not use it).
``advance(t, x, cmd, wind, h, substeps, lam)``
    Holds the commands and runs ``h * substeps`` seconds of JSBSim frames (1/120 s), the vertical wind set
    before every frame to ``wind.at`` the instant that frame ends on; returns the new augmented state. ``lam``
    (the fuzzy plant's integrating factor) does not apply.
``thrust(throttle, mach, rho)``
    The throttle itself: JSBSim's engine model lapses the thrust with Mach and density on its own, so the
    "thrust target" entry of the command vector carries the throttle (0..1).

State mapping: V, α_m, β_m from the ground-relative body velocity; p, q, r, θ, φ, ψ as JSBSim's; x_e, y_e the
north and east distance from the (re)start; z_e = -geometric altitude; elevator and aileron positions in the FDR
contract's signs; dlc 0 (the 737 has none); spoiler = ``fcs/speedbrake-pos-norm`` (the flight spoilers); thrust
= propulsive force along body x, N. Aux: V_a, α_t, β_t, q̄, Mach, ρ, α̇, β̇ from JSBSim's air data, load factors
from the specific force of the current frame (:meth:`JsbsimPlant.state`), the wind applied and its rate from
the track, λ_α = λ_β = 0.

Commands (contract signs): elevator and aileron in rad (JSBSim's 737 FCS moves them instantly, no lag or rate
limit, clipped at ±0.30 and ±0.35 rad), spoiler 0..1 to ``fcs/speedbrake-cmd-norm`` (the 737's flight
spoilers: full travel in 0.6 s; lift × 0.85 from 10 % out, C_D + 0.02 at full), throttle to every engine
(JSBSim's turbine spool dynamics). The rudder stays at its trim command, the model's yaw damper active.
"""

from __future__ import annotations

import numpy as np

from turbenv.dynamics import state as s6
from turbenv.dynamics.eom import G0
from turbenv.dynamics.frames import angles_from_velocity
from turbenv.envs import kernel as K
from turbenv.envs.scenario import WindTrack
from turbenv.envs.trim import TrimPoint, in_steady_wind
from turbenv.jsbsim.plant import JsbsimPlant
from turbenv.jsbsim.state import FT, JsbsimTrim, PlantState

FRAME_HZ = 120.0
"""JSBSim's frame rate (the rate the shipped flight was simulated at)."""
SLUG_FT3 = 515.3788184
"""kg/m³ per slug/ft³."""
SPOILER_COMMAND, SPOILER_POSITION = "fcs/speedbrake-cmd-norm", "fcs/speedbrake-pos-norm"


def frames_per_step(decision_hz: float) -> int:
    """JSBSim frames in one decision step; raises ValueError unless ``FRAME_HZ / decision_hz`` is a whole number."""
    ratio = FRAME_HZ / float(decision_hz)
    frames = round(ratio)
    if frames < 1 or abs(ratio - frames) > 1e-9:
        raise ValueError(f"decision_hz must divide JSBSim's {FRAME_HZ:g} Hz frame rate, got {decision_hz}")
    return int(frames)


class JsbsimEnvPlant:
    """The JSBSim 737 at one flight condition, with the interface of :class:`turbenv.envs.plant.AircraftPlant`
    the env uses (module text).

    Parameters
    ----------
    altitude_m, mach, heading_deg
        Trim condition: geometric altitude, Mach, true heading (straight, level, still air).

    Attributes
    ----------
    trim
        The still-air trim as a :class:`turbenv.envs.trim.TrimPoint` (state and aux in the kernel's layout;
        ``command`` with the throttle as its last entry; ``residual`` the largest of |V̇|/g, |α̇|, |q̇| JSBSim
        reports there).
    jsbsim_trim
        JSBSim's own :class:`turbenv.jsbsim.state.JsbsimTrim` (incl. rudder).
    """

    def __init__(self, altitude_m: float, mach: float, heading_deg: float = 90.0) -> None:
        self.condition = (float(altitude_m) / FT, float(mach), float(heading_deg))
        self.frame_dt = 1.0 / FRAME_HZ
        self.jsb: JsbsimPlant | None = None
        self._x: np.ndarray | None = None
        self._aux: np.ndarray | None = None
        self.jsbsim_trim = self._start(0.0)
        x, aux = self._snapshot(0.0, WindTrack.still())
        jt = self.jsbsim_trim
        command = np.array([jt.elevator_rad, jt.aileron_rad, 0.0, 0.0, jt.throttle])
        jsb = self._fdm()
        uvw = np.array([jsb[f"velocities/{c}-fps"] for c in "uvw"])
        uvw_dot = np.array([jsb[f"accelerations/{c}dot-ft_sec2"] for c in "uvw"])
        residual = max(abs(float(uvw @ uvw_dot)) / float(np.linalg.norm(uvw)) * FT / G0,
                       abs(jsb["aero/alphadot-rad_sec"]), abs(jsb["accelerations/qdot-rad_sec2"]))
        self.trim = TrimPoint(x, command, jt.throttle, float(aux[K.A_VA]), float(-x[s6.ZE]), aux, residual)

    # ------------------------------------------------------------------ the env's plant interface
    def evaluate(self, t: float, x: np.ndarray, cmd: np.ndarray, wind: WindTrack,
                 damping: bool = False) -> tuple[None, np.ndarray]:
        """``(None, aux)`` of the FDM's state (``x`` must be it, or the trim in the wind at ``t``: a start)."""
        if not self._is_current(x):
            w = float(wind.at(t))
            if not np.array_equal(x, in_steady_wind(self.trim.state, w)):
                raise ValueError("the JSBSim plant continues from the state it last returned, or starts from its "
                                 "trim carried by the wind at t; got another state")
            self._start(w)
            self._command(cmd)
            self._x, self._aux = x, self._snapshot(t, wind)[1]
        return None, self._aux.copy()

    def advance(self, t: float, x: np.ndarray, cmd: np.ndarray, wind: WindTrack, h: float, substeps: int,
                lam: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
        """Run ``h * substeps`` s of frames from the FDM's state (``x``) with ``cmd`` held; the new state."""
        if not self._is_current(x):
            raise ValueError("the JSBSim plant continues from the state it last returned; reset the env")
        span = h * substeps
        n = round(span / self.frame_dt)
        if n < 1 or abs(n * self.frame_dt - span) > 1e-9:
            raise ValueError(f"a step of {span} s is not a whole number of JSBSim frames of {self.frame_dt} s")
        self._command(cmd)
        jsb = self._fdm()
        for up in wind.at(t + self.frame_dt * np.arange(1, n + 1)).tolist():
            jsb.set_wind(0.0, 0.0, up)
            jsb.step()
        self._x, self._aux = self._snapshot(t + n * self.frame_dt, wind)
        return self._x

    def thrust(self, throttle: float, mach: float, rho: float) -> float:
        """The command JSBSim's engines take: the throttle itself (module text)."""
        return float(throttle)

    def close(self) -> None:
        """Drop the FDM."""
        self.jsb = None

    # ------------------------------------------------------------------ internals
    def _fdm(self) -> JsbsimPlant:
        if self.jsb is None:
            raise RuntimeError("the JSBSim plant has no FDM (closed, or never started)")
        return self.jsb

    def _is_current(self, x: np.ndarray) -> bool:
        return self._x is not None and (x is self._x or np.array_equal(x, self._x))

    def _start(self, wind_up: float) -> JsbsimTrim:
        """A fresh FDM trimmed in still air and restarted in ``wind_up`` (a fresh one: no state carries over)."""
        jsb = JsbsimPlant(1.0 / FRAME_HZ)
        try:
            altitude_ft, mach, heading = self.condition
            point = jsb.trim(altitude_ft, mach, heading, wind_ned_mps=(0.0, 0.0, -wind_up))
        finally:
            jsb.close()  # the loaded FDM no longer needs the aircraft files
        self.jsb = jsb
        return point

    def _command(self, cmd: np.ndarray) -> None:
        jsb = self._fdm()
        jsb.set_controls(elevator_rad=float(cmd[0]), aileron_rad=float(cmd[1]), throttle=float(cmd[K.CMD_THRUST]))
        jsb[SPOILER_COMMAND] = float(cmd[K.SPOILER - K.ELEV])

    def _snapshot(self, t: float, wind: WindTrack) -> tuple[np.ndarray, np.ndarray]:
        """The FDM's state as the kernel's augmented state and aux vector at env time ``t``."""
        jsb = self._fdm()
        s: PlantState = jsb.state()
        x = np.empty(K.N_AUG)
        x[s6.V], x[s6.ALPHA], x[s6.BETA] = angles_from_velocity(np.array(s.uvw_mps))
        x[3:6] = s.pqr_rps
        x[s6.THETA], x[s6.PHI], x[s6.PSI] = s.theta_rad, s.phi_rad, s.psi_rad
        x[s6.XE] = jsb["position/distance-from-start-lat-mt"]
        x[s6.YE] = jsb["position/distance-from-start-lon-mt"]
        x[s6.ZE] = -s.alt_geom_m
        x[K.ELEV:] = s.elevator_rad, s.aileron_rad, 0.0, jsb[SPOILER_POSITION], s.thrust_n
        aux = np.zeros(K.N_AUX)
        aux[[K.A_VA, K.A_ALPHA_T, K.A_BETA_T]] = s.tas_mps, s.alpha_rad, s.beta_rad
        aux[[K.A_NX, K.A_NY, K.A_NZ]] = s.n_g
        aux[[K.A_QBAR, K.A_MACH]] = s.qbar_pa, s.mach
        aux[K.A_RHO] = jsb["atmosphere/rho-slugs_ft3"] * SLUG_FT3
        aux[K.A_ALPHA_DOT] = jsb["aero/alphadot-rad_sec"]
        aux[K.A_BETA_DOT] = jsb["aero/betadot-rad_sec"]
        aux[K.A_WIND] = -s.wind_ned_mps[2]
        aux[K.A_WIND_DOT] = K.wind_sample(float(t), wind.table, wind.t0, wind.dt)[1]
        return x, aux
