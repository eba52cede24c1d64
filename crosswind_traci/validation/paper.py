"""``crosswind validate-paper --out DIR``: the seed paper's Figs. 4, 7, 12 and 14, reproduced.

Maruyama & Yamazaki (2006), J. Wind Eng. Ind. Aerodyn. 94 ("the seed paper"). Every number comes from the
case functions of :mod:`crosswind_traci.validation.cases` (the conditions are documented there and in
docs/validation.md) run with ONE parameter set: the compact car's class, tire and aerodynamic files and the
default driver file, whose SHA-256 (:func:`crosswind_traci.physics.classes.parameters_sha256`) is written
to ``summary.json``. This module only arranges the runs and writes what they give:

- per figure a tidy CSV table and a PNG drawn like the paper's figure (plots.py);
- ``comparison.csv`` / ``comparison.png``: each characteristic the paper reports, the simulated value and
  the gap, with the tolerance used to call it a match (an honest gap, not a tuned figure);
- ``summary.json``: tau_s, parameters_sha256, fig12_protrusion_wind_mps {80, 100, 120}, fig7_first_peak_s
  (pulse), fig7_first_peak_section_s (the real-car model), fig7_first_peak_section_table1_s,
  fig14_max_deviation_m {50, 100, 300, 500}, and more.

One function per figure (:func:`run_fig4`, :func:`run_fig12`, :func:`run_fig7`, :func:`run_fig14`) runs
its cases and writes its files through :class:`Outputs`; :func:`run` calls them in that order, then the
trends, the comparison and :func:`write_summary`. ``--quick`` uses reduced grids and two driver phases
(for the end-to-end test; not for reporting).
"""
from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ConfigError
from ..physics.classes import parameter_files, parameters_sha256
from ..physics.driver import default_driver
from ..wind.idealised import cosine_gust
from . import cases, plots

VEHICLE = "compact_car"

#: what the paper reports (seed paper, Secs. 2, 3.2, 3.3, 4), with the tolerance we call a match
REPORTED = {
    "fig12_protrusion_80": (22.0, 3.0, "Sec. 3.3: 'about 22 m/s for the vehicle speed of 80 km/h'"),
    "fig12_protrusion_120": (12.0, 3.0, "Sec. 3.3: 'about 12 m/s for the vehicle speed of 120 km/h'"),
    "fig12_ratio": (22.0 / 12.0, 0.25, "ratio of the two thresholds above"),
    "fig7_pulse": (0.20, 0.05, "Sec. 3.2: first peak 'at around 0.2 s' in the simulator (uniform load)"),
    "fig7_section": (0.35, 0.05, "Sec. 3.2: first peak 'at around 0.35 s' in the real car (Kito et al.)"),
    "fig7_lag": (0.15, 0.05, "Sec. 3.2: 'the time lag between two experiments is about 0.15 s'"),
}


@dataclass(frozen=True)
class Grid:
    """The run grid of one validate-paper run (recorded in summary.json)."""

    phases: int
    fig4_speeds_kmh: tuple
    fig4_winds_mps: tuple
    fig12_speeds_kmh: tuple
    fig12_winds_mps: tuple
    fig12_threshold_winds_mps: tuple
    fig14_ramps_m: tuple


def full_grid(phases: int = cases.DEFAULT_PHASES) -> Grid:
    """The run grid for reporting.

    Parameters
    ----------
    phases : int, optional
        Driver sampling phases to average over (default ``cases.DEFAULT_PHASES``).

    Returns
    -------
    Grid
        Fig. 4 at 40-100 km/h, 5-30 m/s; Fig. 12 at 80, 100, 120 km/h, thresholds on a 0.5 m/s grid;
        Fig. 14 at D = 50, 100, 300, 500 m.
    """
    return Grid(phases=phases,
                fig4_speeds_kmh=(40.0, 60.0, 80.0, 100.0),
                fig4_winds_mps=tuple(np.arange(5.0, 30.01, 2.5)),
                fig12_speeds_kmh=(80.0, 100.0, 120.0),
                fig12_winds_mps=tuple(np.arange(5.0, 30.01, 1.0)),
                fig12_threshold_winds_mps=tuple(np.arange(3.0, 50.01, 0.5)),
                fig14_ramps_m=(50.0, 100.0, 300.0, 500.0))


