"""Control activity of a real cruise: an altitude-hold / pitch-attitude autopilot, wings level, a slow autothrottle,
and small pilot-like doublets.

Loops (all angles rad, surfaces in the FDR contract's signs: elevator TE down and aileron right-TE-down positive)

- Altitude hold: ``theta_cmd = theta_trim + clip(k_h (h_ref - h) - k_hdot hdot, +-theta_max)``.
- Pitch attitude (PID on the elevator): ``de = de_trim + k_theta e + k_i int(e) + k_q q`` with
  ``e = theta - theta_cmd`` (nose above the command -> elevator down), rate-limited like a servo.
- Wings level with a heading hold: ``phi_cmd = clip(k_psi (psi_ref - psi), +-phi_max)``,
  ``da = da_trim + k_phi (phi - phi_cmd) + k_p p`` (right wing low -> positive, left-rolling aileron).
- Rudder: the model's yaw damper only (inside the JSBSim FCS); the rudder command is the trim plus doublets.
- Autothrottle: ``dT = k_m (M_ref - M) + k_mi int(M_ref - M)``, rate-limited to a few %/s, clipped to 0..1.

Gains were tuned on the JSBSim 737 at 33,000 ft, Mach 0.78 (attitude loop bandwidth ~1 rad/s, altitude loop
tens of seconds): after the severe-CAT encounter the attitude settles within seconds and the altitude within
a minute.

Doublets: events at exponentially distributed intervals (mean ``mean_interval_s``); each picks a surface
(elevator, aileron, rudder) and makes a +a / -a square doublet of half-period 1..2 s. The schedule is drawn over
a whole horizon up front, so a shorter flight is a prefix of a longer one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from turbenv.jsbsim.state import JsbsimTrim, PlantState

_SURFACES = ("elevator", "aileron", "rudder")


@dataclass(frozen=True)
class AutopilotGains:
    """Gains and limits of :class:`Autopilot` (SI, radians)."""

    k_h: float = 0.0006  # rad/m
    k_hdot: float = 0.006  # rad/(m/s)
    theta_max: float = np.radians(4.0)
    k_theta: float = 2.5
    k_theta_i: float = 0.6  # 1/s
    k_q: float = 2.0  # s
    elevator_rate: float = np.radians(10.0)  # rad/s
    k_psi: float = 1.0
    phi_max: float = np.radians(8.0)
    k_phi: float = 1.2
    k_p: float = 0.6  # s
    aileron_rate: float = np.radians(20.0)
    k_mach: float = 3.0
    k_mach_i: float = 0.15  # 1/s
    throttle_rate: float = 0.03  # 1/s


@dataclass
class Autopilot:
    """A stateful controller; :meth:`update` returns the surface commands for the next frame."""

    trim: JsbsimTrim
    h_ref_m: float
    psi_ref_rad: float
    gains: AutopilotGains = field(default_factory=AutopilotGains)
    _theta_int: float = 0.0
    _mach_int: float = 0.0
    _elevator: float | None = None
    _aileron: float | None = None
    _throttle: float | None = None

    def update(self, s: PlantState, dt: float) -> tuple[float, float, float, float]:
        """(elevator, aileron, rudder, throttle) for the state ``s``; ``dt`` the time to the next command."""
        g, tr = self.gains, self.trim
        theta_cmd = tr.theta_rad + np.clip(
            g.k_h * (self.h_ref_m - s.alt_pressure_m) - g.k_hdot * s.climb_mps, -g.theta_max, g.theta_max
        )
        e = s.theta_rad - theta_cmd
        self._theta_int = float(np.clip(self._theta_int + e * dt, -0.1, 0.1))
        de = tr.elevator_rad + g.k_theta * e + g.k_theta_i * self._theta_int + g.k_q * s.pqr_rps[1]
        self._elevator = _rate_limit(self._elevator, de, g.elevator_rate * dt)

        dpsi = (self.psi_ref_rad - s.psi_rad + np.pi) % (2.0 * np.pi) - np.pi
        phi_cmd = np.clip(g.k_psi * dpsi, -g.phi_max, g.phi_max)
        da = tr.aileron_rad + g.k_phi * (s.phi_rad - phi_cmd) + g.k_p * s.pqr_rps[0]
        self._aileron = _rate_limit(self._aileron, da, g.aileron_rate * dt)

        dm = tr.mach - s.mach
        self._mach_int = float(np.clip(self._mach_int + dm * dt, -0.5, 0.5))
        thr = float(np.clip(tr.throttle + g.k_mach * dm + g.k_mach_i * self._mach_int, 0.0, 1.0))
        self._throttle = _rate_limit(self._throttle, thr, g.throttle_rate * dt)
        return self._elevator, self._aileron, tr.rudder_rad, self._throttle


def _rate_limit(previous: float | None, target: float, step: float) -> float:
    if previous is None:
        return float(target)
    return float(previous + np.clip(target - previous, -step, step))


@dataclass(frozen=True)
class Doublets:
    """A schedule of pilot doublets: start times, surface index, half-period, amplitude (rad)."""

    start_s: np.ndarray
    surface: np.ndarray
    half_s: np.ndarray
    amplitude_rad: np.ndarray

    @classmethod
    def draw(
        cls,
        rng: np.random.Generator,
        horizon_s: float,
        *,
        mean_interval_s: float = 25.0,
        amplitude_deg: tuple[float, float, float] = (0.4, 1.0, 0.8),
    ) -> Doublets:
        """Draw the schedule over ``[0, horizon_s]`` (a fixed number of draws per event, in time order)."""
        starts, surfaces, halves, amps = [], [], [], []
        t = 10.0
        while True:
            gap, which, half, size, sign = rng.exponential(mean_interval_s), rng.integers(3), *rng.random(3)
            t += gap
            if t > horizon_s:
                break
            starts.append(t)
            surfaces.append(which)
            halves.append(1.0 + half)
            amps.append(np.radians(amplitude_deg[which]) * (0.5 + 0.5 * size) * (1.0 if sign < 0.5 else -1.0))
        return cls(np.array(starts), np.array(surfaces, dtype=int), np.array(halves), np.array(amps))

    def at(self, t: float) -> tuple[float, float, float]:
        """(elevator, aileron, rudder) offsets at time ``t``, rad."""
        out = [0.0, 0.0, 0.0]
        active = (t >= self.start_s) & (t < self.start_s + 2.0 * self.half_s)
        for k in np.flatnonzero(active):
            first_half = t < self.start_s[k] + self.half_s[k]
            out[self.surface[k]] += self.amplitude_rad[k] if first_half else -self.amplitude_rad[k]
        return out[0], out[1], out[2]
