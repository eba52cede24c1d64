"""Closed-loop stability analysis of Yoshimoto's driver on a vehicle class: the linearised model, the sampled
loop's monodromy matrix and the two-sided gain margins.

- :func:`linearise` the model about straight running (finite differences of the kernel's own right-hand
  side), in calm air or trimmed in a steady wind;
- :func:`spectral_radius` of the one-period monodromy matrix Phi + g Gamma H K (zero-order hold over T);
- :func:`gain_margins` the lower and upper gain margins: the spectral radius is scanned over the gain
  factor g. With the trim integral the loop is *conditionally stable*: it is stable only for g in an
  interval (g_lo, g_hi), unstable both for larger gains (the sampled loop's delay) and for smaller ones
  (the integral's phase lag dominates at the lower crossover); :func:`margins_table` gives both by speed.

The phase of the driver's sampling does not change the loop's stability (the Floquet multipliers of a
periodic sample-and-hold loop do not depend on where the period starts). The checks built on these
(``check_driver``, ``check_population``, the operating envelope) are :mod:`crosswind_traci.physics.stability`.

References
----------
Maruyama & Yamazaki (2006), Eqs. (6)-(11).
"""
from __future__ import annotations

import functools
import math

import numpy as np
import scipy.linalg

from ..errors import ConfigError
from . import columns as C
from . import kernel as K
from .classes import VehicleClass, load_vehicle_class
from .columns import class_parameter_rows
from .driver import DriverParams, default_driver
from .trim import trim_kernel

#: speeds of the stability checks [km/h] (the seed paper's range 40-120 km/h and a motorway's 130)
STABILITY_SPEEDS_KMH = tuple(range(40, 131, 10))

_LOOP_STATES = (C.Y, C.PSI, C.V, C.R, C.PHI, C.P, C.DC, C.WC, C.Z)


def _class_arrays(vehicle: VehicleClass, aero_scale: float = 1.0):
    """The class's kernel rows; ``aero_scale`` multiplies its air density, i.e. every aerodynamic load
    (as ``physics.perturb.perturbed_fleet`` does to a Fleet's class row)."""
    cp, tp, aero, pts = class_parameter_rows(vehicle)
    cp[C.CP_RHO] *= aero_scale
    return cp, tp, aero, pts


def _operating_point(vehicle: VehicleClass, speed_mps: float, driver: DriverParams, wind_mps: float,
                     cp, tp, aero, pts):
    """The trimmed straight-running state (and held force, warm-start memory) in a steady uniform wind
    at 90 deg; calm: all zero."""
    s = np.zeros((1, C.NS))
    mem = np.zeros((1, C.NMEM))
    f_hold = np.zeros(1)
    ff = np.zeros(1)
    if wind_mps > 0:
        ok = np.zeros(1, np.bool_)
        n_ratio = np.array([float(vehicle.steering.n_at(speed_mps))])
        trim_kernel(np.zeros(1, np.int64), np.array([speed_mps]), np.array([wind_mps]), np.array([0.0]),
                    np.array([1.0]), n_ratio, s, mem, f_hold, np.zeros(1, np.int64), cp[None], tp[None],
                    aero[None], pts[None], np.array([driver.gain_n_per_m(vehicle)]),
                    np.array([driver.trim_time_constant_s]), np.ones(1), ok,
                    np.array([driver.feedforward_gain]), ff)
        if not ok[0]:
            raise ConfigError("wind_mps", wind_mps, f"a wind the {vehicle.name} can be trimmed in")
    # the total held rim force: the preview loop's share plus the feed-forward's (an exogenous input: it
    # depends on the wind only, so it is not part of the loop whose margins are computed)
    return s[0], mem[0], float(f_hold[0] + ff[0])


