"""The six FDR-derived fuzzy-logic aerodynamic models with the paper's input sets (method.md step 5).

Longitudinal models C_X, C_Z, C_m = f(α, α̇, q, k₁, β, δe, M, p, q̄); lateral-directional models
C_Y, C_l, C_n = f(α, β, φ, p, r, k₂, δa, δr, M, α̇, β̇). Inputs are SI (rad, rad/s, Pa); α and β are the
aerodynamic (total) angles. k₁ and k₂ are reduced frequencies of the α and φ variation,
k = ω l/(2V) with ω = |ẋ|/A and A the local amplitude of x (see
:func:`turbenv.estimate.kinematics.reduced_frequency`), l = c̄ for k₁ and b for k₂: they let the models
represent aerodynamic lag, as in Lan's fuzzy-logic modelling.

The models are fitted on the samples where the angle of attack was actually measured (the vane's own
sample times), so that a slow vane is never paired with interpolated values. Derivatives (the integrator's
f_α, Z_α̇, Y_β̇, and the control derivatives) are central differences of the fitted models.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from turbenv.aero.fuzzy import FuzzyModel, load_models, save_models
from turbenv.aero.holdout import blocked_holdout
from turbenv.errors import InputError

LONGITUDINAL_INPUTS: tuple[str, ...] = ("alpha", "alpha_dot", "q", "k1", "beta", "elev", "mach", "p", "qbar")
LATERAL_INPUTS: tuple[str, ...] = (
    "alpha", "beta", "phi", "p", "r", "k2", "ail", "rud", "mach", "alpha_dot", "beta_dot",
)
COEFFICIENTS: dict[str, tuple[str, ...]] = {
    "CX": LONGITUDINAL_INPUTS, "CZ": LONGITUDINAL_INPUTS, "Cm": LONGITUDINAL_INPUTS,
    "CY": LATERAL_INPUTS, "Cl": LATERAL_INPUTS, "Cn": LATERAL_INPUTS,
}
ALL_INPUTS: tuple[str, ...] = tuple(dict.fromkeys(LONGITUDINAL_INPUTS + LATERAL_INPUTS))
#: unsteady inputs whose effect is frozen out of a model when the data cannot separate it from the others
FREEZABLE: tuple[str, ...] = ("alpha_dot", "k1", "beta_dot", "k2")
VIF_LIMIT = 10.0
#: the flight condition's inputs: in a record flown at one altitude q̄ = γ p M² / 2 moves with M alone
SPEED_INPUTS: tuple[str, ...] = ("mach", "qbar")
DRIFT_PERIOD_S = 600.0


def drift_basis(time_s: np.ndarray, period_s: float = DRIFT_PERIOD_S) -> np.ndarray:
    """Legendre polynomials of time, degree 1 to ``ceil(span / period_s)``: a slow drift over the record.

    The pitching moment about the c.g. drifts as the c.g. moves with the fuel burned (not recorded), and the
    trim elevator drifts with it; a model free to explain the drift by the elevator would take the trim's
    slow change for control power. One degree per ``period_s`` of record (a linear trend for a record of
    up to 10 min) leaves the derivatives to the motion the turbulence and the controls excite.
    """
    t = np.asarray(time_s, dtype=float)
    span = float(t.max() - t.min())
    degree = max(1, math.ceil(span / period_s))
    x = 2.0 * (t - t.min()) / span - 1.0 if span > 0 else np.zeros_like(t)
    return np.polynomial.legendre.legvander(x, degree)[:, 1:]


def variance_inflation(X: np.ndarray) -> np.ndarray:
    """Variance inflation factor of every column of X: 1 / (1 - R²) of regressing it on the others.

    The diagonal of the inverse correlation matrix; a constant column gets inf -- also one constant to rounding
    (an elevator that never moves, low-passed), whose correlations would be rounding's.
    """
    std = X.std(axis=0)
    live = std > 1e-10 * np.maximum(np.abs(X.mean(axis=0)), 1.0)
    vif = np.full(X.shape[1], np.inf)
    if live.sum() == 1:
        vif[live] = 1.0
    elif live.any():
        corr = np.atleast_2d(np.corrcoef(X[:, live], rowvar=False))
        vif[live] = np.diag(np.linalg.pinv(corr))
    return vif


def unknown_inputs(names: tuple[str, ...]) -> list[str]:
    """The entries of ``names`` that are no model's input (not in :data:`ALL_INPUTS`)."""
    return [name for name in names if name not in ALL_INPUTS]


