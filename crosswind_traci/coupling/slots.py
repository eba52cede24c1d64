"""The coupling's book-keeping of the vehicles in zones: one array per quantity, one entry per Fleet slot.

The physics state of a vehicle lives in the Fleet's slot; what the coupling knows of it besides (where SUMO
has it, its lateral offsets, its vType's size, its body's wind sample points) lives in the same slot of
:class:`SlotArrays`, so that a step reads and writes every zone vehicle with one gather or scatter per
quantity.
"""
from __future__ import annotations

import numpy as np

#: per-slot arrays and their types: carriageway, edge code, lane index, zone, class code, chainage [m],
#: lateral offset now and one step before [m], vType length, width, height [m], speed [m/s], and the user's
#: laneChangeMode (-1: not changed)
SLOT_FIELDS = {"cw": np.int64, "edge": np.int64, "lane": np.int64, "zone": np.int64, "cls": np.int64,
               "chainage_m": float, "offset_m": float, "prev_offset_m": float, "length_m": float,
               "width_m": float, "height_m": float, "speed_mps": float, "lc_mode": np.int64}


class SlotArrays:
    """One array per quantity of :data:`SLOT_FIELDS` (attributes of those names), indexed by Fleet slot.

    Parameters
    ----------
    capacity : int
        Slots to start with (grown as the Fleet's slots grow).

    Attributes
    ----------
    points : ndarray of float, shape (capacity, P), or None
        The body's wind sample points behind the front bumper of each slot [m] (constant per vehicle:
        cached at zone entry), NaN past a class's own points; None until the first entry gives P.
    """

    def __init__(self, capacity: int = 256):
        self.capacity = 0
        self.points = None
        self.grow(capacity)

    def grow(self, need: int) -> None:
        """Make room for slots ``0 .. need - 1`` (at least doubling), keeping the values.

        Parameters
        ----------
        need : int
            Slots needed.
        """
        if need <= self.capacity:
            return
        cap = max(need, 2 * self.capacity)
        for name, dtype in SLOT_FIELDS.items():
            new = np.zeros(cap, dtype=dtype)
            if self.capacity:
                new[:self.capacity] = getattr(self, name)
            setattr(self, name, new)
        self._grow_points(cap)
        self.capacity = cap

    def set_points(self, slots, points) -> None:
        """Cache the body sample points of vehicles that enter.

        Parameters
        ----------
        slots : ndarray of int64
            Their slots.
        points : ndarray of float, shape (len(slots), P)
            ``Fleet.body_sample_points_m`` of those slots [m].
        """
        if self.points is None:
            self._grow_points(self.capacity, points.shape[1])
        self.points[slots] = points

    def _grow_points(self, cap: int, width: int | None = None):
        old = self.points
        if width is None:
            if old is None:
                return
            width = old.shape[1]
        points = np.full((cap, width), np.nan)
        if old is not None:
            points[:old.shape[0]] = old
        self.points = points
