"""Tables of the local mean wind along the road, per carriageway and vehicle class, for the coupling's labels.

The exposure table bins every zone vehicle-step by the local mean wind at the vehicle's position and
height (docs/glossary.md, "local mean wind"), and every event records it: a value for every vehicle each
step. :class:`LocalMeanTables` answers that with a gather from 1 m tables (one per carriageway and class,
at the class's wind height), built from the wind source when first needed and rebuilt only when what the
local mean depends on changes (:data:`MEAN_TABLE_REFRESH_S`, the wind source's ``local_mean_key``).
"""
from __future__ import annotations

import numpy as np

#: the local-mean tables (exposure bins, event labels) are rebuilt this often [s of simulated time]
MEAN_TABLE_REFRESH_S = 60.0

#: most crosswind classes one run can hold (codes of the exposure and mean-wind tables)
MAX_CLASSES = 64


class LocalMeanTables:
    """1 m tables of the local mean wind [m/s] per (carriageway, class), keyed ``cw * MAX_CLASSES + class``.

    Parameters
    ----------
    wind : WindSource
        The run's wind (its ``local_mean_mps`` fills the tables).
    lengths : ndarray of int64
        Entries (metres of chainage) of each carriageway's table.

    Attributes
    ----------
    offsets : ndarray of int64
        Start of each (carriageway, class) table in :attr:`values`, -1 while it is not built.
    values : ndarray of float
        The built tables, concatenated [m/s].
    heights_m : list of float
        Wind height of each class code [m] (:meth:`add_class`).
    """

    def __init__(self, wind, lengths):
        self.wind = wind
        self.lengths = lengths
        self.heights_m: list[float] = []
        self._epoch = None
        self._key = object()  # what the tables were built for (never equal at first)
        self._table_epoch = None
        self.offsets = np.full(len(lengths) * MAX_CLASSES, -1, dtype=np.int64)
        self.values = np.zeros(0)

    def add_class(self, height_m: float) -> None:
        """Register the next class code and the height at which its wind is sampled.

        Parameters
        ----------
        height_m : float
            The class's wind height [m].
        """
        self.heights_m.append(height_m)

    def refresh(self, t_s: float) -> None:
        """Drop the tables when a new ``MEAN_TABLE_REFRESH_S`` epoch changes what they depend on.

        Parameters
        ----------
        t_s : float
            Simulation time [s].
        """
        epoch = int(t_s // MEAN_TABLE_REFRESH_S)
        if epoch == self._epoch:
            return
        # a wind source that names what its local mean depends on at a time (FieldWind: the storm's U10
        # and direction) keeps the tables while that stays the same (a steady storm: never rebuilt)
        key = self.wind.local_mean_key(epoch * MEAN_TABLE_REFRESH_S)
        self._epoch = epoch
        if key is not None and key == self._key:
            return
        self._key = key
        self._table_epoch = epoch
        self.offsets = np.full(len(self.lengths) * MAX_CLASSES, -1, dtype=np.int64)
        self.values = np.zeros(0)

    def build(self, codes) -> None:
        """Build the tables of the (carriageway, class) codes that have none yet.

        Parameters
        ----------
        codes : array_like of int
            ``cw * MAX_CLASSES + class`` codes.
        """
        missing = np.asarray(codes, dtype=np.int64)
        for c in np.unique(missing[self.offsets[missing] < 0]).tolist():
            cw, cls = divmod(c, MAX_CLASSES)
            n = int(self.lengths[cw])
            height = self.heights_m[cls]
            table = np.asarray(self.wind.local_mean_mps(np.full(n, cw), np.arange(n, dtype=float),
                                                        np.full(n, height),
                                                        self._table_epoch * MEAN_TABLE_REFRESH_S), dtype=float)
            self.offsets[c] = self.values.size
            self.values = np.concatenate([self.values, table])

    def at(self, cw_index, class_code, chainage_m, t_s: float) -> np.ndarray:
        """Local mean wind at positions, from the 1 m tables (the metre each chainage lies in).

        Parameters
        ----------
        cw_index : ndarray of int64
            Carriageway of each position.
        class_code : ndarray of int64
            Class code of each vehicle.
        chainage_m : ndarray of float
            Chainage of each position [m].
        t_s : float
            Simulation time [s].

        Returns
        -------
        ndarray of float
            Local mean wind [m/s].
        """
        self.refresh(t_s)
        code = cw_index * MAX_CLASSES + class_code
        if (self.offsets[code] < 0).any():
            self.build(code)
        off = self.offsets[code]
        k = np.clip(chainage_m.astype(np.int64), 0, self.lengths[cw_index] - 1)
        return self.values[off + k]
