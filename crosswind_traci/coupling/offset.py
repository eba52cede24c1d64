"""Putting the model's lateral offsets into SUMO, and SUMO's heading into the model's wind angle.

Two things in the coupling depend on SUMO conventions rather than on physics; each lives in exactly one
function here:

- :func:`apply_lateral_offset`: how a lateral offset is placed into SUMO. It relies on SUMO's measured
  behaviour (SUMO 1.28.0), not on a documented contract, and is pinned by
  ``tests/coupling/test_coupling_offset.py``:

  ``mode="fast"``
      ``vehicle.setLateralLanePosition(id, off)``. Exact after the next ``simulationStep()``; speed and
      car-following are kept; without the sublane model SUMO's neighbours do not see the offset, so no
      neighbour reacts (conflicts are then unmitigated upper bounds).
  ``mode="interactive"`` (sublane model, ``--lateral-resolution`` 0.8-1.8 m)
      ``setLateralLanePosition(id, off - 0.001)`` followed by ``changeSublane(id, 0.001)``. The sublane
      model then moves the vehicle by the remaining 1 mm inside its own lateral update, which makes the
      position exact *and* registers the vehicle's lateral extent with its neighbours, which react
      (brake or move aside). A bare ``setLateralLanePosition`` in the sublane model is exact but is not
      seen by the neighbours' lateral planning.

- :func:`relative_wind_angle_deg`: SUMO's heading (navigational: 0 deg = north, clockwise) and the
  meteorological wind direction (where the wind blows *from*, clockwise from north) to the glossary's
  relative wind angle (from the heading to where the wind blows *to*, clockwise; 90 = from the left).

SUMO's ``posLat`` is positive towards the lane of the next higher index. In a right-hand network that is
to the left of the direction of travel (the glossary's lateral offset); in a left-hand network
(``netconvert --lefthand``, the Japanese expressway) SUMO mirrors the lanes and ``posLat`` is positive to
the *right* (measured with SUMO 1.28.0, pinned by a test). :func:`posLat_sign` gives the factor.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

#: the lateral offset modes of the coupling
MODES = ("fast", "interactive")

#: the last lateral move left to the sublane model in interactive mode [m]. Small against any
#: offset that matters (1 mm), large against SUMO's POSITION_EPS-based rounding (0.1 mm). Measured
#: with SUMO 1.28.0: the final posLat equals the requested offset to 1e-9 m.
INTERACTIVE_NUDGE_M = 0.001

#: laneChangeMode bits 8-9 ("respect others when executing TraCI lane-change requests") in SUMO's
#: bit layout; the interactive mode clears them for vehicles in a zone so that the 1 mm nudge is
#: never refused (the model, not SUMO's safety check, decides where the wind pushes the vehicle).
_TRACI_RESPECT_BITS = 0b11 << 8


def apply_lateral_offset(traci_module, veh_ids: Sequence[str], offsets_m, mode: str = "fast") -> None:
    """Place each vehicle at a lateral offset from the centre of its current lane.

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (a connection object works too).
    veh_ids : sequence of str
        SUMO vehicle ids.
    offsets_m : array_like of float, shape (len(veh_ids),)
        Offset in SUMO's ``posLat`` convention [m] (see :func:`posLat_sign` for the conversion from the
        glossary's lateral offset).
    mode : {"fast", "interactive"}
        See the module docstring. "interactive" requires SUMO to run with the sublane model
        (``--lateral-resolution``); without it ``changeSublane`` is ignored by SUMO.

    Notes
    -----
    The offset takes effect in the next ``simulationStep()``: set after step k, it is what
    ``getLateralLanePosition`` reports after step k+1 (the coupling's one-step lag).
    """
    if mode not in MODES:
        raise ValueError(f"mode = {mode!r} is not valid; allowed: {', '.join(MODES)}")
    offsets = np.asarray(offsets_m, dtype=float).reshape(-1)
    if offsets.size != len(veh_ids):
        raise ValueError(f"offsets_m has {offsets.size} values for {len(veh_ids)} vehicles")
    if not np.all(np.isfinite(offsets)):
        raise ValueError("offsets_m must be finite")
    core = getattr(traci_module, "_libsumo", None)  # libsumo: call its compiled functions directly
    if core is not None and hasattr(core, "vehicle_setLateralLanePosition"):
        set_lat, sublane = core.vehicle_setLateralLanePosition, core.vehicle_changeSublane
    else:
        set_lat, sublane = traci_module.vehicle.setLateralLanePosition, traci_module.vehicle.changeSublane
    if mode == "fast":
        list(map(set_lat, veh_ids, offsets.tolist()))  # one C-level loop (same calls, same order)
    else:
        for veh_id, off in zip(veh_ids, offsets.tolist()):
            set_lat(veh_id, off - INTERACTIVE_NUDGE_M)
            sublane(veh_id, INTERACTIVE_NUDGE_M)


def interactive_lane_change_mode(user_mode: int) -> int:
    """The laneChangeMode used for a vehicle in a zone in interactive mode.

    The user's bits are kept except bits 8-9, which are cleared ("do not respect others for TraCI
    requests"), so the 1 mm ``changeSublane`` of :func:`apply_lateral_offset` is never refused. The
    coupling restores ``user_mode`` when the vehicle leaves the zone.

    Parameters
    ----------
    user_mode : int
        The vehicle's laneChangeMode before it entered the zone.

    Returns
    -------
    int
    """
    return int(user_mode) & ~_TRACI_RESPECT_BITS


def relative_wind_angle_deg(wind_from_deg, sumo_angle_deg):
    """Relative wind angle (glossary) from the wind direction and SUMO's vehicle heading.

    ``angle = (wind_from + 180 - heading) mod 360`` [deg]: the wind blows towards ``wind_from + 180``
    (meteorological convention); both that and SUMO's heading (``vehicle.getAngle``: navigational, 0 =
    north, clockwise) are compass bearings, so their difference, clockwise from the heading, is the
    glossary's relative wind angle: 90 = blowing from the vehicle's left to its right.

    Examples: a vehicle heading north (0) in a westerly (from 270) sees 90 deg (from its left); the
    opposite carriageway, heading south (180), sees 270 deg (from its right).

    Parameters
    ----------
    wind_from_deg : float or array
        Meteorological wind direction (from, clockwise from north) [deg].
    sumo_angle_deg : float or array
        SUMO's heading (``vehicle.getAngle``) [deg].

    Returns
    -------
    ndarray
        Relative wind angle [deg] in [0, 360).
    """
    return np.mod(np.asarray(wind_from_deg, dtype=float) + 180.0 - np.asarray(sumo_angle_deg, dtype=float),
                  360.0)


def posLat_sign(lefthand: bool) -> float:
    """Factor from the glossary's lateral offset (positive left) to SUMO's ``posLat``.

    +1 in a right-hand network, -1 in a left-hand one (SUMO mirrors a left-hand network's lanes, so
    ``posLat`` points to the right of travel there; measured with SUMO 1.28.0).

    Parameters
    ----------
    lefthand : bool
        A left-hand network.

    Returns
    -------
    float
    """
    return -1.0 if lefthand else 1.0


def network_is_lefthand(traci_module) -> bool:
    """Detect a left-hand network from the lane geometry of a multi-lane edge.

    SUMO has no TraCI call for the network's ``lefthand`` flag; in a right-hand network lane 1 lies to
    the left of lane 0, in a left-hand network to the right. Returns False for a network whose edges all
    have one lane (the sign of ``posLat`` is then irrelevant to neighbours; it still matters for the wind
    side, so pass ``lefthand`` explicitly to :class:`~crosswind_traci.coupling.plugin.CrosswindCoupling`
    in that case).

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci`` (started).

    Returns
    -------
    bool
    """
    for edge_id in traci_module.edge.getIDList():
        if edge_id.startswith(":") or traci_module.edge.getLaneNumber(edge_id) < 2:
            continue
        s0 = np.asarray(traci_module.lane.getShape(f"{edge_id}_0"), dtype=float)
        s1 = np.asarray(traci_module.lane.getShape(f"{edge_id}_1"), dtype=float)
        direction = s0[1] - s0[0]
        across = s1[0] - s0[0]
        cross_z = direction[0] * across[1] - direction[1] * across[0]
        return bool(cross_z < 0.0)  # lane 1 to the right of lane 0
    return False
