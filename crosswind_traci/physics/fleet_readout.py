"""What the coupling reads from a ``Fleet`` after each ``advance`` call: the vehicles' state, outputs, running
peaks, event quantities and incidents, per slot (docs/physics.md, "What the coupling reads").

:class:`FleetReadout` is the read side of ``fleet.Fleet`` (a base class: it reads the arrays ``Fleet``
owns). Every array is indexed by slot; read it at the slots returned by ``Fleet.add``.

Event quantities (docs/glossary.md, "Events"; levels and the hold time in ``incidents.py``):

- ``peak_axle_ltr``: the largest axle load transfer ratio over the last call (its sub-step ends and its
  start) [-]: >= 0.9 an LTR warning, >= 1 a wheel lift;
- ``vehicle_ltr``: the vehicle's load transfer ratio (the wheel loads of each side summed over the axles)
  at the end of the last call [-], and ``peak_vehicle_ltr`` its largest over the call;
- ``friction_use``: the axles' largest friction utilisation over the last call [-]: >= ``SLIDE_FRACTION``
  an axle at its friction limit (a sideslip warning while shorter than the hold);
- ``lift_hold_s``, ``slide_hold_s``: how long each incident condition has held at the end of the call [s];
- ``incident``: the regime code ``LIFTED`` (lift-off) or ``SIDESLIP`` (sideslip), else 0; ``incident_time_s``
  the vehicle time at which the hold completed (NaN: none). After an incident the vehicle is frozen.
"""
from __future__ import annotations

import numpy as np

from . import columns as C

#: the regime names indexed by status code (``FleetReadout.regime`` looks them up in one step)
_REGIME_NAMES = np.array([C.REGIMES[k] for k in range(len(C.REGIMES))], dtype=object)


