"""A sensitivity study: its file (``[study]`` and ``[[input]]``, ``analysis/sweeps/sensitivity.toml``), the
uncertain inputs with their ranges and sources, and :func:`run_study`.

Inputs and where each can be varied:

| input | standalone | coupled |
|---|---|---|
| ``aero_coefficient_scale`` (all aerodynamic coefficients x s) | yes | yes (scenario key ``physics.aero_coefficient_scale``) |
| ``preview_time_s`` (driver tau) | yes | yes (scenario key ``drivers.preview_time_s``) |
| ``gain_scale`` (driver gain H x s) | yes | no (no scenario key) |
| ``friction`` (tyre-road peak friction scale) | yes | yes (scenario key ``road.friction_coefficient``) |
| ``turbulence_intensity`` (Iu at 10 m) | no (idealised gust) | yes (scenario key ``wind.turbulence_intensity``) |
| ``shelter_factor_scale`` (barrier and cutting shelter factors x s, <= 1) | no | yes (scenario key ``site.shelter_factor_scale``) |
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import pandas as pd

from ..._toml import boolean, check_keys, integer, number, string
from ...coupling.scenario import SHELTER_SCALE_RANGE
from ...errors import ConfigError
from ...sweep.engine import run_sweep, summary
from ...sweep.study_file import load_study_file, study_head
from ..facts import run_facts, scenario_facts
from ..report import Report
from .coupled import coupled_table, sweep_spec
from .report import report_sections, tornado_figure
from .standalone import standalone_table

#: the inputs the standalone threshold can vary
STANDALONE_INPUTS = ("aero_coefficient_scale", "preview_time_s", "gain_scale", "friction")
#: the inputs the coupled runs can vary (each a scenario key)
COUPLED_INPUTS = ("aero_coefficient_scale", "preview_time_s", "friction", "turbulence_intensity",
                  "shelter_factor_scale")


@dataclasses.dataclass(frozen=True)
class InputRange:
    """One uncertain input: its low, base and high values and where the range comes from.

    Attributes
    ----------
    name : str
        One of :data:`LIMITS`.
    low, base, high : float
        Its values (in the input's unit: a factor [-], or tau [s], or Iu [-]).
    source : str
        Where the range comes from.
    standalone : bool
        Varied in the standalone threshold.
    coupled : bool
        Varied in the coupled runs.
    """

    name: str
    low: float
    base: float
    high: float
    source: str
    standalone: bool = True
    coupled: bool = True


@dataclasses.dataclass(frozen=True)
class SensitivityStudy:
    """A sensitivity study file: the inputs (``[[input]]``) and the settings of both parts (``[study]``).

    Attributes
    ----------
    file : str
        The study file.
    scenario : Path
        The base scenario of the coupled runs.
    inputs : tuple of InputRange
        The uncertain inputs.
    classes : tuple of str
        The vehicle classes of the standalone threshold.
    speed_kmh : float
        Standalone vehicle speed [km/h].
    wind_angle_deg : float
        Standalone wind angle relative to the direction of travel [deg].
    gust_duration_s : float
        Standalone gust duration [s].
    phases : int
        Driver sampling phases averaged.
    grid_step_mps, grid_max_mps : float
        The standalone wind-speed grid [m/s].
    wind_speed_mps : float
        U10 of the coupled runs [m/s].
    wind_direction_deg : float
        Wind direction of the coupled runs (from, clockwise from north) [deg].
    end_s : float
        SUMO end time of each coupled run [s].
    replicates : int
        Seeds per point of the coupled runs.
    mode : str
        Coupling mode, ``"fast"`` or ``"interactive"``.
    coupled : bool
        Run the coupled part.
    timeout_s : float
        A run still going after this long is killed [s].
    """

    file: str
    scenario: Path
    inputs: tuple
    classes: tuple = ("compact_car", "box_truck_empty")
    speed_kmh: float = 100.0
    wind_angle_deg: float = 90.0
    gust_duration_s: float = 2.0
    phases: int = 4
    grid_step_mps: float = 0.25
    grid_max_mps: float = 45.0
    wind_speed_mps: float = 25.0
    wind_direction_deg: float = 0.0
    end_s: float = 360.0
    replicates: int = 1
    mode: str = "fast"
    coupled: bool = True
    timeout_s: float = 3600.0


_STUDY_KEYS = {"scenario", "classes", "speed_kmh", "wind_angle_deg", "gust_duration_s", "phases", "grid_step_mps",
               "grid_max_mps", "wind_speed_mps", "wind_direction_deg", "end_s", "replicates", "mode", "coupled",
               "timeout_s"}
_INPUT_KEYS = {"name", "low", "base", "high", "source", "standalone", "coupled"}


#: allowed ranges of each input. preview_time_s, friction, turbulence_intensity and shelter_factor_scale are
#: coupling.scenario's ranges (drivers.preview_time_s 0.2-5 s, road.friction_coefficient 0.05-1.5,
#: wind.turbulence_intensity 0-0.6, site.shelter_factor_scale = SHELTER_SCALE_RANGE), so every value a study
#: accepts is one its coupled runs accept. aero_coefficient_scale is kept tighter than the loader's
#: AERO_SCALE_RANGE (0-5) on purpose: at 0 there are no wind loads and no standalone threshold (inf), and a
#: factor beyond 3 is far outside the scatter of measured side-force coefficients, so it is no uncertainty
#: range but a different vehicle. gain_scale has no scenario key (standalone only; the physics core checks
#: the driver loop's stability).
LIMITS = {"aero_coefficient_scale": (0.1, 3.0), "preview_time_s": (0.2, 5.0), "gain_scale": (0.05, 5.0),
          "friction": (0.05, 1.5), "turbulence_intensity": (0.0, 0.6), "shelter_factor_scale": SHELTER_SCALE_RANGE}


def parse_study(data: dict, file: str = "<sensitivity study>", base_dir=None) -> SensitivityStudy:
    """A parsed sensitivity study file -> :class:`SensitivityStudy` (every field checked).

    Parameters
    ----------
    data : dict
        The file's tables ``[study]`` and ``[[input]]``.
    file : str
        The file, named in errors.
    base_dir : str or Path, optional
        The folder the file's relative paths start from (default: the working directory).

    Returns
    -------
    SensitivityStudy
    """
    st, scenario = study_head(data, ("study", "input"), _STUDY_KEYS, file, base_dir,
                              describe="tables [study] and [[input]]")
    inputs = [_parse_input(t, i, file) for i, t in enumerate(data.get("input", []))]
    if not inputs:
        raise ConfigError("input", [], "at least one [[input]]", file=file)
    kw = {}
    if "classes" in st:
        kw["classes"] = tuple(str(c) for c in st["classes"])
    for key, lo, hi in (("speed_kmh", 30.0, 200.0), ("wind_angle_deg", 0.0, 360.0), ("gust_duration_s", 0.1, 30.0),
                        ("grid_step_mps", 0.05, 5.0), ("grid_max_mps", 5.0, 80.0), ("wind_speed_mps", 0.0, 80.0),
                        ("wind_direction_deg", 0.0, 360.0), ("end_s", 1.0, 1e6), ("timeout_s", 1.0, 1e6)):
        kw[key] = number(st, f"study.{key}", file, lo=lo, hi=hi)
    for key, lo, hi in (("phases", 1, 64), ("replicates", 1, 100)):
        kw[key] = integer(st, f"study.{key}", file, lo=lo, hi=hi)
    kw["mode"] = string(st, "study.mode", file, choices=("fast", "interactive"))
    kw["coupled"] = boolean(st, "study.coupled", file)
    return SensitivityStudy(file=str(file), scenario=scenario, inputs=tuple(inputs),
                            **{k: v for k, v in kw.items() if v is not None})


def _parse_input(t, i: int, file) -> InputRange:
    """One ``[[input]]`` table, checked against :data:`LIMITS`."""
    if not isinstance(t, dict):
        raise ConfigError(f"input[{i}]", t, "a table [[input]]", file=file)
    name = string(t, f"input[{i}].name", file, required=True, choices=LIMITS)
    where = f"input[{i}] ({name})"
    check_keys(t, _INPUT_KEYS, where, file)
    lo, hi = LIMITS[name]
    vals = [number(t, f"{where}.{k}", file, required=True, lo=lo, hi=hi) for k in ("low", "base", "high")]
    if not vals[0] <= vals[1] <= vals[2] or vals[0] == vals[2]:
        raise ConfigError(f"{where}.low", vals, "low <= base <= high, low < high", file=file)
    source = string(t, f"{where}.source", file, required=True)
    standalone = boolean(t, f"{where}.standalone", file, default=name in STANDALONE_INPUTS)
    coupled = boolean(t, f"{where}.coupled", file, default=name in COUPLED_INPUTS)
    return InputRange(name, *vals, source, standalone=standalone and name in STANDALONE_INPUTS,
                      coupled=coupled and name in COUPLED_INPUTS)


def load_study(path) -> SensitivityStudy:
    """Read a sensitivity study file (``[study]`` and ``[[input]]``).

    Parameters
    ----------
    path : str or Path
        The study file; the paths in it are relative to its folder.

    Returns
    -------
    SensitivityStudy

    Raises
    ------
    ConfigError
        Naming the file, the field, the value and what is allowed.
    """
    return load_study_file(path, "sensitivity study", parse_study)


def run_study(study: SensitivityStudy, out_dir, *, workers=None, progress: bool = True, report=None,
              demonstration: bool = False) -> dict:
    """Standalone thresholds, the coupled one-at-a-time sweep, tables, tornado plots and report.html.

    Parameters
    ----------
    study : SensitivityStudy
        The study (:func:`load_study`).
    out_dir : str or Path
        The output folder (the coupled sweep in ``out_dir/sweep``, resumable).
    workers : int, optional
        Parallel runs of the coupled sweep (default: the number of cores).
    progress : bool
        Show the progress bars (standalone thresholds, the sweep).
    report : Report, optional
        Add the sections to this report (default: a new one).
    demonstration : bool
        Label a new report "demonstration, not for decisions".

    Returns
    -------
    dict
        ``standalone`` and ``coupled`` (the tables) and ``report`` (the path of report.html).
    """
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    report = report or Report("Sensitivity of the crosswind results to uncertain inputs", demonstration=demonstration,
                              subtitle=scenario_facts(study.scenario).road_text())
    stand = standalone_table(study, progress=progress)
    stand.to_csv(out_dir / "sensitivity_standalone.csv", index=False)
    coupled = pd.DataFrame()
    if study.coupled and any(i.coupled for i in study.inputs):
        spec, labels = sweep_spec(study)
        print(summary(run_sweep(spec, out_dir / "sweep", workers=workers, progress=progress)))
        coupled = coupled_table(out_dir / "sweep", labels, study)
        coupled.to_csv(out_dir / "sensitivity_coupled.csv", index=False)
    ranges = pd.DataFrame([{"input": i.name, "low": i.low, "base": i.base, "high": i.high,
                            "standalone": i.standalone, "coupled": i.coupled, "source": i.source} for i in study.inputs])
    ranges.to_csv(out_dir / "sensitivity_inputs.csv", index=False)
    fig = tornado_figure(study, stand, coupled)
    fig.savefig(out_dir / "sensitivity_tornado.png", dpi=110, bbox_inches="tight")
    runs = run_facts(out_dir / "sweep") if len(coupled) else None
    report_sections(report, study, stand, coupled, ranges, fig, facts=scenario_facts(study.scenario), runs=runs)
    path = report.write(out_dir / "report.html")
    return {"standalone": stand, "coupled": coupled, "report": path}
