"""A library of operators' wind rules (:data:`POLICIES`), each with its source, in the coupling's rule types.

The library holds the rules of docs/references.md ("operators' practice"): JH's 25 m/s closure, the
Honshu-Shikoku and Aqua-Line rules, the Great Belt's ban of wind-sensitive vehicles, the Hokkaido police and
Forth crossings' gust rules, and lower thresholds for comparison. Where the source gives no value (a
release threshold, a minimum duration, a speed value) the value is an assumption, said so in the policy's
``source``. A library policy runs in SUMO as the scenario's ``[policy]`` table (:func:`scenario_table`) and is
evaluated on reading series by the studies (:func:`~crosswind_traci.coupling.rules.rule_active`).
"""
from __future__ import annotations

from ..physics.classes import load_vehicle_class, vehicle_classes
from .rules import Ban, Closure, Policy, Rule, SpeedLimit

MPH = 0.44704  # m/s per mph (exact)
KMH_PER_MPH = 1.609344

#: vehicle-class groups used by bans; resolved against the classes of a study (:func:`resolve_classes`)
#: "high_sided": taller than 2.2 m (assumption: the UK/Danish "high-sided vehicle" is a van, lorry or bus)
HIGH_SIDED_HEIGHT_M = 2.2


def _mph(v):
    return float(v) * MPH


POLICIES: dict[str, Policy] = {p.name: p for p in [
    Policy("open", "no wind rule (the baseline)", source="baseline"),
    # speed limits in force at every reading: used by risk sweeps to measure the rates under a limit
    Policy("always_80kmh", "80 km/h at every reading (for risk curves under a limit)",
           speed_limits=(SpeedLimit(0.0, 0.0, 0.0, speed_kmh=80.0),), lag_s=0.0, source="study device"),
    Policy("always_50kmh", "50 km/h at every reading (for risk curves under a limit)",
           speed_limits=(SpeedLimit(0.0, 0.0, 0.0, speed_kmh=50.0),), lag_s=0.0, source="study device"),
    Policy("jh_25", "full closure at a 10-min mean >= 25 m/s (JH)",
           closure=Closure(25.0, 22.0), source="threshold: seed paper (JH); release 22 m/s: assumption"),
    Policy("close_20", "full closure at a 10-min mean >= 20 m/s", closure=Closure(20.0, 17.0),
           source="lower threshold for comparison (Aqua-Line closes at 20 m/s, docs/references.md); release: assumption"),
    Policy("close_15", "full closure at a 10-min mean >= 15 m/s", closure=Closure(15.0, 13.0),
           source="lower threshold for comparison; release: assumption"),
    Policy("limit50_15_close_25", "50 km/h from 15 m/s, closure at 25 m/s (Honshu-Shikoku bridges)",
           speed_limits=(SpeedLimit(15.0, 13.0, speed_kmh=50.0),), closure=Closure(25.0, 22.0),
           source="thresholds: webcartop.jp 2020/08/570152; the limit's value 50 km/h and releases: assumption"),
    Policy("limit80_15", "80 km/h from 15 m/s, 50 km/h from 20 m/s, no closure",
           speed_limits=(SpeedLimit(15.0, 13.0, speed_kmh=80.0), SpeedLimit(20.0, 18.0, speed_kmh=50.0)),
           source="speed limits at 15-20 m/s as on the Great Belt (advised speeds); releases: assumption"),
    Policy("aqua_line", "speed limit from 15 m/s, closure at 20 m/s (Tokyo Bay Aqua-Line)",
           speed_limits=(SpeedLimit(15.0, 13.0, speed_kmh=50.0),), closure=Closure(20.0, 17.0),
           source="thresholds: webcartop.jp 2020/08/570152; 50 km/h and releases: assumption"),
    Policy("great_belt", "wind-sensitive vehicles banned > 15 m/s, 80 km/h at 15, 50 km/h > 20, closed at 25",
           speed_limits=(SpeedLimit(15.0, 13.0, speed_kmh=80.0), SpeedLimit(20.0, 18.0, speed_kmh=50.0)),
           bans=(Ban(15.0, 13.0, classes=("high_sided",)),), closure=Closure(25.0, 22.0),
           source="Great Belt rules (Danish press: thelocal.dk, tv2fyn); releases: assumption"),
    Policy("high_sided_ban_20", "high-sided vehicles banned at a 10-min mean >= 20 m/s, no closure",
           bans=(Ban(20.0, 17.0, classes=("high_sided",)),), source="ban by class for comparison"),
    Policy("hokkaido_gust", "gust rule: 80 km/h at 10-15, 50 km/h at 15-20, closed >= 20 m/s (gusts)",
           reading="gust", speed_limits=(SpeedLimit(10.0, 9.0, speed_kmh=80.0), SpeedLimit(15.0, 14.0, speed_kmh=50.0)),
           closure=Closure(20.0, 18.0), source="Hokkaido police (merkmal-biz.jp/post/92771); releases: assumption"),
    Policy("queensferry_gust", "gust rule of the Queensferry Crossing (mph thresholds)",
           reading="gust", speed_limits=(SpeedLimit(_mph(50), _mph(45), speed_kmh=40 * KMH_PER_MPH),
                                         SpeedLimit(_mph(90), _mph(85), speed_kmh=30 * KMH_PER_MPH)),
           bans=(Ban(_mph(60), _mph(55), classes=("bus",)), Ban(_mph(70), _mph(65), classes=("high_sided",))),
           closure=Closure(_mph(100), _mph(90)),
           source="theforthbridges.org, wind and weather; double-deck buses mapped to class group 'bus'; "
                  "'cars only at 30 mph' above 90 mph as a 30 mph limit with the high-sided ban still on; "
                  "releases: assumption"),
    Policy("forth_road_gust", "gust rule of the Forth Road Bridge (mph thresholds)",
           reading="gust", speed_limits=(SpeedLimit(_mph(35), _mph(30), speed_kmh=40 * KMH_PER_MPH),),
           bans=(Ban(_mph(45), _mph(40), classes=("bus",)),), closure=Closure(_mph(65), _mph(58)),
           source="theforthbridges.org, wind and weather; releases: assumption"),
]}


