"""A small reusable JSBSim plant around a bundled jet transport (default the 737): trim, wind, controls, state, SI.

The aircraft folder is copied to a temporary directory with the ``<input port=...>`` elements of the model
file removed, so that loading it binds no socket; nothing else in the model changes.

The other models' surfaces and their measured conventions are in :mod:`turbenv.jsbsim.models`; frame timing,
load factor, wind, inertia, configuration and initial-condition wind below hold for them as well.

Conventions verified by experiment (jsbsim 1.3.3, 737 trimmed at 33,000 ft, Mach 0.78, heading 090)
-----------------------------------------------------------------------------------------------
Frame timing
    ``run()`` first integrates (Propagate is the first model of the frame), then evaluates atmosphere, wind,
    FCS, auxiliary values, aerodynamics and forces at the *new* state. After a ``run()`` all properties refer
    to the same instant ``simulation/sim-time-sec`` — except ``accelerations/Nz``, which the auxiliary model
    computes from the *previous* frame's accelerations: after frame k it equals exactly the specific force of
    frame k-1. The wind and controls set before a ``run()`` therefore act at the instant that run ends on.
Load factor
    ``accelerations/Nz`` reads +0.9926 in trimmed level flight (positive up at 1 g in this version;
    ``accelerations/n-pilot-z-norm`` reads -0.9926), and lags one frame. This plant does not use it: the load
    factors are the specific force of the current frame, ``n = F / (m g0)`` from ``forces/fb{x,y,z}-total-lbs``
    (aero + thrust, gravity excluded) and ``inertia/weight-lbs`` (= m g0): ``nx = Fx/W``, ``ny = Fy/W``,
    ``nz = -Fz/W``, body axes at the CG. Level flight gives nz = 0.9926, not 1 (gravity at altitude,
    Earth rotation and path curvature); a real accelerometer reads the same.
Elevator
    ``fcs/elevator-cmd-norm`` -0.1 moves ``fcs/elevator-pos-rad`` by -0.03 rad and raises the pitching moment
    (+85,000 lbf ft after one frame) and lowers the lift (C_Lde = +0.2): positive position = trailing edge
    down = nose-down moment, the FDR contract's sign. ``elev = elevator-pos-rad``.
Aileron
    ``fcs/aileron-cmd-norm`` +0.1 gives left-aileron-pos +0.035 rad, right-aileron-pos -0.035 rad and a
    positive (right-wing-down) rolling moment of +66,000 lbf ft. JSBSim surface positions are trailing edge
    down positive, so the contract's aileron (right aileron trailing edge down, left-rolling moment) is
    ``ail = right-aileron-pos-rad`` (= -left-aileron-pos-rad).
Rudder
    ``fcs/rudder-cmd-norm`` +0.1 gives ``fcs/rudder-pos-rad`` +0.035 and a yawing moment of -181,000 lbf ft
    (nose left): the contract's rudder (trailing edge left, nose-left moment) is ``rud = rudder-pos-rad``. The
    model's yaw damper adds ``r`` (rad/s, gain 1 above Mach 0.11) to the normalised rudder command; the
    recorded rudder is the surface, damper included.
Wind
    ``atmosphere/wind-{north,east,down}-fps`` give the velocity the air moves *to*, down positive: wind-down
    -10 ft/s raises alpha by 0.748 deg (= atan(10/765)); wind-east +10 ft/s on heading 090 lowers the true
    airspeed by 10 ft/s; wind-north +10 ft/s on heading 090 gives beta +0.748 deg. Hence
    ``wind-down = -wind_up``. They are set before every ``run()``.
Inertia
    ``get_mass_balance().get_J()`` is the inertia matrix used by the equations of motion; its (1,3) element is
    +19,109 slug ft^2 for the loaded 737 (8,000 from the model plus the fuel tanks): a pure rolling moment
    gives rdot/pdot = -0.0096 = -J13/Izz. With the contract's tensor ``[[ixx, 0, -ixz], ...]``,
    ``ixz = -J13``.
Configuration
    The model loads with the landing gear down (``gear/gear-pos-norm`` = 1, C_D + 0.015): trimmed that way at
    33,000 ft, Mach 0.78 the throttle is 0.95. The plant retracts gear, flaps and spoilers before trimming
    (throttle 0.79, N1 85 %, alpha 2.64 deg, elevator -3.84 deg).
Initial-condition wind
    ``run_ic()`` resets the wind to the initial condition's (whose sign is reversed in this version), so the
    plant trims in still air and restarts with ground velocity = air velocity + wind and the wind set through
    ``atmosphere/``; three integration-suspended runs then recompute forces, accelerations and alpha-dot with
    the wind (:meth:`JsbsimPlant.evaluate`). The translational-rate integrator (Adams-Bashforth 2) still holds
    the still-air derivative of ``run_ic()``, so the first step is taken with rectangular Euler. Measured with
    a 100 ft/s tailwind, first frame / second frame: alpha changes by -9.4e-6 / -9.4e-6 deg and nz by
    -1.8e-6 / -1.7e-6 g (without the Euler step: +2.75e-3 deg and +5.5e-4 g in the first frame).
"""

