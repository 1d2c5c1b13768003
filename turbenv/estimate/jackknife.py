"""How well a record identifies the stability derivatives: a time-blocked jackknife of the fuzzy models.

The quasi-steady derivatives at the record's opening trim (:func:`~turbenv.estimate.identify.trim_inputs`) are
fitted again with each of ``n_blocks`` equal time blocks of the record left out of the final fit (the passes
before it, the first pass and the α fusion, are done once on the whole record:
:func:`~turbenv.estimate.identify.two_pass_fitter`). The jackknife standard error of a derivative ``d``,

    se = sqrt((n - 1) / n · Σ_k (d_k - mean(d_k))²),

measures how much it rests on one stretch of the record. A derivative is *identified* when
``2 se <= tolerance · |d|`` (tolerance 20 %, the accuracy the validation asks of it): a record without the
excitation (an elevator that does not move, one gust) leaves the value to the regularisation, not the data, and
the blocks then disagree. Time blocks, not shuffled rows: neighbouring samples of a 1 Hz-filtered record are not
independent, and a shuffled jackknife would understate the spread.

A spread cannot show a bias that every block shares. The one the identification knows of is the attenuation of
the α derivatives by the vane's noise where α is fitted by least squares, without the instrument (a record
whose C_Z model carries too little of α to be inverted for it, :data:`~turbenv.estimate.identify.MIN_FUSION_R2`):
the least-squares slope is scaled by the reliability ratio λ = var(α) / var(vane) of its regressor, and the C_Z
model's R² is at most λ when α explains C_Z. Below ``1 - tolerance`` it no longer bounds the attenuation within
the tolerance, and the α derivatives are then not called identified, whatever their spread
(:attr:`DerivativeSpread.reliability`).

The other is the pitch rate's: without rate gyros q is the pitch attitude differentiated, and the attitude's
noise can be much of what the other regressors leave of q. Its partial reliability ratio
(:func:`~turbenv.estimate.reliability.rate_reliability`, the identification's ``q_reliability``) bounds the
attenuation of C_mq, and the C_m derivatives correlated with q inherit it (C_mδe through an autopilot that
moves the elevator with q, C_mα through the pitching that α drives): below ``1 - tolerance`` the C_m
derivatives are not called identified either.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from turbenv.estimate.identify import trim_inputs, two_pass_fitter
from turbenv.estimate.reconstruct import Reconstruction

DERIVATIVES: tuple[str, ...] = ("CL_alpha", "Cm_alpha", "Cm_elev")
"""The derivatives the validation compares with JSBSim's (names of ``FuzzyAerodynamics.stability_derivatives``)."""
ALPHA_DERIVATIVES: tuple[str, ...] = ("CL_alpha", "Cm_alpha")
"""Derivatives with respect to α: attenuated by the vane's noise where α is fitted by least squares."""
PITCH_DERIVATIVES: tuple[str, ...] = ("Cm_alpha", "Cm_elev")
"""Derivatives of the C_m model: biased with C_mq by the noise of the pitch-rate regressor."""
TOLERANCE = 0.2
N_BLOCKS = 5


@dataclass(frozen=True)
class DerivativeSpread:
    """A derivative fitted on the whole record and with each time block left out.

    Attributes
    ----------
    value
        Fitted on the whole record (per rad).
    blocks
        Fitted with block k left out, k = 0..n-1.
    reliability
        A lower bound of the reliability ratio of the derivative's regressors (module docstring): the least of
        the C_Z model's training R² for an α derivative fitted by least squares on the vane's α (1 for an
        instrumented α) and, for a C_m derivative, the partial reliability ratio of q; 1 otherwise.
    """

    value: float
    blocks: tuple[float, ...]
    reliability: float = 1.0

    @property
    def se(self) -> float:
        """Jackknife standard error (module docstring)."""
        d = np.asarray(self.blocks)
        n = d.size
        return float(math.sqrt((n - 1) / n * float(np.sum((d - d.mean()) ** 2))))

    @property
    def relative_se(self) -> float:
        """``se / |value|`` (inf for a zero value)."""
        return self.se / abs(self.value) if self.value else math.inf

    def identified(self, tolerance: float = TOLERANCE) -> bool:
        """Whether ``2 se <= tolerance |value|`` and ``reliability >= 1 - tolerance``."""
        return not self.doubts(tolerance)

    def doubts(self, tolerance: float = TOLERANCE) -> list[str]:
        """Why the derivative is not identified (empty if it is), in words."""
        out = []
        if max(abs(self.value), *map(abs, self.blocks)) <= 1e-9:  # zero to rounding: nothing to fit it to
            return ["its input never varies in the record"]
        if not 2.0 * self.se <= tolerance * abs(self.value):
            out.append(f"2 se = {200.0 * self.relative_se:.0f} % of the value > {100.0 * tolerance:.0f} %")
        if self.reliability < 1.0 - tolerance:
            out.append(f"its regressors' reliability {self.reliability:.2f} < {1.0 - tolerance:.2f}")
        return out


def block_edges(t: np.ndarray, n_blocks: int) -> np.ndarray:
    """``n_blocks + 1`` edges splitting the time span of ``t`` into equal blocks (the last edge past the end)."""
    if n_blocks < 2:
        raise ValueError(f"a jackknife needs at least 2 blocks, got {n_blocks}")
    edges = np.linspace(float(t[0]), float(t[-1]), n_blocks + 1)
    edges[-1] = np.nextafter(edges[-1], np.inf)
    return edges


def derivative_jackknife(rec: Reconstruction, n_blocks: int = N_BLOCKS, n_alpha_mf: int = 5,
                         names: Sequence[str] = DERIVATIVES) -> dict[str, DerivativeSpread]:
    """The quasi-steady ``names`` at the opening trim, whole record and each of ``n_blocks`` time blocks left out."""
    fit = two_pass_fitter(rec, n_alpha_mf, quasi_steady=True)
    at = trim_inputs(rec)
    models = fit(holdout=False)
    whole = models.stability_derivatives(at)
    edges = block_edges(rec.t, n_blocks)
    left_out = [fit(holdout=False, exclude_s=(float(a), float(b))).stability_derivatives(at)
                for a, b in itertools.pairwise(edges)]
    alpha_reliability = 1.0 if models.metadata.get("alpha_instrumented") else float(models.scores["CZ"]["r2_train"])
    q_reliability = float(models.metadata.get("q_reliability", 1.0))

    def reliability(name: str) -> float:
        return min(alpha_reliability if name in ALPHA_DERIVATIVES else 1.0,
                   q_reliability if name in PITCH_DERIVATIVES else 1.0)

    return {name: DerivativeSpread(float(whole[name][0]), tuple(float(d[name][0]) for d in left_out),
                                   reliability(name))
            for name in names}
