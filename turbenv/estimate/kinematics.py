"""Small kinematic helpers of the reconstruction: body rates from Euler-angle rates, the moments of the body
rates and their coefficients, a rate that keeps its gain, reduced frequencies."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from scipy.interpolate import make_interp_spline

from turbenv.aircraft.model import Aircraft


def euler_to_body_rates(
    theta: np.ndarray, phi: np.ndarray, theta_dot: np.ndarray, phi_dot: np.ndarray, psi_dot: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p, q, r from the Euler-angle rates: Eqs. (7)-(9) inverted."""
    st, ct = np.sin(theta), np.cos(theta)
    sp, cp = np.sin(phi), np.cos(phi)
    p = phi_dot - psi_dot * st
    q = theta_dot * cp + psi_dot * sp * ct
    r = -theta_dot * sp + psi_dot * cp * ct
    return p, q, r


def body_moments(
    aircraft: Aircraft, p: np.ndarray, q: np.ndarray, r: np.ndarray, p_dot: np.ndarray, q_dot: np.ndarray,
    r_dot: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """L, M, N (N m) that the body rates and their rates call for: the inertial terms of Eqs. (4)-(6)."""
    ixx, iyy, izz, ixz = aircraft.ixx, aircraft.iyy, aircraft.izz, aircraft.ixz
    return (ixx * p_dot - ixz * r_dot + (izz - iyy) * q * r - ixz * p * q,
            iyy * q_dot + (ixx - izz) * p * r + ixz * (p * p - r * r),
            izz * r_dot - ixz * p_dot + (iyy - ixx) * p * q + ixz * q * r)


def spline_rate(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """dx/dt on the clock ``t`` by the derivative of the interpolating cubic spline through ``x``.

    On a uniform clock of step Δ its gain at frequency f is 3 sin(ω Δ) / (ω Δ (2 + cos ω Δ)), ω = 2π f: 0.998 at
    1 Hz on the 8 Hz clock, where central differences (``np.gradient``, gain sin(ω Δ)/(ω Δ)) give 0.90.
    """
    return make_interp_spline(t, x, k=3)(t, 1)


def moment_coefficients(
    p: np.ndarray, q: np.ndarray, r: np.ndarray, t: np.ndarray, qbar: np.ndarray, aircraft: Aircraft,
    rate: Callable[[np.ndarray, np.ndarray], np.ndarray] = spline_rate,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """C_l, C_m, C_n of the total moments (:func:`body_moments`) that the body rates call for, their rates by
    ``rate`` (default :func:`spline_rate`): the coefficients the identification is fitted to.

    A central difference on the 8 Hz clock scales a rate's rate by 0.90 at 1 Hz (0.95 at the 0.7 Hz identification
    cutoff, 0.97 at 0.5 Hz) while the regressors keep their gain: the target would be attenuated where turbulence
    excites α, and the fitted C_mα with it (by 1.1 to 3.0 points of JSBSim's on its noise-free validation flights,
    0.3 to 4 on the recorded ones, measured with the 1 Hz cutoff of the time).
    """
    roll, pitch, yaw = body_moments(aircraft, p, q, r, rate(p, t), rate(q, t), rate(r, t))
    qs = qbar * aircraft.wing_area_m2
    return roll / (qs * aircraft.span_m), pitch / (qs * aircraft.chord_m), yaw / (qs * aircraft.span_m)


def reduced_frequency(
    x: np.ndarray, x_dot: np.ndarray, airspeed: np.ndarray, length: float, dt: float, window_s: float = 5.0
) -> np.ndarray:
    """Reduced frequency k = ω l / (2 V) of the variation of x (the paper's k₁ for α with l = c̄, k₂ for φ, l = b).

    ω is estimated as |ẋ| / A, with A = √2 x the local RMS of x about its running mean over ``window_s`` (the
    amplitude of a sinusoid with that RMS), floored so that a quiet signal gives k → 0; k is clipped to [0, 1].
    """
    n = max(int(round(window_s / dt)), 3)
    kernel = np.ones(n) / n
    mean = np.convolve(x, kernel, mode="same")
    amp = np.sqrt(2.0 * np.convolve((x - mean) ** 2, kernel, mode="same"))
    amp = np.maximum(amp, 1e-3)
    return np.clip(np.abs(x_dot) / amp * length / (2.0 * airspeed), 0.0, 1.0)
