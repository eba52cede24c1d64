"""Events (docs/glossary.md, "Events"): the event types, their levels, and the tracker of open events and rows.

One row per event, columns :data:`EVENT_COLUMNS`; the types (:data:`EVENT_TYPES`), as the coupling records
them at each step for every simulated vehicle (the assembly: :mod:`~crosswind_traci.coupling.step_events`):

``protrusion``
    The body outline (:mod:`~crosswind_traci.coupling.outline`: the length x width rectangle turned by the
    yaw angle, its exact corners) crosses a lane marking; per side, with what lies beyond (``lane``,
    ``shoulder``, ``median``). The excursion is capped at the road width beyond the marking.
``conflict``
    A protrusion into an adjacent lane while a vehicle there overlaps longitudinally: minimum lateral gap
    between the two outlines, lateral time-to-collision, ``contact`` (gap <= 0), ``near_miss`` (0 < gap <
    the near-miss gap, default 0.6 m = SUMO's default minGapLat) or ``proximity``.
``ltr_warning``
    An axle's load transfer ratio >= 0.9 (:data:`~crosswind_traci.physics.incidents.LTR_WARNING_LEVEL`,
    EN 14067-6's wheel-unloading level) at some instant of a step (``Fleet.peak_axle_ltr``).
``wheel_lift``
    A warning: an axle's load transfer ratio reaches 1 (the wheels of one side of that axle unloaded).
``sideslip_warning``
    An axle at its friction limit (``Fleet.friction_use`` >= ``SLIDE_FRACTION``), shorter than the hold.
``lift_off``, ``sideslip`` (incidents)
    The vehicle's load transfer ratio >= 1, or an axle at its friction limit, held for 0.5 s
    (:data:`~crosswind_traci.physics.incidents.INCIDENT_HOLD_S`): the row runs from the hold's onset to the
    incident.
``road_departure`` (an incident)
    The outline reaches the edge of the road beyond a marking (the hard shoulder's outer edge or the
    median barrier): the excursion equals the whole width beyond the marking.

After an incident the vehicle leaves the physics and the traffic: its open events close at the incident
time and none of its later events is counted.
"""
from __future__ import annotations

import numpy as np

from ..physics.incidents import INCIDENT_HOLD_S, LTR_WARNING_LEVEL, SLIDE_FRACTION, WHEEL_LIFT_LTR
from .outline import marking_excursions_m, outline_half_width_m

__all__ = ["EVENT_COLUMNS", "EVENT_TYPES", "INCIDENT_TYPES", "WARNING_TYPES", "BEYOND", "EventTracker",
           "beyond_marking_codes", "beyond_name", "classify_gap", "INCIDENT_HOLD_S", "LTR_WARNING_LEVEL",
           "SLIDE_FRACTION", "WHEEL_LIFT_LTR", "marking_excursions_m", "outline_half_width_m"]

EVENT_COLUMNS = (
    "run_id", "vehicle_id", "vehicle_class", "event_type", "direction", "zone", "feature_kind", "side",
    "beyond", "start_time_s", "end_time_s", "duration_s", "chainage_m", "peak_excursion_m", "peak_ltr",
    "peak_friction_use", "other_vehicle", "min_lateral_gap_m", "lateral_ttc_s", "conflict_kind",
    "local_mean_mps", "local_gust_mps", "anemometer_mean_mps", "mode", "unmitigated_upper_bound",
    # issue 11: where the event opened, as SUMO says it (coupling.sumo_outputs.event_place)
    "edge", "lane", "pos_m", "x_m", "y_m", "lon_deg", "lat_deg",
)

#: the warnings (docs/glossary.md): counted, the vehicle simulated on
WARNING_TYPES = ("ltr_warning", "wheel_lift", "sideslip_warning")
#: the incidents: after one the vehicle leaves the physics and the traffic
INCIDENT_TYPES = ("lift_off", "sideslip", "road_departure")
#: every event type of ``events.parquet``
EVENT_TYPES = ("protrusion", "conflict") + WARNING_TYPES + INCIDENT_TYPES


#: what lies beyond a marking, by the codes of :func:`beyond_marking_codes`
BEYOND = ("lane", "shoulder", "median")


def beyond_marking_codes(lane_index, lane_count, lefthand: bool):
    """What lies beyond the left and right markings of each vehicle's lane, as codes into :data:`BEYOND`
    (0 lane, 1 shoulder, 2 median: integer arrays in the per-step path, names only in the event rows).

    Lane 0 is the outer lane (next to the hard shoulder) in SUMO: on the right in a right-hand network,
    on the left in a left-hand one; the highest index lies next to the median.

    Parameters
    ----------
    lane_index : array_like of int
        Each vehicle's SUMO lane index.
    lane_count : array_like of int
        Lanes of each vehicle's edge.
    lefthand : bool
        A left-hand network.

    Returns
    -------
    tuple of ndarray of int8
        (left, right) codes.
    """
    idx = np.asarray(lane_index)
    n = np.asarray(lane_count)
    low_side = (idx == 0).astype(np.int8)            # 1 = shoulder beyond lane 0's outer marking
    high_side = (idx == n - 1).astype(np.int8) * 2   # 2 = median beyond the highest lane's inner one
    if lefthand:
        return low_side, high_side
    return high_side, low_side


