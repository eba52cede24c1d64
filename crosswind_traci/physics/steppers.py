"""The integrators of the kernel's right-hand side: the exponential step (ETD2RK) with its Jacobian and
phi matrices, and classical RK4 for fine-step references. The step loop that calls them is
``integrate.advance_kernel``.

- ``_expo_step`` (integrator "etd2", the default): a second-order exponential Runge-Kutta step (ETD2RK)
  with the vehicle's own Jacobian over the nine states Y .. Z (:func:`linearise_kernel`, finite
  differences; the step loop refreshes it when the speed or the lateral velocity has moved, see
  ``integrate.LIN_SPEED_TOL`` and ``integrate.LIN_VEL_TOL_MPS``) and its phi matrices
  (:func:`phi_matrices_full`, cached per vehicle and step length): the linearised dynamics, stiff steering
  pair (C / I ~ 75 1/s) and fast lateral mode included, is integrated exactly, only the nonlinear
  remainder to second order, so one 0.1 s sub-step per coupling step suffices (accuracy: docs/physics.md);
- ``_rk4_step`` (integrator "rk4"): classical RK4 of the same right-hand side.

References
----------
Cox, S.M. & Matthews, P.C. (2002). Exponential time differencing for stiff systems. J. Comput. Phys. 176,
430-455.

Higham, N.J. (2008). Functions of Matrices: Theory and Computation. SIAM, Ch. 10.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .columns import NOUT, NS, X
from .fastmath import FASTMATH
from .kernel import rhs

#: states of the linearised block of the exponential step (Y .. Z; X is advanced by the trapezoid rule)
NL = 9
#: step lengths whose phi matrices each vehicle keeps (the nominal sub-step and the pieces the driver's
#: sampling instants cut from it: with a fixed coupling step and sampling period they repeat)
NPHI = 4
#: phi2's Taylor series: its degree and the largest ||z||_1 it is evaluated at (truncation < 1e-16; a
#: multiple of 5 for the Paterson-Stockmeyer blocks of phi_matrices_full)
PHI_TAYLOR_DEGREE = 20
PHI_TAYLOR_NORM = 2.0


@njit(cache=True, inline="always", fastmath=True, error_model="numpy")
def _mm(a, b, c):
    """c = a @ b for NL x NL matrices (no allocation; each row of c summed in registers over k in order,
    written once: c may not alias a or b)."""
    for i in range(NL):
        c0 = c1 = c2 = c3 = c4 = c5 = c6 = c7 = c8 = 0.0
        for k in range(NL):
            aik = a[i, k]
            c0 += aik * b[k, 0]
            c1 += aik * b[k, 1]
            c2 += aik * b[k, 2]
            c3 += aik * b[k, 3]
            c4 += aik * b[k, 4]
            c5 += aik * b[k, 5]
            c6 += aik * b[k, 6]
            c7 += aik * b[k, 7]
            c8 += aik * b[k, 8]
        c[i, 0] = c0
        c[i, 1] = c1
        c[i, 2] = c2
        c[i, 3] = c3
        c[i, 4] = c4
        c[i, 5] = c5
        c[i, 6] = c6
        c[i, 7] = c7
        c[i, 8] = c8


@njit(cache=True, fastmath=True, error_model="numpy")
def phi_matrices_full(lin, h):
    """The matrix functions h phi1(h L) and h phi2(h L) of the exponential step.

    Parameters
    ----------
    lin : ndarray (NL, NL)
        The Jacobian L [1/s].
    h : float
        Step length [s].

    Returns
    -------
    p1, p2 : ndarray (NL, NL)
        h phi1(h L) and h phi2(h L) [s], with phi1(z) = (e^z - 1) / z, phi2(z) = (e^z - 1 - z) / z^2.

    Notes
    -----
    Diagonal balancing by powers of two (exact: phi(D^-1 L D) = D^-1 phi(L) D), phi2 by its Taylor series
    of degree 20 at ||z||_1 <= 2 (truncation < 2^21 / 23! < 1e-16), evaluated by Paterson-Stockmeyer in
    blocks of five powers (7 matrix products instead of Horner's 20), phi1 = 1 + z phi2,
    e^z = 1 + z phi1, then scaling and squaring with e^(2z) = (e^z)^2, phi1(2z) = phi1(z) (e^z + 1) / 2,
    phi2(2z) = (phi1(z)^2 + 2 phi2(z)) / 4. Works for defective L (lateral offset, yaw angle and trim
    integral form a chain of integrators); a test checks it against scipy.linalg.expm of the augmented
    matrix.

    References
    ----------
    Higham (2008), Ch. 10 and Sec. 4.2 (Paterson-Stockmeyer).
    """
    z = np.empty((NL, NL))
    for i in range(NL):
        for j in range(NL):
            z[i, j] = lin[i, j] * h
    d = np.ones(NL)
    for _sweep in range(4):
        for j in range(NL):
            c = 0.0
            r = 0.0
            for i in range(NL):
                if i != j:
                    c += abs(z[i, j])
                    r += abs(z[j, i])
            if c > 0.0 and r > 0.0:
                f = 2.0 ** round(0.5 * math.log2(r / c))
                if f != 1.0:
                    d[j] *= f
                    for i in range(NL):
                        z[i, j] *= f
                        z[j, i] /= f
    nrm = 0.0
    for j in range(NL):
        col = 0.0
        for i in range(NL):
            col += abs(z[i, j])
        nrm = max(nrm, col)
    sq = 0
    while nrm > PHI_TAYLOR_NORM:
        nrm *= 0.5
        sq += 1
    scale = 0.5 ** sq
    for i in range(NL):
        for j in range(NL):
            z[i, j] *= scale
    # phi2 = sum_j c_j z^j, c_j = 1 / (j + 2)!, j = 0 .. 20, as sum_k B_k (z^5)^k with
    # B_k = sum_r c_(5k+r) z^r (r = 0 .. 4; B_4 = c_20), Horner in z^5 over the blocks
    coef = np.empty(PHI_TAYLOR_DEGREE + 1)
    fct = 1.0
    for j in range(PHI_TAYLOR_DEGREE + 1):
        fct *= (j + 2) if j > 0 else 2.0
        coef[j] = 1.0 / fct
    pw = np.empty((6, NL, NL))     # z^0 .. z^5
    for a in range(NL):
        for b in range(NL):
            pw[0, a, b] = 0.0
            pw[1, a, b] = z[a, b]
        pw[0, a, a] = 1.0
    _mm(pw[1], pw[1], pw[2])
    _mm(pw[2], pw[1], pw[3])
    _mm(pw[2], pw[2], pw[4])
    _mm(pw[4], pw[1], pw[5])
    f2 = np.empty((NL, NL))
    tmp = np.empty((NL, NL))
    top = PHI_TAYLOR_DEGREE // 5
    for a in range(NL):
        for b in range(NL):
            f2[a, b] = coef[5 * top] * pw[5, a, b]
    for k in range(top - 1, -1, -1):
        if k < top - 1:
            _mm(f2, pw[5], tmp)
            for a in range(NL):
                for b in range(NL):
                    f2[a, b] = tmp[a, b]
        for a in range(NL):
            for b in range(NL):
                acc = f2[a, b]
                for r in range(5):
                    acc += coef[5 * k + r] * pw[r, a, b]
                f2[a, b] = acc
    f1 = np.empty((NL, NL))
    e = np.empty((NL, NL))
    _mm(z, f2, f1)
    for a in range(NL):
        f1[a, a] += 1.0
    _mm(z, f1, e)
    for a in range(NL):
        e[a, a] += 1.0
    for _ in range(sq):
        _mm(f1, f1, tmp)
        for a in range(NL):
            for b in range(NL):
                f2[a, b] = 0.25 * tmp[a, b] + 0.5 * f2[a, b]
        for a in range(NL):
            e[a, a] += 1.0
        _mm(f1, e, tmp)
        for a in range(NL):
            e[a, a] -= 1.0
        for a in range(NL):
            for b in range(NL):
                f1[a, b] = 0.5 * tmp[a, b]
        _mm(e, e, tmp)
        for a in range(NL):
            for b in range(NL):
                e[a, b] = tmp[a, b]
    p1 = np.empty((NL, NL))
    p2 = np.empty((NL, NL))
    for a in range(NL):
        for b in range(NL):
            w = h * d[a] / d[b]
            p1[a, b] = w * f1[a, b]
            p2[a, b] = w * f2[a, b]
    return p1, p2


@njit(cache=True, error_model="numpy")
def linearise_kernel(s, lin, mem, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu):
    """Jacobian of the right-hand side over the states Y .. Z by central differences, into ``lin``.

    Steps 1e-7 max(1, |s_j|) (the Jacobian is only the exponential step's linear operator: any estimate
    keeps the step second order), the algebraic steering-compliance loop converged (4 iterations). Central
    differences keep the mirror symmetry exact: the right-hand side is odd under the mirror (docs/glossary.md),
    so the Jacobians of a state and of its mirror image are the same to the last bit.

    Parameters
    ----------
    s : ndarray (NS,)
        The state to linearise about.
    lin : ndarray (NL, NL)
        Receives the Jacobian [1/s].
    mem : ndarray (NMEM,)
        The vehicle's warm start (copied, not changed).
    u : float
        Speed [m/s].
    f_drv : float
        Held driver force [N].
    n_ratio : float
        Inverse overall steering ratio [-].
    drv : bool
        Whether the steering column moves.
    wind : ndarray
        Wind speeds at the body sample points [m/s].
    cth, sth : float
        Cosine and sine of the relative wind angle.
    cp, tp, aero, pts : ndarray
        The class's parameter, tire, aerodynamic and sample-point rows.
    mu : float
        Road friction scale [-].
    """
    sp = s.copy()
    dm = np.empty(NS)
    dp = np.empty(NS)
    o = np.empty(NOUT)
    for j in range(NL):
        step = 1e-7 * max(1.0, abs(s[j]))
        sp[j] = s[j] + step
        rhs(sp, dp, o, mem.copy(), 2, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
        sp[j] = s[j] - step
        rhs(sp, dm, o, mem.copy(), 2, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
        sp[j] = s[j]
        for i in range(NL):
            lin[i, j] = (dp[i] - dm[i]) / (2.0 * step)


@njit(cache=True, error_model="numpy")
def _phi_slot(phi_h_all, phi_all, phi_next, lin_all, i, h):
    """Index q of vehicle i's cached (h phi1, h phi2) pair ``phi_all[q, i]`` for step ``h`` (computed into
    the next cache slot if absent; the fleet's arrays and the slot are passed, not row views, which would
    cost reference counting at every sub-step)."""
    for q in range(NPHI):
        if abs(phi_h_all[i, q] - h) <= 1e-9 * h:
            return q
    q = phi_next[i]
    phi_next[i] = (q + 1) % NPHI
    p1, p2 = phi_matrices_full(lin_all[i], h)
    phi_all[q, i, 0] = p1
    phi_all[q, i, 1] = p2
    phi_h_all[i, q] = h
    return q


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _expo_step(s, h, k1, k2, sa, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero,
               pts, mu, lin_all, phi_all, i, q, g):
    """One second-order exponential Runge-Kutta step (ETD2RK, Cox & Matthews 2002, Eqs. 20-22) of
    s' = L s + N(s) with L the vehicle's Jacobian over Y .. Z (``lin_all[i]``, refreshed when the speed
    changes) and N = F - L s the remainder, which also carries the held driver force and wind:
    a = s + h phi1(hL) F(s), s_new = a + h phi2(hL) (F(a) - F(s) - L (a - s)); X by the trapezoid rule.
    ``phi_all[q, i]`` holds (h phi1(hL), h phi2(hL)) for this h. Exact for the linear part whatever its
    stiffness (steering pair, fast lateral mode at low speed), second order whatever the Jacobian
    estimate. On entry k1 = F(s); on exit k1 = F(s_new)."""
    for a in range(NL):
        acc = 0.0
        for b in range(NL):
            acc += phi_all[q, i, 0, a, b] * k1[b]
        sa[a] = s[a] + acc
    sa[X] = s[X] + h * k1[X]
    rhs(sa, k2, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
    for b in range(NL):
        sa[b] -= s[b]
    for a in range(NL):
        acc = 0.0
        for b in range(NL):
            acc += lin_all[i, a, b] * sa[b]
        g[a] = k2[a] - k1[a] - acc
    for b in range(NL):
        sa[b] += s[b]
    s[X] = s[X] + 0.5 * h * (k1[X] + k2[X])
    for a in range(NL):
        acc = 0.0
        for b in range(NL):
            acc += phi_all[q, i, 1, a, b] * g[b]
        s[a] = sa[a] + acc
    rhs(s, k1, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def _rk4_step(s, h, k1, k2, sa, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero,
              pts, mu):
    """Classical RK4 of the same right-hand side (reference solutions at fine steps)."""
    acc = np.empty(NS)   # RK4 is the reference integrator: clarity over speed
    for j in range(NS):
        acc[j] = k1[j]
        sa[j] = s[j] + 0.5 * h * k1[j]
    rhs(sa, k2, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
    for j in range(NS):
        acc[j] += 2.0 * k2[j]
        sa[j] = s[j] + 0.5 * h * k2[j]
    rhs(sa, k2, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
    for j in range(NS):
        acc[j] += 2.0 * k2[j]
        sa[j] = s[j] + h * k2[j]
    rhs(sa, k2, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
    for j in range(NS):
        s[j] = s[j] + h / 6.0 * (acc[j] + k2[j])
    rhs(s, k1, out, mem, nit, u, f_drv, n_ratio, drv, wind, cth, sth, cp, tp, aero, pts, mu)
