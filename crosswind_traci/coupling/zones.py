"""Gust zones (docs/glossary.md, "Gust zones") and the edge table that finds vehicles in them cheaply.

A gust zone is a stretch of one carriageway, in chainage, on which the coupling simulates the lateral
dynamics of every vehicle. :func:`zones_from_gust_profile` makes zones from the local gust along a
carriageway: a zone opens where the gust reaches the activation speed and closes where it falls below
the activation speed minus a hysteresis (so a gust profile that hovers at the threshold does not chop the
road into many short zones), and each zone gets a run-in upstream (the vehicle is trimmed to the local
mean wind at the zone's start, so the run-in only has to let the sampled driver phase settle).

:class:`ZoneMap` lists, per SUMO edge (including junction-internal edges between consecutive edges of a
carriageway), the carriageway and the chainage of the edge's start. The coupling asks SUMO only for the
vehicles on these edges (their lanes' ``lane.getLastStepVehicleIDs``), never for every vehicle.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

#: default activation gust [m/s] (docs/glossary.md: chosen so that no vehicle class can protrude below it).
#: ``tests/coupling/test_coupling_zones.py`` checks it for every shipped class: a crosswind *step from
#: calm* to this speed, held 30 s, at 60-120 km/h and two
#: driver phases, each class with its own driver, moves no class's outline across a 3.6 m lane's marking.
#: The binding class is the empty box truck (0.55 m of margin, 0.24 m of it used at a 1 m/s step: it
#: protrudes from a ~2.3 m/s step; car 8.4, van 3.9, laden truck 4.2, coach 4.0 m/s), so the
#: zones cover all but calm road (tunnels) whenever there is wind; a step from calm is the worst case of
#: what a vehicle outside a zone could meet, since inside a zone it is trimmed to the local mean.
DEFAULT_ACTIVATION_GUST_MPS = 1.0


@dataclass(frozen=True)
class GustZone:
    """One gust zone: ``[start_chainage_m, end_chainage_m]`` of one carriageway (run-in included)."""

    name: str
    carriageway: str
    start_chainage_m: float
    end_chainage_m: float
    run_in_m: float = 0.0

    @property
    def length_m(self) -> float:
        return self.end_chainage_m - self.start_chainage_m


def zones_from_gust_profile(carriageway: str, chainage_m, gust_mps, *, activation_mps: float,
                            hysteresis_mps: float = 1.0, run_in_m: float = 100.0,
                            carriageway_length_m: float | None = None, prefix: str | None = None,
                            excluded=None) -> tuple[GustZone, ...]:
    """Zones where the local gust can exceed ``activation_mps``, with hysteresis and a run-in.

    Parameters
    ----------
    carriageway : str
        The carriageway's name.
    chainage_m, gust_mps : array_like, shape (n,)
        The local gust [m/s] at vehicle height along the carriageway (increasing chainage [m]).
    activation_mps : float
        A zone opens where the gust reaches it [m/s], and closes where it falls below
        ``activation_mps - hysteresis_mps``.
    hysteresis_mps : float
        [m/s]
    run_in_m : float
        Added upstream of each zone [m] (clipped at chainage 0); overlapping zones are merged.
    carriageway_length_m : float, optional
        Where a zone open at the last point ends [m] (default: the last chainage).
    prefix : str, optional
        The zones' names are ``{prefix}_z{i}`` (default: the carriageway's name).
    excluded : array_like of bool, shape (n,), optional
        Points that belong to no zone whatever the gust (docs/glossary.md: tunnels and fully sheltered
        sections); a zone closes where they begin. (The run-in of the next zone may reach back into them.)

    Returns
    -------
    tuple of GustZone
    """
    x = np.asarray(chainage_m, dtype=float)
    g = np.asarray(gust_mps, dtype=float).copy()
    if excluded is not None:
        g[np.asarray(excluded, dtype=bool)] = -np.inf
    if x.shape != g.shape or x.ndim != 1:
        raise ValueError("chainage_m and gust_mps must be 1-D arrays of the same length")
    end_all = float(x[-1]) if carriageway_length_m is None else float(carriageway_length_m)
    intervals: list[list[float]] = []
    inside = False
    start = 0.0
    for xi, gi in zip(x.tolist(), g.tolist()):
        if not inside and gi >= activation_mps:
            inside, start = True, xi
        elif inside and gi < activation_mps - hysteresis_mps:
            inside = False
            intervals.append([start, xi])
    if inside:
        intervals.append([start, end_all])
    merged: list[list[float]] = []
    for a, b in intervals:
        a = max(0.0, a - run_in_m)
        if merged and a <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], b)
        else:
            merged.append([a, b])
    prefix = prefix or carriageway
    return tuple(GustZone(f"{prefix}_z{i}", carriageway, a, b, run_in_m) for i, (a, b) in enumerate(merged))


class ZoneMap:
    """Zones plus the table of SUMO edges that touch them.

    Parameters
    ----------
    carriageways : sequence
        Objects with ``name``, ``edges``, ``edge_start_chainage_m``, ``edge_length_m`` and, optionally,
        ``gap_edges`` / ``gap_length_m`` (the junction-internal edge after each edge):
        :class:`crosswind_traci.network.site.Carriageway` fits.
    zones : sequence of GustZone
    """

    def __init__(self, carriageways, zones):
        self.carriageways = tuple(carriageways)
        self.cw_names = tuple(cw.name for cw in self.carriageways)
        self.zones = tuple(sorted(zones, key=lambda z: (z.carriageway, z.start_chainage_m)))
        for z in self.zones:
            if z.carriageway not in self.cw_names:
                raise ValueError(f"zone {z.name!r}: carriageway {z.carriageway!r} is not one of {self.cw_names}")
        # per carriageway: sorted zone starts/ends and the global zone index
        self._zstart, self._zend, self._zidx = {}, {}, {}
        for ci, name in enumerate(self.cw_names):
            idx = [i for i, z in enumerate(self.zones) if z.carriageway == name]
            self._zstart[ci] = np.array([self.zones[i].start_chainage_m for i in idx])
            self._zend[ci] = np.array([self.zones[i].end_chainage_m for i in idx])
            self._zidx[ci] = np.array(idx, dtype=int)
        #: edge id -> (carriageway index, chainage of the edge's start [m])
        self.edge_start: dict[str, tuple[int, float]] = {}
        for ci, cw in enumerate(self.carriageways):
            gaps = tuple(getattr(cw, "gap_edges", ()) or ())
            gap_len = tuple(getattr(cw, "gap_length_m", ()) or ())
            for k, edge in enumerate(cw.edges):
                a = float(cw.edge_start_chainage_m[k])
                b = a + float(cw.edge_length_m[k])
                if self._overlaps(ci, a, b):
                    self.edge_start[edge] = (ci, a)
                if k < len(gaps) and gaps[k]:
                    glen = float(gap_len[k]) if k < len(gap_len) else 0.0
                    if self._overlaps(ci, b, b + glen):
                        self.edge_start[gaps[k]] = (ci, b)
        #: the edges the coupling polls each step
        self.edges = tuple(self.edge_start)
        self._search = self._search_tables()

    def _overlaps(self, ci: int, a: float, b: float) -> bool:
        s, e = self._zstart[ci], self._zend[ci]
        return bool(np.any((s <= b) & (e >= a)))

    def locate(self, cw_index, chainage_m) -> np.ndarray:
        """Global zone index of each (carriageway, chainage), -1 outside every zone.

        Parameters
        ----------
        cw_index : array_like of int
            Carriageway of each position.
        chainage_m : array_like of float
            Chainage of each position [m].

        Returns
        -------
        ndarray of int
        """
        ci = np.asarray(cw_index, dtype=int)
        x = np.asarray(chainage_m, dtype=float)
        out = np.full(x.shape, -1, dtype=int)
        for c in np.unique(ci):
            m = ci == c
            s, e, idx = self._zstart[int(c)], self._zend[int(c)], self._zidx[int(c)]
            if s.size == 0:
                continue
            k = np.searchsorted(s, x[m], side="right") - 1
            ok = (k >= 0) & (x[m] <= e[np.clip(k, 0, None)])
            out[np.flatnonzero(m)[ok]] = idx[k[ok]]
        return out

    def _search_tables(self) -> tuple:
        """:meth:`locate`'s per-carriageway sorted zone starts, ends and global indices, concatenated, for
        the compiled search :func:`_locate_zones`: (starts, ends, index, offsets, counts)."""
        starts, ends, index, offsets, counts = [], [], [], [], []
        for name in self.cw_names:
            idx = [i for i, z in enumerate(self.zones) if z.carriageway == name]
            offsets.append(len(index))
            counts.append(len(idx))
            starts += [self.zones[i].start_chainage_m for i in idx]
            ends += [self.zones[i].end_chainage_m for i in idx]
            index += idx
        return (np.array(starts, dtype=float), np.array(ends, dtype=float), np.array(index, dtype=np.int64),
                np.array(offsets, dtype=np.int64), np.array(counts, dtype=np.int64))

    def locate_rows(self, cw_index, chainage_m, rows, out) -> None:
        """:meth:`locate` for some rows, in one compiled pass (the same comparisons), written into ``out``.

        Parameters
        ----------
        cw_index : ndarray of int64
            Carriageway of each position.
        chainage_m : ndarray of float
            Chainage of each position [m].
        rows : ndarray of int
            The rows to locate.
        out : ndarray of int64
            Receives the global zone index of each given row (-1 outside every zone); other rows are left
            as they are.
        """
        _locate_zones(cw_index, chainage_m, rows, *self._search, out)

    @classmethod
    def from_site(cls, site, zones):
        """The zone map of a site's carriageways.

        Parameters
        ----------
        site : Site
            The site (its ``carriageways``).
        zones : sequence of GustZone
            The zones.

        Returns
        -------
        ZoneMap
        """
        return cls(site.carriageways, zones)


@dataclass(frozen=True)
class ZoneEdges:
    """The SUMO side of a :class:`ZoneMap`: its edges as codes, and the lanes the coupling polls each step.

    Attributes
    ----------
    edges : tuple of str
        The zone edges (``ZoneMap.edges``); an edge's code is its index here.
    start_chainage_m : ndarray of float
        Chainage of each edge's start [m].
    carriageway : ndarray of int64
        Carriageway index of each edge.
    lane_width_m : ndarray of float
        Width of each edge's lane 0 [m] (the lanes of one edge are taken equally wide).
    lane_count : ndarray of int64
        Lanes of each edge.
    lane_ids : list of str
        Every lane of the zone edges, edge by edge: polled each step, so that a vehicle's lane index comes
        with its lane's list instead of one ``getLaneIndex`` call per vehicle.
    lane_edge, lane_index : ndarray of int64
        Edge code and lane index of each polled lane.
    zone : ndarray of int64
        Zone of each edge that lies wholly (its longest lane, + 1 m) in one zone, else -2 (the edge
        straddles a zone's end: its vehicles are located by chainage each step).
    """

    edges: tuple
    start_chainage_m: np.ndarray
    carriageway: np.ndarray
    lane_width_m: np.ndarray
    lane_count: np.ndarray
    lane_ids: list
    lane_edge: np.ndarray
    lane_index: np.ndarray
    zone: np.ndarray

    @classmethod
    def from_sumo(cls, zone_map: ZoneMap, traci_module) -> "ZoneEdges":
        """The zone edges' lanes as a running simulation has them.

        Parameters
        ----------
        zone_map : ZoneMap
            The zones and their edges.
        traci_module : module
            ``libsumo`` or ``traci`` (started): lane widths, counts and lengths.

        Returns
        -------
        ZoneEdges
        """
        edges = tuple(zone_map.edges)
        start = np.array([zone_map.edge_start[e][1] for e in edges], dtype=float)
        cw = np.array([zone_map.edge_start[e][0] for e in edges], dtype=np.int64)
        lane_width = np.array([float(traci_module.lane.getWidth(f"{e}_0")) for e in edges])
        lane_count = np.array([int(traci_module.edge.getLaneNumber(e)) for e in edges], dtype=np.int64)
        lanes = [(f"{e}_{k}", code, k) for code, e in enumerate(edges) for k in range(int(lane_count[code]))]
        zone = np.full(len(edges), -2, dtype=np.int64)
        for code, e in enumerate(edges):
            length = max(float(traci_module.lane.getLength(f"{e}_{k}")) for k in range(int(lane_count[code])))
            ends = zone_map.locate(np.array([cw[code]] * 2), np.array([start[code], start[code] + length + 1.0]))
            if ends[0] >= 0 and ends[0] == ends[1]:
                zone[code] = ends[0]
        return cls(edges, start, cw, lane_width, lane_count, [lane for lane, _, _ in lanes],
                   np.array([code for _, code, _ in lanes], dtype=np.int64),
                   np.array([k for _, _, k in lanes], dtype=np.int64), zone)


@njit(cache=True)
def _locate_zones(cw, chain, rows, starts, ends, index, offsets, counts, out):
    """``out[r]`` = ZoneMap.locate(cw[r], chain[r]) for the given rows (-1 outside every zone): the last zone
    of the carriageway starting at or before the chainage (``searchsorted(..., side="right") - 1``), if the
    chainage is not past its end. Same comparisons as ZoneMap.locate, without its per-call numpy work."""
    for r in rows:
        a = offsets[cw[r]]
        x = chain[r]
        lo = 0
        hi = counts[cw[r]]
        while lo < hi:
            mid = (lo + hi) // 2
            if starts[a + mid] <= x:
                lo = mid + 1
            else:
                hi = mid
        k = lo - 1
        out[r] = index[a + k] if k >= 0 and x <= ends[a + k] else -1
