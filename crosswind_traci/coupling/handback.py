"""Zone exits without a snap: a vehicle that leaves its gust zone stays in the physics until its deviation has
decayed, then SUMO places it again (docs/glossary.md, "Gust zones": it leaves a zone at the offset it has;
its driver brings it back to the lane centre).

Outside its zone the vehicle meets the wind there (calm inside a tunnel, the field elsewhere; calm off the
carriageways, where the model has no wind), its events are counted as in the zone (labelled with the zone
it left and the feature where they happen) and its distance is the zone's exposure. It is handed back to
SUMO's lane-centred placement once, for :data:`HANDBACK_HOLD_S` without a break,

- its lateral offset is within :data:`HANDBACK_OFFSET_M` of the lane centre,
- the offset changes by less than :data:`HANDBACK_RATE_MPS`, and
- its yaw rate is below :data:`HANDBACK_YAW_RATE_RADPS`,

so that the last step SUMO sees is at most 2 cm, less than one step of the dynamics (a driver's return
moves a vehicle 2-9 cm per 0.1 s). A vehicle still deviating :data:`MAX_TRAIL_S` after its exit (held in
a queue below the physics' 30 km/h, where its lateral state is frozen) is handed back then (counted in
``CrosswindCoupling.handbacks["forced"]``).
"""
from __future__ import annotations

import math

import numpy as np

#: the largest |lateral offset| at which a vehicle outside its zone counts as back at its lane centre [m]
HANDBACK_OFFSET_M = 0.02
#: the largest |change of the offset| per second at which it counts as settled [m/s]
HANDBACK_RATE_MPS = 0.02
#: the largest |yaw rate| at which its yaw motion counts as decayed [rad/s] (0.1 deg/s)
HANDBACK_YAW_RATE_RADPS = math.radians(0.1)
#: how long the three conditions must hold without a break [s] (longer than one driver sample, T <= 0.6 s,
#: so that a zero crossing of an oscillation does not pass)
HANDBACK_HOLD_S = 1.0
#: the longest a vehicle is simulated after its zone exit [s] (measured decays after a tunnel portal,
#: trimmed in 12-22 m/s: 15-51 s, the light van the slowest)
MAX_TRAIL_S = 120.0


def settled_now(offset_m, prev_offset_m, yaw_rate_radps, dt_s: float) -> np.ndarray:
    """Whether each vehicle meets the hand-back conditions at this step (module docstring).

    Parameters
    ----------
    offset_m, prev_offset_m : array_like of float
        Lateral offset now and one step before [m].
    yaw_rate_radps : array_like of float
        Yaw rate [rad/s].
    dt_s : float
        The step [s].

    Returns
    -------
    ndarray of bool
    """
    y = np.asarray(offset_m, dtype=float)
    rate = np.abs(y - np.asarray(prev_offset_m, dtype=float)) / dt_s
    return (np.abs(y) <= HANDBACK_OFFSET_M) & (rate <= HANDBACK_RATE_MPS) & (
        np.abs(np.asarray(yaw_rate_radps, dtype=float)) <= HANDBACK_YAW_RATE_RADPS)


def handback_due(settled_s, left_zone_s, t_s: float) -> tuple[np.ndarray, np.ndarray]:
    """Which vehicles outside their zone go back to SUMO now.

    Parameters
    ----------
    settled_s : array_like of float
        How long each has met the conditions without a break [s].
    left_zone_s : array_like of float
        When each left its zone [s].
    t_s : float
        Simulation time [s].

    Returns
    -------
    settled, forced : ndarray of bool
        Settled for :data:`HANDBACK_HOLD_S`; still deviating :data:`MAX_TRAIL_S` after the exit.
    """
    done = np.asarray(settled_s, dtype=float) >= HANDBACK_HOLD_S - 1e-9
    forced = ~done & (t_s - np.asarray(left_zone_s, dtype=float) >= MAX_TRAIL_S - 1e-9)
    return done, forced


def off_carriageway_rows(traci_module, vids) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Lane index, lane width [m] and lane count of simulated vehicles that left the carriageways (a ramp):
    a few vehicles, one TraCI call per quantity each.

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (started).
    vids : sequence of str
        SUMO vehicle ids (in the simulation).

    Returns
    -------
    lane, lane_width_m, lane_count : ndarray
    """
    veh, lane, edge = traci_module.vehicle, traci_module.lane, traci_module.edge
    lane_ids = [veh.getLaneID(v) for v in vids]
    idx = np.array([veh.getLaneIndex(v) for v in vids], dtype=np.int64)
    width = np.array([lane.getWidth(k) for k in lane_ids], dtype=float)
    count = np.array([edge.getLaneNumber(veh.getRoadID(v)) for v in vids], dtype=np.int64)
    return idx, width, count
