"""The events of the physics core as docs/glossary.md ("Events") defines them: the levels, the hold time
and the hold timers that turn a wheel lift or a friction saturation into an incident.

- **LTR warning**: an axle's load transfer ratio >= :data:`LTR_WARNING_LEVEL` (0.9);
- **wheel lift** (a warning): an axle's load transfer ratio reaches :data:`WHEEL_LIFT_LTR` (1: the wheels
  of one side of that axle carry no load);
- **sideslip warning**: an axle's lateral force at its friction limit (friction utilisation >=
  :data:`SLIDE_FRACTION`) for less than :data:`INCIDENT_HOLD_S`;
- **lift-off** (an incident): the vehicle's load transfer ratio (all axles together) >= 1 held for
  :data:`INCIDENT_HOLD_S`;
- **sideslip** (an incident): an axle at its friction limit held for :data:`INCIDENT_HOLD_S`.

The physics core keeps simulating a vehicle through shorter excursions (while a side's wheels carry no
load they give no force: ``kernel.rhs``) and takes it out of the physics (status ``LIFTED`` or
``SIDESLIP``, state frozen) only at an incident. The warnings are the coupling's to count, from what
``Fleet`` exposes after each call (docs/physics.md, "What the coupling reads").

References
----------
Baker, C.J. (1986, 1991): the overturning and sideslip accident types. EN 14067-6: the wheel-unloading
criterion dQ / Q0 <= 0.9. RWDI project page: vehicles ride on one side for up to ~0.5 s while the driver
steers back (docs/references.md, "Rollover and accident types").
"""
from __future__ import annotations

from numba import njit

from .columns import FULL, LIFTED, SIDESLIP

#: an axle's load transfer ratio at or above this is an LTR warning [-] (EN 14067-6's wheel-unloading
#: level, docs/references.md)
LTR_WARNING_LEVEL = 0.9
#: an axle's load transfer ratio at which the wheels of one side carry no load: a wheel lift [-]
WHEEL_LIFT_LTR = 1.0
#: an axle force >= 98 % of its friction limit counts as at the limit (assumption: near its peak the tire
#: force saturates, so the last 2 % take a large extra slip angle that a held-speed model without combined
#: slip does not resolve; the level sits just below the peak so that a vehicle driven into saturation is
#: caught rather than drifting along the flat top of the curve)
SLIDE_FRACTION = 0.98
#: how long the vehicle's load transfer ratio must stay >= 1 (lift-off) or an axle at its friction limit
#: (sideslip) to be an incident [s]: vehicles ride on one side for up to ~0.5 s while the driver steers
#: back (RWDI, docs/references.md, "Rollover and accident types"), so a shorter excursion is a warning
INCIDENT_HOLD_S = 0.5
#: tolerance on the hold's sum of sub-step lengths [s] (five 0.1 s steps are a 0.5 s hold)
_HOLD_EPS_S = 1e-9


@njit(cache=True, inline="always", error_model="numpy")
def update_holds(holds, vehicle_ltr, friction_use, dt):
    """Advance one vehicle's two hold timers by a sub-step and name the incident they complete, if any.

    Parameters
    ----------
    holds : ndarray (2,)
        The vehicle's timers [s]: how long its load transfer ratio has been >= 1, and how long an axle has
        been at its friction limit, each up to the previous sub-step's end (updated in place: + dt while
        the condition holds at this sub-step's end, else 0).
    vehicle_ltr : float
        The vehicle's load transfer ratio at the sub-step's end [-].
    friction_use : float
        The axles' largest friction utilisation at the sub-step's end [-].
    dt : float
        The sub-step's length [s].

    Returns
    -------
    int
        ``columns.FULL`` (no incident), ``columns.LIFTED`` (lift-off) or ``columns.SIDESLIP``; when both
        holds complete in the same sub-step, the one held longer (the earlier onset) names it.

    Notes
    -----
    The conditions are checked at sub-step ends (0.1 s by default, ``Fleet(substep_s=)`` for finer timing),
    so a hold is counted to the sub-step: a condition seen at k consecutive ends has held k dt.
    """
    if vehicle_ltr >= WHEEL_LIFT_LTR:
        holds[0] += dt
    else:
        holds[0] = 0.0
    if friction_use >= SLIDE_FRACTION:
        holds[1] += dt
    else:
        holds[1] = 0.0
    lift = holds[0] >= INCIDENT_HOLD_S - _HOLD_EPS_S
    slide = holds[1] >= INCIDENT_HOLD_S - _HOLD_EPS_S
    if lift and slide:
        return LIFTED if holds[0] >= holds[1] else SIDESLIP
    if lift:
        return LIFTED
    if slide:
        return SIDESLIP
    return FULL
