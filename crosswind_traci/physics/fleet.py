"""``Fleet``: the vectorised state of N vehicles (1 to 10 000, mixed classes) and its one-call step.

A structure of arrays, one row ("slot") per vehicle. ``advance`` moves the given
slots by one coupling step (e.g. SUMO's 0.1 s) in one compiled call: wind samples come in as arrays of
shape (n, P) at the points ``body_sample_points_m`` behind each front bumper, held over the call; sub-steps
(default at most 0.1 s, split at the drivers' sampling instants) happen inside. See docs/architecture.md.

Regimes (``regime``): "full" (the dynamic model with the driver) at and above ``LOW_SPEED_KMH`` (once
dropped below it, the vehicle returns to "full" only above ``RESUME_SPEED_KMH``), "low-speed" below it:
quasi-static checks only (overturning and sideslip margins; lateral state held; no preview driver).
Incidents (docs/glossary.md, Events; ``incidents.py``): a vehicle whose load transfer ratio (all axles
together) stays >= 1 for 0.5 s ("lifted": a lift-off) or whose axle stays at its friction limit for 0.5 s
("sideslip") leaves the physics: its state stays as it was at that moment (``freeze_time_s``). Shorter
excursions (a wheel lift, a friction saturation) are simulated through. What the coupling reads after
each call: :class:`~crosswind_traci.physics.fleet_readout.FleetReadout`.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from . import columns as C
from .classes import VehicleClass, load_vehicle_class, vehicle_classes
from .columns import AERO_GRID_POINTS, MAX_POINTS, MAX_RATIO_POINTS, class_parameter_rows
from .driver import drivers_for
from .fleet_readout import FleetReadout
from .integrate import NL, NPHI, advance_call
from .stability import check_driver
from .trim import trim_kernel

#: below this speed the low-speed regime applies [km/h]: the Yoshimoto driver and the steady aero model
#: are made for highway speeds (the paper: 40-120 km/h); below 30 km/h crosswind lane departures are a
#: quasi-static matter (assumption, argued: at 30 km/h the car's lateral modes are 3-4 times faster than
#: at 100 km/h and the relative yaw angle of a 20 m/s wind exceeds 65 deg)
LOW_SPEED_KMH = 30.0
#: once in the low-speed regime, a vehicle returns to "full" only at or above this speed [km/h]
#: (assumption: a 5 km/h hysteresis band so that a vehicle crawling at ~30 km/h in a queue does not
#: switch regime at every small speed fluctuation; each return to "full" resets the lateral rates and
#: the Jacobian, integrate.advance_kernel)
RESUME_SPEED_KMH = 35.0
#: default maximum sub-step [s] of the exponential second-order scheme ("etd2", integrate._expo_step): it
#: is exact for the linearised dynamics and second order in the remainder, so one sub-step per SUMO step
#: of 0.1 s suffices (errors against 2 ms RK4: docs/physics.md)
DEFAULT_SUBSTEP_S = 0.1
#: iterations of the steering-compliance and load-transfer loop per right-hand side
ITERATIONS = 1
#: the Fleet's per-slot arrays (copied when it grows)
_PER_SLOT_ARRAYS = ("state", "mem", "outs", "status", "f_hold", "t_next", "time_s", "freeze_time_s", "holds",
                    "cls", "driver_on", "gain", "tau", "period", "t_trim", "mu", "ff_gain", "ff_lag",
                    "ff_state", "speed_mps", "active", "lin", "lin_ref", "phi", "phi_h", "phi_next")
#: integrator names -> kernel method codes (see Fleet)
INTEGRATORS = {"etd2": 0, "rk4": 1}
#: the regime thresholds in m/s (as the compiled step takes them)
_LOW_SPEED_MPS = LOW_SPEED_KMH / 3.6
_RESUME_SPEED_MPS = RESUME_SPEED_KMH / 3.6


class Fleet(FleetReadout):
    """N vehicles' lateral dynamics as named arrays, advanced together.

    Parameters
    ----------
    capacity : int
        Initial number of slots (grows as needed).
    substep_s : float
        Largest sub-step of the integrator [s] (default 0.1, one sub-step per SUMO step; RK4 uses it as
        its fixed step).
    integrator : {"etd2", "rk4"}
        "etd2" (default): the second-order exponential Runge-Kutta step with each vehicle's own Jacobian,
        exact for the linearised dynamics; "rk4": classical RK4 of the same right-hand side (fine-step
        references). See :mod:`crosswind_traci.physics.integrate`.

    Notes
    -----
    What the coupling reads after each call (outputs, running peaks, event quantities, incidents):
    :class:`~crosswind_traci.physics.fleet_readout.FleetReadout`. The state of every slot is also
    readable by name, one array over the slots: ``lateral_offset_m``,
    ``yaw_angle_rad``, ``lateral_velocity_mps``, ``yaw_rate_radps``, ``roll_angle_rad``,
    ``roll_rate_radps``, ``column_angle_rad``, ``column_rate_radps``, ``trim_integral_ms``, ``x_m``.
    """

    STATE_FIELDS = C.STATE_FIELDS

    def __init__(self, capacity: int = 16, substep_s: float = DEFAULT_SUBSTEP_S, integrator: str = "etd2"):
        if integrator not in INTEGRATORS:
            raise ConfigError("integrator", integrator, " or ".join(repr(k) for k in INTEGRATORS))
        if not (isinstance(substep_s, (int, float)) and 1e-4 <= substep_s <= 0.1):
            raise ConfigError("substep_s", substep_s, "a number of seconds in [1e-4, 0.1]")
        self.substep_s = float(substep_s)
        self.integrator = integrator
        self._class_names: list[str] = []
        self._class_index: dict[str, int] = {}
        self._classes: list[VehicleClass] = []
        names = vehicle_classes()
        self.sample_points = max(load_vehicle_class(n).wind_sample_points for n in names)
        self._cp = np.zeros((0, C.NCP))
        self._tp = np.zeros((0, C.NTP))
        self._aero = np.zeros((0, AERO_GRID_POINTS, 4))
        self._pts = np.zeros((0, MAX_POINTS))
        self._ratio = np.zeros((0, 2, MAX_RATIO_POINTS))    # per class: speeds [m/s], overall ratio 1/n
        self._ratio_len = np.zeros(0, np.int64)
        #: (class, DriverParams.key()) pairs that passed check_driver
        self._checked_drivers: set[tuple] = set()
        #: class code -> its body sample points (``_class_points``)
        self._points_by_class: dict[int, np.ndarray] = {}
        self._allocate(max(1, int(capacity)))

    # ---------------------------------------------------------------- storage
    def _allocate(self, cap: int):
        self.capacity = cap
        self.state = np.zeros((cap, C.NS))
        self.mem = np.zeros((cap, C.NMEM))
        self.outs = np.zeros((cap, C.NOUT))
        self.status = np.zeros(cap, np.int8)
        self.f_hold = np.zeros(cap)
        self.t_next = np.zeros(cap)
        self.time_s = np.zeros(cap)
        self.freeze_time_s = np.full(cap, np.nan)
        # the incident hold timers [s]: vehicle load transfer ratio >= 1, an axle at its friction limit
        self.holds = np.zeros((cap, 2))
        self.cls = np.zeros(cap, np.int64)
        self.driver_on = np.zeros(cap, np.int8)
        self.gain = np.zeros(cap)
        self.tau = np.ones(cap)
        self.period = np.ones(cap)
        self.t_trim = np.zeros(cap)
        self.mu = np.ones(cap)
        # perception feed-forward (DriverParams.feedforward_gain, perception_lag_s) and its lag state [N]
        self.ff_gain = np.zeros(cap)
        self.ff_lag = np.ones(cap)
        self.ff_state = np.zeros(cap)
        self.speed_mps = np.zeros(cap)
        self.active = np.zeros(cap, bool)
        # per-vehicle cache of the exponential step: Jacobian, the speed it was taken at (NaN: none),
        # phi matrices for up to NPHI step lengths (NaN: empty slot) and the next slot to overwrite; phi is
        # stored cache slot first, (NPHI, slots, 2, NL, NL), so that the matrices a step reads (mostly
        # cache slot 0) lie one after the other across the vehicles
        self.lin = np.zeros((cap, NL, NL))
        self.lin_ref = np.full((cap, 2), np.nan)
        self.phi = np.zeros((NPHI, cap, 2, NL, NL))
        self.phi_h = np.full((cap, NPHI), np.nan)
        self.phi_next = np.zeros(cap, np.int64)

    def _grow(self, need: int):
        if need <= self.capacity:
            return
        old = {k: getattr(self, k) for k in _PER_SLOT_ARRAYS}
        n_old = self.capacity
        self._allocate(max(need, 2 * n_old))
        for k, arr in old.items():
            if k == "phi":
                self.phi[:, :n_old] = arr
            else:
                getattr(self, k)[:n_old] = arr

    def _class_id(self, name: str) -> int:
        if name not in self._class_index:
            vc = load_vehicle_class(name)   # raises ConfigError for unknown names
            cp, tp, aero, pts = class_parameter_rows(vc)
            self._class_index[name] = len(self._class_names)
            self._class_names.append(name)
            self._classes.append(vc)
            self._cp = np.vstack([self._cp, cp[None]])
            self._tp = np.vstack([self._tp, tp[None]])
            self._aero = np.concatenate([self._aero, aero[None]])
            self._pts = np.vstack([self._pts, pts[None]])
            sp = np.asarray(vc.steering.ratio_speeds_mps, float)
            rv = np.asarray(vc.steering.overall_ratio, float)
            if sp.size > MAX_RATIO_POINTS:
                raise ConfigError("steering.ratio_speeds_kmh", sp.size, f"at most {MAX_RATIO_POINTS} points")
            row = np.zeros((1, 2, MAX_RATIO_POINTS))
            row[0, 0, : sp.size] = sp
            row[0, 1, : sp.size] = rv
            self._ratio = np.concatenate([self._ratio, row])
            self._ratio_len = np.append(self._ratio_len, sp.size).astype(np.int64)
        return self._class_index[name]

    # ---------------------------------------------------------------- named state
    def __getattr__(self, name):
        fields = type(self).STATE_FIELDS
        if name in fields:
            return self.__dict__["state"][:, fields.index(name)]
        raise AttributeError(name)

    def body_sample_points_m(self, slots) -> np.ndarray:
        """Where the wind is sampled on each vehicle: distances behind its front bumper.

        Parameters
        ----------
        slots : array of int
            Slots returned by :meth:`add`.

        Returns
        -------
        ndarray (n, P)
            Distances behind the front bumper [m]; columns past a class's own number of points are NaN
            (their wind values are ignored).
        """
        slots = np.asarray(slots, np.int64)
        out = np.full((slots.size, self.sample_points), np.nan)
        cl = self.cls[slots]
        for c in np.unique(cl).tolist():   # only the classes present (a zone entry: one or two)
            x = self._class_points(c)
            out[np.flatnonzero(cl == c), : x.size] = x
        return out

    def _class_points(self, c: int) -> np.ndarray:
        """``body_sample_points_m()`` of class code ``c``, computed once (a pure function of the class)."""
        if c not in self._points_by_class:
            self._points_by_class[c] = np.asarray(self._classes[c].body_sample_points_m(), dtype=float)
        return self._points_by_class[c]

    # ---------------------------------------------------------------- add / remove
    def add(self, class_names, speed_mps, x_m=0.0, driver=True, trim_wind_speed_mps=0.0,
            trim_wind_angle_rad=math.pi / 2, friction_scale=1.0, check_stability=True) -> np.ndarray:
        """Add vehicles at the lane centre, running straight (trimmed in a steady wind if one is given).

        Parameters
        ----------
        class_names : str or sequence of str
            The vehicle class, or one per vehicle.
        speed_mps : float or array
            Initial speed(s) [m/s] (>= 0, finite).
        x_m : float or array, optional
            Front-bumper position(s) along the lane [m] (default 0).
        driver : bool, DriverParams or sequence, optional
            True (each class's own default driver, the default), False (steering wheel held at 0), a
            DriverParams, or a sequence of those, one per vehicle.
        trim_wind_speed_mps : float or array, optional
            Local mean wind to start trimmed in [m/s] (default 0: calm, at the lane centre).
        trim_wind_angle_rad : float or array, optional
            Its angle relative to the lane direction, clockwise, towards [rad] (docs/glossary.md; default
            pi/2).
        friction_scale : float or array, optional
            Road friction scale of the tires' peak friction, in [0.05, 1.5] (1 dry; e.g. 0.7 wet, [E]).
        check_stability : bool, optional
            Refuse drivers whose closed loop is unstable (``stability.check_driver``; default True).

        Returns
        -------
        ndarray of int64
            The new vehicles' slots.

        Raises
        ------
        ConfigError
            A bad input, an unstable driver, or a wind the vehicle cannot be trimmed in.
        """
        names = [class_names] if isinstance(class_names, str) else list(class_names)
        n = len(names)
        if n == 0:
            return np.zeros(0, np.int64)
        speed = _as_array("speed_mps", speed_mps, n, minimum=0.0)
        x = _as_array("x_m", x_m, n)
        tw = _as_array("trim_wind_speed_mps", trim_wind_speed_mps, n, minimum=0.0)
        ta = _as_array("trim_wind_angle_rad", trim_wind_angle_rad, n)
        mu = _as_array("friction_scale", friction_scale, n, minimum=0.05)
        if (mu > 1.5).any():
            raise ConfigError("friction_scale", float(mu.max()), "a number in [0.05, 1.5]")
        cids = np.array([self._class_id(nm) for nm in names], np.int64)
        drivers = drivers_for(driver, names)
        if check_stability:
            self._check_drivers(names, drivers)
        free = np.flatnonzero(~self.active)
        if free.size < n:
            self._grow(self.capacity + n - free.size)
            free = np.flatnonzero(~self.active)
        slots = free[:n].astype(np.int64)
        self.active[slots] = True
        self.state[slots] = 0.0
        self.state[slots, C.X] = x
        self.mem[slots] = 0.0
        self.outs[slots] = 0.0
        self.status[slots] = C.FULL
        self.f_hold[slots] = 0.0
        self.time_s[slots] = 0.0
        self.freeze_time_s[slots] = np.nan
        self.holds[slots] = 0.0
        self.lin_ref[slots] = np.nan
        self.cls[slots] = cids
        self.speed_mps[slots] = speed
        self.mu[slots] = mu
        self.ff_state[slots] = 0.0
        for s_, d, c in zip(slots, drivers, cids):
            if d is None:
                self.driver_on[s_] = 0
                self.gain[s_] = 0.0
                self.ff_gain[s_] = 0.0
                self.t_trim[s_] = 0.0
                self.t_next[s_] = np.inf
            else:
                self.driver_on[s_] = 1
                self.gain[s_] = d.gain_n_per_m(self._classes[c])
                self.tau[s_] = d.preview_time_s
                self.period[s_] = d.sampling_period_s
                self.t_trim[s_] = d.trim_time_constant_s
                self.t_next[s_] = d.phase * d.sampling_period_s
                self.ff_gain[s_] = d.feedforward_gain
                self.ff_lag[s_] = d.perception_lag_s
        low = speed < LOW_SPEED_KMH / 3.6
        self.status[slots[low]] = C.LOW_SPEED
        trim = (tw > 0) & (self.driver_on[slots] == 1) & ~low
        if trim.any():
            ts = slots[trim]
            ok = np.zeros(ts.size, np.bool_)
            trim_kernel(ts, speed[trim], tw[trim], np.cos(ta[trim]), np.sin(ta[trim]),
                        self._n_ratio(ts, speed[trim]), self.state, self.mem, self.f_hold, self.cls,
                        self._cp, self._tp, self._aero, self._pts, self.gain, self.t_trim, self.mu, ok,
                        self.ff_gain, self.ff_state)
            if not ok.all():
                bad = ts[~ok]
                self.active[slots] = False
                raise ConfigError("trim_wind_speed_mps", float(tw[trim][~ok][0]),
                                  f"a wind the vehicle can hold trimmed (no steady state found for class "
                                  f"{self.class_name(bad[:1])[0]})")
        return slots

    def _check_drivers(self, names, drivers, aero_scale: float = 1.0) -> None:
        """``check_driver`` once per (class, driver without its phase) over the Fleet's life: the check is
        a pure function of the two (``DriverParams.key``). ``aero_scale``: the factor on the aerodynamic
        loads of the class rows (``physics.perturb.perturbed_fleet``)."""
        for nm, d in zip(names, drivers):
            if d is not None and (nm, d.key()) not in self._checked_drivers:
                if aero_scale == 1.0:
                    check_driver(nm, d)
                else:
                    check_driver(nm, d, aero_scale=aero_scale)
                self._checked_drivers.add((nm, d.key()))

    def prepare(self, class_names, driver=True) -> None:
        """Load the classes' tables and check their drivers now (what the first ``add`` of each would do).

        Parameters
        ----------
        class_names : str or sequence of str
            The vehicle classes.
        driver : bool, DriverParams or sequence, optional
            As in :meth:`add` (default True).

        Raises
        ------
        ConfigError
            What :meth:`add` would raise.
        """
        names = [class_names] if isinstance(class_names, str) else list(class_names)
        for nm in names:
            self._class_id(nm)
        self._check_drivers(names, drivers_for(driver, names))

    def set_external_load(self, slots, side_force_n=0.0, yaw_moment_nm=0.0) -> None:
        """Hold an external load on the slots (for analytic checks; zero by default).

        Parameters
        ----------
        slots : array of int
            Slots returned by :meth:`add`.
        side_force_n : float or array, optional
            Lateral force at the c.g. [N, positive left].
        yaw_moment_nm : float or array, optional
            Yaw moment [N m, positive nose-left].
        """
        slots = np.asarray(slots, np.int64)
        self.mem[slots, C.M_FEXT] = side_force_n
        self.mem[slots, C.M_NEXT] = yaw_moment_nm

    def remove(self, slots) -> None:
        """Free the slots (their vehicles leave the fleet).

        Parameters
        ----------
        slots : array of int
            Slots returned by :meth:`add`.
        """
        slots = np.asarray(slots, np.int64)
        self.active[slots] = False

    def shift_reference(self, slots, delta_m) -> None:
        """Re-reference the lateral offset after SUMO changed the lane.

        The driver then aims at the new lane's centre (the trim integral is kept: the steady counter-steer
        does not change).

        Parameters
        ----------
        slots : array of int
            Slots returned by :meth:`add`.
        delta_m : float or array
            How far the new lane's centre lies to the left of the old one [m]; the offset drops by it.
        """
        slots = np.asarray(slots, np.int64)
        self.state[slots, C.Y] -= np.broadcast_to(np.asarray(delta_m, float), slots.shape)

    # ---------------------------------------------------------------- step
    def _n_ratio(self, slots, speed):
        out = np.empty(len(slots))
        cl = self.cls[slots]
        for c in np.unique(cl).tolist():   # only the classes present
            rows = cl == c
            out[rows] = self._classes[c].steering.n_at(np.asarray(speed)[rows])
        return out

    def advance(self, slots, duration_s, speed_mps, wind_speed_mps, wind_angle_rad) -> None:
        """Advance the slots by one coupling step in one compiled call (sub-steps inside).

        Parameters
        ----------
        slots : array of int (n,)
            Slots returned by :meth:`add`.
        duration_s : float
            The step [s] (finite, >= 0).
        speed_mps : float or array (n,)
            Speeds, held over the step [m/s].
        wind_speed_mps : array (n, P)
            Wind speeds at :meth:`body_sample_points_m`, held over the step [m/s].
        wind_angle_rad : float or array (n,)
            Wind angle relative to the lane direction [rad] (docs/glossary.md: clockwise, towards; pi/2
            pushes to the right).

        Raises
        ------
        ConfigError
            A slot not returned by :meth:`add`, or a non-finite or negative input.
        """
        slots = np.ascontiguousarray(slots, np.int64)
        if slots.ndim != 1:
            slots = slots.ravel()
        n = slots.size
        if n == 0:
            return
        dur = float(duration_s)
        if not (math.isfinite(dur) and dur >= 0):
            raise ConfigError("duration_s", duration_s, "a finite number >= 0")
        speed = np.asarray(speed_mps, float)
        if speed.shape != (n,):
            speed = _as_array("speed_mps", speed_mps, n)
        wind = np.asarray(wind_speed_mps, float)
        if wind.ndim == 1 and n == 1 and wind.size == self.sample_points:
            wind = wind[None, :]
        if wind.shape != (n, self.sample_points):
            raise ConfigError("wind_speed_mps", f"array of shape {wind.shape}",
                              f"shape (n, P) = ({n}, {self.sample_points})")
        ang = np.asarray(wind_angle_rad, float)
        if ang.shape != (n,):
            ang = _as_array("wind_angle_rad", wind_angle_rad, n)
        buf = self._buffers(n)
        code, row, point = advance_call(slots, dur, speed, wind, ang, self.active, self.cls, self._cp, self._tp,
                                        self._aero, self._pts, self._ratio, self._ratio_len, buf[0], buf[1],
                                        buf[2], buf[3], self.speed_mps, self.state, self.mem, self.outs,
                                        self.status, self.f_hold, self.t_next, self.time_s, self.freeze_time_s,
                                        self.holds, self.driver_on, self.gain, self.tau, self.period,
                                        self.t_trim, self.mu, self.ff_gain, self.ff_lag, self.ff_state,
                                        self.lin, self.lin_ref, self.phi, self.phi_h, self.phi_next,
                                        self.substep_s, INTEGRATORS[self.integrator], ITERATIONS,
                                        _LOW_SPEED_MPS, _RESUME_SPEED_MPS)
        if code:
            self._raise_input_error(code, row, point, slots, speed, wind, ang)

    def _buffers(self, n):
        """Reused per-call work arrays (wind with unused points zeroed, cos, sin, n ratio) for n rows."""
        b = self.__dict__.get("_buf")
        if b is None or b[0].shape[0] != n:
            b = (np.empty((n, self.sample_points)), np.empty(n), np.empty(n), np.empty(n))
            self.__dict__["_buf"] = b
        return b

    def _raise_input_error(self, code, row, point, slots, speed, wind, ang):
        if code == 1:
            ok = (slots >= 0) & (slots < self.capacity)
            bad = slots[~ok] if not np.all(ok) else slots[~self.active[slots]]
            raise ConfigError("slots", bad.tolist(), "slots returned by add()")
        if code == 2:
            _as_array("speed_mps", speed, slots.size, minimum=0.0)
        if code == 3:
            raise ConfigError("wind_speed_mps", f"{wind[row, point]} at row {row}, point {point}",
                              "finite wind speeds at every sample point the vehicle's class uses")
        _as_array("wind_angle_rad", ang, slots.size)
        raise ConfigError("advance", code, "valid inputs")   # not reached

def _as_array(name, value, n, minimum=None):
    """``value`` as a new float array of shape (n,) (a scalar is broadcast), checked finite and >= minimum."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != (n,):
        try:
            arr = np.broadcast_to(arr, (n,))
        except ValueError:
            raise ConfigError(name, f"array of shape {np.shape(value)}", f"a scalar or shape ({n},)") from None
    arr = arr.astype(float)
    if not np.isfinite(arr).all():
        raise ConfigError(name, float(arr[~np.isfinite(arr)][0]), "finite numbers")
    if minimum is not None and (arr < minimum).any():
        raise ConfigError(name, float(arr[arr < minimum][0]), f"numbers >= {minimum}")
    return arr