def quick_grid(phases: int = 2) -> Grid:
    """A reduced run grid (an end-to-end smoke test, not for reporting).

    Parameters
    ----------
    phases : int, optional
        Driver sampling phases to average over (default 2).

    Returns
    -------
    Grid
        Coarser wind grids (thresholds on a 1 m/s grid), the same figures and speeds.
    """
    return Grid(phases=phases,
                fig4_speeds_kmh=(40.0, 70.0, 100.0),
                fig4_winds_mps=(10.0, 20.0, 30.0),
                fig12_speeds_kmh=(80.0, 100.0, 120.0),
                fig12_winds_mps=(10.0, 20.0, 30.0),
                fig12_threshold_winds_mps=tuple(np.arange(4.0, 40.01, 1.0)),
                fig14_ramps_m=(50.0, 100.0, 300.0, 500.0))


class Progress:
    """One line per finished task: '[k/n] what (seconds)'; the CLI's progress indication.

    Parameters
    ----------
    total : int
        Number of tasks.
    echo : callable, optional
        Receives each line (default ``print``).
    """

    def __init__(self, total: int, echo=print):
        self.total, self.done, self.echo = total, 0, echo
        self.t0 = self.t = time.perf_counter()

    def step(self, what: str):
        """Report one finished task.

        Parameters
        ----------
        what : str
            The task, in words.
        """
        self.done += 1
        now = time.perf_counter()
        self.echo(f"validate-paper [{self.done:2d}/{self.total}] {what} ({now - self.t:.1f} s)")
        self.t = now

    @property
    def elapsed_s(self) -> float:
        return time.perf_counter() - self.t0


def _monotonic(values, strict: bool = False) -> bool:
    d = np.diff(np.asarray(values, float))
    return bool(np.all(d > 0) if strict else np.all(d >= -1e-12))


def _rises(df: pd.DataFrame, value: str, along: str, within: str) -> bool:
    """``value`` does not fall as ``along`` grows, in every group of equal ``within``."""
    return all(_monotonic(g.sort_values(along)[value]) for _, g in df.groupby(within))


class Outputs:
    """The files of one validate-paper run, written into one folder and listed in the order written.

    Parameters
    ----------
    folder : str or Path
        The output folder (created if missing).
    """

    def __init__(self, folder):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.files: list[str] = []

    def table(self, df: pd.DataFrame, name: str) -> None:
        """Write ``df`` as the CSV file ``name`` (6 significant digits).

        Parameters
        ----------
        df : pandas.DataFrame
            The tidy table.
        name : str
            The file name inside the folder.
        """
        df.to_csv(self.folder / name, index=False, float_format="%.6g")
        self.files.append(name)

    def plot(self, draw, name: str, *tables, caption: str) -> None:
        """Draw the PNG file ``name`` with ``draw(*tables, path, caption)`` (a function of plots.py).

        Parameters
        ----------
        draw : callable
            The plot function, ``draw(*tables, path, caption)``.
        name : str
            The file name inside the folder.
        *tables : object
            The tables (and reported values) the plot function takes before the path.
        caption : str
            The caption line under the plot.
        """
        draw(*tables, self.folder / name, caption)
        self.files.append(name)


@dataclass(frozen=True)
class RunContext:
    """What every figure of one validate-paper run shares.

    Parameters
    ----------
    grid : Grid
        The run grid.
    outputs : Outputs
        The folder the files go to.
    progress : Progress
        The progress lines.
    tag : str
        The caption's parameter line for the runs with the driver.
    tag_no_driver : str
        The caption's parameter line for the runs without a driver.
    """

    grid: Grid
    outputs: Outputs
    progress: Progress
    tag: str
    tag_no_driver: str