def beyond_name(code) -> str:
    """A :func:`beyond_marking_codes` code as its name.

    Parameters
    ----------
    code : int
        0, 1 or 2.

    Returns
    -------
    str
        ``lane``, ``shoulder`` or ``median``.
    """
    return BEYOND[int(code)]


def classify_gap(min_gap_m: float, near_miss_gap_m: float) -> str:
    """A conflict's kind from its minimum lateral gap (docs/glossary.md, "Events").

    Parameters
    ----------
    min_gap_m : float
        The conflict's minimum lateral gap between the outlines [m].
    near_miss_gap_m : float
        The near-miss gap [m] (default 0.6 m, SUMO's default minGapLat).

    Returns
    -------
    str
        ``contact`` (gap <= 0), ``near_miss`` (0 < gap < near-miss gap) or ``proximity``.
    """
    if min_gap_m <= 0.0:
        return "contact"
    if min_gap_m < near_miss_gap_m:
        return "near_miss"
    return "proximity"


class EventTracker:
    """Open events and finished rows of one run.

    ``update_*`` methods take the vectorised state of the vehicles in zones at one time; an event opens
    when its condition becomes true and closes (becomes a row) when it becomes false, when the vehicle
    leaves its zone (:meth:`close_vehicle`), or at the end of the run (:meth:`close_all`).
    """

    def __init__(self, run_id: str, mode: str, near_miss_gap_m: float = 0.6):
        self.run_id = run_id
        self.mode = mode
        self.near_miss_gap_m = float(near_miss_gap_m)
        self.rows: list[dict] = []
        self._open: dict[tuple, dict] = {}
        #: the open events of each type (same dicts as in ``_open``, in the same insertion order), so that
        #: closing the events that ended looks only at the open events of that type
        self._open_by_type: dict[str, dict[tuple, dict]] = {t: {} for t in EVENT_TYPES}

    # -- generic open/peak/close
    def _touch(self, key, t_s, base, peak_fields: dict, min_fields: dict | None = None):
        """Open (``base()`` gives the event's description: called only when the event opens) or extend."""
        ev = self._open.get(key)
        if ev is None:
            ev = {**base(), "start_time_s": t_s, "end_time_s": t_s}
            ev.update(peak_fields)
            if min_fields:
                ev.update(min_fields)
            self._open[key] = ev
            self._open_by_type[key[1]][key] = ev
        else:
            ev["end_time_s"] = t_s
            for k, v in peak_fields.items():
                if v > ev[k]:
                    ev[k] = v
            for k, v in (min_fields or {}).items():
                if v < ev[k]:
                    ev[k] = v
        return ev

    def _extend_peak(self, t_s, keys, values, peak_field: str, describe):
        """Open or extend the events ``keys`` (one per row) with their peak values (the hot path of
        :meth:`_touch` for events with one peak field: most steps only extend events already open).
        ``describe(j)`` gives row j's description when its event opens."""
        open_ = self._open
        for j, (key, v) in enumerate(zip(keys, values)):
            ev = open_.get(key)
            if ev is None:
                ev = {**describe(j), "start_time_s": t_s, "end_time_s": t_s, peak_field: v}
                open_[key] = ev
                self._open_by_type[key[1]][key] = ev
            else:
                ev["end_time_s"] = t_s
                if v > ev[peak_field]:
                    ev[peak_field] = v

    def _close(self, key, t_s=None):
        ev = self._open.pop(key)
        self._open_by_type[key[1]].pop(key, None)
        if t_s is not None:
            ev["end_time_s"] = t_s
        self._finish(ev)

    def _finish(self, ev: dict):
        row = {c: None for c in EVENT_COLUMNS}
        row.update(ev)
        row["run_id"] = self.run_id
        row["mode"] = self.mode
        row["duration_s"] = float(row["end_time_s"] - row["start_time_s"])
        if row["event_type"] == "conflict":
            row["conflict_kind"] = classify_gap(row["min_lateral_gap_m"], self.near_miss_gap_m)
            row["unmitigated_upper_bound"] = self.mode == "fast"
        else:
            row["unmitigated_upper_bound"] = False
        self.rows.append(row)

    def _close_missing(self, t_s: float, event_types: tuple[str, ...], still_open: set):
        for event_type in event_types:
            of_type = self._open_by_type[event_type]
            if len(of_type) <= len(still_open):  # every open event of the type is still active
                continue
            for key in [k for k in of_type if k not in still_open]:
                self._close(key, t_s)

    def update_flags(self, t_s: float, event_type: str, flags, values, vehicle_ids, info, peak_field: str):
        """Open, extend or close one kind of per-vehicle warning (LTR warning, wheel lift, sideslip warning).

        Parameters
        ----------
        t_s : float
            Time [s].
        event_type : str
            One of :data:`EVENT_TYPES`.
        flags : array_like of bool
            Whether the condition holds for each vehicle row now.
        values : array_like of float
            The value whose peak the event records (an axle's load transfer ratio, friction use), per row.
        vehicle_ids : sequence of str
            SUMO id of each row.
        info : callable
            ``info(row) -> dict``: the row's description (called only when one of its events opens).
        peak_field : str
            The event column of the peak (``peak_ltr``, ``peak_friction_use``).
        """
        rows = np.flatnonzero(np.asarray(flags)).tolist()
        if not rows and not self._open_by_type[event_type]:
            return
        keys = [(vehicle_ids[i], event_type, "") for i in rows]
        vals = np.asarray(values, dtype=float)[rows].tolist() if rows else []
        self._extend_peak(t_s, keys, vals, peak_field,
                          lambda j: {**info(rows[j]), "event_type": event_type})
        self._close_missing(t_s, (event_type,), set(keys))

    def update_protrusions(self, t_s: float, exc_left, exc_right, beyond_left, beyond_right, vehicle_ids, info):
        """Open, extend or close the protrusion events, per side.

        Parameters
        ----------
        t_s : float
            Time [s].
        exc_left, exc_right : array_like of float
            Each row's excursion beyond its left and right marking [m] (:func:`marking_excursions_m`).
        beyond_left, beyond_right : array_like of int
            What lies beyond each marking (:func:`beyond_marking_codes`).
        vehicle_ids : sequence of str
            SUMO id of each row.
        info : callable
            ``info(row) -> dict``: the row's description (called only when one of its events opens).

        Returns
        -------
        list of tuple
            (row, side) of every protrusion now.
        """
        active = set()
        now = []
        for side, exc, beyond in (("left", exc_left, beyond_left), ("right", exc_right, beyond_right)):
            exc = np.asarray(exc)
            rows = np.flatnonzero(exc > 0.0).tolist()
            if not rows:
                continue
            keys = [(vehicle_ids[i], "protrusion", side) for i in rows]
            self._extend_peak(t_s, keys, exc[rows].astype(float).tolist(), "peak_excursion_m",
                              lambda j, rows=rows, side=side, beyond=beyond: {
                                  **info(rows[j]), "event_type": "protrusion", "side": side,
                                  "beyond": beyond_name(beyond[rows[j]])})
            active.update(keys)
            now.extend((i, side) for i in rows)
        self._close_missing(t_s, ("protrusion",), active)
        return now

    def update_conflicts(self, t_s: float, pairs, vehicle_ids, info):
        """Open, extend or close the conflict events.

        Parameters
        ----------
        t_s : float
            Time [s].
        pairs : sequence of tuple
            (row, side, other vehicle id, lateral gap [m], lateral TTC [s], excursion [m]) of every
            protrusion into a lane with a vehicle alongside now.
        vehicle_ids : sequence of str
            SUMO id of each row.
        info : callable
            ``info(row) -> dict``: the row's description (called only when one of its events opens).
        """
        active = set()
        for i, side, other, gap, ttc, exc in pairs:
            key = (vehicle_ids[i], "conflict", side, other)
            active.add(key)
            self._touch(key, t_s, lambda i=i, side=side, other=other: {
                **info(i), "event_type": "conflict", "side": side, "beyond": "lane", "other_vehicle": other},
                {"peak_excursion_m": float(exc)},
                {"min_lateral_gap_m": float(gap), "lateral_ttc_s": float(ttc)})
        self._close_missing(t_s, ("conflict",), active)

    def record_incident(self, vehicle_id: str, event_type: str, start_time_s: float, time_s: float,
                        description: dict, peaks: dict) -> None:
        """Close a vehicle's open events at its incident and add the incident's row.

        Parameters
        ----------
        vehicle_id : str
            SUMO vehicle id.
        event_type : str
            One of :data:`INCIDENT_TYPES`.
        start_time_s : float
            The onset of the held condition (the incident time for a road departure) [s].
        time_s : float
            The incident time [s]: the vehicle's open events end here.
        description : dict
            The row's description (vehicle, class, zone, feature kind, chainage, winds).
        peaks : dict
            Its peak columns (``peak_ltr``, ``peak_friction_use``, ``peak_excursion_m``, ``side``, ``beyond``).
        """
        if event_type not in INCIDENT_TYPES:
            raise ValueError(f"event_type {event_type!r}; allowed: {INCIDENT_TYPES}")
        self.close_vehicle(vehicle_id, time_s)
        self._finish({**description, **peaks, "event_type": event_type, "start_time_s": float(start_time_s),
                      "end_time_s": float(time_s)})

    def close_vehicle(self, vehicle_id: str, t_s: float):
        """Close the open events of a vehicle that leaves the physics (handed back to SUMO, gone, or an
        incident).

        Parameters
        ----------
        vehicle_id : str
            SUMO vehicle id.
        t_s : float
            Time [s].
        """
        for key in [k for k in self._open if k[0] == vehicle_id]:
            self._close(key, t_s)

    def close_all(self, t_s: float | None = None):
        """Close every open event (the end of the run).

        Parameters
        ----------
        t_s : float, optional
            End time [s]; None keeps each event's last time.
        """
        for key in list(self._open):
            self._close(key, t_s)

    def open_count(self) -> int:
        """Number of open events."""
        return len(self._open)
