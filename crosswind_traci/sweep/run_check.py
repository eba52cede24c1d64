"""Every run of a sweep checked as ``crosswind run`` would check it, when the sweep is expanded.

A run's scenario is the base scenario with its parameters written in (:mod:`.scenario`) and its options
(the parameters' own and ``sweep.run_options``); :func:`check_run_scenarios` loads each distinct one with
:func:`crosswind_traci.coupling.run_inputs.check_run_inputs` (scenario, overrides, site, anemometer,
drivers, run length) before any run starts and before ``plan.json`` is written, ``--list`` included. An error
names the sweep file and the parameter when a parameter caused it (``grid.end_s``), else the base scenario
and its field; an implausible value (a U10 that looks like km/h) is a warning here as in the run.
"""
from __future__ import annotations

import tomllib
import warnings

from ..coupling.run import parse_run_options
from ..coupling.run_inputs import check_run_inputs
from ..coupling.scenario import implausible_inputs
from ..errors import ConfigError, ImplausibleInputWarning
from .parameters import PARAMETERS
from .scenario import load_base, run_options, run_scenario_text

#: ``crosswind run`` options -> the ``check_run_inputs`` override they set
_OVERRIDES = {"--end": "end_s", "--mode": "mode", "--wind-speed": "wind_speed_mps",
              "--wind-direction": "wind_direction_deg", "--seed": "seed"}


def _parameter_of(err: ConfigError, parameters: dict) -> str | None:
    """The run parameter that an error of the run's scenario is about (its scenario path or option)."""
    for name in parameters:
        p = PARAMETERS.get(name)
        if p is None:
            continue
        if p.cli_option is not None and err.field == p.cli_option:
            return name
        if p.scenario_path and (err.field == p.scenario_path or err.field.startswith(p.scenario_path + ".")
                                or err.field.startswith(p.scenario_path + "[")):
            return name
    return None


def _distinct_runs(runs, scenario: str, options):
    """Each distinct run scenario of a sweep once: (its runs' ids, parameters, scenario text, the options it
    is run with, the ``check_run_inputs`` overrides they set)."""
    base = load_base(scenario)
    fixed_options = parse_run_options(list(options))
    groups: dict = {}
    for run in runs:
        params = {k: v for k, v in run.parameters.items() if k != "replicate"}  # the replicate is only a seed
        text = run_scenario_text(base, params)
        key = (text, tuple([*run_options(params), *options]))
        if key not in groups:
            given = {**fixed_options, **parse_run_options(run_options(params))}
            overrides = {_OVERRIDES[o]: v for o, v in given.items() if o in _OVERRIDES}
            groups[key] = ([], params, text, given, overrides)
        groups[key][0].append(run.run_id)
    return list(groups.values())


def check_run_scenarios(runs, scenario: str | None, options, set_here: dict, file: str) -> None:
    """Check every distinct run scenario of a sweep as ``crosswind run`` does before SUMO starts.

    Parameters
    ----------
    runs : sequence of RunSpec
        The expanded runs.
    scenario : str or None
        The base scenario file (None: nothing to check).
    options : sequence of str
        ``sweep.run_options``.
    set_here : dict
        Parameter name -> the sweep file's table that sets it (``grid``, ``fixed``, ``random``).
    file : str
        The sweep file, named in errors.

    Raises
    ------
    ConfigError
        Naming the sweep file and ``TABLE.PARAMETER`` when a run's parameter is refused, else the base
        scenario (or the route or site file) and its field.
    """
    if scenario is None:
        return
    for ids, params, text, given, overrides in _distinct_runs(runs, scenario, options):
        try:
            checked, _ = check_run_inputs(tomllib.loads(text), overrides, load_state=given.get("--load-state"))
        except ConfigError as err:
            if err.file is not None and str(err.file) != str(scenario):
                raise  # about a route file, a site file, ...: it names its own file
            name = _parameter_of(err, params)
            if name is None:
                raise ConfigError(err.field, err.value, f"{err.allowed} (in every run of the sweep {file})",
                                  file=scenario) from None
            raise ConfigError(f"{set_here.get(name, 'grid')}.{name}", params[name],
                              f"a value `crosswind run` takes: {err}", file=file) from None
        for text in implausible_inputs(checked):
            warnings.warn(f"{file}: run {ids[0]}: {text}", ImplausibleInputWarning, stacklevel=4)


def envelope_refusals(runs, scenario: str, options=()) -> dict:
    """The runs of a sweep that ``crosswind run`` would refuse for its operating envelope (a class at a speed
    and local mean wind outside its drivers' stable set: :func:`crosswind_traci.coupling.run.checked_envelope`),
    for a study to leave out and report instead of running them to a failure.

    Parameters
    ----------
    runs : sequence of RunSpec
        The expanded runs.
    scenario : str
        The base scenario file.
    options : sequence of str
        ``sweep.run_options``.

    Returns
    -------
    dict of str to str
        Run id -> the refusal's text, for the refused runs only.
    """
    from ..coupling.run import checked_envelope  # the run's own check, lazily: it loads the wind model

    out = {}
    for ids, _, text, given, overrides in _distinct_runs(runs, scenario, options):
        checked, site = check_run_inputs(tomllib.loads(text), overrides, load_state=given.get("--load-state"))
        try:
            checked_envelope(checked, site)
        except ConfigError as err:
            if err.field != "operating envelope":
                raise
            out.update(dict.fromkeys(ids, str(err.allowed)))
    return out
