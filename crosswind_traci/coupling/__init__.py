"""The SUMO coupling: crosswind dynamics for every vehicle in a gust zone, inside SUMO traffic.

Submodules are imported lazily so that ``import crosswind_traci.coupling`` neither loads libsumo nor
compiles the physics kernels. The modules, from the user's entry points down:

- :mod:`~crosswind_traci.coupling.run`: ``crosswind run`` and :func:`run_scenario` (warm state, SUMO loop,
  outputs); :mod:`~crosswind_traci.coupling.run_inputs`: what a run checks before SUMO starts;
  :mod:`~crosswind_traci.coupling.warm_state`: the cached warm states;
  :mod:`~crosswind_traci.coupling.interrupts`: SIGINT / SIGTERM during a run;
  :mod:`~crosswind_traci.coupling.provenance`: the digests of a run's inputs;
- :mod:`~crosswind_traci.coupling.scenario`: the scenario TOML loader (:func:`load_scenario`), with
  :mod:`~crosswind_traci.coupling.sumo_options` and :mod:`~crosswind_traci.coupling.demand_check`;
- :mod:`~crosswind_traci.coupling.plugin`: :class:`CrosswindCoupling`, the object a user's TraCI script
  steps after each ``simulationStep()``; what it is built from: :mod:`~crosswind_traci.coupling.zones`
  (gust zones, zone edges), :mod:`~crosswind_traci.coupling.slots` (per-vehicle book-keeping),
  :mod:`~crosswind_traci.coupling.vehicles` (vType classes, drivers), :mod:`~crosswind_traci.coupling.labels`
  (feature labels), :mod:`~crosswind_traci.coupling.local_mean` (local-mean wind tables),
  :mod:`~crosswind_traci.coupling.exposure` (the exposure table), :mod:`~crosswind_traci.coupling.events`
  and :mod:`~crosswind_traci.coupling.conflicts` (events and their geometry),
  :mod:`~crosswind_traci.coupling.offset` (offsets into SUMO, the wind angle),
  :mod:`~crosswind_traci.coupling.windsource` (what it asks of the wind) and
  :mod:`~crosswind_traci.coupling._traci_calls` (the TraCI implementation in use);
- :mod:`~crosswind_traci.coupling.policy`: operating policies inside SUMO, on the rule types and state
  machine of :mod:`~crosswind_traci.coupling.rules`; :mod:`~crosswind_traci.coupling.policy_library`: the
  operators' named policies;
- :mod:`~crosswind_traci.coupling.outputs`: the files a run writes, as one set
  (:mod:`~crosswind_traci.coupling.output_set`: the output folder, run.json first and last).
"""
from __future__ import annotations

import importlib

_LAZY = {
    "apply_lateral_offset": "crosswind_traci.coupling.offset",
    "relative_wind_angle_deg": "crosswind_traci.coupling.offset",
    "load_scenario": "crosswind_traci.coupling.scenario",
    "CrosswindCoupling": "crosswind_traci.coupling.plugin",
    "run_scenario": "crosswind_traci.coupling.run",
}

__all__ = list(_LAZY)


def __getattr__(name: str):
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'crosswind_traci.coupling' has no attribute {name!r}")
