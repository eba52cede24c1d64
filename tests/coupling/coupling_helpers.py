"""Small SUMO networks built on the fly for the coupling's mechanism tests (netconvert from eclipse-sumo)."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path


def sumo_binary(name: str) -> str:
    import sumo

    return os.path.join(sumo.SUMO_HOME, "bin", name)


def build_straight_net(directory: Path, *, length_m: float = 2000.0, lanes: int = 2, lefthand: bool = False,
                       speed_mps: float = 27.78, name: str = "straight") -> Path:
    """A straight eastbound edge ``e`` (lanes 3.6 m wide) from (0, 0) to (length_m, 0)."""
    directory.mkdir(parents=True, exist_ok=True)
    nod = directory / f"{name}.nod.xml"
    edg = directory / f"{name}.edg.xml"
    net = directory / f"{name}.net.xml"
    nod.write_text(f'<nodes><node id="a" x="0" y="0"/><node id="b" x="{length_m}" y="0"/></nodes>\n')
    edg.write_text(f'<edges><edge id="e" from="a" to="b" numLanes="{lanes}" speed="{speed_mps}" '
                   f'width="3.6"/></edges>\n')
    cmd = [sumo_binary("netconvert"), "-n", str(nod), "-e", str(edg), "-o", str(net), "--no-turnarounds",
           "--no-warnings"]
    if lefthand:
        cmd.append("--lefthand")
    subprocess.run(cmd, check=True, capture_output=True)
    return net


def write_routes(path: Path, vehicles: list[dict], *, vtype_extra: str = "") -> Path:
    """A route file on edge ``e`` with one vType ``car`` (sigma 0, speedDev 0: the speed holds)."""
    rows = [f'<routes><vType id="car" sigma="0" speedDev="0" length="4.5" width="1.7" {vtype_extra}>'
            '<param key="crosswind.class" value="compact_car"/></vType>',
            '<route id="r" edges="e"/>']
    for v in vehicles:
        attrs = " ".join(f'{k}="{val}"' for k, val in v.items())
        rows.append(f'<vehicle type="car" route="r" {attrs}/>')
    rows.append("</routes>")
    path.write_text("\n".join(rows) + "\n")
    return path




class StubFleet:
    """A stand-in with the physics Fleet's interface, for the coupling's *mechanism* tests only.

    Lateral offset: a first-order lag (time constant ``tau_s``) towards ``-gain * w * sin(angle)`` (the
    lateral wind component pushes to the right at 90 deg, docs/glossary.md); yaw = the offset's rate / speed.
    Not physics: it lets the mechanism be tested before (and independently of) the physics core.
    """

    def __init__(self, gain=0.08, tau_s=0.8, points=3, length_m=4.5, gain_by_class=None):
        import numpy as np

        self._np = np
        self.gain, self.tau, self.points, self.length = gain, tau_s, points, length_m
        self.gain_by_class = dict(gain_by_class or {})
        self._gain = np.zeros(4096)
        cap = 4096
        self.lateral_offset_m = np.zeros(cap)
        self.yaw_angle_rad = np.zeros(cap)
        self.load_transfer_ratio = np.zeros(cap)
        self.sideslip = np.zeros(cap, bool)
        self.used = np.zeros(cap, bool)
        self.added, self.removed, self.shifts, self.advances = [], [], [], 0

    def prepare(self, class_names, driver=True):
        pass

    def _target(self, slots, speed, angle):
        return -self._gain[slots] * speed * self._np.sin(angle)

    def add(self, class_names, speed_mps, x_m, driver, trim_wind_speed_mps, trim_wind_angle_rad):
        np = self._np
        free = np.flatnonzero(~self.used)[:len(class_names)]
        self.used[free] = True
        self._gain[free] = [self.gain_by_class.get(c, self.gain) for c in class_names]
        self.lateral_offset_m[free] = 0.0  # the stub's trim: centred, whatever the mean wind
        self.yaw_angle_rad[free] = 0.0
        self.added.extend(zip(free.tolist(), list(class_names), list(driver)))
        return free

    def remove(self, slots):
        self.used[slots] = False
        self.removed.extend(list(slots))

    def shift_reference(self, slots, delta_m):
        self.lateral_offset_m[slots] -= delta_m
        self.shifts.append((list(slots), list(delta_m)))

    def body_sample_points_m(self, slots):
        np = self._np
        return np.tile((np.arange(self.points) + 0.5) / self.points * self.length, (len(slots), 1))

    def advance(self, slots, duration_s, speed_mps, wind_speed_mps, wind_angle_rad):
        np = self._np
        self.advances += 1
        w = np.asarray(wind_speed_mps).mean(axis=1)
        target = self._target(slots, w, np.asarray(wind_angle_rad))
        y0 = self.lateral_offset_m[slots]
        y1 = y0 + (target - y0) * (1.0 - np.exp(-duration_s / self.tau))
        self.lateral_offset_m[slots] = y1
        self.yaw_angle_rad[slots] = (y1 - y0) / duration_s / np.maximum(np.asarray(speed_mps), 1.0)


EXPRESSWAY = Path(__file__).resolve().parents[2] / "sumo_nets" / "expressway"


def expressway_scenario(warmup_s: float, end_s: float) -> dict:
    """The shipped default scenario as a dict with absolute paths, shortened to ``warmup_s`` and ``end_s``,
    with jam teleports live (SUMO's default 300 s shortened to 120 s, still far above any wait in free
    flow), so that "no teleports" is a real check of the coupling."""
    import tomllib

    raw = tomllib.loads((EXPRESSWAY / "scenario.toml").read_text())
    raw["network"]["net_file"] = str(EXPRESSWAY / raw["network"]["net_file"])
    raw["network"]["site_file"] = str(EXPRESSWAY / raw["network"]["site_file"])
    raw["demand"]["route_files"] = [str(EXPRESSWAY / f) for f in raw["demand"]["route_files"]]
    raw["demand"]["warmup_s"] = warmup_s
    raw["scenario"]["end_s"] = end_s
    raw["sumo"]["time-to-teleport"] = 120
    return raw
