"""Demand: route files per demand level, with vTypes whose dimensions come from the vehicle class files.

A network's demand is described in ``sumo_nets/NAME/NAME.demand.toml``: vTypes (SUMO parameters per
crosswind vehicle class), routes, and levels (flows per route [veh/h] and a vehicle mix). The route file
of a level holds one Poisson flow per (route, vehicle type) (``period="exp(rate)"``: random arrivals
seeded by SUMO's ``--seed``).

One source of truth for the vehicles' dimensions: each vType's ``length``, ``width`` and ``height`` are
written from the class file ``crosswind_traci/data/vehicles/<class>.toml`` (``[vehicle]`` ``length_m``,
``width_m``, ``height_m``), and every vType carries ``<param key="crosswind.class" value="<class>"/>``.
:func:`check_vtype_dimensions` verifies a route file against the class files (the coupling calls it when
it loads a route file).
"""
from __future__ import annotations

import hashlib
import math
import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from .._toml import check_number, number, read_toml
from ..errors import ConfigError

__all__ = [
    "CLASS_DIR",
    "DemandSpec",
    "check_vtype_dimensions",
    "class_dimensions",
    "load_demand",
    "route_file_source",
    "route_file_text",
    "vtypes_file_text",
    "write_mixed_route_file",
    "write_route_file",
    "write_route_files",
]

#: the vehicle class files (owned by the physics part; read only here)
CLASS_DIR = Path(__file__).resolve().parents[1] / "data" / "vehicles"
#: dimensions in a route file and a class file agree to this tolerance [m] (the XML is written to 1 mm)
DIMENSION_TOLERANCE_M = 1e-3
DIMENSIONS = ("length", "width", "height")


class MissingClassFile(UserWarning):
    """A vehicle class file does not exist (yet): the vType falls back to provisional dimensions."""


def class_dimensions(class_name: str, class_dir: Path | None = None) -> dict[str, float] | None:
    """A vehicle class's dimensions from its class file.

    Parameters
    ----------
    class_name : str
        The class (``compact_car``).
    class_dir : Path, optional
        Folder of the class files (default :data:`CLASS_DIR`).

    Returns
    -------
    dict of str to float, or None
        ``{"length": m, "width": m, "height": m}``; None when the class file does not exist.

    Raises
    ------
    ConfigError
        A dimension is missing or not > 0.
    """
    path = (class_dir or CLASS_DIR) / f"{class_name}.toml"
    if not path.is_file():
        return None
    vehicle = read_toml(path, "vehicle class file").get("vehicle", {})
    return {dim: number(vehicle, f"vehicle.{dim}_m", path, required=True, lo=0.0, lo_open=True) for dim in DIMENSIONS}


@dataclass(frozen=True)
class VTypeSpec:
    vtype_id: str
    crosswind_class: str
    vclass: str
    accel_mps2: float
    decel_mps2: float
    max_speed_mps: float
    speed_factor: str
    fallback_dimensions_m: dict | None
    color: str


@dataclass(frozen=True)
class DemandLevel:
    name: str
    description: str
    flows_veh_per_h: dict
    mix: dict


@dataclass(frozen=True)
class DemandSpec:
    """A network's demand file, validated."""

    file: str
    network: str
    duration_s: float
    depart_lane: str
    depart_speed: str
    vtypes: dict
    routes: dict  # route id -> (direction, tuple of edges)
    levels: dict

    def level(self, name: str) -> DemandLevel:
        """The demand level ``name`` (ConfigError naming the levels if there is none).

        Parameters
        ----------
        name : str
            ``night``, ``normal``, ``peak`` (the levels of the demand file).
        """
        if name not in self.levels:
            raise ConfigError("demand.level", name, f"one of {list(self.levels)}", self.file)
        return self.levels[name]


def _positive(table: dict, where: str, file: str) -> float:
    """The required number > 0 at ``where``."""
    return number(table, where, file, required=True, lo=0.0, lo_open=True)


