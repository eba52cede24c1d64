"""Write the plain-XML sources of the expressway network (expressway.nod/.edg/.con.xml).

The committed XML files are the sources that ``crosswind build-nets`` feeds to netconvert; this script
is how they were made, kept so that the alignment can be changed in one place and regenerated:

    .venv/bin/python sumo_nets/expressway/make_sources.py

Layout (station = distance along the common road axis, m; EB runs with it, WB against it):

    0     800        2600    3400     4200   4700          6100   6800        8400   9200 9450 9950 10200       12600
    | open | tunnel W  | valley | cutting | appr |  bridge main | appr | tunnel E |hill | IC decel/mid/accel | plain |
                        embankment                 towers at 5000 and 5800

The axis runs east (+x) with gentle curves (radii 2500-5000 m, a 100 km/h expressway: Japanese
standard minimum radius 460 m, desirable >= 700 m), so the wind's angle to the road changes along it.
Each carriageway is offset from the axis by half the median (1.5 m, assumption) plus half its two
3.6 m lanes; driving on the left (netconvert lefthand): EB on the north side (left of +x), WB south.
At the interchange the main line has a 250 m deceleration lane before each off-ramp and a 250 m
acceleration lane after each on-ramp, both on the left (the slow side in Japan); ramps lead to a local
road that crosses over the expressway.
"""
from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent

# seed paper (Maruyama & Yamazaki 2006, on Fig. 12): "In Japan, the width of a single lane of expressways is 3.6 m"
LANE_WIDTH_M = 3.6
MEDIAN_M = 3.0              # assumption: narrow median with a guard rail
MAIN_SPEED_MPS = 100 / 3.6  # 100 km/h
RAMP_SPEED_MPS = 60 / 3.6   # ramp design speed 60 km/h (assumption; Japanese IC ramps 40-60 km/h)
LOCAL_SPEED_MPS = 60 / 3.6  # assumption: Japan's 60 km/h limit on general roads without signs (diverted traffic only)

# (station_start, station_end, signed radius [m]; + = curving left, None = straight)
ALIGNMENT = [
    (0, 800, None),
    (800, 1800, 4000.0),
    (1800, 3400, None),
    (3400, 4200, -2500.0),
    (4200, 6100, None),
    (6100, 6800, 3000.0),
    (6800, 8400, -5000.0),
    (8400, 10200, None),
    (10200, 11400, 4000.0),
    (11400, 12600, None),
]

# main-line sections between nodes: (name, station_start, station_end, lanes in the EB sense)
SECTIONS = [
    ("approach_west", 0, 800),
    ("tunnel_west", 800, 2600),
    ("valley", 2600, 3400),
    ("cutting", 3400, 4200),
    ("bridge_approach_west", 4200, 4700),
    ("bridge_main", 4700, 6100),
    ("bridge_approach_east", 6100, 6800),
    ("tunnel_east", 6800, 8400),
    ("hillside", 8400, 9200),
    ("ic_west", 9200, 9450),   # EB: deceleration lane; WB: acceleration lane
    ("ic_mid", 9450, 9950),
    ("ic_east", 9950, 10200),  # EB: acceleration lane; WB: deceleration lane
    ("plain_east", 10200, 12600),
]
EB_NAMES = {"ic_west": "ic_decel", "ic_east": "ic_accel"}
WB_NAMES = {"ic_west": "ic_accel", "ic_east": "ic_decel"}


def axis_point(station: float) -> tuple[float, float, float]:
    """(x, y, heading [rad, math angle from +x]) of the road axis at a station."""
    x, y, th = 0.0, 0.0, 0.0
    for s0, s1, radius in ALIGNMENT:
        ds = min(station, s1) - s0
        if ds <= 0:
            break
        if radius is None:
            x += ds * math.cos(th)
            y += ds * math.sin(th)
        else:
            dth = ds / radius
            x += radius * (math.sin(th + dth) - math.sin(th))
            y -= radius * (math.cos(th + dth) - math.cos(th))
            th += dth
        if station <= s1:
            break
    return x, y, th


def offset_point(station: float, offset_m: float) -> tuple[float, float]:
    """A point offset to the left of the axis direction (+) or to the right (-)."""
    x, y, th = axis_point(station)
    return x - offset_m * math.sin(th), y + offset_m * math.cos(th)


def offset_shape(s0: float, s1: float, offset_m: float, spacing_m: float = 50.0) -> list[tuple[float, float]]:
    n = max(1, int(math.ceil(abs(s1 - s0) / spacing_m)))
    return [offset_point(s0 + (s1 - s0) * k / n, offset_m) for k in range(n + 1)]


def fmt(points) -> str:
    return " ".join(f"{x:.2f},{y:.2f}" for x, y in points)


