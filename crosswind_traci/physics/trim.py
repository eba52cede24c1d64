"""Trimmed straight running in a steady uniform wind: the Newton solve of the kernel's steady state.

A vehicle enters a gust zone trimmed to the local mean wind (docs/glossary.md, "Gust zones"): the steady
counter-steer its driver holds. :func:`trim_kernel` finds that state; the stability analysis linearises
about it.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .columns import CP_NPTS, DC, NMEM, NOUT, NS, P, PHI, PSI, R, V, WC, X, Y, Z
from .feedforward import wind_push_rim_force
from .fastmath import FASTMATH
from .kernel import rhs


@njit(cache=True, fastmath=FASTMATH)
def trim_kernel(slots, speed, wind_speed, cos_th, sin_th, n_ratio, state, mem, f_hold, cls, cp_all,
                tp_all, aero_all, pts_all, gain, t_trim, mu, ok, ff_gain, ff_state):
    """Trim the vehicles ``slots`` for straight running in a steady uniform wind (Newton's method).

    For each slot solve, with a finite-difference Jacobian, for yaw angle psi, column angle dc, roll angle
    phi and the held driver force f such that v' = r' = p' = wc' = 0 with y = 0, r = 0, v = -u tan(psi)
    (no lateral drift). The perception feed-forward (``feedforward.py``) holds its settled share
    k F_w; with the trim integral (t_trim > 0) the rest of the held force is carried by
    z = t_trim (f - k F_w) / gain; without it the driver holds f = gain eps + k F_w with a standing
    deviation, and y is solved for instead of f. A singular Jacobian counts as no convergence.

    Parameters
    ----------
    slots : ndarray of int64 (n,)
        The fleet's slots to trim.
    speed : ndarray (n,)
        Speeds [m/s].
    wind_speed : ndarray (n,)
        The steady wind speed, uniform over the body [m/s].
    cos_th, sin_th : ndarray (n,)
        Cosine and sine of the relative wind angle.
    n_ratio : ndarray (n,)
        Inverse overall steering ratio [-].
    state, mem : ndarray
        The fleet's states and warm starts (written for the slots that converged; X is kept).
    f_hold : ndarray
        The fleet's held driver forces [N] (written for the slots that converged).
    cls : ndarray of int64
        Class code per slot.
    cp_all, tp_all, aero_all, pts_all : ndarray
        The classes' parameter, tire, aerodynamic and sample-point rows.
    gain, t_trim : ndarray
        Per slot: driver gain H [N/m] and trim time constant T_i [s] (0: no trim integral).
    mu : ndarray
        Road friction scale per slot [-].
    ok : ndarray of bool (n,)
        Receives whether each slot's solve converged.
    ff_gain : ndarray
        Per slot: the feed-forward gain k [-] (0: off).
    ff_state : ndarray
        The fleet's feed-forward lag states [N] (written for the slots that converged: k F_w, settled).
    """
    wbuf = np.empty(64)
    for ii in range(slots.shape[0]):
        i = slots[ii]
        c = cls[i]
        cp = cp_all[c]
        tp = tp_all[c]
        aero = aero_all[c]
        pts = pts_all[c]
        u = speed[ii]
        npts = int(cp[CP_NPTS])
        for k in range(npts):
            wbuf[k] = wind_speed[ii]
        use_int = t_trim[i] > 0.0
        fw = 0.0   # the feed-forward's settled share of the counter-steer
        if ff_gain[i] > 0.0:
            fw = ff_gain[i] * wind_push_rim_force(u, wbuf, cos_th[ii], sin_th[ii], cp, tp, aero, pts,
                                                  n_ratio[ii], mu[i])
        x = np.zeros(4)
        s = np.zeros(NS)
        s[X] = state[i, X]
        m_loc = np.zeros(NMEM)
        converged = False
        for it in range(40):
            res = _trim_residual(x, s, u, wbuf, cos_th[ii], sin_th[ii], n_ratio[ii], cp, tp, aero, pts,
                                 mu[i], gain[i], use_int, m_loc, fw)
            err = 0.0
            for j in range(4):
                err = max(err, abs(res[j]))
            if err < 1e-9:
                converged = True
                break
            jac = np.empty((4, 4))
            for j in range(4):
                xp = x.copy()
                step = 1e-7 * max(1.0, abs(x[j]))
                xp[j] += step
                rp = _trim_residual(xp, s, u, wbuf, cos_th[ii], sin_th[ii], n_ratio[ii], cp, tp, aero,
                                    pts, mu[i], gain[i], use_int, m_loc, fw)
                for k in range(4):
                    jac[k, j] = (rp[k] - res[k]) / step
            # a singular (or non-finite) Jacobian means the same as no convergence: no steady state here,
            # reported through ok[ii] = False (the callers' ConfigError), not as a LinAlgError
            singular = False
            try:
                dx = np.linalg.solve(jac, -res)
            except Exception:
                singular = True
                dx = np.zeros(4)
            if singular:
                break
            for j in range(4):
                x[j] += dx[j]
        ok[ii] = converged
        if converged:
            if use_int:
                x[3] -= fw      # the preview loop's share, carried by the trim integral
            _trim_state(x, s, u, gain[i], use_int, t_trim[i])
            for j in range(NS):
                state[i, j] = s[j]
            f_hold[i] = x[3] if use_int else gain[i] * (-s[Y])
            ff_state[i] = fw
            for j in range(NMEM):
                mem[i, j] = m_loc[j]


@njit(cache=True, inline="always", fastmath=FASTMATH)
def _trim_state(x, s, u, gain, use_int, t_trim):
    s[PSI] = x[0]
    s[DC] = x[1]
    s[PHI] = x[2]
    s[V] = -u * math.tan(x[0])
    s[R] = 0.0
    s[P] = 0.0
    s[WC] = 0.0
    if use_int:
        s[Y] = 0.0
        s[Z] = t_trim * x[3] / gain
    else:
        s[Y] = x[3]
        s[Z] = 0.0


@njit(cache=True, fastmath=FASTMATH)
def _trim_residual(x, s, u, wind, cth, sth, nr, cp, tp, aero, pts, mu, gain, use_int, mem, fw):
    _trim_state(x, s, u, gain, use_int, 1.0)
    f = x[3] if use_int else gain * (-s[Y]) + fw
    ds = np.zeros(NS)
    out = np.zeros(NOUT)
    rhs(s, ds, out, mem, 8, u, f, nr, True, wind, cth, sth, cp, tp, aero, pts, mu)
    res = np.empty(4)
    res[0] = ds[V]
    res[1] = ds[R]
    res[2] = ds[P]
    res[3] = ds[WC]
    return res
