"""What the coupling asks of the wind (:class:`WindSource`), and the two sources that answer it.

The coupling needs, per SUMO step and vectorised over the vehicles in zones, the wind speed at each body
sample point and the wind direction; for trim at zone entry, the labels of events and exposure and the
gust zones, the local mean wind and the local gust at a vehicle's position and height (docs/glossary.md,
"wind speeds"); and for the policy, the anemometer's reading.

- :class:`CallableWind`: a ``W(x_m, t_s)`` callable of :mod:`crosswind_traci.wind.idealised` (``pulse``,
  ``section``, ``cosine_gust``) evaluated at chainage, one direction for the whole road. This is the
  condition of ``simulate_vehicle``, so a coupled run and a standalone run see the same wind.
- :class:`FieldWind`: :class:`crosswind_traci.wind.field.WindField` (the site's wind field), with compiled
  paths for the per-step calls.

Carriageways are addressed by index (``cw_index``: the site's order); positions by chainage [m], heights
above the road [m], times on SUMO's clock [s].
"""
from __future__ import annotations

from typing import Protocol

import numpy as np

from ..wind.field import KIND_GUST, KIND_MEAN, WindField
from ..wind.profile import GUST_WINDOW_S


class WindSource(Protocol):
    """Every call the coupling (plugin, zones, policy, run) makes on its wind.

    The first four methods are what a wind source must provide. The others are declared with a default
    built on those four; a class that subclasses :class:`WindSource` explicitly inherits the defaults and
    overrides the ones it can answer better (:class:`FieldWind`: compiled paths, cache keys, an anemometer).
    """

    def speed_mps(self, cw_index, chainage_m, t_s, height_m) -> np.ndarray:
        """Wind speed at points of the road.

        Parameters
        ----------
        cw_index : ndarray of int, shape (N,)
            Carriageway of each vehicle.
        chainage_m : ndarray of float, shape (N,) or (N, P)
            Chainages of the points [m].
        t_s : float
            Time [s].
        height_m : ndarray of float, shape (N,)
            Height above the road [m].

        Returns
        -------
        ndarray of float, shape of ``chainage_m``
            [m/s]
        """
        ...

    def direction_deg(self, cw_index, chainage_m, t_s) -> np.ndarray:
        """Meteorological wind direction (from, clockwise from north) at positions.

        Parameters
        ----------
        cw_index : ndarray of int, shape (N,)
            Carriageway of each position.
        chainage_m : ndarray of float, shape (N,)
            Chainages [m].
        t_s : float
            Time [s].

        Returns
        -------
        ndarray of float, shape (N,)
            [deg]
        """
        ...

    def local_mean_mps(self, cw_index, chainage_m, height_m, t_s=0.0) -> np.ndarray:
        """Local mean wind (docs/glossary.md) at positions and heights.

        Parameters
        ----------
        cw_index : ndarray of int, shape (N,)
            Carriageway of each position.
        chainage_m : ndarray of float, shape (N,)
            Chainages [m].
        height_m : ndarray of float, shape (N,)
            Heights above the road [m].
        t_s : float
            Time [s].

        Returns
        -------
        ndarray of float, shape (N,)
            [m/s]
        """
        ...

    def local_gust_mps(self, cw_index, chainage_m, height_m, t_s=0.0) -> np.ndarray:
        """Local gust (docs/glossary.md) at positions and heights [m/s].

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`local_mean_mps`.
        """
        ...

    def body_point_speeds_mps(self, cw_index, chainage_m, points_behind_m, t_s, height_m) -> np.ndarray:
        """Wind speed at every body sample point of N vehicles: :meth:`speed_mps` at ``chainage_m[:, None]
        - points_behind_m``, NaN where a point is NaN (a class with fewer points than the widest).

        Parameters
        ----------
        cw_index : ndarray of int, shape (N,)
            Carriageway of each vehicle.
        chainage_m : ndarray of float, shape (N,)
            Chainage of each front bumper [m].
        points_behind_m : ndarray of float, shape (N, P)
            Distances of the sample points behind the front bumper [m] (NaN: unused).
        t_s : float
            Time [s].
        height_m : ndarray of float, shape (N,)
            Height above the road [m].

        Returns
        -------
        ndarray of float, shape (N, P)
            [m/s]
        """
        used = ~np.isnan(points_behind_m)
        row = np.nonzero(used)[0]
        wind_speed = np.full(points_behind_m.shape, np.nan)
        wind_speed[used] = self.speed_mps(cw_index[row], (chainage_m[:, None] - points_behind_m)[used], t_s,
                                          height_m[row])
        return wind_speed

    def local_mean_at_mps(self, cw_index, chainage_m, height_m, t_s=0.0) -> np.ndarray:
        """:meth:`local_mean_mps` [m/s] for the few positions of zone entries.

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`local_mean_mps`; a source may answer faster than its vectorised call.
        """
        return self.local_mean_mps(cw_index, chainage_m, height_m, t_s)

    def local_gust_at_mps(self, cw_index, chainage_m, height_m, t_s=0.0) -> np.ndarray:
        """:meth:`local_gust_mps` [m/s] for the few positions of events that open.

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`local_gust_mps`; a source may answer faster than its vectorised call.
        """
        return self.local_gust_mps(cw_index, chainage_m, height_m, t_s)

    def local_mean_key(self, t_s: float):
        """What :meth:`local_mean_mps` depends on at ``t_s`` besides position and height: equal keys promise
        equal local means, so the coupling keeps its tables while the key stays the same.

        Parameters
        ----------
        t_s : float
            Time [s].

        Returns
        -------
        hashable or None
            None (the default): unknown, the tables are rebuilt at every refresh.
        """
        return None

    def zone_gust_mps(self, cw_index, chainage_m, height_m) -> np.ndarray:
        """The local gust profile the gust zones are built from (once, before the run).

        Parameters
        ----------
        cw_index, chainage_m, height_m
            As :meth:`local_gust_mps`.

        Returns
        -------
        ndarray of float
            [m/s]; default: :meth:`local_gust_mps` at t = 0.
        """
        return self.local_gust_mps(cw_index, chainage_m, height_m)

    def anemometer_reading(self, t_s: float) -> float:
        """The anemometer's 10-minute mean [m/s] recorded with events and exposure at time ``t_s`` [s] (the
        label, not the policy's reading); NaN (the default): no anemometer.

        Parameters
        ----------
        t_s : float
        """
        return float("nan")

    def anemometer_window_mps(self, anemometer: str, t_s: float, window_s: float) -> tuple[float, float]:
        """What an anemometer reports for the window ``[t_s - window_s, t_s]``: its mean and its 3-s gust.

        Parameters
        ----------
        anemometer : str
            The site anemometer's name.
        t_s : float
            End of the window [s].
        window_s : float
            Length of the window [s].

        Returns
        -------
        tuple of float
            (mean, gust) [m/s]; (NaN, NaN) (the default): no anemometer.
        """
        return float("nan"), float("nan")

    def describe(self) -> dict:
        """What ``run.json`` records of the wind.

        Returns
        -------
        dict
            Default: the class's name as ``model``.
        """
        return {"model": type(self).__qualname__}


