"""Putting a multi-rate record on the base clock, honestly.

Every channel is fitted with its own cubic smoothing spline on its own sample times
(:func:`scipy.interpolate.make_smoothing_spline`), then evaluated -- value and time derivatives -- on the base
clock. The smoothing parameter follows each channel's noise: it is chosen by generalised cross-validation (GCV,
:func:`gcv_lam`). A slow channel is not made to look fast: between its samples the spline is a cubic, with no
information added, and :attr:`Smoothed.rate_hz` records the rate it came from. Angles that wrap (heading) are
unwrapped first. Derivatives are taken of the smoothing spline only, never of raw samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline, make_interp_spline, make_smoothing_spline

from turbenv.fdr.record import Channel


@dataclass(frozen=True)
class Smoothed:
    """A channel smoothed and evaluated on the base clock.

    Attributes
    ----------
    name, rate_hz
        Channel name and its own sample rate.
    spline
        The smoothing spline (callable on any time; ``spline.derivative(k)`` for derivatives).
    lam
        Smoothing parameter used.
    residual_rms
        RMS of (sample - spline) at the samples: the channel's noise as seen by the smoother.
    """

    name: str
    rate_hz: float
    spline: BSpline
    lam: float
    residual_rms: float

    def __call__(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        return self.spline(t, nu)


def _rss_and_trace(t: np.ndarray, y: np.ndarray, lams: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """RSS and tr H of the smoother for each of ``lams`` (frequency domain, see :func:`gcv_scores`)."""
    n = t.size
    dt = float(np.median(np.diff(t)))
    yd = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    spec = np.abs(np.fft.rfft(yd)) ** 2
    weight = np.full(spec.size, 2.0)
    weight[0] = 1.0
    if n % 2 == 0:
        weight[-1] = 1.0
    omega4 = (2.0 * np.pi * np.fft.rfftfreq(n, dt)) ** 4
    H = 1.0 / (1.0 + np.atleast_1d(lams)[:, None] * dt * omega4[None, :])
    return ((1.0 - H) ** 2 * spec * weight).sum(axis=1) / n, (H * weight).sum(axis=1)


def gcv_scores(t: np.ndarray, y: np.ndarray, lams: np.ndarray) -> np.ndarray:
    """GCV(lam) = n RSS / (n - tr H)^2 of a cubic smoothing spline of uniform samples, for each of ``lams``.

    On a uniform grid of spacing Δ the smoothing spline acts, away from the ends, as the filter
    H(ω) = 1 / (1 + lam Δ ω^4); RSS and tr H are evaluated in the frequency domain from one FFT of the linearly
    detrended samples. GCV estimates the mean squared error of predicting a sample left out of the fit (noise
    included), so it compares smoothers with different degrees of freedom fairly, where the in-sample RSS does
    not.
    """
    n = t.size
    rss, trace = _rss_and_trace(t, y, lams)
    return n * rss / np.maximum(n - trace, 1e-9) ** 2


def gcv_lam(t: np.ndarray, y: np.ndarray) -> float:
    """Smoothing parameter of a cubic smoothing spline chosen by generalised cross-validation.

    The minimiser of :func:`gcv_scores` over a log grid of lam: the GCV choice of
    :func:`scipy.interpolate.make_smoothing_spline` (which does not return its lam) at the cost of one FFT
    instead of a dense search.
    """
    dt = float(np.median(np.diff(t)))
    lams = np.logspace(-12, 8, 161) * dt**3
    return float(lams[int(np.argmin(gcv_scores(t, y, lams)))])


def noise_sd(t: np.ndarray, y: np.ndarray, lam: float | None = None) -> float:
    """The samples' noise standard deviation as the GCV smoother sees it: ``sqrt(RSS / (n - tr H))``.

    Wahba's estimate of the variance of white noise on a smooth signal, at the GCV choice of lam
    (:func:`gcv_lam`); quantisation steps count as noise (they are, to the derivatives). The RSS is the
    spline's own (the frequency-domain one of :func:`gcv_scores` counts the leakage of a record that does not
    end where it starts as noise); tr H, which does not depend on the data, is the frequency-domain one. ``lam``:
    the GCV choice already made for these samples (:attr:`Smoothed.lam`), not searched for again.
    """
    if t.size < 5:  # too few samples to smooth (as smooth_channel): nothing to tell noise from signal by
        return 0.0
    lam = gcv_lam(t, y) if lam is None else lam
    rss = float(np.sum((make_smoothing_spline(t, y, lam=lam)(t) - y) ** 2))
    trace = float(_rss_and_trace(t, y, np.array([lam]))[1][0])
    return float(np.sqrt(rss / max(t.size - trace, 1.0)))


def smooth_channel(ch: Channel, lam: float | None = None, unwrap: bool = False) -> Smoothed:
    """Fit a smoothing spline to one channel on its own sample times.

    Parameters
    ----------
    ch
        The channel (SI values).
    lam
        Smoothing parameter; ``None`` chooses it by GCV (see module docstring); 0 interpolates.
    unwrap
        Unwrap a 2π-periodic angle before smoothing (heading).
    """
    t = ch.time_s
    y = np.unwrap(ch.values) if unwrap else ch.values
    if t.size < 5:  # too few samples to smooth: straight lines between them (a constant for one sample)
        spl = make_interp_spline(t, y, k=1) if t.size >= 2 else BSpline(np.array([t[0] - 1, t[0] + 1]), y[:1], 0)
        return Smoothed(ch.name, ch.rate_hz, spl, 0.0, 0.0)
    if lam is None:
        lam = gcv_lam(t, y)
    spl = make_interp_spline(t, y, k=3) if lam == 0.0 else make_smoothing_spline(t, y, lam=lam)
    res = float(np.sqrt(np.mean((spl(t) - y) ** 2)))
    return Smoothed(ch.name, ch.rate_hz, spl, float(lam), res)
