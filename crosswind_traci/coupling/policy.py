"""Operating policies through TraCI: speed limits, bans by crosswind class, full closures.

:class:`PolicyController` applies the scenario's ``[policy]`` (a :class:`~crosswind_traci.coupling.rules.
Policy`) to a running simulation:

- **the reading** the operator sees (docs/glossary.md, "anemometer reading"): the mast's mean (or 3-s gust)
  over ``averaging_s``, available ``lag_s`` late (data transmission and decision), i.e. the window
  ``[t - lag - averaging, t - lag]`` (:func:`~crosswind_traci.coupling.rules.operator_reading`);
- **switching**: a rule switches on when the reading reaches ``threshold_mps`` and off when it falls
  below ``release_mps`` (<= threshold), and never before ``min_duration_s`` after it switched on
  (:class:`~crosswind_traci.coupling.rules.RuleState`);
- **speed limit**: ``edge.setMaxSpeed`` on every zone edge and on the edge upstream of each zone (the
  sign is posted before the exposed section, so vehicles slow down before they reach it); the network's
  own limits come back when it is lifted;
- **ban / closure at the entry points**: a vehicle of a banned class (every vehicle, for a closure) whose
  remaining route would take it onto a zone edge is *diverted* (a) at insertion (removed before it enters
  the road, as if it took another road) and (b) at the upstream interchange: on the diverge edge before
  the zones it is sent down the off-ramp to the ramp's nearest network exit (``vehicle.changeTarget``).
  Each diverted vehicle is recorded with the scenario's detour length and delay (``[policy.closure]``'s,
  or its defaults when only bans are configured; the detour itself is not simulated). Vehicles already
  past the last entry point drive on and out: nobody is stopped on a closed section (nobody stranded).
"""
from __future__ import annotations

import math

from ..network.netxml import read_network_geometry
from ._traci_calls import sumo_errors
from .rules import Closure, Policy, RuleState, operator_reading
from .vehicles import CLASS_PARAM


