"""The compiled kernels' floating-point flags and the polynomial angle functions they share.

- :data:`FASTMATH`: LLVM's fast-math flags of the compiled physics (inf / nan semantics kept);
- :func:`_abs_angle` and :func:`_atan`: |atan2| and atan by one odd polynomial (fitted here on Chebyshev
  nodes), used by the aerodynamics (the relative yaw angle) and by the tires (slip angles, Magic Formula).
"""
from __future__ import annotations

import math

from numba import njit

#: LLVM fast-math flags that keep inf/nan semantics (no 'nnan', 'ninf'): contraction, reciprocal,
#: reassociation, approximate library functions
FASTMATH = {"contract", "arcp", "nsz", "reassoc", "afn"}


#: odd polynomial atan(t) = t P(t^2) on [0, 1], weighted least squares on Chebyshev nodes (fitted here);
#: max |error| 3.4e-10 rad, i.e. 4e-8 of the aerodynamic tables' 0.5 deg grid step (negligible next to
#: their linear interpolation), and exactly odd, so mirror symmetry and atan(0) = 0 hold exactly
_ATAN_P = (0.9999999996672377, -0.33333324718654317, 0.1999963059013775, -0.1427949292395651,
           0.11056673502451608, -0.08806900599896064, 0.06734617862489041, -0.04461830192503212,
           0.022496366971308815, -0.007303994930137185, 0.0011120568210380775)


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _abs_angle(yy, xx):
    """|atan2(yy, xx)| in [0, pi] without a library call (one division and a degree-21 polynomial)."""
    ay = abs(yy)
    ax = abs(xx)
    if ay <= ax:
        t = ay / ax
    else:
        t = ax / ay
    t2 = t * t
    p = _ATAN_P[10]
    p = p * t2 + _ATAN_P[9]
    p = p * t2 + _ATAN_P[8]
    p = p * t2 + _ATAN_P[7]
    p = p * t2 + _ATAN_P[6]
    p = p * t2 + _ATAN_P[5]
    p = p * t2 + _ATAN_P[4]
    p = p * t2 + _ATAN_P[3]
    p = p * t2 + _ATAN_P[2]
    p = p * t2 + _ATAN_P[1]
    p = p * t2 + _ATAN_P[0]
    a = t * p
    if ay > ax:
        a = 0.5 * math.pi - a
    if xx < 0.0:
        a = math.pi - a
    return a


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _atan(x):
    """atan(x) by :func:`_abs_angle`'s polynomial (max |error| 3.4e-10 rad; exactly odd)."""
    return math.copysign(_abs_angle(x, 1.0), x)
