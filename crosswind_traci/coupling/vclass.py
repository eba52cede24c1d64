"""Which crosswind vehicle class a SUMO vType is, and the one geometry the coupling uses for it.

A vType's crosswind class (the physics' vehicle: ``crosswind_traci/data/vehicles/<class>.toml``) is, first
match wins:

1. the scenario's ``[vehicles] by_vtype`` table (vType id -> class);
2. the vType's own ``<param key="crosswind.class" value="..."/>``;
3. the scenario's ``[vehicles] by_vclass`` table (SUMO vClass -> class);
4. the default of its SUMO ``vClass`` (``passenger`` when the vType names none, as in SUMO),
   :data:`VCLASS_DEFAULTS`.

A vClass without a default (``motorcycle``, ``bicycle``, ``tram``, ...) and a class name that is not shipped
are a :class:`~crosswind_traci.errors.ConfigError` that lists the valid classes and the defaults.

**One geometry.** The physics, the protrusions and the conflicts use the class's length, width and height
(:func:`class_geometry`). SUMO's vType dimensions are checked against them before SUMO starts: a vType that
sets ``length``, ``width`` or ``height`` must give the class's value (to 1 mm,
:func:`~crosswind_traci.network.demand.check_vtype_dimensions`), or the run is refused with the vType, the
dimension, both values and the classes' dimensions. A vType that sets none keeps SUMO's vClass default for
SUMO's own car-following (e.g. 5.0 x 1.8 m for ``passenger``) while the coupling uses the class's.
"""
from __future__ import annotations

import functools

from ..errors import ConfigError
from ..network.demand import class_dimensions
from ..physics.classes import vehicle_classes
from .vehicles import CLASS_PARAM

__all__ = ["CLASS_PARAM", "SUMO_DEFAULT_VTYPES", "VCLASS_DEFAULTS", "class_geometry", "classes_text",
           "crosswind_class", "default_class", "running_vtype"]

#: SUMO vClass -> crosswind class, the documented default (docs/coupling.md, "Vehicle classes"). Why each:
#: - passenger-like vClasses (passenger, private, taxi, evehicle, hov, vip, authority): the compact car,
#:   the seed paper's calibrated vehicle;
#: - delivery, emergency (vans, ambulances): the light van;
#: - truck, trailer: the *empty* box truck, light and tall, the critical case for overturning (conservative;
#:   a laden fleet: ``by_vclass = {truck = "box_truck_laden"}``); trailer has no articulated class here;
#: - bus, coach: the coach.
VCLASS_DEFAULTS = {
    "passenger": "compact_car", "private": "compact_car", "taxi": "compact_car", "evehicle": "compact_car",
    "hov": "compact_car", "vip": "compact_car", "authority": "compact_car",
    "delivery": "light_van", "emergency": "light_van",
    "truck": "box_truck_empty", "trailer": "box_truck_empty",
    "bus": "coach", "coach": "coach",
}

#: SUMO's built-in vTypes (used by vehicles without a ``type``) and their vClass
SUMO_DEFAULT_VTYPES = {"DEFAULT_VEHTYPE": "passenger", "DEFAULT_TAXITYPE": "taxi", "DEFAULT_BIKETYPE": "bicycle",
                       "DEFAULT_PEDTYPE": "pedestrian", "DEFAULT_RAILTYPE": "rail", "DEFAULT_CONTAINERTYPE": "ignoring"}


@functools.lru_cache(maxsize=1)
def _known() -> tuple[str, ...]:
    return tuple(vehicle_classes())


def classes_text() -> str:
    """The valid crosswind classes with their dimensions and the vClass defaults, for error messages.

    Returns
    -------
    str
    """
    dims = []
    for c in _known():
        d = class_geometry(c)
        dims.append(f"{c} ({d[0]:g} x {d[1]:g} x {d[2]:g} m)")
    defaults = ", ".join(f"{k} -> {v}" for k, v in VCLASS_DEFAULTS.items())
    return f"one of {', '.join(dims)} (defaults by SUMO vClass: {defaults})"


@functools.lru_cache(maxsize=None)
def class_geometry(class_name: str) -> tuple[float, float, float]:
    """The length, width and height of a crosswind class (its class file): the coupling's one geometry.

    Parameters
    ----------
    class_name : str
        A shipped class.

    Returns
    -------
    tuple of float
        (length, width, height) [m].
    """
    d = class_dimensions(class_name)
    if d is None:
        raise ConfigError(CLASS_PARAM, class_name, "a shipped crosswind class: " + ", ".join(_known()))
    return d["length"], d["width"], d["height"]


