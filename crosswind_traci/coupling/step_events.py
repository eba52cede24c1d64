"""The events of one coupling step (docs/glossary.md, "Events"; types in :mod:`~crosswind_traci.coupling.events`).

:class:`StepEvents` turns the state of the simulated vehicles at one time into the event tracker's opens,
extends and closes: the outline against the lane's markings (:mod:`~crosswind_traci.coupling.outline`,
the exact corners; excursions capped at the road width beyond the marking, an outline at the road's edge
a road departure), the conflicts with the vehicles alongside (the same outlines), the warnings from the
Fleet's event quantities over the last call (``peak_axle_ltr``, ``friction_use``), and the incidents the
physics reports (``incident``, ``incident_time_s``, the holds). The geometry is vectorised over every
simulated vehicle; the bookkeeping runs only for the few with an event.
"""
from __future__ import annotations

import numpy as np

from ..physics import columns as C
from .conflicts import (adjacent_lane_index, closing_speed_mps, lane_ranges, lateral_gap_m, lateral_ttc_s,
                        overlaps_longitudinally)
from .events import LTR_WARNING_LEVEL, SLIDE_FRACTION, WHEEL_LIFT_LTR, beyond_marking_codes, beyond_name
from .outline import (DEFAULT_MEDIAN_SIDE_WIDTH_M, DEFAULT_SHOULDER_WIDTH_M, excursions_beyond_markings_m,
                      outline_extents_m, room_beyond_markings_m)
from .sumo_outputs import event_place
from .vehicles import WIND_HEIGHT_FRACTION

#: the physics' incident codes -> event types
INCIDENT_OF_CODE = {C.LIFTED: "lift_off", C.SIDESLIP: "sideslip"}


