"""A run's operating envelope, checked before SUMO starts: no class may meet a speed and local mean wind at
which its drivers' closed loop is unstable (docs/physics.md, "Driver population and stability").

For every crosswind class of the demand, the highest speed it can drive in the zones and the highest local
mean wind (docs/glossary.md) it can meet there go to
:func:`~crosswind_traci.physics.stability.check_operating_envelope`, with the run's driver population and
aerodynamic scale:

- **speed**: each vType's ``maxSpeed`` (its vClass's SUMO default when it sets none), and the zone lanes'
  highest speed limit x the practical top of the vType's ``speedFactor`` distribution
  (:func:`speed_factor_upper_bound`: a ``normc``'s ``hi``, else the mean + 4 deviations), the smaller of
  the two;
- **wind**: the local mean at the vType's wind height (``height`` x
  :data:`~crosswind_traci.coupling.vehicles.WIND_HEIGHT_FRACTION`), the highest over the zones (every
  :data:`ZONE_STEP_M`) and over the run's times (every ``MEAN_TABLE_REFRESH_S``; a storm: its highest
  10-minute mean);
- **a speed-limit policy**: a posted limit caps the speed where the reading has reached its threshold, so the
  envelope is checked in pieces: below the lowest threshold at full speed up to the local means at which the
  reading reaches it (local means and the reading both scale with U10), above it at the limited speed up to
  the highest local mean. Assumed: the limit is in force whenever the reading is above its threshold (the
  operator's lag and averaging are not credited; a rule on gusts is treated as one on the mean, which
  reaches a threshold later: the sub-threshold winds are over-estimated, the check errs on the refusing
  side);
- **a ban of the class or a closure** ends its envelope at the rule's threshold: the class is checked up to
  the local means at which the reading reaches it. Assumed: the vehicles already in a zone when the rule
  comes on meet no stronger mean on their way out (the mean table refreshes every ``MEAN_TABLE_REFRESH_S``,
  a crossing takes minutes: a storm that is still rising adds a little that the check does not see).

A combination outside the stable set is a ConfigError naming the class, the speed, the wind, the margins
and the stable speed limit (``check_operating_envelope``), with the scenario file.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..physics.classes import load_vehicle_class
from ..physics.stability import check_operating_envelope
from ..wind.field import WindField
from ..wind.profile import GUST_WINDOW_S
from .local_mean import MEAN_TABLE_REFRESH_S
from .vehicles import CLASS_PARAM, WIND_HEIGHT_FRACTION
from .windsource import FieldWind, turbulence_arguments
from .zones import ZoneMap

#: SUMO's default cut of a vType's speedFactor distribution (``normc(1, dev, 0.2, 2)``) [-]
SUMO_SPEED_FACTOR_CUT = 2.0
#: standard deviations above the mean taken as a distribution's practical top without a cut of its own
SPEED_FACTOR_SIGMAS = 4.0
#: SUMO 1.28's defaults per vClass for a vType that does not set them (read from libsumo:
#: vehicletype.getMaxSpeed / getSpeedDeviation of vTypes with only a vClass): maxSpeed [m/s], speedDev [-]
SUMO_VCLASS_MAX_SPEED_MPS = {"passenger": 200 / 3.6, "delivery": 200 / 3.6, "truck": 130 / 3.6,
                             "trailer": 130 / 3.6, "bus": 100 / 3.6, "coach": 100 / 3.6}
SUMO_VCLASS_SPEED_DEV = {"passenger": 0.1, "delivery": 0.05, "truck": 0.05, "trailer": 0.05, "bus": 0.0,
                         "coach": 0.05}
#: chainage step at which the zones' local means are sampled [m]
ZONE_STEP_M = 5.0

_NORMC = re.compile(r"^\s*normc\s*\(([^)]*)\)\s*$")


@dataclass(frozen=True)
class ClassEnvelope:
    """What one class can meet in a run, and the pieces that were checked.

    Attributes
    ----------
    vehicle_class : str
        The crosswind class.
    max_speed_kmh : float
        Its highest speed in the zones without a posted limit [km/h].
    max_local_mean_mps : float
        The highest local mean wind it can meet in the zones [m/s].
    checked : tuple of (float, float)
        The (highest speed [km/h], highest local mean [m/s]) pieces given to ``check_operating_envelope``.
    """

    vehicle_class: str
    max_speed_kmh: float
    max_local_mean_mps: float
    checked: tuple

    def record(self) -> dict:
        """The envelope as ``run.json`` records it."""
        return {"max_speed_kmh": self.max_speed_kmh, "max_local_mean_mps": self.max_local_mean_mps,
                "checked": [list(p) for p in self.checked]}


def speed_factor_upper_bound(speed_factor: str | None, speed_dev: str | None, vclass: str | None = None) -> float:
    """The largest speed factor a vType's distribution draws in practice [-].

    A ``normc(mean, dev, lo, hi)`` gives ``hi``; a factor with a deviation of 0 the factor; otherwise
    (SUMO's default cut at :data:`SUMO_SPEED_FACTOR_CUT` is a numerical bound, not a driver) the mean plus
    :data:`SPEED_FACTOR_SIGMAS` deviations, at most the cut: a driver is drawn above it with a probability
    below 1e-4. The deviation a vType does not set is its vClass's SUMO default
    (:data:`SUMO_VCLASS_SPEED_DEV`).

    Parameters
    ----------
    speed_factor : str or None
        The vType's ``speedFactor`` attribute: a number or a distribution (``normc(mean, dev[, lo, hi])``).
    speed_dev : str or None
        Its ``speedDev`` attribute.
    vclass : str, optional
        Its ``vClass`` (default: passenger).

    Returns
    -------
    float
    """
    default_dev = SUMO_VCLASS_SPEED_DEV.get(vclass or "passenger", SUMO_VCLASS_SPEED_DEV["passenger"])
    mean, dev = 1.0, float(speed_dev) if speed_dev is not None else default_dev
    if speed_factor is not None:
        m = _NORMC.match(speed_factor)
        if m:
            args = [float(a) for a in m.group(1).split(",")]
            if len(args) == 4:
                return args[3]
            mean, dev = args[0], (args[1] if len(args) >= 2 else dev)
        else:
            try:
                mean = float(speed_factor)
            except ValueError:
                return SUMO_SPEED_FACTOR_CUT
    return min(SUMO_SPEED_FACTOR_CUT, mean + SPEED_FACTOR_SIGMAS * dev)


def demand_vtypes(route_files, classes: dict | None = None) -> list[dict]:
    """The vTypes of the demand that have a crosswind class, with what bounds their speed and their height.

    Parameters
    ----------
    route_files : sequence of Path
        The scenario's route files.
    classes : dict, optional
        vType id -> crosswind class as the scenario resolved it (``Scenario.vtype_classes``: its
        ``[vehicles]`` tables and the vClass defaults, :mod:`~crosswind_traci.coupling.vclass`); without it,
        or for a vType it does not list, the vType's own ``crosswind.class`` parameter.

    Returns
    -------
    list of dict
        ``vtype``, ``vehicle_class``, ``max_speed_mps`` (inf when the vType sets none), ``speed_factor_max``
        and ``height_m`` (the class's when the vType sets none).
    """
    out = []
    for rf in route_files:
        for vt in ET.parse(rf).getroot().iter("vType"):
            cls = (classes or {}).get(vt.get("id")) or next(
                (p.get("value") for p in vt.iter("param") if p.get("key") == CLASS_PARAM), None)
            if not cls or cls == "distribution":
                continue
            height = vt.get("height")
            out.append({"vtype": vt.get("id"), "vehicle_class": cls,
                        "max_speed_mps": float(vt.get("maxSpeed")) if vt.get("maxSpeed") else
                        SUMO_VCLASS_MAX_SPEED_MPS.get(vt.get("vClass") or "passenger", math.inf),
                        "speed_factor_max": speed_factor_upper_bound(vt.get("speedFactor"), vt.get("speedDev"),
                                                                     vt.get("vClass")),
                        "height_m": float(height) if height else float(load_vehicle_class(cls).height_m)})
    return out


def zone_lane_speed_mps(net_file, site, zones) -> float:
    """The highest speed limit of the lanes of the edges that touch a zone [m/s].

    Parameters
    ----------
    net_file : str or Path
        The built network.
    site : Site
        Its site (the carriageways).
    zones : sequence of GustZone
        The run's zones.

    Returns
    -------
    float
        [m/s]; 0 without zones.
    """
    edges = set(ZoneMap(site.carriageways, zones).edges)
    best = 0.0
    for _, el in ET.iterparse(str(net_file)):
        if el.tag == "lane" and el.get("id", "").rsplit("_", 1)[0] in edges:
            best = max(best, float(el.get("speed")))
    return best


def mean_wind(scenario, site) -> FieldWind:
    """The scenario's wind without its turbulence (the local means and the zones' gusts need no synthesis).

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    site : Site
        Its site.

    Returns
    -------
    FieldWind
    """
    w = scenario.wind
    args = {**turbulence_arguments(w.turbulence_intensity, w.speed_mps > 0), "turbulence": False}
    field = WindField(site, u10_mps=w.speed_mps, direction_from_deg=w.direction_deg, seed=scenario.wind_seed,
                      duration_s=1.0, **args)
    return FieldWind(field, site, anemometer=scenario.policy.anemometer)


def _run_times(wind, begin_s: float, end_s: float) -> list[float]:
    """The times at which the local means can differ (one per distinct ``local_mean_key``)."""
    times, seen = [], set()
    for t in np.arange(begin_s, end_s + MEAN_TABLE_REFRESH_S, MEAN_TABLE_REFRESH_S).tolist():
        key = wind.local_mean_key(t)
        if key is None or key not in seen:
            times.append(float(t))
            if key is not None:
                seen.add(key)
    return times


def zone_local_mean_mps(wind, site, zones, height_m: float, times) -> float:
    """The highest local mean wind in the zones at a height over the given times [m/s].

    Parameters
    ----------
    wind : WindSource
        The run's wind.
    site : Site
        Its site.
    zones : sequence of GustZone
        The zones.
    height_m : float
        The wind height [m].
    times : sequence of float
        Times [s].

    Returns
    -------
    float
    """
    names = [cw.name for cw in site.carriageways]
    best = 0.0
    for z in zones:
        x = np.append(np.arange(z.start_chainage_m, z.end_chainage_m, ZONE_STEP_M), z.end_chainage_m)
        ci = np.full(x.shape, names.index(z.carriageway))
        for t in times:
            best = max(best, float(np.max(wind.local_mean_mps(ci, x, np.full(x.shape, height_m), t))))
    return best


def run_envelope(scenario, site, wind, zones) -> dict[str, ClassEnvelope]:
    """Check the run's operating envelope (module docstring) and return it per class.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario (route files, network, policy, drivers, aerodynamic scale, times).
    site : Site
        Its site.
    wind : WindSource
        The run's wind (or :func:`mean_wind`).
    zones : sequence of GustZone
        The run's zones.

    Returns
    -------
    dict of str to ClassEnvelope

    Raises
    ------
    ConfigError
        Field ``operating envelope``: a class at a speed and a local mean wind outside its stable set.
    """
    if not zones:
        return {}
    lane_speed = zone_lane_speed_mps(scenario.net_file, site, zones)
    times = _run_times(wind, scenario.begin_s, scenario.end_s)
    # the reading of the U10 at each time, as if steady (the 10-minute window's lag behind a rising storm is
    # not credited; the label reading lags by half a window of real time, which a compressed storm's clock
    # does not have); none: NaN, no rule ever acts
    readings = [float(wind.anemometer_reading(t + GUST_WINDOW_S / 2.0)) for t in times]
    top_reading = max((r for r in readings if math.isfinite(r)), default=math.nan)
    limits = sorted((r.threshold_mps, r.speed_kmh / 3.6) for r in scenario.policy.speed_limits)
    closure = scenario.policy.closure
    population = scenario.drivers.population()
    out = {}
    by_class: dict[str, list[dict]] = {}
    for vt in demand_vtypes(scenario.route_files, dict(scenario.vtype_classes)):
        by_class.setdefault(vt["vehicle_class"], []).append(vt)
    for cls, vts in sorted(by_class.items()):
        top_mean = max(zone_local_mean_mps(wind, site, zones, vt["height_m"] * WIND_HEIGHT_FRACTION, times)
                       for vt in vts)

        def speed_kmh(limit_mps: float) -> float:
            return 3.6 * max(min(vt["max_speed_mps"], min(lane_speed, limit_mps) * vt["speed_factor_max"])
                             for vt in vts)

        # a ban of the class or a closure: nobody of it meets the winds above the rule's threshold
        stops = [r.threshold_mps for r in scenario.policy.bans if cls in r.classes]
        stops += [closure.threshold_mps] if closure is not None else []
        stop = min(stops, default=math.inf)
        pieces = []
        cap, lower = math.inf, 0.0
        for threshold, limit in [p for p in limits if p[0] < stop] + [(stop, math.inf)]:
            if math.isfinite(top_reading) and lower > top_reading:
                break
            upper = 1.0 if not (math.isfinite(threshold) and math.isfinite(top_reading)) else min(
                1.0, threshold / top_reading)
            pieces.append((round(speed_kmh(cap), 3), round(top_mean * upper, 3)))
            if not math.isfinite(top_reading):
                break   # no reading: no rule ever acts
            cap, lower = min(cap, limit), threshold
        for v_kmh, w_mps in pieces:
            try:
                check_operating_envelope(cls, v_kmh, w_mps, population, scenario.aero_coefficient_scale)
            except ConfigError as err:
                raise ConfigError(err.field, err.value, f"{err.allowed} [the run: class {cls!r} drives at up to "
                                  f"{v_kmh:.0f} km/h in its zones (vType maxSpeed, lane limit x speedFactor bound"
                                  f"{', posted limit' if v_kmh < speed_kmh(math.inf) else ''}) and meets local "
                                  f"means of up to {w_mps:.1f} m/s at U10 {scenario.wind.speed_mps:g} m/s; a posted "
                                  f"limit lets it drive at up to that limit x its speedFactor bound "
                                  f"{max(vt['speed_factor_max'] for vt in vts):g}]",
                                  file=scenario.file) from None
        out[cls] = ClassEnvelope(cls, speed_kmh(math.inf), top_mean, tuple(pieces))
    return out
