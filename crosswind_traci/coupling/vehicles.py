"""What the coupling knows of a vehicle when it enters a gust zone: its vType's class and size, its driver.

- :class:`VehicleTypes`: a SUMO vType's crosswind class (its ``crosswind.class`` parameter,
  :data:`CLASS_PARAM`, else its vClass's default: :mod:`~crosswind_traci.coupling.vclass`), the class's
  length, width and height, read once per vType, and the c.g.'s distance behind the front bumper (the
  class's, as a share of the length); the run's classes get integer codes in the order they first appear.
- :class:`Drivers`: each vehicle's driver, drawn from the driver population with the seed
  ``derive_seed(run_seed, vehicle_id)`` (docs/glossary.md, "Randomness": never from the order of events).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import ConfigError
from ..physics.classes import load_vehicle_class
from ..physics.driver import DriverPopulation
from ..seeds import derive_seed
from .local_mean import MAX_CLASSES

#: height at which the wind is sampled for a vehicle, as a fraction of its height: the side-force centre
#: of a bluff body lies near mid-height (assumption; the physics core carries the load to the c.g.)
WIND_HEIGHT_FRACTION = 0.5

#: the vType parameter naming the crosswind vehicle class (one source of truth for the demand files, the
#: scenario check and the coupling)
CLASS_PARAM = "crosswind.class"


class VTypeInfo(NamedTuple):
    """What the coupling knows of a vType: its class code and its body's size [m]."""

    #: the crosswind class's code (index into ``VehicleTypes.class_names``)
    code: int
    length_m: float
    width_m: float
    height_m: float
    #: the c.g.'s distance behind the front bumper [m]: the class's share of its length x the vType's length
    cg_from_front_m: float


def cg_share_of_length(vehicle_class: str) -> float:
    """Where a class's c.g. lies along its body: (front overhang + front axle to c.g.) / length [-].

    Parameters
    ----------
    vehicle_class : str
        A crosswind class.

    Returns
    -------
    float
        In (0, 1); 0.5 for a class the physics does not ship (``Fleet.add`` refuses it when the vehicle
        enters, with the list of classes).
    """
    try:
        vc = load_vehicle_class(vehicle_class)
    except ConfigError:
        return 0.5
    return float((vc.front_overhang_m + vc.lf_m) / vc.length_m)


class VehicleTypes:
    """The crosswind class and the size of SUMO vTypes, read once per vType.

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (started).
    vtype_classes : dict, optional
        vType id -> crosswind class, known beforehand (the scenario's check of the route files); other
        vTypes are asked for their :data:`CLASS_PARAM` parameter.
    on_new_class : callable, optional
        ``on_new_class(height_m)`` is called with the vType's height [m] when a class first appears (its
        code is the next one).

    Attributes
    ----------
    class_names : list of str
        Crosswind class of each class code.
    """

    def __init__(self, traci_module, vtype_classes: dict | None = None, on_new_class=None):
        self.traci = traci_module
        self.vtype_classes = dict(vtype_classes or {})
        self.class_names: list[str] = []
        self._on_new_class = on_new_class
        self._cache: dict[str, VTypeInfo] = {}

    def lookup(self, type_id: str) -> VTypeInfo:
        """Class code, length, width, height and c.g. position of a vType.

        Parameters
        ----------
        type_id : str
            SUMO vType id.

        Returns
        -------
        VTypeInfo
            (class code, length [m], width [m], height [m], c.g. behind the front bumper [m]).

        Raises
        ------
        ConfigError
            The vType has no crosswind class (the message lists the valid classes).
        """
        info = self._cache.get(type_id)
        if info is None:
            # issue 11: the class by coupling.vclass's rules (the vClass default last); its dimensions are the
            # coupling's one geometry (the scenario checks SUMO's against them before SUMO starts)
            from .vclass import running_vtype
            cls, length, width, height = running_vtype(self.traci, type_id, self.vtype_classes.get(type_id))
            if cls not in self.class_names:
                if len(self.class_names) >= MAX_CLASSES:
                    raise ValueError(f"more than {MAX_CLASSES} crosswind classes in one run")
                self.class_names.append(cls)
                if self._on_new_class is not None:
                    self._on_new_class(height)
            info = VTypeInfo(self.class_names.index(cls), length, width, height, cg_share_of_length(cls) * length)
            self._cache[type_id] = info
        return info


class Drivers:
    """Each vehicle's driver, drawn with the seed ``derive_seed(run_seed, vehicle_id)``.

    Parameters
    ----------
    run_seed : int
        The run's base seed.
    driver_factory : callable, optional
        ``driver_factory(vehicle_class, seed) -> driver``; default: one draw from ``population`` with
        ``numpy.random.default_rng(seed)``.
    population : crosswind_traci.physics.DriverPopulation, optional
        Default: ``DriverPopulation()``.
    """

    def __init__(self, run_seed: int, driver_factory=None, population=None):
        self.run_seed = int(run_seed)
        self.driver_factory = driver_factory
        self._population = population

    def draw(self, vehicle_class: str, vehicle_id: str):
        """The driver of one vehicle.

        Parameters
        ----------
        vehicle_class : str
            The vehicle's crosswind class (the population's drivers are class-specific).
        vehicle_id : str
            SUMO vehicle id (the seed's key).

        Returns
        -------
        Driver
            What ``Fleet.add`` takes as the vehicle's driver.
        """
        seed = derive_seed(self.run_seed, vehicle_id)
        if self.driver_factory is not None:
            return self.driver_factory(vehicle_class, seed)
        if self._population is None:
            self._population = DriverPopulation()
        return self._population.draw(np.random.default_rng(seed), 1, vehicle=vehicle_class)[0]