class StepEvents:
    """The event assembly of a :class:`~crosswind_traci.coupling.plugin.CrosswindCoupling`.

    Parameters
    ----------
    coupling : CrosswindCoupling
        The coupling whose state it reads: its fleet, per-slot arrays (``_s``), zone edges (``_ze``), zones,
        feature labels, local-mean tables, vTypes, wind, anemometer, driving side, event tracker.
    shoulder_width_m, median_width_m : float
        The paved widths beyond the outer lane and beyond the median-side lane [m]
        (:func:`~crosswind_traci.coupling.outline.room_beyond_markings_m`).
    """

    def __init__(self, coupling, shoulder_width_m: float = DEFAULT_SHOULDER_WIDTH_M,
                 median_width_m: float = DEFAULT_MEDIAN_SIDE_WIDTH_M):
        self.c = coupling
        self.shoulder_width_m = float(shoulder_width_m)
        self.median_width_m = float(median_width_m)
        self._anem: tuple[float, float] | None = None

    # ------------------------------------------------------------------ descriptions
    def describe(self, vid: str, s: int, t_s: float) -> dict:
        """The description of an event of the vehicle in slot ``s`` that opens at ``t_s``.

        Parameters
        ----------
        vid : str
            SUMO vehicle id.
        s : int
            Its slot.
        t_s : float
            Time [s].

        Returns
        -------
        dict
            vehicle, class, direction, zone (the one it is in or left last), feature kind, chainage, local
            mean and gust, anemometer mean.
        """
        c = self.c
        sa = c._s
        cw, ch = int(sa.cw[s]), float(sa.chainage_m[s])
        hh = float(sa.height_m[s]) * WIND_HEIGHT_FRACTION
        if self._anem is None or self._anem[0] != t_s:
            self._anem = (t_s, float(c.anemometer(t_s)) if c.anemometer is not None else float("nan"))
        zone = c.zone_map.zones[sa.zone[s]]
        return dict(vehicle_id=vid, vehicle_class=c._vtypes.class_names[sa.cls[s]], direction=zone.carriageway,
                    zone=zone.name, feature_kind=c._labels.names[int(c._labels.codes([cw], [ch])[0])],
                    chainage_m=ch,
                    local_mean_mps=float(c._means.at(sa.cw[[s]], sa.cls[[s]], sa.chainage_m[[s]], t_s)[0]),
                    local_gust_mps=float(c.wind.local_gust_at_mps(np.array([cw]), np.array([ch]), np.array([hh]),
                                                                  t_s)[0]),
                    anemometer_mean_mps=self._anem[1],
                    **event_place(c.traci, vid, c._geo_referenced))  # where SUMO has it (issue 11)

    # ------------------------------------------------------------------ the step
    def step(self, t_s: float, vids, slots, polled, record: bool = True) -> list[tuple[int, str, float, str]]:
        """Open, extend and close the events at time ``t_s`` (SUMO's positions, the offsets now in SUMO, the
        Fleet's quantities of the call that ended at ``t_s``).

        Parameters
        ----------
        t_s : float
            Time [s].
        vids : list of str
            The simulated vehicles (in a zone, or decaying after their exit).
        slots : ndarray of int64
            Their slots.
        polled : _Polled
            The vehicles on the polled edges (the neighbours of the conflicts).
        record : bool
            Record the events (False before the counted time: only the road departures are found).

        Returns
        -------
        list of tuple
            (row, side, excursion [m], beyond) of each vehicle whose outline reached the road's edge: a road
            departure, for the coupling to record and take out.
        """
        c = self.c
        sa, fleet = c._s, c.fleet
        y = sa.offset_m[slots]
        yaw = np.asarray(fleet.yaw_angle_rad[slots], dtype=float)
        left, right = outline_extents_m(y, yaw, sa.length_m[slots], sa.width_m[slots], sa.cg_m[slots])
        lane, lane_w, n_lanes = sa.lane[slots], sa.lane_width_m[slots], sa.lane_count[slots]
        exc_l, exc_r = excursions_beyond_markings_m(left, right, lane_w)
        room_l, room_r = room_beyond_markings_m(lane, n_lanes, lane_w, c.lefthand, self.shoulder_width_m,
                                                self.median_width_m)
        off_l, off_r = exc_l >= room_l, exc_r >= room_r     # at the road's edge
        exc_l, exc_r = np.minimum(exc_l, room_l), np.minimum(exc_r, room_r)
        ltr = np.asarray(fleet.peak_axle_ltr[slots], dtype=float)
        friction = np.asarray(fleet.friction_use[slots], dtype=float)
        warn, lift, slide = ltr >= LTR_WARNING_LEVEL, ltr >= WHEEL_LIFT_LTR, friction >= SLIDE_FRACTION
        ev = c.events
        bl, br = beyond_marking_codes(lane, n_lanes, c.lefthand)
        out = [(k, "left" if off_l[k] else "right", float(exc_l[k] if off_l[k] else exc_r[k]),
                beyond_name(bl[k] if off_l[k] else br[k])) for k in np.flatnonzero(off_l | off_r).tolist()]
        if not record or (not ((exc_l > 0) | (exc_r > 0) | warn | slide).any() and ev.open_count() == 0):
            return out

        def info(k: int) -> dict:
            return self.describe(vids[k], int(slots[k]), t_s)

        now = ev.update_protrusions(t_s, exc_l, exc_r, bl, br, vids, info)
        ev.update_flags(t_s, "ltr_warning", warn, ltr, vids, info, "peak_ltr")
        ev.update_flags(t_s, "wheel_lift", lift, ltr, vids, info, "peak_ltr")
        ev.update_flags(t_s, "sideslip_warning", slide, friction, vids, info, "peak_friction_use")
        pairs = self._conflict_pairs(now, bl, br, slots, left, right, exc_l, exc_r, polled)
        ev.update_conflicts(t_s, pairs, vids, info)
        c.conflict_measures.add(t_s, pairs, vids)  # conflicts.xml's spans and measures (issue 11)
        return out

    def physics_incidents(self, slots) -> list[tuple[int, str, float, float]]:
        """The incidents the last ``Fleet.advance`` completed.

        Parameters
        ----------
        slots : ndarray of int64
            The slots advanced.

        Returns
        -------
        list of tuple
            (row, event type, onset [s], incident time [s]) in simulation time: the hold's onset is the
            incident time minus the hold.
        """
        fleet, sa = self.c.fleet, self.c._s
        code = np.asarray(fleet.incident[slots])
        out = []
        for k in np.flatnonzero(code != 0).tolist():
            s = int(slots[k])
            kind = INCIDENT_OF_CODE[int(code[k])]
            t_inc = float(sa.entry_time_s[s] + fleet.incident_time_s[s])
            hold = float(fleet.lift_hold_s[s] if kind == "lift_off" else fleet.slide_hold_s[s])
            out.append((k, kind, t_inc - hold, t_inc))
        return out

    def incident_peaks(self, s: int, kind: str) -> dict:
        """The peak columns of a physics incident's row.

        Parameters
        ----------
        s : int
            The vehicle's slot.
        kind : str
            ``lift_off`` or ``sideslip``.

        Returns
        -------
        dict
            ``peak_ltr`` (the vehicle's load transfer ratio for a lift-off, the axles' largest for a sideslip)
            and ``peak_friction_use``.
        """
        fleet = self.c.fleet
        ltr = fleet.peak_vehicle_ltr[s] if kind == "lift_off" else fleet.peak_axle_ltr[s]
        return {"peak_ltr": float(ltr), "peak_friction_use": float(fleet.friction_use[s])}

    # ------------------------------------------------------------------ conflicts
    def _conflict_pairs(self, now, bl, br, slots, left, right, exc_l, exc_r, polled):
        """(row, side, other, lateral gap, lateral TTC, excursion) for each protrusion into an adjacent lane
        with a vehicle there that overlaps it longitudinally (``left``, ``right``: each row's outline extents,
        :func:`~crosswind_traci.coupling.outline.outline_extents_m`)."""
        c = self.c
        sa, ze = c._s, c._ze
        pairs = []
        into_lane = [(k, side) for k, side in now if (bl[k] if side == "left" else br[k]) == 0
                     and sa.edge[slots[k]] >= 0]
        if not into_lane:
            return pairs
        veh = c.traci.vehicle
        rows = np.array([k for k, _ in into_lane], dtype=np.int64)
        adj = adjacent_lane_index(sa.lane[slots[rows]], np.array([side == "left" for _, side in into_lane]),
                                  c.lefthand).astype(np.int64)
        order, lo, hi = lane_ranges(polled.edge, polled.lane, sa.edge[slots[rows]], adj)
        row_of = np.full(sa.capacity, -1, dtype=np.int64)
        row_of[slots] = np.arange(slots.size)
        for (k, side), a, b in zip(into_lane, lo, hi):
            if a == b:
                continue
            s = int(slots[k])
            e = sa.edge[s]
            ego_pos = sa.chainage_m[s] - ze.start_chainage_m[e]
            v_e = (sa.offset_m[s] - sa.prev_offset_m[s]) / c.dt_s
            to_left = side == "left"
            for j in order[a:b].tolist():
                other = polled.ids[j]
                so = c._slot_of.get(other)
                if so is not None:
                    o_len, o_wid, o_cg = float(sa.length_m[so]), float(sa.width_m[so]), float(sa.cg_m[so])
                else:
                    info = c._vtypes.lookup(veh.getTypeID(other))
                    o_len, o_wid, o_cg = info.length_m, info.width_m, info.cg_from_front_m
                if not overlaps_longitudinally(ego_pos, sa.length_m[s], float(polled.pos_m[j]), o_len):
                    continue
                if so is not None:
                    ko = int(row_of[so])
                    v_o = (float(sa.offset_m[so]) - float(sa.prev_offset_m[so])) / c.dt_s
                    if ko >= 0:
                        o_left, o_right = float(left[ko]), float(right[ko])
                    else:
                        o_left, o_right = outline_extents_m(float(sa.offset_m[so]), float(c.fleet.yaw_angle_rad[so]),
                                                            o_len, o_wid, o_cg)
                else:   # placed by SUMO: at its lateral lane position, straight
                    v_o = 0.0
                    o_left, o_right = outline_extents_m(c._sign * float(veh.getLateralLanePosition(other)), 0.0,
                                                        o_len, o_wid, o_cg)
                gap = lateral_gap_m(to_left, float(ze.lane_width_m[e]), float(left[k]), float(right[k]),
                                    float(o_left), float(o_right))
                exc = float(exc_l[k]) if to_left else float(exc_r[k])
                pairs.append((k, side, other, float(gap), lateral_ttc_s(gap, closing_speed_mps(to_left, v_e, v_o)),
                              exc))
        return pairs
