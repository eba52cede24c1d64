"""SUMO-native outputs of a run: events located on SUMO's edges and lanes, an SSM-shaped conflict log, and
additional files of the zones and events for sumo-gui.

- :func:`event_place`: where an event opens, as SUMO says it: ``edge``, ``lane`` (SUMO's ids), ``pos_m``
  (position on the lane), ``x_m``, ``y_m`` (SUMO's vehicle position: the front bumper's centre, as in FCD
  output) and, on a network with a projection (``<location projParameter>``, e.g. an OpenStreetMap
  import), ``lon_deg`` / ``lat_deg`` (SUMO's own ``simulation.convertGeo``; NaN without a projection).
- :class:`ConflictMeasures`: per conflict (ego, side, foe, begin), each step's time, the ego's and foe's
  positions and velocities, the lateral gap, lateral TTC and excursion: the spans and the measures of
  ``conflicts.xml``.
- :func:`write_ssm_log`: ``conflicts.xml`` in the SSM device's shape and naming (``<SSMLog>``, one
  ``<conflict begin end ego foe>`` each with ``<timeSpan>``, ``<egoPosition>``, ``<egoVelocity>``,
  ``<foePosition>``, ``<foeVelocity>``: SUMO's "x,y" per time step); the measures as ``crosswind.*``
  children with the SSM measures' attributes (``time``, ``position`` "x,y", ``value``, ``speed`` = the ego's
  speed, and ``foeSpeed``): ``crosswind.minLateralGap``, ``crosswind.minLateralTTC`` (``INF`` when never
  closing), ``crosswind.maxExcursion``; then ``crosswind.event`` (class, side, direction, zone, feature, kind,
  edge, lane) and ``crosswind.wind``. SUMO's own SSM measures (minTTC, maxDRAC, PET) are longitudinal and not
  computed here: SUMO's SSM device ignores lateral conflicts with a neighbouring lane's traffic.
- :func:`write_zones_additional`, :func:`write_events_additional`: ``zones.add.xml`` (a polygon per gust
  zone the run used, ``gustzone.<name>``) and ``events.add.xml`` (a POI per event, ``event.<k>``), drawn
  above the road (``layer`` > 0) and translucent: ``sumo-gui -n NET -a DIR/zones.add.xml,DIR/events.add.xml``.
"""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from xml.sax.saxutils import quoteattr

import numpy as np

from ..network.polygons import stretch_polygon

__all__ = ["PLACE_COLUMNS", "ConflictMeasures", "SumoOutputs", "event_place", "write_events_additional",
           "write_ssm_log", "write_zones_additional"]

#: the event columns of :func:`event_place`
PLACE_COLUMNS = ("edge", "lane", "pos_m", "x_m", "y_m", "lon_deg", "lat_deg")
#: sumo-gui layers: the road is drawn at 0; zones above it, events above the zones
ZONE_LAYER, EVENT_LAYER = 2, 4
#: translucent colours (r,g,b,a): zones yellow; events by type
ZONE_COLOR = "255,200,0,90"
EVENT_COLORS = {"protrusion": "255,120,0,200", "conflict": "255,0,0,220", "ltr_warning": "220,180,255,180",
                "wheel_lift": "200,120,255,200", "sideslip_warning": "120,200,255,180", "lift_off": "160,0,255,220",
                "sideslip": "0,160,255,220", "road_departure": "120,0,0,230"}
OTHER_EVENT_COLOR = "128,128,128,200"