def load_demand(path: str | Path) -> DemandSpec:
    """Read and validate a network's demand file ``NAME.demand.toml``.

    Parameters
    ----------
    path : str or Path
        The demand file.

    Returns
    -------
    DemandSpec

    Raises
    ------
    ConfigError
        Naming the file and the field: a bad number, an unknown route or vType, shares that do not sum to 1.
    """
    path = Path(path)
    file = str(path)
    doc = read_toml(path, "demand")
    head = doc.get("demand", {})
    vtype_tables = dict(doc.get("vtype", {}))
    if "vtypes_file" in head:  # shared vType tables (sumo_nets/vtypes.toml); the demand file's own win
        shared = path.parent / str(head["vtypes_file"])
        if not shared.is_file():
            raise ConfigError("demand.vtypes_file", str(head["vtypes_file"]), "an existing TOML file", file)
        vtype_tables = {**read_toml(shared, "demand.vtypes_file").get("vtype", {}), **vtype_tables}
    vtypes = {}
    for vid, t in vtype_tables.items():
        where = f"vtype.{vid}"
        vtypes[vid] = VTypeSpec(
            vtype_id=vid,
            crosswind_class=str(t.get("crosswind_class", vid)),
            vclass=str(t.get("vclass", "passenger")),
            accel_mps2=_positive(t, f"{where}.accel", file),
            decel_mps2=_positive(t, f"{where}.decel", file),
            max_speed_mps=_positive(t, f"{where}.max_speed_kmh", file) / 3.6,
            speed_factor=str(t.get("speed_factor", "1.0")),
            fallback_dimensions_m=(
                {d: _positive(t, f"{where}.fallback_{d}_m", file) for d in DIMENSIONS}
                if any(f"fallback_{d}_m" in t for d in DIMENSIONS) else None
            ),
            color=str(t.get("color", "255,255,0")),
        )
    routes = {}
    for rid, t in doc.get("route", {}).items():
        edges = t.get("edges")
        if not isinstance(edges, list) or not edges:
            raise ConfigError(f"route.{rid}.edges", edges, "a non-empty list of edge ids", file)
        routes[rid] = (str(t.get("direction", "")), tuple(edges))
    levels = {}
    for lname, t in doc.get("level", {}).items():
        where = f"level.{lname}"
        flows = t.get("flows_veh_per_h", {})
        for rid, q in flows.items():
            if rid not in routes:
                raise ConfigError(f"{where}.flows_veh_per_h.{rid}", q, f"a route of {list(routes)}", file)
            check_number(q, f"{where}.flows_veh_per_h.{rid}", file, 0.0)  # [veh/h]
        mix = t.get("mix", {})
        for vid, share in mix.items():
            if vid not in vtypes:
                raise ConfigError(f"{where}.mix.{vid}", share, f"a vtype of {list(vtypes)}", file)
            check_number(share, f"{where}.mix.{vid}", file, 0.0, 1.0)
        if abs(sum(mix.values()) - 1.0) > 1e-6:
            raise ConfigError(f"{where}.mix", mix, "shares that sum to 1", file)
        levels[lname] = DemandLevel(lname, str(t.get("description", "")), dict(flows), dict(mix))
    return DemandSpec(
        file=file,
        network=str(head.get("network", path.stem.split(".")[0])),
        duration_s=_positive(head, "demand.duration_s", file),
        depart_lane=str(head.get("depart_lane", "best")),
        depart_speed=str(head.get("depart_speed", "max")),
        vtypes=vtypes,
        routes=routes,
        levels=levels,
    )


