"""agents/oracle.py: the linear programme bounding the peak load, on a short 1-cos gust record.

The LP's optimum must satisfy its own constraints (dynamics, action limits, the elevator's linear range, the
altitude band), be no higher than any other feasible trajectory (the preview LQR's, when it is feasible), be
zero in still air, and its calm second stage must keep the peak and lower the sum of |Δn_z|."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from _agents_common import REPO  # noqa: F401  (puts the repository on sys.path)

from agents.envs import make_eval_env
from agents.lqr import THROTTLE_CONTROLS
from agents.metrics import episode_metrics, run_episode
from agents.oracle import (
    OracleProblem,
    TrackingOracle,
    fly_oracle,
    headroom,
    linear_closed_loop,
    peak_bound,
    problem_for,
)
from agents.preview_lqr import PREVIEW_KWARGS, PreviewLQRPolicy

pytestmark = pytest.mark.rl


@pytest.fixture(scope="module")
def gust(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Still air, one 1-cos gust of 6 m/s over 1.5 s at t = 5 s, still air to 20 s."""
    t = np.arange(0.0, 20.0 + 1e-9, 0.125)
    x = np.clip((t - 5.0) / 1.5, 0.0, 1.0)
    path = tmp_path_factory.mktemp("wind") / "gust.csv"
    pd.DataFrame({"time_s": t, "wind_up_mps": 3.0 * (1.0 - np.cos(2.0 * np.pi * x))}).to_csv(path, index=False)
    return path


@pytest.fixture(scope="module")
def setup(gust: Path) -> tuple[object, PreviewLQRPolicy, OracleProblem]:
    env = make_eval_env(gust, **PREVIEW_KWARGS, controls=THROTTLE_CONTROLS)
    policy = PreviewLQRPolicy.from_env(env)
    obs, _ = env.reset(seed=0)
    return env, policy, problem_for(env, obs, policy)


def test_the_optimum_keeps_its_constraints(setup: tuple[object, PreviewLQRPolicy, OracleProblem]) -> None:
    _, _, problem = setup
    m = problem.model
    sol = peak_bound(problem)
    x, u = sol.x, sol.u
    assert u.shape == (problem.steps, 2) and x.shape == (problem.steps + 1, len(m.lin.states))
    np.testing.assert_allclose(x[0], problem.x0)
    predicted = x[:-1] @ m.Ad.T + u @ m.Bd.T + np.outer(problem.w_mean, m.Ed)
    np.testing.assert_allclose(x[1:], predicted, atol=1e-6)
    assert np.all(u >= problem.u_bounds[:, 0] - 1e-7) and np.all(u <= problem.u_bounds[:, 1] + 1e-7)
    elevator = x[:-1, m.lin.states.index("elevator_rad")]
    assert np.max(np.abs(problem.elevator_half_range * u[:, 0] - elevator)) <= problem.elevator_lag + 1e-7
    assert np.max(np.abs(x[1:, m.lin.states.index("z_e")])) <= problem.altitude_band_m + 1e-6
    dnz = x[1:] @ m.c + m.d * problem.w_point[1:]
    assert sol.peak_g == pytest.approx(np.max(np.abs(dnz)))
    assert 0.0 < sol.peak_g < 0.9 * np.max(np.abs(m.d * problem.w_point))  # below the open gust's direct load


def test_the_bound_is_below_the_lqr_and_zero_in_still_air(
        setup: tuple[object, PreviewLQRPolicy, OracleProblem]) -> None:
    _, policy, problem = setup
    bound = peak_bound(problem).peak_g
    assert bound < linear_closed_loop(problem, policy)
    still = dataclasses.replace(problem, w_point=np.zeros_like(problem.w_point),
                                w_mean=np.zeros_like(problem.w_mean))
    assert peak_bound(still).peak_g == pytest.approx(0.0, abs=1e-6)
    # the optimum is a convex function of the wind, zero at zero: half the gust, at most half the bound (less
    # where the full gust reaches a limit)
    half = dataclasses.replace(problem, w_point=0.5 * problem.w_point, w_mean=0.5 * problem.w_mean)
    assert 0.0 < peak_bound(half).peak_g <= 0.5 * bound + 1e-7


def test_the_calm_stage_keeps_the_peak_and_lowers_the_rest(
        setup: tuple[object, PreviewLQRPolicy, OracleProblem]) -> None:
    _, _, problem = setup
    m = problem.model
    first, calm = peak_bound(problem), peak_bound(problem, quiet=True)

    def loads(sol: object) -> np.ndarray:
        return np.abs(sol.x[1:] @ m.c + m.d * problem.w_point[1:])

    assert calm.peak_g == first.peak_g
    assert np.max(loads(calm)) <= first.peak_g * 1.005 + 1e-7
    assert np.sum(loads(calm)) <= np.sum(loads(first)) + 1e-7


def test_the_linear_model_flies_the_lqr_as_the_env_does(
        setup: tuple[object, PreviewLQRPolicy, OracleProblem]) -> None:
    env, policy, problem = setup
    flown = episode_metrics(run_episode(env, policy, seed=0).trajectory)["peak_dnz_g"]
    assert linear_closed_loop(problem, policy) == pytest.approx(flown, rel=0.05)


def test_the_flown_oracle_beats_the_lqr_on_a_gust(setup: tuple[object, PreviewLQRPolicy, OracleProblem],
                                                  gust: Path) -> None:
    env, policy, problem = setup
    flown, iteration = fly_oracle(env, problem, policy, iterations=2)
    lqr = episode_metrics(run_episode(env, policy, seed=0).trajectory)
    assert flown["peak_dnz_g"] < lqr["peak_dnz_g"] and flown["peak_alt_dev_ft"] <= 150.0
    assert 0 <= iteration <= 2
    tracking = TrackingOracle(peak_bound(problem, quiet=True), policy)
    first = run_episode(env, tracking, seed=0).trajectory
    again = run_episode(env, tracking, seed=0).trajectory  # reset() rewinds the schedule
    pd.testing.assert_frame_equal(first, again)
    row = headroom(gust)
    assert row["bound_linear_model_g"] <= row["its_gains_in_linear_model_g"]
    assert row["oracle_flown_g"] == pytest.approx(flown["peak_dnz_g"], rel=0.3)


def test_a_vanishing_mpc_correction_flies_the_lqr_in_the_linear_model(
        setup: tuple[object, PreviewLQRPolicy, OracleProblem]) -> None:
    from agents.preview_mpc import PreviewMPCPolicy

    env, policy, problem = setup
    quiet = PreviewMPCPolicy.from_env(env, max_correction=1e-9)
    assert linear_closed_loop(problem, quiet) == pytest.approx(linear_closed_loop(problem, policy), abs=1e-6)
    free = PreviewMPCPolicy.from_env(env)
    assert np.isfinite(linear_closed_loop(problem, free)) and free.failures == 0
