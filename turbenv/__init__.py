"""turbenv: vertical wind from flight-data-recorder data, and a Gymnasium plunge-mitigation environment.

The Python API, in the order of a flight's analysis:

>>> from turbenv import estimate_wind, load_aircraft, read_fdr  # doctest: +SKIP
>>> est = estimate_wind(read_fdr("fdr.csv"), load_aircraft("aircraft.json"))  # doctest: +SKIP
>>> est.to_frame()  # time_s, wind_up_mps (positive up), its band, ...  # doctest: +SKIP

- :func:`read_fdr` -- an FDR interchange CSV (or a mapped export) into a validated :class:`FdrRecord`.
- :func:`load_aircraft` -- the aircraft file into an :class:`Aircraft`.
- :func:`estimate_wind` -- the whole method: :class:`WindEstimate` (``EstimateConfig`` for its settings).
- :func:`reconstruct` -- steps 1-4 only (biases, coefficients, thrust); :func:`fit_aero` -- the fuzzy models.
- :class:`TurbulencePlungeEnv`, :class:`TurbulencePlungeVectorEnv` -- the Gymnasium environments
  (``gymnasium.make("turbenv/TurbulencePlunge-v0")`` after ``import turbenv``).

Names are imported on first use, so ``import turbenv`` stays light.

Sub-packages (the architecture, one concern each):

- :mod:`turbenv.fdr` -- reading and validating the FDR interchange CSV.
- :mod:`turbenv.aircraft` -- the aircraft file (mass, inertia, geometry, engines).
- :mod:`turbenv.atmosphere` -- ISA and airspeed conversions.
- :mod:`turbenv.dynamics` -- the one 6-DOF right-hand side and its integrators.
- :mod:`turbenv.wind` -- wind fields, turbulence and gust generators.
- :mod:`turbenv.aero` -- fuzzy-logic aerodynamic models and the thrust model.
- :mod:`turbenv.estimate` -- the wind estimator (bias analysis, reconstruction, damped integration).
- :mod:`turbenv.synth` -- synthetic FDRs from JSBSim (the independent truth).
- :mod:`turbenv.jsbsim` -- JSBSim's aircraft (the jsbsim extra): the truth flights' plant, and the JSBSim env's.
- :mod:`turbenv.envs` -- Gymnasium environments.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from turbenv._lazy import lazy_exports

__version__ = "0.1.0"

if TYPE_CHECKING:  # pragma: no cover
    from turbenv.aero.aerodynamics import FuzzyAerodynamics
    from turbenv.aircraft import Aircraft, load_aircraft
    from turbenv.envs.plunge import TurbulencePlungeEnv
    from turbenv.envs.plunge_vector import TurbulencePlungeVectorEnv
    from turbenv.estimate import fit_aero
    from turbenv.estimate.reconstruct import Reconstruction, reconstruct
    from turbenv.estimate.wind import EstimateConfig, WindEstimate, estimate_wind
    from turbenv.fdr import FdrRecord, read_fdr
    from turbenv.jsbsim.env import TurbulencePlungeJSBSimEnv

#: public name -> the module that defines it (imported on first access)
_LAZY: dict[str, str] = {
    "read_fdr": "turbenv.fdr",
    "FdrRecord": "turbenv.fdr",
    "load_aircraft": "turbenv.aircraft",
    "Aircraft": "turbenv.aircraft",
    "estimate_wind": "turbenv.estimate.wind",
    "EstimateConfig": "turbenv.estimate.wind",
    "WindEstimate": "turbenv.estimate.wind",
    "reconstruct": "turbenv.estimate.reconstruct",
    "Reconstruction": "turbenv.estimate.reconstruct",
    "fit_aero": "turbenv.estimate",
    "FuzzyAerodynamics": "turbenv.aero.aerodynamics",
    "TurbulencePlungeEnv": "turbenv.envs.plunge",
    "TurbulencePlungeVectorEnv": "turbenv.envs.plunge_vector",
    "TurbulencePlungeJSBSimEnv": "turbenv.jsbsim.env",
}


__getattr__, __dir__ = lazy_exports(globals(), _LAZY)


__all__ = [
    "Aircraft",
    "EstimateConfig",
    "FdrRecord",
    "FuzzyAerodynamics",
    "Reconstruction",
    "TurbulencePlungeEnv",
    "TurbulencePlungeJSBSimEnv",
    "TurbulencePlungeVectorEnv",
    "WindEstimate",
    "__version__",
    "estimate_wind",
    "fit_aero",
    "load_aircraft",
    "read_fdr",
    "reconstruct",
]

try:  # register the Gymnasium environments (turbenv/TurbulencePlunge-v0)
    from turbenv.envs import register_envs as _r

    _r()
except ImportError:  # pragma: no cover - gymnasium is a core dependency
    pass