class CallableWind(WindSource):
    """A ``W(x_m, t_s)`` callable as the wind of every carriageway (x = chainage).

    Parameters
    ----------
    wind : callable
        ``W(x_m, t_s) -> speed`` [m/s], numpy-vectorised in ``x_m`` (the idealised callables).
    direction_deg : float
        Meteorological direction (from) [deg].
    mean_mps, gust_mps : float or callable, optional
        The local mean wind used for trim at zone entry (default 0: the vehicles enter from calm, as in
        ``simulate_vehicle``) and the local gust reported with events and used to build zones (default:
        the peak of ``W`` over a probe grid, i.e. the idealised wind's own amplitude) [m/s]; a callable
        takes the chainage [m].
    """

    def __init__(self, wind, direction_deg: float = 270.0, mean_mps=0.0, gust_mps=None):
        self.wind = wind
        self.direction = float(direction_deg)
        self.mean = mean_mps
        self.gust = gust_mps

    def speed_mps(self, cw_index, chainage_m, t_s, height_m):
        """``W`` at the points (see :meth:`WindSource.speed_mps`).

        Parameters
        ----------
        cw_index, chainage_m, t_s, height_m
            As :meth:`WindSource.speed_mps` (only the chainage and the time are used).
        """
        x = np.asarray(chainage_m, dtype=float)
        return np.broadcast_to(np.asarray(self.wind(x.reshape(-1), float(t_s)), dtype=float),
                               (x.size,)).reshape(x.shape).copy()

    def direction_deg(self, cw_index, chainage_m, t_s):
        """The one direction everywhere (see :meth:`WindSource.direction_deg`).

        Parameters
        ----------
        cw_index, chainage_m, t_s
            As :meth:`WindSource.direction_deg`.
        """
        return np.full(np.shape(chainage_m), self.direction)

    def local_mean_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """``mean_mps`` (see :meth:`WindSource.local_mean_mps`).

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`WindSource.local_mean_mps` (only the chainage is used).
        """
        x = np.asarray(chainage_m, dtype=float)
        return np.asarray(self.mean(x) if callable(self.mean) else np.full(x.shape, float(self.mean)))

    def local_gust_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """``gust_mps``, or the peak of ``W`` at each position over 0-600 s (see
        :meth:`WindSource.local_gust_mps`).

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`WindSource.local_gust_mps` (only the chainage is used).
        """
        x = np.asarray(chainage_m, dtype=float)
        if callable(self.gust):
            return np.asarray(self.gust(x), dtype=float)
        if self.gust is not None:
            return np.full(x.shape, float(self.gust))
        # the callable's amplitude at each position over a probe of times (idealised winds are simple)
        times = np.linspace(0.0, 600.0, 601)
        return np.max([np.asarray(self.wind(x, t), dtype=float) for t in times], axis=0)


