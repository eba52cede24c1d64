"""The kernel's array layout: the columns of the state, class-parameter, memory and output arrays, the
status codes, and how a vehicle class fills its parameter row (:func:`class_parameter_rows`).

Every compiled function of ``kernel.py``, ``integrate.py`` and ``trim.py`` indexes its arrays with these
names; ``Fleet`` keeps one row per vehicle of each.
"""
from __future__ import annotations

import numpy as np

from .classes import AERO_GRID_STEP_DEG, VehicleClass

#: state columns: lateral offset of the c.g. from the lane centre [m, + left], yaw angle to the lane
#: [rad], body lateral velocity [m/s], yaw rate [rad/s], roll angle [rad], roll rate [rad/s], the column's
#: road-wheel angle n A [rad] and its rate [rad/s], trim integral of the offset [m s], front-bumper
#: position along the lane [m]
Y, PSI, V, R, PHI, P, DC, WC, Z, X = range(10)
NS = 10
#: the state columns' names (``Fleet`` exposes each as an array over its slots)
STATE_FIELDS = ("lateral_offset_m", "yaw_angle_rad", "lateral_velocity_mps", "yaw_rate_radps", "roll_angle_rad",
                "roll_rate_radps", "column_angle_rad", "column_rate_radps", "trim_integral_ms", "x_m")

#: class parameter columns: mass [kg], yaw inertia [kg m^2], c.g. to front / rear axle [m], track [m],
#: c.g. height [m], roll-axis height [m], roll inertia about the c.g. [kg m^2], front / rear roll stiffness
#: [N m/rad] and damping [N m s/rad], aerodynamic reference area [m^2] and yaw / roll reference lengths
#: [m], steering inertia [kg m^2], damping [N m s/rad] and compliance stiffness Kst [N m/rad], steering
#: wheel radius r [m], number of wind sample points, c.g. behind the front bumper [m], body length [m],
#: air density [kg/m^3], caster trail [m]
(CP_M, CP_IZ, CP_LF, CP_LR, CP_D, CP_H, CP_HRA, CP_IXX, CP_KF, CP_KR, CP_CF, CP_CR, CP_S, CP_LN, CP_LL,
 CP_IST, CP_CST, CP_KST, CP_RW, CP_NPTS, CP_XCG, CP_LEN, CP_RHO, CP_TC) = range(24)
NCP = 24

#: tire columns (``TireSet.as_array``): nominal load Fz0 [N], unloaded radius R0 [m], the Magic Formula's
#: pCy1, pDy1, pDy2, pEy1, pEy2, |pKy1|, pKy2 (lateral force) and qBz1, qBz2, qCz1, qDz1, qDz2, qEz1
#: (pneumatic trail), Pacejka (2012) Eqs. (4.E19)-(4.E44)
(TP_FZ0, TP_R0, TP_CY1, TP_DY1, TP_DY2, TP_EY1, TP_EY2, TP_KY1,
 TP_KY2, TP_BZ1, TP_BZ2, TP_CZ1, TP_DZ1, TP_DZ2, TP_EZ1) = range(15)
NTP = 15

#: per-vehicle memory: the warm start of the algebraic loops (SAT [N m], front and rear axle lateral
#: force [N]) and two held external inputs, a lateral force at the c.g. [N] and a yaw moment [N m]
#: (zero unless set: analytic checks, e.g. the linear bicycle model's side-force gains)
M_SAT, M_FYF, M_FYR, M_FEXT, M_NEXT = range(5)
NMEM = 5

#: output columns of the right-hand side: lateral acceleration [m/s^2], the axles' largest load transfer
#: ratio [-], the axles' largest friction utilisation [-], road-wheel steer angle [rad]; running peaks over
#: the sub-steps of the last advance call of |offset| [m], |yaw rate| [rad/s] and the axle load transfer
#: ratio, written by the step loop; three diagnostics: front and rear axle cornering stiffness [N/rad] and
#: the aligning stiffness [N m/rad]; the vehicle's load transfer ratio (all axles together) [-] and the
#: running peaks of it and of the friction utilisation over the last call (docs/glossary.md, Events)
O_AY, O_LTR, O_SLIDE, O_DT, O_PKY, O_PKR, O_PKL, O_CF, O_CR, O_KSAT, O_VLTR, O_PKV, O_PKF = range(13)
NOUT = 13

