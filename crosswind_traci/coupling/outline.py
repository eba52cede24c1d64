"""The protrusion geometry (docs/glossary.md, "Events"): a vehicle's body outline against its lane's markings.

One definition, used by the coupling's events and conflicts (the studies' characteristic curves use the
same corners, ``studies.characteristic.body_excursion_m``): the outline is the body's length x width
rectangle, turned by the yaw angle relative to the lane, placed by its centre of gravity's lateral offset
(positive to the left of travel). A corner at body coordinates (x_c forward of the c.g., y_c to the left)
lies at the lateral position

.. math:: y + x_c \\sin\\psi + y_c \\cos\\psi

with x_c = x_f (the front bumper, ``cg_from_front_m`` ahead of the c.g.) or x_r = -(L - x_f), and
y_c = +-W/2 (ISO 8855 axes). The body centre lies ``x_f - L/2`` ahead of the c.g. (behind it when
negative), so the outline is not centred on the c.g. once the vehicle yaws.

The **excursion** beyond a marking is the outline's largest distance beyond it; it can never exceed the
road width beyond that marking (:func:`room_beyond_markings_m`): the lanes of the same direction beyond it
plus the hard shoulder on the verge side or the median's paved strip on the other. An outline that reaches
the road's edge there is a road departure (the coupling's incident).
"""
from __future__ import annotations

import numpy as np

#: the paved width beyond the outer lane's outer marking: the hard shoulder [m] (assumption [E]: 2.5 m, the
#: usual hard shoulder of rural motorways and of the expressway the default network models; SUMO networks
#: carry no shoulders, docs/networks.md)
DEFAULT_SHOULDER_WIDTH_M = 2.5
#: the paved width beyond the median-side lane's marking up to the median barrier [m] (assumption [E]: the
#: default network's 3 m median with its guard rail on the axis, sumo_nets/expressway/make_sources.py)
DEFAULT_MEDIAN_SIDE_WIDTH_M = 1.5


def outline_extents_m(offset_left_m, yaw_rad, length_m, width_m, cg_from_front_m):
    """The lateral positions of the outline's leftmost and rightmost points, from the lane centre.

    Parameters
    ----------
    offset_left_m : float or array
        Lateral offset y of the centre of gravity from the lane centre [m], positive left.
    yaw_rad : float or array
        Yaw angle psi relative to the lane [rad], nose-left positive.
    length_m, width_m : float or array
        The body's length L and width W [m].
    cg_from_front_m : float or array
        The c.g.'s distance x_f behind the front bumper [m].

    Returns
    -------
    left, right : float or ndarray
        The largest and the smallest lateral position over the four corners [m] (positive left).

    Notes
    -----
    .. math::

        y_{left} = y + \\max(x_f \\sin\\psi, x_r \\sin\\psi) + \\frac{W}{2} |\\cos\\psi|, \\quad
        y_{right} = y + \\min(x_f \\sin\\psi, x_r \\sin\\psi) - \\frac{W}{2} |\\cos\\psi|

    with x_r = -(L - x_f): the corners of the module docstring.
    """
    y = np.asarray(offset_left_m, dtype=float)
    psi = np.asarray(yaw_rad, dtype=float)
    xf = np.asarray(cg_from_front_m, dtype=float)
    xr = xf - np.asarray(length_m, dtype=float)
    s = np.sin(psi)
    half = 0.5 * np.asarray(width_m, dtype=float) * np.abs(np.cos(psi))
    front, rear = xf * s, xr * s
    return y + np.maximum(front, rear) + half, y + np.minimum(front, rear) - half


def excursions_beyond_markings_m(left_m, right_m, lane_width_m):
    """The outline's distance beyond the left and the right marking of its lane (> 0: protruding).

    Parameters
    ----------
    left_m, right_m : float or array
        The outline's extents (:func:`outline_extents_m`) [m].
    lane_width_m : float or array
        Lane width w [m]; the markings lie at +-w/2.

    Returns
    -------
    left, right : float or ndarray
        :math:`y_{left} - w/2` and :math:`-y_{right} - w/2` [m].
    """
    half_lane = 0.5 * np.asarray(lane_width_m, dtype=float)
    return np.asarray(left_m) - half_lane, -np.asarray(right_m) - half_lane


def outline_half_width_m(length_m, width_m, yaw_rad):
    """The outline's lateral half-extent when the c.g. lies at mid-length (x_f = L/2).

    The special case of :func:`outline_extents_m` for callers that know no c.g. position; the coupling
    and the studies use the exact corners.

    Parameters
    ----------
    length_m, width_m : float or array
        The body's length and width [m].
    yaw_rad : float or array
        Yaw angle relative to the lane [rad].

    Returns
    -------
    float or ndarray
        :math:`W/2 |\\cos\\psi| + L/2 |\\sin\\psi|` [m].
    """
    left, right = outline_extents_m(0.0, yaw_rad, length_m, width_m, 0.5 * np.asarray(length_m, dtype=float))
    return 0.5 * (left - right)


def marking_excursions_m(offset_left_m, half_width_m, lane_width_m):
    """Excursions beyond the left and right marking of an outline centred on the c.g. (half-extent h).

    The special case of :func:`excursions_beyond_markings_m` with extents y +- h
    (:func:`outline_half_width_m`).

    Parameters
    ----------
    offset_left_m : float or array
        Lateral offset of the c.g. from the lane centre [m], positive left.
    half_width_m : float or array
        The outline's lateral half-extent [m].
    lane_width_m : float or array
        Lane width [m].

    Returns
    -------
    tuple of ndarray
        (left, right) excursions [m].
    """
    y = np.asarray(offset_left_m, dtype=float)
    return excursions_beyond_markings_m(y + half_width_m, y - half_width_m, lane_width_m)


def room_beyond_markings_m(lane_index, lane_count, lane_width_m, lefthand: bool,
                           shoulder_width_m: float = DEFAULT_SHOULDER_WIDTH_M,
                           median_width_m: float = DEFAULT_MEDIAN_SIDE_WIDTH_M):
    """The road width beyond the left and the right marking of each vehicle's lane: the most an excursion
    can be.

    Parameters
    ----------
    lane_index : array_like of int
        SUMO lane index (0: the outer lane, next to the hard shoulder).
    lane_count : array_like of int
        Lanes of the edge.
    lane_width_m : array_like of float
        Width of the edge's lanes [m] (taken equally wide).
    lefthand : bool
        A left-hand network (lane 0 and the shoulder on the left of travel).
    shoulder_width_m, median_width_m : float
        The paved widths beyond the outer lane (hard shoulder) and beyond the median-side lane [m].

    Returns
    -------
    left, right : ndarray
        [m]: lanes beyond x lane width + the shoulder (verge side) or the median strip (other side).
    """
    i = np.asarray(lane_index, dtype=float)
    n = np.asarray(lane_count, dtype=float)
    w = np.asarray(lane_width_m, dtype=float)
    verge = i * w + shoulder_width_m                  # beyond lane i's verge-side marking
    median = (n - 1.0 - i) * w + median_width_m       # beyond its median-side marking
    return (verge, median) if lefthand else (median, verge)
