"""Scenario files (TOML): loading, validation and CLI overrides, in one place.

A scenario names a network, its demand and site, the wind (``U10`` as ``wind.speed_mps``, direction,
turbulence intensity, seed), the policy, the coupling mode and the SUMO options the run uses. Everything is
checked here, before SUMO starts; every problem is a :class:`~crosswind_traci.errors.ConfigError` that
names the file, the field, the value and what is allowed. Paths are relative to the scenario file.

Layout (see ``sumo_nets/expressway/scenario.toml`` for a complete example)::

    [scenario]  name, seed (SUMO's --seed and the base of every derived seed), begin_s, end_s, mode
    [network]   net_file, site_file, additional_files
    [demand]    route_files, warmup_s, scale, vehicle_mix (a table vtype -> share, or a level name of the
                network's demand file: replaces the level's mix of build-nets' NET.LEVEL.rou.xml)
    [wind]      speed_mps (U10), direction_deg (from, clockwise from north), turbulence_intensity, seed
    [zones]     activation_gust_mps, hysteresis_mps, run_in_m
    [events]    near_miss_gap_m
    [drivers]   preview_time_s, preview_time_spread_s, sampling_period_spread_s, population (a name of
                data/driver_populations.toml or a table of the two spreads)
    [road]      friction_coefficient
    [physics]   aero_coefficient_scale (factor on every aerodynamic coefficient; 0-5, default 1)
    [site]      shelter_factor_scale (factor on every barrier's and cutting's shelter factor; 0-2, default 1)
    [policy]    anemometer, averaging_s, lag_s, [[policy.speed_limit]], [[policy.ban]], [policy.closure]
    [sumo]      SUMO options pinned for every run (step-length, time-to-teleport, collision.action, ...)
    [sumo.interactive]  options added in interactive mode only (lateral-resolution)
"""
from __future__ import annotations

import dataclasses
import gzip
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._toml import (check_keys, check_table, check_tables, existing_file, file_list, integer, number, read_toml,
                     string)
from ..errors import ConfigError
from ..physics.classes import vehicle_classes
from ..physics.driver import POPULATION_FIELDS, DriverPopulation, named_population
from ..physics.stability import check_population
from ..seeds import derive_seed
from .demand_check import check_vehicle_mix, check_vtype_classes
from .offset import MODES
from .rules import Ban, Closure, Policy, SpeedLimit
from .sumo_options import DEFAULT_INTERACTIVE_OPTIONS, DEFAULT_SUMO_OPTIONS, sumo_tables

@dataclass(frozen=True)
class WindConfig:
    """The reference wind of a run (docs/glossary.md: ``U10``, meteorological direction)."""

    speed_mps: float = 0.0
    direction_deg: float = 270.0
    #: Iu at 10 m over the site's terrain; None: EN 1991-1-4 Eq. 4.7 from the site's roughness length,
    #: 1 / ln(10 / z0) (0.285 for the expressway's z0 = 0.3 m); 0: no turbulence
    turbulence_intensity: float | None = None
    seed: int | None = None  # None: derived from the scenario seed


@dataclass(frozen=True)
class ZoneConfig:
    """Gust-zone activation (docs/glossary.md, "Gust zones")."""

    activation_gust_mps: float | None = None  # None: the coupling's default (see zones.py)
    hysteresis_mps: float = 1.0
    run_in_m: float = 100.0


