"""A scenario's demand, checked before SUMO starts: every vType names its crosswind class; the vehicle mix.

Every vType of the route files must carry the :data:`~crosswind_traci.coupling.vehicles.CLASS_PARAM`
parameter naming a shipped crosswind class, and every vehicle, flow and trip must use such a vType
(:func:`check_vtype_classes`). ``demand.vehicle_mix`` replaces the mix of build-nets' level files
(:func:`check_vehicle_mix`).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from .._toml import check_number
from ..errors import ConfigError
from ..network.demand import route_file_source
from ..physics.classes import vehicle_classes
from .vehicles import CLASS_PARAM

#: the elements of a route file that put traffic on the road
_TRAFFIC = ("vehicle", "flow", "trip")


def check_vtype_classes(route_files, file: Path | None) -> tuple[tuple[str, str], ...]:
    """Map every vType of the demand to its crosswind class (vType param ``crosswind.class``).

    A vType without the parameter, a class the physics core does not ship, or a vehicle/flow that uses
    SUMO's default type (which has no class) is a ConfigError naming the route file; route files without any
    vehicle, flow or trip (vTypes only: no traffic) are a ConfigError naming the scenario.

    Parameters
    ----------
    route_files : sequence of Path
        The scenario's route files.
    file : Path, optional
        The scenario file, named in errors about the route files themselves.

    Returns
    -------
    tuple of tuple
        Sorted (vType id, crosswind class) pairs.
    """
    known = set(vehicle_classes())
    classes: dict[str, str] = {}
    users: list[tuple[Path, str, str]] = []
    for rf in route_files:
        try:
            root = ET.parse(rf).getroot()
        except ET.ParseError as exc:
            raise ConfigError("demand.route_files", str(rf), f"well-formed XML ({exc})", file=file) from None
        for vt in root.iter("vType"):
            vid = vt.get("id")
            cls = None
            for par in vt.iter("param"):
                if par.get("key") == CLASS_PARAM:
                    cls = par.get("value")
            if cls is None:
                raise ConfigError(f"vType[{vid}].param[{CLASS_PARAM}]", None,
                                  "a crosswind vehicle class (vType <param key=\"crosswind.class\" .../>)",
                                  file=rf)
            if cls not in known:
                raise ConfigError(f"vType[{vid}].param[{CLASS_PARAM}]", cls, f"one of {sorted(known)}", file=rf)
            classes[vid] = cls
        for dist in root.iter("vTypeDistribution"):
            for vt in dist.get("vTypes", "").split():
                users.append((rf, f"vTypeDistribution[{dist.get('id')}]", vt))
            classes.setdefault(dist.get("id"), "distribution")
        for tag in ("vehicle", "flow", "trip"):
            for el in root.iter(tag):
                users.append((rf, f"{tag}[{el.get('id')}]", el.get("type", "DEFAULT_VEHTYPE")))
    for rf, who, vt in users:
        if vt not in classes:
            raise ConfigError(f"{who}.type", vt, "a vType of the demand files that names a crosswind class",
                              file=rf)
    if not any(who.split("[", 1)[0] in _TRAFFIC for _, who, _ in users):
        raise ConfigError("demand.route_files", [str(rf) for rf in route_files], "route files with traffic: at least "
                          "one <vehicle>, <flow> or <trip> (these hold vTypes only; the run would count 0 "
                          "vehicle-km)", file=file)
    return tuple(sorted((k, v) for k, v in classes.items() if v != "distribution"))


def check_vehicle_mix(value, route_files, vtype_classes: dict, file: Path | None) -> tuple[tuple[str, float], ...]:
    """Resolve and check ``demand.vehicle_mix``: a table vtype -> share (shares in [0, 1] summing to 1) or
    the name of a level of the network's demand file (its mix). The route files must be build-nets level
    files (``NET.LEVEL.rou.xml`` next to ``NET.demand.toml``, network.demand.route_file_source): the mix
    replaces their level's, on the same flows per route. Every vtype with a share must be a vType of the
    route files (its vehicle class file exists).

    Parameters
    ----------
    value : dict or str
        ``demand.vehicle_mix``.
    route_files : sequence of Path
        The scenario's route files.
    vtype_classes : dict
        vType id -> crosswind class of the route files (:func:`check_vtype_classes`).
    file : Path, optional
        The scenario file, named in errors.

    Returns
    -------
    tuple of tuple
        Sorted (vType id, share) pairs.
    """
    where = "demand.vehicle_mix"
    specs = [route_file_source(rf, field=where, file=file)[0] for rf in route_files]
    if isinstance(value, str):
        levels = specs[0].levels
        if value not in levels:
            raise ConfigError(where, value, f"a table vtype -> share, or a level of {specs[0].file}: "
                              + ", ".join(levels), file=file)
        mix = {k: float(v) for k, v in levels[value].mix.items()}
    elif isinstance(value, dict) and value:
        mix = {}
        for vid, share in value.items():
            mix[str(vid)] = check_number(share, f"{where}.{vid}", file, 0.0, 1.0)
        total = sum(mix.values())
        if abs(total - 1.0) > 1e-6:
            raise ConfigError(where, value, f"shares that sum to 1 (they sum to {total:g})", file=file)
    else:
        raise ConfigError(where, value, "a non-empty table vtype -> share, or a level name of the demand file",
                          file=file)
    for spec in specs:
        for vid, share in mix.items():
            if vid not in spec.vtypes:
                raise ConfigError(f"{where}.{vid}", share, f"a vtype of {spec.file}: " + ", ".join(spec.vtypes),
                                  file=file)
            if share > 0 and vid not in vtype_classes:
                raise ConfigError(f"{where}.{vid}", share, "a vtype present in the route files (its vehicle "
                                  "class file exists): " + ", ".join(sorted(vtype_classes)), file=file)
    return tuple(sorted(mix.items()))
