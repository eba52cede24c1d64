"""The compiled step loop over vehicles, and the checks of its inputs.

The integrators it calls (the exponential step "etd2", the default, and RK4) are ``steppers.py``; each
vehicle's Jacobian is refreshed when its speed changes by more than ``LIN_SPEED_TOL`` or its lateral
velocity by more than ``LIN_VEL_TOL_MPS``.

- :func:`prepare_inputs` checks and derives the inputs of one ``Fleet.advance`` call;
- :func:`advance_kernel` loops over the vehicles: regime switches, the driver's held force sampled
  exactly at its instants (the step is split there), sub-steps, running peaks, lift-off and sideslip.
  Wind is held over each call;
- :func:`advance_call` runs the two as the one compiled entry point of ``Fleet.advance`` (one dispatch
  per call: it dominates small fleets' cost).

References
----------
Maruyama & Yamazaki (2006), Eqs. (6)-(8): the driver's sampled, held force.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .columns import (CP_IST, CP_NPTS, CP_RW, FULL, LIFTED, LOW_SPEED, NOUT, NS, O_AY, O_LTR, O_PKF, O_PKL,
                      O_PKR, O_PKV, O_PKY, O_SLIDE, O_VLTR, P, PHI, R, SIDESLIP, V, WC, X, Y, Z)
from .feedforward import lagged_feedforward, wind_push_rim_force
from .incidents import update_holds
from .fastmath import FASTMATH
from .kernel import preview_deviation, quasi_static, rhs
from .steppers import NL, NPHI, _expo_step, _phi_slot, _rk4_step, linearise_kernel

#: relative speed change that triggers a new linearisation (the Jacobian scales with 1 / u)
LIN_SPEED_TOL = 0.03
#: change of the body's lateral velocity [m/s] since the last linearisation that triggers a new one: the
#: tires' slip angles and the relative wind angle move with it, and the step's error constant grows with
#: the distance of the Jacobian from the true one (measured on the Fig. 12 cases: docs/physics.md, Numerics)
LIN_VEL_TOL_MPS = 0.5


@njit(cache=True, error_model="numpy")
def prepare_inputs(slots, speed, wind, angle, active, cls, cp_all, ratio_v, ratio_len, wind_out,
                   cos_out, sin_out, n_out, speed_store):
    """Checks and derived inputs of one ``Fleet.advance`` call in one compiled pass.

    Slot validity, finite speeds >= 0, finite wind at every point a class uses (points past it are
    zeroed), finite angles; cos / sin of the angles and the inverse steering ratio n by speed (linear in
    the class's table, held constant outside, as ``SteeringSystem.n_at``). The speeds are stored only
    once every input is valid.

    Parameters
    ----------
    slots : ndarray of int64 (n,)
        The fleet's slots.
    speed : ndarray (n,)
        Speeds [m/s].
    wind : ndarray (n, P)
        Wind speeds at the body sample points [m/s].
    angle : ndarray (n,)
        Relative wind angles [rad].
    active : ndarray of bool
        The fleet's occupied slots.
    cls : ndarray of int64
        Class code per slot.
    cp_all : ndarray (classes, NCP)
        The classes' parameter rows.
    ratio_v : ndarray (classes, 2, MAX_RATIO_POINTS)
        Per class: speeds [m/s] and overall steering ratios 1/n of its table.
    ratio_len : ndarray of int64
        Points of each class's ratio table.
    wind_out : ndarray (n, P)
        Receives the wind with the points past each class's own zeroed [m/s].
    cos_out, sin_out : ndarray (n,)
        Receive cos and sin of the angles.
    n_out : ndarray (n,)
        Receives the inverse steering ratio n [-].
    speed_store : ndarray
        The fleet's per-slot speeds [m/s] (written when every input is valid).

    Returns
    -------
    code, row, point : int
        code 0 ok, 1 bad slot, 2 bad speed, 3 bad wind, 4 bad angle; the offending row and point.
    """
    cap = active.shape[0]
    npmax = wind.shape[1]
    for ii in range(slots.shape[0]):
        i = slots[ii]
        if i < 0 or i >= cap or not active[i]:
            return 1, ii, 0
        u = speed[ii]
        if not (u >= 0.0 and u < np.inf):
            return 2, ii, 0
        a = angle[ii]
        if not (abs(a) < np.inf):
            return 4, ii, 0
        c = cls[i]
        npts = int(cp_all[c, CP_NPTS])
        for k in range(npmax):
            w = wind[ii, k]
            if k < npts:
                if not (abs(w) < np.inf):
                    return 3, ii, k
                wind_out[ii, k] = w
            else:
                wind_out[ii, k] = 0.0
        cos_out[ii] = math.cos(a)
        sin_out[ii] = math.sin(a)
        m = ratio_len[c]
        # ratio_v[c, 0] speeds, ratio_v[c, 1] ratios (indexed in place: a row view per vehicle would cost
        # reference counting)
        if u <= ratio_v[c, 0, 0]:
            r = ratio_v[c, 1, 0]
        elif u >= ratio_v[c, 0, m - 1]:
            r = ratio_v[c, 1, m - 1]
        else:
            j = 0
            while u > ratio_v[c, 0, j + 1]:
                j += 1
            r = ratio_v[c, 1, j] + ((u - ratio_v[c, 0, j]) * (ratio_v[c, 1, j + 1] - ratio_v[c, 1, j])
                                    / (ratio_v[c, 0, j + 1] - ratio_v[c, 0, j]))
        n_out[ii] = 1.0 / r
    for ii in range(slots.shape[0]):     # only once every input is valid
        speed_store[slots[ii]] = speed[ii]
    return 0, 0, 0


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def advance_kernel(slots, duration, speed, wind, cos_th, sin_th, n_ratio, state, mem, outs, status,
                   f_hold, t_next, t_veh, freeze_t, holds, cls, cp_all, tp_all, aero_all, pts_all, drv_on,
                   gain, tau, period, t_trim, mu, h_max, method, nit, low_speed_mps,
                   resume_speed_mps, lin_all, lin_ref, phi_all, phi_h_all, phi_next, ff_gain, ff_lag,
                   ff_state):
    """Advance the vehicles ``slots`` by ``duration`` (scalar loop over vehicles, sub-steps inside).

    Driver samples fall exactly on their instants (the step is split there); the held force is
    f = g (eps + z / T_i) with eps the preview deviation (Eqs. 6-8 with the trim integral), plus the
    perception feed-forward's lagged counter-push (``feedforward.wind_push_rim_force`` through
    ``feedforward.lagged_feedforward``: its input is held over the call, so the lag is integrated exactly
    and its mean over the call is held in every evaluation). Incidents
    (docs/glossary.md, Events; ``incidents.py``): the vehicle's load transfer ratio >= 1 or an axle at its
    friction limit, each held for ``incidents.INCIDENT_HOLD_S`` at consecutive sub-step ends, makes the
    vehicle "lifted" or "sideslip" and freezes it there; shorter excursions are simulated through. The
    low-speed regime takes the quasi-static margins instead (the same holds over whole calls). The running
    peaks over the call's sub-step ends (and its start) of the axle load transfer ratio, the vehicle's and
    the friction utilisation go to ``outs``.

    Parameters
    ----------
    slots : ndarray of int64 (n,)
        The fleet's slots to advance.
    duration : float
        Time to advance [s].
    speed : ndarray (n,)
        Speeds [m/s], held over the call.
    wind : ndarray (n, P)
        Wind speeds at each vehicle's sample points [m/s], held over the call.
    cos_th, sin_th : ndarray (n,)
        Cosine and sine of each vehicle's relative wind angle.
    n_ratio : ndarray (n,)
        Inverse overall steering ratio per vehicle [-].
    state, mem, outs : ndarray (slots, NS / NMEM / NOUT)
        The fleet's states, warm starts and outputs (updated).
    status : ndarray of int8
        Regime per slot (``columns.py`` status codes; updated).
    f_hold, t_next, t_veh, freeze_t : ndarray
        Per slot: held driver force [N], time to the next driver sample [s], the vehicle's time [s], the
        time of its incident, when it froze [s] (updated).
    holds : ndarray (slots, 2)
        Per slot: how long the vehicle's load transfer ratio has been >= 1 and an axle at its friction
        limit [s] (``incidents.update_holds``; updated).
    cls : ndarray of int64
        Class code per slot.
    cp_all, tp_all, aero_all, pts_all : ndarray
        The classes' parameter, tire, aerodynamic and sample-point rows.
    drv_on : ndarray of int8
        1 where the slot has a driver.
    gain, tau, period, t_trim : ndarray
        Per slot: driver gain H [N/m], preview time [s], sampling period T [s], trim time constant T_i
        [s] (0: no trim integral).
    mu : ndarray
        Road friction scale per slot [-].
    h_max : float
        Largest sub-step [s] (RK4's fixed step).
    method : int
        0: the exponential step ("etd2"), 1: RK4.
    nit : int
        Iterations of the right-hand side's algebraic loops.
    low_speed_mps, resume_speed_mps : float
        Below the first the low-speed regime applies; back to "full" at or above the second [m/s].
    lin_all, lin_ref, phi_all, phi_h_all, phi_next : ndarray
        Per slot, the exponential step's cache: Jacobian, the speed and the lateral velocity it was taken at
        [m/s] (NaN: none), phi matrices for up to NPHI step lengths (NPHI, slots, 2, NL, NL), their step
        lengths [s] (NaN: empty), next slot to overwrite.
    ff_gain, ff_lag, ff_state : ndarray
        Per slot: the feed-forward's gain k [-], perception lag [s] and lag state [N] (updated).

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (6)-(8).
    """
    last_lag = -1.0
    dec = 1.0
    k1 = np.empty(NS)
    k2 = np.empty(NS)
    sa = np.empty(NS)
    o = np.empty(NOUT)
    gbuf = np.empty(NL)
    for ii in range(slots.shape[0]):
        i = slots[ii]
        st = status[i]
        if st == LIFTED or st == SIDESLIP:
            t_veh[i] += duration
            continue
        c = cls[i]
        cp = cp_all[c]
        tp = tp_all[c]
        aero = aero_all[c]
        pts = pts_all[c]
        s = state[i]
        mem_i = mem[i]      # the row views are made once per vehicle (each costs reference counting)
        hold_i = holds[i]
        u = speed[ii]
        w = wind[ii]
        cth = cos_th[ii]
        sth = sin_th[ii]
        nr = n_ratio[ii]
        drv = drv_on[i] != 0
        # regime: low speed below low_speed_mps, back to full above resume_speed_mps (hysteresis)
        if st == FULL and u < low_speed_mps:
            st = LOW_SPEED
        elif st == LOW_SPEED and u >= resume_speed_mps:
            st = FULL
            s[V] = 0.0
            s[R] = 0.0
            s[P] = 0.0
            s[PHI] = 0.0
            s[WC] = 0.0
            lin_ref[i, 0] = np.nan
        status[i] = st
        if st == LOW_SPEED:
            quasi_static(s, o, u, w, cth, sth, cp, tp, aero, mu[i])
            s[X] += u * duration
            s[V] = 0.0
            s[R] = 0.0
            for j in range(4):
                outs[i, j] = o[j]
            outs[i, O_VLTR] = o[O_VLTR]
            outs[i, O_PKY] = abs(s[Y])
            outs[i, O_PKR] = 0.0
            outs[i, O_PKL] = o[O_LTR]
            outs[i, O_PKV] = o[O_VLTR]
            outs[i, O_PKF] = o[O_SLIDE]
            t_veh[i] += duration
            event = update_holds(hold_i, o[O_VLTR], o[O_SLIDE], duration)
            if event != FULL:
                status[i] = event
                freeze_t[i] = t_veh[i]
            continue
        h_nom = h_max
        f = f_hold[i]
        ti = t_trim[i]
        g = gain[i]
        f_add = 0.0          # the perception feed-forward's mean over the call, added to the held force
        if drv and ff_gain[i] > 0.0:
            fw = ff_gain[i] * wind_push_rim_force(u, w, cth, sth, cp, tp, aero, pts, nr, mu[i])
            lag = ff_lag[i]
            if lag != last_lag:      # one exponential per distinct lag (the shipped drivers share 0.4 s)
                dec = math.exp(-duration / lag)
                last_lag = lag
            ff_state[i], f_add = lagged_feedforward(ff_state[i], fw, lag, duration, dec)
        rim_per_inertia = cp[CP_RW] / (nr * cp[CP_IST])   # d(WC')/d(rim force), Eq. (9)
        if method == 0:
            u_ref = lin_ref[i, 0]
            if not (abs(u - u_ref) <= LIN_SPEED_TOL * u_ref and abs(s[V] - lin_ref[i, 1]) <= LIN_VEL_TOL_MPS):
                linearise_kernel(s, lin_all[i], mem_i, u, f + f_add, nr, drv, w, cth, sth, cp, tp, aero,
                                 pts, mu[i])
                lin_ref[i, 0] = u
                lin_ref[i, 1] = s[V]
                for q in range(NPHI):
                    phi_h_all[i, q] = np.nan
        rhs(s, k1, o, mem_i, nit, u, f + f_add, nr, drv, w, cth, sth, cp, tp, aero, pts, mu[i])
        pk_y = abs(s[Y])
        pk_r = abs(s[R])
        pk_l = o[O_LTR]
        pk_v = o[O_VLTR]
        pk_f = o[O_SLIDE]
        remaining = duration
        while remaining > 1e-12:
            if drv and t_next[i] <= 1e-12:
                eps = preview_deviation(s, u, tau[i])
                f_new = g * (eps + (s[Z] / ti if ti > 0.0 else 0.0))   # (8) with the trim integral
                # the held force enters only the column's equation (9), linearly: F(s) is updated there
                # rather than evaluated again (the outputs do not depend on it)
                k1[WC] += (f_new - f) * rim_per_inertia
                f = f_new
                f_hold[i] = f
                t_next[i] += period[i]
            h_here = h_nom
            hh = h_here if h_here < remaining else remaining
            # do not leave a sliver: split the remainder evenly when it is just above h_nom
            if remaining > h_here and remaining < 2.0 * h_here:
                hh = 0.5 * remaining
            if drv and t_next[i] < hh:
                hh = t_next[i]
            if method == 0:
                q = _phi_slot(phi_h_all, phi_all, phi_next, lin_all, i, hh)
                _expo_step(s, hh, k1, k2, sa, o, mem_i, nit, u, f + f_add, nr, drv, w, cth, sth, cp, tp,
                           aero, pts, mu[i], lin_all, phi_all, i, q, gbuf)
            else:
                _rk4_step(s, hh, k1, k2, sa, o, mem_i, nit, u, f + f_add, nr, drv, w, cth, sth, cp, tp,
                          aero, pts, mu[i])
            remaining -= hh
            t_veh[i] += hh
            pk_y = max(pk_y, abs(s[Y]))
            pk_r = max(pk_r, abs(s[R]))
            pk_l = max(pk_l, o[O_LTR])
            pk_v = max(pk_v, o[O_VLTR])
            pk_f = max(pk_f, o[O_SLIDE])
            if drv:
                t_next[i] -= hh
            event = update_holds(hold_i, o[O_VLTR], o[O_SLIDE], hh)
            if event != FULL:       # an incident: the vehicle leaves the physics, frozen as it is now
                status[i] = event
                freeze_t[i] = t_veh[i]
                t_veh[i] += remaining
                break
        for j in range(4):
            outs[i, j] = o[j]
        outs[i, O_VLTR] = o[O_VLTR]
        outs[i, O_AY] = k1[V] + u * s[R]
        outs[i, O_PKY] = pk_y
        outs[i, O_PKR] = pk_r
        outs[i, O_PKL] = pk_l
        outs[i, O_PKV] = pk_v
        outs[i, O_PKF] = pk_f
        # a sample due exactly at the end of the call is taken at the start of the next one (same state)


@njit(cache=True, error_model="numpy")
def advance_call(slots, duration, speed, wind, angle, active, cls, cp_all, tp_all, aero_all, pts_all, ratio_v,
                 ratio_len, buf_wind, buf_cos, buf_sin, buf_n, speed_store, state, mem, outs, status,
                 f_hold, t_next, t_veh, freeze_t, holds, drv_on, gain, tau, period, t_trim, mu, ff_gain, ff_lag,
                 ff_state, lin_all, lin_ref, phi_all, phi_h_all, phi_next, h_max, method, nit, low_speed_mps,
                 resume_speed_mps):
    """One ``Fleet.advance`` call in one compiled entry: :func:`prepare_inputs`, then (every input valid)
    :func:`advance_kernel`, with the arguments of the two (the per-call work arrays ``buf_*``: the checked
    wind, cos, sin and n ratio).

    Parameters
    ----------
    slots, speed, wind, angle, active, cls, cp_all, ratio_v, ratio_len, speed_store
        As :func:`prepare_inputs`.
    duration : float
        Time to advance [s].
    tp_all, aero_all, pts_all
        The classes' tire, aerodynamic and sample-point rows.
    buf_wind, buf_cos, buf_sin, buf_n : ndarray
        Work arrays of shapes (n, P) and (n,).
    state, mem, outs, status, f_hold, t_next, t_veh, freeze_t, holds, drv_on, gain, tau, period, t_trim, mu
        As :func:`advance_kernel`.
    ff_gain, ff_lag, ff_state : ndarray
        As :func:`advance_kernel`.
    lin_all, lin_ref, phi_all, phi_h_all, phi_next, h_max, method, nit, low_speed_mps, resume_speed_mps
        As :func:`advance_kernel`.

    Returns
    -------
    code, row, point : int
        As :func:`prepare_inputs` (nothing is advanced unless code is 0).
    """
    code, row, point = prepare_inputs(slots, speed, wind, angle, active, cls, cp_all, ratio_v, ratio_len,
                                      buf_wind, buf_cos, buf_sin, buf_n, speed_store)
    if code != 0:
        return code, row, point
    advance_kernel(slots, duration, speed, buf_wind, buf_cos, buf_sin, buf_n, state, mem, outs, status, f_hold,
                   t_next, t_veh, freeze_t, holds, cls, cp_all, tp_all, aero_all, pts_all, drv_on, gain, tau,
                   period, t_trim, mu, h_max, method, nit, low_speed_mps, resume_speed_mps, lin_all, lin_ref,
                   phi_all, phi_h_all, phi_next, ff_gain, ff_lag, ff_state)
    return 0, 0, 0
