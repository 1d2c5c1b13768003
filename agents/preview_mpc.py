"""A peak-load MPC on the preview LQR: each step, the correction over the preview that minimises the predicted peak.

The preview LQR (:mod:`agents.preview_lqr`) minimises a quadratic cost; the evaluation's first figure is the
*peak* |Δn_z|, and :mod:`agents.oracle` shows that with the whole wind known a far lower peak exists. This
controller asks, at every decision step, the oracle's question over what the env lets it see: with the sampled
design model and the preview LQR closing the loop, ``u_j = -K_x x_j - K_w W_j + S v_j``, which correction
``v_0 .. v_{H-1}`` over the preview's H steps (2 s) minimises::

    p + λ · mean_j |Δn_z,j|,   |Δn_z,j| ≤ p,   j = 1 .. L          (a linear programme, HiGHS)
    |h u_e,j - δe_j| ≤ rate limit · τ + σ_j,  cost 100 per rad of σ  (the elevator in its linear range, soft)
    |v_i| ≤ v_max

with ``z = (x, W)``, the design states and the wind register (shifted each step, zero beyond it), over a
prediction of L steps (6 s: the preview and the LQR's recovery after it; the corrections end with the preview,
the loop stays the LQR's); ``S`` puts v on the corrected channels (the elevator). It applies ``v_0`` and solves
again next step (receding horizon). Wind beyond the preview is taken as zero, as the preview LQR takes it. The
prediction rows are built once (:func:`prediction_rows`); per step only the free response changes. With
``v = 0`` feasible, the LP never fails for want of a solution; if HiGHS stops for another reason the step
flies the preview LQR alone (``failures`` counts them).

It does not beat the preview LQR (``agents/README.md``, "How much is there to gain?"): in the linear model it
predicts with, its peaks are equal or higher on all four held-out winds; in the env 2-3 % lower on the three
severe ones and 29 % higher on the mild one. Kept as the measured answer to "does the LQR lose peak load to its
quadratic cost, given only the preview?" (hardly), not as a baseline (:data:`agents.evaluate.ANALYSIS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import optimize, sparse

from agents.lqr import tuned_weights
from agents.policy import clip_action
from agents.preview_lqr import PreviewLQRPolicy, elevator_linear_range, sampled_wind_model

PREDICTION_S = 6.0
"""Prediction horizon L·dt, s."""
MEAN_WEIGHT = 0.5
"""λ, the weight of the mean |Δn_z| beside the peak."""
MAX_CORRECTION = 0.25
"""v_max, in action units (0.25 and 0.5 tried on the training winds: mean per-wind peak change +1.7 % and +18.7 %
against the preview LQR alone)."""
SLACK_COST = 100.0
"""Cost per rad of the elevator's command beyond its linear range (a soft limit: the LQR alone may pass it)."""


@dataclass(frozen=True)
class PredictionRows:
    """Linear predictions ``y = F z_0 + G v`` of the loop (module docstring).

    ``F``, ``G``: Δn_z,j for j = 1 .. L; ``Fq``, ``Gq``: the elevator's command minus its position,
    h u_e,j - δe_j, for j = 0 .. H-1 (rad; its rate is that over τ at the start of step j).
    """

    F: np.ndarray
    G: np.ndarray
    Fq: np.ndarray
    Gq: np.ndarray


def _rows(A: np.ndarray, Bv: np.ndarray, r: np.ndarray, first: int, steps: int, horizon: int
          ) -> tuple[np.ndarray, np.ndarray]:
    """Rows of ``r z_j`` for j = first .. first + steps - 1 in z_0 and in v_0 .. v_{horizon-1}."""
    mv = Bv.shape[1]
    powers = [r]
    for _ in range(first + steps):
        powers.append(powers[-1] @ A)  # r A^k
    F = np.array([powers[j] for j in range(first, first + steps)])
    G = np.zeros((steps, horizon * mv))
    for row, j in enumerate(range(first, first + steps)):
        for i in range(min(j, horizon)):  # z_j depends on v_i for i < j, through A^(j-1-i) Bv
            G[row, i * mv:(i + 1) * mv] = powers[j - 1 - i] @ Bv
    return F, G