def main() -> None:
    cw_offset = 0.5 * MEDIAN_M + LANE_WIDTH_M          # centre of a 2-lane carriageway from the axis
    cw3_offset = cw_offset + 0.5 * LANE_WIDTH_M         # centre of a 3-lane (added lane outside)
    stations = sorted({s for _, a, b in SECTIONS for s in (a, b)})
    nodes, edges, cons = [], [], []
    for s in stations:
        for side, sign in (("EB", 1.0), ("WB", -1.0)):
            x, y = offset_point(s, sign * cw_offset)
            nodes.append(f'    <node id="{side}_n{s}" x="{x:.2f}" y="{y:.2f}" type="priority"/>')
    for name, a, b in SECTIONS:
        three = name in ("ic_west", "ic_east")
        # EB: with the axis, on its left; WB: against it, on its right
        for side, sign, frm, to, names in (("EB", 1.0, a, b, EB_NAMES), ("WB", -1.0, b, a, WB_NAMES)):
            lanes = 3 if three else 2
            off = sign * (cw3_offset if three else cw_offset)
            eid = f"{side}_{names.get(name, name)}"
            kind = "main3" if three else "main"
            edges.append(
                f'    <edge id="{eid}" from="{side}_n{frm}" to="{side}_n{to}" type="{kind}" numLanes="{lanes}" '
                f'shape="{fmt(offset_shape(frm, to, off))}"/>'
            )
    # interchange: ramps and the local road. North side (EB ramps), south side (WB ramps).
    ic_s = 9700.0
    for side, sign in (("north", 1.0), ("south", -1.0)):
        x, y = offset_point(ic_s, sign * 180.0)
        nodes.append(f'    <node id="IC_{side}" x="{x:.2f}" y="{y:.2f}" type="priority"/>')
        x, y = offset_point(ic_s, sign * 900.0)
        nodes.append(f'    <node id="local_{side}_end" x="{x:.2f}" y="{y:.2f}" type="priority"/>')
    # EB off-ramp: diverges at 9450 on the left (north), curves out to IC_north
    def ramp(s_from, s_to, off_from, off_to, n=8):
        # a smooth S between the carriageway (at s_from, off_from) and the IC node (at s_to, off_to)
        pts = []
        for k in range(n + 1):
            t = k / n
            s = s_from + (s_to - s_from) * t
            o = off_from + (off_to - off_from) * (3 * t * t - 2 * t ** 3)
            pts.append(offset_point(s, o))
        return pts
    edges.append(f'    <edge id="EB_off_ramp" from="EB_n9450" to="IC_north" type="ramp" '
                 f'shape="{fmt(ramp(9450, ic_s - 20, cw_offset, 180.0))}"/>')
    edges.append(f'    <edge id="EB_on_ramp" from="IC_north" to="EB_n9950" type="ramp" '
                 f'shape="{fmt(ramp(ic_s + 20, 9950, 180.0, cw_offset))}"/>')
    edges.append(f'    <edge id="WB_off_ramp" from="WB_n9950" to="IC_south" type="ramp" '
                 f'shape="{fmt(ramp(9950, ic_s + 20, -cw_offset, -180.0))}"/>')
    edges.append(f'    <edge id="WB_on_ramp" from="IC_south" to="WB_n9450" type="ramp" '
                 f'shape="{fmt(ramp(ic_s - 20, 9450, -180.0, -cw_offset))}"/>')
    # local road: local_north_end - IC_north - (over the expressway) - IC_south - local_south_end
    for a, b, eid in (("local_north_end", "IC_north", "local_north_in"), ("IC_north", "local_north_end", "local_north_out"),
                      ("local_south_end", "IC_south", "local_south_in"), ("IC_south", "local_south_end", "local_south_out"),
                      ("IC_north", "IC_south", "local_cross_southbound"), ("IC_south", "IC_north", "local_cross_northbound")):
        edges.append(f'    <edge id="{eid}" from="{a}" to="{b}" type="local"/>')
    # lane-level connections where the lane count changes (lane 0 = leftmost = slow lane, lefthand)
    def con(f, t, fl, tl):
        cons.append(f'    <connection from="{f}" to="{t}" fromLane="{fl}" toLane="{tl}"/>')
    for side, up, decel, mid, accel, down, off, on in (
        ("EB", "EB_hillside", "EB_ic_decel", "EB_ic_mid", "EB_ic_accel", "EB_plain_east", "EB_off_ramp", "EB_on_ramp"),
        ("WB", "WB_plain_east", "WB_ic_decel", "WB_ic_mid", "WB_ic_accel", "WB_hillside", "WB_off_ramp", "WB_on_ramp"),
    ):
        con(up, decel, 0, 0); con(up, decel, 0, 1); con(up, decel, 1, 2)
        con(decel, off, 0, 0); con(decel, mid, 1, 0); con(decel, mid, 2, 1)
        con(mid, accel, 0, 1); con(mid, accel, 1, 2); con(on, accel, 0, 0)
        con(accel, down, 1, 0); con(accel, down, 2, 1)  # lane 0 (acceleration lane) ends: merge before

    header = '<?xml version="1.0" encoding="UTF-8"?>\n<!-- Generated by make_sources.py (see its docstring for the layout). -->\n'
    (HERE / "expressway.nod.xml").write_text(header + "<nodes>\n" + "\n".join(nodes) + "\n</nodes>\n")
    (HERE / "expressway.edg.xml").write_text(header + "<edges>\n" + "\n".join(edges) + "\n</edges>\n")
    (HERE / "expressway.con.xml").write_text(header + "<connections>\n" + "\n".join(cons) + "\n</connections>\n")
    (HERE / "expressway.typ.xml").write_text(
        header + "<types>\n"
        f'    <type id="main" numLanes="2" speed="{MAIN_SPEED_MPS:.3f}" width="{LANE_WIDTH_M}" priority="13" spreadType="center" oneway="true"/>\n'
        f'    <type id="main3" numLanes="3" speed="{MAIN_SPEED_MPS:.3f}" width="{LANE_WIDTH_M}" priority="13" spreadType="center" oneway="true"/>\n'
        f'    <type id="ramp" numLanes="1" speed="{RAMP_SPEED_MPS:.3f}" width="{LANE_WIDTH_M}" priority="12" spreadType="center" oneway="true"/>\n'
        # assumption: local-road lanes narrower than the expressway's 3.6 m (3.25 m, mid of the usual 3-3.5 m)
        f'    <type id="local" numLanes="1" speed="{LOCAL_SPEED_MPS:.3f}" width="3.25" priority="5" oneway="false"/>\n'
        "</types>\n"
    )
    print("stations", stations)
    print("axis end", axis_point(12600))


if __name__ == "__main__":
    main()
