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
    """

    value: float
    blocks: tuple[float, ...]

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
        """Whether ``2 se <= tolerance |value|``."""
        return 2.0 * self.se <= tolerance * abs(self.value)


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
    whole = fit(holdout=False).stability_derivatives(at)
    edges = block_edges(rec.t, n_blocks)
    left_out = [fit(holdout=False, exclude_s=(float(a), float(b))).stability_derivatives(at)
                for a, b in itertools.pairwise(edges)]
    return {name: DerivativeSpread(float(whole[name][0]), tuple(float(d[name][0]) for d in left_out))
            for name in names}
