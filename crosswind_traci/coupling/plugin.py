"""The plugin object: crosswind dynamics for every vehicle in a gust zone, inside a user's TraCI script.

Usage (libsumo, or ``traci`` over a socket: the same calls)::

    import libsumo as traci
    from crosswind_traci.coupling import CrosswindCoupling

    traci.start(["sumo", "-n", net, "-r", routes, "--step-length", "0.1"])
    coupling = CrosswindCoupling(traci, site, wind, zones, run_seed=42)
    while traci.simulation.getMinExpectedNumber() > 0:
        traci.simulationStep()
        coupling.step()            # after each simulationStep()
    coupling.finish()              # closes open events; coupling.events.rows, coupling.exposure_rows()
    traci.close()

Each :meth:`CrosswindCoupling.step` reads the vehicles on the edges of the carriageways that have a zone
(never every vehicle of the network), opens a physics state for those that entered a zone (trimmed to the
local mean wind; driver drawn with ``derive_seed(run_seed, vehicle_id)``), keeps simulating those that left
one until their deviation has decayed (:mod:`~crosswind_traci.coupling.handback`: no snap at a zone's end),
follows SUMO's lane changes, adds exposure, records events (docs/glossary.md, "Events";
:mod:`~crosswind_traci.coupling.step_events`), advances the dynamics, takes out the vehicles with an
incident and puts the new lateral offsets into SUMO
(:func:`~crosswind_traci.coupling.offset.apply_lateral_offset`).

**Incidents.** A vehicle whose physics reports a lift-off or a sideslip, or whose outline reaches the road's
edge (a road departure), is recorded, leaves the physics and is removed from SUMO (``vehicle.remove``):
the traffic consequences of an accident (a blocked lane, its clearance, the operator's closure) are not
modelled, and SUMO's own default for a collision (``--collision.action teleport``) is likewise to take
the vehicles off the road; a wreck left standing would block its lane for the rest of the run and one
driving on would collect exposure and events the glossary excludes. ``incidents`` counts them by type.

**One-step lag.** ``step()`` called after the simulation step that ends at time t reads SUMO's state at t
(positions, speeds, headings), advances the dynamics from t to t + dt with them, and sets the offsets for
t + dt: they take effect in the user's next ``simulationStep()`` (explicit coupling). SUMO's FCD output
writes the row of step t after the TraCI commands that follow that step, so FCD ``posLat`` at time t
already shows the offset for t + dt.

**What it leaves alone.** It subscribes to nothing and changes no speed mode, route or setting of the
user's. In ``mode="interactive"`` it clears laneChangeMode bits 8-9 of a vehicle while the vehicle is in
a zone (so SUMO does not refuse the 1 mm sublane nudge) and restores the user's value when it leaves.
SUMO's own lane changes go on inside the zones (the wind's deviation carries over to the new lane);
docs/coupling.md describes them and the interactive mode's limits.
"""
from __future__ import annotations

import contextlib
import itertools
import time
from typing import NamedTuple

import numpy as np

from ..errors import ConfigError
from ..physics import Fleet
from ._traci_calls import _Calls
from .events import INCIDENT_TYPES, EventTracker
from .exposure import ExposureTable
from .handback import handback_due, off_carriageway_rows, settled_now
from .labels import FeatureLabels
from .local_mean import LocalMeanTables
from .offset import (MODES, apply_lateral_offset, interactive_lane_change_mode, network_is_lefthand,
                     posLat_sign, relative_wind_angle_deg)
from .outline import DEFAULT_MEDIAN_SIDE_WIDTH_M, DEFAULT_SHOULDER_WIDTH_M
from .slots import SlotArrays
from .step_events import StepEvents
from .step_timings import StepTimings
from .sumo_outputs import ConflictMeasures
from .vehicles import WIND_HEIGHT_FRACTION, Drivers, VehicleTypes
from .zones import ZoneEdges, ZoneMap

__all__ = ["CrosswindCoupling", "StepTimings", "WIND_HEIGHT_FRACTION"]


