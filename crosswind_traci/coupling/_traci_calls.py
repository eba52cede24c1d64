"""The TraCI implementation in use: its module, binary and errors, and the hot loop's calls bound once.

- :func:`sumo_module` / :func:`sumo_binary`: libsumo (SUMO in this process) or ``traci`` (the ``sumo``
  binary over a socket), chosen by the ``--backend`` name;
- :func:`sumo_errors`: libsumo and traci each have their own ``TraCIException`` (recoverable: an unknown
  vehicle, a route that does not exist) and ``FatalTraCIError`` (the simulation is gone);
- :class:`_Calls` binds the getters the coupling calls for every vehicle on a zone edge each step, straight
to libsumo's compiled functions when the module is libsumo (``libsumo._libsumo.vehicle_getSpeed`` instead
of ``libsumo.vehicle.getSpeed``: same results, no Python wrapper per call), else to the ``traci`` domain
methods (a socket to the ``sumo`` binary, or a connection object).
"""
from __future__ import annotations

import itertools
import operator
import os

import numpy as np
import sumo
from traci.exceptions import FatalTraCIError as _TraciFatal
from traci.exceptions import TraCIException as _TraciException

from ..errors import ConfigError

#: SUMO's lane-change state bits (traci.constants): wants left/right, the reasons it changes lanes for
#: (strategic, cooperative, speed gain, keep right), and blocked
_LCA_WANTS = 2 | 4
_LCA_REASONS = 8 | 16 | 32 | 64
_LCA_BLOCKED = 268459520


def _core(tr):
    """libsumo's compiled module when ``tr`` is libsumo, else None."""
    core = getattr(tr, "_libsumo", None)
    return core if core is not None and hasattr(core, "vehicle_getLaneIndex") else None


def sumo_module(backend: str):
    """The TraCI implementation of a backend.

    Parameters
    ----------
    backend : {"libsumo", "traci"}
        libsumo: SUMO inside this process; traci: the ``sumo`` binary over a socket.

    Returns
    -------
    module
        ``libsumo`` or ``traci``.
    """
    # imported when chosen: only one backend is used in a process, and libsumo loads all of SUMO
    if backend == "libsumo":
        import libsumo

        return libsumo
    if backend == "traci":
        import traci

        return traci
    raise ConfigError("--backend", backend, "'libsumo' or 'traci'")


def sumo_binary(backend: str) -> str:
    """The SUMO program of a backend's command line.

    Parameters
    ----------
    backend : {"libsumo", "traci"}
        The backend.

    Returns
    -------
    str
        ``"sumo"`` for libsumo (its first argument is a name only), the ``sumo`` binary of the installed
        eclipse-sumo for traci.
    """
    if backend == "libsumo":
        return "sumo"
    return os.path.join(sumo.SUMO_HOME, "bin", "sumo")


def sumo_errors(traci_module) -> tuple[type, type]:
    """``(TraCIException, FatalTraCIError)`` of the TraCI implementation a module belongs to.

    Parameters
    ----------
    traci_module : module or object
        ``libsumo``, ``traci`` or a ``traci`` connection.

    Returns
    -------
    tuple of type
        libsumo's own two classes for libsumo, ``traci.exceptions``' for traci and its connections.
    """
    if _core(traci_module) is not None:
        return traci_module.TraCIException, traci_module.FatalTraCIError
    return _TraciException, _TraciFatal


class _Calls:
    """The TraCI calls of the hot loop, bound once (libsumo: straight to its compiled functions)."""

    def __init__(self, tr):
        core = _core(tr)
        if core is not None:
            self.ids_on_edge = core.edge_getLastStepVehicleIDs
            self.ids_on_lane = core.lane_getLastStepVehicleIDs
            self.lane_index = core.vehicle_getLaneIndex
            self.lane_pos = core.vehicle_getLanePosition
            self.speed = core.vehicle_getSpeed
            self.angle = core.vehicle_getAngle
            self.lane_change_state = core.vehicle_getLaneChangeState
        else:
            self.ids_on_edge = tr.edge.getLastStepVehicleIDs
            self.ids_on_lane = tr.lane.getLastStepVehicleIDs
            self.lane_index = tr.vehicle.getLaneIndex
            self.lane_pos = tr.vehicle.getLanePosition
            self.speed = tr.vehicle.getSpeed
            self.angle = tr.vehicle.getAngle
            self.lane_change_state = tr.vehicle.getLaneChangeState
        #: the recoverable and the fatal error of this implementation (:func:`sumo_errors`)
        self.TraCIException, self.FatalTraCIError = sumo_errors(tr)

    def wants_lane_change(self, vids) -> np.ndarray:
        """Whether SUMO's lane-change model (without TraCI's influence) wants and may change lanes now (to
        the left or the right: both states read with one C-level loop each, the bits tested in numpy)."""
        state = self.lane_change_state
        n = len(vids)
        out = np.zeros(n, dtype=bool)
        first = operator.itemgetter(0)   # SUMO's state without TraCI's influence
        for direction in (1, -1):
            st = np.fromiter(map(first, map(state, vids, itertools.repeat(direction, n))), dtype=np.int64, count=n)
            out |= ((st & _LCA_WANTS) != 0) & ((st & _LCA_REASONS) != 0) & ((st & _LCA_BLOCKED) == 0)
        return out
