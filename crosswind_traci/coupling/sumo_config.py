"""A user's own SUMO configuration (``.sumocfg``) as a run's network, demand and SUMO options.

``crosswind run --sumo-config CFG.sumocfg --site SITE.toml --out DIR``, or ``[network] sumo_config`` in a
scenario, takes from the configuration (read here, before SUMO starts):

- ``net-file``, ``route-files`` and ``additional-files`` (relative paths from the configuration's folder,
  as SUMO reads them): the scenario's ``network.net_file``, ``demand.route_files`` and
  ``network.additional_files`` (giving them in the scenario as well is an error: one source each);
- ``begin``, ``end``, ``seed`` and ``scale``: the defaults of ``scenario.begin_s``, ``scenario.end_s``,
  ``scenario.seed`` and ``demand.scale`` (the scenario's values and the CLI options replace them);
- every other option (``step-length``, ``time-to-teleport``, ``lateral-resolution``, outputs such as
  ``tripinfo-output``, ...): passed to SUMO as the configuration says, replacing the runner's pinned defaults
  (:data:`~crosswind_traci.coupling.sumo_options.DEFAULT_SUMO_OPTIONS`); a scenario's ``[sumo]`` table
  replaces both. Output files named relative to the configuration land in its folder, as with ``sumo -c``.

The warm-up of a user's configuration is none unless asked (``demand.warmup_s`` or ``crosswind run
--warmup``): the user's simulation starts where the configuration says. Refused, each with a
:class:`~crosswind_traci.errors.ConfigError` naming the configuration, the option and what is allowed: a
file that is not a SUMO configuration, an option this SUMO build does not know, a missing input file, a
``step-length`` outside [0.001, 1] s, a ``collision.action`` that removes vehicles, the state options
(``load-state``, ``save-state.*``: use ``--load-state`` / ``--save-state``) and a nested ``configuration-file``.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._toml import check_number, existing_file
from ..errors import ConfigError
from .sumo_options import COLLISION_ACTIONS, sumo_option_types, sumo_tables

__all__ = ["SumoConfig", "config_route_files", "config_sumo_tables", "network_from_sumo_config", "read_sumo_config",
           "run_source", "without_options"]

#: options whose files are the run's network and demand (SUMO's names and synonyms)
FILE_OPTIONS = {"net-file": "net_file", "n": "net_file", "route-files": "route_files", "r": "route_files",
                "additional-files": "additional_files", "a": "additional_files"}
#: options that become the scenario's defaults: option -> (scenario field, kind)
DEFAULT_OPTIONS = {"begin": "begin_s", "b": "begin_s", "end": "end_s", "e": "end_s", "seed": "seed",
                   "scale": "demand_scale"}
#: options a run sets itself and a configuration may not: option -> what to use instead
REFUSED_OPTIONS = {"load-state": "crosswind run --load-state", "save-state.times": "crosswind run --save-state",
                   "save-state.files": "crosswind run --save-state", "configuration-file": "one configuration file",
                   "c": "one configuration file"}
#: root elements of a SUMO configuration (``sumoConfiguration``: older SUMO versions)
CONFIG_ROOTS = ("configuration", "sumoConfiguration")


@dataclass(frozen=True)
class SumoConfig:
    """A read and checked ``.sumocfg``.

    Attributes
    ----------
    file : Path
        The configuration.
    net_file : Path
    route_files, additional_files : tuple of Path
        Resolved from the configuration's folder; each exists.
    defaults : dict
        Scenario defaults it gives: ``begin_s``, ``end_s``, ``seed``, ``demand_scale``.
    options : dict
        Every other option (SUMO's name -> value; files resolved from the configuration's folder).
    """

    file: Path
    net_file: Path
    route_files: tuple[Path, ...] = ()
    additional_files: tuple[Path, ...] = ()
    defaults: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)


def _entries(root) -> list[tuple[str, str]]:
    """(option, value) of every option element (inside its section, or directly under the root)."""
    out = []
    for child in root:
        if child.get("value") is not None:
            out.append((child.tag, child.get("value")))
        for opt in child:
            if opt.get("value") is not None:
                out.append((opt.tag, opt.get("value")))
    return out


def _files(value: str, option: str, folder: Path, cfg: Path) -> tuple[Path, ...]:
    names = [v for v in value.replace(" ", ",").split(",") if v]
    return tuple(existing_file(v, option, folder, cfg) for v in names)


def read_sumo_config(path) -> SumoConfig:
    """Read a SUMO configuration and check it before SUMO starts.

    Parameters
    ----------
    path : str or Path
        The ``.sumocfg`` file.

    Returns
    -------
    SumoConfig

    Raises
    ------
    ConfigError
        Naming the configuration file, the option and what is allowed (see the module's docstring).
    """
    cfg = Path(path).resolve()
    if not cfg.is_file():
        raise ConfigError("--sumo-config", str(path), "an existing SUMO configuration file (.sumocfg)")
    try:
        root = ET.parse(cfg).getroot()
    except ET.ParseError as exc:
        raise ConfigError("configuration", str(cfg), f"a SUMO configuration, well-formed XML ({exc})",
                          file=cfg) from None
    if root.tag not in CONFIG_ROOTS:
        raise ConfigError("configuration", f"<{root.tag}>", "a SUMO configuration: XML with a <configuration> root "
                          "(sumo --save-configuration writes one)", file=cfg)
    known, folder = sumo_option_types(), cfg.parent
    files: dict[str, tuple[Path, ...]] = {}
    defaults: dict[str, Any] = {}
    options: dict[str, Any] = {}
    for option, value in _entries(root):
        if option in REFUSED_OPTIONS:
            raise ConfigError(option, value, f"not in the configuration: {REFUSED_OPTIONS[option]}", file=cfg)
        if option not in known:
            raise ConfigError(option, value, "a SUMO option name (see `sumo --help`)", file=cfg)
        if option in FILE_OPTIONS:
            files[FILE_OPTIONS[option]] = _files(value, option, folder, cfg)
        elif option in DEFAULT_OPTIONS:
            defaults[DEFAULT_OPTIONS[option]] = _default_value(option, value, cfg)
        elif known[option] == "FILE" and value:
            options[option] = str((folder / value).resolve())
        else:
            options[option] = value
    if not files.get("net_file"):
        raise ConfigError("net-file", None, "the network of the run (<input><net-file value=\"...\"/>)", file=cfg)
    if "step-length" in options:
        options["step-length"] = check_number(_number(options["step-length"], "step-length", cfg), "step-length",
                                              cfg, 0.001, 1.0)
    action = options.get("collision.action")
    if action is not None and action not in COLLISION_ACTIONS:
        raise ConfigError("collision.action", action, " or ".join(map(repr, COLLISION_ACTIONS)) + " (every vehicle "
                          "stays in the simulation and is counted)", file=cfg)
    return SumoConfig(cfg, files["net_file"][0], files.get("route_files", ()), files.get("additional_files", ()),
                      defaults, options)


def _number(value, option: str, cfg: Path) -> float:
    try:
        return float(value)
    except ValueError:
        raise ConfigError(option, value, "a number", file=cfg) from None


def _default_value(option: str, value: str, cfg: Path):
    """``begin`` / ``end`` [s], ``seed`` (an integer), ``scale`` (a factor) of a configuration."""
    if option == "seed":
        try:
            return int(value)
        except ValueError:
            raise ConfigError(option, value, "an integer in [0, 2^31)", file=cfg) from None
    if ":" in value and option in ("begin", "b", "end", "e"):  # H:MM:SS
        parts = [float(p) for p in value.split(":")]
        return sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
    return _number(value, option, cfg)


def network_from_sumo_config(net: dict, file, base: Path) -> dict:
    """``[network]`` of a scenario with ``sumo_config``: the configuration's files (the scenario may not
    name them too) and the site file.

    Parameters
    ----------
    net : dict
        The ``[network]`` table.
    file : Path or None
        The scenario file, named in errors.
    base : Path
        The folder the scenario's relative paths start from.

    Returns
    -------
    dict
        ``net_file``, ``site_file``, ``additional_files``, ``sumo_config`` (the file) and ``config``
        (:class:`SumoConfig`).
    """
    for key in ("net_file", "additional_files"):
        if key in net:
            raise ConfigError(f"network.{key}", net[key], "not with network.sumo_config (the configuration names "
                              "the network and its additional files)", file=file)
    where = existing_file(net["sumo_config"], "network.sumo_config", base, file)
    cfg = read_sumo_config(where)
    site = existing_file(net["site_file"], "network.site_file", base, file) if "site_file" in net else None
    return dict(net_file=cfg.net_file, site_file=site, additional_files=cfg.additional_files, sumo_config=cfg.file,
                config=cfg)


def config_route_files(cfg: SumoConfig, demand: dict, file) -> tuple[Path, ...]:
    """The route files of a configuration (``demand.route_files`` may not name them too).

    Parameters
    ----------
    cfg : SumoConfig
        The configuration.
    demand : dict
        The scenario's ``[demand]`` table.
    file : Path or None
        The scenario file, named in errors.

    Returns
    -------
    tuple of Path
    """
    if "route_files" in demand:
        raise ConfigError("demand.route_files", demand["route_files"], "not with network.sumo_config (the "
                          "configuration names the route files)", file=file)
    if not cfg.route_files:
        raise ConfigError("route-files", None, "the demand of the run (<input><route-files value=\"...\"/>)",
                          file=cfg.file)
    return cfg.route_files


def config_sumo_tables(table: dict, cfg: SumoConfig, file) -> tuple[dict, dict]:
    """The SUMO options of a run from a configuration: the pinned defaults, replaced by the configuration's
    options, replaced by the scenario's ``[sumo]`` table (checked as :func:`~crosswind_traci.coupling.
    sumo_options.sumo_tables` checks it).

    Parameters
    ----------
    table : dict
        The scenario's ``[sumo]`` table.
    cfg : SumoConfig
        The configuration.
    file : Path or None
        The scenario file, named in errors.

    Returns
    -------
    tuple of dict
        (options of every run, options added in interactive mode).
    """
    every, inter = sumo_tables(table, file)
    given = {k for k in table if k != "interactive"} | _dotted(table)
    for key, value in cfg.options.items():
        if key not in given:
            every[key] = value
    if "lateral-resolution" in cfg.options and "lateral-resolution" not in _dotted(table.get("interactive", {})):  # the user's sublane model, in both modes
        inter["lateral-resolution"] = every["lateral-resolution"]
    return every, inter


def _dotted(table: dict, prefix: str = "") -> set[str]:
    """The dotted names of a nested table's values (TOML reads ``collision.action`` as a table)."""
    out = set()
    for key, value in table.items():
        if isinstance(value, dict) and key != "interactive":
            out |= _dotted(value, f"{prefix}{key}.")
        else:
            out.add(f"{prefix}{key}")
    return out


def run_source(scenario, sumo_config=None, site=None, warmup_s=None):
    """What ``crosswind run`` runs: a scenario file, or a user's ``.sumocfg`` with its site, with the warm-up
    of ``--warmup`` (default: the scenario's; none for a ``.sumocfg``).

    Parameters
    ----------
    scenario : str or Path or None
        ``SCENARIO.toml``.
    sumo_config, site : str or Path, optional
        ``--sumo-config CFG.sumocfg`` and ``--site SITE.toml`` (instead of a scenario).
    warmup_s : float, optional
        ``--warmup`` [s]: plain SUMO before the coupled run, not counted (>= 0).

    Returns
    -------
    Scenario
        The loaded scenario (checked as a scenario file is).

    Raises
    ------
    ConfigError
        Both or neither of a scenario and ``--sumo-config``; ``--sumo-config`` without ``--site``; a
        negative or infinite ``--warmup``.
    """
    import dataclasses
    import math

    from .scenario import load_scenario

    if (scenario is None) == (sumo_config is None):
        raise ConfigError("SCENARIO / --sumo-config", scenario or sumo_config, "a scenario TOML, or --sumo-config "
                          "CFG.sumocfg with --site SITE.toml (a scenario names its .sumocfg in [network] sumo_config)")
    if scenario is not None and site is not None:
        raise ConfigError("--site", str(site), "only with --sumo-config (a scenario names its site in "
                          "[network] site_file)")
    if sumo_config is not None:
        if site is None:
            raise ConfigError("--site", None, "a site file for the network of --sumo-config (crosswind make-site "
                              "NET.net.xml --out SITE.toml writes one)")
        if not Path(site).is_file():
            raise ConfigError("--site", str(site), "an existing site file (crosswind make-site NET.net.xml --out "
                              "SITE.toml writes one)")
        cfg = Path(sumo_config)
        if not cfg.is_file():
            raise ConfigError("--sumo-config", str(sumo_config), "an existing SUMO configuration file (.sumocfg)")
        raw = {"scenario": {"name": cfg.name.split(".")[0]},
               "network": {"sumo_config": str(cfg.resolve()), "site_file": str(Path(site).resolve())}}
        loaded = load_scenario(raw)
    else:
        loaded = load_scenario(scenario)
    if warmup_s is not None:
        if not (math.isfinite(warmup_s) and warmup_s >= 0):
            raise ConfigError("--warmup", warmup_s, "a warm-up >= 0 s (0: none)")
        loaded = dataclasses.replace(loaded, warmup_s=float(warmup_s))
    return loaded


def without_options(args: list[str], *options: str) -> list[str]:
    """SUMO's command line without the given options and their values (a ``.sumocfg``'s FCD output when the
    run names its own).

    Parameters
    ----------
    args : list of str
        The command line.
    *options : str
        Options to drop (``"--fcd-output"``).

    Returns
    -------
    list of str
    """
    out, skip = [], False
    for a in args:
        if skip:
            skip = False
        elif a in options:
            skip = True
        else:
            out.append(a)
    return out