def shipped_class_heights() -> dict:
    """Class name -> body height [m] of the physics core's shipped vehicle classes."""
    return {name: float(load_vehicle_class(name).height_m) for name in vehicle_classes()}


def resolve_classes(names, class_heights_m: dict) -> tuple:
    """Class names of a ban, with groups expanded against the study's classes.

    Groups: ``high_sided`` (height >= :data:`HIGH_SIDED_HEIGHT_M`), ``bus`` (classes whose name contains
    "bus" or "coach"), ``all``.

    Parameters
    ----------
    names : sequence of str
        Class names and group names.
    class_heights_m : dict
        The study's classes: name -> body height [m].

    Returns
    -------
    tuple of str
        The classes, each once, in order.

    Raises
    ------
    ValueError
        A name that is neither a class of the study nor a group.
    """
    out = []
    for name in names:
        if name == "high_sided":
            out += [c for c, h in class_heights_m.items() if h >= HIGH_SIDED_HEIGHT_M]
        elif name == "bus":
            out += [c for c in class_heights_m if "bus" in c or "coach" in c]
        elif name == "all":
            out += list(class_heights_m)
        elif name in class_heights_m:
            out.append(name)
        else:
            raise ValueError(f"ban class {name!r}: not a class of this study ({sorted(class_heights_m)}) "
                             "nor a group (high_sided, bus, all)")
    return tuple(dict.fromkeys(out))


def scenario_table(policy: Policy, class_heights_m: dict | None = None, anemometer: str | None = None) -> dict:
    """The coupling's ``[policy]`` table of a policy, so that it runs in SUMO as it is.

    Parameters
    ----------
    policy : Policy
        The policy.
    class_heights_m : dict, optional
        Class name -> body height [m], to resolve the bans' groups (default: the bans' names as they are).
    anemometer : str, optional
        The site anemometer the rules read.

    Returns
    -------
    dict
        The ``[policy]`` table (bans without a class left out).
    """
    def rule(r: Rule) -> dict:
        return {"threshold_mps": float(r.threshold_mps), "release_mps": float(r.release),
                "min_duration_s": float(r.min_duration_s)}

    table: dict = {"reading": policy.reading, "lag_s": float(policy.lag_s)}
    if anemometer:
        table["anemometer"] = anemometer
    if policy.speed_limits:
        table["speed_limit"] = [rule(r) | {"speed_kmh": float(r.speed_kmh)} for r in policy.speed_limits]
    if policy.bans:
        bans = []
        for r in policy.bans:
            classes = resolve_classes(r.classes, class_heights_m) if class_heights_m else tuple(r.classes)
            if classes:
                bans.append(rule(r) | {"classes": list(classes)})
        if bans:
            table["ban"] = bans
    if policy.closure is not None:
        c = policy.closure
        table["closure"] = rule(c) | {"detour_length_m": float(c.detour_length_m),
                                      "detour_delay_s": float(c.detour_delay_s)}
    return table