#: status codes: full model, low-speed regime, lifted, sideslip; and their names (``Fleet.regime``)
FULL, LOW_SPEED, LIFTED, SIDESLIP = 0, 1, 2, 3
REGIMES = {FULL: "full", LOW_SPEED: "low-speed", LIFTED: "lifted", SIDESLIP: "sideslip"}

#: air density [kg/m^3]: seed paper Table 1 (rho)
AIR_DENSITY = 1.245
#: largest number of wind sample points of a class (length of the sample-point row)
MAX_POINTS = 64
#: points of the aerodynamic tables' uniform 0-180 deg grid (classes.load_aero_curves)
AERO_GRID_POINTS = int(round(180.0 / AERO_GRID_STEP_DEG)) + 1
#: largest number of points of a class's steering-ratio table
MAX_RATIO_POINTS = 16


def class_parameter_rows(vc: VehicleClass):
    """The kernel's rows of one vehicle class.

    Parameters
    ----------
    vc : VehicleClass
        The class (:func:`crosswind_traci.physics.classes.load_vehicle_class`).

    Returns
    -------
    cp : ndarray (NCP,)
        Parameter row (columns ``CP_*``), air density :data:`AIR_DENSITY`.
    tp : ndarray (NTP,)
        The tire's Magic Formula row (columns ``TP_*``, ``TireSet.as_array``).
    aero : ndarray (grid, 4)
        Cy, Cn, Cl, CL about the c.g. on the uniform 0-180 deg grid, one grid angle per row.
    pts : ndarray (MAX_POINTS,)
        Forward offsets of the wind sample points from the body centre [m] (summing to zero).
    """
    cp = np.zeros(NCP)
    cp[CP_M] = vc.mass_kg
    cp[CP_IZ] = vc.yaw_inertia_kgm2
    cp[CP_LF] = vc.lf_m
    cp[CP_LR] = vc.lr_m
    cp[CP_D] = vc.track_m
    cp[CP_H] = vc.cg_height_m
    cp[CP_HRA] = vc.roll_axis_height_m
    cp[CP_IXX] = vc.roll_inertia_kgm2
    cp[CP_KF] = vc.roll_stiffness_front_nm_per_rad
    cp[CP_KR] = vc.roll_stiffness_rear_nm_per_rad
    cp[CP_CF] = vc.roll_damping_front_nms_per_rad
    cp[CP_CR] = vc.roll_damping_rear_nms_per_rad
    cp[CP_S] = vc.aero.reference_area_m2
    cp[CP_LN] = vc.aero.yaw_reference_length_m
    cp[CP_LL] = vc.aero.roll_reference_length_m
    cp[CP_IST] = vc.steering.inertia_kgm2
    cp[CP_CST] = vc.steering.damping_nms_per_rad
    cp[CP_KST] = vc.steering.compliance_stiffness_nm_per_rad
    cp[CP_RW] = vc.steering.wheel_radius_m
    cp[CP_NPTS] = vc.wind_sample_points
    cp[CP_XCG] = vc.cg_from_front_m
    cp[CP_LEN] = vc.length_m
    cp[CP_RHO] = AIR_DENSITY
    cp[CP_TC] = vc.steering.caster_trail_m
    tp = vc.tire.as_array()
    pts = np.zeros(MAX_POINTS)
    x = vc.body_sample_points_m()
    pts[: x.size] = 0.5 * vc.length_m - x     # forward offsets from the body centre, sum zero
    # aero table transposed to (grid, 4) for the kernel (one cache line per interpolation)
    return cp, tp, np.ascontiguousarray(vc.aero.table().T), pts
