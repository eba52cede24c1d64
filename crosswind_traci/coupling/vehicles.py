"""What the coupling knows of a vehicle when it enters a gust zone: its vType's class and size, its driver.

- :class:`VehicleTypes`: a SUMO vType's crosswind class (its ``crosswind.class`` parameter,
  :data:`CLASS_PARAM`) and its length, width and height, read from SUMO once per vType; the run's classes
  get integer codes in the order they first appear.
- :class:`Drivers`: each vehicle's driver, drawn from the driver population with the seed
  ``derive_seed(run_seed, vehicle_id)`` (docs/glossary.md, "Randomness": never from the order of events).
"""
from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..physics.driver import DriverPopulation
from ..seeds import derive_seed
from .local_mean import MAX_CLASSES

#: the vType parameter naming the crosswind vehicle class (one source of truth for the demand files, the
#: scenario check and the coupling)
CLASS_PARAM = "crosswind.class"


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
        self._cache: dict[str, tuple[int, float, float, float]] = {}

    def lookup(self, type_id: str) -> tuple[int, float, float, float]:
        """Class code, length, width and height of a vType.

        Parameters
        ----------
        type_id : str
            SUMO vType id.

        Returns
        -------
        tuple
            (class code, length [m], width [m], height [m]).

        Raises
        ------
        ConfigError
            The vType names no crosswind class.
        """
        info = self._cache.get(type_id)
        if info is None:
            vt = self.traci.vehicletype
            cls = self.vtype_classes.get(type_id) or vt.getParameter(type_id, CLASS_PARAM)
            if not cls:
                raise ConfigError(f"vType[{type_id}].param[{CLASS_PARAM}]", None,
                                  "a crosswind vehicle class for every vType that enters a gust zone")
            if cls not in self.class_names:
                if len(self.class_names) >= MAX_CLASSES:
                    raise ValueError(f"more than {MAX_CLASSES} crosswind classes in one run")
                self.class_names.append(cls)
                if self._on_new_class is not None:
                    self._on_new_class(float(vt.getHeight(type_id)))
            info = (self.class_names.index(cls), float(vt.getLength(type_id)), float(vt.getWidth(type_id)),
                    float(vt.getHeight(type_id)))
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
