"""Episodes of a policy in the plunge env, and what the evaluation measures of them.

:func:`run_episode` flies one episode and returns its trajectory (one row per decision step, the reset state
first); :func:`episode_metrics` reduces a trajectory to the numbers of the evaluation table. The passenger
comfort measure is the ISO 2631-1:1997 frequency-weighted vertical acceleration: the W_k weighting as the
analog filter the standard defines (Annex A: band limiting, acceleration-velocity transition, upward step),
applied with :func:`scipy.signal.lsim` to the vertical acceleration Δn_z g0 (linear between the decision
samples), then the RMS, m/s².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from scipy import signal

from agents.observation import FT, G0, ObservationMap
from agents.policy import Policy

#: ISO 2631-1 Annex A, weighting W_k: (f1, f2, f3, f4, Q4, f5, Q5, f6, Q6), Hz and quality factors
WK_PARAMETERS = (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91)
Q_BAND = 1.0 / math.sqrt(2.0)
"""Q1 = Q2 of the band-limiting Butterworth sections."""


def wk_filter() -> signal.TransferFunction:
    """The ISO 2631-1 W_k weighting H(s) = H_h H_l H_t H_s as an analog transfer function (input and output m/s²).

    High-pass and low-pass (band limiting), ``s²/(s² + ω1 s/Q1 + ω1²)`` and ``ω2²/(s² + ω2 s/Q2 + ω2²)``;
    acceleration-velocity transition ``(1 + s/ω3)/(1 + s/(Q4 ω4) + s²/ω4²)``; upward step
    ``(1 + s/(Q5 ω5) + s²/ω5²)/(1 + s/(Q6 ω6) + s²/ω6²) · (ω5/ω6)²``.
    """
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = WK_PARAMETERS
    w1, w2, w3, w4, w5, w6 = (2 * math.pi * f for f in (f1, f2, f3, f4, f5, f6))
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / Q_BAND, w1**2]),
        ([w2**2], [1.0, w2 / Q_BAND, w2**2]),
        ([1.0 / w3, 1.0], [1.0 / w4**2, 1.0 / (q4 * w4), 1.0]),
        ([(w5 / w6) ** 2 / w5**2, (w5 / w6) ** 2 / (q5 * w5), (w5 / w6) ** 2], [1.0 / w6**2, 1.0 / (q6 * w6), 1.0]),
    ]
    num, den = np.array([1.0]), np.array([1.0])
    for b, a in sections:
        num, den = np.polymul(num, b), np.polymul(den, a)
    return signal.TransferFunction(num, den)


def wk_weighted_rms(t: np.ndarray, a_mps2: np.ndarray) -> float:
    """RMS of the W_k-weighted vertical acceleration ``a_mps2`` sampled at times ``t`` (ISO 2631-1 a_w), m/s²."""
    t = np.asarray(t, dtype=float)
    a = np.asarray(a_mps2, dtype=float)
    if a.size < 2:
        return 0.0
    _, y, _ = signal.lsim(wk_filter(), a, t - t[0], interp=True)
    return float(np.sqrt(np.mean(np.square(y))))


@dataclass(frozen=True)
class Episode:
    """One episode: the trajectory (``DataFrame``), how it ended, and whether it terminated."""

    trajectory: pd.DataFrame
    ended: str
    terminated: bool


def _row(obs: np.ndarray, info: dict[str, Any], omap: ObservationMap, action: np.ndarray,
         reward: float) -> dict[str, float]:
    row = {
        "time_s": float(info["time_s"]),
        "wind_up_mps": float(info["wind_up"]),
        "nz_g": float(info["nz"]),
        "dnz_g": omap.get(obs, "delta_nz_g"),
        "altitude_dev_ft": omap.get(obs, "altitude_dev") / FT,
        "airspeed_dev_mps": omap.get(obs, "airspeed_dev"),
        "pitch_dev_deg": math.degrees(omap.get(obs, "theta_dev")),
        "bank_deg": math.degrees(omap.get(obs, "phi")),
        "q_dps": math.degrees(omap.get(obs, "q")),
        "elevator_dev_deg": math.degrees(omap.get(obs, "elevator_position")),
        "reward": float(reward),
    }
    row.update({f"action_{i}": float(a) for i, a in enumerate(action)})
    return row


def run_episode(env: Any, policy: Policy, seed: int | None = 0, options: dict[str, Any] | None = None,
                max_steps: int | None = None) -> Episode:
    """Fly ``policy`` through one episode of ``env`` (reset with ``seed`` and ``options``)."""
    omap = ObservationMap.from_env(env)
    n = int(env.action_space.shape[0])
    policy.reset()
    obs, info = env.reset(seed=seed, options=options)
    rows = [_row(obs, info, omap, np.zeros(n), 0.0)]
    ended, terminated = "", False
    while max_steps is None or len(rows) <= max_steps:
        action = policy.act(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        rows.append(_row(obs, info, omap, np.asarray(action, dtype=float), reward))
        if terminated:
            ended = str(info.get("reason", "terminated"))
            break
        if truncated:
            ended = "end of record"
            break
    else:
        ended = f"stopped after {max_steps} steps"
    return Episode(pd.DataFrame(rows), ended, bool(terminated))


def episode_metrics(traj: pd.DataFrame, terminated: bool = False) -> dict[str, float]:
    """The evaluation numbers of one trajectory (:func:`run_episode`).

    Returns
    -------
    dict
        ``peak_dnz_g``, ``rms_dnz_g`` (|n_z - n_z,trim|), ``altitude_loss_ft`` (largest drop below the start,
        ≥ 0), ``peak_alt_dev_ft`` (largest |Δh|), ``peak_pitch_dev_deg``, ``peak_bank_deg``,
        ``rms_elevator_rate_dps`` (of the elevator position), ``comfort_awk_mps2`` (ISO 2631-1 W_k-weighted
        RMS vertical acceleration), ``total_reward``, ``duration_s``, ``terminated`` (0/1).
    """
    t = traj["time_s"].to_numpy()
    dnz = traj["dnz_g"].to_numpy()
    dh = traj["altitude_dev_ft"].to_numpy()
    rate = np.diff(traj["elevator_dev_deg"].to_numpy()) / np.diff(t) if len(t) > 1 else np.zeros(1)
    return {
        "peak_dnz_g": float(np.max(np.abs(dnz))),
        "rms_dnz_g": float(np.sqrt(np.mean(dnz**2))),
        "altitude_loss_ft": float(max(0.0, -np.min(dh))),
        "peak_alt_dev_ft": float(np.max(np.abs(dh))),
        "peak_pitch_dev_deg": float(np.max(np.abs(traj["pitch_dev_deg"].to_numpy()))),
        "peak_bank_deg": float(np.max(np.abs(traj["bank_deg"].to_numpy()))),
        "rms_elevator_rate_dps": float(np.sqrt(np.mean(rate**2))),
        "comfort_awk_mps2": wk_weighted_rms(t, dnz * G0),
        "total_reward": float(traj["reward"].sum()),
        "duration_s": float(t[-1] - t[0]),
        "terminated": int(bool(terminated)),
    }
