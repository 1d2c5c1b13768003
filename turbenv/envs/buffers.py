"""The preallocated buffers of the compiled step (:mod:`turbenv.envs.stepper`) for one env or N of them."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from turbenv.envs import kernel as K
from turbenv.envs import stepper as S
from turbenv.envs.scenario import WindTrack

if TYPE_CHECKING:
    from turbenv.envs.plunge import TurbulencePlungeEnv


def env_config(env: TurbulencePlungeEnv, max_steps: int | None) -> np.ndarray:
    """The ``ecfg`` vector of :mod:`turbenv.envs.stepper` for ``env`` (its trim, channels, reward and limits)."""
    plant = env.plant if env.compiled else env.model_plant  # an outside plant: the fuzzy model's tables
    n_ch, preview = len(env.channels), env._preview
    if n_ch > S.MAX_CHANNELS:
        raise ValueError(f"at most {S.MAX_CHANNELS} channels")
    e = np.zeros(S.E_PREVIEW + preview.size)
    e[S.E_DT], e[S.E_H], e[S.E_NAIR] = env.dt, env.h, env.substeps
    e[S.E_SCHEME] = S.SCHEME_EXACT if env.integrator == "exact" else S.SCHEME_REFERENCE
    e[S.E_NCH], e[S.E_NPREV], e[S.E_WIND_DT] = n_ch, preview.size, env.wind_dt
    e[S.E_THRUST_FULL] = plant.thrust_model.full_thrust_n
    e[S.E_MAX_STEPS] = np.inf if max_steps is None else max_steps
    e[S.E_N_FILES] = len(env.tracks)
    w, lim = env.weights, env.limits
    e[S.E_W:S.E_W + 7] = w.nz, w.altitude, w.pitch, w.roll, w.control, w.control_rate, w.termination
    e[S.E_LIM:S.E_LIM + 5] = lim.nz_min, lim.nz_max, lim.alpha_max_deg, lim.roll_max_deg, lim.altitude_loss_ft
    trim, ref = env.trim.state, env._ref
    e[S.E_REF:S.E_REF + 10] = ref[0], ref[1], trim[1], 0.0, trim[6], 0.0, ref[2], 0.0, 0.0, 0.0
    e[S.E_SCALE:S.E_SCALE + 10] = env._scales
    e[S.E_TRIM_THRUST] = trim[K.THRUST]
    for j, ch in enumerate(env.channels):
        c = S.E_CH + 5 * j
        e[c:c + 5] = ch.command_index, ch.centre, ch.half_range, ch.low, ch.high
        e[S.E_THROTTLE_CH + j] = float(ch.name == "throttle")
    e[S.E_TRIM:S.E_TRIM + K.N_AUG] = trim
    e[S.E_TRIM_CMD:S.E_TRIM_CMD + K.N_ACT] = env.trim.command
    e[S.E_TRIM_THROTTLE] = env.trim.throttle
    e[S.E_PREVIEW:] = preview
    return e


class EnvBuffers:
    """State, actions, observations and outputs of ``n`` aircraft of ``env``, and the wind tables they read.

    Parameters
    ----------
    env
        The env whose plant, trim, channels, reward and limits the compiled step uses.
    n
        Number of aircraft (rows).
    max_steps
        Truncation after this many steps (None: only the end of the wind record).
    """

    def __init__(self, env: TurbulencePlungeEnv, n: int, max_steps: int | None = None) -> None:
        plant = env.plant if env.compiled else env.model_plant  # an outside plant: the fuzzy model's tables
        self.prm, self.atm, self.floats, self.ints = plant.prm, plant.atm, plant.floats, plant.ints
        self.ecfg = env_config(env, max_steps)
        n_ch, n_obs = len(env.channels), env.observation_space.shape[0]
        self.st = np.zeros((n, S.N_ST))
        self.st[:, S.S_PIECES] = 1
        self.actions = np.zeros((n, n_ch))
        self.obs = np.zeros((n, n_obs), dtype=np.float32)
        self.out = np.zeros((n, S.N_OUT))
        pieces = max(t.table.shape[0] for t in env.tracks)
        self.tables = np.zeros((len(env.tracks), pieces, 4))
        for i, track in enumerate(env.tracks):
            self.tables[i, :track.table.shape[0]] = track.table
        self._track_tables = [t.table for t in env.tracks]
        self.extra = np.zeros((1, 1, 4))  # rows' own tracks (turbulence, gusts), allocated when first needed
        reach = None if max_steps is None else max_steps * env.dt + (float(env._preview[-1]) if env._preview.size
                                                                      else 0.0)
        self._reach = None if reach is None else int(np.floor(reach / env.wind_dt)) + 2
        """Pieces of a row's own track kept: those an episode of ``max_steps`` can reach (None: all)."""
        self.work = K.workspace(self.ints)

    def set_wind(self, i: int, wind: WindTrack, n_steps: int) -> None:
        """Row ``i`` replays ``wind`` for ``n_steps`` steps (a record's track, or its own copied into ``extra``: the
        pieces an episode can reach, about 0.3 MB per env at the defaults)."""
        row = self.st[i]
        for k, table in enumerate(self._track_tables):
            if wind.table is table:
                row[S.S_TRACK] = k
                break
        else:
            n, pieces = self.st.shape[0], wind.table.shape[0]
            pieces = pieces if self._reach is None else min(pieces, self._reach)
            if self.extra.shape[0] != n or self.extra.shape[1] < pieces:
                grown = np.zeros((n, max(self.extra.shape[1], pieces), 4))
                if self.extra.shape[0] == n:
                    grown[:, :self.extra.shape[1]] = self.extra
                self.extra = grown
            self.extra[i, :pieces] = wind.table[:pieces]
            row[S.S_TRACK] = len(self._track_tables) + i
            row[S.S_T0], row[S.S_GAIN], row[S.S_PIECES] = wind.t0, wind.gain, pieces
            row[S.S_NSTEPS] = n_steps
            return
        row[S.S_T0], row[S.S_GAIN], row[S.S_PIECES] = wind.t0, wind.gain, wind.table.shape[0]
        row[S.S_NSTEPS] = n_steps

    def start(self, mask: np.ndarray, evaluate: bool) -> None:
        """:func:`turbenv.envs.stepper.start_rows` of the ``mask`` rows."""
        S.start_rows(mask, evaluate, self.st, self.tables, self.extra, self.prm, self.ecfg, self.atm, self.floats,
                     self.ints, self.obs, self.out, self.work)

    def rows(self, lo: int, hi: int, phase: int) -> None:
        """:func:`turbenv.envs.stepper.rows` of rows ``lo..hi-1`` under :attr:`actions`."""
        S.rows(lo, hi, phase, *self.arguments())

    def arguments(self) -> tuple[np.ndarray, ...]:
        """The array arguments of :func:`turbenv.envs.stepper.rows` after ``lo, hi, phase`` (the buffers as they
        are now: :meth:`set_wind` may replace ``extra``)."""
        return (self.actions, self.st, self.tables, self.extra, self.prm, self.ecfg, self.atm, self.floats,
                self.ints, self.obs, self.out, self.work)

    def step_parallel(self, chunk: int) -> None:
        """:func:`turbenv.envs.stepper.step_parallel` of every row."""
        S.step_parallel(chunk, self.actions, self.st, self.tables, self.extra, self.prm, self.ecfg, self.atm,
                        self.floats, self.ints, self.obs, self.out)