def prediction_rows(Ad: np.ndarray, Bd: np.ndarray, Ed: np.ndarray, c: np.ndarray, d: float, kx: np.ndarray,
                    kw: np.ndarray, channels: list[int], steps: int, elevator: int, elevator_state: int,
                    half_range: float) -> PredictionRows:
    """The closed loop of the preview LQR (gains ``kx``, ``kw``) on the sampled model: its n_z over ``steps``
    and its elevator's command-minus-position over the register's length, in z_0 and the corrections on
    ``channels`` (``elevator``: that channel's action index, ``elevator_state`` its position's state index,
    ``half_range`` rad per unit action)."""
    n, nw = Ad.shape[0], kw.shape[1]
    A = np.zeros((n + nw, n + nw))
    A[:n, :n] = Ad - Bd @ kx
    A[:n, n:] = -Bd @ kw
    A[:n, n] += Ed  # the present wind drives the model
    A[n:n + nw - 1, n + 1:] = np.eye(nw - 1)  # the register shifts; zero enters at its end
    Bv = np.zeros((n + nw, len(channels)))
    Bv[:n] = Bd[:, channels]
    horizon = nw - 1
    C = np.concatenate([c, np.zeros(nw)])
    C[n] += d
    F, G = _rows(A, Bv, C, 1, steps, horizon)
    q = -half_range * np.concatenate([kx[elevator], kw[elevator]])
    q[elevator_state] -= 1.0
    Fq, Gq = _rows(A, Bv, q, 0, horizon, horizon)
    if elevator in channels:  # the correction's own share of the command, at the same step
        k = channels.index(elevator)
        for j in range(horizon):
            Gq[j, j * len(channels) + k] += half_range
    return PredictionRows(F, G, Fq, Gq)


class PreviewMPCPolicy:
    """The preview LQR plus the receding-horizon peak correction (module docstring)."""

    def __init__(self, base: PreviewLQRPolicy, rows: PredictionRows, channels: list[int], lag: float,
                 mean_weight: float = MEAN_WEIGHT, max_correction: float = MAX_CORRECTION,
                 name: str = "lqr-preview-mpc") -> None:
        self.base, self.rows, self.channels, self.lag, self.name = base, rows, list(channels), float(lag), name
        L, nv = rows.G.shape
        H = rows.Gq.shape[0]
        Z = sparse.csr_matrix
        eye_L, eye_H = sparse.eye(L), sparse.eye(H)
        G, Gq = Z(rows.G), Z(rows.Gq)
        # z = (v, p, s, σ): s_j >= |f_j + G_j v|, p >= s_j, |fq_j + Gq_j v| <= lag + σ_j
        self._A_ub = sparse.bmat([
            [G, Z((L, 1)), -eye_L, Z((L, H))],
            [-G, Z((L, 1)), -eye_L, Z((L, H))],
            [Z((L, nv)), -Z(np.ones((L, 1))), eye_L, Z((L, H))],
            [Gq, Z((H, 1)), Z((H, L)), -eye_H],
            [-Gq, Z((H, 1)), Z((H, L)), -eye_H],
        ], format="csr")
        self._cost = np.concatenate([np.zeros(nv), [1.0], np.full(L, mean_weight / L), np.full(H, SLACK_COST)])
        self._bounds = [(-max_correction, max_correction)] * nv + [(0.0, None)] * (1 + L + H)
        self.failures = 0

    @classmethod
    def from_env(cls, env: Any, channels: tuple[str, ...] = ("elevator",), **kwargs: Any) -> PreviewMPCPolicy:
        """On the env's preview LQR (its tuned weights), correcting ``channels``."""
        base = PreviewLQRPolicy.from_env(env)
        model = sampled_wind_model(env, tuned_weights(env, preview=True))
        env_channels = list(env.unwrapped.channels)
        names = [ch.name for ch in env_channels]
        index = [names.index(ch) for ch in channels]
        e = names.index("elevator")
        steps = round(PREDICTION_S / model.dt)
        rows = prediction_rows(model.Ad, model.Bd, model.Ed, model.c, model.d, base.kx, base.kw, index, steps, e,
                               model.lin.states.index("elevator_rad"), env_channels[e].half_range)
        return cls(base, rows, index, elevator_linear_range(env), **kwargs)

    def reset(self) -> None:
        self.failures = 0

    def correction(self, z0: np.ndarray) -> np.ndarray:
        """``v_0`` for the augmented state ``z0`` = (x̂, Ŵ) (zeros if the LP stops)."""
        f, fq = self.rows.F @ z0, self.rows.Fq @ z0
        b_ub = np.concatenate([-f, f, np.zeros(f.size), self.lag - fq, self.lag + fq])
        res = optimize.linprog(self._cost, A_ub=self._A_ub, b_ub=b_ub, bounds=self._bounds, method="highs")
        if res.status != 0:
            self.failures += 1
            return np.zeros(len(self.channels))
        return res.x[:len(self.channels)]

    @property
    def register_length(self) -> int:
        return self.base.register_length

    def law(self, x: np.ndarray, register: np.ndarray) -> np.ndarray:
        """The action for the design state ``x`` and the wind register (the same law on the linear model)."""
        u = -self.base.kx @ x - self.base.kw @ register
        u[self.channels] += self.correction(np.concatenate([x, register]))
        return clip_action(u, self.base.kx.shape[0])

    def act(self, obs: np.ndarray) -> np.ndarray:
        return self.law(self.base.state(obs), self.base.register(obs))
