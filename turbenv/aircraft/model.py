"""The aircraft description (mass, inertia, geometry, engines), SI."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(frozen=True)
class Aircraft:
    """Mass properties and reference geometry of an aircraft.

    Attributes
    ----------
    name
        Free text.
    mass_kg
        Mass (overridden by an FDR's ``gw_kg`` where present).
    ixx, iyy, izz, ixz
        Body-axis inertias, kg m^2 (``ixz`` the product of inertia, positive per the usual convention).
    wing_area_m2, span_m, chord_m
        Reference area S, span b and mean aerodynamic chord c.
    engine_count, max_thrust_n
        Number of engines and the static thrust of one engine at sea level, N (0 if not given).
    extra
        Optional keys turbenv understands beyond the contract (thrust tables, thrust line, vane).
    """

    name: str
    mass_kg: float
    ixx: float
    iyy: float
    izz: float
    ixz: float
    wing_area_m2: float
    span_m: float
    chord_m: float
    engine_count: int = 0
    max_thrust_n: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def thrust_point_m(self) -> np.ndarray | None:
        """Point of application of the resultant thrust, body axes from the c.g. (x fwd, y right, z down), m.

        From the optional key ``engines.thrust_point_body_m`` (validated by the loader); ``None`` if not given.
        """
        value = self.extra.get("engines.thrust_point_body_m")
        return None if value is None else np.asarray(value, dtype=float)

    @property
    def inertia(self) -> np.ndarray:
        """The inertia tensor, 3x3, body axes (x fwd, y right, z down)."""
        return np.array(
            [[self.ixx, 0.0, -self.ixz], [0.0, self.iyy, 0.0], [-self.ixz, 0.0, self.izz]], dtype=float
        )

    def with_mass(self, mass_kg: float) -> Aircraft:
        """A copy with another mass (inertias scaled in proportion)."""
        k = mass_kg / self.mass_kg
        return Aircraft(
            self.name, mass_kg, self.ixx * k, self.iyy * k, self.izz * k, self.ixz * k,
            self.wing_area_m2, self.span_m, self.chord_m, self.engine_count, self.max_thrust_n, dict(self.extra),
        )