def event_place(traci_module, vehicle_id: str, geo_referenced: bool) -> dict:
    """Where a vehicle is, as SUMO says it (the place of an event that opens now).

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (started).
    vehicle_id : str
        The vehicle.
    geo_referenced : bool
        The network has a projection (``Site.geo.has_projection``): lon / lat are computed.

    Returns
    -------
    dict
        :data:`PLACE_COLUMNS`: edge, lane, pos [m], x, y [m] and lon, lat [deg] (NaN without a projection).
    """
    veh = traci_module.vehicle
    x, y = veh.getPosition(vehicle_id)
    lon = lat = float("nan")
    if geo_referenced:
        lon, lat = traci_module.simulation.convertGeo(x, y)
    return {"edge": veh.getRoadID(vehicle_id), "lane": veh.getLaneID(vehicle_id),
            "pos_m": float(veh.getLanePosition(vehicle_id)), "x_m": float(x), "y_m": float(y),
            "lon_deg": float(lon), "lat_deg": float(lat)}


@dataclass
class _Record:
    ego: str
    side: str
    foe: str
    begin: float
    rows: list = field(default_factory=list)  # (t, ego x, y, vx, vy, speed, foe x, y, vx, vy, speed, gap, ttc, exc)


class ConflictMeasures:
    """Each conflict's time series (positions, velocities, gap, TTC, excursion), step by step.

    A conflict is the key (ego, side, foe) from the step it appears to the step it is gone, as the events'
    ``conflict`` rows (:class:`~crosswind_traci.coupling.events.EventTracker`): both begin at the same time,
    by which a row finds its series (:meth:`find`).

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (started): the vehicles' positions, speeds and headings.
    """

    def __init__(self, traci_module):
        self.traci = traci_module
        self.records: dict[tuple, _Record] = {}
        self._open: dict[tuple, _Record] = {}

    def _state(self, vid: str) -> tuple:
        veh = self.traci.vehicle
        x, y = veh.getPosition(vid)
        v, h = float(veh.getSpeed(vid)), math.radians(float(veh.getAngle(vid)))
        return float(x), float(y), v * math.sin(h), v * math.cos(h), v  # heading clockwise from north

    def add(self, t_s: float, pairs, vehicle_ids) -> None:
        """The conflicts of one step.

        Parameters
        ----------
        t_s : float
            Time [s].
        pairs : sequence of tuple
            (row, side, foe id, lateral gap [m], lateral TTC [s], excursion [m]), as
            :meth:`~crosswind_traci.coupling.events.EventTracker.update_conflicts` takes them.
        vehicle_ids : sequence of str
            SUMO id of each row.
        """
        now = {}
        for row, side, foe, gap, ttc, exc in pairs:
            key = (vehicle_ids[row], side, foe)
            rec = self._open.get(key)
            if rec is None:
                rec = _Record(key[0], side, foe, float(t_s))
                self.records[(*key, float(t_s))] = rec
            rec.rows.append((float(t_s), *self._state(key[0]), *self._state(foe), float(gap), float(ttc), float(exc)))
            now[key] = rec
        self._open = now

    def find(self, ego: str, side: str, foe: str, begin_s: float):
        """The series of the conflict (ego, side, foe) that began at ``begin_s``, or None.

        Parameters
        ----------
        ego, side, foe : str
            The event row's ``vehicle_id``, ``side``, ``other_vehicle``.
        begin_s : float
            Its ``start_time_s``.

        Returns
        -------
        _Record or None
        """
        return self.records.get((ego, side, foe, float(begin_s)))


def _f(v) -> str:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return "NA"
    if math.isinf(x):
        return "INF"
    return "NA" if math.isnan(x) else f"{x:.6g}"


def _missing(value) -> bool:
    """None, NaN, infinite or pandas' NA (without importing pandas: coupling.run loads it only for the outputs)."""
    if value is None or type(value).__name__ == "NAType":
        return True
    return isinstance(value, float) and not math.isfinite(value)


def _xy(x, y) -> str:
    return f"{x:.2f},{y:.2f}"


def _measure(parent, tag: str, row: tuple, value) -> None:
    ET.SubElement(parent, tag, {"time": _f(row[0]), "position": _xy(row[1], row[2]), "value": _f(value),
                                "speed": _f(row[5]), "foeSpeed": _f(row[10])})