def linearise(vehicle: VehicleClass, speed_mps: float, driver: DriverParams | None = None,
              wind_mps: float = 0.0, mu: float = 1.0, aero_scale: float = 1.0):
    """The continuous model linearised about straight running: x' = A x + B f.

    Central differences of the kernel's right-hand side about straight running in calm air, or about the
    trimmed state in a steady uniform wind at 90 deg; states Y, PSI, V, R, PHI, P, DC, WC, Z (in that
    order), input the held rim force f [N].

    Parameters
    ----------
    vehicle : VehicleClass
        The vehicle class.
    speed_mps : float
        Speed [m/s].
    driver : DriverParams, optional
        The driver whose gain and trim integral set the trimmed state (default: the paper driver).
    wind_mps : float, optional
        Steady side wind at 90 deg [m/s] (default 0: calm).
    mu : float, optional
        Road friction scale [-] (default 1).
    aero_scale : float, optional
        Factor on every aerodynamic load, as ``physics.perturb.perturbed_fleet`` (default 1).

    Returns
    -------
    a : ndarray (9, 9)
        The state matrix A [1/s].
    b : ndarray (9,)
        The input column B (per N of rim force).

    Raises
    ------
    ConfigError
        No trimmed state exists in that wind.
    """
    driver = default_driver() if driver is None else driver
    cp, tp, aero, pts = _class_arrays(vehicle, aero_scale)
    n_ratio = float(vehicle.steering.n_at(speed_mps))
    wind = np.full(64, float(wind_mps))
    s0, mem0, f0 = _operating_point(vehicle, speed_mps, driver, float(wind_mps), cp, tp, aero, pts)
    nst = len(_LOOP_STATES)

    def f_of(s_vec, f):
        s = s0.copy()
        for j, idx in enumerate(_LOOP_STATES):
            s[idx] = s_vec[j]
        ds, _ = K.rhs_single(s, f, speed_mps, n_ratio, True, wind, 0.0, 1.0, cp, tp, aero, pts, mu, 12,
                             mem0.copy())
        return np.array([ds[idx] for idx in _LOOP_STATES])

    a = np.zeros((nst, nst))
    base = np.array([s0[idx] for idx in _LOOP_STATES])
    for j in range(nst):
        e = np.zeros(nst)
        step = 1e-6
        e[j] = step
        a[:, j] = (f_of(base + e, f0) - f_of(base - e, f0)) / (2 * step)
    b = (f_of(base, f0 + 1e-3) - f_of(base, f0 - 1e-3)) / 2e-3
    return a, b


def _monodromy_parts(vehicle: VehicleClass, driver: DriverParams, speed_mps: float, wind_mps: float = 0.0,
                     aero_scale: float = 1.0):
    a, b = linearise(vehicle, speed_mps, driver, wind_mps, aero_scale=aero_scale)
    use_trim = driver.trim_time_constant_s > 0
    if not use_trim:  # without the trim integral its state is not part of the loop (a free integrator)
        keep = [j for j, idx in enumerate(_LOOP_STATES) if idx != C.Z]
        a = a[np.ix_(keep, keep)]
        b = b[keep]
    n = a.shape[0]
    t = driver.sampling_period_s
    big = np.zeros((n + 1, n + 1))
    big[:n, :n] = a
    big[:n, n] = b
    e = scipy.linalg.expm(big * t)
    phi, gam = e[:n, :n], e[:n, n]
    tau = driver.preview_time_s
    u = speed_mps
    # linearised preview deviation (Eqs. 6-7): eps = -(y + u tau psi + tau v + u r tau^2 / 2)
    krow = np.zeros(n)
    krow[0] = -1.0
    krow[1] = -u * tau
    krow[2] = -tau
    krow[3] = -0.5 * u * tau * tau
    if use_trim:
        krow[_LOOP_STATES.index(C.Z)] = 1.0 / driver.trim_time_constant_s
    h = driver.gain_n_per_m(vehicle)
    return phi, gam, h * krow


