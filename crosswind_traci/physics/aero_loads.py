"""The aerodynamic loads on a vehicle from the wind at its body sample points (Eqs. 4-5 of the seed paper,
generalised): one compiled function, inlined into the right-hand side (``kernel.rhs``) and the driver's
feed-forward (``feedforward.wind_push_rim_force``).

References
----------
Maruyama, Y. & Yamazaki, F. (2006). J. Wind Eng. Ind. Aerodyn. 94, 191-201, Eqs. (4)-(5).
"""
from __future__ import annotations

import math

from numba import njit

from .columns import CP_LL, CP_LN, CP_NPTS, CP_RHO, CP_S
from .fastmath import FASTMATH, _abs_angle


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def aero_loads(u, v, cpsi, spsi, wind, cos_th, sin_th, cp, aero, pts):
    """The aerodynamic loads on one vehicle: Eqs. (4)-(5) generalised to side force, yaw moment, rolling
    moment and lift from the class's curves over the relative yaw angle, at the body sample points with
    weights 1 / P, plus the moment of each point's side force about the body centre.

    Parameters
    ----------
    u, v : float
        Speed and body lateral velocity [m/s].
    cpsi, spsi : float
        Cosine and sine of the yaw angle to the lane.
    wind : ndarray (>= npts,)
        Wind speeds at the class's body sample points [m/s].
    cos_th, sin_th : float
        Cosine and sine of the relative wind angle (docs/glossary.md).
    cp, aero, pts : ndarray
        The class's parameter row, Cy / Cn / Cl / CL on the uniform 0-180 deg grid, and the sample points'
        forward offsets from the body centre [m].

    Returns
    -------
    fy_a, n_a, mx_a, lift : float
        Side force [N, body y], yaw moment [N m], rolling moment [N m] and lift [N].

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (4)-(5).
    """
    rho_s = 0.5 * cp[CP_RHO] * cp[CP_S]
    ln = cp[CP_LN]
    ll = cp[CP_LL]
    npts = int(cp[CP_NPTS])
    fy_a = 0.0
    n_a = 0.0
    mx_a = 0.0
    lift = 0.0
    ngrid = aero.shape[0]
    inv_step = (ngrid - 1) / math.pi
    for k in range(npts):
        w = wind[k]
        wx = w * cos_th
        wy = -w * sin_th
        # relative air velocity in body axes: wind (rotated by -psi) minus vehicle velocity
        ax = wx * cpsi + wy * spsi - u
        ay = -wx * spsi + wy * cpsi - v
        v2 = ax * ax + ay * ay
        if v2 <= 0.0:
            continue
        # beta = atan2(-ay, -ax) > 0: the air comes from the left; only |beta| and its sign are needed
        yq = -ay
        if yq > 0.0:
            sgn = 1.0
        elif yq < 0.0:
            sgn = -1.0
        else:   # the sign atan2 gives on the axis: +-pi for a tail wind (signed zero), 0 head-on
            sgn = math.copysign(1.0, yq) if ax > 0.0 else 0.0
        pos = _abs_angle(yq, -ax) * inv_step
        i0 = int(pos)
        if i0 >= ngrid - 1:
            i0 = ngrid - 2
        fr = pos - i0
        # aero is (grid, 4): the four coefficients of a grid angle share a cache line
        cy = aero[i0, 0] + fr * (aero[i0 + 1, 0] - aero[i0, 0])
        cn = aero[i0, 1] + fr * (aero[i0 + 1, 1] - aero[i0, 1])
        cl = aero[i0, 2] + fr * (aero[i0 + 1, 2] - aero[i0, 2])
        cz = aero[i0, 3] + fr * (aero[i0 + 1, 3] - aero[i0, 3])
        q = rho_s * v2
        fp = -sgn * q * cy                   # (4) leeward side force, body y
        fy_a += fp
        n_a += -sgn * q * ln * cn + pts[k] * fp     # (5) plus the point's side force about the body centre
        mx_a += sgn * q * ll * cl
        lift += q * cz
    inv_n = 1.0 / npts
    fy_a *= inv_n
    n_a *= inv_n
    mx_a *= inv_n
    lift *= inv_n
    return fy_a, n_a, mx_a, lift