@dataclass(frozen=True)
class DriverConfig:
    """The driver population (physics.DriverPopulation): the base driver's preview time (None: the
    calibrated default) and uniform spreads of tau and T (0: only the sampling phase varies)."""

    preview_time_s: float | None = None
    preview_time_spread_s: float = 0.0
    sampling_period_spread_s: float = 0.0

    def population(self):
        """Drivers around each class's own default driver (``physics.driver.default_driver(class)``),
        with ``preview_time_s`` (when given) replacing every class driver's preview time."""
        return DriverPopulation(preview_time_s=self.preview_time_s,
                                preview_time_spread_s=self.preview_time_spread_s,
                                sampling_period_spread_s=self.sampling_period_spread_s)

    def check(self, vehicle_classes, file=None, aero_scale: float = 1.0) -> None:
        """Verify every driver the population can draw for each class (physics.driver.check_population, with
        the run's aerodynamic scale: stronger aerodynamics can destabilise a driver), before SUMO starts: an
        unstable population is an error here, not a failed vehicle mid-run (and the verified box spares each
        drawn driver its own stability check).

        Parameters
        ----------
        vehicle_classes : iterable of str
            The run's crosswind classes.
        file : str or Path, optional
            The scenario file, named in errors.
        aero_scale : float
            The run's factor on the aerodynamic coefficients.

        Raises
        ------
        ConfigError
            A driver the population can draw is unstable for a class.
        """
        spreads = {"preview_time_spread_s": self.preview_time_spread_s,
                   "sampling_period_spread_s": self.sampling_period_spread_s}
        for cls in sorted(set(vehicle_classes)):
            try:
                check_population(cls, self.population(), aero_scale=aero_scale)
            except ConfigError as err:
                field = "drivers.population" if any(spreads.values()) else "physics.aero_coefficient_scale"
                raise ConfigError(field, spreads if any(spreads.values()) else aero_scale,
                                  f"drivers that are stable for class {cls!r} at aerodynamic scale {aero_scale:g}: "
                                  f"{err.allowed}", file=file) from None


