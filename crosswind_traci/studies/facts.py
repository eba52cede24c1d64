"""What a report says about the road and the runs, read from the scenario, its site and the runs' run.json,
never from constants: the scenario's and the site's names, the road's length and exposed features, the
counted duration and the warm-up of the runs.
"""
from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..coupling.scenario import load_scenario
from ..network import NETS_DIR
from ..network.site import load_site


@dataclass(frozen=True)
class ScenarioFacts:
    """A scenario and its site, as a report describes them.

    Attributes
    ----------
    scenario_name : str
        ``scenario.name``.
    scenario_file : str
        The scenario file.
    site_name : str
        The site's name.
    site_description : str
        The first sentence of the site's description.
    carriageways : tuple of str
        The carriageways (directions of travel).
    length_km : float
        The longest carriageway [km].
    exposed_length_km : float
        One carriageway's road outside tunnels [km].
    exposure_km : dict
        Exposure kind -> its length along the road axis [km].
    feature_counts : dict
        Feature kind -> how many (both carriageways).
    lane_width_m : float
        The most common lane width [m].
    warmup_s : float
        The scenario's warm-up, not counted [s].
    end_s : float
        The scenario's SUMO end time [s].
    driving_side : str
        ``"left"`` or ``"right"``.
    """

    scenario_name: str
    scenario_file: str
    site_name: str
    site_description: str
    carriageways: tuple
    length_km: float
    exposed_length_km: float
    exposure_km: dict
    feature_counts: dict
    lane_width_m: float
    warmup_s: float
    end_s: float
    driving_side: str

    def road_text(self) -> str:
        """The road in one line, e.g. ``"expressway: 12.6 km, 2 carriageways (EB, WB), bridge deck 1.4 km, ..."``.

        Returns
        -------
        str
        """
        parts = [f"{self.length_km:.1f} km", f"{len(self.carriageways)} carriageway"
                 f"{'s' if len(self.carriageways) != 1 else ''} ({', '.join(self.carriageways)})",
                 f"driving on the {self.driving_side}"]
        parts += [f"{kind.replace('_', ' ')} {km:.1f} km" for kind, km in sorted(self.exposure_km.items(),
                                                                                  key=lambda kv: -kv[1])]
        counts = [f"{n} {kind.replace('_', ' ')}{'s' if n != 1 else ''}" for kind, n in sorted(self.feature_counts.items())]
        return f"{self.site_name}: " + ", ".join(parts) + (f"; features: {', '.join(counts)}" if counts else "")

    def title_text(self) -> str:
        """``"scenario <name> on <site> (<length> km)"``, for titles.

        Returns
        -------
        str
        """
        return f"scenario {self.scenario_name} on {self.site_name} ({self.length_km:.1f} km)"


def shown_path(path) -> str:
    """A file as a report names it: relative to the working directory, or to the networks' folder's parent
    (the repository in an editable install), else absolute.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str
    """
    p = Path(path).resolve()
    for base in (Path.cwd(), NETS_DIR.resolve().parent):
        try:
            return str(p.relative_to(base))
        except ValueError:
            continue
    return str(p)


def exposed_length_km(site) -> float:
    """Length of one carriageway's road that is not in a tunnel (the road the risk curves apply to).

    Parameters
    ----------
    site : Site
        The site (its station range and exposure sections).

    Returns
    -------
    float
        [km]
    """
    lo, hi = site.station_range_m
    tunnel = sum(max(0.0, min(s.end_station_m, hi) - max(s.start_station_m, lo))
                 for s in site.exposure.sections if s.kind == "tunnel")
    return (hi - lo - tunnel) / 1000.0


