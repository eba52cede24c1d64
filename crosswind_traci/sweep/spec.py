"""Reading SWEEP.toml and expanding it into runs.

A sweep file::

    [sweep]
    scenario = "../../sumo_nets/expressway/scenario.toml"  # base scenario, relative to this file
    replicates = 2          # seeds per parameter point (adds the parameter `replicate` = 0, 1, ...)
    max_retries = 2         # a crashed run is retried this many times per invocation
    timeout_s = 900         # a run still going after this is killed and counts as crashed
    run_options = ["--mode", "fast"]   # passed to every `crosswind run` (none that sets a parameter below)
    # common_random_numbers = ["policy", "barrier_layout", "mode", "end_s"]  # left out of the seed

    [fixed]                 # the same for every run
    end_s = 360             # absolute SUMO end time, warm-up included: 60 s coupled after the default
                            # 300 s warm-up (crosswind run refuses end_s <= begin_s + demand.warmup_s)

    [grid]                  # the cartesian product of these lists
    wind_speed_mps = [15.0, 25.0]
    wind_direction_deg = [90.0, 270.0]

    [random]                # seeded random samples, crossed with the grid
    samples = 4
    seed = 7
    turbulence_intensity = { distribution = "uniform", low = 0.1, high = 0.2 }

The runs are grid points x random samples x replicates. A run's parameters are a dict; its id is a hash of
all of them, and its seed is ``seeds.seed_from_parameters`` of all but the common-random-number
(treatment) parameters. Sample ``i`` of parameter ``p`` is drawn from a generator keyed by ``(seed, p, i)``,
so adding samples, grid values or replicates never changes an existing run's parameters, id or seed. A
real-valued parameter's integers are floats (:func:`~.parameters.normalise`): 15 and 15.0 are one run.
With ``crosswind run`` as the runner, every run is checked as that command checks it before SUMO starts
(:mod:`.run_check`) when the file is expanded.

File-valued parameters (``barrier_layout``: a site file) are given relative to the sweep file (or
absolute); the run's scenario gets the absolute path, but its id and seed hash the file's *content*
(:func:`file_digest`), never its path: moving or copying a sweep folder with its files and resuming there
re-runs nothing, and a layout file whose content changed is a new run.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import sys
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .. import seeds
from .._toml import check_keys, check_number, check_table, check_tables, existing_file, integer, number, string
from ..coupling.provenance import file_digest as bytes_digest
from ..coupling.run import parse_run_options
from ..errors import ConfigError
from .parameters import FILE_PARAMETERS, OVERRIDING_OPTIONS, PARAMETERS, check_parameter, normalise
from .run_check import check_run_scenarios
from .scenario import level_route_files, load_base
from .study_file import load_study_file

#: `runner` names -> the command a run is executed with (the scenario file, --out and --seed follow).
RUNNERS = {
    "crosswind-run": [sys.executable, "-m", "crosswind_traci.cli", "run"],
    "standin": [sys.executable, "-m", "crosswind_traci.sweep.standin"],
}

_SWEEP_KEYS = {"scenario", "replicates", "max_retries", "timeout_s", "run_options",
               "common_random_numbers", "runner", "command", "name", "standin"}
_TOP_KEYS = {"sweep", "fixed", "grid", "random"}
_DISTRIBUTIONS = {"uniform": ("low", "high"), "loguniform": ("low", "high"),
                  "normal": ("mean", "std"), "choice": ("values",), "integers": ("low", "high")}


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep.

    Attributes
    ----------
    run_id : str
        :func:`run_id_of` its parameters.
    parameters : dict
        Parameter name -> value (file-valued ones as absolute paths).
    seed : int
        :func:`seed_of` its parameters.
    """

    run_id: str
    parameters: dict
    seed: int


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep file (:func:`parse_sweep`).

    Attributes
    ----------
    file : str
        The sweep file.
    name : str
        ``sweep.name`` (default: the file's stem).
    scenario : str or None
        The base scenario, absolute (None for stand-in runs or a custom command without one).
    command : tuple of str
        The argv prefix of every run.
    run_options : tuple of str
        Options passed to every run.
    max_retries : int
        Retries of a crashed run per invocation.
    timeout_s : float
        A run still going after this long is killed (and counts as crashed) [s].
    common_random_numbers : tuple of str
        The parameters left out of the seed.
    runs : tuple of RunSpec
        The expanded runs.
    standin : dict
        ``sweep.standin``: the stand-in run's settings.
    """

    file: str
    name: str
    scenario: str | None
    command: tuple
    run_options: tuple
    max_retries: int
    timeout_s: float
    common_random_numbers: tuple
    runs: tuple = field(repr=False)
    standin: dict = field(default_factory=dict, repr=False)


def _looks_like_path(text: str) -> bool:
    return bool(text) and ("/" in text or "." in text)


def _canonical(node, folder: Path, depth: int):
    """A TOML value with every string that names an existing file (absolute, or relative to ``folder``)
    replaced by that file's digest: what the file says, not where it and its references lie."""
    if isinstance(node, dict):
        return {k: _canonical(v, folder, depth) for k, v in node.items()}
    if isinstance(node, list):
        return [_canonical(v, folder, depth) for v in node]
    if isinstance(node, str) and _looks_like_path(node):
        candidate = Path(node) if Path(node).is_absolute() else folder / node
        try:
            if candidate.is_file():
                return _file_digest(candidate.resolve(), depth + 1)
        except OSError:
            pass
    return node


def _file_digest(path: Path, depth: int = 0) -> str:
    if path.suffix == ".toml" and depth < 4:
        try:  # re-read every time: what it references may have changed while it did not
            doc = tomllib.loads(path.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, tomllib.TOMLDecodeError):
            doc = None
        if doc is not None:  # comments and layout dropped, file references by content
            data = json.dumps(_canonical(doc, path.parent, depth), sort_keys=True, separators=(",", ":"),
                              default=str).encode("utf-8")
            return "blake2b:" + hashlib.blake2b(data, digest_size=16).hexdigest()
    return bytes_digest(path)   # the run's own record of its inputs (cached: networks are large)


def file_digest(path: str | Path) -> str:
    """The content digest of a file, independent of where it lies.

    Bytes for most files; for a TOML file its parsed content (comments dropped) with every reference to
    another existing file (absolute, or relative to the TOML file) replaced by that file's digest (e.g. a
    site file's ``site.network``), four levels deep.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str
        ``"blake2b:"`` and 32 hex digits.
    """
    return _file_digest(Path(path).resolve())


def identity_of(parameters: dict) -> dict:
    """The parameters as they enter a run's id and seed: each in its canonical form
    (:func:`~.parameters.normalise`: 15 and 15.0 are one value), file-valued ones by content
    (:func:`file_digest`).

    Parameters
    ----------
    parameters : dict
        A run's parameters.

    Returns
    -------
    dict
    """
    out = {name: normalise(name, value) for name, value in parameters.items()}
    for name in FILE_PARAMETERS:
        if isinstance(out.get(name), str) and Path(out[name]).is_file():
            out[name] = file_digest(out[name])
    return out


def run_id_of(parameters: dict) -> str:
    """A run's id: a short stable hash of all its parameters (canonical JSON; files by content).

    Parameters
    ----------
    parameters : dict
        A run's parameters.

    Returns
    -------
    str
        ``"run-"`` and 12 hex digits.
    """
    payload = json.dumps(identity_of(parameters), sort_keys=True, separators=(",", ":"), default=str)
    return "run-" + hashlib.blake2b(payload.encode("utf-8"), digest_size=6).hexdigest()


def seed_of(parameters: dict, common_random_numbers: tuple) -> int:
    """A run's seed: a hash of its parameters (files by content) except the common-random-number
    (treatment) ones.

    Parameters
    ----------
    parameters : dict
        A run's parameters.
    common_random_numbers : tuple of str
        The parameters left out of the seed.

    Returns
    -------
    int
        :func:`crosswind_traci.seeds.seed_from_parameters` of the rest.
    """
    return seeds.seed_from_parameters({k: v for k, v in identity_of(parameters).items()
                                       if k not in common_random_numbers})


def _resolve_file(name: str, value, base_dir: Path):
    """A file-valued parameter relative to the sweep file, made absolute (the run reads it elsewhere)."""
    if name in FILE_PARAMETERS and isinstance(value, str) and value and not Path(value).is_absolute():
        return str((base_dir / value).resolve())
    return value


def _check_distribution(dist, field_: str, file) -> None:
    """A ``[random]`` parameter's table: a known distribution with its parameters."""
    if not isinstance(dist, dict):
        raise ConfigError(field_, dist, "a table {distribution = ..., ...}", file=file)
    kind = string(dist, f"{field_}.distribution", file, required=True, choices=_DISTRIBUTIONS)
    for key in _DISTRIBUTIONS[kind]:
        if key not in dist:
            raise ConfigError(f"{field_}.{key}", None, f"required for distribution {kind!r}", file=file)
    if kind == "choice" and (not isinstance(dist["values"], list) or not dist["values"]):
        raise ConfigError(f"{field_}.values", dist["values"], "a non-empty list", file=file)
    check_keys(dist, ("distribution", *_DISTRIBUTIONS[kind]), field_, file)
    if kind in ("uniform", "loguniform", "integers"):
        whole = kind == "integers"
        # loguniform draws exp(uniform(ln low, ln high)): low must be > 0
        low = check_number(dist["low"], f"{field_}.low", file, 0.0 if kind == "loguniform" else -math.inf,
                           lo_open=kind == "loguniform", integer=whole)
        check_number(dist["high"], f"{field_}.high", file, low, integer=whole)
    elif kind == "normal":
        check_number(dist["mean"], f"{field_}.mean", file)
        check_number(dist["std"], f"{field_}.std", file, 0.0)


def _draw(name: str, dist: dict, index: int, base_seed: int):
    """Sample ``index`` of parameter ``name`` from its (checked) distribution, keyed by (seed, name, index)."""
    kind = dist["distribution"]
    rng = seeds.generator(base_seed, "sample", name, index)
    if kind == "uniform":
        return float(rng.uniform(dist["low"], dist["high"]))
    if kind == "loguniform":
        return float(math.exp(rng.uniform(math.log(dist["low"]), math.log(dist["high"]))))
    if kind == "normal":
        return float(rng.normal(dist["mean"], dist["std"]))
    if kind == "integers":
        return int(rng.integers(dist["low"], dist["high"], endpoint=True))
    values = dist["values"]
    return values[int(rng.integers(len(values)))]


def _fixed_and_grid(data: dict, base_dir: Path, file: str) -> tuple[dict, dict]:
    """``[fixed]`` and ``[grid]``, file-valued parameters made absolute, every value checked."""
    fixed = {k: _resolve_file(k, v, base_dir) for k, v in check_table(data, "fixed", file).items()}
    grid = {k: [_resolve_file(k, v, base_dir) for v in vs] if isinstance(vs, list) else vs
            for k, vs in check_table(data, "grid", file).items()}
    for name, value in fixed.items():
        check_parameter(name, value, f"fixed.{name}", file)
        fixed[name] = normalise(name, value)
    for name, values in grid.items():
        field_ = f"grid.{name}"
        if name not in PARAMETERS:
            check_parameter(name, None, field_, file)
        if not isinstance(values, list) or not values:
            raise ConfigError(field_, values, "a non-empty list of values", file=file)
        for value in values:
            check_parameter(name, value, field_, file)
        if name in fixed:
            raise ConfigError(field_, name, "a parameter not also in [fixed]", file=file)
        grid[name] = [normalise(name, v) for v in values]
    return fixed, grid


def _random(data: dict, fixed: dict, grid: dict, file: str) -> tuple[int, int, dict]:
    """``[random]``: (samples, seed, {parameter: distribution table}), checked."""
    random = check_table(data, "random", file)
    samples = integer(random, "random.samples", file, default=0, lo=0)
    # checked as an integer, used as written: a float would round a seed above 2**53
    integer(random, "random.seed", file, lo=0)
    random_seed = int(random.get("seed", 0))
    distributions = {k: v for k, v in random.items() if k not in ("samples", "seed")}
    for name, dist in distributions.items():
        field_ = f"random.{name}"
        if name not in PARAMETERS:
            check_parameter(name, None, field_, file)
        _check_distribution(dist, field_, file)
        if name in grid or name in fixed:
            raise ConfigError(field_, name, "a parameter not also in [grid] or [fixed]", file=file)
    if distributions and samples == 0:
        raise ConfigError("random.samples", 0, "an integer >= 1 when [random] names parameters", file=file)
    if samples and not distributions:
        raise ConfigError("random", sorted(random), "at least one parameter distribution", file=file)
    if not grid and not distributions:
        raise ConfigError("grid", {}, "at least one parameter with a non-empty list of values "
                          "(or [random] samples)", file=file)
    return samples, random_seed, distributions


def _common_random_numbers(sweep: dict, file: str) -> tuple:
    """``sweep.common_random_numbers``: the parameters left out of the seed (default: the treatments)."""
    crn = sweep.get("common_random_numbers", [n for n, p in PARAMETERS.items() if p.treatment])
    if not isinstance(crn, list) or any(n not in PARAMETERS for n in crn):
        raise ConfigError("sweep.common_random_numbers", crn, "a list of parameter names", file=file)
    return tuple(crn)


def _command(sweep: dict, file: str) -> list:
    """The argv prefix of every run: ``sweep.command`` (``python`` = this interpreter) or ``sweep.runner``."""
    if "command" in sweep:
        command = sweep["command"]
        if not isinstance(command, list) or not command or not all(isinstance(c, str) for c in command):
            raise ConfigError("sweep.command", command, "a non-empty list of strings", file=file)
        return [sys.executable if c == "python" else c for c in command]
    return RUNNERS[string(sweep, "sweep.runner", file, default="crosswind-run", choices=RUNNERS)]


def _run_options(sweep: dict, file: str, command: list, set_here: dict) -> list:
    """``sweep.run_options``: extra options of every run. Never --out or --seed (the sweep sets them), nor an
    option that would override a parameter the sweep sets (``set_here``: name -> its table); for
    ``crosswind run`` they are parsed as it parses them, so that an unknown option is refused here."""
    run_options = sweep.get("run_options", [])
    if not isinstance(run_options, list) or not all(isinstance(o, str) for o in run_options):
        raise ConfigError("sweep.run_options", run_options, "a list of strings", file=file)
    if command == RUNNERS["crosswind-run"]:
        try:
            given = set(parse_run_options(run_options))
        except ConfigError as err:
            raise ConfigError("sweep.run_options", run_options, err.allowed, file=file) from None
    else:  # another program's options: by their exact names
        given = {o.split("=", 1)[0] for o in run_options if o.startswith("--")}
    for opt in ("--out", "--seed"):
        if opt in given:
            raise ConfigError("sweep.run_options", opt, "options other than --out and --seed (the sweep "
                              "sets them)", file=file)
    for opt, name in OVERRIDING_OPTIONS.items():
        if opt in given and name in set_here:
            raise ConfigError("sweep.run_options", opt, f"options that set no parameter of the sweep ({opt} would "
                              f"override {set_here[name]}.{name} in every run)", file=file)
    return run_options


def _base_scenario(sweep: dict, base_dir: Path, file: str) -> str | None:
    """``sweep.scenario`` made absolute; required unless the runs are the stand-in or a custom command."""
    if "scenario" in sweep:
        return str(existing_file(sweep["scenario"], "sweep.scenario", base_dir, file))
    if sweep.get("runner", "crosswind-run") != "standin" and "command" not in sweep:
        raise ConfigError("sweep.scenario", None, "the base scenario file of `crosswind run`", file=file)
    return None


def _expand(fixed: dict, grid: dict, distributions: dict, samples: int, random_seed: int, replicates: int,
            crn: tuple, base_dir: Path, file: str) -> list[RunSpec]:
    """The runs: grid points x random samples x replicates, each with its id and seed."""
    names = list(grid)
    grid_points = [dict(zip(names, combo)) for combo in itertools.product(*grid.values())] or [{}]
    sample_points = [{name: normalise(name, _resolve_file(name, _draw(name, dist, i, random_seed), base_dir))
                      for name, dist in distributions.items()} for i in range(samples)] or [{}]
    runs, seen = [], set()
    for g, s, r in itertools.product(grid_points, sample_points, range(replicates)):
        params = {**fixed, **g, **s, "replicate": r}
        for name, value in s.items():
            check_parameter(name, value, f"random.{name}", file)
        rid = run_id_of(params)
        if rid in seen:
            raise ConfigError("grid", params, "distinct parameter sets (a value is listed twice, 15 and 15.0 "
                              "included; files count by their content, so two identical layout files are one "
                              "run)", file=file)
        seen.add(rid)
        runs.append(RunSpec(rid, params, seed_of(params, crn)))
    return runs


def _check_demand_levels(runs: list, scenario: str | None, file: str) -> None:
    """Every named ``demand_level`` has its route file next to the base scenario's."""
    levels = {r.parameters["demand_level"] for r in runs if isinstance(r.parameters.get("demand_level"), str)}
    if not levels or scenario is None:
        return
    route_files = load_base(scenario).get("demand", {}).get("route_files", [])
    for level in sorted(levels):
        try:
            level_route_files(level, route_files)
        except ValueError as exc:
            raise ConfigError("demand_level", level, f"a level with its route file ({exc})", file=file) from None


def parse_sweep(data: dict, file: str = "<sweep>", base_dir: Path | None = None) -> SweepSpec:
    """Validate a sweep table and expand it into runs (see the module docstring for the format).

    Parameters
    ----------
    data : dict
        The sweep file's tables ``[sweep]``, ``[fixed]``, ``[grid]``, ``[random]``.
    file : str
        The file, named in errors.
    base_dir : str or Path, optional
        The folder that relative paths (the base scenario, file-valued parameters) start from (default:
        the working directory).

    Returns
    -------
    SweepSpec
        With every run (id, parameters, seed).

    Raises
    ------
    ConfigError
        Naming the file, the field, the value and what is allowed.
    """
    base_dir = Path(base_dir) if base_dir is not None else Path(".")
    check_tables(data, _TOP_KEYS, file)
    sweep = check_table(data, "sweep", file)
    check_keys(sweep, _SWEEP_KEYS, "sweep", file)
    fixed, grid = _fixed_and_grid(data, base_dir, file)
    samples, random_seed, distributions = _random(data, fixed, grid, file)
    replicates = integer(sweep, "sweep.replicates", file, default=1, lo=1)
    if "replicate" in grid or "replicate" in fixed or "replicate" in distributions:
        raise ConfigError("replicate", "replicate", "set through sweep.replicates only", file=file)
    crn = _common_random_numbers(sweep, file)
    command = _command(sweep, file)
    set_here = {**{n: "fixed" for n in fixed}, **{n: "grid" for n in grid}, **{n: "random" for n in distributions}}
    run_options = _run_options(sweep, file, command, set_here)
    timeout_s = number(sweep, "sweep.timeout_s", file, default=3600.0, lo=0.0, lo_open=True)
    scenario = _base_scenario(sweep, base_dir, file)
    runs = _expand(fixed, grid, distributions, samples, random_seed, replicates, crn, base_dir, file)
    _check_demand_levels(runs, scenario, file)
    standin = dict(check_table(sweep, "sweep.standin", file))
    if command == RUNNERS["crosswind-run"]:
        check_run_scenarios(runs, scenario, run_options, set_here, file)
    return SweepSpec(file=str(file), name=string(sweep, "sweep.name", file, default=Path(str(file)).stem),
                     scenario=scenario, command=tuple(command), run_options=tuple(run_options),
                     max_retries=integer(sweep, "sweep.max_retries", file, default=2, lo=0),
                     timeout_s=float(timeout_s), common_random_numbers=crn, runs=tuple(runs),
                     standin=standin)


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and expand SWEEP.toml (:func:`parse_sweep`; paths relative to the file).

    Parameters
    ----------
    path : str or Path
        The sweep file.

    Returns
    -------
    SweepSpec

    Raises
    ------
    ConfigError
        Naming the file, the field, the value and what is allowed.
    """
    return load_study_file(path, "SWEEP", parse_sweep)
