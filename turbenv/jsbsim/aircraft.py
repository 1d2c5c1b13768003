"""What the JSBSim model itself says: its mass properties and geometry, and its stability derivatives at trim.

:func:`aircraft_from_jsbsim` reads mass (``inertia/mass-slugs``), the inertia matrix the equations of motion use
(``get_mass_balance().get_J()``, fuel tanks included; ``ixz = -J13``, see :mod:`turbenv.jsbsim.plant`), ``S``,
``b``, ``c`` (``metrics/Sw-sqft``, ``bw-ft``, ``cbarw-ft``) from the loaded FDM, the engine count from the
propulsion model, and each engine's sea-level static thrust from its engine file (``<milthrust>`` times the
``MilThrust`` table at Mach 0 and density altitude 0, where the file has that table). It also records, as
turbenv extras, the mean thrust point relative to the CG in body axes and where the data came from.

:func:`jsbsim_derivatives` differentiates the model's aerodynamics at the current state without advancing it:
with integration suspended (:meth:`JsbsimPlant.evaluate`), the air-relative velocity in body axes is rotated by
+-``dalpha`` in the plane of symmetry, at constant airspeed and sideslip, by a wind chosen for the purpose, and
the elevator command is stepped by +-``delevator``. Central differences of

- ``C_L = (-Fz cos(alpha) + Fx sin(alpha)) / (q S)`` (aero forces in body axes, lift normal to the air velocity)
- ``C_m = M / (q S c)`` (aero pitching moment about the CG, ``moments/m-aero-lbsft``)

over the perturbation actually applied (alpha and ``fcs/elevator-pos-rad`` read back) give ``C_L_alpha``,
``C_m_alpha``, ``C_L_de``, ``C_m_de`` per radian: the static derivatives, at zero alpha-dot and pitch rate.
Two details of JSBSim matter. The induced drag uses the lift of the previous evaluation
(``aero/cl-squared``), so each perturbed condition is evaluated again (three times in all); the later
evaluations see an alpha-dot made from the previous one's accelerations, so the model's alpha-dot moment terms
are subtracted (read from their own properties). Without the repeated evaluation C_m_alpha comes out 5 % too
negative (the induced-drag slope acts on the 1.5 m vertical offset of the aerodynamic reference point above
the CG). The plant's wind and controls are restored and re-evaluated afterwards.

``Cm_alpha_motion`` and ``Cm_de_motion`` keep the alpha-dot terms: the derivatives *as flown*, at fixed pitch
rate with the alpha-dot that the perturbation's own accelerations give. JSBSim's alpha-dot
(``aero/alphadot-rad_sec``) is the kinematic one, made from the body accelerations, so along any flight it is
fixed by alpha, q and the controls through the normal force (d(alpha-dot)/d(alpha) = -q S (C_L_alpha + C_D) /
(m V) at fixed q), and flight data cannot tell the C_m_alpha-dot term's share of the moment from C_m_alpha's:
a quasi-steady model of the data holds the sum (on the 737 at cruise 5 % less negative than the static
C_m_alpha; a least-squares line through JSBSim's own states and moments agrees with it to 1 %:
``validation/validate_aero.py``). The gust's own alpha rate moves nothing in JSBSim's moment.
"""

from __future__ import annotations

import warnings
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from turbenv.aircraft.model import Aircraft
from turbenv.jsbsim.plant import JsbsimPlant
from turbenv.jsbsim.state import FT, LBF, PSF, SLUG, SLUG_FT2

INCH = 0.0254


def _array(getter: Callable[[], object]) -> np.ndarray:
    """A plain ndarray of what a jsbsim matrix getter returns (a numpy.matrix, which numpy deprecates)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        return np.array(np.asarray(getter(), dtype=float))


@dataclass(frozen=True)
class AeroDerivatives:
    """Stability and control derivatives of the model at one condition, per radian; moments about the CG.

    ``Cm_alpha``, ``Cm_de``: static (alpha-dot terms removed); ``Cm_alpha_motion``, ``Cm_de_motion``: as flown,
    with the kinematic alpha-dot the perturbation's accelerations give (module text)."""

    CL_alpha: float
    Cm_alpha: float
    CL_de: float
    Cm_de: float
    Cm_alpha_motion: float
    Cm_de_motion: float
    alpha_rad: float
    mach: float
    qbar_pa: float


