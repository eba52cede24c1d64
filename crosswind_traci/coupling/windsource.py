"""What the coupling asks of the wind, and adapters that answer it.

The coupling needs, per SUMO step and vectorised over the vehicles in zones: the wind speed at each body
sample point, the wind direction, and (for trim at zone entry and for the event table) the local mean
wind and the local gust at the vehicle's position and height. :class:`WindSource` names these four calls.

- :class:`CallableWind`: a ``W(x_m, t_s)`` callable of :mod:`crosswind_traci.wind.idealised` (``pulse``,
  ``section``, ``cosine_gust``) evaluated at chainage, one direction for the whole road. This is the
  condition of ``simulate_vehicle``, so a coupled run and a standalone run see the same wind.
- :class:`FieldWind`: :class:`crosswind_traci.wind.field.WindField` (the site's wind field).
"""
from __future__ import annotations

from typing import Protocol

import numpy as np

from ..wind.profile import GUST_WINDOW_S


class WindSource(Protocol):
    def speed_mps(self, cw_index: np.ndarray, chainage_m: np.ndarray, t_s: float,
                  height_m: np.ndarray) -> np.ndarray:
        """Wind speed [m/s] at points ``chainage_m`` (N, P) of carriageways ``cw_index`` (N,) at ``t_s``."""

    def direction_deg(self, cw_index: np.ndarray, chainage_m: np.ndarray, t_s: float) -> np.ndarray:
        """Meteorological wind direction (from, clockwise from north) [deg] at (N,) positions."""

    def local_mean_mps(self, cw_index: np.ndarray, chainage_m: np.ndarray, height_m: np.ndarray,
                       t_s: float = 0.0) -> np.ndarray:
        """Local mean wind (GLOSSARY) [m/s] at (N,) positions and heights."""

    def local_gust_mps(self, cw_index: np.ndarray, chainage_m: np.ndarray, height_m: np.ndarray,
                       t_s: float = 0.0) -> np.ndarray:
        """Local gust (GLOSSARY) [m/s] at (N,) positions and heights."""


class CallableWind:
    """A ``W(x_m, t_s)`` callable as the wind of every carriageway (x = chainage).

    Parameters
    ----------
    wind : callable
        ``W(x_m, t_s) -> speed`` numpy-vectorised in ``x_m`` (the idealised callables).
    direction_deg : float
        Meteorological direction (from) [deg].
    mean_mps, gust_mps : float or callable, optional
        The local mean wind used for trim at zone entry (default 0: the vehicles enter from calm, as in
        ``simulate_vehicle``) and the local gust reported with events and used to build zones (default:
        the peak of ``W`` over a probe grid, i.e. the idealised wind's own amplitude).
    """

    def __init__(self, wind, direction_deg: float = 270.0, mean_mps=0.0, gust_mps=None):
        self.wind = wind
        self.direction = float(direction_deg)
        self.mean = mean_mps
        self.gust = gust_mps

    def speed_mps(self, cw_index, chainage_m, t_s, height_m):
        x = np.asarray(chainage_m, dtype=float)
        return np.broadcast_to(np.asarray(self.wind(x.reshape(-1), float(t_s)), dtype=float),
                               (x.size,)).reshape(x.shape).copy()

    def direction_deg(self, cw_index, chainage_m, t_s):
        return np.full(np.shape(chainage_m), self.direction)

    def local_mean_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        x = np.asarray(chainage_m, dtype=float)
        return np.asarray(self.mean(x) if callable(self.mean) else np.full(x.shape, float(self.mean)))

    def local_gust_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        x = np.asarray(chainage_m, dtype=float)
        if callable(self.gust):
            return np.asarray(self.gust(x), dtype=float)
        if self.gust is not None:
            return np.full(x.shape, float(self.gust))
        # the callable's amplitude at each position over a probe of times (idealised winds are simple)
        times = np.linspace(0.0, 600.0, 601)
        return np.max([np.asarray(self.wind(x, t), dtype=float) for t in times], axis=0)


def turbulence_arguments(turbulence_intensity, wind_blows: bool = True) -> dict:
    """WindField's turbulence arguments from a scenario's ``wind.turbulence_intensity``: None takes the
    site terrain's value (EN 1991-1-4 Eq. 4.7, inside WindField), 0 switches turbulence off."""
    off = turbulence_intensity is not None and turbulence_intensity <= 0.0
    return {"turbulence_intensity": None if off else turbulence_intensity, "turbulence": wind_blows and not off}


