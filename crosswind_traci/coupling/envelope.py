"""A run's operating envelope, checked before SUMO starts: no class may meet a speed and local mean wind at
which its drivers' closed loop is unstable (docs/physics.md, "Driver population and stability").

For every crosswind class of the demand, the highest speed it can drive in the zones and the highest local
mean wind (docs/glossary.md) it can meet there go to
:func:`~crosswind_traci.physics.stability.check_operating_envelope`, with the run's driver population and
aerodynamic scale:

- **speed**: each vType's ``maxSpeed``, and the zone lanes' highest speed limit x the upper bound of the
  vType's ``speedFactor`` distribution (``normc(mean, dev, lo, hi)``: ``hi``; a fixed factor with
  ``speedDev="0"``: the factor; otherwise SUMO's default cut, :data:`SUMO_SPEED_FACTOR_CUT`), the smaller of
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
from .local_mean import MEAN_TABLE_REFRESH_S
from .vehicles import CLASS_PARAM, WIND_HEIGHT_FRACTION
from .windsource import FieldWind, turbulence_arguments
from .zones import ZoneMap

#: SUMO's default cut of a vType's speedFactor distribution (``normc(1, dev, 0.2, 2)``): the upper bound of a
#: distribution given without one [-]
SUMO_SPEED_FACTOR_CUT = 2.0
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


def speed_factor_upper_bound(speed_factor: str | None, speed_dev: str | None) -> float:
    """The largest speed factor a vType's distribution can draw [-].

    Parameters
    ----------
    speed_factor : str or None
        The vType's ``speedFactor`` attribute: a number or a distribution (``normc(mean, dev, lo, hi)``).
    speed_dev : str or None
        Its ``speedDev`` attribute.

    Returns
    -------
    float
        ``hi`` of a ``normc``; the number itself when the deviation is 0; else :data:`SUMO_SPEED_FACTOR_CUT`.
    """
    if speed_factor is not None:
        m = _NORMC.match(speed_factor)
        if m:
            args = [float(a) for a in m.group(1).split(",")]
            if len(args) == 4:
                return args[3]
            if len(args) >= 2 and args[1] == 0.0:
                return args[0]
            return SUMO_SPEED_FACTOR_CUT
        try:
            value = float(speed_factor)
        except ValueError:
            return SUMO_SPEED_FACTOR_CUT
        if speed_dev is not None and float(speed_dev) == 0.0:
            return value
        return SUMO_SPEED_FACTOR_CUT
    if speed_dev is not None and float(speed_dev) == 0.0:
        return 1.0
    return SUMO_SPEED_FACTOR_CUT


def demand_vtypes(route_files) -> list[dict]:
    """The vTypes of the demand that name a crosswind class, with what bounds their speed and their height.

    Parameters
    ----------
    route_files : sequence of Path
        The scenario's route files.

    Returns
    -------
    list of dict
        ``vtype``, ``vehicle_class``, ``max_speed_mps`` (inf when the vType sets none), ``speed_factor_max``
        and ``height_m`` (the class's when the vType sets none).
    """
    out = []
    for rf in route_files:
        for vt in ET.parse(rf).getroot().iter("vType"):
            cls = next((p.get("value") for p in vt.iter("param") if p.get("key") == CLASS_PARAM), None)
            if not cls:
                continue
            height = vt.get("height")
            out.append({"vtype": vt.get("id"), "vehicle_class": cls,
                        "max_speed_mps": float(vt.get("maxSpeed")) if vt.get("maxSpeed") else math.inf,
                        "speed_factor_max": speed_factor_upper_bound(vt.get("speedFactor"), vt.get("speedDev")),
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
    readings = [float(wind.anemometer_reading(t)) for t in times]
    top_reading = max(readings) if readings and all(math.isfinite(r) for r in readings) else math.nan
    limits = sorted((r.threshold_mps, r.speed_kmh / 3.6) for r in scenario.policy.speed_limits)
    closure = scenario.policy.closure
    population = scenario.drivers.population()
    out = {}
    by_class: dict[str, list[dict]] = {}
    for vt in demand_vtypes(scenario.route_files):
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
                                  f"{v_kmh:g} km/h in its zones (vType maxSpeed, lane limit x speedFactor bound"
                                  f"{', posted limit' if v_kmh < speed_kmh(math.inf) else ''}) and meets local "
                                  f"means of up to {w_mps:.1f} m/s at U10 {scenario.wind.speed_mps:g} m/s; a posted "
                                  f"limit lets it drive at up to that limit x its speedFactor bound "
                                  f"{max(vt['speed_factor_max'] for vt in vts):g}]",
                                  file=scenario.file) from None
        out[cls] = ClassEnvelope(cls, speed_kmh(math.inf), top_mean, tuple(pieces))
    return out