from __future__ import annotations

import re
import shutil
import tempfile
from pathlib import Path
from types import TracebackType
from typing import Any

import numpy as np

from turbenv.jsbsim.models import SURFACES_737, Surface, aircraft_model
from turbenv.jsbsim.state import FT, LB, LBF, LBF_FT, PSF, RANKINE, SLUG, JsbsimTrim, PlantState

__all__ = ["SURFACES_737", "JsbsimPlant", "Surface"]  # the surface types are re-exported from models


#: commands and positions set to 0 before trimming: cruise configuration (gear up, flaps and spoilers in)
_CLEAN_CONFIGURATION = (
    "gear/gear-cmd-norm", "gear/gear-pos-norm", "fcs/flap-cmd-norm", "fcs/flap-pos-norm",
    "fcs/speedbrake-cmd-norm", "fcs/spoiler-cmd-norm",
)  # fmt: skip

#: PlantState field -> (JSBSim property or tuple of properties, factor to SI)
_STATE_PROPERTIES: dict[str, tuple[str | tuple[str, ...], float]] = {
    "time_s": ("simulation/sim-time-sec", 1.0),
    "lat_rad": ("position/lat-geod-rad", 1.0),
    "lon_rad": ("position/long-gc-rad", 1.0),
    "alt_geom_m": ("position/h-sl-ft", FT),
    "alt_pressure_m": ("atmosphere/pressure-altitude", FT),
    "uvw_mps": (("velocities/u-fps", "velocities/v-fps", "velocities/w-fps"), FT),
    "v_ned_mps": (("velocities/v-north-fps", "velocities/v-east-fps", "velocities/v-down-fps"), FT),
    "phi_rad": ("attitude/phi-rad", 1.0),
    "theta_rad": ("attitude/theta-rad", 1.0),
    "psi_rad": ("attitude/psi-rad", 1.0),
    "pqr_rps": (("velocities/p-rad_sec", "velocities/q-rad_sec", "velocities/r-rad_sec"), 1.0),
    "alpha_rad": ("aero/alpha-rad", 1.0),
    "beta_rad": ("aero/beta-rad", 1.0),
    "tas_mps": ("velocities/vtrue-fps", FT),
    "cas_mps": ("velocities/vc-fps", FT),
    "mach": ("velocities/mach", 1.0),
    "qbar_pa": ("aero/qbar-psf", PSF),
    "sat_k": ("atmosphere/T-R", RANKINE),
    "wind_ned_mps": (tuple(f"atmosphere/total-wind-{a}-fps" for a in ("north", "east", "down")), FT),
    "aero_force_n": (tuple(f"forces/fb{a}-aero-lbs" for a in "xyz"), LBF),
    "aero_moment_nm": (tuple(f"moments/{a}-aero-lbsft" for a in "lmn"), LBF_FT),
    "thrust_n": ("forces/fbx-prop-lbs", LBF),
    "mass_kg": ("inertia/mass-slugs", SLUG),
    "throttle": ("fcs/throttle-cmd-norm[0]", 1.0),
}


def _copy_aircraft(root: Path, model: str, into: Path) -> None:
    """Copy ``aircraft/<model>`` into ``into/aircraft/<model>`` with the socket ``<input port=...>`` removed."""
    source = root / "aircraft" / model
    target = into / "aircraft" / model
    shutil.copytree(source, target)
    path = target / f"{model}.xml"
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"<input\s[^>]*\bport\s*=[^>]*/>", "", text)
    text = re.sub(r"<input\s[^>]*\bport\s*=[^>]*[^/]>.*?</input>", "", text, flags=re.S)
    if re.search(r"<input\s[^>]*\bport\s*=", text):
        raise RuntimeError(f"could not remove the socket inputs of {path}")
    path.write_text(text, encoding="utf-8")


