"""The built SUMO network (``NAME.net.xml``) as the site needs it: edges, lanes, connections, driving side.

:func:`read_network_geometry` reads the network with sumolib (``sumolib.net.readNet``, internal edges
included) into small frozen dataclasses: every edge with its lanes (length, width, speed limit, shape) and
its road attributes (type, priority, name, params: where OpenStreetMap's ``tunnel`` and ``bridge`` tags
end up), every connection with its via lane, whether the network drives on the left, and its
geo-reference (:class:`~crosswind_traci.network.georef.GeoReference`). The values are the ``.net.xml``'s
attributes parsed with ``float``, as SUMO wrote them.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
import xml.sax
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import sumolib

from ..errors import ConfigError
from .georef import GeoReference

__all__ = ["Connection", "EdgeGeometry", "LaneGeometry", "NetworkGeometry", "read_network_geometry"]


@dataclass(frozen=True)
class LaneGeometry:
    """One lane of a SUMO network: id, index (0 = outermost lane; on the left in a left-hand net)."""

    lane_id: str
    index: int
    length_m: float
    width_m: float
    speed_mps: float
    shape_xy_m: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class EdgeGeometry:
    """One edge of a SUMO network with its lanes (index order) and road attributes.

    Attributes
    ----------
    edge_id, from_node, to_node : str
        Ids (an internal edge names no nodes: ``""``).
    internal : bool
        A junction-internal edge (``function="internal"``).
    lanes : tuple of LaneGeometry
        In index order.
    edge_type : str
        The edge's ``type`` (``"highway.motorway"`` in an OpenStreetMap import; ``""`` when none).
    priority : int
        The edge's ``priority`` (SUMO: -1 when none).
    name : str
        The street name (``""`` when none).
    params : tuple of (str, str)
        The edge's ``<param>`` entries (key, value), sorted by key.
    """

    edge_id: str
    from_node: str
    to_node: str
    internal: bool
    lanes: tuple[LaneGeometry, ...]
    edge_type: str = ""
    priority: int = -1
    name: str = ""
    params: tuple[tuple[str, str], ...] = ()

    @property
    def length_m(self) -> float:
        """Edge length as SUMO uses it for positions (the length of lane 0; all lanes share it)."""
        return self.lanes[0].length_m

    @property
    def lane_widths_m(self) -> tuple[float, ...]:
        """Width of each lane in index order [m] (SUMO's 3.2 m default where the network gives none)."""
        return tuple(ln.width_m for ln in self.lanes)

    def param(self, key: str, default: str = "") -> str:
        """The value of one of the edge's ``<param>`` entries.

        Parameters
        ----------
        key : str
            The param's key (``"tunnel"``).
        default : str, optional
            Returned when the edge has no such param.
        """
        return dict(self.params).get(key, default)

    def centre_shape_xy_m(self) -> np.ndarray:
        """The carriageway centreline of this edge: the mean of its outermost lanes' shapes, (n, 2)."""
        first = np.asarray(self.lanes[0].shape_xy_m, dtype=float)
        last = np.asarray(self.lanes[-1].shape_xy_m, dtype=float)
        if first.shape == last.shape:
            return 0.5 * (first + last)
        return first  # lanes with different vertex counts (rare): fall back to lane 0


@dataclass(frozen=True)
class Connection:
    """One connection of the network: from a lane of one edge to a lane of the next, via an internal lane.

    Attributes
    ----------
    from_edge, to_edge : str
    from_lane, to_lane : int
        Lane indices.
    via_lane : str or None
        The junction-internal lane it crosses (None when there is none).
    """

    from_edge: str
    to_edge: str
    from_lane: int
    to_lane: int
    via_lane: str | None


@dataclass(frozen=True)
class NetworkGeometry:
    """The parts of a built SUMO network that the site needs: edges, lanes, connections, lefthand, location.

    Attributes
    ----------
    file : str
        The ``.net.xml``.
    lefthand : bool
        The network drives on the left (netconvert ``--lefthand``; lane 0 is then the left lane).
    edges : dict of str to EdgeGeometry
        In the file's order, internal edges included.
    connections : tuple of Connection
    geo : GeoReference
        The ``<location>`` element: offset, boundaries, projection.
    """

    file: str
    lefthand: bool
    edges: dict[str, EdgeGeometry]
    connections: tuple[Connection, ...]
    geo: GeoReference = GeoReference()

    @property
    def driving_side(self) -> str:
        """``"left"`` or ``"right"``: the side of the road the network drives on."""
        return "left" if self.lefthand else "right"

    def lane(self, lane_id: str) -> LaneGeometry:
        """The lane ``EDGE_INDEX`` (internal lanes included).

        Parameters
        ----------
        lane_id : str
            A SUMO lane id (``"EB_valley_0"``, ``":J3_0_1"``).
        """
        edge_id, _, index = lane_id.rpartition("_")
        return self.edges[edge_id].lanes[int(index)]


def _net_header(net_file: Path) -> tuple[bool, GeoReference]:
    """The ``<net>`` element's ``lefthand`` (sumolib does not keep it) and the ``<location>`` element."""
    lefthand, geo = False, GeoReference(file=str(net_file))
    for _, elem in ET.iterparse(net_file, events=("start",)):
        if elem.tag == "net":
            lefthand = elem.get("lefthand", "false") == "true"
        elif elem.tag == "location":
            geo = GeoReference(elem.get("netOffset", "0.00,0.00"), elem.get("convBoundary", ""),
                               elem.get("origBoundary", ""), elem.get("projParameter", "!"), str(net_file))
            break
        elif elem.tag in ("edge", "junction"):  # no <location>: netconvert writes it before the edges
            break
    return lefthand, geo


def read_network_geometry(net_file: str | Path) -> NetworkGeometry:
    """Read the edges (internal ones included), lanes and connections of a built SUMO network.

    Parameters
    ----------
    net_file : str or Path
        The ``.net.xml``.

    Returns
    -------
    NetworkGeometry
        Edges in the file's order, lanes in index order, connections grouped by their from-edge (in the
        file's order within each pair of edges).

    Raises
    ------
    ConfigError
        The file does not exist or is not XML.
    """
    net_file = Path(net_file)
    if not net_file.is_file():
        raise ConfigError("site.network", str(net_file), "an existing .net.xml (run `crosswind build-nets`)")
    try:
        net = sumolib.net.readNet(str(net_file), withInternal=True, withFoes=False)
    except (ET.ParseError, xml.sax.SAXException) as exc:  # sumolib reads with SAX
        raise ConfigError("site.network", str(net_file), f"a SUMO network file, XML ({exc})") from None
    edges: dict[str, EdgeGeometry] = {}
    connections: list[Connection] = []
    for e in net.getEdges(withInternal=True):
        internal = e.getFunction() != ""
        lanes = tuple(
            LaneGeometry(
                lane_id=ln.getID(),
                index=k,
                length_m=ln.getLength(),
                width_m=ln.getWidth(),  # SUMO's default lane width 3.2 m when the net gives none
                speed_mps=ln.getSpeed(),
                shape_xy_m=tuple((x, y) for x, y in ln.getShape()),
            )
            for k, ln in enumerate(e.getLanes())
        )
        edges[e.getID()] = EdgeGeometry(
            edge_id=e.getID(),
            from_node="" if internal else e.getFromNode().getID(),  # an internal edge names no nodes
            to_node="" if internal else e.getToNode().getID(),
            internal=internal,
            lanes=lanes,
            edge_type="" if internal else (e.getType() or ""),
            priority=-1 if internal else int(e.getPriority()),
            name="" if internal else (e.getName() or ""),
            params=tuple(sorted(e.getParams().items())),
        )
        for conns in e.getOutgoing().values():
            connections.extend(
                Connection(e.getID(), c.getTo().getID(), c.getFromLane().getIndex(), c.getToLane().getIndex(),
                           c.getViaLaneID() or None)
                for c in conns)
    lefthand, geo = _net_header(net_file)
    return NetworkGeometry(file=str(net_file), lefthand=lefthand, edges=edges, connections=tuple(connections),
                           geo=geo)
