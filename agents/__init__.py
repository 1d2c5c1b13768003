"""Controllers for ``turbenv/TurbulencePlunge-v0``: classical baselines, stable-baselines3 training, evaluation.

- :mod:`agents.policy` -- the :class:`~agents.policy.Policy` interface, :class:`~agents.policy.StickFixed`,
  :class:`~agents.policy.SB3Policy` (a trained model with its VecNormalize statistics).
- :mod:`agents.pid` -- the pitch-rate / load-factor damper; :mod:`agents.lqr` -- the LQR on the linearised plant;
  :mod:`agents.preview_lqr` -- that LQR with the optimal feedforward of the wind preview.
- :mod:`agents.residual` -- a baseline's action plus a bounded learned correction (wrapper and policy);
  :mod:`agents.spec` -- what a trained agent needs around its network (residual base, preview, reward shaping).
- :mod:`agents.tune` -- the gain search on the training winds; the tuned gains live in ``agents/gains.json``.
- :mod:`agents.train` -- ``python -m agents.train``; :mod:`agents.evaluate` -- ``python -m agents.evaluate``.
- :mod:`agents.envs` -- the training, validation and evaluation envs, the wind folders, :data:`~agents.envs.PLANTS`.
- :mod:`agents.metrics` -- episodes, their metrics, the ISO 2631-1 W_k comfort measure.
"""

from agents.pid import PIDDamper, PIDGains
from agents.policy import Policy, SB3Policy, StickFixed

__all__ = ["PIDDamper", "PIDGains", "Policy", "SB3Policy", "StickFixed"]