def turbulence_arguments(turbulence_intensity, wind_blows: bool = True) -> dict:
    """WindField's turbulence arguments from a scenario's ``wind.turbulence_intensity``.

    Parameters
    ----------
    turbulence_intensity : float or None
        Iu at 10 m; None takes the site terrain's value (EN 1991-1-4 Eq. 4.7, inside WindField), 0 switches
        turbulence off.
    wind_blows : bool
        False (U10 = 0) switches turbulence off too.

    Returns
    -------
    dict
        ``turbulence_intensity`` and ``turbulence`` keyword arguments of ``WindField``.
    """
    off = turbulence_intensity is not None and turbulence_intensity <= 0.0
    return {"turbulence_intensity": None if off else turbulence_intensity, "turbulence": wind_blows and not off}


class FieldWind(WindSource):
    """:class:`crosswind_traci.wind.field.WindField` as a :class:`WindSource` (carriageways by index).

    The field takes one carriageway per call; vehicles are grouped by carriageway (two groups on a dual
    carriageway), so the cost stays a few vectorised gathers per step; the per-step calls have compiled
    paths over both carriageways at once.

    Parameters
    ----------
    field : WindField
        The site's wind field.
    site : Site
        The site it was built for (carriageway order and anemometers).
    anemometer : str, optional
        The anemometer whose 10-minute mean is recorded with events and exposure; default: the site's first
        one.
    zone_times_s : sequence of float
        The times whose local gust the gust zones are built from: at each position the highest (default:
        t = 0 only; a storm's window centres make the zones cover the storm's peak).
    """

    def __init__(self, field, site, anemometer: str | None = None, zone_times_s=(0.0,)):
        self.field = field
        self.site = site
        self.cw_names = tuple(cw.name for cw in site.carriageways)
        names = [a.name for a in site.anemometers]
        self.anemometer_name = anemometer if anemometer is not None else (names[0] if names else None)
        self.zone_times_s = tuple(float(t) for t in zone_times_s)
        self._mean_cache: tuple[float, float] | None = None

    @classmethod
    def for_scenario(cls, scenario, site, duration_s: float):
        """The wind field of a scenario: U10, direction, turbulence intensity and the wind seed.

        The field's clock is SUMO's (``t_field = t_sumo``). Its turbulence is synthesised for ``duration_s``
        (the run's length from its start) and is periodic with that period, so a run starting from a warm
        state at t_start sees one whole period over [t_start, end) without a repeat.

        Parameters
        ----------
        scenario : Scenario
            The run's scenario (``wind``, ``wind_seed``, ``policy.anemometer``).
        site : Site
            Its site.
        duration_s : float
            The run's length [s].

        Returns
        -------
        FieldWind
        """
        w = scenario.wind
        field = WindField(site, u10_mps=w.speed_mps, direction_from_deg=w.direction_deg,
                          seed=scenario.wind_seed, duration_s=max(duration_s, 1.0),
                          **turbulence_arguments(w.turbulence_intensity, w.speed_mps > 0))
        return cls(field, site, anemometer=scenario.policy.anemometer)

    def _groups(self, cw_index):
        ci = np.asarray(cw_index, dtype=int).reshape(-1)
        for c in np.unique(ci):
            yield int(c), np.flatnonzero(ci == c)

    def speed_mps(self, cw_index, chainage_m, t_s, height_m):
        """The field's wind speed (see :meth:`WindSource.speed_mps`).

        Parameters
        ----------
        cw_index, chainage_m, t_s, height_m
            As :meth:`WindSource.speed_mps`.
        """
        x = np.asarray(chainage_m, dtype=float)
        h = np.asarray(height_m, dtype=float).reshape(-1)
        out = np.empty_like(x)
        t = float(t_s)
        for c, rows in self._groups(cw_index):
            out[rows] = self.field.speed_mps(self.cw_names[c], x[rows], t, h[rows][:, None] if x.ndim == 2
                                             else h[rows])
        return out

    def body_point_speeds_mps(self, cw_index, chainage_m, points_behind_m, t_s, height_m):
        """:meth:`WindSource.body_point_speeds_mps` in one compiled pass over both carriageways (the
        coupling's hot path: no grouping, no masks, no temporaries); the same values to the last bit.

        Parameters
        ----------
        cw_index, chainage_m, points_behind_m, t_s, height_m
            As :meth:`WindSource.body_point_speeds_mps`.
        """
        return self.field.body_point_speeds_mps(cw_index, chainage_m, points_behind_m,
                                                float(t_s), height_m)

    def local_mean_at_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """:meth:`local_mean_mps` for a few positions in one compiled pass (the same values but for log's
        last ulp).

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`WindSource.local_mean_mps`.
        """
        return self.field.point_values_mps(KIND_MEAN, cw_index, chainage_m, height_m, float(t_s))

    def local_gust_at_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """:meth:`local_gust_mps` for a few positions, like :meth:`local_mean_at_mps`.

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`WindSource.local_gust_mps`.
        """
        return self.field.point_values_mps(KIND_GUST, cw_index, chainage_m, height_m, float(t_s))

    def direction_deg(self, cw_index, chainage_m, t_s):
        """The storm's direction at ``t_s``, the same everywhere (see :meth:`WindSource.direction_deg`).

        Parameters
        ----------
        cw_index, chainage_m, t_s
            As :meth:`WindSource.direction_deg`.
        """
        return np.full(np.shape(chainage_m), float(self.field.direction_from_deg(float(t_s))))

    def local_mean_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """The field's local mean wind (see :meth:`WindSource.local_mean_mps`).

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`WindSource.local_mean_mps`.
        """
        x = np.asarray(chainage_m, dtype=float).reshape(-1)
        h = np.broadcast_to(np.asarray(height_m, dtype=float), x.shape)
        out = np.empty_like(x)
        for c, rows in self._groups(cw_index):
            out[rows] = self.field.local_mean_mps(self.cw_names[c], x[rows], h[rows], float(t_s))
        return out

    def local_mean_key(self, t_s: float):
        """The storm's U10 and direction at ``t_s``: ``WindField.local_mean_mps`` reads the time only
        through them (see :meth:`WindSource.local_mean_key`).

        Parameters
        ----------
        t_s : float
            Time [s].
        """
        t = float(t_s)
        return (float(self.field.u10_mps(t)), float(self.field.direction_from_deg(t)))

    def local_gust_mps(self, cw_index, chainage_m, height_m, t_s=0.0):
        """The expected gust (mean x Wieringa gust factor): conservative for zones (~5-10 % above the
        field's realised gusts); see :meth:`WindSource.local_gust_mps`.

        Parameters
        ----------
        cw_index, chainage_m, height_m, t_s
            As :meth:`WindSource.local_gust_mps`.
        """
        x = np.asarray(chainage_m, dtype=float).reshape(-1)
        h = np.broadcast_to(np.asarray(height_m, dtype=float), x.shape)
        out = np.empty_like(x)
        for c, rows in self._groups(cw_index):
            out[rows] = self.field.expected_gust_mps(self.cw_names[c], x[rows], h[rows],
                                                     float(t_s))
        return out

    def zone_gust_mps(self, cw_index, chainage_m, height_m):
        """The highest :meth:`local_gust_mps` over ``zone_times_s`` (see :meth:`WindSource.zone_gust_mps`).

        Parameters
        ----------
        cw_index, chainage_m, height_m
            As :meth:`WindSource.local_gust_mps`.
        """
        if len(self.zone_times_s) == 1:
            return self.local_gust_mps(cw_index, chainage_m, height_m, self.zone_times_s[0])
        return np.max([self.local_gust_mps(cw_index, chainage_m, height_m, t) for t in self.zone_times_s], axis=0)

    def anemometer_reading(self, t_s: float) -> float:
        """The anemometer's expected 10-minute mean for the window ending at ``t_s`` (the storm's mean at the
        mast, without the turbulence's sampling noise): see :meth:`WindSource.anemometer_reading`.

        Parameters
        ----------
        t_s
            As :meth:`WindSource.anemometer_reading`.
        """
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

    def anemometer_window_mps(self, anemometer: str, t_s: float, window_s: float) -> tuple[float, float]:
        """The mast's mean and 3-s gust of the synthesised field over the window (at least three field
        steps long): ``WindField.anemometer_reading``.

        Parameters
        ----------
        anemometer, t_s, window_s
            As :meth:`WindSource.anemometer_window_mps`.
        """
        return self.field.anemometer_reading(anemometer, t_s, window_s=max(window_s, 3 * self.field.dt_s))

    def describe(self) -> dict:
        """The field's parameters at t = 0, for ``run.json``."""
        f = self.field
        return {"model": "crosswind_traci.wind.field.WindField", "u10_mps": float(f.u10_mps(0.0)),
                "direction_from_deg": float(f.direction_from_deg(0.0)),
                "turbulence_intensity": float(f.turbulence_intensity), "turbulent": bool(f.turbulent),
                "anemometer": self.anemometer_name}
