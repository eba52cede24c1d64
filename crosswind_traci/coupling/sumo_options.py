"""The SUMO options of a run: the ones every run pins, the ones the runner sets, the ones a scenario adds.

Every run pins the options of :data:`DEFAULT_SUMO_OPTIONS` (plus :data:`DEFAULT_INTERACTIVE_OPTIONS` in
interactive mode) unless the scenario's ``[sumo]`` table says otherwise; the runner sets the network,
demand, seed, times and state itself (:data:`RUNNER_OPTIONS`, refused in ``[sumo]``); every other name is
checked against this SUMO build's own list (:func:`sumo_option_names`) before SUMO starts.
"""
from __future__ import annotations

import functools
import math
import os
import re
import subprocess
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import sumo

from .._toml import check_number
from ..errors import ConfigError

#: SUMO options the runner sets itself; a scenario may not pin them in [sumo]
RUNNER_OPTIONS = frozenset({"net-file", "n", "route-files", "r", "additional-files", "a", "load-state",
                            "save-state.times", "save-state.files", "seed", "begin", "b", "end", "e", "scale",
                            "configuration-file", "c", "fcd-output"})

#: SUMO options every run pins unless the scenario says otherwise. Why each value:
#: - step-length 0.1 s: the coupling's SUMO step; the physics sub-steps inside it.
#: - collision.action warn: a wind-induced contact is recorded by the coupling as an event; SUMO's
#:   default (teleport) would remove the vehicles and break "nothing lost".
#: - time-to-teleport -1: a jam behind a closure must not make vehicles vanish (they are counted).
#: - no-step-log: the runner shows its own progress.
DEFAULT_SUMO_OPTIONS: dict[str, Any] = {
    "step-length": 0.1,
    "collision.action": "warn",
    "time-to-teleport": -1,
    "no-step-log": True,
}

#: options added in interactive mode; 0.8 m is the finest of the measured 0.8-1.8 m range (coupling.offset)
DEFAULT_INTERACTIVE_OPTIONS: dict[str, Any] = {"lateral-resolution": 0.8}

#: ``collision.action`` values that remove nobody (SUMO's teleport and remove take colliding vehicles out)
COLLISION_ACTIONS = ("warn", "none")


@functools.lru_cache(maxsize=1)
def sumo_option_types() -> dict[str, str]:
    """Every option name (and synonym) of this SUMO build with its type (``INT``, ``FLOAT``, ``TIME``,
    ``BOOL``, ``STR``, ``STR[]``, ``FILE``), from ``sumo --save-template``.

    Returns
    -------
    dict
        Option name -> SUMO's type name.
    """
    binary = os.path.join(sumo.SUMO_HOME, "bin", "sumo")
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "template.xml"
        subprocess.run([binary, "--save-template", str(out)], check=True, capture_output=True)
        root = ET.parse(out).getroot()
    types = {}
    for section in root:
        for opt in section:
            for name in (opt.tag, *opt.get("synonymes", "").split()):
                types[name] = opt.get("type", "STR")
    return types


def sumo_option_names() -> frozenset[str]:
    """Every option name (and synonym) of this SUMO build (:func:`sumo_option_types`).

    Returns
    -------
    frozenset of str
    """
    return frozenset(sumo_option_types())


#: SUMO's boolean spellings (utils/common/StringUtils, toBool)
_BOOL_WORDS = frozenset({"true", "false", "on", "off", "yes", "no", "1", "0", "x", "-"})
_TIME = re.compile(r"^-?(\d+:){0,3}\d+(\.\d*)?$")


def _value_fits(value, kind: str) -> bool:
    """Whether a scenario value can be given to a SUMO option of type ``kind`` (what SUMO would parse)."""
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    text = str(value).strip()
    if kind == "BOOL":
        return isinstance(value, bool) or text.lower() in _BOOL_WORDS
    if kind == "INT":
        return (number and float(value).is_integer()) or re.fullmatch(r"-?\d+", text) is not None
    if kind == "FLOAT":
        try:
            return math.isfinite(float(value)) and not isinstance(value, bool)
        except ValueError:
            return False
    if kind == "TIME":
        return (number and math.isfinite(value)) or _TIME.match(text) is not None
    return True


_TYPE_WORDS = {"BOOL": "true or false", "INT": "an integer", "FLOAT": "a number",
               "TIME": "a time in seconds (or H:MM:SS)"}


def sumo_tables(table: dict, file) -> tuple[dict, dict]:
    """A scenario's ``[sumo]`` and ``[sumo.interactive]`` tables, on top of the pinned defaults.

    Parameters
    ----------
    table : dict
        The ``[sumo]`` table (``interactive``: its sub-table).
    file : str or Path or None
        The scenario file, named in errors.

    Returns
    -------
    tuple of dict
        (options of every run, options added in interactive mode), by SUMO option name.

    Raises
    ------
    ConfigError
        An option the runner sets itself, a name this SUMO build does not know, a table or list value, a
        value SUMO cannot read as the option's type (``time-to-teleport = "abc"``), a ``collision.action``
        that removes vehicles, a step length outside [0.001, 1] s or a lateral resolution outside
        [0.1, 1.8] m.
    """
    every = dict(table)
    inter = every.pop("interactive", {})
    if not isinstance(inter, dict):
        raise ConfigError("sumo.interactive", inter, "a table of SUMO options", file=file)
    # TOML reads `collision.action = "warn"` as a nested table: SUMO's dotted option names come back flat
    every, inter = _flatten(every), _flatten(inter)
    known = sumo_option_types()
    for options, prefix in ((every, "sumo"), (inter, "sumo.interactive")):
        for key, value in options.items():
            if key in RUNNER_OPTIONS:
                raise ConfigError(f"{prefix}.{key}", value, "not here: the runner sets it from [network], "
                                  "[demand] and [scenario]", file=file)
            if key not in known:
                raise ConfigError(f"{prefix}.{key}", value, "a SUMO option name (see `sumo --help`)", file=file)
            if isinstance(value, (dict, list)):
                raise ConfigError(f"{prefix}.{key}", value, "a string, number or boolean", file=file)
            if not _value_fits(value, known[key]):
                raise ConfigError(f"{prefix}.{key}", value, f"{_TYPE_WORDS[known[key]]} (SUMO's type {known[key]} "
                                  f"for --{key})", file=file)
            if key == "collision.action" and str(value) not in COLLISION_ACTIONS:
                raise ConfigError(f"{prefix}.{key}", value, " or ".join(map(repr, COLLISION_ACTIONS)) + " (every "
                                  "vehicle stays in the simulation and is counted: SUMO's teleport and remove "
                                  "would take colliding vehicles out)", file=file)
    sumo_opts = {**DEFAULT_SUMO_OPTIONS, **every}
    check_number(sumo_opts["step-length"], "sumo.step-length", file, 0.001, 1.0)
    inter_opts = {**DEFAULT_INTERACTIVE_OPTIONS, **inter}
    # the offset mechanism is measured for 0.8-1.8 m (coupling.offset)
    check_number(inter_opts["lateral-resolution"], "sumo.interactive.lateral-resolution", file, 0.1, 1.8)
    return sumo_opts, inter_opts


def _flatten(table: dict, prefix: str = "") -> dict:
    """A nested table's values by dotted name (TOML reads ``collision.action`` as a table)."""
    out = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = value
    return out