def write_ssm_log(events, path, mode: str, run_id: str, measures: ConflictMeasures | None, note: str) -> None:
    """``conflicts.xml``: the conflict events in the SSM device's shape (module docstring).

    Parameters
    ----------
    events : pandas.DataFrame
        The run's events (``outputs.events_frame``).
    path : Path
        The file.
    mode : {"fast", "interactive"}
        The coupling mode (fast: every conflict an unmitigated upper bound).
    run_id : str
        The run's id.
    measures : ConflictMeasures or None
        The conflicts' series (None: the measures' values only, from the event rows).
    note : str
        What the mode's conflicts mean (``outputs.mode_note``).
    """
    root = ET.Element("SSMLog", {"generator": "crosswind_traci", "run": run_id, "mode": mode,
                                 "unmitigatedUpperBound": "true" if mode == "fast" else "false", "note": note})
    conf = events[events["event_type"] == "conflict"] if len(events) else events
    for r in conf.itertuples(index=False):
        c = ET.SubElement(root, "conflict", {"begin": _f(r.start_time_s), "end": _f(r.end_time_s),
                                             "ego": str(r.vehicle_id), "foe": str(r.other_vehicle)})
        rec = measures.find(str(r.vehicle_id), str(r.side), str(r.other_vehicle), r.start_time_s) if measures else None
        if rec is not None and rec.rows:
            a = np.array(rec.rows, dtype=float)
            ET.SubElement(c, "timeSpan", {"values": " ".join(_f(t) for t in a[:, 0])})
            for name, cols in (("egoPosition", (1, 2)), ("egoVelocity", (3, 4)), ("foePosition", (6, 7)),
                               ("foeVelocity", (8, 9))):
                ET.SubElement(c, name, {"values": " ".join(_xy(p, q) for p, q in a[:, cols])})
            _measure(c, "crosswind.minLateralGap", rec.rows[int(np.argmin(a[:, 11]))], np.min(a[:, 11]))
            _measure(c, "crosswind.minLateralTTC", rec.rows[int(np.argmin(a[:, 12]))], np.min(a[:, 12]))
            _measure(c, "crosswind.maxExcursion", rec.rows[int(np.argmax(a[:, 13]))], np.max(a[:, 13]))
        else:
            ET.SubElement(c, "crosswind.minLateralGap", {"value": _f(r.min_lateral_gap_m)})
            ET.SubElement(c, "crosswind.minLateralTTC", {"value": _f(r.lateral_ttc_s)})
            ET.SubElement(c, "crosswind.maxExcursion", {"value": _f(r.peak_excursion_m)})
        ET.SubElement(c, "crosswind.event", {
            "egoClass": str(r.vehicle_class), "side": str(r.side), "direction": str(r.direction), "zone": str(r.zone),
            "featureKind": str(r.feature_kind), "kind": str(r.conflict_kind), "chainage": _f(r.chainage_m),
            "edge": str(getattr(r, "edge", "") or ""), "lane": str(getattr(r, "lane", "") or "")})
        ET.SubElement(c, "crosswind.wind", {"localMean": _f(r.local_mean_mps), "localGust": _f(r.local_gust_mps)})
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def write_zones_additional(path, zones, carriageways, run_id: str) -> None:
    """``zones.add.xml``: one translucent polygon per gust zone the run used, above the road.

    Parameters
    ----------
    path : Path
        The file.
    zones : sequence of GustZone
        The run's zones.
    carriageways : sequence of Carriageway
        The site's carriageways (the zones' ``carriageway`` names them).
    run_id : str
        The run's id (in the file's comment).
    """
    by_name = {cw.name: cw for cw in carriageways}
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<!-- run {run_id}: the gust zones this run used (crosswind_traci); sumo-gui -a this file -->",
             "<additional>"]
    for z in zones:
        cw = by_name.get(z.carriageway)
        if cw is None or not hasattr(cw, "centre_xy_m"):
            continue
        ring = stretch_polygon(cw, z.start_chainage_m, z.end_chainage_m, margin_m=0.5)
        shape = " ".join(_xy(x, y) for x, y in ring)
        lines.append(f'    <poly id={quoteattr("gustzone." + z.name)} type="crosswind.gust_zone" color="{ZONE_COLOR}" '
                     f'fill="true" layer="{ZONE_LAYER}" shape="{shape}">')
        for key, value in (("carriageway", z.carriageway), ("start_chainage_m", f"{z.start_chainage_m:.2f}"),
                           ("end_chainage_m", f"{z.end_chainage_m:.2f}"), ("run_in_m", f"{z.run_in_m:.2f}")):
            lines.append(f"        <param key=\"{key}\" value={quoteattr(str(value))}/>")
        lines.append("    </poly>")
    lines.append("</additional>")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def write_events_additional(path, events, run_id: str) -> None:
    """``events.add.xml``: one translucent POI per event at its SUMO position, above the road and the zones.

    Parameters
    ----------
    path : Path
        The file.
    events : pandas.DataFrame
        The run's events (with ``x_m``, ``y_m``; rows without a position are left out).
    run_id : str
        The run's id (in the file's comment).
    """
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f"<!-- run {run_id}: one POI per event (crosswind_traci); sumo-gui -a this file -->", "<additional>"]
    for k, r in enumerate(events.itertuples(index=False)):
        x, y = getattr(r, "x_m", float("nan")), getattr(r, "y_m", float("nan"))
        if _missing(x) or _missing(y):
            continue
        color = EVENT_COLORS.get(str(r.event_type), OTHER_EVENT_COLOR)
        lines.append(f'    <poi id="event.{k}" type={quoteattr("crosswind." + str(r.event_type))} color="{color}" '
                     f'layer="{EVENT_LAYER}" x="{x:.2f}" y="{y:.2f}">')
        for key in ("vehicle_id", "vehicle_class", "start_time_s", "end_time_s", "side", "beyond", "edge", "lane",
                    "pos_m", "peak_excursion_m", "peak_ltr", "other_vehicle"):
            value = getattr(r, key, None)
            if _missing(value):
                continue
            lines.append(f"        <param key=\"{key}\" value={quoteattr(str(value))}/>")
        lines.append("    </poi>")
    lines.append("</additional>")
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


