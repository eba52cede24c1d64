"""Conflict geometry (docs/glossary.md, "Events"): which vehicles a protrusion meets, gaps and time-to-collision.

A conflict is a protrusion into an adjacent lane of the same direction while a vehicle in that lane
overlaps the protruding one longitudinally. For each pair: the minimum lateral gap between the two outlines
(negative = overlap) and the lateral time-to-collision (gap / closing lateral speed). Lateral offsets are
the glossary's (positive to the left of travel, from the centre of each vehicle's own lane); outlines are
the length x width rectangles turned by the yaw angle (:func:`~crosswind_traci.coupling.events.
outline_half_width_m`). Pure functions over arrays or scalars; the coupling gathers their inputs.
"""
from __future__ import annotations

import math

import numpy as np

#: lanes an edge may have in a (edge, lane) key ``edge * LANE_KEY_BASE + lane``
LANE_KEY_BASE = 64


def adjacent_lane_index(lane_index, to_left, lefthand: bool):
    """Index of the lane beyond the left or the right marking of each vehicle's lane.

    Parameters
    ----------
    lane_index : int or array_like of int
        SUMO lane index of each vehicle's lane (0: the outer lane, next to the hard shoulder).
    to_left : bool or array_like of bool
        True for the lane beyond the left marking (of the direction of travel), False for the right one.
    lefthand : bool
        A left-hand network (SUMO's lane 0 on the left).

    Returns
    -------
    ndarray of int
        The adjacent lane's index (it may not exist: -1 or the lane count beyond the edge's outer lanes).
    """
    step_left = -1 if lefthand else 1
    return np.asarray(lane_index) + np.where(to_left, step_left, -step_left)


def lane_ranges(lane_codes, lane_index, query_codes, query_lanes):
    """The vehicles in given lanes: one stable sort of the vehicles by (edge, lane), two searches.

    Parameters
    ----------
    lane_codes : ndarray of int64
        Edge code of each vehicle.
    lane_index : ndarray of int64
        Lane index of each vehicle.
    query_codes, query_lanes : ndarray of int64
        Edge codes and lane indices of the lanes asked for.

    Returns
    -------
    order : ndarray of int64
        The vehicles sorted by lane (stable: within a lane in their given order).
    lo, hi : list of int
        The vehicles in query lane ``i`` are ``order[lo[i]:hi[i]]``.
    """
    lane_key = lane_codes * LANE_KEY_BASE + lane_index
    order = np.argsort(lane_key, kind="stable")
    sorted_key = lane_key[order]
    q = query_codes * LANE_KEY_BASE + query_lanes
    return order, np.searchsorted(sorted_key, q, "left").tolist(), np.searchsorted(sorted_key, q, "right").tolist()


def overlaps_longitudinally(front_m, length_m, other_front_m, other_length_m) -> bool:
    """Whether two vehicles in adjacent lanes of one edge overlap along the road.

    Parameters
    ----------
    front_m, other_front_m : float
        Positions of the two front bumpers along the edge [m] (SUMO's lane position).
    length_m, other_length_m : float
        The two vehicles' lengths [m].

    Returns
    -------
    bool
        The open intervals ``(front - length, front)`` of the two intersect.
    """
    return other_front_m > front_m - length_m and other_front_m - other_length_m < front_m


def lateral_gap_m(to_left: bool, lane_width_m, offset_m, half_width_m, other_offset_m, other_half_width_m):
    """Minimum lateral gap between a vehicle's outline and its neighbour's in the adjacent lane [m].

    Notes
    -----
    With lane width :math:`w`, offsets :math:`y` (from each lane's centre, positive left) and outline
    half-extents :math:`h` (ego :math:`e`, other :math:`o`), a neighbour on the left lies at
    :math:`w + y_o` and a neighbour on the right at :math:`-w + y_o` from the ego lane's centre:

    .. math:: g_{left} = (w + y_o - h_o) - (y_e + h_e), \\quad g_{right} = (y_e - h_e) - (-w + y_o + h_o)

    Parameters
    ----------
    to_left : bool
        The neighbour's lane lies beyond the ego's left marking.
    lane_width_m : float
        Width of the ego's lane [m] (the lanes of one edge are taken equally wide).
    offset_m, other_offset_m : float
        Lateral offsets of ego and neighbour from their own lanes' centres [m], positive left.
    half_width_m, other_half_width_m : float
        Lateral half-extents of their outlines [m].

    Returns
    -------
    float
        The gap [m]; <= 0: the outlines touch or overlap.
    """
    if to_left:
        return (lane_width_m + other_offset_m - other_half_width_m) - (offset_m + half_width_m)
    return (offset_m - half_width_m) - (-lane_width_m + other_offset_m + other_half_width_m)


def closing_speed_mps(to_left: bool, rate_mps, other_rate_mps):
    """The speed at which the lateral gap of :func:`lateral_gap_m` closes [m/s] (> 0: closing).

    Parameters
    ----------
    to_left : bool
        The neighbour's lane lies beyond the ego's left marking.
    rate_mps, other_rate_mps : float
        Lateral speeds of ego and neighbour [m/s], positive left.

    Returns
    -------
    float
    """
    return rate_mps - other_rate_mps if to_left else other_rate_mps - rate_mps


def lateral_ttc_s(gap_m: float, closing_speed_mps: float) -> float:
    """Lateral time-to-collision: gap / closing speed (0 when already touching, inf when not closing).

    Parameters
    ----------
    gap_m : float
        Lateral gap between the outlines [m] (:func:`lateral_gap_m`).
    closing_speed_mps : float
        Speed at which it closes [m/s] (:func:`closing_speed_mps`).

    Returns
    -------
    float
        [s]
    """
    if gap_m <= 0.0:
        return 0.0
    if closing_speed_mps <= 1e-9:
        return math.inf
    return gap_m / closing_speed_mps
