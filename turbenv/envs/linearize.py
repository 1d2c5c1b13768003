"""Linearisation of the env's plant about a trim by central differences: ``dx/dt ≈ A δx + B δu``.

The right-hand side is the plant's whole one (:func:`turbenv.envs.kernel.plant_eval`: fuzzy aerodynamics with
the consistent α̇_t, thrust lag, actuators), in still air. States are the augmented state of
:mod:`turbenv.envs.plant` (:data:`~turbenv.envs.plant.STATE_NAMES`). Inputs are either the five plant
commands in physical units (elevator and aileron in rad, dlc, spoiler, throttle as a fraction of full; the
thrust target follows the throttle through the thrust model at the trim's Mach and density), or, for an env,
its action channels in normalised action units, so that an LQR gain designed on ``(A, B)`` applies to the
env's actions directly.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from turbenv.envs import kernel as K
from turbenv.envs.plant import COMMAND_NAMES, STATE_NAMES, AircraftPlant
from turbenv.envs.scenario import WindTrack
from turbenv.envs.trim import TrimPoint, trim_level

STATE_STEPS = np.array([0.01, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1e-5, 1.0, 1.0, 0.1,
                        1e-5, 1e-5, 1e-4, 1e-4, 10.0])
"""Half-steps of the central differences in each state (units of the state)."""
INPUT_STEP = 1e-4
"""Half-step in each input (rad, fraction, or action units)."""


def _plant_and_trim(system: Any, trim: TrimPoint | None) -> tuple[AircraftPlant, TrimPoint, Any]:
    plant = getattr(system, "plant", None)
    if isinstance(system, AircraftPlant):
        return system, trim or trim_level(system), None
    if isinstance(plant, AircraftPlant):  # an env (possibly wrapped: unwrap it)
        env = getattr(system, "unwrapped", system)
        return plant, trim or env.trim, env
    raise TypeError(f"linearize needs an AircraftPlant or a TurbulencePlungeEnv, got {type(system).__name__}")


def linearize(system: Any, trim: TrimPoint | None = None) -> tuple[np.ndarray, np.ndarray, list[str], list[str]]:
    """Jacobians of the plant's right-hand side at ``trim`` (default: the env's trim, or a fresh level trim).

    Parameters
    ----------
    system
        An :class:`~turbenv.envs.plant.AircraftPlant` (inputs: the five physical commands) or a
        ``TurbulencePlungeEnv`` (inputs: its action channels, normalised).
    trim
        The operating point.

    Returns
    -------
    A, B, state_names, input_names
        ``A`` (17, 17) and ``B`` (17, m) by central differences of step :data:`STATE_STEPS`, :data:`INPUT_STEP`.
    """
    plant, tp, env = _plant_and_trim(system, trim)
    still = WindTrack.still()
    x0, aux0 = tp.state, tp.aux
    mach, rho = aux0[K.A_MACH], aux0[K.A_RHO]
    throttle0 = tp.throttle

    if env is None:
        input_names = list(COMMAND_NAMES)
        u0 = np.array([*tp.command[:4], throttle0])

        def command(u: np.ndarray) -> np.ndarray:
            return plant.command_vector(*u, mach=mach, rho=rho)
    else:
        input_names = [ch.name for ch in env.channels]
        u0 = np.zeros(len(env.channels))

        def command(u: np.ndarray) -> np.ndarray:
            cmd = tp.command.copy()
            for ch, a in zip(env.channels, u, strict=True):
                value = ch.centre + ch.half_range * a  # unclipped: the derivative at the trim
                cmd[ch.command_index] = plant.thrust(value, mach, rho) if ch.name == "throttle" else value
            return cmd

    cmd0 = command(u0)
    A = np.empty((K.N_AUG, K.N_AUG))
    for j, h in enumerate(STATE_STEPS):
        e = np.zeros(K.N_AUG)
        e[j] = h
        A[:, j] = (plant.rhs(0.0, x0 + e, cmd0, still) - plant.rhs(0.0, x0 - e, cmd0, still)) / (2 * h)
    B = np.empty((K.N_AUG, u0.size))
    for j in range(u0.size):
        e = np.zeros(u0.size)
        e[j] = INPUT_STEP
        B[:, j] = (plant.rhs(0.0, x0, command(u0 + e), still) - plant.rhs(0.0, x0, command(u0 - e), still)) / (
            2 * INPUT_STEP)
    return A, B, list(STATE_NAMES), input_names


LONGITUDINAL: tuple[str, ...] = ("V", "alpha_m", "q", "theta", "z_e")
"""The longitudinal rigid-body states whose block of ``A`` holds the short-period and phugoid modes."""


def _oscillatory_pairs(A: np.ndarray) -> np.ndarray:
    """The upper eigenvalues of the complex pairs of the longitudinal block of ``A`` (:data:`LONGITUDINAL`)."""
    idx = [STATE_NAMES.index(name) for name in LONGITUDINAL]
    eig = np.linalg.eigvals(A[np.ix_(idx, idx)])
    pairs = eig[eig.imag > 1e-9]
    if pairs.size == 0:
        raise ValueError(f"the longitudinal block has no oscillatory mode (eigenvalues {eig})")
    return pairs


def short_period(A: np.ndarray) -> tuple[float, float]:
    """Natural frequency (rad/s) and damping ratio of the short-period mode of ``A``.

    The mode is the complex pair of the longitudinal rigid-body block (:data:`LONGITUDINAL`) with the highest
    frequency; raises ValueError if that block has no complex pair.
    """
    pairs = _oscillatory_pairs(A)
    lam = pairs[np.argmax(np.abs(pairs))]
    wn = float(abs(lam))
    return wn, float(-lam.real / wn)


def phugoid(A: np.ndarray) -> tuple[float, float] | None:
    """Natural frequency (rad/s) and damping ratio of the phugoid of ``A``: the lowest-frequency complex pair of
    the longitudinal block when it has two (else None: the slow modes are real)."""
    pairs = _oscillatory_pairs(A)
    if pairs.size < 2:
        return None
    lam = pairs[np.argmin(np.abs(pairs))]
    wn = float(abs(lam))
    return wn, float(-lam.real / wn)


PHUGOID_MIN_DOUBLING_S = 55.0
"""The shortest time to double of a divergent phugoid that MIL-F-8785C accepts (Level 3, s)."""


def phugoid_warning(A: np.ndarray) -> str | None:
    """A sentence saying that the phugoid of ``A`` diverges faster than :data:`PHUGOID_MIN_DOUBLING_S` allows,
    or None where it does not (or there is no oscillatory phugoid)."""
    mode = phugoid(A)
    if mode is None or mode[1] >= 0.0:
        return None
    wn, zeta = mode
    doubling = float(np.log(2.0) / (-zeta * wn))
    if doubling >= PHUGOID_MIN_DOUBLING_S:
        return None
    period = 2 * np.pi / (wn * np.sqrt(1 - zeta**2))
    return (f"the model's phugoid diverges (damping ratio {zeta:.3f}, period {period:.0f} s, amplitude doubling in "
            f"{doubling:.0f} s; MIL-F-8785C accepts no less than "
            f"{PHUGOID_MIN_DOUBLING_S:.0f} s): its speed derivatives (C_X in Mach and q̄, the thrust scale) are likely "
            "not identified by the record, so altitude and airspeed over minutes are the model's, not the aircraft's")