def run_fig4(r: RunContext) -> pd.DataFrame:
    """Fig. 4: the largest yaw rate (no driver, 1 s of wind from calm) and the lateral displacement at
    25 m/s, per vehicle speed of the grid; writes their CSV tables and fig4.png.

    Parameters
    ----------
    r : RunContext
        The run's grid, outputs, progress and caption tags.

    Returns
    -------
    pandas.DataFrame
        The largest yaw rate table: speed_kmh, wind_mps, max_yaw_rate_degps.
    """
    grid = r.grid
    rows4, disp4 = [], []
    for v in grid.fig4_speeds_kmh:
        yaw = cases.fig4_max_yaw_rate(v, np.asarray(grid.fig4_winds_mps))
        rows4 += [{"speed_kmh": v, "wind_mps": w, "max_yaw_rate_degps": float(y)}
                  for w, y in zip(grid.fig4_winds_mps, yaw)]
        d = cases.fig4_lateral_displacement(v, 25.0)
        disp4.append(d.assign(speed_kmh=v)[["speed_kmh", "t_s", "lateral_offset_m"]])
        r.progress.step(f"Fig. 4 at {v:.0f} km/h (no driver, 1 s of wind)")
    fig4 = pd.DataFrame(rows4)
    fig4b = pd.concat(disp4, ignore_index=True)
    r.outputs.table(fig4, "fig4_max_yaw_rate.csv")
    r.outputs.table(fig4b, "fig4_lateral_displacement.csv")
    r.outputs.plot(plots.plot_fig4, "fig4.png", fig4, fig4b,
                   caption=f"Fig. 4 reproduced: no driver, uniform crosswind from calm for 1 s (from t = "
                           f"{cases.ONSET_S:g} s); (b) at 25 m/s. {r.tag_no_driver}")
    return fig4


def run_fig12(r: RunContext) -> tuple[pd.DataFrame, dict, pd.DataFrame]:
    """Fig. 12: the responses with the driver (2 s of wind from calm) and the protrusion wind per vehicle
    speed of the grid; writes their CSV tables and fig12.png.

    Parameters
    ----------
    r : RunContext
        The run's grid, outputs, progress and caption tags.

    Returns
    -------
    responses : pandas.DataFrame
        The phase-averaged responses (:func:`crosswind_traci.validation.cases.fig12_responses`).
    protrusion : dict
        Protrusion wind [m/s] by vehicle speed [km/h] (phase mean of the per-phase thresholds).
    per_phase : pandas.DataFrame
        The per-phase thresholds: speed_kmh, phase, protrusion_wind_mps.
    """
    grid = r.grid
    resp, prot, prot_rows = [], {}, []
    for v in grid.fig12_speeds_kmh:
        resp.append(cases.fig12_responses(v, np.asarray(grid.fig12_winds_mps), phases=grid.phases))
        r.progress.step(f"Fig. 12 responses at {v:.0f} km/h")
        value, per_phase = cases.fig12_protrusion_wind(v, phases=grid.phases,
                                                       winds_mps=np.asarray(grid.fig12_threshold_winds_mps),
                                                       detail=True)
        prot[v] = value
        prot_rows += [{"speed_kmh": v, "phase": k / grid.phases, "protrusion_wind_mps": float(w)}
                      for k, w in enumerate(per_phase)]
        r.progress.step(f"Fig. 12 protrusion wind at {v:.0f} km/h: {value:.2f} m/s")
    fig12 = pd.concat(resp, ignore_index=True)
    fig12_prot_phase = pd.DataFrame(prot_rows)
    fig12_prot = pd.DataFrame({"speed_kmh": list(prot), "protrusion_wind_mps": list(prot.values())})
    r.outputs.table(fig12, "fig12_responses.csv")
    r.outputs.table(fig12_prot_phase, "fig12_protrusion_per_phase.csv")
    r.outputs.table(fig12_prot, "fig12_protrusion.csv")
    r.outputs.plot(plots.plot_fig12, "fig12.png", fig12, fig12_prot, {80: 22.0, 120: 12.0},
                   caption="Fig. 12 reproduced: with driver, uniform crosswind from calm for 2 s, largest values "
                           "within 10 s; lines = driver-phase mean, bands = phase range; | = simulated protrusion "
                           f"wind (phase mean of per-phase thresholds), * = paper. {r.tag}")
    return fig12, prot, fig12_prot_phase


