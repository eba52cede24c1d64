"""The scenario parameters a sweep may vary, and where each one lands in a run.

Each sweep parameter maps to a dotted path in the scenario TOML that ``crosswind run`` reads and,
where ``crosswind run`` has an option in SUMO's style for it, to that option (the option wins over the
file, so both agree). Keeping the mapping in this one table is the seam to the coupling: if the scenario
schema changes, only this file changes.

*Treatment* parameters (a policy, a barrier layout, the coupling mode, the run length) are left out of a
run's seed by default, so runs that differ only in a treatment see the same wind and the same traffic
(common random numbers): their differences are the treatment's effect, not noise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from .._toml import check_number
from ..coupling.policy_library import POLICIES
from ..coupling.scenario import AERO_SCALE_RANGE, END_S_MAX, SHELTER_SCALE_RANGE
from ..errors import ConfigError


@dataclass(frozen=True)
class Parameter:
    """One sweepable scenario parameter.

    Attributes
    ----------
    name : str
        Name in SWEEP.toml (``[grid]``, ``[random]``, ``[fixed]``).
    scenario_path : str or None
        Dotted path in the scenario TOML the value is written to (None: option only).
    cli_option : str or None
        ``crosswind run`` option that carries the value (None: scenario file only).
    treatment : bool
        Left out of the run's seed by default (common random numbers across treatments).
    check : callable
        ``check(value, where, file)``: raises a ConfigError naming ``where`` and ``file`` unless ``value`` is
        valid.
    description : str
        What the value is, with its unit.
    """

    name: str
    scenario_path: str | None
    cli_option: str | None
    treatment: bool
    check: Callable[[Any, str, object], None]
    description: str


def _number(low: float = -math.inf, high: float = math.inf, *, integer: bool = False,
            low_open: bool = False, high_open: bool = False):
    """A check of a number in an interval (:func:`crosswind_traci._toml.check_number`); a real-valued one
    is marked ``real`` (its integers are normalised to floats: :func:`normalise`)."""
    def check(value, where, file):
        check_number(value, where, file, low, high, lo_open=low_open, hi_open=high_open, integer=integer)
    check.real = not integer
    return check


def _name_or_table(value, where, file):
    if not isinstance(value, (str, dict)):
        raise ConfigError(where, value, "a name (string) or a table", file=file)


def _policy(value, where, file):
    if isinstance(value, dict):
        return None

    if not (isinstance(value, str) and value in POLICIES):
        raise ConfigError(where, value, "a [policy] table of the coupling's scenario, or one of " + ", ".join(POLICIES),
                          file=file)


def _site_file(value, where, file):
    if not (isinstance(value, str) and Path(value).is_file()):
        raise ConfigError(where, value, "the path of an existing site TOML file, relative to the sweep file or "
                          "absolute (e.g. written by studies.barriers.write_layout_site)", file=file)


def _name(value, where, file):
    if not (isinstance(value, str) and value):
        raise ConfigError(where, value, "a non-empty name (string)", file=file)


def _mode(value, where, file):
    if value not in ("fast", "interactive"):
        raise ConfigError(where, value, "'fast' or 'interactive'", file=file)


_P = Parameter
#: Every parameter a sweep may set. Scenario paths follow crosswind_traci/coupling/scenario.py and docs/glossary.md
#: (``wind.speed_mps`` is ``U10``). The coupling's scenario reads all of them. The scenario loader is
#: the one place that validates a value against the network (e.g. a vehicle mix against the demand file's
#: vtypes); the checks here catch type and range mistakes when the sweep is expanded, before any run.
PARAMETERS: dict[str, Parameter] = {p.name: p for p in [
    _P("wind_speed_mps", "wind.speed_mps", "--wind-speed", False, _number(0.0, 80.0),
       "reference mean wind U10 [m/s] (docs/glossary.md)"),
    _P("wind_direction_deg", "wind.direction_deg", None, False, _number(0.0, 360.0, high_open=True),
       "wind direction, from, clockwise from north [deg]"),
    # 0-0.6 = coupling.scenario's range (wind.turbulence_intensity)
    _P("turbulence_intensity", "wind.turbulence_intensity", None, False, _number(0.0, 0.6),
       "longitudinal turbulence intensity Iu [-] (0 = no turbulence)"),
    _P("demand_level", "demand.route_files", None, False, _name,
       "demand level: night, normal or peak (the network's NET.<level>.rou.xml next to the base route file)"),
    # [0.01, 10] = coupling.scenario's range (demand.scale; scenario.py exports no constant for it)
    _P("demand_scale", "demand.scale", None, False, _number(0.01, 10.0),
       "factor on the network's demand [-]"),
    _P("vehicle_mix", "demand.vehicle_mix", None, False, _name_or_table,
       "vehicle mix: a level name of the network's demand file (its mix) or a table vtype -> share"),
    _P("driver_population", "drivers.population", None, False, _name_or_table,
       "driver population: a name of data/driver_populations.toml or a table of spreads "
       "(preview_time_spread_s, sampling_period_spread_s)"),
    # 0.05-1.5 = coupling.scenario's range (road.friction_coefficient)
    _P("friction", "road.friction_coefficient", None, False, _number(0.05, 1.5),
       "tyre-road friction coefficient mu [-]"),
    _P("policy", "policy", None, True, _policy,
       "operating rule: a name from crosswind_traci.coupling.policy_library.POLICIES or a [policy] table"),
    _P("barrier_layout", "network.site_file", None, True, _site_file,
       "wind-barrier layout: a site file with the layout's barriers (studies.barriers.write_layout_site)"),
    _P("mode", "scenario.mode", "--mode", True, _mode, "coupling mode: 'fast' or 'interactive'"),
    _P("end_s", "scenario.end_s", "--end", True, _number(0.0, END_S_MAX, low_open=True),
       "absolute SUMO end time [s], warm-up included (scenario.end_s; the coupled, measured part runs from "
       "begin_s + demand.warmup_s to end_s, so end_s must exceed that: 300 s with the defaults)"),
    _P("aero_coefficient_scale", "physics.aero_coefficient_scale", None, False,
       _number(*AERO_SCALE_RANGE), "factor on all aerodynamic coefficients [-] (sensitivity; 0: no wind loads)"),
    # 0.2-5 s = coupling.scenario's range (drivers.preview_time_s; scenario.py exports no constant for it)
    _P("preview_time_s", "drivers.preview_time_s", None, False, _number(0.2, 5.0),
       "driver preview time tau [s] (sensitivity)"),
    _P("shelter_factor_scale", "site.shelter_factor_scale", None, False, _number(*SHELTER_SCALE_RANGE),
       "factor on the site's shelter factors [-] (sensitivity)"),
    _P("replicate", None, None, False, _number(0, 1e9, integer=True),
       "replicate index: only enters the run's seed"),
]}


#: parameters whose value names a file: given relative to the sweep file (or absolute); a run's id and seed
#: hash the file's content, not its path (crosswind_traci.sweep.spec.identity_of)
FILE_PARAMETERS = frozenset({"barrier_layout"})


#: ``crosswind run`` options that would override a parameter: a sweep's ``run_options`` may not set a
#: parameter its ``[grid]``, ``[random]`` or ``[fixed]`` sets (the last value on the command line wins)
OVERRIDING_OPTIONS = {"--wind-speed": "wind_speed_mps", "--wind-direction": "wind_direction_deg", "--mode": "mode",
                      "--end": "end_s"}


def normalise(name: str, value: Any) -> Any:
    """A parameter's value in its one canonical form: an integer of a real-valued parameter as a float, so
    that 15 and 15.0 are one grid point (one run id, one seed); every other value as it is.

    Parameters
    ----------
    name : str
        The parameter's name.
    value : object
        Its value (checked).

    Returns
    -------
    object
    """
    real = getattr(PARAMETERS[name].check, "real", False) if name in PARAMETERS else False
    if real and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    return value


def check_parameter(name: str, value: Any, field: str, file: object) -> None:
    """Refuse an unknown parameter or a value outside its range.

    Parameters
    ----------
    name : str
        The parameter's name in SWEEP.toml.
    value : object
        Its value.
    field : str
        Where it stands in the sweep file (``grid.wind_speed_mps``), named in errors.
    file : str or Path or None
        The sweep file, named in errors.

    Raises
    ------
    ConfigError
        ``name`` is not in :data:`PARAMETERS`, or ``value`` is not valid for it.
    """
    if name not in PARAMETERS:
        raise ConfigError(field, name, "one of " + ", ".join(sorted(PARAMETERS)), file=file)
    PARAMETERS[name].check(value, field, file)
