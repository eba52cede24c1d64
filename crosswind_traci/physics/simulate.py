"""``simulate_vehicle``: one vehicle through an idealised wind, a loop around ``Fleet`` with N = 1.

Because it is the same ``Fleet`` the SUMO coupling uses, a coupled run and a standalone run with the same
inputs (step, wind samples, driver) agree (docs/architecture.md).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..errors import ConfigError
from . import columns as C
from .driver import DriverParams
from .fleet import Fleet

#: default output and wind-sampling interval of simulate_vehicle [s]: fine enough to time Fig. 7's first
#: yaw-rate peak (~0.2 s) and to let a gust front pass a 4 m car in several samples at 90 km/h
DEFAULT_DT_S = 0.01

COLUMNS = ["t_s", "x_m", "lateral_offset_m", "yaw_angle_deg", "yaw_rate_degps", "steering_wheel_angle_deg",
           "lateral_accel_mps2", "load_transfer_ratio", "vehicle_load_transfer_ratio", "friction_use", "regime"]
#: the numeric columns (``regime`` is the ``Fleet`` regime name)
_NUMERIC = COLUMNS[:-1]


def _calm(x_m, t_s):
    return np.zeros(np.shape(x_m))


def simulate_vehicle(vehicle: str = "compact_car", speed_kmh: float = 80.0, wind=None,
                     duration_s: float = 10.0, driver: bool | DriverParams = True, dt_s: float | None = None,
                     wind_angle_deg: float = 90.0, *, substep_s: float | None = None,
                     integrator: str = "etd2") -> pd.DataFrame:
    """Simulate one vehicle at a held speed in the wind ``wind(x_m, t_s)``.

    Parameters
    ----------
    vehicle : str
        A class name from :func:`crosswind_traci.vehicle_classes`.
    speed_kmh : float
        Held speed [km/h], finite, >= 0.
    wind : callable, optional
        Numpy-vectorised W(x_m, t_s) -> wind speed [m/s] at road positions x_m (the front bumper's axis)
        and time t_s; it must return an array of x_m's shape (or a scalar). None = calm.
    duration_s : float
        Simulated time [s].
    driver : bool or DriverParams
        True (the class's default driver, first sample at t = 0), False (steering wheel held at zero: the
        road wheels then follow only the self-aligning torque through Kst), or a DriverParams.
    dt_s : float, optional
        Output and wind-sampling interval [s] (default 0.01); the wind is sampled at the start of each
        interval at the body's sample points and held over it.
    wind_angle_deg : float
        Relative wind angle (docs/glossary.md): from the lane direction to where the wind blows towards,
        clockwise seen from above; 90 = from the left, pushing the vehicle to its right.
    substep_s : float, optional
        Largest sub-step of the integrator [s] (default ``Fleet``'s 0.1).
    integrator : {"etd2", "rk4"}
        The integrator (``Fleet``).

    Returns
    -------
    pandas.DataFrame
        Columns t_s, x_m (front bumper), lateral_offset_m (c.g., positive left), yaw_angle_deg,
        yaw_rate_degps, steering_wheel_angle_deg, lateral_accel_mps2, load_transfer_ratio (the axles'
        largest), vehicle_load_transfer_ratio (all axles together), friction_use (the axles' largest) and
        regime ('full', 'low-speed', 'lifted' after a lift-off, 'sideslip'; docs/glossary.md, Events). The
        vehicle starts in calm air at the lane centre, running straight; after an incident its state is
        frozen.

    Raises
    ------
    ConfigError
        A bad argument, or a wind callable that returns the wrong shape or non-finite values.
    """
    speed = _finite("speed_kmh", speed_kmh, 0.0, "a finite speed >= 0 [km/h]")
    duration = _finite("duration_s", duration_s, 0.0, "a finite duration >= 0 [s]")
    dt = DEFAULT_DT_S if dt_s is None else _finite("dt_s", dt_s, 1e-4, "a finite step in [1e-4, 1] s")
    if dt > 1.0:
        raise ConfigError("dt_s", dt_s, "a finite step in [1e-4, 1] s")
    angle = math.radians(_finite("wind_angle_deg", wind_angle_deg, None, "a finite angle [deg]"))
    if wind is None:
        wind = _calm
    if not callable(wind):
        raise ConfigError("wind", wind, "a callable W(x_m, t_s) -> wind speed [m/s]")
    kwargs = {} if substep_s is None else {"substep_s": substep_s}
    fleet = Fleet(capacity=1, integrator=integrator, **kwargs)
    slot = fleet.add(vehicle, speed / 3.6, x_m=0.0, driver=driver)
    points = fleet.body_sample_points_m(slot)[0]
    used = np.isfinite(points)
    n_steps = int(round(duration / dt))
    rows = np.empty((n_steps + 1, len(_NUMERIC)))
    status = np.empty(n_steps + 1, np.int8)
    wind_row = np.full((1, fleet.sample_points), np.nan)
    u = speed / 3.6
    for k in range(n_steps + 1):
        t = k * dt
        s = fleet.state[slot[0]]
        rows[k] = (t, s[C.X], s[C.Y], math.degrees(s[C.PSI]), math.degrees(s[C.R]),
                   math.degrees(fleet.steering_wheel_angle_rad(slot)[0]), fleet.lateral_accel_mps2[slot[0]],
                   fleet.load_transfer_ratio[slot[0]], fleet.outs[slot[0], C.O_VLTR], fleet.outs[slot[0], C.O_SLIDE])
        status[k] = fleet.status[slot[0]]
        if k == n_steps:
            break
        x_pts = s[C.X] - points[used]
        w = np.asarray(wind(x_pts, t), dtype=float)
        if w.shape not in (x_pts.shape, ()):
            raise ConfigError("wind", f"returned shape {w.shape} for x_m of shape {x_pts.shape}",
                              "a vectorised callable returning an array of x_m's shape (or a scalar)")
        if not np.all(np.isfinite(w)):
            raise ConfigError("wind", f"returned non-finite values at t = {t} s", "finite wind speeds [m/s]")
        wind_row[0, used] = w
        fleet.advance(slot, dt, u, wind_row, angle)
    df = pd.DataFrame(rows, columns=_NUMERIC)
    df["regime"] = [C.REGIMES[int(c)] for c in status]
    return df


def _finite(name, value, minimum, allowed):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(name, value, allowed) from None
    if not math.isfinite(v) or (minimum is not None and v < minimum):
        raise ConfigError(name, value, allowed)
    return v