def run_fig7(r: RunContext) -> dict[str, float]:
    """Fig. 7: the first yaw-rate peak after the wind first acts, as a uniform pulse (simulator, Table 1), as
    a 15 m wind section with Table 1's car and quasi-steady loads, and as the section with the real-car model
    (``cases.fig7_first_peak(kind="real_car")``); writes fig7_first_peak.csv and fig7.png.

    Parameters
    ----------
    r : RunContext
        The run's grid, outputs, progress and caption tags.

    Returns
    -------
    dict
        The phase-averaged first-peak time [s] by condition ("pulse", "section", "real_car").
    """
    peaks = []
    first = {}
    for kind in ("pulse", "section", "real_car"):
        value, times = cases.fig7_first_peak(kind, phases=r.grid.phases, detail=True)
        first[kind] = value
        peaks += [{"condition": kind, "phase": k / r.grid.phases, "first_peak_s": float(t)}
                  for k, t in enumerate(times)]
        r.progress.step(f"Fig. 7 {kind}: first yaw-rate peak {value:.3f} s after the wind first acts")
    fig7 = pd.DataFrame(peaks)
    r.outputs.table(fig7, "fig7_first_peak.csv")
    r.outputs.plot(plots.plot_fig7, "fig7.png", fig7, None, {"pulse": 0.20, "real_car": 0.35},
                   caption="Fig. 7 reproduced: 90 km/h, 22.5 m/s as a uniform 0.6 s pulse (simulator, Table 1) and "
                           "as a 15 m section (Kito et al.'s real car: Table 1 with quasi-steady loads, and the "
                           "real-car model, Iz 1600 kg m^2 and each strip's load lagged); first peak timed from "
                           f"when the wind first acts on the body. {r.tag}")
    return first


def run_fig14(r: RunContext) -> dict[float, float]:
    """Fig. 14: the course deviation in the cosine gust of Eq. (12) per change distance D of the grid;
    writes fig14_series.csv, fig14_max_deviation.csv and fig14.png.

    Parameters
    ----------
    r : RunContext
        The run's grid, outputs, progress and caption tags.

    Returns
    -------
    dict
        The phase-averaged largest course deviation [m] by change distance D [m].
    """
    series14, max14 = [], {}
    for d in r.grid.fig14_ramps_m:
        res = cases.fig14_deviation(d, phases=r.grid.phases)
        max14[d] = float(res["max_deviation_m"])
        x = np.asarray(res["x_m"], float)
        wind = cosine_gust(25.0, cases.FIG14_START_X_M, d, 300.0)(x, 0.0 * x)   # the gust fig14_deviation ran
        series14.append(pd.DataFrame({"ramp_m": d, "t_s": res["t_s"], "x_m": x, "wind_mps": wind,
                                      "lateral_offset_m": res["lateral_offset_m"]}))
        r.progress.step(f"Fig. 14 D = {d:.0f} m: largest deviation {max14[d]:.3f} m")
    fig14 = pd.concat(series14, ignore_index=True)
    r.outputs.table(fig14, "fig14_series.csv")
    r.outputs.table(pd.DataFrame({"ramp_m": list(max14), "max_deviation_m": list(max14.values())}),
                    "fig14_max_deviation.csv")
    r.outputs.plot(plots.plot_fig14, "fig14.png", fig14,
                   caption="Fig. 14 reproduced: 100 km/h with driver, cosine_gust(25 m/s, D, hold 300 m) (Eq. 12; "
                           f"the hold length is not in the paper). {r.tag}")
    return max14