def _static_thrust_n(engine_file: Path) -> float:
    root = ET.parse(engine_file).getroot()
    mil = root.findtext("milthrust")
    if mil is None:
        raise ValueError(f"{engine_file} has no <milthrust>")
    factor = 1.0
    for fn in root.iter("function"):
        if fn.get("name") == "MilThrust":
            rows = [r.split() for r in fn.findtext("table/tableData", "").strip().splitlines()]
            altitudes = np.array(rows[0], dtype=float)
            mach0 = next(np.array(r[1:], dtype=float) for r in rows[1:] if float(r[0]) == 0.0)
            factor = float(np.interp(0.0, altitudes, mach0))
    return float(mil) * factor * LBF


def aircraft_from_jsbsim(plant: JsbsimPlant, name: str | None = None) -> Aircraft:
    """The :class:`~turbenv.aircraft.model.Aircraft` of the plant's model as loaded now (SI; see module text)."""
    j = _array(plant.fdm.get_mass_balance().get_J) * SLUG_FT2
    model = ET.parse(plant.aircraft_dir / f"{plant.model}.xml").getroot()
    engines = model.findall("propulsion/engine")
    thrusts = [_static_thrust_n(plant.engine_dir / f"{e.get('file')}.xml") for e in engines]
    if len(set(thrusts)) > 1:
        raise ValueError("engines of different static thrust are not representable in the aircraft file")
    cg = np.array([plant["inertia/cg-x-in"], plant["inertia/cg-y-in"], plant["inertia/cg-z-in"]])
    points = []
    for e in engines:
        loc = e.find("thruster/location")
        xyz = np.array([float(loc.findtext(axis)) for axis in ("x", "y", "z")])
        points.append(np.array([cg[0] - xyz[0], xyz[1] - cg[1], cg[2] - xyz[2]]) * INCH)  # structural -> body
    extra = {
        "engines.thrust_point_body_m": [round(float(v), 4) for v in np.mean(points, axis=0)],
        "source": f"JSBSim {plant.jsbsim_version} aircraft/{plant.model}, as loaded at trim",
    }
    return Aircraft(
        name=name or f"JSBSim {plant.model}",
        mass_kg=plant["inertia/mass-slugs"] * SLUG,
        ixx=float(j[0, 0]),
        iyy=float(j[1, 1]),
        izz=float(j[2, 2]),
        ixz=float(-j[0, 2]),
        wing_area_m2=plant["metrics/Sw-sqft"] * FT * FT,
        span_m=plant["metrics/bw-ft"] * FT,
        chord_m=plant["metrics/cbarw-ft"] * FT,
        engine_count=len(engines),
        max_thrust_n=thrusts[0] if thrusts else 0.0,
        extra=extra,
    )


def alphadot_functions(plant: JsbsimPlant) -> list[str]:
    """Names of the model's pitching-moment functions that depend on alpha-dot (excluded from C_m_alpha).

    Raises
    ------
    ValueError
        If a force or another moment depends on alpha-dot (not handled here).
    """
    names = []
    model = ET.parse(plant.aircraft_dir / f"{plant.model}.xml").getroot()
    for axis in model.iter("axis"):
        for fn in axis.findall("function"):
            if any("alphadot" in (prop.text or "") for prop in fn.iter("property")):
                if axis.get("name") != "PITCH":
                    raise ValueError(f"alpha-dot term {fn.get('name')} on axis {axis.get('name')} is not supported")
                names.append(fn.get("name"))
    return names


def _coefficients(plant: JsbsimPlant, alphadot_terms: list[str]) -> tuple[float, float, float, float, float]:
    """(alpha, C_L, C_m without its alpha-dot terms, C_m with them, elevator) of the current evaluation."""
    qs = plant["aero/qbar-psf"] * plant["metrics/Sw-sqft"]
    alpha = plant["aero/alpha-rad"]
    fx, fz = plant["forces/fbx-aero-lbs"], plant["forces/fbz-aero-lbs"]
    cl = (-fz * np.cos(alpha) + fx * np.sin(alpha)) / qs
    moment = plant["moments/m-aero-lbsft"]
    static = moment - sum(plant[name] for name in alphadot_terms)
    elevator = plant.surfaces["elevator"]
    qsc = qs * plant["metrics/cbarw-ft"]
    return alpha, cl, static / qsc, moment / qsc, elevator.sign * plant[elevator.position]


