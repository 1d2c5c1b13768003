"""The wind estimator: C. E. Lan's method on a flight-data-recorder record.

The steps, one module each:

- :mod:`~turbenv.estimate.reconstruct` -- steps 1-4: a common time base, smoothing, bias analysis, the
  aerodynamic coefficients from the recorded accelerations and the thrust model
  (:func:`turbenv.reconstruct`; the module keeps the name, so the function is not re-exported here).
- :mod:`~turbenv.estimate.identify` -- step 5: the Takagi-Sugeno fuzzy models fitted to the record
  (:func:`fit_aero`).
- :mod:`~turbenv.estimate.integrate` -- step 6: the damped 6-DOF integration that gives the motion's own
  angle of attack.
- :mod:`~turbenv.estimate.wind` -- steps 7-8: the vertical wind, its uncertainty band (:func:`estimate_wind`).

Everything is imported on first use, so ``import turbenv.estimate`` is cheap and pulls in no plotting.

Examples
--------
>>> from turbenv import estimate_wind, load_aircraft, read_fdr  # doctest: +SKIP
>>> est = estimate_wind(read_fdr("fdr.csv"), load_aircraft("aircraft.json"))  # doctest: +SKIP
>>> est.to_frame().to_csv("wind.csv", index=False)  # doctest: +SKIP
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from turbenv._lazy import lazy_exports

if TYPE_CHECKING:  # pragma: no cover
    from turbenv.aero.aerodynamics import FuzzyAerodynamics
    from turbenv.aircraft.model import Aircraft
    from turbenv.estimate.reconstruct import Reconstruction, ReconstructionConfig
    from turbenv.estimate.wind import EstimateConfig, WindEstimate, estimate_wind
    from turbenv.fdr.record import FdrRecord

#: public name -> the module that defines it (imported on first access)
_LAZY: dict[str, str] = {
    "estimate_wind": "turbenv.estimate.wind",
    "EstimateConfig": "turbenv.estimate.wind",
    "WindEstimate": "turbenv.estimate.wind",
    "Reconstruction": "turbenv.estimate.reconstruct",
    "ReconstructionConfig": "turbenv.estimate.reconstruct",
}


def fit_aero(
    record: FdrRecord,
    aircraft: Aircraft,
    n_alpha_mf: int = 5,
    quasi_steady: bool = False,
    single_pass: bool = False,
    freeze: tuple[str, ...] = (),
) -> FuzzyAerodynamics:
    """Fit the six fuzzy-logic aerodynamic models of a record, as ``turbenv fit-aero`` does.

    Parameters
    ----------
    record : FdrRecord
        The flight, from :func:`turbenv.read_fdr`.
    aircraft : Aircraft
        Its aircraft file, from :func:`turbenv.load_aircraft`.
    n_alpha_mf : int, default 5
        Membership functions on the angle of attack.
    quasi_steady : bool, default False
        Leave out the unsteady inputs (α̇, k₁, β̇, k₂).
    single_pass : bool, default False
        Least squares on the vane's α only, without the second, instrumental-variable pass.
    freeze : tuple of str, default ()
        Model inputs left out of every model that has them (e.g. ``("qbar",)`` where a record flown at one
        altitude does not separate q̄ from Mach: ``FuzzyAerodynamics.speed_warning``).

    Returns
    -------
    FuzzyAerodynamics
        The models; ``.save(path)`` writes the model file the env and ``turbenv replay`` read.
    """
    from turbenv.estimate.identify import fit_aerodynamics, fit_two_pass
    from turbenv.estimate.reconstruct import reconstruct

    rec = reconstruct(record, aircraft)
    fit = fit_aerodynamics if single_pass else fit_two_pass
    return fit(rec, n_alpha_mf, quasi_steady=quasi_steady, freeze=tuple(freeze))


__getattr__, __dir__ = lazy_exports(globals(), _LAZY)


__all__ = [
    "EstimateConfig",
    "Reconstruction",
    "ReconstructionConfig",
    "WindEstimate",
    "estimate_wind",
    "fit_aero",
]