def _vtype_xml(v: VTypeSpec, class_dir: Path | None, log) -> list[str]:
    """The vType element, or [] (with a MissingClassFile warning) when its class file does not exist and
    the demand file gives no provisional ``fallback_*_m`` dimensions: the class is then skipped."""
    dims = class_dimensions(v.crosswind_class, class_dir)
    source = f"crosswind_traci/data/vehicles/{v.crosswind_class}.toml"
    if dims is None:
        where = class_dir or CLASS_DIR
        if v.fallback_dimensions_m is None:
            msg = (f"vehicle class file {v.crosswind_class}.toml not found in {where}: vType {v.vtype_id!r} "
                   "and its flows are left out (add the class file, or fallback_*_m dimensions)")
        else:
            dims = v.fallback_dimensions_m
            source = "fallback (class file missing: provisional dimensions from the demand file)"
            msg = (f"vehicle class file {v.crosswind_class}.toml not found in {where}: vType "
                   f"{v.vtype_id!r} uses provisional dimensions {dims}")
        warnings.warn(msg, MissingClassFile, stacklevel=3)
        if log:
            log(f"warning: {msg}")
        if dims is None:
            return []
    return [
        f'    <vType id="{v.vtype_id}" vClass="{v.vclass}" length="{dims["length"]:.3f}" '
        f'width="{dims["width"]:.3f}" height="{dims["height"]:.3f}" accel="{v.accel_mps2:g}" '
        f'decel="{v.decel_mps2:g}" maxSpeed="{v.max_speed_mps:.3f}" speedFactor="{v.speed_factor}" '
        f'color="{v.color}">',
        f'        <param key="crosswind.class" value="{v.crosswind_class}"/>',
        f'        <param key="crosswind.dimensions_source" value="{source}"/>',
        "    </vType>",
    ]


def route_file_text(spec: DemandSpec, level: str, scale: float = 1.0, mix: dict | None = None,
                    begin_s: float = 0.0, end_s: float | None = None, class_dir: Path | None = None,
                    log=None) -> str:
    """The route file of a demand level.

    Parameters
    ----------
    spec : DemandSpec
        The demand file (:func:`load_demand`).
    level : str
        ``night``, ``normal``, ``peak`` (the levels of the demand file).
    scale : float
        Factor on every flow (a sweep's ``demand.scale``).
    mix : dict, optional
        Vehicle mix (vtype -> share, summing to 1) replacing the level's (a sweep's ``demand.vehicle_mix``).
    begin_s, end_s : float
        Departure interval (default: 0 .. the demand file's duration).
    class_dir : Path, optional
        Folder of the vehicle class files (default :data:`CLASS_DIR`).
    log : callable, optional
        Called with a warning line for each vType whose class file is missing.

    Returns
    -------
    str
        The route file: one Poisson flow (``period="exp(rate)"``) per (route, vehicle type).
    """
    lvl = spec.level(level)
    if not (scale >= 0 and math.isfinite(scale)):
        raise ConfigError("demand.scale", scale, ">= 0", spec.file)
    mix_note = "" if mix is None else f"; vehicle mix {dict(mix)} instead of the level's"
    mix = dict(lvl.mix if mix is None else mix)
    for vid, share in mix.items():
        if vid not in spec.vtypes:
            raise ConfigError(f"demand.vehicle_mix.{vid}", share, f"a vtype of {list(spec.vtypes)}", spec.file)
    if abs(sum(mix.values()) - 1.0) > 1e-6:
        raise ConfigError("demand.vehicle_mix", mix, "shares that sum to 1", spec.file)
    end_s = spec.duration_s if end_s is None else end_s
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- Demand level {level!r} of {spec.network} ({lvl.description}); scale {scale:g}{mix_note}. Written by "
        f"crosswind build-nets from {Path(spec.file).name}; vType dimensions from the vehicle class files. -->",
        "<routes>",
    ]
    included = set()
    for vid in spec.vtypes:
        if vid not in mix:
            continue
        vtype = _vtype_xml(spec.vtypes[vid], class_dir, log)
        if vtype:
            included.add(vid)
        lines += vtype
    for rid, (_, edges) in spec.routes.items():
        lines.append(f'    <route id="{rid}" edges="{" ".join(edges)}"/>')
    flows = []
    for rid, q in lvl.flows_veh_per_h.items():
        for vid, share in mix.items():
            rate_per_s = q * scale * share / 3600.0
            if rate_per_s <= 0 or vid not in included:
                continue
            flows.append(
                f'    <flow id="{rid}.{vid}" type="{vid}" route="{rid}" begin="{begin_s:g}" end="{end_s:g}" '
                f'period="exp({rate_per_s:.6f})" departLane="{spec.depart_lane}" '
                f'departSpeed="{spec.depart_speed}"/>'
            )
    lines += flows
    lines.append("</routes>")
    return "\n".join(lines) + "\n"