def spectral_radius(vehicle: VehicleClass, driver: DriverParams, speed_mps: float, g: float = 1.0,
                    wind_mps: float = 0.0) -> float:
    """Spectral radius of the sampled loop's one-period monodromy matrix Phi + g Gamma H K.

    Parameters
    ----------
    vehicle : VehicleClass
        The vehicle class.
    driver : DriverParams
        The driver.
    speed_mps : float
        Speed [m/s].
    g : float, optional
        Factor on the driver's gain H (default 1).
    wind_mps : float, optional
        Steady side wind at 90 deg to trim in [m/s] (default 0: calm).

    Returns
    -------
    float
        The largest |eigenvalue|: < 1 the loop is stable, > 1 it is not.

    Notes
    -----
    Over one sampling period T with the held force (zero-order hold), x(T) = Phi x(0) + Gamma f with
    [Phi Gamma] the upper rows of expm([[A, B], [0, 0]] T); the driver holds f = H K x with K the
    linearised preview deviation (Eqs. 6-7) plus the trim integral, eps = -(y + u tau psi + tau v +
    u r tau^2 / 2) + z / T_i.

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (6)-(8), (11).
    """
    phi, gam, k = _monodromy_parts(vehicle, driver, speed_mps, wind_mps)
    return float(np.max(np.abs(np.linalg.eigvals(phi + g * np.outer(gam, k)))))


#: gain factors scanned for the stable interval (log grid), and the bisection depth of its edges
_SCAN_GAINS = np.exp(np.linspace(math.log(0.01), math.log(50.0), 81))   # ~11 % steps
_BISECT = 24   # edge to ~1e-7 relative


@functools.lru_cache(maxsize=8192)
def _gain_margins_cached(vehicle_name: str, key: tuple, speed_kmh: float, wind_mps: float,
                         aero_scale: float = 1.0):
    driver = DriverParams(*key[:4], 0.0, *key[4:])     # key() leaves out the phase (5th field)
    return _gain_margins(load_vehicle_class(vehicle_name), driver, speed_kmh, wind_mps, aero_scale)


def _gain_margins(vehicle: VehicleClass, driver: DriverParams, speed_kmh: float,
                  wind_mps: float = 0.0, aero_scale: float = 1.0) -> tuple[float, float]:
    """(g_lo, g_hi): the interval of gain factors g on H in which the sampled loop is stable (spectral
    radius of Phi + g Gamma K < 1) that contains g = 1, or, if the loop is unstable at g = 1, the stable
    interval nearest to 1 (both ends > 1: the gain is too low; both < 1: too high); (nan, nan) if no
    factor in [0.01, 50] is stable. g_lo = 0 / g_hi = inf when stable to the end of the scan."""
    phi, gam, k = _monodromy_parts(vehicle, driver, speed_kmh / 3.6, wind_mps, aero_scale)
    gk = np.outer(gam, k)

    def stable(g):
        return float(np.max(np.abs(np.linalg.eigvals(phi + g * gk)))) < 1.0

    grid = _SCAN_GAINS
    flags = np.array([stable(g) for g in grid])
    if not flags.any():
        return math.nan, math.nan
    if stable(1.0):
        # walk down and up the grid from g = 1 to the first unstable factor on either side
        pts = np.concatenate([grid[grid < 1.0], [1.0], grid[grid > 1.0]])
        ok = np.concatenate([flags[grid < 1.0], [True], flags[grid > 1.0]])
        j = int(np.flatnonzero(pts == 1.0)[0])
        i_lo = j
        while i_lo > 0 and ok[i_lo - 1]:
            i_lo -= 1
        i_hi = j
        while i_hi < pts.size - 1 and ok[i_hi + 1]:
            i_hi += 1
    else:
        pts, ok = grid, flags
        idx = np.flatnonzero(flags)
        j = int(idx[np.argmin(np.abs(np.log(grid[idx])))])      # the stable grid factor nearest to 1
        i_lo = i_hi = j
        while i_lo > 0 and ok[i_lo - 1]:
            i_lo -= 1
        while i_hi < pts.size - 1 and ok[i_hi + 1]:
            i_hi += 1
    lo_pair = (pts[i_lo - 1], pts[i_lo]) if i_lo > 0 else None
    hi_pair = (pts[i_hi + 1], pts[i_hi]) if i_hi < pts.size - 1 else None

    def edge(unstable_g, stable_g):
        a, b = unstable_g, stable_g
        for _ in range(_BISECT):
            mid = math.sqrt(a * b)
            if stable(mid):
                b = mid
            else:
                a = mid
        return b

    g_lo = 0.0 if lo_pair is None else edge(lo_pair[0], lo_pair[1])
    g_hi = math.inf if hi_pair is None else edge(hi_pair[0], hi_pair[1])
    return float(g_lo), float(g_hi)


