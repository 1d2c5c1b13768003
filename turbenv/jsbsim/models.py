"""The bundled JSBSim jet transports turbenv flies, and how each one's FCS maps to the FDR contract's surfaces.

Every fact below was measured with jsbsim 1.3.3 on the trimmed aircraft (gear, flaps and spoilers retracted
before the trim, socket inputs removed, heading 090): each command stepped by +-0.1 from trim and evaluated
once with integration suspended, the surface positions and aerodynamic moments read back. The 737's own are
in :mod:`turbenv.jsbsim.plant`. ``tests/test_synth_models.py`` re-checks the signs on every model.

Common to the 737, A320, B747, 787-8 and MD11
    ``fcs/elevator-cmd-norm`` + ``fcs/pitch-trim-cmd-norm`` drive ``fcs/elevator-pos-rad``; a positive step
    raises the position and gives a nose-down pitching moment: ``elev = elevator-pos-rad``. A positive
    ``fcs/aileron-cmd-norm`` raises ``left-aileron-pos-rad`` (trailing edge down), lowers the right one (not on
    the 787-8) and gives a right-wing-down rolling moment; the aerodynamics read only the *left* position, so
    the recorded aileron (contract: right trailing edge down, left-rolling moment) is
    ``ail = -left-aileron-pos-rad``.
    A positive ``fcs/rudder-cmd-norm`` raises ``fcs/rudder-pos-rad`` and yaws the nose left:
    ``rud = rudder-pos-rad``; each model's yaw damper adds to the command inside the FCS. Every model
    loads with the gear down (``gear/gear-pos-norm`` 1) and flaps and speedbrake at 0; after the plant's
    retraction gear and ``fcs/flap-pos-deg`` read 0 at trim. N1 is ``propulsion/engine[k]/n1`` and fuel flow
    ``propulsion/engine[k]/fuel-flow-rate-pps`` on every engine. A -10 ft/s ``atmosphere/wind-down-fps``
    raises alpha by ``atan(10 / V)`` on each, to 1e-4 deg (0.7481 deg at V = 765.9 ft/s, 0.6926 at 827.2).
A320 (2 x CFM56-5, 25,000 lbf; S 1317 ft^2, b 111.3 ft, c 14.1 ft; 63,960 kg as loaded)
    FL330, Mach 0.78 trims at alpha 2.41 deg, throttle 0.787, N1 85.1 %, fuel flow 1.03 lb/s per engine,
    pitch trim -0.237, elevator -0.107 rad. Its ``aerosurface_scale`` elements are *asymmetric*: elevator
    -25..+35 (gain 0.018), i.e. 0.45 rad per unit of command below zero and 0.63 above; ailerons -20..+15
    (gain 0.02), 0.40 / 0.30 rad per unit. Measured: elevator +-0.1 -> +-0.045 rad (below zero),
    -+299,900 lbf ft; aileron +0.1 -> left +0.030, right -0.040 rad, +205,500 lbf ft; aileron -0.1 -> left
    -0.040, right +0.030, -274,000 lbf ft (the moment follows the left aileron); rudder +0.1 -> +0.0436 rad,
    -746,900 lbf ft (rudder range +-25 deg, yaw damper 2 r - 5 beta). J13 = -2,660 slug ft^2 (ixz = +2,660).
B747 (4 x CF6-80C2-B1F, 58,000 lbf; S 5648 ft^2, b 211.5 ft, c 27.31 ft; 249,970 kg as loaded)
    FL350, Mach 0.85 trims at alpha 2.64 deg, throttle 0.693, N1 78.5 %, fuel flow 1.87 lb/s per engine,
    pitch trim -0.263, elevator -0.092 rad. Elevator range -0.35..+0.175 rad (asymmetric: 0.35 rad per unit
    below zero, 0.175 above), ailerons and rudder +-0.35 rad. Measured: elevator +-0.1 -> +-0.035 rad,
    -+1,249,000 lbf ft; aileron +0.1 -> left +0.035, right -0.035 rad, +755,200 lbf ft; rudder +0.1 ->
    +0.035 rad, -1,055,900 lbf ft (yaw damper 2 r above 11 psf, clipped to +-0.2). J13 = -970,000 slug ft^2.
787-8 (2 x Trent 1000, 66,500 lbf, TSFC 0.27 lb/(lbf h); S 3502 ft^2, b 192 ft, c 38.94 ft; 190,520 kg)
    FL350, Mach 0.85 trims at alpha 1.62 deg, throttle 0.770, N1 83.9 %, fuel flow 1.11 lb/s per engine.
    Elevator +-0.35, ailerons +-0.25, rudder +-0.25 rad (the rudder command sum is clipped to +-0.25 before
    the damper). Measured: elevator +-0.1 -> +-0.035 rad, -+1,082,800 lbf ft; aileron +0.1 -> left *and
    right* +0.025 rad (the model's right aileron is not mirrored; the moment follows the left one),
    +303,600 lbf ft; rudder +0.1 -> +0.025 rad, -424,500 lbf ft. Its inertia (from a YASim solution) is not
    that of a rigid body: ixx + iyy = 0.68 izz as loaded (:func:`turbenv.aircraft.load_aircraft` warns and
    uses it). The engine's TSFC is half the estimator's nominal one: its thrust scale calibrates to about 2.
MD11 (3 x CF6-80C2, 60,200 lbf, centre engine above the CG; S 3648 ft^2, b 169.5 ft, c 21.52 ft; 180,530 kg)
    FL330, Mach 0.82 trims at alpha 2.99 deg, throttle 0.595, N1 71.6 %, fuel flow 1.78 lb/s per engine.
    Elevator -0.35..+0.30 rad (asymmetric), ailerons and rudder +-0.35. Measured: elevator +-0.1 -> +-0.035
    rad, -+600,700 lbf ft; aileron +0.1 -> left +0.035, right -0.035 rad, +405,300 lbf ft; rudder +0.1 ->
    +0.035 rad, -558,800 lbf ft. J13 = 0. As for the 787-8, ixx + iyy = 0.93 izz (the loader warns).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Surface:
    """How one control surface maps to the model's FCS.

    JSBSim's position is ``gain_rad * s`` for a normalised command sum ``s = cmd + trim >= 0`` and
    ``gain_neg_rad * s`` below zero (``gain_neg_rad`` None: the same gain); the contract position is
    ``sign`` times JSBSim's.
    """

    command: str
    trim: str
    position: str
    gain_rad: float
    sign: float
    gain_neg_rad: float | None = None

    def gain_at(self, contract_rad: float) -> float:
        """The slope, rad of contract position per unit of normalised command, at ``contract_rad``."""
        if self.gain_neg_rad is not None and self.sign * contract_rad < 0.0:
            return self.sign * self.gain_neg_rad
        return self.sign * self.gain_rad

    def normalised(self, contract_rad: float) -> float:
        """The normalised command sum ``cmd + trim`` that puts the surface at ``contract_rad``."""
        return contract_rad / self.gain_at(contract_rad)


def _surfaces(elevator: tuple[float, float], aileron: tuple[float, float], rudder: float) -> dict[str, Surface]:
    """The surfaces of a model whose FCS follows the common pattern (module text); gains (above, below zero)."""
    return {
        "elevator": Surface(
            "fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm", "fcs/elevator-pos-rad", elevator[0], 1.0, elevator[1]
        ),
        "aileron": Surface(
            "fcs/aileron-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/left-aileron-pos-rad", aileron[0], -1.0, aileron[1]
        ),
        "rudder": Surface("fcs/rudder-cmd-norm", "fcs/yaw-trim-cmd-norm", "fcs/rudder-pos-rad", rudder, 1.0),
    }


@dataclass(frozen=True)
class AircraftModel:
    """A JSBSim aircraft turbenv can fly: its folder name, FCS surfaces and a cruise condition it trims at."""

    name: str
    surfaces: dict[str, Surface]
    cruise_altitude_ft: float
    cruise_mach: float
    description: str


#: the 737 FCS (aerosurface_scale ranges of 737.xml); contract signs per :mod:`turbenv.jsbsim.plant`
SURFACES_737: dict[str, Surface] = {
    "elevator": Surface("fcs/elevator-cmd-norm", "fcs/pitch-trim-cmd-norm", "fcs/elevator-pos-rad", 0.3, 1.0),
    "aileron": Surface("fcs/aileron-cmd-norm", "fcs/roll-trim-cmd-norm", "fcs/left-aileron-pos-rad", 0.35, -1.0),
    "rudder": Surface("fcs/rudder-cmd-norm", "fcs/yaw-trim-cmd-norm", "fcs/rudder-pos-rad", 0.35, 1.0),
}

#: the models turbenv has verified (module text), by JSBSim folder name
MODELS: dict[str, AircraftModel] = {
    m.name: m
    for m in (
        AircraftModel("737", SURFACES_737, 33000.0, 0.78, "Boeing 737, 2 x CFM56"),
        AircraftModel("A320", _surfaces((0.018 * 35, 0.018 * 25), (0.02 * 15, 0.02 * 20), 0.01745 * 25), 33000.0,
                      0.78, "Airbus A320, 2 x CFM56-5"),
        AircraftModel("B747", _surfaces((0.175, 0.35), (0.35, 0.35), 0.35), 35000.0, 0.85,
                      "Boeing 747, 4 x CF6-80C2-B1F"),
        AircraftModel("787-8", _surfaces((0.35, 0.35), (0.25, 0.25), 0.25), 35000.0, 0.85,
                      "Boeing 787-8, 2 x Trent 1000"),
        AircraftModel("MD11", _surfaces((0.3, 0.35), (0.35, 0.35), 0.35), 33000.0, 0.82,
                      "McDonnell Douglas MD-11, 3 x CF6-80C2"),
    )
}  # fmt: skip


def aircraft_model(name: str) -> AircraftModel:
    """The :class:`AircraftModel` called ``name``.

    Raises
    ------
    ValueError
        If turbenv has no verified description of that JSBSim model.
    """
    model = MODELS.get(name)
    if model is None:
        raise ValueError(f"unknown JSBSim model {name!r}; choose from {', '.join(MODELS)}")
    return model
