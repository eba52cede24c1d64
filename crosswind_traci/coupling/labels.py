"""Feature labels of events and exposure: which site feature governs the wind at each metre of road.

Every event and every exposure row carries the ``feature_kind`` of the place it happened (``open_road``,
``barrier``, ``tunnel_exit``, ...). The labels are looked up in a table of one code per metre of chainage
per carriageway (:class:`FeatureLabels`), built once per run from the site's features. Where features
overlap the label is the one that governs the wind there, by :data:`FEATURE_LABEL_PRIORITY`; terms in
docs/glossary.md ("Gust zones", site features).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: which feature labels a stretch where features overlap (first = strongest): the one that governs
#: the wind there
FEATURE_LABEL_PRIORITY = ("tunnel", "barrier_end", "barrier", "bridge_tower", "tunnel_exit", "tunnel_entrance", "cutting",
                          "valley_gap", "wind_section")


@dataclass(frozen=True)
class FeatureLabels:
    """The feature label of every metre of chainage of each carriageway, as integer codes.

    Attributes
    ----------
    names : tuple of str
        Label of each code (code 0: ``open_road``).
    table : ndarray of int64
        The carriageways' tables, concatenated: carriageway ``c``'s metre ``k`` has the code
        ``table[offsets[c] + k]``.
    offsets : ndarray of int64
        Start of each carriageway's table in ``table``.
    lengths : ndarray of int64
        Number of metres (entries) of each carriageway's table: its length + 2.
    """

    names: tuple[str, ...]
    table: np.ndarray
    offsets: np.ndarray
    lengths: np.ndarray

    @classmethod
    def from_features(cls, features, carriageways) -> "FeatureLabels":
        """Build the table from site features.

        Where features overlap, the label is the one that governs the wind there, by
        :data:`FEATURE_LABEL_PRIORITY` (a barrier inside a valley gap is labelled ``barrier``). The inside
        of a tunnel (``tunnel_entrance``: portal to portal + length) is labelled ``tunnel``; its approach
        ramp keeps ``tunnel_entrance``. A barrier's recovery stretches inside each end (where the wind
        comes back to the open road's) are labelled ``barrier_end``, so ``barrier`` is full shelter.

        Parameters
        ----------
        features : sequence of Feature
            Site features (``kind``, ``carriageway``, ``start_chainage_m``, ``end_chainage_m`` [m]; tunnel
            entrances ``chainage_m`` and ``length_m``, barriers ``recovery_length_m`` [m]).
        carriageways : sequence of Carriageway
            The carriageways, in the coupling's order (``name``; ``length_m`` [m], or the edges' chainages
            and lengths).

        Returns
        -------
        FeatureLabels
        """
        names = ["open_road"]
        spans = []  # (priority, carriageway, start, end, label)
        for f in features:
            spans.append((f.kind, f.carriageway, f.start_chainage_m, f.end_chainage_m))
            if f.kind == "tunnel_entrance":
                spans.append(("tunnel", f.carriageway, f.chainage_m, f.chainage_m + f.length_m))
            if f.kind == "barrier":  # the recovery stretches inside each end are not full shelter
                r = min(float(getattr(f, "recovery_length_m", 0.0)), 0.5 * f.length_m)
                spans.append(("barrier_end", f.carriageway, f.start_chainage_m, f.start_chainage_m + r))
                spans.append(("barrier_end", f.carriageway, f.end_chainage_m - r, f.end_chainage_m))
        rank = {k: i for i, k in enumerate(FEATURE_LABEL_PRIORITY)}
        spans.sort(key=lambda sp: -rank.get(sp[0], len(rank)))  # lowest priority first, overwritten later
        tables, offsets, off = [], [], 0
        for cw in carriageways:
            length = float(getattr(cw, "length_m", 0.0) or (cw.edge_start_chainage_m[-1] + cw.edge_length_m[-1]))
            table = np.zeros(int(length) + 2, dtype=np.int64)
            for kind, cw_name, a, b in spans:
                if cw_name != cw.name:
                    continue
                if kind not in names:
                    names.append(kind)
                ia, ib = max(0, int(round(a))), min(table.size, int(round(b)))
                table[ia:ib] = names.index(kind)
            tables.append(table)
            offsets.append(off)
            off += table.size
        return cls(tuple(names), np.concatenate(tables) if tables else np.zeros(1, np.int64),
                   np.array(offsets, dtype=np.int64), np.array([t.size for t in tables], dtype=np.int64))

    def codes(self, cw_index, chainage_m) -> np.ndarray:
        """The label codes at positions (the metre each chainage lies in, clipped to the table).

        Parameters
        ----------
        cw_index : array_like of int
            Carriageway of each position (index into the coupling's carriageways).
        chainage_m : array_like of float
            Chainage of each position [m].

        Returns
        -------
        ndarray of int64
            Codes into :attr:`names`.
        """
        cw = np.asarray(cw_index, dtype=np.int64)
        k = np.clip(np.asarray(chainage_m, dtype=float).astype(np.int64), 0, self.lengths[cw] - 1)
        return self.table[self.offsets[cw] + k]