def _factory(names: tuple[str, ...], n_alpha: int, membership: str) -> FuzzyModel:
    return FuzzyModel(names, premise={"alpha": n_alpha}, membership=membership)


def inputs_matrix(inputs: Mapping[str, Any] | pd.DataFrame, names: tuple[str, ...]) -> np.ndarray:
    """Stack the named inputs (arrays or scalars, broadcast) into an (n, d) matrix in ``names`` order."""
    cols = np.broadcast_arrays(*[np.atleast_1d(np.asarray(inputs[n], dtype=float)) for n in names])
    return np.column_stack(cols)


@dataclass
class FuzzyAerodynamics:
    """Six fuzzy-logic coefficient models and what they were fitted on.

    Attributes
    ----------
    models
        ``"CX"``, ``"CY"``, ``"CZ"``, ``"Cl"``, ``"Cm"``, ``"Cn"`` -> fitted :class:`FuzzyModel`.
    metadata
        JSON-ready facts: the aircraft, the thrust model, the trim condition of the record, the scores.
    """

    models: dict[str, FuzzyModel]
    metadata: dict[str, Any] = field(default_factory=dict)

    # ------------------------------------------------------------------ fitting
    @classmethod
    def fit_frame(
        cls,
        frame: pd.DataFrame | Mapping[str, pd.DataFrame],
        rows: np.ndarray | None = None,
        n_alpha_mf: int = 5,
        membership: str = "gaussian",
        holdout_fraction: float = 0.25,
        metadata: dict[str, Any] | None = None,
        quasi_steady: bool = False,
        holdout: bool = True,
        reference: pd.DataFrame | Mapping[str, pd.DataFrame] | None = None,
        instruments: pd.DataFrame | Mapping[str, pd.DataFrame] | None = None,
        drifting: tuple[str, ...] = (),
        only: tuple[str, ...] | None = None,
        weights: Mapping[str, np.ndarray] | None = None,
        freeze: tuple[str, ...] = (),
    ) -> FuzzyAerodynamics:
        """Fit the six models on ``frame`` (columns :data:`ALL_INPUTS` and the coefficients), rows ``rows``.

        Each model's held-out score is measured first by a time-blocked hold-out; the model kept is then
        refitted on all rows. An unsteady input (:data:`FREEZABLE`) whose variance inflation factor in the data
        exceeds :data:`VIF_LIMIT` is frozen out of that model (its training column set to 0, so the model
        ignores it): α̇ is nearly collinear with q and α in ordinary flight, and a model allowed to use it
        splits the α effect arbitrarily between them (Klein & Morelli's combined q/α̇ derivative problem).
        ``quasi_steady=True`` freezes all of them: the models then give the quasi-steady derivatives that a
        stability-derivative table (or JSBSim's) lists. ``holdout=False`` skips the held-out scores (NaN).
        ``reference`` (rows as ``frame``; any of the coefficient columns) scores the held-out predictions
        against a noise-free reference too (``r2_test_reference``, see :func:`blocked_holdout`).
        ``instruments`` (rows and columns as ``frame``, noisy inputs replaced by independent measurements of
        them) fits every model by instrumental variables (:mod:`turbenv.aero.ridge`). Each of ``frame``,
        ``reference`` and ``instruments`` may instead map every coefficient name to its own frame (models
        identified on different rows or with differently filtered data). ``drifting``: the coefficients whose
        data carry a slow drift the model must not explain (:func:`drift_basis` of the frame's ``time_s``).
        ``only``: fit these coefficients alone (each model is fitted on its own, so they come out as in a full
        fit); the result then answers :meth:`coefficient` and :meth:`derivative` for them only -- for an
        intermediate pass that needs one model, not for saving. ``weights``: coefficient name -> row weights of
        that model's fit (rows as its frame; e.g. the C_m model's
        :func:`~turbenv.estimate.reliability.excitation_weights`); the scores stay unweighted. ``freeze``: inputs
        frozen out of every model that has them, as the unsteady ones are (e.g. ``("qbar",)`` for a record
        flown at one altitude, where q̄ follows Mach: :meth:`speed_warning`).
        """

        unknown = unknown_inputs(freeze)
        if unknown:
            raise ValueError(f"cannot freeze {', '.join(unknown)}: the models' inputs are {', '.join(ALL_INPUTS)}")

        def own(x: Any, coef: str) -> Any:
            x = x[coef] if isinstance(x, Mapping) else x
            return x.iloc[rows] if x is not None and rows is not None else x

        models, scores, frozen, speed = {}, {}, {}, {}
        for coef, names in COEFFICIENTS.items():
            if only is not None and coef not in only:
                continue
            data, reference_c, instruments_c = own(frame, coef), own(reference, coef), own(instruments, coef)
            X = inputs_matrix(data, names)
            y = data[coef].to_numpy()
            Z = None if instruments_c is None else inputs_matrix(instruments_c, names)
            vif = variance_inflation(X)
            if all(name in names for name in SPEED_INPUTS):
                speed[coef] = {name: round(float(min(vif[names.index(name)], 1e12)), 1) for name in SPEED_INPUTS}
            for k, name in enumerate(names):
                if name in freeze or (name in FREEZABLE and (quasi_steady or vif[k] > VIF_LIMIT)):
                    X[:, k] = 0.0
                    if Z is not None:
                        Z[:, k] = 0.0
                    frozen.setdefault(coef, {})[name] = round(float(min(vif[k], 1e12)), 1)
            ref = reference_c[coef].to_numpy() if reference_c is not None and coef in reference_c else None
            drift = drift_basis(data["time_s"].to_numpy()) if coef in drifting else None
            w = None if weights is None or coef not in weights else np.asarray(weights[coef], dtype=float)
            if w is not None and rows is not None:
                w = w[rows]
            ho = (blocked_holdout(X, y, lambda names=names: _factory(names, n_alpha_mf, membership),
                                  holdout_fraction=holdout_fraction, reference=ref, instruments=Z, nuisance=drift,
                                  sample_weight=w)
                  if holdout
                  else dict.fromkeys(("r2_test", "r_test", "r2_test_reference", "r2_test_target_reference"), np.nan))
            model = _factory(names, n_alpha_mf, membership).fit(X, y, sample_weight=w, instruments=Z, nuisance=drift)
            scores[coef] = {"r2_train": float(model.r2(X, y)), "r2_test": float(ho["r2_test"]),
                            "r2_test_reference": float(ho["r2_test_reference"]),
                            "r2_test_target_reference": float(ho["r2_test_target_reference"]),
                            "R_train": float(model.score(X, y)), "R_test": float(ho["r_test"]),
                            "n_samples": int(len(y))}
            models[coef] = model
        meta = dict(metadata or {})
        meta["scores"] = scores
        meta["frozen_inputs"] = frozen
        meta["speed_vif"] = speed
        meta["drift_removed"] = [c for c in COEFFICIENTS if c in drifting]
        meta["inputs"] = {k: list(v) for k, v in COEFFICIENTS.items()}
        return cls(models, meta)

    def speed_warning(self) -> str | None:
        """A sentence saying that the record does not separate the models' slopes in Mach and q̄ (both inputs'
        variance inflation factors above :data:`VIF_LIMIT` in a model that was fitted on both), or None."""
        frozen = self.metadata.get("frozen_inputs", {})
        entangled = {c: v for c, v in self.metadata.get("speed_vif", {}).items()
                     if all(v.get(n, 0.0) > VIF_LIMIT and n not in frozen.get(c, {}) for n in SPEED_INPUTS)}
        if not entangled:
            return None
        worst = min(entangled.values(), key=lambda v: min(v.values()))
        return (f"Mach and q̄ move together in this record (variance inflation factors {worst['mach']:g} and "
                f"{worst['qbar']:g} in {', '.join(entangled)}): the models' separate slopes in them are not "
                "identified, and a plant built from them (the env) extrapolates those slopes as airspeed and "
                "altitude change, in its phugoid above all (the env says when that diverges)")

    # ------------------------------------------------------------------ evaluation
    def coefficient(self, name: str, inputs: Mapping[str, Any]) -> np.ndarray:
        """One coefficient at the given inputs (mapping of input name -> array or scalar)."""
        return self.models[name].predict(inputs_matrix(inputs, COEFFICIENTS[name]))

    def coefficients(self, inputs: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """All six coefficients at the given inputs."""
        lon = inputs_matrix(inputs, LONGITUDINAL_INPUTS)
        lat = inputs_matrix(inputs, LATERAL_INPUTS)
        return {c: self.models[c].predict(lon if COEFFICIENTS[c] is LONGITUDINAL_INPUTS else lat) for c in COEFFICIENTS}

    def derivative(self, coef: str, wrt: str, inputs: Mapping[str, Any], step: float | None = None) -> np.ndarray:
        """∂coef/∂wrt by central differences of the fitted model (per SI unit of ``wrt``)."""
        names = COEFFICIENTS[coef]
        if wrt not in names:
            return np.zeros(np.broadcast_shapes(*[np.shape(inputs[n]) for n in names]) or (1,))
        return self.models[coef].derivative(inputs_matrix(inputs, names), wrt, step)

    def integrator_derivatives(self, inputs: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """The derivatives of Eqs. (20)-(22), (26)-(27): C_Xα, C_Zα, C_Xα̇, C_Zα̇, C_Yβ, C_Yβ̇ (α̇, β̇ in rad/s)."""
        return {
            "CX_alpha": self.derivative("CX", "alpha", inputs),
            "CZ_alpha": self.derivative("CZ", "alpha", inputs),
            "CX_alpha_dot": self.derivative("CX", "alpha_dot", inputs),
            "CZ_alpha_dot": self.derivative("CZ", "alpha_dot", inputs),
            "CY_beta": self.derivative("CY", "beta", inputs),
            "CY_beta_dot": self.derivative("CY", "beta_dot", inputs),
        }

    def stability_derivatives(self, inputs: Mapping[str, Any]) -> dict[str, np.ndarray]:
        """C_Lα, C_mα, C_mq, C_mδe, C_lδa, C_nδr, C_nβ, C_lβ at the inputs (per rad, per rad/s for rates).

        C_L = -C_Z cos α + C_X sin α, so C_Lα = -C_Zα cos α + C_Z sin α + C_Xα sin α + C_X cos α.
        """
        al = np.asarray(inputs["alpha"], dtype=float)
        cx, cz = self.coefficient("CX", inputs), self.coefficient("CZ", inputs)
        cxa, cza = self.derivative("CX", "alpha", inputs), self.derivative("CZ", "alpha", inputs)
        return {
            "CL_alpha": -cza * np.cos(al) + cz * np.sin(al) + cxa * np.sin(al) + cx * np.cos(al),
            "Cm_alpha": self.derivative("Cm", "alpha", inputs),
            "Cm_q": self.derivative("Cm", "q", inputs),
            "Cm_elev": self.derivative("Cm", "elev", inputs),
            "CZ_elev": self.derivative("CZ", "elev", inputs),
            "Cl_ail": self.derivative("Cl", "ail", inputs),
            "Cn_rud": self.derivative("Cn", "rud", inputs),
            "Cl_beta": self.derivative("Cl", "beta", inputs),
            "Cn_beta": self.derivative("Cn", "beta", inputs),
        }

    @property
    def scores(self) -> dict[str, dict[str, float]]:
        return self.metadata.get("scores", {})

    # ------------------------------------------------------------------ files
    def save(self, path: str | Path) -> None:
        """Write the six models and the metadata to one versioned JSON file (atomically); a score that was not
        measured (NaN: no hold-out, no reference) is written as null and read back as NaN."""
        meta = dict(self.metadata)
        if "scores" in meta:
            meta["scores"] = {c: {k: None if isinstance(v, float) and math.isnan(v) else v for k, v in s.items()}
                              for c, s in meta["scores"].items()}
        save_models(path, self.models, meta)

    @classmethod
    def load(cls, path: str | Path) -> FuzzyAerodynamics:
        """Read a file written by :meth:`save`; a corrupt or incomplete file raises InputError."""
        models, meta = load_models(path)
        missing = [c for c in COEFFICIENTS if c not in models]
        if missing:
            raise InputError(f"the model file lacks the coefficient model(s) {', '.join(missing)}", path, "models")
        for c, names in COEFFICIENTS.items():
            if tuple(models[c].input_names) != names:
                raise InputError(f"model {c} has inputs {list(models[c].input_names)}, expected {list(names)}",
                                 path, f"models.{c}")
        if isinstance(meta.get("scores"), dict):
            meta["scores"] = {c: {k: math.nan if v is None else v for k, v in s.items()} if isinstance(s, dict) else s
                              for c, s in meta["scores"].items()}
        return cls({c: models[c] for c in COEFFICIENTS}, meta)
