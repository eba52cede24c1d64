"""The compiled vehicle-driver model: Magic Formula tires, the right-hand side, the driver's preview and
the quasi-static low-speed margins (numba, one vehicle per call; the aerodynamic loads in
``aero_loads.py``, integrators in ``steppers.py`` and ``integrate.py``).

Model (Maruyama & Yamazaki 2006, "the seed paper"; signs per docs/glossary.md, ISO 8855 body axes x
forward, y left, z up; yaw and roll positive by the right-hand rule, i.e. nose left and top to the right):

- planar lateral / yaw motion at held speed u, four wheels, front steer: Eqs. (2)-(3); Eq. (1) is
  replaced by the held speed (the driver holds it; drive forces are equal left/right and do not yaw);
- a roll degree of freedom of the whole mass about a roll axis at ``roll_axis_height_m``; lateral load
  transfer per axle = (roll-spring + roll-damper moment of the axle + axle lateral force x roll-axis
  height) / track; ``load_transfer_ratio`` = max over axles |FzL - FzR| / (FzL + FzR) (docs/glossary.md);
- Magic Formula lateral force and pneumatic trail per wheel, load dependent, friction scaled by ``mu``
  (Pacejka 2012, Eqs. 4.E19-4.E44, pure side slip);
- aerodynamics: Eqs. (4)-(5) generalised to side force, yaw moment, rolling moment and lift from curves
  over the relative yaw angle, sampled at P points along the body with weights 1/P, plus the moment of
  each point's side force about the body centre (offsets summing to zero), so that uniform wind gives
  exactly Eqs. (4)-(5) and a gust front builds the load up as it passes;
- steering: Eq. (9) in its force-control reading (docs/references.md, "The seed paper") at road-wheel
  level, I dc'' + C dc' = f r / n + SAT with dc = n A the column's road-wheel angle, and Eq. (10)
  delta_t = dc + SAT / Kst (the compliance loop is solved by fixed-point iteration: C_f t / Kst ~ 0.05);
- driver: Yoshimoto's preview (Eqs. 6-7, closed form of the integrals at constant yaw rate), deviation from
  the lane centre, force f = H (eps + z / T_i) sampled and held every T (Eq. 8 plus the slow trim integral
  z' = -y), applied by the step loop (``integrate.advance_kernel``), not inside the right-hand side.

State per vehicle (columns of ``state``, ``columns.py``): Y lateral offset of the c.g. [m], PSI yaw angle
to the lane [rad], V body lateral velocity [m/s], R yaw rate [rad/s], PHI roll angle [rad], P roll rate
[rad/s], DC column road-wheel angle n A [rad], WC its rate [rad/s], Z trim integral [m s], X front bumper
position along the lane [m].

Assumptions: the whole mass rolls (no unsprung mass), the roll acceleration's reaction on the lateral
equation is neglected, lift acts at the c.g. (no pitch), x is advanced with the c.g.'s lane velocity,
drive forces are equal left and right (speed held), tire relaxation length is not modelled.

References
----------
Maruyama, Y. & Yamazaki, F. (2006). Driving simulator experiment on the moving stability of an automobile
under strong crosswind. J. Wind Eng. Ind. Aerodyn. 94, 191-201.

Pacejka, H.B. (2012). Tire and Vehicle Dynamics, 3rd ed. Butterworth-Heinemann, Sec. 4.3.2.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .aero_loads import aero_loads
from .columns import (CP_CF, CP_CR, CP_CST, CP_D, CP_H, CP_HRA, CP_IST, CP_IXX, CP_IZ, CP_KF, CP_KR, CP_KST,
                      CP_LF, CP_LR, CP_M, CP_RW, CP_TC, DC, M_FEXT, M_FYF, M_FYR, M_NEXT, M_SAT, NMEM, NOUT, NS,
                      O_AY, O_CF, O_CR, O_DT, O_KSAT, O_LTR, O_SLIDE, O_VLTR, P, PHI, PSI, R, TP_BZ1, TP_BZ2,
                      TP_CY1, TP_CZ1, TP_DY1, TP_DY2, TP_DZ1, TP_DZ2, TP_EY1, TP_EY2, TP_EZ1, TP_FZ0, TP_KY1, TP_KY2,
                      TP_R0, V, WC, X, Y, Z)
from .fastmath import FASTMATH, _atan

GRAVITY = 9.80665

@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _mf_lateral(alpha, fz, tp, mu):
    """The Magic Formula's lateral force and its intermediate terms: (Fy [N], peak D [N], cornering
    stiffness K [N/rad], B, E, B alpha, the inner argument x, the sine's argument C atan(x); past the
    force's peak, |C atan(x)| > pi / 2: the tire slides). The one place the force is written; :func:`_mf`
    and :func:`_mf_force` build on it.

    Pacejka (2012) Eqs. (4.E19)-(4.E30), pure side slip, no shifts or camber. sin(2 atan x) is written
    as 2x / (1 + x^2). Call only with fz > 0."""
    fz0 = tp[TP_FZ0]
    dfz = fz / fz0 - 1.0
    c = tp[TP_CY1]
    d = abs(tp[TP_DY1] + tp[TP_DY2] * dfz) * mu * fz
    xk = fz / (tp[TP_KY2] * fz0)
    k = tp[TP_KY1] * fz0 * 2.0 * xk / (1.0 + xk * xk)
    b = k / (c * d)
    e = tp[TP_EY1] + tp[TP_EY2] * dfz
    if e > 1.0:
        e = 1.0
    ba = b * alpha
    xx = ba - e * (ba - _atan(ba))
    cat = c * _atan(xx)
    return d * math.sin(cat), d, k, b, e, ba, xx, cat


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _mf(alpha, fz, tp, mu):
    """Magic Formula lateral force Fy [N] (positive for positive slip), pneumatic trail t [m], peak force
    D [N], cornering stiffness K [N/rad] and the local slope dFy/dalpha [N/rad].

    Force: :func:`_mf_lateral`; trail: Pacejka (2012) Eqs. (4.E31)-(4.E44), pure side slip."""
    if fz <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    fy, d, k, b, e, ba, xx, cat = _mf_lateral(alpha, fz, tp, mu)
    c = tp[TP_CY1]
    # local slope dFy/dalpha (for the Newton correction of the steering-compliance loop; < 0 past the peak)
    slope = d * math.cos(cat) * c * b * (1.0 - e + e / (1.0 + ba * ba)) / (1.0 + xx * xx)
    fz0 = tp[TP_FZ0]
    dfz = fz / fz0 - 1.0
    bt = tp[TP_BZ1] + tp[TP_BZ2] * dfz
    dt = fz * tp[TP_R0] / fz0 * (tp[TP_DZ1] + tp[TP_DZ2] * dfz)
    bta = bt * alpha
    trail = (dt * math.cos(tp[TP_CZ1] * _atan(bta - tp[TP_EZ1] * (bta - _atan(bta))))
             * math.cos(alpha))
    return fy, trail, d, k, slope


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _mf_force(alpha, fz, tp, mu):
    """The lateral force Fy [N], peak force D [N], cornering stiffness K [N/rad] and whether the slip is
    past the force's peak (the rear wheels need neither trail nor slope)."""
    if fz <= 0.0:
        return 0.0, 0.0, 0.0, False
    fy, d, k, _b, _e, _ba, _xx, cat = _mf_lateral(alpha, fz, tp, mu)
    return fy, d, k, abs(cat) > 0.5 * math.pi


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def _side_loads(dff, dfr, fz_f, fz_r):
    """The axles' wheel-load differences FzL - FzR [N] with no wheel load below 0: an axle's demand beyond
    +-Fz_axle (that side's wheels lifted) goes to the other axle (a torsionally stiff frame: the total load
    transfer is the roll equilibrium's), each then within +-Fz of its own axle."""
    if fz_f > 0.0 and fz_r > 0.0:
        if dff > fz_f or dff < -fz_f:
            lim = fz_f if dff > 0.0 else -fz_f
            dfr += dff - lim
            dff = lim
        elif dfr > fz_r or dfr < -fz_r:
            lim = fz_r if dfr > 0.0 else -fz_r
            dff += dfr - lim
            dfr = lim
    if fz_f <= 0.0:
        dff = 0.0
    elif dff > fz_f:
        dff = fz_f
    elif dff < -fz_f:
        dff = -fz_f
    if fz_r <= 0.0:
        dfr = 0.0
    elif dfr > fz_r:
        dfr = fz_r
    elif dfr < -fz_r:
        dfr = -fz_r
    return dff, dfr


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs(s, ds, out, mem, nit, u, f_drv, n_ratio, driver_on, wind, cos_th, sin_th, cp, tp, aero, pts,
        mu):
    """Time derivatives of one vehicle's state: lateral, yaw, roll and steering-column motion.

    Parameters
    ----------
    s : ndarray (NS,)
        The state (columns Y .. X of ``columns.py``) [m, rad, m/s, rad/s, m s].
    ds : ndarray (NS,)
        Receives the time derivatives of ``s``.
    out : ndarray (NOUT,)
        Receives the outputs: lateral acceleration [m/s^2], the axles' largest load transfer ratio [-], the
        axles' largest friction utilisation [-] (at the limit from ``incidents.SLIDE_FRACTION``), road-wheel
        steer angle [rad], diagnostic stiffnesses and the vehicle's load transfer ratio [-].
    mem : ndarray (NMEM,)
        The warm start of the algebraic loops (read and updated) and the held external loads.
    nit : int
        Iterations of the steering-compliance and load-transfer loop.
    u : float
        Held speed [m/s].
    f_drv : float
        Held driver force at the steering-wheel rim [N].
    n_ratio : float
        Inverse overall steering ratio n [-].
    driver_on : bool
        Whether the steering column moves (False: held at its angle).
    wind : ndarray (>= npts,)
        Wind speeds at the class's body sample points [m/s].
    cos_th, sin_th : float
        Cosine and sine of the relative wind angle (clockwise from the lane direction, towards;
        docs/glossary.md).
    cp : ndarray (NCP,)
        The class's parameter row (``columns.class_parameter_rows``).
    tp : ndarray (15,)
        The tire's Magic Formula row (``TireSet.as_array``).
    aero : ndarray (grid, 4)
        Cy, Cn, Cl, CL of the class on the uniform 0-180 deg grid, moments about the c.g.
    pts : ndarray (MAX_POINTS,)
        Forward offsets of the sample points from the body centre [m].
    mu : float
        Road friction scale on the tires' peak friction [-].

    Notes
    -----
    Lateral and yaw equations at held speed (Eqs. 2-3, Fx = 0), m (v' + u r) = Fyf cos(delta) + Fyr + Y,
    Iz r' = lf Fyf cos(delta) - lr Fyr + N, with the aerodynamic loads Y = Cy q S, N = Cn q S l
    (Eqs. 4-5, q = rho |V_rel|^2 / 2) averaged over the sample points; steering column
    I dc'' + C dc' = f r / n + SAT (Eq. 9) and road-wheel angle delta = dc + SAT / Kst (Eq. 10); roll of
    the whole mass about the roll axis. Each axle's load difference FzL - FzR = -(k phi + c p + Fy h_ra) /
    (d / 2) stays within +-Fz_axle: while one side's wheels of an axle carry no load they give no force,
    the other side carries the whole axle load and the rest of the axle's load transfer goes to the other
    axle (a torsionally stiff frame), so the vehicle's load transfer ratio reaches 1 exactly when the roll
    equilibrium's total transfer exceeds the weight. The tip about the outer wheels' contact line is not
    modelled; a vehicle held there 0.5 s is a lift-off (``incidents.py``).

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (2)-(5), (9), (10); Pacejka (2012), Eqs. (4.E19)-(4.E44).
    """
    psi = s[PSI]
    v = s[V]
    r = s[R]
    phi = s[PHI]
    p = s[P]
    dc = s[DC]
    wc = s[WC]
    cpsi = math.cos(psi)
    spsi = math.sin(psi)
    m = cp[CP_M]
    lf = cp[CP_LF]
    lr = cp[CP_LR]
    wb = lf + lr
    d = cp[CP_D]
    h = cp[CP_H]
    hra = cp[CP_HRA]
    hp = h - hra
    # ---- aerodynamics, Eqs. (4)-(5) generalised, sampled along the body
    fy_a, n_a, mx_a, lift = aero_loads(u, v, cpsi, spsi, wind, cos_th, sin_th, cp, aero, pts)
    # ---- vertical loads per axle (lift shared as the static weight: assumption, no pitch)
    fz_f = (m * GRAVITY - lift) * lr / wb
    fz_r = (m * GRAVITY - lift) * lf / wb
    kf = cp[CP_KF]
    kr = cp[CP_KR]
    cf = cp[CP_CF]
    cr = cp[CP_CR]
    kst = cp[CP_KST]
    tc = cp[CP_TC]
    sat = mem[M_SAT]
    fyf = mem[M_FYF]
    fyr = mem[M_FYR]
    half_d = 0.5 * d
    vxl = u - r * half_d
    vxr = u + r * half_d
    if vxl < 0.1:
        vxl = 0.1
    if vxr < 0.1:
        vxr = 0.1
    slip_f_l = _atan((v + lf * r) / vxl)
    slip_f_r = _atan((v + lf * r) / vxr)
    alpha_r_l = -_atan((v - lr * r) / vxl)
    alpha_r_r = -_atan((v - lr * r) / vxr)
    fyfl = 0.0
    fyfr = 0.0
    kfl = 0.0
    kfr = 0.0
    sfl = 0.0
    sfr = 0.0
    krl = 0.0
    prl = False
    prr = False
    krr = 0.0
    tfl = 0.0
    tfr = 0.0
    fyrl = 0.0
    fyrr = 0.0
    dlf = 0.0
    dlr = 0.0
    dfl = 0.0
    dfr = 0.0
    delta = dc
    dff = 0.0
    dfrr = 0.0
    for it in range(nit):
        delta = dc + sat / kst                                   # (10)
        # FzL - FzR per axle (roll-spring and damper moment + axle force x roll-axis height, over the
        # half track); no wheel load below 0 (a lifted side gives no force)
        dff, dfrr = _side_loads(-(kf * phi + cf * p + fyf * hra) / half_d,
                                -(kr * phi + cr * p + fyr * hra) / half_d, fz_f, fz_r)
        fyfl, tfl, dfl, kfl, sfl = _mf(delta - slip_f_l, 0.5 * (fz_f + dff), tp, mu)
        fyfr, tfr, dfr, kfr, sfr = _mf(delta - slip_f_r, 0.5 * (fz_f - dff), tp, mu)
        fyrl, dlr, krl, prl = _mf_force(alpha_r_l, 0.5 * (fz_r + dfrr), tp, mu)
        fyrr, dlf, krr, prr = _mf_force(alpha_r_r, 0.5 * (fz_r - dfrr), tp, mu)
        # aligning torque about the kingpin: (pneumatic + caster trail) x lateral force; steers the
        # wheels towards the flow
        sat = -((tfl + tc) * fyfl + (tfr + tc) * fyfr)
        # Newton correction of Eq. (10)'s loop with the linear tire slope: the remaining mismatch
        # delta_t - (dc + SAT / Kst) is removed to first order, so the result does not depend on the
        # warm start to first order (the plain fixed point would lag by one evaluation)
        ksl = (tfl + tc) * sfl + (tfr + tc) * sfr
        corr = (dc + sat / kst - delta) / (1.0 + ksl / kst)
        fyfl += sfl * corr
        fyfr += sfr * corr
        sat -= ksl * corr
        delta += corr
        fyf = fyfl + fyfr
        fyr = fyrl + fyrr
    mem[M_SAT] = sat
    mem[M_FYF] = fyf
    mem[M_FYR] = fyr
    # load transfer with the final axle forces (reported; the tires used the previous iterate)
    dff, dfrr = _side_loads(-(kf * phi + cf * p + fyf * hra) / half_d, -(kr * phi + cr * p + fyr * hra) / half_d,
                            fz_f, fz_r)
    cd = math.cos(delta)
    sd = math.sin(delta)
    sum_fy = fyf * cd + fyr + fy_a + mem[M_FEXT]                   # (2), Fx = 0
    mz = lf * fyf * cd - lr * fyr + half_d * sd * (fyfl - fyfr) + n_a + mem[M_NEXT]   # (3)
    a_y = sum_fy / m
    ds[V] = a_y - u * r
    ds[R] = mz / cp[CP_IZ]
    ira = cp[CP_IXX] + m * hp * hp
    ds[PHI] = p
    ds[P] = (mx_a - hp * fy_a + m * hp * a_y + m * GRAVITY * hp * math.sin(phi)
             - (kf + kr) * phi - (cf + cr) * p) / ira
    if driver_on:
        ds[DC] = wc
        ds[WC] = (f_drv * cp[CP_RW] / n_ratio + sat - cp[CP_CST] * wc) / cp[CP_IST]   # (9)
    else:
        ds[DC] = 0.0
        ds[WC] = 0.0
    ds[Y] = u * spsi + v * cpsi
    ds[PSI] = r
    ds[X] = u * cpsi - v * spsi
    ds[Z] = -s[Y]
    # load transfer ratios (docs/glossary.md) of the clamped wheel loads: exactly 1 where a side is lifted
    lift_f = fz_f <= 0.0 or abs(dff) >= fz_f
    lift_r = fz_r <= 0.0 or abs(dfrr) >= fz_r
    ltr_f = 1.0 if lift_f else abs(dff) / fz_f
    ltr_r = 1.0 if lift_r else abs(dfrr) / fz_r
    out[O_AY] = a_y
    out[O_LTR] = ltr_f if ltr_f > ltr_r else ltr_r
    # the vehicle's: the wheel loads of each side summed over the axles; 1 only with every axle lifted on
    # the same side
    if lift_f and lift_r and dff * dfrr >= 0.0:
        out[O_VLTR] = 1.0
    else:
        tot = fz_f + fz_r
        v_ltr = abs(dff + dfrr) / tot if tot > 0.0 else 1.0
        out[O_VLTR] = v_ltr if v_ltr < 1.0 else 1.0
    # friction utilisation: the larger axle's |Fy| / (sum of its wheels' peak forces), 1 when every loaded
    # wheel of the axle slides (its slip past the force's peak, where the force falls again); from
    # incidents.SLIDE_FRACTION on the axle is at its friction limit (an axle with no load counts as sliding)
    cap_f = dfl + dfr
    cap_r = dlr + dlf
    use_f = abs(fyf) / cap_f if cap_f > 0.0 else 1.0
    use_r = abs(fyr) / cap_r if cap_r > 0.0 else 1.0
    if cap_f > 0.0 and (sfl < 0.0 or dfl == 0.0) and (sfr < 0.0 or dfr == 0.0):
        use_f = 1.0
    if cap_r > 0.0 and (prl or dlr == 0.0) and (prr or dlf == 0.0):
        use_r = 1.0
    out[O_SLIDE] = use_f if use_f > use_r else use_r
    out[O_DT] = delta
    # linear axle cornering stiffnesses at the present loads, the front one reduced by the steering
    # compliance, and the aligning stiffness (diagnostic outputs: no integrator reads them)
    kfs = kfl + kfr
    tavg = 0.5 * (tfl + tfr) + tc
    out[O_CF] = kfs / (1.0 + kfs * tavg / kst)
    out[O_CR] = krl + krr
    out[O_KSAT] = kfs * tavg / (1.0 + kfs * tavg / kst)    # -dSAT/d(dc)


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def preview_deviation(s, u, tau):
    """The driver's predicted course deviation at the preview time (Yoshimoto's model).

    Parameters
    ----------
    s : ndarray (NS,)
        The vehicle's state (columns of ``columns.py``).
    u : float
        Speed [m/s].
    tau : float
        Preview time [s].

    Returns
    -------
    float
        Course deviation eps [m] from the lane centre; eps > 0 asks for a correction to the left.

    Notes
    -----
    The lateral position predicted by integrating the present velocity turned at the present yaw rate,
    Y* = y + int_0^tau (u sin(psi + r t) + v cos(psi + r t)) dt (Eq. 6), in closed form (a second-order
    series when r tau is small); eps = 0 - Y* (Eq. 7, target: the lane centre).

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (6)-(7).
    """
    psi = s[PSI]
    r = s[R]
    x = r * tau
    if abs(x) > 1e-6:
        i_s = (math.cos(psi) - math.cos(psi + x)) / r
        i_c = (math.sin(psi + x) - math.sin(psi)) / r
    else:  # second-order series of the two integrals
        i_s = tau * math.sin(psi) + 0.5 * r * tau * tau * math.cos(psi)
        i_c = tau * math.cos(psi) - 0.5 * r * tau * tau * math.sin(psi)
    return -(s[Y] + u * i_s + s[V] * i_c)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def quasi_static(s, out, u, wind, cth, sth, cp, tp, aero, mu):
    """Quasi-static overturning and sideslip margins of the low-speed regime (no driver, no lateral dynamics).

    Parameters
    ----------
    s : ndarray (NS,)
        The vehicle's state (only its position and column angle are read).
    out : ndarray (NOUT,)
        Receives the outputs: lateral acceleration 0, the overturning ratio in the load transfer ratio's
        column [-], 1 or 0 in the friction utilisation's column (sideslip or not), the road-wheel angle.
    u : float
        Speed [m/s] (>= 0).
    wind : ndarray
        Wind speeds at the class's body sample points [m/s].
    cth, sth : float
        Cosine and sine of the relative wind angle (docs/glossary.md).
    cp, tp, aero : ndarray
        The class's parameter, tire and aerodynamic rows (as :func:`rhs`).
    mu : float
        Road friction scale [-].

    Notes
    -----
    Overturning: the aerodynamic rolling moment about the ground line over the restoring moment of the
    weight, m g d / 2; sideslip: the aerodynamic side force (Eq. 4) against the friction limit of all four
    wheels at static load. Lift is neglected here (assumption: small at low speed).
    """
    tmp = np.zeros(NS)
    ds = np.zeros(NS)
    mem = np.zeros(NMEM)
    for j in range(NS):
        tmp[j] = s[j]
    tmp[V] = 0.0
    tmp[R] = 0.0
    tmp[PHI] = 0.0
    tmp[P] = 0.0
    tmp[DC] = 0.0
    tmp[WC] = 0.0
    # use the right-hand side's aerodynamics through a zero-slip evaluation: forces from the tires are
    # zero there, so a_y = aerodynamic side force / m
    o = np.zeros(NOUT)
    rhs(tmp, ds, o, mem, 1, max(u, 0.0), 0.0, 1.0, False, wind, cth, sth, cp, tp, aero, np.zeros(64), mu)
    fy_a = o[O_AY] * cp[CP_M]
    # rolling moment about the ground: recover from roll acceleration at phi = p = 0 and a_y = fy_a / m:
    # ira p' = mx_cg - hp fy_a + m hp a_y = mx_cg  ->  about the ground: mx_cg - h fy_a
    hp = cp[CP_H] - cp[CP_HRA]
    ira = cp[CP_IXX] + cp[CP_M] * hp * hp
    mx_cg = ds[P] * ira
    m_ground = mx_cg - cp[CP_H] * fy_a
    fz0 = tp[TP_FZ0]
    weight = cp[CP_M] * GRAVITY
    # lift is not separable here; it is small at low speed and neglected in the margins (assumption)
    out[O_AY] = 0.0
    out[O_LTR] = abs(m_ground) / (weight * 0.5 * cp[CP_D])
    out[O_VLTR] = out[O_LTR]     # one rigid body about the ground line: the vehicle's ratio as the axles'
    fz_w = 0.25 * weight
    mu_y = abs(tp[TP_DY1] + tp[TP_DY2] * (fz_w / fz0 - 1.0)) * mu
    out[O_SLIDE] = 1.0 if abs(fy_a) >= mu_y * weight else 0.0
    out[O_DT] = s[DC]


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def rhs_single(s, f_drv, u, n_ratio, driver_on, wind, cos_th, sin_th, cp, tp, aero, pts, mu, nit, mem):
    """Derivatives of one vehicle in new arrays (for linearisation and trim): :func:`rhs` with fresh outputs.

    Parameters
    ----------
    s : ndarray (NS,)
        The state.
    f_drv : float
        Held driver force [N].
    u : float
        Speed [m/s].
    n_ratio : float
        Inverse overall steering ratio [-].
    driver_on : bool
        Whether the steering column moves.
    wind : ndarray
        Wind speeds at the body sample points [m/s].
    cos_th, sin_th : float
        Cosine and sine of the relative wind angle.
    cp, tp, aero, pts : ndarray
        The class's parameter, tire, aerodynamic and sample-point rows.
    mu : float
        Road friction scale [-].
    nit : int
        Iterations of the algebraic loops.
    mem : ndarray (NMEM,)
        The warm start (updated).

    Returns
    -------
    ds : ndarray (NS,)
        Time derivatives of the state.
    out : ndarray (NOUT,)
        The right-hand side's outputs.
    """
    ds = np.zeros(NS)
    out = np.zeros(NOUT)
    rhs(s, ds, out, mem, nit, u, f_drv, n_ratio, driver_on, wind, cos_th, sin_th, cp, tp, aero, pts, mu)
    return ds, out