class _Polled(NamedTuple):
    """The vehicles on the polled edges at one step, one row each: ids, edge codes, lane indices, lane
    positions [m], chainages [m], carriageways, zones (-1: outside every zone), and the rows inside a
    zone."""

    ids: list
    edge: np.ndarray
    lane: np.ndarray
    pos_m: np.ndarray
    chainage_m: np.ndarray
    cw: np.ndarray
    zone: np.ndarray
    inside: np.ndarray


class _Rows(NamedTuple):
    """The simulated vehicles of one step, one row each: ids; edge codes (-1: off the carriageways), lane
    indices, chainages [m], carriageways, zones (-1 for those outside every zone), whether it is outside
    every zone (decaying after its exit), whether it is off the carriageways, its lane's width [m] and its
    edge's lane count; the first ``n_in`` rows are the vehicles in a zone."""

    ids: list
    edge: np.ndarray
    lane: np.ndarray
    chainage_m: np.ndarray
    cw: np.ndarray
    zone: np.ndarray
    outside: np.ndarray
    off_road: np.ndarray
    lane_width_m: np.ndarray
    lane_count: np.ndarray
    n_in: int


class CrosswindCoupling:
    """Crosswind dynamics for the vehicles in gust zones of a running SUMO simulation.

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (already started).
    carriageways : Site or sequence of Carriageway
        The site (its carriageways, features and ``lefthand`` are used) or carriageway objects
        (``name``, ``edges``, ``edge_start_chainage_m``, ``edge_length_m``, optional ``gap_edges`` /
        ``gap_length_m``).
    wind : WindSource
        See :mod:`crosswind_traci.coupling.windsource`.
    zones : sequence of GustZone
        The gust zones (see :mod:`crosswind_traci.coupling.zones`).
    fleet : physics Fleet, optional
        Default: a new ``crosswind_traci.physics.Fleet``.
    mode : {"fast", "interactive"}
        How offsets reach SUMO (:func:`~crosswind_traci.coupling.offset.apply_lateral_offset`).
    run_seed : int
        Base of every driver's seed (``derive_seed(run_seed, vehicle_id)``).
    lefthand : bool, optional
        Default: from the site, else detected from the lane geometry.
    count_from_s : float
        Events and exposure before this time [s] (the warm-up) are not recorded.
    near_miss_gap_m : float
        Lateral gap below which a conflict is a near miss [m] (docs/glossary.md: 0.6 m, SUMO's default
        minGapLat).
    features : sequence, optional
        Site features (``carriageway``, ``start_chainage_m``, ``end_chainage_m``, ``kind``) that label
        events and exposure; default: the site's.
    anemometer : callable, optional
        ``anemometer(t_s) -> 10-minute mean [m/s]`` recorded with events and exposure.
    driver_factory : callable, optional
        ``driver_factory(vehicle_class, seed) -> driver`` passed to ``Fleet.add``; default: a draw from
        ``driver_population`` with ``numpy.random.default_rng(seed)``.
    run_id : str
        The run's id, in every event row.
    vtype_classes : dict, optional
        vType id -> crosswind class (default: the vType's ``crosswind.class`` parameter, read via TraCI).
    driver_population : crosswind_traci.physics.DriverPopulation, optional
        The population drivers are drawn from (default: ``DriverPopulation()``).
    friction_scale : float
        Road friction on the tires' peak friction (1 = dry), passed to ``Fleet.add``.
    shoulder_width_m, median_width_m : float
        Paved widths beyond the outer lane (the hard shoulder) and beyond the median-side lane [m]: an
        outline that reaches their edge is a road departure
        (:func:`~crosswind_traci.coupling.outline.room_beyond_markings_m`).

    Attributes
    ----------
    incidents : dict
        Incidents by type (:data:`~crosswind_traci.coupling.events.INCIDENT_TYPES`), counted or not.
    removed_vehicles : list of str
        The vehicles taken out of SUMO after an incident.
    handbacks : dict
        Vehicles handed back to SUMO after a zone exit: ``decayed`` (the conditions of
        :mod:`~crosswind_traci.coupling.handback`), ``forced`` (after ``MAX_TRAIL_S``).
    """

    def __init__(self, traci_module, carriageways, wind, zones, *, fleet=None, mode: str = "fast",
                 run_seed: int = 0, lefthand: bool | None = None, count_from_s: float = 0.0,
                 near_miss_gap_m: float = 0.6, features=None, anemometer=None, driver_factory=None,
                 run_id: str = "run", vtype_classes: dict | None = None, driver_population=None,
                 friction_scale: float = 1.0, shoulder_width_m: float = DEFAULT_SHOULDER_WIDTH_M,
                 median_width_m: float = DEFAULT_MEDIAN_SIDE_WIDTH_M):
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r} is not valid; allowed: {', '.join(MODES)}")
        self.traci = traci_module
        self._calls = _Calls(traci_module)
        site = carriageways if hasattr(carriageways, "carriageways") else None
        cws = site.carriageways if site is not None else tuple(carriageways)
        self.zone_map = ZoneMap(cws, zones, whole_carriageways=True)
        self.wind = wind
        self.mode = mode
        self.run_seed = int(run_seed)
        if lefthand is None:
            lefthand = bool(site.lefthand) if site is not None else network_is_lefthand(traci_module)
        self.lefthand = bool(lefthand)
        self._sign = posLat_sign(self.lefthand)
        self.count_from_s = float(count_from_s)
        self.features = tuple(features if features is not None else (site.features if site is not None else ()))
        self.anemometer = anemometer
        self.driver_factory = driver_factory
        self._drivers = Drivers(self.run_seed, driver_factory, driver_population)
        self.friction_scale = float(friction_scale)
        #: SUMO's own lane changes of vehicles in zones, and lane re-assignments after a wind crossing
        self.lane_changes = {"sumo": 0, "wind_crossings": 0, "sumo_manoeuvre_steps": 0}
        self.untrimmed_entries = 0  # vehicles whose trim had no steady state (entered from calm instead)
        self.incidents = {k: 0 for k in INCIDENT_TYPES}
        self.removed_vehicles: list[str] = []
        self.handbacks = {"decayed": 0, "forced": 0}
        self.vtype_classes = dict(vtype_classes or {})
        self.fleet = Fleet() if fleet is None else fleet
        self._prepare_classes()
        self.events = EventTracker(run_id, mode, near_miss_gap_m)
        self.dt_s = float(traci_module.simulation.getDeltaT())
        self._ze = ZoneEdges.from_sumo(self.zone_map, traci_module)
        self._zone_start = np.array([z.start_chainage_m for z in self.zone_map.zones])
        self._zone_end = np.array([z.end_chainage_m for z in self.zone_map.zones])
        self._s = SlotArrays(256)  # per-slot book-keeping, aligned with the Fleet's slots
        self._slot_of: dict[str, int] = {}
        self._vid_of: dict[int, str] = {}
        self._labels = FeatureLabels.from_features(self.features, self.zone_map.carriageways)
        self._means = LocalMeanTables(wind, self._labels.lengths)
        self._vtypes = VehicleTypes(traci_module, self.vtype_classes,
                                    lambda height_m: self._means.add_class(height_m * WIND_HEIGHT_FRACTION))
        self._exposure = ExposureTable(len(self.zone_map.zones), len(self._labels.names))
        self.timings = StepTimings()
        self.offset_log: list[tuple[float, str, float]] | None = None
        self._step_events = StepEvents(self, shoulder_width_m, median_width_m)
        self._geo_referenced = bool(site is not None and site.geo.has_projection)  # events' lon, lat
        self.conflict_measures = ConflictMeasures(traci_module)

    # ------------------------------------------------------------------ helpers
    def _prepare_classes(self):
        """Load every class the run's vTypes name and check one drawn driver of each before the first step
        (the check looks at everything but the sampling phase, so without spreads in the population one
        check covers the class), so that the first vehicle of a class does not pay for it inside the loop.
        A class or driver that fails is left to fail at its first entry, as it would without this."""
        for cls in sorted(set(self.vtype_classes.values())):
            with contextlib.suppress(ConfigError):
                self.fleet.prepare([cls], [self._drivers.draw(cls, "")])

    def enable_offset_log(self):
        """Record (time [s], vehicle id, offset [m]) of every offset set in ``offset_log`` (tests, plots)."""
        self.offset_log = []

    @property
    def active_vehicle_ids(self) -> list[str]:
        """The vehicles simulated now: in a zone, or decaying after their zone exit."""
        return list(self._slot_of)

    def overhead_us_per_zone_vehicle_step(self) -> float:
        """The coupling's CPU time per vehicle-step in a zone so far [us]."""
        return 1e6 * self.timings.seconds / max(1, self.timings.zone_vehicle_steps)

    # ------------------------------------------------------------------ the step
    def step(self) -> None:
        """Advance the crosswind dynamics by one SUMO step; call after each ``simulationStep()``."""
        clock = self.timings
        t0 = clock.start()
        t_s = float(self.traci.simulation.getTime())
        polled = self._poll_zone_edges()
        clock.lap("traci_read")
        rows = self._rows(polled, t_s)
        clock.lap("leave")
        n = len(rows.ids)
        if n == 0:
            self._tick(t0, 0)
            return
        vids = rows.ids
        speed, heading = self._motion(vids)
        clock.lap("traci_read")
        self._enter_new(rows, polled, speed, heading, t_s)
        clock.lap("enter")
        slots = np.array(list(map(self._slot_of.__getitem__, vids)), dtype=np.int64)
        dist, passages = self._update_slots(slots, rows, speed, t_s)
        clock.lap("bookkeeping")
        counted = t_s >= self.count_from_s
        if counted:
            self._expose(slots, dist, passages, t_s)
            clock.lap("exposure")
        out = self._step_events.step(t_s, vids, slots, polled, record=counted)
        keep = np.ones(n, dtype=bool)
        for k, side, exc, beyond in out:  # road departures: the outline at the road's edge
            self._take_out(vids[k], int(slots[k]), "road_departure", t_s, t_s, counted,
                           {"peak_excursion_m": exc, "side": side, "beyond": beyond})
            keep[k] = False
        clock.lap("events")
        self._advance(slots, rows, speed, heading, t_s, keep)
        for k, kind, onset, t_inc in self._step_events.physics_incidents(slots):
            if keep[k]:
                s = int(slots[k])
                self._take_out(vids[k], s, kind, onset, t_inc, counted, self._step_events.incident_peaks(s, kind))
                keep[k] = False
        self._handback(t_s, vids, slots, rows.outside, keep)
        if not keep.all():
            idx = np.flatnonzero(keep)
            vids, slots = [vids[i] for i in idx.tolist()], slots[idx]
        self._apply_offsets(t_s, vids, slots)
        clock.lap("traci_write")
        self._tick(t0, n)

    def _poll_zone_edges(self) -> _Polled:
        """Step 1: the vehicles on the polled edges (those of the carriageways with a zone), the only scan.

        Per lane: the lane index comes with the list; SUMO lists an edge's vehicles lane by lane, so the
        order is the edge lists' (pinned by tests/coupling/test_coupling_hotpath.py)."""
        c = self._calls
        on_lanes = list(map(c.ids_on_lane, self._ze.lane_ids))   # one C-level loop over the lanes
        counts = np.fromiter(map(len, on_lanes), dtype=np.int64, count=len(on_lanes))
        ids = list(itertools.chain.from_iterable(on_lanes))
        lanes = np.repeat(self._ze.lane_index, counts)
        codes_a = np.repeat(self._ze.lane_edge, counts)
        pos = np.fromiter(map(c.lane_pos, ids), dtype=float, count=len(ids))
        chain = self._ze.start_chainage_m[codes_a] + pos
        cwi = self._ze.carriageway[codes_a]
        zone = self._ze.zone[codes_a]
        straddle = np.flatnonzero(zone == -2)
        if straddle.size:  # edges across a zone's end: locate by chainage (compiled ZoneMap.locate)
            self.zone_map.locate_rows(cwi, chain, straddle, zone)
        return _Polled(ids, codes_a, lanes, pos, chain, cwi, zone, np.flatnonzero(zone >= 0))

    def _rows(self, polled: _Polled, t_s: float) -> _Rows:
        """Step 2: the simulated vehicles: those in a zone, then those still decaying after their exit (on a
        polled edge, or off the carriageways); the vehicles gone from the simulation leave."""
        inz = polled.inside
        ze = self._ze
        ids = polled.ids if inz.size == len(polled.ids) else [polled.ids[i] for i in inz.tolist()]
        sel, off = inz, []
        if self._slot_of:
            here = set(ids)
            outside = [v for v in self._slot_of if v not in here]
            if outside:
                row_of = {v: j for j, v in enumerate(polled.ids)}
                trail = []
                for v in outside:
                    j = row_of.get(v)
                    if j is not None:
                        trail.append(j)
                    elif self._exists(v):
                        off.append(v)
                    else:
                        self._leave(v, t_s, still_in_sim=False)
                if trail:
                    sel = np.concatenate([inz, np.array(trail, dtype=np.int64)])
                    ids = ids + [polled.ids[j] for j in trail]
        edge, lane = polled.edge[sel], polled.lane[sel]
        chain, cw, zone = polled.chainage_m[sel], polled.cw[sel], polled.zone[sel]
        width, count = ze.lane_width_m[edge], ze.lane_count[edge]
        if off:
            s_off = np.array([self._slot_of[v] for v in off], dtype=np.int64)
            o_lane, o_width, o_count = off_carriageway_rows(self.traci, off)
            ids = ids + off
            edge = np.concatenate([edge, np.full(len(off), -1, np.int64)])
            lane = np.concatenate([lane, o_lane])
            chain = np.concatenate([chain, self._s.chainage_m[s_off]])
            cw = np.concatenate([cw, self._s.cw[s_off]])
            zone = np.concatenate([zone, np.full(len(off), -1, np.int64)])
            width, count = np.concatenate([width, o_width]), np.concatenate([count, o_count])
        n_in = inz.size
        outside = np.arange(len(ids)) >= n_in
        return _Rows(ids, edge, lane, chain, cw, zone, outside, edge < 0, width, count, n_in)

    def _motion(self, vids):
        """Step 3: SUMO's speed [m/s] and heading [deg] of the simulated vehicles at t."""
        c = self._calls
        return np.array(list(map(c.speed, vids)), dtype=float), np.array(list(map(c.angle, vids)), dtype=float)

    def _enter_new(self, rows: _Rows, polled: _Polled, speed, heading, t_s):
        """Step 4: a physics state for each vehicle that entered a zone."""
        new = [k for k in range(rows.n_in) if rows.ids[k] not in self._slot_of]
        if new:
            kk = np.asarray(new, dtype=np.int64)
            self._enter([rows.ids[k] for k in new], rows.chainage_m[kk], rows.cw[kk], rows.zone[kk], rows.edge[kk],
                        rows.lane[kk], speed[kk], heading[kk], t_s)

    def _update_slots(self, slots, rows: _Rows, speed, t_s):
        """Step 5: lane changes since the last step (re-referenced, see :meth:`_lane_changed`), then the slots'
        edge, lane, chainage, zone, lane width and speed; zone exits and re-entries. Returns the distance
        travelled since the last step [m] (0 across a carriageway change, a backwards step or a jump of more
        than 1 km; speed x step off the carriageways) and the passages to count (1 at a re-entry)."""
        s = self._s
        edge, lane, chain, cw = rows.edge, rows.lane, rows.chainage_m, rows.cw
        changed = np.flatnonzero((s.edge[slots] == edge) & (s.lane[slots] != lane))
        for k in changed.tolist():
            self._lane_changed(int(slots[k]), int(lane[k]))
        dist = np.where(cw == s.cw[slots], chain - s.chainage_m[slots], 0.0)
        dist[(dist < 0.0) | (dist > 1e3)] = 0.0
        if rows.off_road.any():
            dist[rows.off_road] = speed[rows.off_road] * self.dt_s
        inside = ~rows.outside
        left_before = np.isfinite(s.left_zone_s[slots])
        passages = (inside & left_before).astype(np.int64)    # back in a zone while decaying
        s.left_zone_s[slots[inside]] = np.nan
        s.left_zone_s[slots[rows.outside & ~left_before]] = t_s  # left its zone now
        s.settled_s[slots[inside]] = 0.0
        s.edge[slots] = edge
        s.lane[slots] = lane
        s.chainage_m[slots] = chain
        s.zone[slots[inside]] = rows.zone[inside]
        s.speed_mps[slots] = speed
        s.lane_width_m[slots] = rows.lane_width_m
        s.lane_count[slots] = rows.lane_count
        return dist, passages

    def _advance(self, slots, rows: _Rows, speed, heading, t_s, keep):
        """Step 7: the dynamics from t to t + dt of the rows ``keep`` (not taken out by a road departure), with
        the wind at each vehicle's body points (calm off the carriageways, where the model has no wind)."""
        clock = self.timings
        tp = time.process_time()
        if not keep.all():
            slots, speed, heading = slots[keep], speed[keep], heading[keep]
            rows = rows._replace(cw=rows.cw[keep], chainage_m=rows.chainage_m[keep], off_road=rows.off_road[keep])
        points = self._s.points[slots]     # (n, P) behind the bumper (cached at entry)
        height = self._s.height_m[slots] * WIND_HEIGHT_FRACTION
        # sample only each class's own points (a car has 4 of the coach's 12); the other columns stay NaN
        # for the Fleet, which skips them
        wind_speed = self.wind.body_point_speeds_mps(rows.cw, rows.chainage_m, points, t_s, height)
        if rows.off_road.any():
            w = wind_speed[rows.off_road]
            wind_speed[rows.off_road] = np.where(np.isnan(w), np.nan, 0.0)
        wind_dir = self.wind.direction_deg(rows.cw, rows.chainage_m, t_s)
        angle = np.deg2rad(relative_wind_angle_deg(wind_dir, heading))
        clock.lap("wind")
        self.fleet.advance(slots, self.dt_s, speed, wind_speed, angle)
        clock.lap("physics_core")
        clock.physics_seconds += time.process_time() - tp

    def _take_out(self, vid: str, s: int, kind: str, onset_s: float, t_s: float, counted: bool, peaks: dict):
        """An incident: its row (if counted), the vehicle out of the physics and out of SUMO."""
        self.incidents[kind] += 1
        if counted:
            self.events.record_incident(vid, kind, onset_s, t_s, self._step_events.describe(vid, s, onset_s), peaks)
        else:
            self.events.close_vehicle(vid, t_s)
        self._slot_of.pop(vid)
        self._vid_of.pop(s, None)
        self.fleet.remove(np.array([s], dtype=np.int64))
        try:
            self.traci.vehicle.remove(vid)
            self.removed_vehicles.append(vid)
        except self._calls.TraCIException:  # arrived in the same step
            pass

    def _handback(self, t_s, vids, slots, outside, keep):
        """Step 8: the vehicles outside their zone whose deviation has decayed go back to SUMO
        (:mod:`~crosswind_traci.coupling.handback`)."""
        rows = np.flatnonzero(outside & keep)
        if rows.size == 0:
            return
        s = self._s
        ss = slots[rows]
        ok = settled_now(self.fleet.lateral_offset_m[ss], s.offset_m[ss], self.fleet.yaw_rate_radps[ss], self.dt_s)
        s.settled_s[ss] = np.where(ok, s.settled_s[ss] + self.dt_s, 0.0)
        done, forced = handback_due(s.settled_s[ss], s.left_zone_s[ss], t_s)
        for k in np.flatnonzero(done | forced).tolist():
            self.handbacks["forced" if forced[k] else "decayed"] += 1
            self._leave(vids[rows[k]], t_s, still_in_sim=True)
            keep[rows[k]] = False

    def _apply_offsets(self, t_s, vids, slots):
        """Step 9: the Fleet's new offsets (for t + dt) into the book-keeping and into SUMO."""
        off = np.asarray(self.fleet.lateral_offset_m[slots], dtype=float)
        self._s.prev_offset_m[slots] = self._s.offset_m[slots]
        self._s.offset_m[slots] = off
        if self.mode == "interactive":
            # SUMO's own lane changes: a vehicle whose lane-change model wants (and may) change lanes is left
            # to SUMO's sublane manoeuvre for this step (it moves it at its own lateral speed); the wind's
            # deviation carries over when the lane index changes (see _lane_changed)
            keep = self._calls.wants_lane_change(vids)
            if keep.any():
                self.lane_changes["sumo_manoeuvre_steps"] += int(keep.sum())
                ctrl = np.flatnonzero(~keep)
                apply_lateral_offset(self.traci, [vids[i] for i in ctrl.tolist()], self._sign * off[ctrl], self.mode)
            else:
                apply_lateral_offset(self.traci, vids, self._sign * off, self.mode)
        else:
            apply_lateral_offset(self.traci, vids, self._sign * off, self.mode)
        if self.offset_log is not None:
            t_next = t_s + self.dt_s
            self.offset_log.extend((t_next, v, o) for v, o in zip(vids, off.tolist()))

    def _tick(self, t0: float, n: int):
        self.timings.calls += 1
        self.timings.zone_vehicle_steps += n
        self.timings.seconds += time.process_time() - t0

    def _exists(self, vid: str) -> bool:
        try:
            self.traci.vehicle.getLaneIndex(vid)
            return True
        except self._calls.TraCIException:  # the vehicle has arrived
            return False

    # ------------------------------------------------------------------ enter / leave / lane change
    def _enter(self, vids, chain, cwi, zone, edge_codes, lanes, speed, heading, t_s):
        veh = self.traci.vehicle
        info = [self._vtypes.lookup(veh.getTypeID(v)) for v in vids]
        classes = [self._vtypes.class_names[i.code] for i in info]
        height = np.array([i.height_m for i in info]) * WIND_HEIGHT_FRACTION
        mean = np.asarray(self.wind.local_mean_at_mps(cwi, chain, height, t_s), dtype=float)
        wdir = np.asarray(self.wind.direction_deg(cwi, chain, t_s), dtype=float)
        trim_angle = np.deg2rad(relative_wind_angle_deg(wdir, heading))
        drivers = [self._drivers.draw(cl, v) for cl, v in zip(classes, vids)]
        try:
            slots = np.asarray(self._add(classes, speed, chain, drivers, mean, trim_angle), dtype=np.int64)
        except ConfigError:
            # a local mean wind a vehicle cannot hold trimmed (it would lift off or slide in steady wind):
            # add those one by one, from calm (the events then show what the wind does to it)
            out = []
            for k in range(len(vids)):
                args = ([classes[k]], speed[k:k + 1], chain[k:k + 1], [drivers[k]])
                try:
                    out.append(int(self._add(*args, mean[k:k + 1], trim_angle[k:k + 1])[0]))
                except ConfigError:
                    self.untrimmed_entries += 1
                    out.append(int(self._add(*args, 0.0, trim_angle[k:k + 1])[0]))
            slots = np.array(out, dtype=np.int64)
        self._s.grow(int(slots.max()) + 1)
        off = np.asarray(self.fleet.lateral_offset_m[slots], dtype=float)
        s = self._s
        s.cw[slots], s.edge[slots], s.lane[slots], s.zone[slots] = cwi, edge_codes, lanes, zone
        s.cls[slots] = [i.code for i in info]
        s.chainage_m[slots] = chain
        s.offset_m[slots] = off
        s.prev_offset_m[slots] = off
        s.length_m[slots] = [i.length_m for i in info]
        s.width_m[slots] = [i.width_m for i in info]
        s.height_m[slots] = [i.height_m for i in info]
        s.cg_m[slots] = [i.cg_from_front_m for i in info]
        s.speed_mps[slots] = speed
        s.lc_mode[slots] = -1
        s.entry_time_s[slots] = t_s
        s.left_zone_s[slots] = np.nan
        s.settled_s[slots] = 0.0
        s.set_points(slots, np.asarray(self.fleet.body_sample_points_m(slots), dtype=float))
        for v, k in zip(vids, slots.tolist()):
            self._slot_of[v] = k
            self._vid_of[k] = v
            if self.mode == "interactive":
                mode = int(veh.getLaneChangeMode(v))
                s.lc_mode[k] = mode
                veh.setLaneChangeMode(v, interactive_lane_change_mode(mode))
        if t_s >= self.count_from_s:
            # one passage per entry, and the distance from the zone's start to the first position seen
            # (at most one step's travel: a vehicle inserted inside the zone counts from its insertion)
            d0 = np.clip(np.asarray(chain) - self._zone_start[zone], 0.0, np.asarray(speed) * self.dt_s)
            self._expose(slots, d0, np.ones(slots.size, np.int64), t_s)

    def _add(self, classes, speed, chain, drivers, trim_speed, trim_angle):
        if self.friction_scale != 1.0:
            return self.fleet.add(classes, speed, chain, drivers, trim_speed, trim_angle,
                                  friction_scale=self.friction_scale)
        return self.fleet.add(classes, speed, chain, drivers, trim_speed, trim_angle)

    def _leave(self, vid: str, t_s: float, still_in_sim: bool):
        """The vehicle leaves the physics: gone from the simulation, or handed back to SUMO's placement."""
        s = self._slot_of.pop(vid)
        self._vid_of.pop(s, None)
        if t_s >= self.count_from_s and not np.isfinite(self._s.left_zone_s[s]):
            # gone inside its zone: the distance from the last position seen to the zone's end (at most one
            # step's travel)
            z1 = self._zone_end[self._s.zone[s]]
            d1 = min(max(z1 - self._s.chainage_m[s], 0.0), self._s.speed_mps[s] * self.dt_s)
            self._expose(np.array([s]), np.array([d1]), np.zeros(1, np.int64), t_s)
        self.events.close_vehicle(vid, t_s)
        self.fleet.remove(np.array([s], dtype=np.int64))
        if still_in_sim:
            try:
                # back to SUMO's own lateral placement (the lane centre): within HANDBACK_OFFSET_M of it
                apply_lateral_offset(self.traci, [vid], [0.0], "fast")
                if self._s.lc_mode[s] >= 0:
                    self.traci.vehicle.setLaneChangeMode(vid, int(self._s.lc_mode[s]))
            except self._calls.TraCIException:  # arrived in the same step
                pass

    def _lane_changed(self, s: int, new_lane: int):
        """SUMO moved the vehicle in slot ``s`` to another lane of the same edge."""
        lane_w = float(self._s.lane_width_m[s])
        lanes_left = (new_lane - int(self._s.lane[s])) * (-1 if self.lefthand else 1)
        off = float(self._s.offset_m[s])
        # did the model's own offset carry the centre of gravity across the marking?
        crossed_by_wind = self.mode == "interactive" and abs(off) > 0.5 * lane_w and \
            np.sign(off) == np.sign(lanes_left)
        if crossed_by_wind:
            self.lane_changes["wind_crossings"] += 1
            delta = lanes_left * lane_w
            self.fleet.shift_reference(np.array([s], dtype=np.int64), np.array([delta]))
            self._s.offset_m[s] -= delta
            self._s.prev_offset_m[s] -= delta
        else:  # SUMO's own (instantaneous) lane change: the wind deviation carries over unchanged
            self.lane_changes["sumo"] += 1

    # ------------------------------------------------------------------ exposure, end
    def _expose(self, slots, dist_m, passages, t_s):
        """Add vehicle distance [m] and passages of the given slots to the exposure table."""
        anem = float(self.anemometer(t_s)) if self.anemometer is not None else float("nan")
        self._exposure.add(slots, dist_m, passages, self._s.cw, self._s.cls, self._s.zone, self._s.chainage_m,
                           self._means, self._labels, anem, t_s)

    def exposure_rows(self) -> list[dict]:
        """The exposure table's rows by class, zone, direction, feature kind and wind (:meth:`ExposureTable.rows`)."""
        return self._exposure.rows(self._vtypes.class_names, self.zone_map.zones, self._labels.names)

    def finish(self) -> None:
        """Close every open event (at the end of the run, or before an error is reported)."""
        try:
            t_s = float(self.traci.simulation.getTime())
        except (self._calls.TraCIException, self._calls.FatalTraCIError):  # the simulation is gone
            t_s = None
        self.events.close_all(t_s)
