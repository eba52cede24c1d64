"""A scenario's demand, checked before SUMO starts: every vType names its crosswind class; the vehicle mix.

Every vType of the route files maps to a shipped crosswind class (its
:data:`~crosswind_traci.coupling.vehicles.CLASS_PARAM` parameter, the scenario's ``[vehicles]`` tables or its
SUMO vClass: :mod:`~crosswind_traci.coupling.vclass`) whose dimensions it does not contradict, and every
vehicle, flow and trip must use such a vType (:func:`check_vtype_classes`). ``demand.vehicle_mix`` replaces the mix of build-nets' level files
(:func:`check_vehicle_mix`).
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from .._toml import check_number
from ..errors import ConfigError
from ..network.demand import check_vtype_dimensions, route_file_source
from .vclass import SUMO_DEFAULT_VTYPES, crosswind_class
from .vehicles import CLASS_PARAM

#: the elements of a route file that put traffic on the road
_TRAFFIC = ("vehicle", "flow", "trip")


def check_vtype_classes(route_files, file: Path | None, *, by_vtype: dict | None = None,
                        by_vclass: dict | None = None) -> tuple[tuple[str, str], ...]:
    """Map every vType of the demand to its crosswind class (:func:`~crosswind_traci.coupling.vclass.
    crosswind_class`: the scenario's ``by_vtype``, the vType's ``crosswind.class``, the scenario's
    ``by_vclass``, the vClass default) and check its dimensions against the class's (one geometry,
    :func:`~crosswind_traci.network.demand.check_vtype_dimensions` on the dimensions the vType sets).

    A vType without a class (its vClass has no default), a class the physics core does not ship, a vType
    whose length, width or height is not its class's, or a vehicle/flow that uses a vType no file defines is
    a ConfigError naming the route file (the message lists the valid classes); route files without any
    vehicle, flow or trip (vTypes only: no traffic) are a ConfigError naming the scenario. Vehicles without a
    ``type`` use SUMO's ``DEFAULT_VEHTYPE`` (vClass passenger).

    Parameters
    ----------
    route_files : sequence of Path
        The scenario's route files (and additional files, which may hold vTypes).
    file : Path, optional
        The scenario file, named in errors about the route files themselves.
    by_vtype, by_vclass : dict, optional
        The scenario's ``[vehicles]`` tables (vType id / SUMO vClass -> crosswind class).

    Returns
    -------
    tuple of tuple
        Sorted (vType id, crosswind class) pairs.
    """
    classes: dict[str, str] = {}
    users: list[tuple[Path, str, str]] = []
    for rf in route_files:
        try:
            root = ET.parse(rf).getroot()
        except ET.ParseError as exc:
            raise ConfigError("demand.route_files", str(rf), f"well-formed XML ({exc})", file=file) from None
        here = {}
        for vt in root.iter("vType"):
            vid = vt.get("id")
            param = next((p.get("value") for p in vt.iter("param") if p.get("key") == CLASS_PARAM), None)
            here[vid] = crosswind_class(vid, param, vt.get("vClass"), by_vtype=by_vtype, by_vclass=by_vclass,
                                        file=rf)
        if here:
            check_vtype_dimensions(rf, classes=here, given_only=True)
        classes.update(here)
        for dist in root.iter("vTypeDistribution"):
            for vt in dist.get("vTypes", "").split():
                users.append((rf, f"vTypeDistribution[{dist.get('id')}]", vt))
            classes.setdefault(dist.get("id"), "distribution")
        for tag in ("vehicle", "flow", "trip"):
            for el in root.iter(tag):
                users.append((rf, f"{tag}[{el.get('id')}]", el.get("type", "DEFAULT_VEHTYPE")))
    for rf, who, vt in users:
        if vt not in classes and vt in SUMO_DEFAULT_VTYPES:  # SUMO's own type, unless a file redefines it
            classes[vt] = crosswind_class(vt, None, SUMO_DEFAULT_VTYPES[vt], by_vtype=by_vtype, by_vclass=by_vclass,
                                          file=rf)
        if vt not in classes:
            raise ConfigError(f"{who}.type", vt, "a vType of the demand files", file=rf)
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