@dataclass
class SumoOutputs:
    """What the SUMO-native files of a run need from its coupling: the zones, the carriageways, the
    conflicts' series (all empty for a plain SUMO run)."""

    zones: tuple = ()
    carriageways: tuple = ()
    measures: ConflictMeasures | None = None

    @classmethod
    def of(cls, coupling) -> "SumoOutputs":
        """The SUMO outputs of a run's coupling (None: a plain SUMO run).

        Parameters
        ----------
        coupling : CrosswindCoupling or None
            The run's coupling.
        """
        if coupling is None:
            return cls()
        return cls(tuple(coupling.zone_map.zones), tuple(coupling.zone_map.carriageways),
                   getattr(coupling, "conflict_measures", None))

    def writers(self, events, mode: str, run_id: str, note: str) -> dict:
        """``conflicts.xml``, ``zones.add.xml`` and ``events.add.xml`` writers for the output set.

        Parameters
        ----------
        events : pandas.DataFrame
            The run's events.
        mode : {"fast", "interactive"}
            The coupling mode.
        run_id : str
            The run's id.
        note : str
            What the mode's conflicts mean.

        Returns
        -------
        dict
            File name -> ``writer(path)``.
        """
        return {"conflicts.xml": lambda p: write_ssm_log(events, p, mode, run_id, self.measures, note),
                "zones.add.xml": lambda p: write_zones_additional(p, self.zones, self.carriageways, run_id),
                "events.add.xml": lambda p: write_events_additional(p, events, run_id)}