def default_class(vclass: str | None, *, by_vclass: dict | None = None, vtype_id: str = "", file=None) -> str:
    """The crosswind class of a SUMO vClass: the scenario's ``by_vclass`` table, else :data:`VCLASS_DEFAULTS`.

    Parameters
    ----------
    vclass : str or None
        SUMO's vClass (None or empty: ``passenger``, SUMO's default).
    by_vclass : dict, optional
        The scenario's ``[vehicles] by_vclass``.
    vtype_id : str
        The vType, named in the error.
    file : str or Path, optional
        The file, named in the error.

    Returns
    -------
    str

    Raises
    ------
    ConfigError
        The vClass has no default; the message lists the valid classes and the defaults.
    """
    vclass = vclass or "passenger"
    cls = (by_vclass or {}).get(vclass) or VCLASS_DEFAULTS.get(vclass)
    if cls is None:
        raise ConfigError(f"vType[{vtype_id}].vClass", vclass, "a vClass with a crosswind class by default, or a "
                          f"vType param {CLASS_PARAM} / [vehicles] by_vtype / by_vclass naming " + classes_text(),
                          file=file)
    return cls


def crosswind_class(vtype_id: str, param: str | None, vclass: str | None, *, by_vtype: dict | None = None,
                    by_vclass: dict | None = None, file=None) -> str:
    """A vType's crosswind class by the rules of this module (scenario by vType, the vType's param, scenario
    by vClass, the vClass default), checked against the shipped classes.

    Parameters
    ----------
    vtype_id : str
        The vType.
    param : str or None
        Its ``crosswind.class`` parameter.
    vclass : str or None
        Its SUMO vClass.
    by_vtype, by_vclass : dict, optional
        The scenario's ``[vehicles]`` tables.
    file : str or Path, optional
        The file that defines the vType, named in errors.

    Returns
    -------
    str

    Raises
    ------
    ConfigError
        No class, or a class that is not shipped; the message lists the valid classes.
    """
    cls = (by_vtype or {}).get(vtype_id) or param or default_class(vclass, by_vclass=by_vclass, vtype_id=vtype_id,
                                                                    file=file)
    if cls not in _known():
        raise ConfigError(f"vType[{vtype_id}].param[{CLASS_PARAM}]", cls, classes_text(), file=file)
    return cls


def check_vehicle_tables(table: dict, file) -> tuple[dict, dict]:
    """A scenario's ``[vehicles]`` table: ``by_vtype`` (vType id -> class) and ``by_vclass`` (SUMO vClass ->
    class), each class shipped.

    Parameters
    ----------
    table : dict
        The ``[vehicles]`` table.
    file : str or Path or None
        The scenario file, named in errors.

    Returns
    -------
    tuple of dict
        (by_vtype, by_vclass).
    """
    out = []
    for key in ("by_vtype", "by_vclass"):
        value = table.get(key, {})
        if not isinstance(value, dict):
            raise ConfigError(f"vehicles.{key}", value, "a table of names -> crosswind class", file=file)
        for name, cls in value.items():
            if cls not in _known():
                raise ConfigError(f"vehicles.{key}.{name}", cls, classes_text(), file=file)
        out.append(dict(value))
    return out[0], out[1]


def running_vtype(traci_module, type_id: str, known_class: str | None = None) -> tuple[str, float, float, float]:
    """A running simulation's vType as the coupling sees it: its class (``known_class``, else its
    ``crosswind.class`` parameter, else its vClass's default) and the class's dimensions; a class without a
    class file (a caller's own fleet's) keeps SUMO's dimensions.

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (started).
    type_id : str
        The vType.
    known_class : str, optional
        Its class when known beforehand (the scenario's check of the route files).

    Returns
    -------
    tuple
        (class, length [m], width [m], height [m]).

    Raises
    ------
    ConfigError
        No class for the vType (its vClass has no default); the message lists the valid classes.
    """
    vt = traci_module.vehicletype
    cls = known_class or vt.getParameter(type_id, CLASS_PARAM) or default_class(vt.getVehicleClass(type_id),
                                                                                vtype_id=type_id)
    dims = class_dimensions(cls)
    if dims is None:
        return cls, float(vt.getLength(type_id)), float(vt.getWidth(type_id)), float(vt.getHeight(type_id))
    return cls, dims["length"], dims["width"], dims["height"]
