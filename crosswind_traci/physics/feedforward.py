"""The driver's perception feed-forward: the rim force that counters the wind's own push, and its lag.

A driver in a crosswind steers in three phases (Tsuchiya et al. 1976): (1) a lag of steering, (2) an
"instinctive" counter-steer learnt by experience, (3) corrective tracking. Yoshimoto's preview (seed paper
Eqs. 6-8, ``integrate.advance_kernel``) is phase (3). Phases (1)-(2) are a feed-forward of the felt push
of the wind (Wakasugi et al., AVEC'98, the "wind reaction model": the steering responds to the wind and to
the desired future course deviation), through a first-order perception lag:

    f_ff' = (k F_w - f_ff) / tau_p

with k the driver's ``feedforward_gain``, tau_p its ``perception_lag_s`` and F_w
(:func:`wind_push_rim_force`) the rim force that, held, balances the wind's side force and yaw moment.
F_w depends on the wind and the speed only (not on the vehicle's motion), so the feed-forward is an
exogenous input of the driver-vehicle loop: it does not change the loop's gain margins
(``stability.py``). The step loop (``integrate.advance_kernel``) advances the lag over each call with
:func:`lagged_feedforward` and adds f_ff's mean over the call to the held preview force.

References
----------
Tsuchiya, K., Harada, H. & Watari, A. (1976). FISITA 1976 (abstract): three phases of the driver's
crosswind response. Wakasugi, T., Soma, H. & Hiramatsu, K. (1998). AVEC'98 (abstract): the wind
reaction model. Both in docs/references.md, "Drivers".
"""
from __future__ import annotations

from numba import njit

from .columns import CP_LF, CP_LR, CP_M, CP_RW, CP_TC, TP_DZ1, TP_DZ2, TP_FZ0, TP_R0
from .aero_loads import aero_loads
from .fastmath import FASTMATH
from .kernel import GRAVITY


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def wind_push_rim_force(u, wind, cos_th, sin_th, cp, tp, aero, pts, n_ratio, mu):
    """The steady rim force that holds the wind's own aerodynamic side force and yaw moment.

    Parameters
    ----------
    u : float
        Speed [m/s].
    wind : ndarray (>= npts,)
        Wind speeds at the class's body sample points [m/s].
    cos_th, sin_th : float
        Cosine and sine of the relative wind angle (docs/glossary.md).
    cp, tp, aero, pts : ndarray
        The class's parameter, tire, aerodynamic and sample-point rows (``columns.class_parameter_rows``).
    n_ratio : float
        Inverse overall steering ratio n [-].
    mu : float
        Road friction scale [-] (the trail at zero slip does not depend on it).

    Returns
    -------
    float
        F_w [N at the steering-wheel rim, positive left]: the push of the wind, evaluated with the vehicle
        at y = psi = v = 0 (not of the vehicle's own motion).

    Notes
    -----
    The side force Y and yaw moment N of Eqs. (4)-(5) at the body sample points (``aero_loads.aero_loads``); held
    without yawing they need a front-axle force Fyf = -(Y l_r + N) / (l_f + l_r). In the force-control
    reading of Eq. (9) (wc' = 0) a steady rim force f holds Fyf = f r / (n (t_p + t_c)), so
    F_w = (t_p + t_c) Fyf n / r, with t_p the pneumatic trail at zero slip and static load and t_c the
    caster trail. It equals the trim solver's total held force within 0.2-10 % for every class at 80-120
    km/h in 10-20 m/s (the rest is the crab angle's effect; docs/validation.md).

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (4), (5), (9).
    """
    # the loads with the vehicle at y = psi = v = 0 (the wind's push, not the vehicle's own motion)
    fy_a, n_a, _mx, _lift = aero_loads(u, 0.0, 1.0, 0.0, wind, cos_th, sin_th, cp, aero, pts)
    lf = cp[CP_LF]
    lr = cp[CP_LR]
    wb = lf + lr
    fz_w = 0.5 * cp[CP_M] * GRAVITY * lr / wb
    # the pneumatic trail at zero slip (Pacejka 2012, Eq. 4.E41 with alpha = 0: D_t)
    trail = fz_w * tp[TP_R0] / tp[TP_FZ0] * (tp[TP_DZ1] + tp[TP_DZ2] * (fz_w / tp[TP_FZ0] - 1.0))
    fyf = -(fy_a * lr + n_a) / wb
    return (trail + cp[CP_TC]) * fyf * n_ratio / cp[CP_RW]     # (9) at wc' = 0


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def lagged_feedforward(state, target, lag, duration, decay):
    """The perception lag over one call with its input held: the new lag state and its mean over the call.

    Parameters
    ----------
    state : float
        The lag state f_ff at the start of the call [N].
    target : float
        The held input k F_w [N].
    lag : float
        Perception lag tau_p [s] (> 0).
    duration : float
        The call's length [s] (>= 0).
    decay : float
        exp(-duration / lag) [-].

    Returns
    -------
    new_state, mean : float
        f_ff at the end of the call and its mean over the call [N] (the force the step loop holds).

    Notes
    -----
    Exact solution of f_ff' = (target - f_ff) / tau_p: f_ff(t) = target + (f_ff(0) - target) e^(-t / tau_p);
    its mean over [0, d] is target + (f_ff(0) - target) tau_p (1 - e^(-d / tau_p)) / d.
    """
    x0 = state - target
    mean = target + x0 * (lag / duration * (1.0 - decay) if duration > 0.0 else 1.0)
    return target + x0 * decay, mean
