"""The env's aircraft plant: fuzzy-model aerodynamics, thrust, actuators, integrated by the Lawson RK4.

The right-hand side is :func:`turbenv.envs.kernel.plant_eval_into` (the equations are in its module docstring).
This module holds the parameters and does the time stepping: the Lawson RK4 of
:func:`turbenv.dynamics.integrators.lawson_rk4_stage` compiled together with the right-hand side
(:func:`plant_advance`, one aircraft, allocation-free apart from its stage buffers; :func:`plant_step` a decision
step, :func:`plant_step_rows` many aircraft in turn), in the self-reference form only (no relaxation toward recorded
data in closed loop), with λ_α and λ_β (Eqs. 21, 26, from the models' derivatives) evaluated at the start
of each call of :meth:`AircraftPlant.advance` and held over its substeps. The controls are held over the call
(zero-order hold). The thrust is a lagged state whose target is a command like the others: the env sets it
every decision step to ``ThrustModel.from_throttle(throttle, M, ρ)`` at the current Mach and density
(:meth:`thrust`).

Augmented state: the 12 states of :mod:`turbenv.dynamics.state`, then elevator (rad, positive trailing edge
down), aileron (rad, positive right aileron trailing edge down), dlc (-1..1, direct-lift flaperons, ΔC_L =
``dlc_cl`` × position), spoiler (0..1, symmetric spoilers, ΔC_L = -``spoiler_cl`` × position) and thrust (N).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from turbenv.aero.aerodynamics import FuzzyAerodynamics
from turbenv.aero.thrust import ThrustModel
from turbenv.atmosphere import isa
from turbenv.dynamics._jit import maybe_njit
from turbenv.dynamics.eom import G0
from turbenv.dynamics.integrators import STAGE_TIMES, lawson_rk4_stage
from turbenv.envs import kernel as K
from turbenv.envs.aeropack import pack_models
from turbenv.envs.scenario import WindTrack

_STAGE_TIMES = np.array(STAGE_TIMES)  # a global array is a compile-time constant to numba


@maybe_njit
def _advance(t: float, x: np.ndarray, cmd: np.ndarray, lam: np.ndarray, h: float, substeps: int, prm: np.ndarray,
             wind: np.ndarray, wind_t0: float, wind_dt: float, wind_gain: float, atm: np.ndarray, floats: np.ndarray,
             ints: np.ndarray, work: np.ndarray, aux: np.ndarray, out: np.ndarray) -> None:
    """:func:`plant_advance` with its stage buffers in ``work``."""
    k, f, start = work[K.WK_STAGES:K.WK_F, :K.N_AUG], work[K.WK_F, :K.N_AUG], work[K.WK_START, :K.N_AUG]
    point, nxt = work[K.WK_POINT, :K.N_AUG], work[K.WK_NEXT, :K.N_AUG]
    point[:] = x
    for j in range(substeps):
        ts = t + j * h
        start[:] = point
        for stage in range(4):
            tt = ts + _STAGE_TIMES[stage] * h if stage else ts
            K.plant_eval_into(tt, point, cmd, prm, wind, wind_t0, wind_dt, wind_gain, atm, floats, ints, False,
                              work, f, aux)
            lawson_rk4_stage(stage, h, lam, start, start, point, f, k, nxt)
            point, nxt = nxt, point
    out[:] = point


@maybe_njit
def plant_advance(t: float, x: np.ndarray, cmd: np.ndarray, lam: np.ndarray, h: float, substeps: int,
                  prm: np.ndarray, wind: np.ndarray, wind_t0: float, wind_dt: float, wind_gain: float,
                  atm: np.ndarray, floats: np.ndarray, ints: np.ndarray, work: np.ndarray, aux: np.ndarray,
                  out: np.ndarray) -> None:
    """The state (17,) of one aircraft after ``substeps`` Lawson-RK4 steps of ``h`` from ``x`` at ``t``, into ``out``.

    Substep k starts at ``t + k h``; the commands ``cmd`` and the linear coefficients ``lam`` (17,) are held over
    the call, in the self reference (the step's starting point is the state: the ODE is unchanged). ``work``
    (:func:`~turbenv.envs.kernel.workspace`) and ``aux`` (15,) are scratch. Raises ZeroDivisionError where
    :func:`turbenv.envs.kernel.plant_eval_into` does. The arrays are handed down borrowed
    (:data:`turbenv.envs.kernel.BORROWING`).
    """
    b = K.borrowed
    _advance(t, b(x), b(cmd), b(lam), h, substeps, b(prm), b(wind), wind_t0, wind_dt, wind_gain, b(atm), b(floats),
             b(ints), b(work), b(aux), b(out))


STATE_NAMES: tuple[str, ...] = (
    "V", "alpha_m", "beta_m", "p", "q", "r", "theta", "phi", "psi", "x_e", "y_e", "z_e", *K.ACTUATOR_NAMES,
)
COMMAND_NAMES: tuple[str, ...] = ("elevator_rad", "aileron_rad", "dlc", "spoiler", "throttle")


@dataclass(frozen=True)
class PlantConfig:
    """Plant options (defaults: a 737-class transport's actuators).

    Attributes
    ----------
    lateral
        Evaluate the lateral-directional models (full 6-DOF); False flies symmetric flight (Y = L = N = 0),
        which a symmetric aircraft in a vertical wind keeps exactly, and which does not depend on lateral
        models identified from a record without lateral motion.
    tau_s, rate_limits
        Time constants (s) and rate limits (unit/s; elevator and aileron rad/s) of elevator, aileron, dlc,
        spoiler and engine (thrust: no rate limit, ``inf``).
    dlc_cl, dlc_cd, spoiler_cl, spoiler_cd
        Direct-lift increments at full deflection: ΔC_L = dlc_cl·δ_dlc - spoiler_cl·δ_sp,
        ΔC_D = dlc_cd·|δ_dlc| + spoiler_cd·δ_sp (no pitching moment).
    k1, k2
        Reduced frequencies fed to the models, held constant (quasi-steady aerodynamics).
    rate_step, diff_step, min_den
        Secant step of α̇_t, β̇_t (rad/s), central-difference step of λ (rad), floor of 1 - Z_α̇.
    altitude_window_m
        Half-width of the tabulated atmosphere around the trim altitude (linear in 5 m steps).
    fused
        Evaluate each group of models (longitudinal, lateral) from its flat buffer (:mod:`turbenv.envs.alphapack`)
        when it is of that class (False: always the generic rows; the results are the same to the last bit).
    """

    lateral: bool = False
    tau_s: tuple[float, float, float, float, float] = (0.05, 0.05, 0.05, 0.1, 1.5)
    rate_limits: tuple[float, float, float, float, float] = (np.radians(40.0), np.radians(40.0), 4.0, 2.0, np.inf)
    dlc_cl: float = 0.10
    dlc_cd: float = 0.005
    spoiler_cl: float = 0.20
    spoiler_cd: float = 0.020
    k1: float = 0.0
    k2: float = 0.0
    rate_step: float = 0.05
    diff_step: float = 1e-3
    min_den: float = 0.2
    altitude_window_m: float = 3000.0
    fused: bool = True


class AircraftPlant:
    """The aircraft of a fuzzy-model file as a dynamic system ``dx/dt = f(t, x, u, wind)``.

    Parameters
    ----------
    aero
        The six fitted models; ``aero.metadata`` must hold ``aircraft``, ``thrust`` and ``trim``.
    config
        Plant options.
    """

    def __init__(self, aero: FuzzyAerodynamics, config: PlantConfig | None = None) -> None:
        self.config = config or PlantConfig()
        meta = aero.metadata
        missing = [k for k in ("aircraft", "thrust", "trim") if k not in meta]
        if missing:
            raise ValueError(f"the model's metadata lacks {', '.join(missing)} (write it with turbenv fit-aero)")
        self.aero = aero
        ac = meta["aircraft"]
        self.trim_condition = {k: float(v) for k, v in meta["trim"].items()}
        self.mass = float(self.trim_condition.get("mass", ac["mass_kg"]))
        inertia = ac["inertia_kgm2"]
        self.wing_area, self.span, self.chord = float(ac["wing_area_m2"]), float(ac["span_m"]), float(ac["chord_m"])
        self.thrust_model = ThrustModel.from_dict(meta["thrust"])
        self.floats, self.ints = pack_models(aero)
        h0 = self.trim_condition["alt"] - self.config.altitude_window_m
        self.atm_h0, self.atm_dh = h0, 5.0
        alts = h0 + self.atm_dh * np.arange(int(2 * self.config.altitude_window_m / self.atm_dh) + 1)
        atm = isa(alts)
        self.atm = np.ascontiguousarray(np.column_stack([atm.rho, atm.a]))
        c = self.config
        prm = np.zeros(K.N_PARAMS)
        prm[[K.P_MASS, K.P_IXX, K.P_IYY, K.P_IZZ, K.P_IXZ, K.P_G]] = (
            self.mass, inertia["ixx"], inertia["iyy"], inertia["izz"], inertia["ixz"], G0)
        prm[[K.P_S, K.P_B, K.P_C]] = self.wing_area, self.span, self.chord
        prm[[K.P_LATERAL, K.P_RATE_STEP, K.P_MIN_DEN, K.P_RUDDER, K.P_K1, K.P_K2]] = (
            float(c.lateral), c.rate_step, c.min_den, 0.0, c.k1, c.k2)
        prm[[K.P_DLC_CL, K.P_DLC_CD, K.P_SPOILER_CL, K.P_SPOILER_CD]] = c.dlc_cl, c.dlc_cd, c.spoiler_cl, c.spoiler_cd
        prm[[K.P_ATM_H0, K.P_ATM_DH, K.P_DIFF_STEP]] = h0, self.atm_dh, c.diff_step
        prm[K.P_TAU : K.P_TAU + K.N_ACT] = c.tau_s
        prm[K.P_RATE : K.P_RATE + K.N_ACT] = c.rate_limits
        prm[K.P_FUSED] = float(c.fused)
        self.prm = prm
        self._lam = np.zeros(K.N_AUG)
        self._scratch = np.empty(K.N_AUX)
        self._work = K.workspace(self.ints)

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, t: float, x: np.ndarray, cmd: np.ndarray, wind: WindTrack,
                 damping: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """``(dx/dt, aux)`` at ``t``; ``cmd`` the five actuator commands (thrust as its target, N)."""
        aux = np.empty(K.N_AUX)
        dx = K.plant_eval(float(t), np.ascontiguousarray(x, dtype=np.float64), cmd, self.prm, wind.table, wind.t0,
                          wind.dt, wind.gain, self.atm, self.floats, self.ints, damping, self._work, aux)
        return dx, aux

    def rhs(self, t: float, x: np.ndarray, cmd: np.ndarray, wind: WindTrack) -> np.ndarray:
        """dx/dt of the augmented state."""
        return self.evaluate(t, x, cmd, wind)[0]

    def thrust(self, throttle: float, mach: float, rho: float) -> float:
        """Thrust target of a throttle setting (0..1) at Mach ``mach`` and density ``rho``, N."""
        return float(self.thrust_model.from_throttle(throttle, mach, rho))

    def command_vector(self, elevator: float, aileron: float, dlc: float, spoiler: float, throttle: float,
                       mach: float, rho: float) -> np.ndarray:
        """The kernel's command vector (thrust target from the throttle at the current Mach and density)."""
        return np.array([elevator, aileron, dlc, spoiler, self.thrust(throttle, mach, rho)])

    # ------------------------------------------------------------------ time stepping
    def advance(self, t: float, x: np.ndarray, cmd: np.ndarray, wind: WindTrack, h: float, substeps: int,
                lam: tuple[float, float]) -> np.ndarray:
        """Integrate ``substeps`` Lawson-RK4 steps of ``h`` with λ_α, λ_β = ``lam`` (self reference).

        Compiled (:func:`plant_advance`); raises ZeroDivisionError at a zero airspeed.
        """
        lam_vec = self._lam
        lam_vec[1], lam_vec[2] = lam
        out = np.empty(K.N_AUG)
        plant_advance(float(t), np.ascontiguousarray(x, dtype=np.float64), cmd, lam_vec, float(h), int(substeps),
                      self.prm, wind.table, wind.t0, wind.dt, wind.gain, self.atm, self.floats, self.ints, self._work,
                      self._scratch, out)
        return out

    def aux_dict(self, aux: np.ndarray) -> dict[str, float]:
        """The aux vector as a name -> value mapping."""
        return dict(zip(K.AUX_NAMES, aux.tolist(), strict=True))