def route_file_source(route_file: str | Path, field: str = "demand.route_files",
                      file: str | Path | None = None) -> tuple[DemandSpec, str]:
    """The demand file and level a route file was written from by ``crosswind build-nets``.

    The networks' naming: ``NET.LEVEL.rou.xml`` next to ``NET.demand.toml`` (:func:`write_route_files`).
    The route file must be exactly what :func:`route_file_text` writes for that level, so that a vehicle mix
    applied to the level (:func:`write_mixed_route_file`) changes nothing but the mix.

    Parameters
    ----------
    route_file : str or Path
        The route file.
    field : str, optional
        The field that named it, for the error.
    file : str or Path, optional
        The file that named it, for the error.

    Returns
    -------
    tuple
        (DemandSpec, level name).

    Raises
    ------
    ConfigError
        Naming ``field`` (of ``file``) and why the route file is not a build-nets level file.
    """
    route_file = Path(route_file)
    parts = route_file.name.split(".")
    why = None
    if len(parts) != 4 or parts[-2:] != ["rou", "xml"]:
        why = f"{route_file.name} is not named NET.LEVEL.rou.xml"
    else:
        net, level = parts[0], parts[1]
        demand_file = route_file.parent / f"{net}.demand.toml"
        if not demand_file.is_file():
            why = f"no demand file {demand_file.name} next to {route_file.name}"
        else:
            spec = load_demand(demand_file)
            if level not in spec.levels:
                why = f"{demand_file.name} has no level {level!r} (levels: {', '.join(spec.levels)})"
            else:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", MissingClassFile)
                    same = route_file_text(spec, level) == route_file.read_text(encoding="utf-8")
                if same:
                    return spec, level
                why = (f"{route_file.name} differs from what crosswind build-nets writes from {demand_file.name} "
                       "(rebuild it)")
    raise ConfigError(field, str(route_file), f"a route file written by crosswind build-nets ({why})", file)


def write_mixed_route_file(route_file: str | Path, mix: dict, folder: str | Path) -> Path:
    """Write a build-nets level route file with another vehicle mix.

    The flows per route stay the level's; only their split over the vehicle types changes. The file is
    named after its content (``NET.LEVEL.mix-HASH.rou.xml``), so equal mixes share one file (and one cached
    warm state of the coupling) and concurrent runs can write it safely (write to a temporary name, rename).

    Parameters
    ----------
    route_file : str or Path
        A build-nets level file (:func:`route_file_source`).
    mix : dict of str to float
        Vehicle mix (vtype -> share, summing to 1) instead of the level's.
    folder : str or Path
        Where the file is written (created if missing).

    Returns
    -------
    Path
    """
    spec, level = route_file_source(route_file)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MissingClassFile)
        text = route_file_text(spec, level, mix=dict(mix))
    digest = hashlib.blake2b(text.encode("utf-8"), digest_size=8).hexdigest()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{spec.network}.{level}.mix-{digest}.rou.xml"
    if not path.is_file():
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    return path


def vtypes_file_text(spec: DemandSpec, class_dir: Path | None = None, log=None) -> str:
    """A file with only the vTypes, for runs that insert their vehicles through TraCI (the test track).

    Parameters
    ----------
    spec : DemandSpec
        The demand file.
    class_dir : Path, optional
        Folder of the vehicle class files (default :data:`CLASS_DIR`).
    log : callable, optional
        Called with a warning line for each vType whose class file is missing.

    Returns
    -------
    str
        The file's text (usable as ``-a`` additional or ``-r`` route file).
    """
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f"<!-- vTypes of {spec.network}, written by crosswind build-nets from {Path(spec.file).name}; "
        "dimensions from the vehicle class files. -->",
        "<routes>",
    ]
    for vid in spec.vtypes:
        lines += _vtype_xml(spec.vtypes[vid], class_dir, log)
    lines.append("</routes>")
    return "\n".join(lines) + "\n"


