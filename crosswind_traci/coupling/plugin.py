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

Each :meth:`CrosswindCoupling.step` reads the vehicles on the zones' edges only (never every vehicle of
the network), closes the vehicles that left a zone, opens a physics state for those that entered one
(trimmed to the local mean wind; driver drawn with ``derive_seed(run_seed, vehicle_id)``), follows SUMO's
lane changes, adds exposure, records events (docs/glossary.md, "Events"), advances the dynamics and puts
the new lateral offsets into SUMO (:func:`~crosswind_traci.coupling.offset.apply_lateral_offset`).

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

import itertools
import time
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from typing import NamedTuple

import numpy as np

from ..errors import ConfigError
from ..physics import Fleet
from ._traci_calls import _Calls
from .conflicts import (adjacent_lane_index, closing_speed_mps, lane_ranges, lateral_gap_m, lateral_ttc_s,
                        overlaps_longitudinally)
from .events import (LIFT_OFF_LTR, LIFT_OFF_WARNING_LTR, EventTracker, beyond_marking_codes, marking_excursions_m,
                     outline_half_width_m)
from .exposure import ExposureTable
from .labels import FeatureLabels
from .local_mean import LocalMeanTables
from .offset import (MODES, apply_lateral_offset, interactive_lane_change_mode, network_is_lefthand,
                     posLat_sign, relative_wind_angle_deg)
from .slots import SlotArrays
from .vehicles import Drivers, VehicleTypes
from .zones import ZoneEdges, ZoneMap

#: height at which the wind is sampled for a vehicle, as a fraction of its height: the side-force centre
#: of a bluff body lies near mid-height (assumption; the physics core carries the load to the c.g.)
WIND_HEIGHT_FRACTION = 0.5

@dataclass
class StepTimings:
    """CPU time of the coupling's steps: in all, in the physics (wind sampling + Fleet.advance), and by part
    (``parts``: traci_read, leave, enter, bookkeeping, exposure, events, wind, physics_core, traci_write;
    what ``benchmarks/bench_coupling.py`` reports per zone vehicle-step)."""

    calls: int = 0
    zone_vehicle_steps: int = 0
    seconds: float = 0.0
    physics_seconds: float = 0.0
    parts: dict = dataclass_field(default_factory=dict)
    _last: float = 0.0

    def start(self) -> float:
        """Start timing a step; returns the CPU clock [s]."""
        self._last = time.process_time()
        return self._last

    def lap(self, part: str) -> None:
        """Add the CPU time since the last start or lap to ``parts[part]``.

        Parameters
        ----------
        part : str
            The part of the step that just ended.
        """
        now = time.process_time()
        self.parts[part] = self.parts.get(part, 0.0) + (now - self._last)
        self._last = now


