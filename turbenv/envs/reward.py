"""Reward and termination of the plunge-mitigation env, as plain functions of the flight state (one state, or
arrays of many: the single env and the batched env call the same functions).

Reward per decision step (all terms dimensionless, each deviation divided by its reference scale)::

    r = -( w_nz Δn_z² + w_alt (Δh / 100 ft)² + w_pitch (Δθ / 5°)² + w_roll (φ / 30°)²
           + w_control |a|² + w_rate |a - a_prev|² )

with Δn_z = n_z - n_z,trim in g, Δh the altitude deviation from the start, Δθ the pitch deviation from the
trim, ``a`` the normalised action in [-1, 1] and ``a_prev`` the previous one (zero at reset). On termination
the step's reward is ``-termination`` instead, so that ending an episode early never pays.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

FT = 0.3048
ALT_SCALE_M = 100.0 * FT
PITCH_SCALE = math.radians(5.0)
ROLL_SCALE = math.radians(30.0)


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (see the module docstring)."""

    nz: float = 1.0
    altitude: float = 0.02
    pitch: float = 0.05
    roll: float = 0.05
    control: float = 0.01
    control_rate: float = 0.1
    termination: float = 100.0


@dataclass(frozen=True)
class Limits:
    """Termination limits: structural load factor (g), stall angle of attack (α_total, deg), bank (deg) and
    altitude loss from the start (ft)."""

    nz_min: float = -1.0
    nz_max: float = 2.5
    alpha_max_deg: float = 12.0
    roll_max_deg: float = 60.0
    altitude_loss_ft: float = 1000.0


def with_overrides(default: Any, overrides: Mapping[str, float] | None, what: str) -> Any:
    """``default`` (a dataclass) with the fields in ``overrides`` replaced; unknown names raise ValueError."""
    if not overrides:
        return default
    names = {f.name for f in fields(default)}
    unknown = sorted(set(overrides) - names)
    if unknown:
        raise ValueError(f"unknown {what} {', '.join(unknown)} (known: {', '.join(sorted(names))})")
    values = {k: float(v) for k, v in overrides.items()}
    if not all(math.isfinite(v) for v in values.values()):
        raise ValueError(f"{what} must be finite numbers")
    return replace(default, **values)


def step_cost(dnz: ArrayLike, dh_m: ArrayLike, dtheta: ArrayLike, phi: ArrayLike, action: np.ndarray,
              previous: np.ndarray, w: RewardWeights) -> ArrayLike:
    """The bracket of the reward (≥ 0): of one decision step (scalars, actions ``(n,)``) or of many (arrays
    ``(N,)``, actions ``(N, n)``)."""
    da = action - previous
    return (w.nz * dnz * dnz + w.altitude * (dh_m / ALT_SCALE_M) ** 2 + w.pitch * (dtheta / PITCH_SCALE) ** 2
            + w.roll * (phi / ROLL_SCALE) ** 2 + w.control * (action * action).sum(axis=-1)
            + w.control_rate * (da * da).sum(axis=-1))


def termination_reasons(nz: ArrayLike, alpha_t: ArrayLike, phi: ArrayLike, dh_m: ArrayLike,
                        limits: Limits) -> np.ndarray:
    """Why the episode ends at each state (an object array of the inputs' shape: a message, or None).

    The checks in this order, the first that fails giving the message: load factor below and above its limits,
    stall (α_total), bank, altitude loss.
    """
    alpha_deg, phi_deg, loss_ft = np.degrees(alpha_t), np.degrees(phi), -np.asarray(dh_m) / FT
    failed = (nz < limits.nz_min, nz > limits.nz_max, alpha_deg > limits.alpha_max_deg,
              abs(phi_deg) > limits.roll_max_deg, loss_ft > limits.altitude_loss_ft)
    out = np.full(np.shape(nz), None, dtype=object)
    ends = failed[0] | failed[1] | failed[2] | failed[3] | failed[4]
    if not ends.any():
        return out
    values = [np.ravel(v) for v in (nz, alpha_deg, phi_deg, loss_ft)]
    flags = [np.ravel(f) for f in failed]
    messages = (lambda v: f"load factor {v[0]:.2f} g below {limits.nz_min:g} g",
                lambda v: f"load factor {v[0]:.2f} g above {limits.nz_max:g} g",
                lambda v: f"stall: angle of attack {v[1]:.1f} deg above {limits.alpha_max_deg:g} deg",
                lambda v: f"bank {v[2]:.1f} deg beyond {limits.roll_max_deg:g} deg",
                lambda v: f"altitude loss {v[3]:.0f} ft above {limits.altitude_loss_ft:g} ft")
    flat = out.reshape(-1)
    for i in np.flatnonzero(np.ravel(ends)):
        first = next(k for k in range(len(flags)) if flags[k][i])
        flat[i] = messages[first]([float(v[i]) for v in values])
    return out


def termination_reason(nz: float, alpha_t: float, phi: float, dh_m: float, limits: Limits) -> str | None:
    """:func:`termination_reasons` of one state."""
    return termination_reasons(nz, alpha_t, phi, dh_m, limits)[()]