class PolicyController:
    """Applies a scenario's policy to a running SUMO simulation; call :meth:`step` after each step."""

    def __init__(self, traci_module, policy: Policy, site, wind, zones, vtype_classes: dict | None = None):
        self.traci = traci_module
        self._TraCIException = sumo_errors(traci_module)[0]
        self.policy = policy
        self.site = site
        self.wind = wind
        self.vtype_classes = dict(vtype_classes or {})
        self.log: list[dict] = []
        self.diverted: dict[str, dict] = {}
        #: each rule's state by its name in the log (``speed_limit[i]``, ``ban[i]``, ``closure``)
        self.rules: dict[str, RuleState] = {f"speed_limit[{i}]": RuleState(r) for i, r in enumerate(policy.speed_limits)}
        self.rules.update({f"ban[{i}]": RuleState(r) for i, r in enumerate(policy.bans)})
        if policy.closure is not None:
            self.rules["closure"] = RuleState(policy.closure)
        names = [a.name for a in site.anemometers]
        self.anemometer = policy.anemometer or (names[0] if names else None)
        # the edges of the zones, per carriageway, and the edge upstream of each zone
        self.zone_edges: set[str] = set()
        self.limit_edges: list[str] = []
        for z in zones:
            cw = site.carriageway(z.carriageway)
            for k, e in enumerate(cw.edges):
                a = cw.edge_start_chainage_m[k]
                b = a + cw.edge_length_m[k]
                if b >= z.start_chainage_m and a <= z.end_chainage_m:
                    self.zone_edges.add(e)
                    if e not in self.limit_edges:
                        self.limit_edges.append(e)
                    if k > 0 and a <= z.start_chainage_m and cw.edges[k - 1] not in self.limit_edges:
                        self.limit_edges.append(cw.edges[k - 1])
        # the network's own limit of every LANE (a net may give lanes of one edge different limits, e.g. a
        # slower outer lane): a posted limit caps each lane at min(own, limit), lifting it restores each lane's own
        self._original_lane_speed = {
            f"{e}_{i}": float(traci_module.lane.getMaxSpeed(f"{e}_{i}"))
            for e in self.limit_edges for i in range(int(traci_module.edge.getLaneNumber(e)))}
        # diverge edges (an off-ramp leaves them) and where their off-ramp leads
        self.diverge: dict[str, str] = {}
        self._find_diverges()
        self._reading_cache: tuple[int, float] | None = None
        self._tried: set[str] = set()

    # ------------------------------------------------------------------ network
    def _find_diverges(self):
        geo = read_network_geometry(self.site.net_file)
        succ: dict[str, set[str]] = {}
        for c in geo.connections:
            if not c.from_edge.startswith(":") and not c.to_edge.startswith(":"):
                succ.setdefault(c.from_edge, set()).add(c.to_edge)
        on_any = {e for cw in self.site.carriageways for e in cw.edges}

        def reverse(a: str, b: str) -> bool:  # b is a's way back (a U-turn at a dead end)
            ea, eb = geo.edges.get(a), geo.edges.get(b)
            return ea is not None and eb is not None and ea.from_node == eb.to_node and ea.to_node == eb.from_node

        def onward(a: str) -> list[str]:  # away from the road: never a U-turn, never onto an on-ramp
            return sorted(n for n in succ.get(a, set()) - on_any
                          if not reverse(a, n) and not succ.get(n, set()) & on_any)

        for cw in self.site.carriageways:
            for e in cw.edges:
                for ramp in sorted(succ.get(e, set()) - on_any):
                    # the network exit nearest to the off-ramp (fewest edges, then by name): the ramp's own
                    # continuation, not a road across the interchange (which would add a crossing and a wait
                    # at its junction to every diverted vehicle)
                    target, frontier, seen = ramp, [ramp], {ramp}
                    while frontier:
                        exits = [a for a in frontier if not onward(a)]
                        if exits:
                            target = exits[0]
                            break
                        frontier = sorted({n for a in frontier for n in onward(a)} - seen)
                        seen.update(frontier)
                    self.diverge[e] = target

    # ------------------------------------------------------------------ reading
    def reading_mps(self, t_s: float) -> float:
        """The operator's reading at ``t_s`` (:func:`~crosswind_traci.coupling.rules.operator_reading`, the
        policy's mean or gust), once per whole second.

        Parameters
        ----------
        t_s : float
            Time [s].

        Returns
        -------
        float
            [m/s]; NaN before the lagged window starts.
        """
        key = int(math.floor(t_s))
        if self._reading_cache and self._reading_cache[0] == key:
            return self._reading_cache[1]
        mean, gust = operator_reading(self.wind, self.anemometer, key, lag_s=self.policy.lag_s,
                                      averaging_s=self.policy.averaging_s)
        value = gust if self.policy.reading == "gust" else mean
        self._reading_cache = (key, value)
        return value

    # ------------------------------------------------------------------ the step
    def step(self, t_s: float) -> None:
        """Switch the rules on the reading, post or lift speed limits, divert banned vehicles; call after
        each ``simulationStep()``, before the coupling's step.

        Parameters
        ----------
        t_s : float
            Time [s].
        """
        reading = self.reading_mps(t_s)
        if math.isfinite(reading):  # no reading yet (before the lagged window) changes nothing
            for name, state in self.rules.items():
                change = state.update(reading, t_s)
                if change is None:
                    continue
                self.log.append({"time_s": t_s, "rule": name, "on": change, "reading_mps": reading})
                if name.startswith("speed_limit"):
                    self._apply_speed_limits()
        banned_all = any(state.active for name, state in self.rules.items() if name == "closure")
        banned = set()
        for name, state in self.rules.items():
            if state.active and name.startswith("ban"):
                banned.update(state.rule.classes)
        if banned_all or banned:
            self._divert(t_s, banned_all, banned)

    def _apply_speed_limits(self):
        limits = [state.rule.speed_kmh / 3.6 for name, state in self.rules.items()
                  if state.active and name.startswith("speed_limit")]
        lane = self.traci.lane
        for lane_id, own in self._original_lane_speed.items():
            lane.setMaxSpeed(lane_id, min([own, *limits]))

    def _class_of(self, vid: str) -> str:
        t = self.traci.vehicle.getTypeID(vid)
        cls = self.vtype_classes.get(t)
        if cls is None:
            cls = self.traci.vehicletype.getParameter(t, CLASS_PARAM)
            self.vtype_classes[t] = cls
        return cls

    def _heads_into_zone(self, vid: str, include_current: bool) -> bool:
        veh = self.traci.vehicle
        route = veh.getRoute(vid)
        i = max(veh.getRouteIndex(vid), 0) + (0 if include_current else 1)
        return any(e in self.zone_edges for e in route[i:])

    def _record(self, vid: str, t_s: float, where: str, cls: str):
        # the detour is the network's alternative route: the same for a banned class as for a closure. The
        # scenario configures it under [policy.closure]; a policy with bans and no closure takes that
        # section's documented defaults (Closure: 10 km, 600 s), never a free detour of 0 km.
        c = self.policy.closure
        detour_m = c.detour_length_m if c is not None else Closure.detour_length_m
        delay_s = c.detour_delay_s if c is not None else Closure.detour_delay_s
        self.diverted[vid] = {"time_s": t_s, "where": where, "vehicle_class": cls, "detour_length_m": detour_m,
                              "detour_delay_s": delay_s}

    def _divert(self, t_s: float, everyone: bool, classes: set[str]):
        veh = self.traci.vehicle
        # (a) at insertion: vehicles that departed this step and would drive into a zone
        for vid in self.traci.simulation.getDepartedIDList():
            cls = self._class_of(vid)
            if (everyone or cls in classes) and self._heads_into_zone(vid, True):
                veh.remove(vid)
                self._record(vid, t_s, "insertion", cls)
        # (b) at the upstream interchange: send them down the off-ramp
        for edge, target in self.diverge.items():
            for vid in self.traci.edge.getLastStepVehicleIDs(edge):
                if vid in self._tried:
                    continue
                cls = self._class_of(vid)
                if not (everyone or cls in classes) or veh.getRoadID(vid) != edge:
                    continue
                self._tried.add(vid)  # one decision per diverted-class vehicle
                if self._heads_into_zone(vid, False):
                    try:
                        veh.changeTarget(vid, target)
                    except self._TraCIException:  # no route to the ramp's end from where it is: let it drive on
                        continue
                    if not self._heads_into_zone(vid, False):
                        self._record(vid, t_s, f"interchange:{edge}", cls)

    def counts(self) -> dict:
        """The diverted vehicles (in all and by entry point), their detour vehicle-km and delay vehicle-h,
        and the rules in force at the end (run.json's ``policy_counts``)."""
        by_where: dict[str, int] = {}
        for d in self.diverted.values():
            key = d["where"].split(":")[0]
            by_where[key] = by_where.get(key, 0) + 1
        return {"diverted": len(self.diverted), "diverted_by_entry": by_where,
                "detour_vehicle_km": float(sum(d["detour_length_m"] for d in self.diverted.values()) / 1000.0),
                "detour_delay_vehicle_h": float(sum(d["detour_delay_s"] for d in self.diverted.values()) / 3600.0),
                "rules_active_at_end": [name for name, state in self.rules.items() if state.active]}