def write_route_file(demand_file: str | Path, level: str, path: str | Path, **kwargs) -> Path:
    """Write the route file of one demand level.

    Parameters
    ----------
    demand_file : str or Path
        The demand file.
    level : str
        The level.
    path : str or Path
        The route file to write.
    **kwargs
        See :func:`route_file_text`.

    Returns
    -------
    Path
    """
    spec = load_demand(demand_file)
    path = Path(path)
    path.write_text(route_file_text(spec, level, **kwargs))
    return path


def write_route_files(demand_file: str | Path, out_dir: str | Path, log=print) -> dict[str, Path]:
    """Write ``NETWORK.vtypes.xml`` and ``NETWORK.<level>.rou.xml`` for every level of a demand file.

    Parameters
    ----------
    demand_file : str or Path
        The demand file.
    out_dir : str or Path
        Where the files are written.
    log : callable, optional
        Called with a warning line for each vType whose class file is missing (default print).

    Returns
    -------
    dict of str to Path
        The files by level (``"vtypes"`` for the vTypes file).
    """
    spec = load_demand(demand_file)
    out_dir = Path(out_dir)
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MissingClassFile)  # reported through log instead
        path = out_dir / f"{spec.network}.vtypes.xml"
        path.write_text(vtypes_file_text(spec, log=log))
        out["vtypes"] = path
        for level in spec.levels:
            path = out_dir / f"{spec.network}.{level}.rou.xml"
            path.write_text(route_file_text(spec, level))
            out[level] = path
    return out


def check_vtype_dimensions(route_file: str | Path, class_dir: Path | None = None, *, classes: dict | None = None,
                           given_only: bool = False) -> list[str]:
    """Check that every vType of a route (or additional) file agrees with its vehicle class file.

    Each vType must carry ``<param key="crosswind.class">`` naming a class (or be in ``classes``); its
    ``length``, ``width`` and ``height`` must equal the class file's ``length_m``, ``width_m``, ``height_m``
    within 1 mm. A class whose file does not exist yet is skipped with a :class:`MissingClassFile` warning.

    Parameters
    ----------
    route_file : str or Path
        A route (or additional) file.
    class_dir : Path, optional
        Folder of the vehicle class files (default :data:`CLASS_DIR`).
    classes : dict, optional
        vType id -> class, for vTypes whose class is decided elsewhere (a SUMO vClass default, a
        scenario's table: crosswind_traci.coupling.vclass); it replaces the vType's parameter.
    given_only : bool
        Check only the dimensions the vType sets (the others are SUMO's vClass defaults, which the
        coupling does not use).

    Returns
    -------
    list of str
        The vType ids that were checked against a class file.

    Raises
    ------
    ConfigError
        Naming the route file, the vType and the dimension that disagrees (or the missing parameter).
    """
    route_file = Path(route_file)
    root = ET.parse(route_file).getroot()
    checked = []
    for vt in root.iter("vType"):
        vid = vt.get("id")
        params = {p.get("key"): p.get("value") for p in vt.iter("param")}
        cls = (classes or {}).get(vid) or params.get("crosswind.class")
        if not cls:
            raise ConfigError(f"vType[{vid}].param[crosswind.class]", None,
                              "the crosswind vehicle class this vType maps to", route_file)
        dims = class_dimensions(cls, class_dir)
        if dims is None:
            warnings.warn(f"{route_file}: vType {vid!r}: class file {cls}.toml not found; dimensions not "
                          "checked", MissingClassFile, stacklevel=2)
            continue
        for dim in DIMENSIONS:
            raw = vt.get(dim)
            if raw is None and given_only:
                continue
            value = float(raw) if raw is not None else None
            if value is None or abs(value - dims[dim]) > DIMENSION_TOLERANCE_M:
                raise ConfigError(f"vType[{vid}].{dim}", value,
                                  f"{dims[dim]:g} m, the {dim}_m of class file {cls}.toml (the physics and the "
                                  f"protrusions use the class's dimensions: set {dim}=\"{dims[dim]:g}\", leave it "
                                  "out, or name the class that fits with crosswind.class)", route_file)
        checked.append(vid)
    return checked
