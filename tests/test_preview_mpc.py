"""agents/preview_mpc.py: the prediction rows against a step-by-step simulation of the same loop, and the
controller's correction (zero when nothing is to be gained, bounded, the LQR's action otherwise)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from _agents_common import REPO  # noqa: F401  (puts the repository on sys.path)

from agents.envs import make_eval_env
from agents.lqr import THROTTLE_CONTROLS, tuned_weights
from agents.preview_lqr import PREVIEW_KWARGS, sampled_wind_model
from agents.preview_mpc import PreviewMPCPolicy

pytestmark = pytest.mark.rl


@pytest.fixture(scope="module")
def policy(tmp_path_factory: pytest.TempPathFactory) -> tuple[PreviewMPCPolicy, object]:
    t = np.arange(0.0, 10.0 + 1e-9, 0.125)
    path = tmp_path_factory.mktemp("wind") / "still.csv"
    pd.DataFrame({"time_s": t, "wind_up_mps": np.zeros_like(t)}).to_csv(path, index=False)
    env = make_eval_env(Path(path), **PREVIEW_KWARGS, controls=THROTTLE_CONTROLS)
    return PreviewMPCPolicy.from_env(env, max_correction=0.3), env


def test_prediction_rows_match_a_simulation_of_the_loop(policy: tuple[PreviewMPCPolicy, object]) -> None:
    mpc, env = policy
    model = sampled_wind_model(env, tuned_weights(env, preview=True))
    kx, kw = mpc.base.kx, mpc.base.kw
    n, nw = kx.shape[1], kw.shape[1]
    rng = np.random.default_rng(3)
    x = rng.normal(scale=[1.0, 0.01, 0.01, 0.01, 5.0, 0.005, 500.0])
    W = rng.normal(scale=2.0, size=nw)
    z0 = np.concatenate([x, W])  # (x, W) at the start; the loop below moves x and W on
    v = rng.normal(scale=0.2, size=mpc.rows.G.shape[1])
    h = env.unwrapped.channels[0].half_range
    ie = model.lin.states.index("elevator_rad")
    dnz, q = [], []
    for j in range(mpc.rows.G.shape[0]):
        u = -kx @ x - kw @ W
        if j < nw - 1:
            u[0] += v[j]
            q.append(h * u[0] - x[ie])
        x = model.Ad @ x + model.Bd @ u + model.Ed * W[0]
        W = np.concatenate([W[1:], [0.0]])
        dnz.append(model.c @ x + model.d * W[0])
    np.testing.assert_allclose(mpc.rows.F @ z0 + mpc.rows.G @ v, dnz, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(mpc.rows.Fq @ z0 + mpc.rows.Gq @ v, q, rtol=1e-9, atol=1e-12)
    assert z0.size == n + nw


def test_correction_is_zero_at_rest_and_bounded_in_a_gust(policy: tuple[PreviewMPCPolicy, object]) -> None:
    mpc, _ = policy
    nw = mpc.base.kw.shape[1]
    n = mpc.base.kx.shape[1]
    assert np.allclose(mpc.correction(np.zeros(n + nw)), 0.0, atol=1e-9)
    gust = np.zeros(n + nw)
    gust[n + 4:n + 12] = 8.0  # an 8 m/s updraft 0.5-1.4 s ahead
    v = mpc.correction(gust)
    assert np.all(np.abs(v) <= 0.3 + 1e-9) and np.any(np.abs(v) > 1e-4)
    assert mpc.failures == 0