@dataclass(frozen=True)
class Scenario:
    """A validated scenario. Build it with :func:`load_scenario`; change it with :func:`with_overrides`."""

    file: Path | None
    name: str
    net_file: Path
    route_files: tuple[Path, ...]
    site_file: Path | None = None
    additional_files: tuple[Path, ...] = ()
    seed: int = 42
    begin_s: float = 0.0
    end_s: float = 3600.0
    warmup_s: float = 300.0
    mode: str = "fast"
    wind: WindConfig = WindConfig()
    zones: ZoneConfig = ZoneConfig()
    policy: Policy = Policy()
    near_miss_gap_m: float = 0.6  # docs/glossary.md: SUMO's default minGapLat
    demand_scale: float = 1.0  # SUMO's --scale on the demand
    drivers: DriverConfig = DriverConfig()
    friction_scale: float = 1.0  # road friction on the tires' peak friction (1 dry; ~0.7 wet: docs/references.md)
    #: physics.aero_coefficient_scale: factor on all aerodynamic coefficients (physics.perturb)
    aero_coefficient_scale: float = 1.0
    #: site.shelter_factor_scale: factor on barrier and cutting shelter factors (network.site_edit.scale_shelter)
    shelter_factor_scale: float = 1.0
    #: demand.vehicle_mix resolved to (vtype, share) pairs; () = the route files' own mix
    vehicle_mix: tuple[tuple[str, float], ...] = ()
    sumo_options: tuple[tuple[str, Any], ...] = tuple(DEFAULT_SUMO_OPTIONS.items())
    interactive_options: tuple[tuple[str, Any], ...] = tuple(DEFAULT_INTERACTIVE_OPTIONS.items())
    vtype_classes: tuple[tuple[str, str], ...] = field(default=(), compare=False)

    @property
    def wind_seed(self) -> int:
        return self.wind.seed if self.wind.seed is not None else derive_seed(self.seed, "wind") % (2 ** 31)

    @property
    def step_length_s(self) -> float:
        return float(dict(self.sumo_options)["step-length"])

    def sumo_option_dict(self) -> dict[str, Any]:
        """The SUMO options this run uses (mode-dependent), as recorded in run.json."""
        opts = dict(self.sumo_options)
        if self.demand_scale != 1.0:
            opts["scale"] = self.demand_scale
        if self.mode == "interactive":
            opts.update(dict(self.interactive_options))
        return opts

    def sumo_args(self, *, binary: str = "sumo", load_state: Path | None = None,
                  begin_s: float | None = None, end_s: float | None = None) -> list[str]:
        """SUMO's command line for this scenario (network, demand, pinned options, seed).

        Parameters
        ----------
        binary : str
            The program (``sumo``, or the binary's path for the traci backend).
        load_state : Path, optional
            A state to start from (``--load-state``).
        begin_s, end_s : float, optional
            Times replacing the scenario's ``--begin`` / ``--end`` [s].

        Returns
        -------
        list of str
        """
        args = [binary, "-n", str(self.net_file), "-r", ",".join(str(p) for p in self.route_files),
                "--seed", str(int(self.seed))]
        if self.additional_files:
            args += ["-a", ",".join(str(p) for p in self.additional_files)]
        if load_state is not None:
            args += ["--load-state", str(load_state)]
        args += ["--begin", _fmt(self.begin_s if begin_s is None else begin_s),
                 "--end", _fmt(self.end_s if end_s is None else end_s)]
        for key, value in self.sumo_option_dict().items():
            if isinstance(value, bool):
                args += [f"--{key}", "true" if value else "false"]
            else:
                args += [f"--{key}", _fmt(value)]
        return args

    def to_dict(self) -> dict[str, Any]:
        """Every input, JSON-ready (paths as strings), for run.json."""
        def conv(obj):
            if isinstance(obj, Path):
                return str(obj)
            if dataclasses.is_dataclass(obj):
                return {f.name: conv(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
            if isinstance(obj, tuple):
                return [conv(o) for o in obj]
            return obj

        d = conv(self)
        d["policy"] = self.policy.record()
        d["sumo_options"] = self.sumo_option_dict()
        d["interactive_options"] = dict(self.interactive_options)
        d["vtype_classes"] = dict(self.vtype_classes)
        d["vehicle_mix"] = dict(self.vehicle_mix) or None
        d["wind_seed"] = self.wind_seed
        return d


def _fmt(value: Any) -> str:
    if isinstance(value, float) and value.is_integer():
        return str(int(value)) if abs(value) < 1e15 else repr(value)
    return str(value)


# ---------------------------------------------------------------------------------------------------
# loading and validation

def load_scenario(path_or_dict, *, base_dir: Path | None = None) -> Scenario:
    """Read and check a scenario: every field, before SUMO starts.

    Parameters
    ----------
    path_or_dict : str or Path or dict or Scenario
        A scenario TOML file, its parsed dict, or a Scenario (returned as it is).
    base_dir : str or Path, optional
        The folder a dict's relative paths start from (default: the working directory; a file's paths
        start from its own folder).

    Returns
    -------
    Scenario

    Raises
    ------
    ConfigError
        A missing or malformed file, an unknown table or key, a value out of its range, a missing
        network or route file, a vType without a crosswind class, an unknown SUMO option.
    """
    if isinstance(path_or_dict, Scenario):
        return path_or_dict
    if isinstance(path_or_dict, dict):
        raw, file = path_or_dict, None
        base = Path(base_dir) if base_dir is not None else Path.cwd()
    else:
        file = Path(path_or_dict)
        raw = read_toml(file, "scenario")
        base = file.parent
    return _build(raw, file, base)


_SECTIONS = {"scenario", "network", "demand", "wind", "zones", "events", "policy", "sumo", "drivers", "road",
             "physics", "site"}
_KEYS = {
    "scenario": {"name", "seed", "begin_s", "end_s", "mode"},
    "network": {"net_file", "site_file", "additional_files"},
    "demand": {"route_files", "warmup_s", "scale", "vehicle_mix"},
    "wind": {"speed_mps", "direction_deg", "turbulence_intensity", "seed"},
    "zones": {"activation_gust_mps", "hysteresis_mps", "run_in_m"},
    "events": {"near_miss_gap_m"},
    "drivers": {"preview_time_s", "preview_time_spread_s", "sampling_period_spread_s", "population"},
    "road": {"friction_coefficient"},
    "physics": {"aero_coefficient_scale"},
    "site": {"shelter_factor_scale"},
}
_POLICY_KEYS = {"anemometer", "reading", "averaging_s", "lag_s", "speed_limit", "ban", "closure"}
#: allowed ranges of the perturbation factors (sensitivity studies): 0 switches the wind's loads (or the
#: sheltered wind) off, a control; the upper bounds only catch unit mistakes (a percentage for a factor):
#: the coefficients are uncertain by +-15-20 % and the shelter factors by +-20 % (docs/references.md)
AERO_SCALE_RANGE = (0.0, 5.0)
SHELTER_SCALE_RANGE = (0.0, 2.0)
#: largest SUMO end time [s] a scenario, ``--end`` and a sweep's ``end_s`` may ask for (~116 days: far beyond
#: any storm; a larger number is a unit mistake, e.g. milliseconds)
END_S_MAX = 1e7
#: highest 10-minute mean wind speed on record near the ground [m/s]: 69.8 m/s at Muroto-misaki, Japan,
#: 10 Sep 1965 (JMA; the only higher one, 72.5 m/s in 1942, is the summit of Mt Fuji, 3776 m; docs/references.md).
#: U10 (10 m, open flat terrain) above it is taken, with a warning that names its reading in km/h.
U10_RECORD_MPS = 69.8


def _build(raw: dict, file: Path | None, base: Path) -> Scenario:
    """The Scenario of a parsed file: its tables and keys checked, then one reader per table."""
    check_tables(raw, _SECTIONS, file, describe="the tables " + ", ".join(sorted(_SECTIONS)))
    tables = {name: check_table(raw, name, file) for name in sorted(_SECTIONS)}
    for section, keys in _KEYS.items():
        check_keys(tables[section], keys, section, file)
    network = _network(tables["network"], file, base)
    dem = tables["demand"]
    route_files = tuple(file_list(dem, "demand.route_files", base, file, required=True))
    run = _run_section(tables["scenario"], file)
    demand = dict(warmup_s=number(dem, "demand.warmup_s", file, default=300.0, lo=0.0),
                  demand_scale=number(dem, "demand.scale", file, default=1.0, lo=0.01, hi=10.0))
    drivers = _drivers(tables["drivers"], file)
    perturbations = _perturbations(tables, file)
    wind = _wind(tables["wind"], file)
    zones = _zones(tables["zones"], file)
    near_miss = number(tables["events"], "events.near_miss_gap_m", file, default=0.6, lo=0.0, hi=5.0)
    policy = _policy(tables["policy"], file)
    sumo_opts, inter_opts = sumo_tables(tables["sumo"], file)
    vtype_classes = check_vtype_classes(route_files, file)
    vehicle_mix = ()
    if "vehicle_mix" in dem:
        vehicle_mix = check_vehicle_mix(dem["vehicle_mix"], route_files, dict(vtype_classes), file)
    name = string(tables["scenario"], "scenario.name", file, default=file.stem if file else "scenario")
    return Scenario(file=file, name=name, route_files=route_files, **network, **run, **demand, wind=wind,
                    zones=zones, policy=policy, near_miss_gap_m=near_miss, drivers=drivers, **perturbations,
                    vehicle_mix=vehicle_mix, sumo_options=tuple(sumo_opts.items()),
                    interactive_options=tuple(inter_opts.items()), vtype_classes=vtype_classes)


def xml_root(path: Path) -> str:
    """The tag of an XML file's root element (gzip-compressed or plain), read without parsing the rest.

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    str

    Raises
    ------
    ValueError
        The file is not XML (the parser's message), or is empty.
    """
    with open(path, "rb") as head:
        gz = head.read(2) == b"\x1f\x8b"
    try:
        with (gzip.open(path, "rb") if gz else open(path, "rb")) as fh:
            for _, elem in ET.iterparse(fh, events=("start",)):
                return elem.tag
    except (ET.ParseError, OSError, EOFError) as exc:  # OSError: a gzip header without a gzip body
        raise ValueError(f"not XML: {exc}") from None
    raise ValueError("no XML element in it")


def _network(net: dict, file, base: Path) -> dict:
    """``[network]``: the network file (required, a SUMO network: XML with a ``<net>`` root), the site file
    and additional files."""
    if "net_file" not in net:
        raise ConfigError("network.net_file", None, "a file path (required)", file=file)
    site = existing_file(net["site_file"], "network.site_file", base, file) if "site_file" in net else None
    net_file = existing_file(net["net_file"], "network.net_file", base, file)
    try:
        root = xml_root(net_file)
    except ValueError as exc:
        raise ConfigError("network.net_file", net["net_file"], f"a SUMO network file, XML with a <net> root ({exc})",
                          file=file) from None
    if root != "net":
        raise ConfigError("network.net_file", net["net_file"], f"a SUMO network file, XML with a <net> root (its root "
                          f"is <{root}>)", file=file)
    return dict(net_file=net_file, site_file=site,
                additional_files=tuple(file_list(net, "network.additional_files", base, file)))


def _run_section(sc: dict, file) -> dict:
    """``[scenario]``: the mode, SUMO's seed, begin and end."""
    mode = string(sc, "scenario.mode", file, default="fast", choices=MODES)
    seed = integer(sc, "scenario.seed", file, default=42, lo=0, hi=2 ** 31 - 1)
    begin_s = number(sc, "scenario.begin_s", file, default=0.0, lo=0.0)
    end_s = number(sc, "scenario.end_s", file, default=3600.0, lo=0.0, hi=END_S_MAX)
    if end_s <= begin_s:
        raise ConfigError("scenario.end_s", end_s, f"> scenario.begin_s = {begin_s}", file=file)
    return dict(mode=mode, seed=seed, begin_s=begin_s, end_s=end_s)


def _drivers(drivers: dict, file) -> DriverConfig:
    """``[drivers]``: the base driver's preview time and the spreads (or a named population)."""
    drv = _with_population(drivers, file)
    return DriverConfig(preview_time_s=number(drv, "drivers.preview_time_s", file, lo=0.2, hi=5.0),
                        preview_time_spread_s=number(drv, "drivers.preview_time_spread_s", file, default=0.0,
                                                     lo=0.0, hi=1.0),
                        sampling_period_spread_s=number(drv, "drivers.sampling_period_spread_s", file, default=0.0,
                                                        lo=0.0, hi=0.5))


def _perturbations(tables: dict, file) -> dict:
    """``[road]``, ``[physics]``, ``[site]``: the road friction and the two perturbation factors."""
    return dict(friction_scale=number(tables["road"], "road.friction_coefficient", file, default=1.0, lo=0.05,
                                      hi=1.5),
                aero_coefficient_scale=number(tables["physics"], "physics.aero_coefficient_scale", file,
                                              default=1.0, lo=AERO_SCALE_RANGE[0], hi=AERO_SCALE_RANGE[1]),
                shelter_factor_scale=number(tables["site"], "site.shelter_factor_scale", file, default=1.0,
                                            lo=SHELTER_SCALE_RANGE[0], hi=SHELTER_SCALE_RANGE[1]))


def _wind(w: dict, file) -> WindConfig:
    """``[wind]``: U10, its direction, the turbulence intensity and the wind's seed."""
    return WindConfig(speed_mps=number(w, "wind.speed_mps", file, default=0.0, lo=0.0, hi=80.0),
                      # [0, 360): 360 is north, written 0 (as sweeps require)
                      direction_deg=number(w, "wind.direction_deg", file, default=270.0, lo=0.0, hi=360.0,
                                           hi_open=True),
                      turbulence_intensity=number(w, "wind.turbulence_intensity", file, lo=0.0, hi=0.6),
                      seed=integer(w, "wind.seed", file, lo=0, hi=2 ** 31 - 1))


def _zones(z: dict, file) -> ZoneConfig:
    """``[zones]``: the activation gust, its hysteresis and the run-in."""
    return ZoneConfig(activation_gust_mps=number(z, "zones.activation_gust_mps", file, lo=0.0),
                      hysteresis_mps=number(z, "zones.hysteresis_mps", file, default=1.0, lo=0.0, hi=10.0),
                      run_in_m=number(z, "zones.run_in_m", file, default=100.0, lo=0.0, hi=2000.0))


def _tables(table: dict, where: str, file) -> list[dict]:
    """The array of tables at ``where`` (``[[policy.ban]]``), each a table."""
    value = table.get(where.rsplit(".", 1)[-1], [])
    if not isinstance(value, list):
        raise ConfigError(where, value, "an array of tables ([[" + where + "]])", file=file)
    for i, d in enumerate(value):
        if not isinstance(d, dict):
            raise ConfigError(f"{where}[{i}]", d, f"a TOML table (an array of tables [[{where}]])", file=file)
    return value


def _policy(p: dict, file) -> Policy:
    """``[policy]``: the anemometer reading and the rules (speed limits, bans, closure)."""
    check_keys(p, _POLICY_KEYS, "policy", file)
    reading = string(p, "policy.reading", file, default="mean", choices=("mean", "gust"))

    def rule(d: dict, where: str, cls, **extra):
        thr = number(d, f"{where}.threshold_mps", file, lo=0.0, hi=80.0, required=True)
        rel = number(d, f"{where}.release_mps", file, default=thr, lo=0.0, hi=80.0)
        if rel > thr:
            raise ConfigError(f"{where}.release_mps", rel, f"<= threshold_mps = {thr}", file=file)
        return cls(threshold_mps=thr, release_mps=rel,
                   min_duration_s=number(d, f"{where}.min_duration_s", file, default=600.0, lo=0.0), **extra)

    limits = []
    for i, d in enumerate(_tables(p, "policy.speed_limit", file)):
        where = f"policy.speed_limit[{i}]"
        limits.append(rule(d, where, SpeedLimit, speed_kmh=number(d, f"{where}.speed_kmh", file, lo=5.0, hi=200.0,
                                                                  required=True)))
    bans = []
    for i, d in enumerate(_tables(p, "policy.ban", file)):
        where = f"policy.ban[{i}]"
        classes = d.get("classes")
        if not isinstance(classes, list) or not classes or not all(isinstance(c, str) for c in classes):
            raise ConfigError(f"{where}.classes", classes, "a non-empty list of crosswind class names", file=file)
        known = set(vehicle_classes())
        for c in classes:
            if c not in known:
                raise ConfigError(f"{where}.classes", c, f"one of {sorted(known)}", file=file)
        bans.append(rule(d, where, Ban, classes=tuple(classes)))
    closure = None
    if "closure" in p:
        d = check_table(p, "policy.closure", file)
        closure = rule(d, "policy.closure", Closure,
                       detour_length_m=number(d, "policy.closure.detour_length_m", file, default=10_000.0, lo=0.0),
                       detour_delay_s=number(d, "policy.closure.detour_delay_s", file, default=600.0, lo=0.0))
    return Policy(anemometer=string(p, "policy.anemometer", file), reading=reading,
                  averaging_s=number(p, "policy.averaging_s", file, default=600.0, lo=1.0, hi=3600.0),
                  lag_s=number(p, "policy.lag_s", file, default=60.0, lo=0.0, hi=3600.0),
                  speed_limits=tuple(limits), bans=tuple(bans), closure=closure)


def _with_population(drivers: dict, file) -> dict:
    """The [drivers] table with ``population`` (a name of physics.driver.population_names() or a table of
    spreads) expanded into its spread keys; the same spread given both ways is an error (one way each)."""
    if "population" not in drivers:
        return drivers
    pop = drivers["population"]
    if isinstance(pop, str):
        spreads = named_population(pop)
    elif isinstance(pop, dict):
        unknown = sorted(set(pop) - set(POPULATION_FIELDS))
        if unknown:
            raise ConfigError(f"drivers.population.{unknown[0]}", pop[unknown[0]],
                              f"one of {', '.join(POPULATION_FIELDS)}", file=file)
        spreads = dict(pop)
    else:
        raise ConfigError("drivers.population", pop, "a population name or a table of spreads", file=file)
    both = sorted(set(spreads) & set(drivers))
    if both:
        raise ConfigError(f"drivers.{both[0]}", drivers[both[0]],
                          "not together with drivers.population (which sets it)", file=file)
    out = {k: v for k, v in drivers.items() if k != "population"}
    out.update(spreads)
    return out


# ---------------------------------------------------------------------------------------------------
# CLI overrides

def with_overrides(scenario: Scenario, *, end_s: float | None = None, seed: int | None = None,
                   mode: str | None = None, wind_speed_mps: float | None = None,
                   wind_direction_deg: float | None = None) -> Scenario:
    """The scenario with CLI overrides applied, checked like the file's values.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    end_s : float, optional
        ``--end``: SUMO's end time [s] in (begin, :data:`END_S_MAX`].
    seed : int, optional
        ``--seed``: SUMO's seed and the base of every derived seed, in [0, 2^31).
    mode : {"fast", "interactive"}, optional
        ``--mode``.
    wind_speed_mps : float, optional
        ``--wind-speed``: U10 [m/s] in [0, 80].
    wind_direction_deg : float, optional
        ``--wind-direction``: the wind's direction (from) [deg] in [0, 360).

    Returns
    -------
    Scenario
    """
    changes: dict[str, Any] = {}
    if end_s is not None:
        if not (math.isfinite(end_s) and scenario.begin_s < end_s <= END_S_MAX):
            raise ConfigError("--end", end_s, f"an end time in ({scenario.begin_s:g}, {END_S_MAX:g}] s "
                              "(> scenario.begin_s)")
        changes["end_s"] = float(end_s)
    if seed is not None:
        if not 0 <= seed < 2 ** 31:
            raise ConfigError("--seed", seed, "an integer in [0, 2^31)")
        changes["seed"] = int(seed)
    if mode is not None:
        if mode not in MODES:
            raise ConfigError("--mode", mode, " or ".join(MODES))
        changes["mode"] = mode
    wind = scenario.wind
    if wind_speed_mps is not None:
        if not (math.isfinite(wind_speed_mps) and 0 <= wind_speed_mps <= 80):
            raise ConfigError("--wind-speed", wind_speed_mps, "U10 in [0, 80] m/s")
        wind = dataclasses.replace(wind, speed_mps=float(wind_speed_mps))
    if wind_direction_deg is not None:
        if not (math.isfinite(wind_direction_deg) and 0 <= wind_direction_deg < 360):
            raise ConfigError("--wind-direction", wind_direction_deg, "a direction in [0, 360) deg (north: 0)")
        wind = dataclasses.replace(wind, direction_deg=float(wind_direction_deg))
    changes["wind"] = wind
    return dataclasses.replace(scenario, **changes)


def implausible_inputs(scenario: Scenario) -> list[str]:
    """Values inside their allowed ranges that are still very likely mistakes, in words (a run warns with
    :class:`~crosswind_traci.errors.ImplausibleInputWarning` and records them in run.json).

    A U10 above :data:`U10_RECORD_MPS` is beyond any 10-minute mean on record near the ground and most
    likely km/h typed as m/s: the message gives its reading in km/h.

    Parameters
    ----------
    scenario : Scenario
        The scenario with its overrides.

    Returns
    -------
    list of str
        One message per implausible value (empty: none).
    """
    out = []
    u10 = scenario.wind.speed_mps
    if u10 > U10_RECORD_MPS:
        where = f"{scenario.file}: " if scenario.file else ""
        out.append(f"{where}U10 (wind.speed_mps / --wind-speed) = {u10:g} m/s is beyond any 10-minute mean "
                   f"recorded near the ground ({U10_RECORD_MPS:g} m/s, Muroto-misaki 1965); if {u10:g} is km/h, "
                   f"U10 = {u10 / 3.6:.1f} m/s: pass --wind-speed {u10 / 3.6:.1f}")
    return out
