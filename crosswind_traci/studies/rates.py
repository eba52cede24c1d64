"""Event rates with intervals that are honest for rare events.

Counts of wind-induced events in a sweep are small (often zero), so normal-approximation intervals are
wrong; the exact (Garwood 1936) interval of a Poisson mean is used throughout:

    lower = chi2.ppf(alpha / 2, 2 k) / 2          (0 when k = 0)
    upper = chi2.ppf(1 - alpha / 2, 2 k + 2) / 2

Garwood, F. (1936), Fiducial limits for the Poisson distribution, Biometrika 28, 437-442. For k = 0 and 95 %
the upper limit is 3.689 (the "rule of three" 3.0 is its one-sided 95 % cousin, -ln 0.05 = 2.996).
A rate is the count over the exposure (vehicle-km or passages), with the interval scaled the same way.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

#: scale of rates per million (vehicle-km)
PER_MILLION = 1e6


def poisson_interval(count, confidence: float = 0.95):
    """Exact two-sided Garwood interval of a Poisson mean, vectorised.

    Parameters
    ----------
    count : array_like of int
        Observed counts k >= 0.
    confidence : float
        Two-sided confidence level in (0, 1).

    Returns
    -------
    (lower, upper) : tuple of ndarray
        Interval of the Poisson mean (lower = 0 where k = 0).

    Notes
    -----
    lower = chi2.ppf(alpha / 2, 2 k) / 2, upper = chi2.ppf(1 - alpha / 2, 2 k + 2) / 2, alpha = 1 - confidence.

    References
    ----------
    Garwood, F. (1936). Fiducial limits for the Poisson distribution. Biometrika 28, 437-442.
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence = {confidence!r}; allowed: (0, 1)")
    k = np.asarray(count, dtype=float)
    if np.any(k < 0) or np.any(k != np.floor(k)):
        raise ValueError("counts must be non-negative integers")
    alpha = 1.0 - confidence
    with np.errstate(invalid="ignore"):
        lower = np.where(k > 0, chi2.ppf(alpha / 2.0, 2.0 * k) / 2.0, 0.0)
    upper = chi2.ppf(1.0 - alpha / 2.0, 2.0 * k + 2.0) / 2.0
    return lower, upper


def rate_with_interval(count, exposure, confidence: float = 0.95, scale: float = 1.0):
    """Rate = count / exposure x scale, with the Garwood interval scaled alike.

    Exposure 0 gives NaN (no information), never an infinite or zero rate.

    Parameters
    ----------
    count : array_like of int
        Observed counts k >= 0.
    exposure : array_like
        Exposure (vehicle-km, passages, hours), broadcast with ``count``.
    confidence : float
        Two-sided confidence level in (0, 1).
    scale : float
        Factor on the rate (e.g. :data:`PER_MILLION` for a rate per million vehicle-km).

    Returns
    -------
    (rate, lower, upper) : tuple of ndarray
        k / exposure x scale and the :func:`poisson_interval` scaled alike.

    Notes
    -----
    lower = chi2.ppf(alpha / 2, 2 k) / 2 (0 when k = 0), upper = chi2.ppf(1 - alpha / 2, 2 k + 2) / 2, with
    alpha = 1 - confidence, each divided by the exposure and multiplied by ``scale``.

    References
    ----------
    Garwood, F. (1936). Fiducial limits for the Poisson distribution. Biometrika 28, 437-442.
    """
    k = np.asarray(count, dtype=float)
    e = np.asarray(exposure, dtype=float)
    lo, hi = poisson_interval(k, confidence)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(e > 0, scale / np.where(e > 0, e, 1.0), np.nan)
    return k * factor, lo * factor, hi * factor


#: statuses of a :class:`Crossing`
BRACKETED, NOT_BRACKETED, NOT_REACHED, NO_DATA = "bracketed", "not_bracketed", "not_reached", "no_data"


