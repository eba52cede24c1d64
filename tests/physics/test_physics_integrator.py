"""The exponential integrator of the physics core (steppers._expo_step, Fleet integrator "etd2"): its matrix
functions, its order of convergence and its agreement with a fine RK4 reference (issue 2, Secs. 2 and 6)."""
import math

import numpy as np
import pytest
import scipy.linalg

from crosswind_traci.physics import columns as C
from crosswind_traci.physics import kernel as K
from crosswind_traci.physics import steppers
from crosswind_traci.physics.fleet import DEFAULT_SUBSTEP_S, Fleet


def _linearised(classes, speeds, wind_mps=10.0):
    f = Fleet()
    s = f.add(classes, speeds)
    f.advance(s, 0.0, speeds, np.full((len(classes), f.sample_points), wind_mps), [1.3] * len(classes))
    return f, s


@pytest.mark.parametrize("h", [0.1, 0.037, 0.002])
def test_phi_matrices_match_scipy_expm_of_the_augmented_matrix(h):
    # phi1, phi2 from the exponential of [[hL, I, 0], [0, 0, I], [0, 0, 0]] (Higham 2008, Thm. 10.11)
    f, s = _linearised(["compact_car", "coach", "light_van"], [8.4, 25.0, 36.0])
    for i in s:
        lin = f.lin[i]
        assert np.abs(lin).max() > 100.0          # a stiff, badly scaled operator (steering pair)
        n = lin.shape[0]
        big = np.zeros((3 * n, 3 * n))
        big[:n, :n] = h * lin
        big[:n, n:2 * n] = np.eye(n)
        big[n:2 * n, 2 * n:] = np.eye(n)
        e = scipy.linalg.expm(big)
        p1, p2 = steppers.phi_matrices_full(lin, h)
        np.testing.assert_allclose(p1, h * e[:n, n:2 * n], rtol=0, atol=1e-12 * np.abs(h * e[:n, n:2 * n]).max())
        np.testing.assert_allclose(p2, h * e[:n, 2 * n:], rtol=0, atol=1e-12 * np.abs(h * e[:n, 2 * n:]).max())


def test_jacobian_matches_central_differences_of_the_model():
    f, s = _linearised(["box_truck_empty"], [20.0], wind_mps=15.0)
    i = s[0]
    lin = f.lin[i].copy()
    st = f.state[i].copy()
    c = f.cls[i]
    wind = np.full(64, 15.0)
    nr = f._n_ratio(s, np.array([20.0]))[0]
    for j in range(steppers.NL):
        e = np.zeros(C.NS)
        e[j] = 1e-6
        dp, _ = K.rhs_single(st + e, f.f_hold[i], 20.0, nr, True, wind, math.cos(1.3), math.sin(1.3),
                             f._cp[c], f._tp[c], f._aero[c], f._pts[c], 1.0, 8, f.mem[i].copy())
        dm, _ = K.rhs_single(st - e, f.f_hold[i], 20.0, nr, True, wind, math.cos(1.3), math.sin(1.3),
                             f._cp[c], f._tp[c], f._aero[c], f._pts[c], 1.0, 8, f.mem[i].copy())
        col = (dp - dm)[: steppers.NL] / 2e-6
        np.testing.assert_allclose(lin[:, j], col, rtol=1e-4, atol=1e-4 * max(1.0, np.abs(col).max()))


def _fig12_peaks(speed_kmh, wind_mps, substep_s, integrator="etd2", duration_s=10.0):
    f = Fleet(substep_s=substep_s, integrator=integrator)
    u = speed_kmh / 3.6
    s = f.add("compact_car", u)
    pk_y = pk_r = 0.0
    ys = []
    for k in range(int(round(duration_s / 0.1))):
        w = wind_mps if k * 0.1 < 2.0 - 1e-9 else 0.0
        f.advance(s, 0.1, [u], np.full((1, f.sample_points), w), [math.pi / 2])
        pk_y = max(pk_y, f.peak_abs_offset_m[s[0]])
        pk_r = max(pk_r, f.peak_abs_yaw_rate_radps[s[0]])
        ys.append(f.state[s[0], C.Y])
    return pk_y, pk_r, np.array(ys)


def test_default_step_meets_the_benchmark_accuracy_on_the_stiffest_fig12_case():
    # 120 km/h at the strongest Fig. 12 wind: <= 0.5 % (peak offset) and <= 1 % (peak yaw rate) against
    # 2 ms RK4 (issue 2, Sec. 6); measured 0.01 % and 0.11 %
    y0, r0, _ = _fig12_peaks(120.0, 28.0, DEFAULT_SUBSTEP_S)
    y1, r1, _ = _fig12_peaks(120.0, 28.0, 0.002, "rk4")
    assert abs(y0 / y1 - 1) < 0.005
    assert abs(r0 / r1 - 1) < 0.01


def test_second_order_convergence_of_the_trajectory():
    # the error at the coupling instants against fine RK4 falls ~4x from 100 to 50 ms (second order of
    # the step; measured 7.2e-4 -> 1.4e-4 m at a 1.58 m peak), so the method converges to the model's
    # solution rather than matching it at one step. Below ~25 ms a first-order floor of ~1e-4 m shows:
    # the right-hand side takes the load transfer from the previous evaluation's axle forces (one
    # iteration of the algebraic loop, kernel.rhs), which every integrator shares (RK4 at 2 ms included)
    _, _, ref = _fig12_peaks(100.0, 24.0, 0.001, "rk4", duration_s=6.0)
    errs = []
    for h in (0.1, 0.05, 0.025):
        _, _, ys = _fig12_peaks(100.0, 24.0, h, duration_s=6.0)
        errs.append(np.abs(ys - ref).max())
    assert errs[0] > errs[1] > errs[2]
    assert errs[0] / errs[1] > 3.0          # 4 for exact second order
    assert errs[0] < 1e-3 * np.abs(ref).max()