def trends(fig4: pd.DataFrame, fig12: pd.DataFrame, max14: dict) -> dict[str, bool]:
    """The paper's qualitative statements on its figures, checked on the simulated tables.

    Parameters
    ----------
    fig4 : pandas.DataFrame
        Fig. 4's largest yaw rate table (:func:`run_fig4`).
    fig12 : pandas.DataFrame
        Fig. 12's responses (:func:`run_fig12`).
    max14 : dict
        Fig. 14's largest deviation [m] by change distance [m] (:func:`run_fig14`).

    Returns
    -------
    dict
        Statement key -> whether the simulation shows it.
    """
    return {
        "fig4_rises_with_wind": _rises(fig4, "max_yaw_rate_degps", "wind_mps", "speed_kmh"),
        "fig4_rises_with_speed": _rises(fig4, "max_yaw_rate_degps", "speed_kmh", "wind_mps"),
        "fig12_deviation_rises_with_wind": _rises(fig12, "max_deviation_m", "wind_mps", "speed_kmh"),
        "fig12_deviation_rises_with_speed": _rises(fig12, "max_deviation_m", "speed_kmh", "wind_mps"),
        "fig12_yaw_rises_with_wind": _rises(fig12, "max_yaw_angle_deg", "wind_mps", "speed_kmh"),
        "fig12_yaw_rises_with_speed": _rises(fig12, "max_yaw_angle_deg", "speed_kmh", "wind_mps"),
        "fig14_grows_as_D_shrinks": _monotonic([max14[d] for d in sorted(max14, reverse=True)], strict=True),
    }


def write_summary(r: RunContext, sha: str, driver, prot: dict, fig12_prot_phase: pd.DataFrame, first: dict,
                  max14: dict, trend: dict) -> dict:
    """Write summary.json: the run's parameters, every characteristic, the trends and the file list.

    Parameters
    ----------
    r : RunContext
        The run's grid, outputs and progress.
    sha : str
        SHA-256 of the parameter files (:func:`crosswind_traci.physics.classes.parameters_sha256`).
    driver : DriverParams
        The driver of the runs.
    prot : dict
        Fig. 12 protrusion wind [m/s] by speed [km/h].
    fig12_prot_phase : pandas.DataFrame
        Fig. 12's per-phase thresholds.
    first : dict
        Fig. 7 first-peak times [s] by condition.
    max14 : dict
        Fig. 14 largest deviations [m] by change distance [m].
    trend : dict
        The trend checks (:func:`trends`).

    Returns
    -------
    dict
        The summary as written.
    """
    summary = {
        "tau_s": driver.preview_time_s,
        "parameters_sha256": sha,
        "parameter_files": [str(p.relative_to(p.parents[2])) for p in parameter_files([VEHICLE])],
        "vehicle": VEHICLE,
        "driver": asdict(driver),
        "fig12_protrusion_wind_mps": {f"{v:.0f}": prot[v] for v in prot},
        "fig12_protrusion_wind_per_phase_mps": {
            f"{v:.0f}": fig12_prot_phase[fig12_prot_phase.speed_kmh == v]["protrusion_wind_mps"].tolist()
            for v in prot},
        "fig7_first_peak_s": first["pulse"],
        "fig7_first_peak_section_s": first["real_car"],
        "fig7_first_peak_section_table1_s": first["section"],
        "fig14_max_deviation_m": {f"{d:.0f}": max14[d] for d in max14},
        "trends": trend,
        "reported": {k: v[0] for k, v in REPORTED.items()},
        "grid": {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(r.grid).items()},
        "files": r.outputs.files + ["summary.json"],
        "elapsed_s": round(r.progress.elapsed_s, 2),
    }
    with open(r.outputs.folder / "summary.json", "w", encoding="utf-8") as fh:
        json.dump(summary, fh, indent=2, default=float)
    return summary