def gain_margins(vehicle: str | VehicleClass, driver: DriverParams | None = None, speed_kmh: float = 100.0,
                 wind_mps: float = 0.0, aero_scale: float = 1.0) -> tuple[float, float]:
    """The lower and upper gain margins of the driver-vehicle loop about straight running.

    Parameters
    ----------
    vehicle : str or VehicleClass
        The vehicle class (a name is cached per driver, speed and wind).
    driver : DriverParams, optional
        The driver (default: the class's own default driver, ``default_driver(vehicle_name)``).
    speed_kmh : float, optional
        Speed [km/h] (default 100).
    wind_mps : float, optional
        Steady side wind at 90 deg to trim in [m/s] (default 0: calm).
    aero_scale : float, optional
        Factor on every aerodynamic load, as ``physics.perturb.perturbed_fleet`` (default 1).

    Returns
    -------
    lower, upper : float
        The loop is stable for gains H g with g in (1 / lower, upper). Both > 1: stable at its own gain
        with that headroom either way (lower = inf: no lower limit, e.g. without the trim integral). If the
        loop is unstable at its own gain, one of them is <= 1: upper <= 1 means the gain must fall by at
        least that factor, lower <= 1 means it must rise by at least 1 / lower (the nearest stable
        interval); (0, 0) if no gain factor in [0.01, 50] is stable.

    Notes
    -----
    The spectral radius of the monodromy matrix (:func:`spectral_radius`) is scanned over a log grid of
    g in [0.01, 50] and the edges of the stable interval that contains g = 1 (else the nearest one) are
    bisected to ~1e-7.
    """
    if driver is None:   # the class's own default driver, as Fleet.add(driver=True)
        driver = default_driver(vehicle if isinstance(vehicle, str) else vehicle.name)
    if isinstance(vehicle, str):
        g_lo, g_hi = _gain_margins_cached(vehicle, driver.key(), float(speed_kmh), float(wind_mps),
                                          float(aero_scale))
    else:
        g_lo, g_hi = _gain_margins(vehicle, driver, float(speed_kmh), float(wind_mps), float(aero_scale))
    if not math.isfinite(g_lo) and not math.isfinite(g_hi):
        return 0.0, 0.0
    return (math.inf if g_lo == 0.0 else 1.0 / g_lo), g_hi


def margins_table(vehicle: str, driver: DriverParams | None = None, speeds_kmh=STABILITY_SPEEDS_KMH,
                  wind_mps: float = 0.0, aero_scale: float = 1.0) -> dict[int, tuple[float, float]]:
    """The (lower, upper) gain margins of :func:`gain_margins` by speed.

    Parameters
    ----------
    vehicle : str
        The vehicle class name.
    driver : DriverParams, optional
        The driver (default: the class's own default driver).
    speeds_kmh : iterable of float, optional
        Speeds [km/h] (default 40, 50, ..., 130).
    wind_mps : float, optional
        Steady side wind at 90 deg to trim in [m/s] (default 0: calm).
    aero_scale : float, optional
        Factor on every aerodynamic load (default 1).

    Returns
    -------
    dict
        Speed [km/h, int] -> (lower, upper); the driver is allowed where both exceed 1 at every speed.
    """
    return {int(v): tuple(float(m) for m in gain_margins(vehicle, driver, v, wind_mps, aero_scale))
            for v in speeds_kmh}