def site_facts(site, scenario=None) -> ScenarioFacts:
    """The facts of a site (and of its scenario, if given).

    Parameters
    ----------
    site : Site
        The site.
    scenario : Scenario, optional
        Its scenario (:func:`crosswind_traci.coupling.scenario.load_scenario`).

    Returns
    -------
    ScenarioFacts
    """
    lo, hi = site.station_range_m
    exposure: dict = {}
    for s in site.exposure.sections:
        km = max(0.0, min(s.end_station_m, hi) - max(s.start_station_m, lo)) / 1000.0
        exposure[s.kind] = exposure.get(s.kind, 0.0) + km
    widths = Counter(round(w, 2) for cw in site.carriageways for lane in cw.lane_width_m for w in lane)
    description = " ".join(str(site.description or "").split())
    first = description.split(". ")[0].rstrip(".") + "." if description else ""
    return ScenarioFacts(
        scenario_name=scenario.name if scenario is not None else site.name,
        scenario_file=shown_path(scenario.file) if scenario is not None and scenario.file else "",
        site_name=site.name, site_description=first, carriageways=tuple(cw.name for cw in site.carriageways),
        length_km=max(cw.length_m for cw in site.carriageways) / 1000.0, exposed_length_km=exposed_length_km(site),
        exposure_km={k: v for k, v in exposure.items() if v > 0},
        feature_counts=dict(Counter(f.kind for f in site.features)),
        lane_width_m=float(widths.most_common(1)[0][0]) if widths else float("nan"),
        warmup_s=float(scenario.warmup_s) if scenario is not None else 0.0,
        end_s=float(scenario.end_s) if scenario is not None else float("nan"),
        driving_side=site.driving_side)


def scenario_facts(path) -> ScenarioFacts:
    """The facts of a scenario file and its site.

    Parameters
    ----------
    path : str or Path
        The scenario TOML.

    Returns
    -------
    ScenarioFacts
    """
    scenario = load_scenario(path)
    site = load_site(scenario.site_file, net_file=scenario.net_file)
    return site_facts(site, scenario)


def run_facts(sweep_dir) -> dict:
    """What the done runs of a sweep counted, from their run.json.

    Parameters
    ----------
    sweep_dir : str or Path
        The sweep directory.

    Returns
    -------
    dict
        ``runs``; ``counted_s`` (min, max) and ``warmup_s`` (min, max) [s]; ``mode`` (the modes seen);
        NaN where the runs do not say (stand-in runs).
    """
    counted, warm, modes = [], [], set()
    for path in sorted((Path(sweep_dir) / "runs").glob("*/run.json")):
        info = json.loads(path.read_text(encoding="utf-8"))
        if "counted_from_s" in info and "end_time_s" in info:
            counted.append(float(info["end_time_s"]) - float(info["counted_from_s"]))
            begin = float(info.get("scenario", {}).get("begin_s", 0.0))
            warm.append(float(info["counted_from_s"]) - begin)
        if "mode" in info:
            modes.add(str(info["mode"]))
    span = (lambda v: (float(np.min(v)), float(np.max(v))) if v else (float("nan"), float("nan")))
    return {"runs": len(list((Path(sweep_dir) / "runs").glob("*/run.json"))), "counted_s": span(counted),
            "warmup_s": span(warm), "modes": sorted(modes)}


def duration_text(seconds) -> str:
    """A duration in words: ``"2 min"``, ``"90 s"``, ``"1.5 h"``; a (min, max) pair as a range.

    Parameters
    ----------
    seconds : float or tuple of float
        [s]

    Returns
    -------
    str
    """
    if isinstance(seconds, tuple):
        lo, hi = seconds
        if not np.isfinite(lo):
            return "unknown"
        return duration_text(lo) if abs(hi - lo) < 0.5 else f"{duration_text(lo)} to {duration_text(hi)}"
    s = float(seconds)
    if not np.isfinite(s):
        return "unknown"
    if s >= 5400:
        return f"{s / 3600:.1f} h"
    if s >= 120 and abs(s / 60 - round(s / 60)) < 1e-6:
        return f"{s / 60:.0f} min"
    if s >= 120:
        return f"{s / 60:.1f} min"
    return f"{s:.0f} s"