class FleetReadout:
    """The per-slot read interface of ``Fleet`` (module docstring). Arrays are views over every slot."""

    @property
    def load_transfer_ratio(self):
        """The axles' largest load transfer ratio per slot at the end of the last ``advance`` call [-]."""
        return self.outs[:, C.O_LTR]

    @property
    def lateral_accel_mps2(self):
        """Body-frame lateral acceleration per slot [m/s^2, positive left]."""
        return self.outs[:, C.O_AY]

    @property
    def road_wheel_angle_rad(self):
        """Road-wheel steer angle per slot [rad, positive left]."""
        return self.outs[:, C.O_DT]

    @property
    def peak_abs_offset_m(self):
        """Largest |lateral offset| over the sub-steps of the last ``advance`` call [m]."""
        return self.outs[:, C.O_PKY]

    @property
    def peak_abs_yaw_rate_radps(self):
        """Largest |yaw rate| over the sub-steps of the last ``advance`` call [rad/s]."""
        return self.outs[:, C.O_PKR]

    @property
    def peak_load_transfer_ratio(self):
        """Largest axle load transfer ratio over the sub-steps of the last ``advance`` call [-]."""
        return self.outs[:, C.O_PKL]

    @property
    def peak_axle_ltr(self):
        """Largest axle load transfer ratio over the last call [-] (the same as ``peak_load_transfer_ratio``)."""
        return self.outs[:, C.O_PKL]

    @property
    def vehicle_ltr(self):
        """The vehicle's load transfer ratio (all axles together) at the end of the last call [-]."""
        return self.outs[:, C.O_VLTR]

    @property
    def peak_vehicle_ltr(self):
        """Largest vehicle load transfer ratio over the last call [-]."""
        return self.outs[:, C.O_PKV]

    @property
    def friction_use(self):
        """The axles' largest friction utilisation over the last call [-] (|Fy| / peak force of the axle)."""
        return self.outs[:, C.O_PKF]

    @property
    def lift_hold_s(self):
        """How long the vehicle's load transfer ratio has been >= 1 at the end of the last call [s]."""
        return self.holds[:, 0]

    @property
    def slide_hold_s(self):
        """How long an axle has been at its friction limit at the end of the last call [s]."""
        return self.holds[:, 1]

    @property
    def incident(self):
        """The incident regime code per slot: ``columns.LIFTED``, ``columns.SIDESLIP``, or 0 (none)."""
        st = self.status
        return np.where((st == C.LIFTED) | (st == C.SIDESLIP), st, 0).astype(np.int8)

    @property
    def incident_time_s(self):
        """The vehicle time of its incident (the hold completed; the state frozen there) [s]; NaN: none."""
        return self.freeze_time_s

    @property
    def lifted(self):
        """Per slot: frozen by a lift-off (vehicle load transfer ratio >= 1 held ``INCIDENT_HOLD_S``)."""
        return self.status == C.LIFTED

    @property
    def sideslip(self):
        """Per slot: frozen by a sideslip (an axle at its friction limit held ``INCIDENT_HOLD_S``)."""
        return self.status == C.SIDESLIP

    @property
    def frozen(self):
        """Per slot: an incident (lift-off or sideslip); the state is held as it was at ``freeze_time_s``."""
        return (self.status == C.LIFTED) | (self.status == C.SIDESLIP)

    def regime(self, slots) -> np.ndarray:
        """The regime of each slot.

        Parameters
        ----------
        slots : array of int
            Slots returned by ``Fleet.add``.

        Returns
        -------
        ndarray of str
            'full', 'low-speed', 'lifted' (lift-off) or 'sideslip' per slot.
        """
        return _REGIME_NAMES[self.status[np.asarray(slots)]]

    def steering_wheel_angle_rad(self, slots=None) -> np.ndarray:
        """The steering-wheel angle A = dc / n at the speed of the last step.

        Parameters
        ----------
        slots : array of int, optional
            Slots returned by ``Fleet.add`` (default: every occupied slot).

        Returns
        -------
        ndarray
            A per slot [rad, positive left].
        """
        slots = np.flatnonzero(self.active) if slots is None else np.asarray(slots)
        return self.state[slots, C.DC] / self._n_ratio(slots, self.speed_mps[slots])

    def class_name(self, slots) -> list[str]:
        """The vehicle class of each slot.

        Parameters
        ----------
        slots : array of int
            Slots returned by ``Fleet.add``.

        Returns
        -------
        list of str
            Class names.
        """
        return [self._class_names[c] for c in self.cls[np.asarray(slots)]]

    def snapshot(self, slots) -> dict[str, np.ndarray]:
        """The coupling's per-vehicle view of the slots after an ``advance`` call, as copies.

        Parameters
        ----------
        slots : array of int
            Slots returned by ``Fleet.add``.

        Returns
        -------
        dict of str to ndarray
            lateral_offset_m, yaw_angle_rad, yaw_rate_radps, lateral_accel_mps2, load_transfer_ratio and
            peak_load_transfer_ratio (= peak_axle_ltr), the running peaks of |offset| and |yaw rate|,
            steering_wheel_angle_rad, the event quantities peak_axle_ltr, vehicle_ltr, peak_vehicle_ltr,
            friction_use, lift_hold_s, slide_hold_s, incident and incident_time_s (module docstring), the
            lifted and sideslip flags, regime and freeze_time_s.
        """
        slots = np.asarray(slots, np.int64)
        return {
            "lateral_offset_m": self.state[slots, C.Y].copy(),
            "yaw_angle_rad": self.state[slots, C.PSI].copy(),
            "yaw_rate_radps": self.state[slots, C.R].copy(),
            "lateral_accel_mps2": self.outs[slots, C.O_AY].copy(),
            "load_transfer_ratio": self.outs[slots, C.O_LTR].copy(),
            "peak_load_transfer_ratio": self.outs[slots, C.O_PKL].copy(),
            "peak_abs_offset_m": self.outs[slots, C.O_PKY].copy(),
            "peak_abs_yaw_rate_radps": self.outs[slots, C.O_PKR].copy(),
            "steering_wheel_angle_rad": self.steering_wheel_angle_rad(slots),
            "peak_axle_ltr": self.outs[slots, C.O_PKL].copy(),
            "vehicle_ltr": self.outs[slots, C.O_VLTR].copy(),
            "peak_vehicle_ltr": self.outs[slots, C.O_PKV].copy(),
            "friction_use": self.outs[slots, C.O_PKF].copy(),
            "lift_hold_s": self.holds[slots, 0].copy(),
            "slide_hold_s": self.holds[slots, 1].copy(),
            "incident": self.incident[slots],
            "incident_time_s": self.freeze_time_s[slots].copy(),
            "lifted": self.status[slots] == C.LIFTED,
            "sideslip": self.status[slots] == C.SIDESLIP,
            "regime": self.regime(slots),
            "freeze_time_s": self.freeze_time_s[slots].copy(),
        }
