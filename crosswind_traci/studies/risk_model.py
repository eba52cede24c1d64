"""The risk model of the policy evaluation: events per vehicle-km against the anemometer reading, by vehicle
class, event type, speed limit in force and wind direction, with random draws for intervals.

A curve is the table's rows of one (class, event type, speed limit, direction): reading bins
``[reading_lo_mps, reading_hi_mps)`` with a rate each. Between and beyond the bins the rate is (one rule,
:func:`interpolation_weights`):

- inside a bin: the bin's rate (piecewise constant, as the risk curves are binned);
- in a gap between two simulated bins: linear between the rate of the bin below (at its upper edge) and the
  rate of the bin above (at its lower edge), never 0 because no run fell there;
- below the lowest bin: the lowest bin's rate held. A curve whose lowest bin has no event is 0 below it; one
  whose lowest bin has events (the sweep did not bracket the answer) is **not** taken as 0 below it, and the
  evaluation reports the events that come from below the simulated range (``below_range_events_per_year``);
- above the highest bin: the highest bin's rate held, the hours there reported as ``extrapolated_hours``.

Intervals: each row with k > 0 events in x vehicle-km has its rate drawn from the Jeffreys posterior of a
Poisson rate, Gamma(k + 1/2, x), widened by a dispersion factor phi >= 1 (quasi-Poisson: Gamma((k + 1/2) /
phi, x / phi), same mean, phi times the variance) where the replicates show more spread than Poisson
(:func:`crosswind_traci.studies.uncertainty.replicate_dispersion`). Every total of the evaluation is a linear
function of the rates, so its draws are the same linear function of the rate draws, and its 95 % interval
is their 2.5 and 97.5 % quantiles: the sampling uncertainty of the events the runs saw. A row with no event
says only that its rate is below its Garwood upper bound (3.69 / x): what the runs' exposure cannot rule out
is reported apart, as the ``unresolved`` total of those bounds over the simulated readings
(:meth:`RiskModel.weighted_sum`), never mixed into the interval (over a year of low-wind hours it would
swamp it; below the lowest simulated reading it is not extended).

Speed limits: a limit's curve applies over its own simulated readings; below its lowest bin the open road's
curve does (a limit is assumed never to add risk, and a limit curve measured only at high readings says
nothing about low ones).

Directions: a model with a ``direction_deg`` column (the simulated wind directions, from, clockwise from
north) answers for any direction with the curves of the nearest simulated one (:func:`nearest_direction`);
a model without it has one set of curves for every direction.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from .. import seeds
from .rates import poisson_interval

#: draws of every rate for the intervals of the evaluation's totals (a 95 % interval's ends are the 2.5 and
#: 97.5 % quantiles: 400 draws put ~10 draws beyond each end)
DEFAULT_DRAWS = 400


def nearest_direction(direction_deg, simulated) -> np.ndarray:
    """The simulated wind direction nearest to each direction, on the circle.

    Parameters
    ----------
    direction_deg : float or array_like
        Wind directions (from, clockwise from north) [deg].
    simulated : sequence of float
        The simulated directions [deg] (ties go to the first listed).

    Returns
    -------
    ndarray
        For each direction, the nearest of ``simulated`` [deg], shaped as ``direction_deg``.
    """
    sim = np.asarray(list(simulated), dtype=float)
    d = np.asarray(direction_deg, dtype=float)
    if sim.size == 0:
        raise ValueError("no simulated directions")
    gap = np.abs((d[..., None] - sim + 180.0) % 360.0 - 180.0)
    return sim[np.argmin(gap, axis=-1)]


def interpolation_weights(lo_mps, hi_mps, reading_mps) -> np.ndarray:
    """The weights W with rate(u) = W @ bin rates (module docstring: inside, gaps, below, above).

    Parameters
    ----------
    lo_mps, hi_mps : array_like
        Lower and upper edges of the curve's bins, increasing and not overlapping [m/s].
    reading_mps : array_like
        The readings u [m/s].

    Returns
    -------
    ndarray
        (n readings, n bins), each row summing to 1.
    """
    lo = np.asarray(lo_mps, dtype=float)
    hi = np.asarray(hi_mps, dtype=float)
    u = np.atleast_1d(np.asarray(reading_mps, dtype=float))
    w = np.zeros((u.size, lo.size))
    rows = np.arange(u.size)
    idx = np.searchsorted(lo, u, side="right") - 1
    below = idx < 0
    above = u >= hi[-1]
    j = np.clip(idx, 0, lo.size - 1)
    inside = ~below & (u < hi[j])
    gap = ~below & ~above & ~inside
    w[rows[below], 0] = 1.0
    w[rows[above], lo.size - 1] = 1.0
    w[rows[inside & ~above], j[inside & ~above]] = 1.0
    if gap.any():
        g = rows[gap]
        b = j[gap]
        t = (u[g] - hi[b]) / (lo[b + 1] - hi[b])
        w[g, b] = 1.0 - t
        w[g, b + 1] = t
    return w


class RiskModel:
    """Events per vehicle-km against the reading, by class, event type, speed limit and direction.

    Parameters
    ----------
    table : DataFrame
        ``vehicle_class``, ``event_type``, ``reading_lo_mps``, ``reading_hi_mps``, ``rate_per_vkm``;
        optionally ``speed_limit_kmh`` (NaN or absent: no limit), ``direction_deg`` (the simulated wind
        direction of the row), and ``count`` with ``vehicle_km`` (for the draws).
    draws : int
        Draws of every rate for intervals (0: none; the totals then have no interval).
    seed : int
        Seed of the draws.
    dispersion : float or dict, optional
        Dispersion factor phi >= 1 of the draws, one for all rows or per (class, event type) (default 1).

    Notes
    -----
    Between, below and above the simulated bins: the module docstring. A speed limit without its own curve
    uses the nearest simulated limit above it (reported in ``substituted_limits``), or else the open road's
    curve (no benefit assumed; in ``missing_limits``).
    """

    def __init__(self, table: pd.DataFrame, *, draws: int = 0, seed: int = 0, dispersion=None):
        t = table.copy()
        if "speed_limit_kmh" not in t.columns:
            t["speed_limit_kmh"] = np.nan
        need = {"vehicle_class", "event_type", "reading_lo_mps", "reading_hi_mps", "rate_per_vkm"}
        missing = need - set(t.columns)
        if missing:
            raise ValueError(f"risk table lacks columns {sorted(missing)}")
        self.table = t.reset_index(drop=True)
        self.directions = tuple(sorted(set(t["direction_deg"].astype(float)))) if "direction_deg" in t else ()
        self.n_draws = int(draws)
        self._draws = self._draw_rates(int(draws), seed, dispersion) if draws else None
        self._unresolved = self._unresolved_rates()
        self._cache: dict = {}
        self._readings = None  # (the last readings array, its unique values, the inverse index)
        self._weights: dict = {}
        self.top_mps = float(t["reading_hi_mps"].max())
        self.missing_limits: set = set()
        self.substituted_limits: dict = {}
        #: limit -> the simulated directions [deg] (None: a model without directions) where it was substituted,
        #: and where it was missing
        self.substituted_directions: dict = {}
        self.missing_directions: dict = {}

    @classmethod
    def from_curves(cls, curves: pd.DataFrame, *, use: str = "rate_per_mvkm", draws: int = 0, seed: int = 0,
                    dispersion=None) -> "RiskModel":
        """A risk model from risk curves (per million vehicle-km -> per vehicle-km; missing rates 0).

        Parameters
        ----------
        curves : DataFrame
            :func:`.risk.risk_curves` or :func:`.risk_study.risk_curves_from_sweep` output; a
            ``wind_direction_deg`` column becomes the model's directions.
        use : str
            The rate column used (e.g. ``rate_per_mvkm_hi`` for a cautious evaluation).
        draws : int
            Draws of every rate for intervals (0: none).
        seed : int
            Seed of the draws.
        dispersion : float or dict, optional
            Dispersion factor of the draws (class docstring).

        Returns
        -------
        RiskModel
        """
        t = curves.rename(columns={use: "rate_per_vkm", "wind_direction_deg": "direction_deg"}).copy()
        t["rate_per_vkm"] = t["rate_per_vkm"].fillna(0.0) / 1e6
        return cls(t, draws=draws, seed=seed, dispersion=dispersion)

    def _draw_rates(self, n: int, seed: int, dispersion) -> np.ndarray:
        """(rows, n) draws of every row's rate per vehicle-km (module docstring)."""
        t = self.table
        rate = t["rate_per_vkm"].to_numpy(float)
        if not {"count", "vehicle_km"} <= set(t.columns):
            return np.repeat(rate[:, None], n, axis=1)
        k = t["count"].to_numpy(float)
        x = t["vehicle_km"].to_numpy(float)
        if isinstance(dispersion, dict):
            phi = np.array([max(1.0, float(dispersion.get((c, e), 1.0)))
                            for c, e in zip(t["vehicle_class"], t["event_type"])])
        else:
            phi = np.full(len(t), max(1.0, float(dispersion or 1.0)))
        rng = seeds.generator(seed, "risk-model-draws")
        ok = (x > 0) & (k > 0)
        out = np.zeros((len(t), n))
        shape = (k[ok] + 0.5) / phi[ok]
        out[ok] = rng.gamma(shape[:, None], (phi[ok] / x[ok])[:, None], size=(int(ok.sum()), n))
        return out

    def _unresolved_rates(self) -> np.ndarray:
        """Per row: the Garwood 95 % upper bound of a row with no event [1/vehicle-km], 0 for the others."""
        t = self.table
        if not {"count", "vehicle_km"} <= set(t.columns):
            return np.zeros(len(t))
        k = t["count"].to_numpy(float)
        x = t["vehicle_km"].to_numpy(float)
        upper = poisson_interval(np.zeros(1))[1][0]
        return np.where((k == 0) & (x > 0), upper / np.where(x > 0, x, 1.0), 0.0)

    def _curve(self, vehicle_class: str, event_type: str, speed_limit_kmh, direction_deg):
        """(lo, hi, row indices) of one curve, with the fallbacks of the class docstring."""
        limit = None if speed_limit_kmh is None or not np.isfinite(speed_limit_kmh) else float(speed_limit_kmh)
        direction = None
        if self.directions:
            if direction_deg is None:
                raise ValueError(f"this risk model has curves for the wind directions {self.directions} deg: "
                                 "give direction_deg")
            direction = float(nearest_direction(direction_deg, self.directions))
        key = (vehicle_class, event_type, limit, direction)
        if key not in self._cache:
            t = self.table
            sel = (t["vehicle_class"] == vehicle_class) & (t["event_type"] == event_type)
            if direction is not None:
                sel &= np.isclose(t["direction_deg"].astype(float), direction)
            t = t[sel]
            if limit is None:
                rows = t[t["speed_limit_kmh"].isna()]
            else:
                rows = t[np.isclose(t["speed_limit_kmh"].astype(float), limit)]
                if rows.empty:
                    higher = t.loc[t["speed_limit_kmh"] > limit, "speed_limit_kmh"]
                    if len(higher):
                        used = float(higher.min())
                        self.substituted_limits[limit] = used
                        self.substituted_directions.setdefault(limit, set()).add(direction)
                        rows = t[np.isclose(t["speed_limit_kmh"].astype(float), used)]
                    else:
                        self.missing_limits.add(limit)
                        self.missing_directions.setdefault(limit, set()).add(direction)
                        rows = t[t["speed_limit_kmh"].isna()]
            rows = rows.sort_values("reading_lo_mps")
            is_limit = limit is not None and bool(rows["speed_limit_kmh"].notna().any())
            self._cache[key] = (rows["reading_lo_mps"].to_numpy(float), rows["reading_hi_mps"].to_numpy(float),
                                rows.index.to_numpy(), is_limit)
        return self._cache[key]

    def rate_per_vkm(self, vehicle_class: str, event_type: str, reading_mps, speed_limit_kmh=None,
                     direction_deg=None) -> np.ndarray:
        """Events per vehicle-km at the readings (module docstring: inside, between and beyond the bins).

        Parameters
        ----------
        vehicle_class : str
            The class.
        event_type : str
            The event type.
        reading_mps : float or array
            Anemometer 10-minute means [m/s].
        speed_limit_kmh : float, optional
            The limit in force (None or NaN: none).
        direction_deg : float, optional
            The wind direction (from) [deg]: the nearest simulated direction's curve (required when the model
            has directions).

        Returns
        -------
        ndarray
            [1/vehicle-km], shaped as ``reading_mps`` (0 for a class or event type without a curve).
        """
        u = np.asarray(reading_mps, dtype=float)
        lo, hi, rows, is_limit = self._curve(vehicle_class, event_type, speed_limit_kmh, direction_deg)
        if lo.size == 0:
            return np.zeros_like(u)
        rate = self.table["rate_per_vkm"].to_numpy(float)[rows]
        out = (interpolation_weights(lo, hi, u.ravel()) @ rate).reshape(u.shape)
        if is_limit and np.any(u < lo[0]):  # below the limit curve's readings: the open road's
            out = np.where(u < lo[0], self.rate_per_vkm(vehicle_class, event_type, u, None, direction_deg), out)
        return out

    def rate_draws(self, vehicle_class: str, event_type: str, reading_mps, speed_limit_kmh=None,
                   direction_deg=None) -> np.ndarray:
        """Draws of :meth:`rate_per_vkm` (the model's ``draws``; module docstring).

        Parameters
        ----------
        vehicle_class : str
            The class.
        event_type : str
            The event type.
        reading_mps : array_like
            Anemometer 10-minute means [m/s], 1-D.
        speed_limit_kmh : float, optional
            The limit in force (None or NaN: none).
        direction_deg : float, optional
            The wind direction (from) [deg].

        Returns
        -------
        ndarray
            (n readings, draws) [1/vehicle-km]; (n, 0) for a model without draws.
        """
        u = np.atleast_1d(np.asarray(reading_mps, dtype=float))
        if self._draws is None:
            return np.zeros((u.size, 0))
        lo, hi, rows, is_limit = self._curve(vehicle_class, event_type, speed_limit_kmh, direction_deg)
        if lo.size == 0:
            return np.zeros((u.size, self.n_draws))
        out = interpolation_weights(lo, hi, u) @ self._draws[rows]
        if is_limit and np.any(u < lo[0]):
            below = u < lo[0]
            out[below] = self.rate_draws(vehicle_class, event_type, u[below], None, direction_deg)
        return out

    def weighted_sum(self, vehicle_class: str, event_type: str, reading_mps, weight, speed_limit_kmh=None,
                     direction_deg=None):
        """sum_j weight_j rate(u_j), its draws, and what bins without events leave unresolved.

        Parameters
        ----------
        vehicle_class : str
            The class.
        event_type : str
            The event type.
        reading_mps : array_like
            Anemometer 10-minute means u_j [m/s], 1-D.
        weight : array_like
            Weights w_j (e.g. hours x vehicle-km per hour) [vehicle-km], shaped as ``reading_mps``.
        speed_limit_kmh : float, optional
            The limit in force.
        direction_deg : float, optional
            The wind direction (from) [deg].

        Returns
        -------
        (float, ndarray, float)
            The expected total, its draws ((draws,); empty without draws) and the unresolved total: the
            weights times the Garwood upper bounds of the bins without events, inside the simulated readings
            (module docstring).
        """
        u = np.atleast_1d(np.asarray(reading_mps, dtype=float))
        w = np.atleast_1d(np.asarray(weight, dtype=float))
        lo, hi, rows, is_limit = self._curve(vehicle_class, event_type, speed_limit_kmh, direction_deg)
        if lo.size == 0 or not np.any(w):
            return 0.0, np.zeros(self.n_draws), 0.0
        if is_limit and np.any((u < lo[0]) & (w != 0)):  # below the limit curve's readings: the open road's
            low = u < lo[0]
            t0, d0, n0 = self.weighted_sum(vehicle_class, event_type, u, np.where(low, w, 0.0), None, direction_deg)
            t1, d1, n1 = self.weighted_sum(vehicle_class, event_type, u, np.where(low, 0.0, w), speed_limit_kmh,
                                           direction_deg)
            return t0 + t1, d0 + d1, n0 + n1
        # a year of records repeats its readings: sum the weights per distinct reading first (same result)
        if self._readings is None or self._readings[0] is not u:
            uu, inv = np.unique(u, return_inverse=True)
            self._readings, self._weights = (u, uu, inv), {}
        _, u, inv = self._readings
        w = np.bincount(inv.ravel(), weights=w.ravel(), minlength=u.size)
        if id(rows) not in self._weights:  # (rows kept in the value: its id stays unique while cached)
            self._weights[id(rows)] = (rows, interpolation_weights(lo, hi, u))
        weights = self._weights[id(rows)][1]
        coef = w @ weights  # (bins,): the weight of each bin's rate
        total = float(coef @ self.table["rate_per_vkm"].to_numpy(float)[rows])
        draws = coef @ self._draws[rows] if self._draws is not None else np.zeros(0)
        inside = (u >= lo[0]) & (u < hi[-1])
        unresolved = float((w * inside) @ weights @ self._unresolved[rows])
        return total, draws, unresolved

    def lowest_mps(self, vehicle_class: str, event_type: str, speed_limit_kmh=None, direction_deg=None) -> float:
        """The lower edge of a curve's lowest bin [m/s] (inf without a curve): below it the rate is held.

        Parameters
        ----------
        vehicle_class : str
            The class.
        event_type : str
            The event type.
        speed_limit_kmh : float, optional
            The limit in force.
        direction_deg : float, optional
            The wind direction (from) [deg].

        Returns
        -------
        float
        """
        lo, _, _, is_limit = self._curve(vehicle_class, event_type, speed_limit_kmh, direction_deg)
        if is_limit:  # below a limit curve the open road's curve applies
            return self.lowest_mps(vehicle_class, event_type, None, direction_deg)
        return float(lo[0]) if lo.size else float("inf")