def run(out_dir, grid: Grid | None = None, echo=print) -> dict:
    """Run every figure, write the CSV tables, PNG plots, the comparison and summary.json.

    Parameters
    ----------
    out_dir : str or Path
        The output folder (created if missing).
    grid : Grid, optional
        The run grid (default :func:`full_grid`).
    echo : callable, optional
        Receives one progress line per finished task (default ``print``).

    Returns
    -------
    dict
        The summary written to summary.json.
    """
    grid = full_grid() if grid is None else grid
    driver = default_driver(VEHICLE)     # the class's own driver, as the cases use (driver=None)
    sha = parameters_sha256([VEHICLE])
    tag = f"{VEHICLE}, tau = {driver.preview_time_s:g} s, T = {driver.sampling_period_s:g} s, " \
          f"{grid.phases} driver phases; parameters sha256 {sha[:12]}"
    n_tasks = (len(grid.fig4_speeds_kmh) + 2 * len(grid.fig12_speeds_kmh) + 3 + len(grid.fig14_ramps_m) + 1)
    r = RunContext(grid, Outputs(out_dir), Progress(n_tasks, echo), tag,
             f"{VEHICLE}, no driver; parameters sha256 {sha[:12]}")
    fig4 = run_fig4(r)
    fig12, prot, fig12_prot_phase = run_fig12(r)
    first = run_fig7(r)
    max14 = run_fig14(r)
    trend = trends(fig4, fig12, max14)
    comparison = comparison_table(prot, first, trend)
    r.outputs.table(comparison, "comparison.csv")
    r.outputs.plot(plots.plot_comparison, "comparison.png", comparison,
                   caption="The paper's reported characteristics (grey) against the model (dark), gap = model - "
                           f"paper. {tag}")
    r.progress.step("comparison table and plot")
    return write_summary(r, sha, driver, prot, fig12_prot_phase, first, max14, trend)


