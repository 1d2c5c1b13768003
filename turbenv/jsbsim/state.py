"""Units and the plain-data types of the JSBSim plant: :class:`PlantState` and :class:`JsbsimTrim` (SI)."""

from __future__ import annotations

from dataclasses import dataclass

from turbenv.units import FT, KT, LB, LBF, LBF_FT, PSF, RANKINE, SLUG, SLUG_FT2  # noqa: F401  (JSBSim's units)


@dataclass(frozen=True)
class PlantState:
    """The aircraft at one instant, SI units, radians; body axes x forward, y right, z down.

    Velocities ``u, v, w`` and ``v_ned`` are relative to the Earth (ground); ``alpha, beta, tas`` relative to
    the air; body rates relative to the Earth; ``nx, ny, nz`` the specific force over g0 (aero + thrust);
    ``aero_force_n`` / ``aero_moment_nm`` the aerodynamic force and moment, moment about the CG; surfaces in
    the FDR contract's signs; ``wind_ned_mps`` the applied wind, north, east, down.
    """

    time_s: float
    lat_rad: float
    lon_rad: float
    alt_geom_m: float
    alt_pressure_m: float
    uvw_mps: tuple[float, float, float]
    v_ned_mps: tuple[float, float, float]
    phi_rad: float
    theta_rad: float
    psi_rad: float
    pqr_rps: tuple[float, float, float]
    alpha_rad: float
    beta_rad: float
    tas_mps: float
    cas_mps: float
    mach: float
    qbar_pa: float
    sat_k: float
    wind_ned_mps: tuple[float, float, float]
    n_g: tuple[float, float, float]
    aero_force_n: tuple[float, float, float]
    aero_moment_nm: tuple[float, float, float]
    thrust_n: float
    mass_kg: float
    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    throttle: float
    n1_pct: tuple[float, ...]
    fuel_flow_kgps: tuple[float, ...]

    @property
    def nz(self) -> float:
        """Normal load factor, +1 at 1 g."""
        return self.n_g[2]

    @property
    def climb_mps(self) -> float:
        """Rate of climb over the ground, m/s."""
        return -self.v_ned_mps[2]


@dataclass(frozen=True)
class JsbsimTrim:
    """The trimmed condition (still air) and the surfaces / throttle that hold it."""

    altitude_ft: float
    mach: float
    heading_deg: float
    alpha_rad: float
    theta_rad: float
    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    throttle: float