@dataclass(frozen=True)
class Crossing:
    """Where a rate curve reaches a tolerable level, and whether the simulated readings bracket it.

    Attributes
    ----------
    reading_mps : float
        The reading where the curve first reaches the level, interpolated between the two bins that bracket
        it [m/s]; NaN unless ``status`` is ``"bracketed"``.
    status : str
        ``"bracketed"`` (below the level at the lowest reading, at or above it at a higher one),
        ``"not_bracketed"`` (at or above the level already at the lowest reading: the answer lies below the
        simulated range and is *not* a threshold), ``"not_reached"`` (below the level at every reading: it
        lies above the range) or ``"no_data"``.
    lowest_mps, highest_mps : float
        The lowest and highest readings with a rate [m/s].
    below_mps, above_mps : float
        The two simulated readings that bracket the crossing [m/s] (NaN unless bracketed).
    resolved : bool
        The rate below the crossing is positive, so the crossing is interpolated (log-linearly); False: it is
        zero there (no event), and the crossing lies somewhere between ``below_mps`` and ``above_mps``
        (``reading_mps`` is then ``below_mps``, the cautious end).
    """

    reading_mps: float
    status: str
    lowest_mps: float = float("nan")
    highest_mps: float = float("nan")
    below_mps: float = float("nan")
    above_mps: float = float("nan")
    resolved: bool = True

    @property
    def bracketed(self) -> bool:
        """The readings bracket the crossing (``reading_mps`` is an answer)."""
        return self.status == BRACKETED

    def text(self, digits: int = 1) -> str:
        """The crossing in words: ``"17.3 m/s"``, ``"not bracketed: below 5 m/s"``, ``"not reached up to
        30 m/s"`` or ``"no data"``.

        Parameters
        ----------
        digits : int
            Decimals of a bracketed reading.

        Returns
        -------
        str
        """
        if self.status == BRACKETED and not self.resolved:
            return f"between {self.below_mps:g} and {self.above_mps:g} m/s"
        if self.status == BRACKETED:
            return f"{self.reading_mps:.{digits}f} m/s"
        if self.status == NOT_BRACKETED:
            return f"not bracketed: below {self.lowest_mps:g} m/s"
        if self.status == NOT_REACHED:
            return f"not reached up to {self.highest_mps:g} m/s"
        return "no data"


def bracketed_crossing(reading_mps, rate, tolerable: float) -> Crossing:
    """The lowest reading at which a rate curve reaches a tolerable level, with whether it is bracketed.

    Parameters
    ----------
    reading_mps : array_like
        Increasing anemometer readings (bin centres) [m/s].
    rate : array_like
        The rate at each reading (central estimate, or an interval bound); NaN readings are left out.
    tolerable : float
        The tolerable rate, in the same unit as ``rate``.

    Returns
    -------
    Crossing
        Between the last reading below the level and the first at or above it: interpolated linearly in
        log(rate) (rates grow by orders of magnitude between readings), or, where the rate below is zero (no
        event), the pair of readings itself (``resolved`` False: the sweep's resolution is the answer). A
        curve already at or above the level at its lowest reading is ``"not_bracketed"`` (never a threshold:
        the crossing lies at or below that reading, extend the sweep to lower U10); one below it everywhere is
        ``"not_reached"`` (do not extrapolate).
    """
    u = np.asarray(reading_mps, dtype=float)
    r = np.asarray(rate, dtype=float)
    if u.ndim != 1 or u.shape != r.shape or np.any(np.diff(u) <= 0):
        raise ValueError("reading_mps must be 1-D, increasing, and match rate")
    ok = np.isfinite(r)
    u, r = u[ok], r[ok]
    if u.size == 0:
        return Crossing(float("nan"), NO_DATA)
    lowest, highest = float(u[0]), float(u[-1])
    above = np.nonzero(r >= tolerable)[0]
    if above.size == 0:
        return Crossing(float("nan"), NOT_REACHED, lowest, highest)
    i = int(above[0])
    if i == 0:
        return Crossing(float("nan"), NOT_BRACKETED, lowest, highest)
    u0, u1, r0, r1 = float(u[i - 1]), float(u[i]), float(r[i - 1]), float(r[i])
    if r0 <= 0.0 or tolerable <= 0.0:
        return Crossing(u0, BRACKETED, lowest, highest, u0, u1, resolved=False)
    t = (np.log(tolerable) - np.log(r0)) / (np.log(r1) - np.log(r0))
    return Crossing(float(u0 + t * (u1 - u0)), BRACKETED, lowest, highest, u0, u1)


def crossing_reading(reading_mps, rate, tolerable: float) -> float:
    """The reading of :func:`bracketed_crossing` as a number: NaN unless the crossing is bracketed.

    Parameters
    ----------
    reading_mps : array_like
        Increasing anemometer readings (bin centres) [m/s].
    rate : array_like
        The rate at each reading.
    tolerable : float
        The tolerable rate, in the same unit as ``rate``.

    Returns
    -------
    float
        [m/s]; NaN where the curve starts at or above the level (not bracketed) or never reaches it.
    """
    return bracketed_crossing(reading_mps, rate, tolerable).reading_mps