def comparison_table(protrusion: dict, first_peak: dict, trends: dict) -> pd.DataFrame:
    """Reported vs simulated characteristics, the gap and whether it is within the stated tolerance.

    Parameters
    ----------
    protrusion : dict
        Fig. 12 protrusion wind [m/s] by speed [km/h].
    first_peak : dict
        Fig. 7 first-peak time [s] by condition ("pulse", "section", "real_car").
    trends : dict
        The trend checks (:func:`trends`).

    Returns
    -------
    pandas.DataFrame
        One row per characteristic: key, quantity, unit, reported, simulated, gap, gap_relative, tolerance,
        agrees, source.
    """
    sim = {
        "fig12_protrusion_80": protrusion.get(80.0, math.nan),
        "fig12_protrusion_120": protrusion.get(120.0, math.nan),
        "fig12_ratio": protrusion.get(80.0, math.nan) / protrusion.get(120.0, math.nan),
        "fig7_pulse": first_peak["pulse"],
        "fig7_section": first_peak["real_car"],
        "fig7_lag": first_peak["real_car"] - first_peak["pulse"],
    }
    names = {
        "fig12_protrusion_80": ("Fig. 12 protrusion wind, 80 km/h", "m/s"),
        "fig12_protrusion_120": ("Fig. 12 protrusion wind, 120 km/h", "m/s"),
        "fig12_ratio": ("Fig. 12 threshold ratio 80/120 km/h", "-"),
        "fig7_pulse": ("Fig. 7 first peak, simulator (pulse)", "s"),
        "fig7_section": ("Fig. 7 first peak, real car (section, real-car model)", "s"),
        "fig7_lag": ("Fig. 7 lag real car - simulator", "s"),
    }
    rows = []
    for key, (rep, tol, where) in REPORTED.items():
        s = float(sim[key])
        gap = s - rep
        rows.append({"key": key, "quantity": names[key][0], "unit": names[key][1], "reported": rep,
                     "simulated": s, "gap": gap, "gap_relative": gap / rep, "tolerance": tol,
                     "agrees": bool(abs(gap) <= tol), "source": where})
    if "section" in first_peak:
        rows.append({"key": "fig7_section_table1", "quantity": "Fig. 7 first peak, section with Table 1's car and "
                     "quasi-steady loads (diagnostic)", "unit": "s", "reported": "(the gap the real-car model closes)",
                     "simulated": first_peak["section"], "gap": math.nan, "gap_relative": math.nan,
                     "tolerance": math.nan, "agrees": False,
                     "source": "docs/validation.md: Iz 637 kg m^2 (a 3 Hz yaw mode) and instantaneous loads"})
    if 100.0 in protrusion:
        rows.append({"key": "fig12_protrusion_100", "quantity": "Fig. 12 protrusion wind, 100 km/h",
                     "unit": "m/s", "reported": "not stated (between the 80 and 120 km/h values)",
                     "simulated": protrusion[100.0], "gap": math.nan, "gap_relative": math.nan,
                     "tolerance": math.nan,
                     "agrees": bool(protrusion.get(120.0, -1) <= protrusion[100.0] <= protrusion.get(80.0, -1)),
                     "source": "Sec. 3.3 (Fig. 12 shows it; no number in the text)"})
    trend_text = {
        "fig4_rises_with_wind": "Fig. 4: max yaw rate rises with wind speed",
        "fig4_rises_with_speed": "Fig. 4: max yaw rate rises with vehicle speed",
        "fig12_deviation_rises_with_wind": "Fig. 12: course deviation rises with wind speed",
        "fig12_deviation_rises_with_speed": "Fig. 12: course deviation rises with vehicle speed",
        "fig12_yaw_rises_with_wind": "Fig. 12: max yaw angle rises with wind speed",
        "fig12_yaw_rises_with_speed": "Fig. 12: max yaw angle rises with vehicle speed",
        "fig14_grows_as_D_shrinks": "Fig. 14: deviation grows as the change distance D shrinks",
    }
    for key, ok in trends.items():
        rows.append({"key": key, "quantity": trend_text[key], "unit": "-", "reported": "yes",
                     "simulated": "yes" if ok else "no", "gap": math.nan, "gap_relative": math.nan,
                     "tolerance": math.nan, "agrees": bool(ok), "source": "the paper's text on the figure"})
    return pd.DataFrame(rows)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="crosswind validate-paper",
        description="Reproduce the seed paper's Figs. 4, 7, 12 and 14 (Maruyama & Yamazaki 2006): CSV tables, "
                    "PNG plots, a comparison with the reported values and summary.json.")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    parser.add_argument("--phases", type=int, default=None,
                        help=f"driver sampling phases to average over (default {cases.DEFAULT_PHASES}; "
                             "2 with --quick)")
    parser.add_argument("--quick", action="store_true",
                        help="reduced grids and 2 phases: a smoke test, not for reporting")
    args = parser.parse_args(argv)
    if args.phases is not None and not 1 <= args.phases <= 64:
        raise ConfigError("--phases", args.phases, "an integer 1..64")
    grid = quick_grid(args.phases or 2) if args.quick else full_grid(args.phases or cases.DEFAULT_PHASES)
    summary = run(args.out, grid)
    print(f"validate-paper: wrote {len(summary['files'])} files to {args.out} in {summary['elapsed_s']:.1f} s; "
          f"protrusion wind {summary['fig12_protrusion_wind_mps']} m/s (paper ~22 at 80, ~12 at 120 km/h); "
          f"Fig. 7 first peak {summary['fig7_first_peak_s']:.3f} s pulse (paper ~0.2), "
          f"{summary['fig7_first_peak_section_s']:.3f} s real car (paper ~0.35)")
    return 0