class _Polled(NamedTuple):
    """The vehicles on the zone edges at one step, one row each: ids, edge codes, lane indices, lane
    positions [m], chainages [m], carriageways, zones (-1: on a zone edge but outside every zone), and the
    rows inside a zone."""

    ids: list
    edge: np.ndarray
    lane: np.ndarray
    pos_m: np.ndarray
    chainage_m: np.ndarray
    cw: np.ndarray
    zone: np.ndarray
    inside: np.ndarray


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
    """

    def __init__(self, traci_module, carriageways, wind, zones, *, fleet=None, mode: str = "fast",
                 run_seed: int = 0, lefthand: bool | None = None, count_from_s: float = 0.0,
                 near_miss_gap_m: float = 0.6, features=None, anemometer=None, driver_factory=None,
                 run_id: str = "run", vtype_classes: dict | None = None, driver_population=None,
                 friction_scale: float = 1.0):
        if mode not in MODES:
            raise ValueError(f"mode = {mode!r} is not valid; allowed: {', '.join(MODES)}")
        self.traci = traci_module
        self._calls = _Calls(traci_module)
        site = carriageways if hasattr(carriageways, "carriageways") else None
        cws = site.carriageways if site is not None else tuple(carriageways)
        self.zone_map = ZoneMap(cws, zones)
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

    # ------------------------------------------------------------------ helpers
    def _prepare_classes(self):
        """Load every class the run's vTypes name and check one drawn driver of each before the first step
        (the check looks at everything but the sampling phase, so without spreads in the population one
        check covers the class), so that the first vehicle of a class does not pay for it inside the loop.
        A class or driver that fails is left to fail at its first entry, as it would without this."""
        for cls in sorted(set(self.vtype_classes.values())):
            try:
                self.fleet.prepare([cls], [self._drivers.draw(cls, "")])
            except ConfigError:
                pass

    def enable_offset_log(self):
        """Record (time [s], vehicle id, offset [m]) of every offset set, in ``offset_log`` (tests, plots)."""
        self.offset_log = []

    @property
    def active_vehicle_ids(self) -> list[str]:
        """The vehicles in a zone now."""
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
        inz = polled.inside
        vids = polled.ids if inz.size == len(polled.ids) else [polled.ids[i] for i in inz.tolist()]
        clock.lap("traci_read")
        self._leave_gone(vids, polled.ids, t_s)
        clock.lap("leave")
        n = len(vids)
        if n == 0:
            self._tick(t0, 0)
            return
        speed, heading = self._motion(vids)
        clock.lap("traci_read")
        self._enter_new(vids, polled, speed, heading, t_s)
        clock.lap("enter")
        slots = np.array(list(map(self._slot_of.__getitem__, vids)), dtype=np.int64)
        edge, lane, chain, cw = polled.edge[inz], polled.lane[inz], polled.chainage_m[inz], polled.cw[inz]
        dist = self._update_slots(slots, edge, lane, chain, cw, polled.zone[inz], speed)
        clock.lap("bookkeeping")
        if t_s >= self.count_from_s:
            self._expose(slots, dist, np.zeros(n, np.int64), t_s)
            clock.lap("exposure")
            self._events(t_s, vids, slots, polled)
            clock.lap("events")
        self._advance(slots, cw, chain, speed, heading, t_s)
        self._apply_offsets(t_s, vids, slots)
        clock.lap("traci_write")
        self._tick(t0, n)

    def _poll_zone_edges(self) -> _Polled:
        """Step 1: the vehicles on the zone edges, the only scan (never every vehicle of the network).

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

    def _leave_gone(self, vids, ids, t_s):
        """Step 2: the vehicles that left their zone (or the network) since the last step."""
        here = set(vids)
        gone = [v for v in self._slot_of if v not in here]
        if gone:
            seen = set(ids)
            for v in gone:
                self._leave(v, t_s, still_in_sim=v in seen or self._exists(v))

    def _motion(self, vids):
        """Step 3: SUMO's speed [m/s] and heading [deg] of the zone vehicles at t."""
        c = self._calls
        return np.array(list(map(c.speed, vids)), dtype=float), np.array(list(map(c.angle, vids)), dtype=float)

    def _enter_new(self, vids, polled: _Polled, speed, heading, t_s):
        """Step 4: a physics state for each vehicle that entered a zone."""
        new = [k for k, v in enumerate(vids) if v not in self._slot_of]
        if new:
            kk = np.asarray(new, dtype=np.int64)
            rows = polled.inside[kk]
            self._enter([vids[k] for k in new], rows, polled.chainage_m[rows], polled.cw[rows], polled.zone[rows],
                        polled.edge[rows], polled.lane[rows], speed[kk], heading[kk], t_s)

    def _update_slots(self, slots, edge, lane, chain, cw, zone, speed) -> np.ndarray:
        """Step 5: lane changes since the last step (re-referenced, see :meth:`_lane_changed`), then the slots'
        edge, lane, chainage, zone and speed; returns the distance travelled since the last step [m] (0
        across a carriageway change, a backwards step or a jump of more than 1 km)."""
        changed = np.flatnonzero((self._s.edge[slots] == edge) & (self._s.lane[slots] != lane))
        for k in changed.tolist():
            self._lane_changed(int(slots[k]), int(lane[k]))
        dist = np.where(cw == self._s.cw[slots], chain - self._s.chainage_m[slots], 0.0)
        dist[(dist < 0.0) | (dist > 1e3)] = 0.0
        self._s.edge[slots] = edge
        self._s.lane[slots] = lane
        self._s.chainage_m[slots] = chain
        self._s.zone[slots] = zone
        self._s.speed_mps[slots] = speed
        return dist

    def _advance(self, slots, cw, chain, speed, heading, t_s):
        """Step 7: the dynamics from t to t + dt, with the wind at each vehicle's body points."""
        clock = self.timings
        tp = time.process_time()
        points = self._s.points[slots]     # (n, P) behind the bumper (cached at entry)
        height = self._s.height_m[slots] * WIND_HEIGHT_FRACTION
        # sample only each class's own points (a car has 4 of the coach's 12); the other columns stay NaN
        # for the Fleet, which skips them
        wind_speed = self.wind.body_point_speeds_mps(cw, chain, points, t_s, height)
        wind_dir = self.wind.direction_deg(cw, chain, t_s)
        angle = np.deg2rad(relative_wind_angle_deg(wind_dir, heading))
        clock.lap("wind")
        self.fleet.advance(slots, self.dt_s, speed, wind_speed, angle)
        clock.lap("physics_core")
        clock.physics_seconds += time.process_time() - tp

    def _apply_offsets(self, t_s, vids, slots):
        """Step 8: the Fleet's new offsets (for t + dt) into the book-keeping and into SUMO."""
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
    def _enter(self, vids, rows, chain, cwi, zone, edge_codes, lanes, speed, heading, t_s):
        veh = self.traci.vehicle
        info = [self._vtypes.lookup(veh.getTypeID(v)) for v in vids]
        classes = [self._vtypes.class_names[i[0]] for i in info]
        height = np.array([i[3] for i in info]) * WIND_HEIGHT_FRACTION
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
        self._s.cw[slots] = cwi
        self._s.edge[slots] = edge_codes
        self._s.lane[slots] = lanes
        self._s.zone[slots] = zone
        self._s.cls[slots] = [i[0] for i in info]
        self._s.chainage_m[slots] = chain
        self._s.offset_m[slots] = off
        self._s.prev_offset_m[slots] = off
        self._s.length_m[slots] = [i[1] for i in info]
        self._s.width_m[slots] = [i[2] for i in info]
        self._s.height_m[slots] = [i[3] for i in info]
        self._s.speed_mps[slots] = speed
        self._s.lc_mode[slots] = -1
        self._s.set_points(slots, np.asarray(self.fleet.body_sample_points_m(slots), dtype=float))
        for v, s in zip(vids, slots.tolist()):
            self._slot_of[v] = s
            self._vid_of[s] = v
            if self.mode == "interactive":
                mode = int(veh.getLaneChangeMode(v))
                self._s.lc_mode[s] = mode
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
        s = self._slot_of.pop(vid)
        self._vid_of.pop(s, None)
        if t_s >= self.count_from_s:
            # the distance from the last position seen to the zone's end (at most one step's travel)
            z1 = self._zone_end[self._s.zone[s]]
            d1 = min(max(z1 - self._s.chainage_m[s], 0.0), self._s.speed_mps[s] * self.dt_s)
            self._expose(np.array([s]), np.array([d1]), np.zeros(1, np.int64), t_s)
        self.events.close_vehicle(vid, t_s)
        self.fleet.remove(np.array([s], dtype=np.int64))
        if still_in_sim:
            try:
                # back to SUMO's own lateral placement (the lane centre) outside the zone
                apply_lateral_offset(self.traci, [vid], [0.0], "fast")
                if self._s.lc_mode[s] >= 0:
                    self.traci.vehicle.setLaneChangeMode(vid, int(self._s.lc_mode[s]))
            except self._calls.TraCIException:  # arrived in the same step
                pass

    def _lane_changed(self, s: int, new_lane: int):
        """SUMO moved the vehicle in slot ``s`` to another lane of the same edge."""
        lane_w = float(self._ze.lane_width_m[self._s.edge[s]])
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

    # ------------------------------------------------------------------ exposure
    def _expose(self, slots, dist_m, passages, t_s):
        """Add vehicle distance [m] and passages of the given slots to the exposure table."""
        anem = float(self.anemometer(t_s)) if self.anemometer is not None else float("nan")
        self._exposure.add(slots, dist_m, passages, self._s.cw, self._s.cls, self._s.zone, self._s.chainage_m,
                           self._means, self._labels, anem, t_s)

    def exposure_rows(self) -> list[dict]:
        """The exposure table's rows: vehicle-km and passages by class, zone, direction, feature kind and wind
        bins (:meth:`ExposureTable.rows`)."""
        return self._exposure.rows(self._vtypes.class_names, self.zone_map.zones, self._labels.names)

    # ------------------------------------------------------------------ events
    def _events(self, t_s, vids, slots, polled: _Polled):
        """Step 6: the events at time t (SUMO's positions and the offsets now in SUMO)."""
        fleet = self.fleet
        y = self._s.offset_m[slots]
        yaw = np.asarray(fleet.yaw_angle_rad[slots], dtype=float)
        edge = self._s.edge[slots]
        half_width = outline_half_width_m(self._s.length_m[slots], self._s.width_m[slots], yaw)
        exc_l, exc_r = marking_excursions_m(y, half_width, self._ze.lane_width_m[edge])
        ltr = np.asarray(fleet.load_transfer_ratio[slots], dtype=float)
        slip = np.asarray(fleet.sideslip[slots], dtype=bool)
        warn = ltr >= LIFT_OFF_WARNING_LTR
        flagged = (exc_l > 0) | (exc_r > 0) | warn | slip
        if not flagged.any() and self.events.open_count() == 0:
            return
        anem_cache = []
        local_gust = self.wind.local_gust_at_mps

        def info(k: int) -> dict:
            """The description of vehicle row k's event (only for events that open now)."""
            s = int(slots[k])
            cw, ch = int(self._s.cw[s]), float(self._s.chainage_m[s])
            hh = float(self._s.height_m[s]) * WIND_HEIGHT_FRACTION
            if not anem_cache:
                anem_cache.append(float(self.anemometer(t_s)) if self.anemometer is not None else float("nan"))
            zone = self.zone_map.zones[self._s.zone[s]]
            return dict(vehicle_id=vids[k], vehicle_class=self._vtypes.class_names[self._s.cls[s]],
                        direction=zone.carriageway, zone=zone.name,
                        feature_kind=self._labels.names[int(self._labels.codes([cw], [ch])[0])], chainage_m=ch,
                        local_mean_mps=float(self._means.at(self._s.cw[[s]], self._s.cls[[s]], self._s.chainage_m[[s]], t_s)[0]),
                        local_gust_mps=float(local_gust(np.array([cw]), np.array([ch]), np.array([hh]), t_s)[0]),
                        anemometer_mean_mps=anem_cache[0])

        bl, br = beyond_marking_codes(self._s.lane[slots], self._ze.lane_count[edge], self.lefthand)
        ev = self.events
        now = ev.update_protrusions(t_s, exc_l, exc_r, bl, br, vids, info)
        ev.update_flags(t_s, "lift_off", ltr >= LIFT_OFF_LTR, ltr, vids, info, "peak_ltr")
        ev.update_flags(t_s, "lift_off_warning", warn, ltr, vids, info, "peak_ltr")
        ev.update_flags(t_s, "sideslip", slip, ltr, vids, info, "peak_ltr")
        ev.update_conflicts(t_s, self._conflict_pairs(now, bl, br, slots, half_width, exc_l, exc_r, polled), vids,
                            info)

    def _conflict_pairs(self, now, bl, br, slots, half_width, exc_l, exc_r, polled: _Polled):
        """(row, side, other, lateral gap, lateral TTC, excursion) for each protrusion into an adjacent lane
        with a vehicle there that overlaps it longitudinally (``half_width``: each row's outline half-extent,
        :func:`outline_half_width_m` of its yaw)."""
        pairs = []
        into_lane = [(k, side) for k, side in now if (bl[k] if side == "left" else br[k]) == 0]
        if not into_lane:
            return pairs
        veh = self.traci.vehicle
        rows = np.array([k for k, _ in into_lane], dtype=np.int64)
        adj = adjacent_lane_index(self._s.lane[slots[rows]], np.array([side == "left" for _, side in into_lane]),
                                  self.lefthand).astype(np.int64)
        order, lo, hi = lane_ranges(polled.edge, polled.lane, self._s.edge[slots[rows]], adj)
        # row of each slot in this step (zone vehicles' outline half-extents are in half_width)
        row_of = np.full(self._s.capacity, -1, dtype=np.int64)
        row_of[slots] = np.arange(slots.size)
        for (k, side), a, b in zip(into_lane, lo, hi):
            if a == b:
                continue
            s = int(slots[k])
            e = self._s.edge[s]
            ego_pos = self._s.chainage_m[s] - self._ze.start_chainage_m[e]
            length = self._s.length_m[s]
            h_e = float(half_width[k])
            v_e = (self._s.offset_m[s] - self._s.prev_offset_m[s]) / self.dt_s
            d = float(self._ze.lane_width_m[e])
            left = side == "left"
            for j in order[a:b].tolist():
                other = polled.ids[j]
                so = self._slot_of.get(other)
                if so is not None:
                    o_len, o_wid = float(self._s.length_m[so]), float(self._s.width_m[so])
                else:
                    _, o_len, o_wid, _ = self._vtypes.lookup(veh.getTypeID(other))
                if not overlaps_longitudinally(ego_pos, length, float(polled.pos_m[j]), o_len):
                    continue
                if so is not None:
                    y_o = float(self._s.offset_m[so])
                    v_o = (y_o - float(self._s.prev_offset_m[so])) / self.dt_s
                    ko = int(row_of[so])
                    h_o = float(half_width[ko]) if ko >= 0 else float(
                        outline_half_width_m(o_len, o_wid, float(self.fleet.yaw_angle_rad[so])))
                else:
                    y_o = self._sign * float(veh.getLateralLanePosition(other))
                    v_o = 0.0
                    h_o = float(outline_half_width_m(o_len, o_wid, 0.0))
                gap = lateral_gap_m(left, d, float(self._s.offset_m[s]), h_e, y_o, h_o)
                exc = float(exc_l[k]) if left else float(exc_r[k])
                pairs.append((k, side, other, float(gap), lateral_ttc_s(gap, closing_speed_mps(left, v_e, v_o)), exc))
        return pairs

    # ------------------------------------------------------------------ end
    def finish(self) -> None:
        """Close every open event (at the end of the run, or before an error is reported)."""
        try:
            t_s = float(self.traci.simulation.getTime())
        except (self._calls.TraCIException, self._calls.FatalTraCIError):  # the simulation is gone
            t_s = None
        self.events.close_all(t_s)