class JsbsimPlant:
    """A JSBSim FDM of a bundled aircraft (default the 737), stepped at a fixed rate.

    Parameters
    ----------
    dt_s
        Integration step, s (default 1/120).
    model
        Aircraft folder name under JSBSim's ``aircraft`` directory, a key of
        :data:`~turbenv.jsbsim.models.MODELS` (whose entry describes its FCS).

    Use as a context manager or call :meth:`close` to delete the temporary aircraft copy.
    """

    def __init__(self, dt_s: float = 1.0 / 120.0, model: str = "737") -> None:
        import jsbsim  # deferred: the jsbsim extra

        self.surfaces: dict[str, Surface] = aircraft_model(model).surfaces
        self.dt_s = float(dt_s)
        self.model = model
        self.jsbsim_version = str(jsbsim.__version__)
        root = Path(jsbsim.get_default_root_dir())
        self._tmp = Path(tempfile.mkdtemp(prefix="turbenv-jsbsim-"))
        _copy_aircraft(root, model, self._tmp)
        jsbsim.FGJSBBase().debug_lvl = 0  # no banner on stdout
        self.fdm = jsbsim.FGFDMExec(str(self._tmp), None)
        self.fdm.set_debug_level(0)
        self.fdm.set_engine_path(str(root / "engine"))
        self.fdm.set_systems_path(str(root / "systems"))
        if not self.fdm.load_model(model):
            raise RuntimeError(f"JSBSim could not load aircraft {model!r}")
        self.fdm.set_dt(self.dt_s)
        self.aircraft_dir = self._tmp / "aircraft" / model
        self.engine_dir = root / "engine"
        self.n_engines = int(self.fdm.get_propulsion().get_num_engines())
        self._nodes: dict[str, Any] = {}
        self._wind_fps = (0.0, 0.0, 0.0)
        self._euler_steps = 0
        self.trim_point: JsbsimTrim | None = None

    # -- raw property access -------------------------------------------------------------------------------
    def _node(self, name: str) -> Any:  # a jsbsim property node
        node = self._nodes.get(name)
        if node is None:
            node = self.fdm.get_property_manager().get_node(name, True)
            self._nodes[name] = node
        return node

    def __getitem__(self, name: str) -> float:
        return self._node(name).get_double_value()

    def __setitem__(self, name: str, value: float) -> None:
        self._node(name).set_double_value(float(value))

    @property
    def time_s(self) -> float:
        """Simulation time, s."""
        return self["simulation/sim-time-sec"]

    # -- set-up --------------------------------------------------------------------------------------------
    def trim(
        self,
        altitude_ft: float = 33000.0,
        mach: float = 0.78,
        heading_deg: float = 90.0,
        *,
        latitude_deg: float = 40.0,
        longitude_deg: float = -100.0,
        wind_ned_mps: tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> JsbsimTrim:
        """Trim in straight level flight in still air, then restart in ``wind_ned_mps`` with no jolt.

        The restart keeps the trimmed air-relative state: ground velocity = air velocity + wind (module text).

        Raises
        ------
        RuntimeError
            If JSBSim's trim fails.
        """
        f = self.fdm
        for name, value in (
            ("ic/h-sl-ft", altitude_ft),
            ("ic/lat-geod-deg", latitude_deg),
            ("ic/long-gc-deg", longitude_deg),
            ("ic/psi-true-deg", heading_deg),
            ("ic/mach", mach),
            ("ic/gamma-deg", 0.0),
        ):
            f[name] = value
        for name in _CLEAN_CONFIGURATION:  # the model starts with the gear down
            f[name] = 0.0
        self.set_wind_ned_fps(0.0, 0.0, 0.0)
        f.run_ic()
        f["propulsion/set-running"] = -1
        try:
            f["simulation/do_simple_trim"] = 1
        except Exception as exc:  # jsbsim raises its own TrimFailureError
            raise RuntimeError(f"JSBSim trim failed at {altitude_ft} ft, Mach {mach}: {exc}") from exc
        s = self.state()
        self.trim_point = JsbsimTrim(
            altitude_ft,
            mach,
            heading_deg,
            s.alpha_rad,
            s.theta_rad,
            s.elevator_rad,
            s.aileron_rad,
            s.rudder_rad,
            s.throttle,
        )
        self._restart(np.asarray(wind_ned_mps, dtype=float) / FT)
        return self.trim_point

    def _restart(self, wind_fps: np.ndarray) -> None:
        """Re-initialise at the current state with ground velocity = air velocity + wind, then settle."""
        f = self.fdm
        air = np.array([f["velocities/v-north-fps"], f["velocities/v-east-fps"], f["velocities/v-down-fps"]])
        keep = {
            "ic/lat-geod-deg": f["position/lat-geod-deg"],
            "ic/long-gc-deg": f["position/long-gc-deg"],
            "ic/h-sl-ft": f["position/h-sl-ft"],
            "ic/psi-true-deg": f["attitude/psi-deg"],
            "ic/theta-deg": f["attitude/theta-deg"],
            "ic/phi-deg": f["attitude/phi-deg"],
            "ic/vn-fps": air[0] + wind_fps[0],
            "ic/ve-fps": air[1] + wind_fps[1],
            "ic/vd-fps": air[2] + wind_fps[2],
            "ic/p-rad_sec": f["velocities/p-rad_sec"],
            "ic/q-rad_sec": f["velocities/q-rad_sec"],
            "ic/r-rad_sec": f["velocities/r-rad_sec"],
        }
        for name, value in keep.items():
            f[name] = value
        f.run_ic()
        self.set_wind_ned_fps(*wind_fps)
        self.evaluate(3)
        self._euler_steps = 1

    def evaluate(self, runs: int = 3) -> None:
        """Re-evaluate the model ``runs`` times at the current state and inputs with integration suspended.

        Time does not advance. Forces, accelerations and auxiliary values are recomputed; the auxiliary model
        takes alpha-dot from the previous evaluation's accelerations and the aerodynamics the induced drag from
        the previous evaluation's lift, so a few evaluations make them consistent.
        """
        self._apply_wind()
        self.fdm.suspend_integration()
        try:
            for _ in range(runs):
                self.fdm.run()
        finally:
            self.fdm.resume_integration()

    # -- inputs --------------------------------------------------------------------------------------------
    def set_wind_ned_fps(self, north: float, east: float, down: float) -> None:
        """Wind in JSBSim's own terms (ft/s, down positive), applied before every run."""
        self._wind_fps = (float(north), float(east), float(down))

    def set_wind(self, north_mps: float, east_mps: float, up_mps: float) -> None:
        """Wind the air moves with, m/s: north, east, **up** positive (applied before every run)."""
        self.set_wind_ned_fps(north_mps / FT, east_mps / FT, -up_mps / FT)

    @property
    def wind_ned_fps(self) -> tuple[float, float, float]:
        """The wind applied before every run, JSBSim's terms (ft/s, north, east, down)."""
        return self._wind_fps

    def _apply_wind(self) -> None:
        n, e, d = self._wind_fps
        self["atmosphere/wind-north-fps"] = n
        self["atmosphere/wind-east-fps"] = e
        self["atmosphere/wind-down-fps"] = d

    def set_controls(
        self,
        *,
        elevator_rad: float | None = None,
        aileron_rad: float | None = None,
        rudder_rad: float | None = None,
        throttle: float | None = None,
    ) -> None:
        """Command the surfaces (contract signs, rad) and the throttle (0..1, all engines); None leaves one as is.

        The FCS clips each command to the surface range; the rudder command excludes the yaw damper, which adds.
        """
        for key, value in (("elevator", elevator_rad), ("aileron", aileron_rad), ("rudder", rudder_rad)):
            if value is not None:
                s = self.surfaces[key]
                self[s.command] = s.normalised(value) - self[s.trim]
        if throttle is not None:
            for k in range(self.n_engines):
                self[f"fcs/throttle-cmd-norm[{k}]"] = float(np.clip(throttle, 0.0, 1.0))

    # -- stepping ------------------------------------------------------------------------------------------
    def step(self) -> None:
        """Advance one frame (the wind and controls set so far act at the new instant)."""
        self._apply_wind()
        if self._euler_steps > 0:
            key = "simulation/integrator/rate/translational"
            method = self[key]
            self[key] = 1  # rectangular Euler
            self.fdm.run()
            self[key] = method
            self._euler_steps -= 1
        else:
            self.fdm.run()

    # -- outputs -------------------------------------------------------------------------------------------
    def state(self) -> PlantState:
        """The current state (see :class:`PlantState`)."""
        values: dict[str, Any] = {
            name: tuple(self[p] * scale for p in props) if isinstance(props, tuple) else self[props] * scale
            for name, (props, scale) in _STATE_PROPERTIES.items()
        }
        weight = self["inertia/weight-lbs"]
        fx, fy, fz = (self[f"forces/fb{a}-total-lbs"] for a in "xyz")
        engines = range(self.n_engines)
        return PlantState(
            **values,
            n_g=(fx / weight, fy / weight, -fz / weight),
            **{f"{k}_rad": s.sign * self[s.position] for k, s in self.surfaces.items()},
            n1_pct=tuple(self[f"propulsion/engine[{k}]/n1"] for k in engines),
            fuel_flow_kgps=tuple(self[f"propulsion/engine[{k}]/fuel-flow-rate-pps"] * LB for k in engines),
        )

    # -- lifetime ------------------------------------------------------------------------------------------
    def close(self) -> None:
        """Delete the temporary aircraft copy (the FDM stays usable until garbage-collected)."""
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> JsbsimPlant:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