def jsbsim_derivatives(plant: JsbsimPlant, dalpha_rad: float = 0.005, delevator_rad: float = 0.003) -> AeroDerivatives:
    """``C_L_alpha``, ``C_m_alpha``, ``C_L_de``, ``C_m_de`` and the as-flown ``Cm_alpha_motion``,
    ``Cm_de_motion`` (per rad) of the model at the plant's current state.

    Each perturbed condition is evaluated three times (module text): the model's induced drag uses the lift of
    the previous evaluation (``aero/cl-squared``); the alpha-dot the later evaluations see (from the previous
    one's accelerations) is removed from the static derivatives by subtracting the model's alpha-dot moment
    terms (:func:`alphadot_functions`) and kept in the as-flown ones.
    Three unperturbed evaluations then restore forces, accelerations and alpha-dot. The state is not advanced;
    at a trim point the continuation is unchanged to round-off.
    """
    wind0 = plant.wind_ned_fps
    elevator = plant.surfaces["elevator"]
    cmd0 = plant[elevator.command]
    gain = elevator.gain_at(elevator.sign * plant[elevator.position])  # the local slope (asymmetric ranges)
    terms = alphadot_functions(plant)
    uvw = np.array([plant["velocities/u-fps"], plant["velocities/v-fps"], plant["velocities/w-fps"]])
    air = np.array([plant["velocities/u-aero-fps"], plant["velocities/v-aero-fps"], plant["velocities/w-aero-fps"]])
    vt, alpha0, beta = np.linalg.norm(air), plant["aero/alpha-rad"], plant["aero/beta-rad"]
    tb2l = _array(plant.fdm.get_propagate().get_Tl2b).T
    base = (plant["aero/qbar-psf"] * PSF, plant["velocities/mach"])

    samples = {}
    try:
        for sign in (1.0, -1.0):
            a = alpha0 + sign * dalpha_rad
            air_new = vt * np.array([np.cos(a) * np.cos(beta), np.sin(beta), np.sin(a) * np.cos(beta)])
            plant.set_wind_ned_fps(*(tb2l @ (uvw - air_new)))
            plant.evaluate(3)
            samples[("alpha", sign)] = _coefficients(plant, terms)
            plant.set_wind_ned_fps(*wind0)
            plant.evaluate(3)
        for sign in (1.0, -1.0):
            plant[elevator.command] = cmd0 + sign * delevator_rad / gain
            plant.evaluate(3)
            samples[("de", sign)] = _coefficients(plant, terms)
            plant[elevator.command] = cmd0
            plant.evaluate(3)
    finally:
        plant.set_wind_ned_fps(*wind0)
        plant[elevator.command] = cmd0
        plant.evaluate(3)

    (a_p, cl_ap, cm_ap, mm_ap, _), (a_m, cl_am, cm_am, mm_am, _) = samples[("alpha", 1.0)], samples[("alpha", -1.0)]
    (_, cl_ep, cm_ep, mm_ep, e_p), (_, cl_em, cm_em, mm_em, e_m) = samples[("de", 1.0)], samples[("de", -1.0)]
    return AeroDerivatives(
        CL_alpha=float((cl_ap - cl_am) / (a_p - a_m)),
        Cm_alpha=float((cm_ap - cm_am) / (a_p - a_m)),
        CL_de=float((cl_ep - cl_em) / (e_p - e_m)),
        Cm_de=float((cm_ep - cm_em) / (e_p - e_m)),
        Cm_alpha_motion=float((mm_ap - mm_am) / (a_p - a_m)),
        Cm_de_motion=float((mm_ep - mm_em) / (e_p - e_m)),
        alpha_rad=alpha0,
        mach=base[1],
        qbar_pa=base[0],
    )
