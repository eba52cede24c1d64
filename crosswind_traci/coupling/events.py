"""Events (docs/glossary.md, "Events"): protrusions, conflicts, lift-off and its warning, sideslip.

The geometry is vectorised over all vehicles in zones (:func:`outline_half_width_m`,
:func:`marking_excursions_m`); the bookkeeping of open events (start, peak, end) runs only for the few
vehicles that have one. One row per event, columns :data:`EVENT_COLUMNS`.

Protrusion
    The body outline (length x width rectangle, turned by the yaw angle relative to the lane) crosses a
    lane marking. The outline is centred on the centre of gravity's lateral position: the body centre
    lies ``d = L/2 - x_cg`` ahead of the c.g., which moves it sideways by ``d sin(psi)``; with ``|psi|``
    of a few degrees and ``|d|`` < 1 m that is < 5 cm and is neglected (stated assumption). Lateral
    half-extent of the turned rectangle: ``h = W/2 |cos psi| + L/2 |sin psi|``. Excursion beyond the left
    marking ``y + h - w/2``, beyond the right one ``-(y - h) - w/2`` (y = lateral offset, positive left;
    w = lane width). Recorded per side with what lies beyond: ``lane`` (an adjacent lane of the same
    direction), ``shoulder`` (the outer edge) or ``median`` (the inner edge).
Conflict
    A protrusion into an adjacent lane while a vehicle in that lane overlaps it longitudinally: minimum
    lateral gap between the outlines (negative = overlap), lateral time-to-collision (gap / closing
    lateral speed; inf when not closing), ``contact`` (gap <= 0) or ``near_miss`` (0 < gap < near-miss
    gap, default 0.6 m = SUMO's default minGapLat) or ``proximity`` (farther).
Lift-off
    load transfer ratio >= 1 on any axle; warning >= 0.9.
Sideslip
    an axle's lateral force demand reaches its friction limit (the physics core's flag).
"""
from __future__ import annotations

import numpy as np

EVENT_COLUMNS = (
    "run_id", "vehicle_id", "vehicle_class", "event_type", "direction", "zone", "feature_kind", "side",
    "beyond", "start_time_s", "end_time_s", "duration_s", "chainage_m", "peak_excursion_m", "peak_ltr",
    "other_vehicle", "min_lateral_gap_m", "lateral_ttc_s", "conflict_kind", "local_mean_mps",
    "local_gust_mps", "anemometer_mean_mps", "mode", "unmitigated_upper_bound",
)

EVENT_TYPES = ("protrusion", "conflict", "lift_off", "lift_off_warning", "sideslip")

#: docs/glossary.md: lift-off at LTR >= 1, warning at >= 0.9
LIFT_OFF_LTR = 1.0
LIFT_OFF_WARNING_LTR = 0.9


def outline_half_width_m(length_m, width_m, yaw_rad):
    """Lateral half-extent of a vehicle's outline: its length x width rectangle turned by the yaw angle.

    Notes
    -----
    .. math:: h = \\frac{W}{2} |\\cos \\psi| + \\frac{L}{2} |\\sin \\psi|

    The outline is centred on the centre of gravity's lateral position (the body centre's sideways shift
    ``(L/2 - x_cg) sin(psi)`` is < 5 cm at a few degrees of yaw and neglected).

    Parameters
    ----------
    length_m, width_m : float or array
        The body's length and width [m].
    yaw_rad : float or array
        Yaw angle relative to the lane [rad].

    Returns
    -------
    float or ndarray
        h [m]
    """
    yaw = np.asarray(yaw_rad, dtype=float)
    return 0.5 * np.asarray(width_m) * np.abs(np.cos(yaw)) + 0.5 * np.asarray(length_m) * np.abs(np.sin(yaw))


def marking_excursions_m(offset_left_m, half_width_m, lane_width_m):
    """Distance of the outline beyond the left and the right lane marking (> 0: protruding).

    Notes
    -----
    With the lateral offset :math:`y` (positive left), the outline's half-extent :math:`h` and the lane
    width :math:`w`: beyond the left marking :math:`y + h - w/2`, beyond the right one :math:`-(y - h) - w/2`.

    Parameters
    ----------
    offset_left_m : float or array
        Lateral offset of the centre of gravity from the lane centre [m], positive left.
    half_width_m : float or array
        The outline's lateral half-extent [m] (:func:`outline_half_width_m`, computed once per step and
        reused for the conflicts' gaps).
    lane_width_m : float or array
        Lane width [m].

    Returns
    -------
    tuple of ndarray
        (left, right) excursions [m].
    """
    y = np.asarray(offset_left_m, dtype=float)
    half_lane = 0.5 * np.asarray(lane_width_m, dtype=float)
    return y + half_width_m - half_lane, -(y - half_width_m) - half_lane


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
        """Open, extend or close one kind of per-vehicle event (lift-off, its warning, sideslip).

        Parameters
        ----------
        t_s : float
            Time [s].
        event_type : str
            One of :data:`EVENT_TYPES`.
        flags : array_like of bool
            Whether the condition holds for each vehicle row now.
        values : array_like of float
            The value whose peak the event records (the load transfer ratio), per row.
        vehicle_ids : sequence of str
            SUMO id of each row.
        info : callable
            ``info(row) -> dict``: the row's description (called only when one of its events opens).
        peak_field : str
            The event column of the peak (``peak_ltr``).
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

    def close_vehicle(self, vehicle_id: str, t_s: float):
        """Close the open events of a vehicle that leaves its zone.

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
