"""The exposure table: vehicle distance and passages in the gust zones, by what they were exposed to.

One row of ``exposure.parquet`` per (vehicle class, zone, feature kind, local-mean wind bin, anemometer
bin), with the vehicle-km driven and the zone passages, so that event rates can be formed. Each coupled
step adds every zone vehicle's distance; the rows are keyed in one compiled pass (:func:`_exposure_keys`)
and summed by key in batches (:class:`ExposureTable`).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .local_mean import MAX_CLASSES

#: wind bins of the exposure table (local mean wind at vehicle height, and the anemometer's mean) [m/s]
WIND_BIN_WIDTH_MPS = 2.0

#: exposure rows collected before they are summed into the table (memory ~ 24 B a row)
EXPOSURE_FLUSH_ROWS = 200_000

#: anemometer bins a key of the exposure table can hold (bin + 1: 0 = no anemometer)
_ANEM_KEYS = 1 << 12


class ExposureTable:
    """Vehicle distance [m] and passages, summed by (class, zone, feature, local-mean bin, anemometer bin).

    Parameters
    ----------
    n_zones : int
        Number of gust zones of the run.
    n_features : int
        Number of feature labels (:attr:`FeatureLabels.names`).
    """

    def __init__(self, n_zones: int, n_features: int):
        self.n_zones = max(1, n_zones)
        self.n_features = n_features
        # integer key -> [vehicle_m, passages]; keys decode to (class, zone, feature, bin, anem bin)
        self._sums: dict[tuple, list[float]] = {}
        self._pending: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
        self._pending_rows = 0

    def add(self, slots, dist_m, passages, slot_cw, slot_cls, slot_zone, slot_chainage_m, means, labels,
            anemometer_mps: float, t_s: float) -> None:
        """Add the distance and passages of some vehicles (rows with neither are skipped).

        Parameters
        ----------
        slots : array_like of int
            The vehicles' slots (rows of the ``slot_*`` arrays).
        dist_m : array_like of float
            Distance each drove in its zone since the last call [m].
        passages : array_like of int
            Zone passages to count for each (1 at zone entry, else 0).
        slot_cw, slot_cls, slot_zone : ndarray of int64
            Carriageway, class code and zone of every slot.
        slot_chainage_m : ndarray of float
            Chainage of every slot [m].
        means : LocalMeanTables
            The local-mean tables (bin of each row; built here where missing).
        labels : FeatureLabels
            The feature labels (feature of each row).
        anemometer_mps : float
            The anemometer's mean at ``t_s`` [m/s] (NaN: none).
        t_s : float
            Simulation time [s].
        """
        slots = np.ascontiguousarray(slots, dtype=np.int64)
        dist_m = np.ascontiguousarray(dist_m, dtype=float)
        passages = np.ascontiguousarray(passages, dtype=np.int64)
        means.refresh(t_s)
        anem_key = 0 if math.isnan(anemometer_mps) else int(_bin_index(anemometer_mps)) + 1
        keys = np.empty(slots.size, np.int64)
        dist = np.empty(slots.size)
        count = np.empty(slots.size, np.int64)
        args = (slots, dist_m, passages, slot_cw, slot_cls, slot_zone, slot_chainage_m, means.offsets,
                means.values, labels.table, labels.offsets, labels.lengths, self.n_zones, self.n_features, anem_key,
                keys, dist, count)
        m = _exposure_keys(*args)
        if m < 0:  # a (carriageway, class) without its local-mean table yet: build it, then again
            means.build(slot_cw[slots] * MAX_CLASSES + slot_cls[slots])
            args = args[:8] + (means.values,) + args[9:]
            m = _exposure_keys(*args)
        if m == 0:
            return
        # collected, and summed by key every EXPOSURE_FLUSH_ROWS rows (one sort per many steps instead of
        # a sort and a Python loop over the keys every step)
        self._pending.append((keys[:m], dist[:m], count[:m]))
        self._pending_rows += m
        if self._pending_rows >= EXPOSURE_FLUSH_ROWS:
            self.flush()

    def flush(self) -> None:
        """Sum the collected rows by (key, anemometer bin) into the table."""
        if not self._pending:
            return
        keys = np.concatenate([p[0] for p in self._pending])
        dist = np.concatenate([p[1] for p in self._pending])
        passages = np.concatenate([p[2] for p in self._pending])
        self._pending = []
        self._pending_rows = 0
        uniq, inv = np.unique(keys, return_inverse=True)
        dsum = np.bincount(inv, weights=dist, minlength=uniq.size)
        psum = np.bincount(inv, weights=passages, minlength=uniq.size)
        for k, d, p in zip(uniq.tolist(), dsum.tolist(), psum.tolist()):
            key, anem = divmod(k, _ANEM_KEYS)
            acc = self._sums.setdefault((key, anem - 1), [0.0, 0])
            acc[0] += d
            acc[1] += int(p)

    def rows(self, class_names, zones, feature_names) -> list[dict]:
        """The table's rows: vehicle-km and passages by class, zone, direction, feature kind and wind bins.

        Parameters
        ----------
        class_names : sequence of str
            Crosswind class of each class code.
        zones : sequence of GustZone
            The zones, in the order of their codes.
        feature_names : sequence of str
            Label of each feature code.

        Returns
        -------
        list of dict
            The rows of ``exposure.parquet`` (without ``run_id``), sorted by key.
        """
        self.flush()
        nz, nf = self.n_zones, self.n_features
        rows = []
        for (key, anem_bin), (d, p) in sorted(self._sums.items()):
            b = key % 1000
            rest = key // 1000
            f = rest % nf
            rest //= nf
            z = rest % nz
            cls = rest // nz
            zone = zones[z]
            rows.append(dict(vehicle_class=class_names[cls], zone=zone.name, direction=zone.carriageway,
                             feature_kind=feature_names[f],
                             local_mean_bin_mps=(b + 0.5) * WIND_BIN_WIDTH_MPS,
                             anemometer_mean_mps=float("nan") if anem_bin < 0 else (anem_bin + 0.5) * WIND_BIN_WIDTH_MPS,
                             vehicle_km=d / 1000.0, passages=int(p)))
        return rows


def _bin_index(mean_mps):
    return np.floor(np.asarray(mean_mps, dtype=float) / WIND_BIN_WIDTH_MPS).astype(np.int64)


@njit(cache=True)
def _exposure_keys(slots, dist_m, passages, s_cw, s_cls, s_zone, s_chainage, mean_off, mean_concat, ftab,
                   ftab_off, ftab_len, n_zones, n_features, anem_key, keys, dist_out, pass_out):
    """The exposure rows of one call in one compiled pass: rows with distance or passages, each keyed
    ((class x zones + zone) x features + feature) x 1000 + local-mean bin, x _ANEM_KEYS + anemometer key.
    The feature and the local mean come from the 1 m tables at the chainage's metre (as
    :meth:`FeatureLabels.codes` / :meth:`LocalMeanTables.at`), the bin is floor(mean / WIND_BIN_WIDTH_MPS)
    in [0, 999]. Returns the number of rows written, or -1 if a (carriageway, class) has no local-mean table
    yet."""
    m = 0
    for r in range(slots.shape[0]):
        if not (dist_m[r] > 0.0 or passages[r] > 0):
            continue
        s = slots[r]
        cw = s_cw[s]
        off = mean_off[cw * MAX_CLASSES + s_cls[s]]
        if off < 0:
            return -1
        k = min(max(int(s_chainage[s]), 0), ftab_len[cw] - 1)
        b = int(math.floor(mean_concat[off + k] / WIND_BIN_WIDTH_MPS))
        b = min(max(b, 0), 999)
        key = ((s_cls[s] * n_zones + s_zone[s]) * n_features + ftab[ftab_off[cw] + k]) * 1000 + b
        keys[m] = key * _ANEM_KEYS + anem_key
        dist_out[m] = dist_m[r]
        pass_out[m] = passages[r]
        m += 1
    return m