class FieldWind:
    """:class:`crosswind_traci.wind.field.WindField` as a :class:`WindSource` (carriageways by index).

    The field takes one carriageway per call; vehicles are grouped by carriageway (two groups on a dual
    carriageway), so the cost stays a few vectorised gathers per step.

    Parameters
    ----------
    field : WindField
    site : Site
    anemometer : str, optional
        The anemometer whose 10-minute mean is recorded with events and exposure (and read by the
        policy); default: the site's first one.
    """

    def __init__(self, field, site, anemometer: str | None = None):
        self.field = field
        self.site = site
        self.cw_names = tuple(cw.name for cw in site.carriageways)
        names = [a.name for a in site.anemometers]
        self.anemometer_name = anemometer if anemometer is not None else (names[0] if names else None)
        self._mean_cache: tuple[float, float] | None = None

    @classmethod
    def for_scenario(cls, scenario, site, duration_s: float):
        """The wind field of a scenario: U10, direction, turbulence intensity and the wind seed.

        The field's clock is SUMO's (``t_field = t_sumo``). Its turbulence is synthesised for ``duration_s``
        (the run's length from its start) and is periodic with that period, so a run starting from a warm
        state at t_start sees one whole period over [t_start, end) without a repeat."""
        from ..wind.field import WindField

        w = scenario.wind
        field = WindField(site, u10_mps=w.speed_mps, direction_from_deg=w.direction_deg,
                          seed=scenario.wind_seed, duration_s=max(duration_s, 1.0),
                          **turbulence_arguments(w.turbulence_intensity, w.speed_mps > 0))
        out = cls(field, site, anemometer=scenario.policy.anemometer)
        return out

    def _groups(self, cw_index):
        ci = np.asarray(cw_index, dtype=int).reshape(-1)
        for c in np.unique(ci):
            yield int(c), np.flatnonzero(ci == c)

    def speed_mps(self, cw_index, chainage_m, t_s, height_m):
        x = np.asarray(chainage_m, dtype=float)
        h = np.asarray(height_m, dtype=float).reshape(-1)
        out = np.empty_like(x)
        t = float(t_s)
        for c, rows in self._groups(cw_index):
            out[rows] = self.field.speed_mps(self.cw_names[c], x[rows], t, h[rows][:, None] if x.ndim == 2
                                             else h[rows])
        return out

    def body_point_speeds_mps(self, cw_index, chainage_m, points_behind_m, t_s, height_m):
        """Wind speed at every body sample point of N vehicles (:meth:`speed_mps` at ``chainage_m[:, None]
        - points_behind_m``, NaN where a point is NaN) in one compiled pass over both carriageways (the
        coupling's hot path: no grouping, no masks, no temporaries)."""
        return self.field.body_point_speeds_mps(cw_index, chainage_m, points_behind_m,
                                                float(t_s), height_m)

    def local_mean_at_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """:meth:`local_mean_mps` for a few positions (zone entries) in one compiled pass (same values but
        for log's last ulp; the numpy path costs ~50 us a call whatever the size)."""
        from ..wind.field import KIND_MEAN

        return self.field.point_values_mps(KIND_MEAN, cw_index, chainage_m, height_m, float(t_s))

    def local_gust_at_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """:meth:`local_gust_mps` for a few positions (events that open), like :meth:`local_mean_at_mps`."""
        from ..wind.field import KIND_GUST

        return self.field.point_values_mps(KIND_GUST, cw_index, chainage_m, height_m, float(t_s))

    def direction_deg(self, cw_index, chainage_m, t_s):
        return np.full(np.shape(chainage_m), float(self.field.direction_from_deg(float(t_s))))

    def local_mean_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        x = np.asarray(chainage_m, dtype=float).reshape(-1)
        h = np.broadcast_to(np.asarray(height_m, dtype=float), x.shape)
        out = np.empty_like(x)
        for c, rows in self._groups(cw_index):
            out[rows] = self.field.local_mean_mps(self.cw_names[c], x[rows], h[rows], float(t_s))
        return out

    def local_mean_key(self, t_s: float):
        """What :meth:`local_mean_mps` depends on at ``t_s`` besides position and height: the storm's U10
        and direction (``WindField.local_mean_mps`` reads the time only through them). Equal keys give
        equal local-mean tables, so the coupling rebuilds its tables only when the key changes."""
        t = float(t_s)
        return (float(self.field.u10_mps(t)), float(self.field.direction_from_deg(t)))

    def local_gust_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """The expected gust (mean x Wieringa gust factor): conservative for zones (C's note: ~5-10 %
        above the field's realised gusts)."""
        x = np.asarray(chainage_m, dtype=float).reshape(-1)
        h = np.broadcast_to(np.asarray(height_m, dtype=float), x.shape)
        out = np.empty_like(x)
        for c, rows in self._groups(cw_index):
            out[rows] = self.field.expected_gust_mps(self.cw_names[c], x[rows], h[rows],
                                                     float(t_s))
        return out

    def anemometer_reading(self, t_s: float) -> float:
        """The anemometer's expected 10-minute mean [m/s] for the window ending at ``t_s`` (the storm's
        mean at the mast, without the turbulence's sampling noise): the label of events and exposure."""
        if self.anemometer_name is None:
            return float("nan")
        t = float(t_s)
        # WindField.anemometer_mean_mps = (the mast's profile factor) x U10(t - GUST_WINDOW_S / 2): it reads
        # the time only through that U10, so an equal U10 gives the same reading (a steady storm: one call
        # per run instead of one per step)
        key = float(self.field.u10_mps(t - GUST_WINDOW_S / 2.0))
        if self._mean_cache is None or self._mean_cache[0] != key:
            self._mean_cache = (key, float(self.field.anemometer_mean_mps(self.anemometer_name, t)))
        return self._mean_cache[1]

    def describe(self) -> dict:
        f = self.field
        return {"model": "crosswind_traci.wind.field.WindField", "u10_mps": float(f.u10_mps(0.0)),
                "direction_from_deg": float(f.direction_from_deg(0.0)),
                "turbulence_intensity": float(f.turbulence_intensity), "turbulent": bool(f.turbulent),
                "anemometer": self.anemometer_name}
