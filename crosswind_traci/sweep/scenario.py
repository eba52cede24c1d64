"""A run's scenario file: the base scenario with the run's parameters written in.

Every run directory keeps the exact scenario it ran (``sweep_scenario.toml``), so one run can be repeated
alone with ``crosswind run DIR/runs/RUN/sweep_scenario.toml --seed SEED``.
"""
from __future__ import annotations

import copy
import datetime as _dt
import json
import math
import re
from pathlib import Path

from .._toml import read_toml
from .parameters import PARAMETERS

_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE_KEY.match(k) else json.dumps(k)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (_dt.datetime, _dt.date, _dt.time)):
        return v.isoformat()
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dumps_toml(data: dict) -> str:
    """A dict as TOML text (tables as [headers], arrays of tables inline); ``tomllib`` reads it back.

    Parameters
    ----------
    data : dict
        Tables, strings, numbers, booleans, dates, lists (nested freely).

    Returns
    -------
    str
    """
    lines: list[str] = []

    def emit(table: dict, prefix: tuple):
        scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
        tables = {k: v for k, v in table.items() if isinstance(v, dict)}
        if prefix and (scalars or not tables):
            lines.append("[" + ".".join(_key(p) for p in prefix) + "]")
        for k, v in scalars.items():
            lines.append(f"{_key(k)} = {_value(v)}")
        if scalars:
            lines.append("")
        for k, v in tables.items():
            emit(v, prefix + (k,))

    emit(data, ())
    return "\n".join(lines).rstrip() + "\n"


def _absolutise(node, base_dir: Path):
    """Turn relative strings that name an existing file or folder next to the base scenario into absolute
    paths, so the run's copy of the scenario, written elsewhere, still finds its network and site files."""
    if isinstance(node, dict):
        return {k: _absolutise(v, base_dir) for k, v in node.items()}
    if isinstance(node, list):
        return [_absolutise(v, base_dir) for v in node]
    if isinstance(node, str) and node and not Path(node).is_absolute() and ("/" in node or "." in node):
        candidate = base_dir / node
        try:
            if candidate.exists():
                return str(candidate.resolve())
        except OSError:
            pass
    return node


def set_dotted(data: dict, path: str, value) -> None:
    """Set ``data[a][b][c] = value`` for ``path = "a.b.c"``, creating tables on the way.

    Parameters
    ----------
    data : dict
        The nested tables, changed in place.
    path : str
        The dotted path.
    value : object
        The value set.
    """
    *heads, last = path.split(".")
    node = data
    for head in heads:
        nxt = node.get(head)
        if not isinstance(nxt, dict):
            nxt = {}
            node[head] = nxt
        node = nxt
    node[last] = value


def load_base(scenario: str | None) -> dict:
    """The base scenario as a dict with its relative paths made absolute.

    Parameters
    ----------
    scenario : str or Path or None
        The base scenario file (None: no base scenario, e.g. stand-in runs).

    Returns
    -------
    dict
        Its tables (``{}`` without a file); strings naming a file or folder next to it made absolute.

    Raises
    ------
    ConfigError
        The file does not exist or is not TOML (naming it).
    """
    if scenario is None:
        return {}
    path = Path(scenario)
    return _absolutise(read_toml(path, "scenario"), path.parent)


def run_scenario_text(base: dict, parameters: dict, extra: dict | None = None) -> str:
    """The TOML text of one run's scenario: ``base`` with each parameter at its scenario path.

    Parameters
    ----------
    base : dict
        The base scenario (:func:`load_base`).
    parameters : dict
        The run's parameters (names of :data:`~.parameters.PARAMETERS`).
    extra : dict, optional
        Top-level tables added as they are (e.g. the stand-in's ``[standin]``).

    Returns
    -------
    str
    """
    data = copy.deepcopy(base)
    for name, value in parameters.items():
        path = PARAMETERS[name].scenario_path
        if name == "policy":
            value = policy_table(value, base.get("policy", {}))
        if name == "demand_level" and isinstance(value, str):
            name, path = "demand_route_files", "demand.route_files"
            value = level_route_files(value, base.get("demand", {}).get("route_files", []))
        if path is not None:
            set_dotted(data, path, value)
    for key, value in (extra or {}).items():
        data[key] = copy.deepcopy(value)
    return dumps_toml(data)


def level_route_files(level: str, route_files) -> list[str]:
    """The route files of a named demand level: ``NET.LEVEL.rou.xml`` next to the base scenario's
    ``NET.OTHER.rou.xml`` (the networks' naming, sumo_nets/*/NET.<level>.rou.xml).

    Parameters
    ----------
    level : str
        The demand level (``night``, ``normal``, ``peak``).
    route_files : str or list of str
        The base scenario's route files.

    Returns
    -------
    list of str

    Raises
    ------
    ValueError
        A route file of that level does not exist.
    """
    files = [route_files] if isinstance(route_files, str) else list(route_files)
    out = []
    for f in files:
        p = Path(f)
        parts = p.name.split(".")
        if len(parts) >= 4 and parts[-2:] == ["rou", "xml"]:
            candidate = p.with_name(".".join([*parts[:-3], level, "rou", "xml"]))
            if candidate.is_file():
                out.append(str(candidate))
                continue
        raise ValueError(f"demand level {level!r}: no route file {p.parent}/<net>.{level}.rou.xml next to {p}")
    return out


def policy_table(value, base_policy: dict) -> dict:
    """A policy parameter as the coupling's [policy] table: a library name (coupling.policy_library.POLICIES) is
    converted, with class groups (high_sided, bus) resolved against the shipped vehicle classes; the base
    scenario's anemometer choice is kept.

    Parameters
    ----------
    value : str or dict
        A library name or a ``[policy]`` table.
    base_policy : dict
        The base scenario's ``[policy]`` table.

    Returns
    -------
    dict
    """
    if isinstance(value, str):
        from ..coupling.policy_library import POLICIES, scenario_table, shipped_class_heights

        value = scenario_table(POLICIES[value], shipped_class_heights() or None)
    table = dict(value)
    if "anemometer" in base_policy and "anemometer" not in table:
        table["anemometer"] = base_policy["anemometer"]
    return table


def run_options(parameters: dict) -> list[str]:
    """The ``crosswind run`` options that carry parameters (they override the scenario file).

    Parameters
    ----------
    parameters : dict
        The run's parameters.

    Returns
    -------
    list of str
    """
    options: list[str] = []
    for name, value in parameters.items():
        opt = PARAMETERS[name].cli_option
        if opt is not None:
            options += [opt, str(value)]
    return options
