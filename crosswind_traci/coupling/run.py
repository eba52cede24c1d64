"""``crosswind run SCENARIO.toml --out DIR`` and :func:`run_scenario`: a thin loop around the plugin.

1. load and validate the scenario (ConfigError before SUMO starts), apply CLI overrides; check the operating
   envelope (:func:`checked_envelope`: a class at a speed and local mean wind outside its drivers' stable
   set is refused, naming class, speed, wind and margins);
2. the warm state: the network full of traffic after ``demand.warmup_s`` of plain SUMO, saved with
   ``simulation.saveState`` and cached per network + demand + seed + SUMO options (``--load-state`` /
   ``--save-state`` name one explicitly); the warm-up is never counted as exposure;
3. SUMO (libsumo, or the ``sumo`` binary over a socket with ``--backend traci``) from the warm state to
   ``end_s``, calling :class:`~crosswind_traci.coupling.plugin.CrosswindCoupling` after every step and the
   policy controller every step;
4. the outputs (``events.parquet``, ``exposure.parquet``, ``run.json``, ``conflicts.xml``) as one set
   (:mod:`~crosswind_traci.coupling.output_set`): ``run.json`` first with ``"complete": false`` and the
   run's parameters, last with ``"complete": true``. A SUMO error mid-run flushes the partial outputs,
   marks ``run.json`` ``"complete": false`` (reason ``error``) and raises
   :class:`~crosswind_traci.errors.SimulationError` (``crosswind run`` exits 1); SIGINT or SIGTERM does the
   same with the reason ``interrupted`` (:mod:`~crosswind_traci.coupling.interrupts`; exit status 130 or
   143).
"""
from __future__ import annotations

import argparse
import math
import platform
import sys
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..errors import ConfigError, CrosswindError, ImplausibleInputWarning, SimulationError, StorageError
from ._traci_calls import sumo_binary, sumo_errors, sumo_module
from .envelope import mean_wind, run_envelope
from .interrupts import Interruptible, RunInterrupted
from .output_set import OutputSet, package_versions, prepare_out_dir
from .plugin import CrosswindCoupling
from .policy import PolicyController
from .provenance import file_digest, input_digests
from .run_inputs import apply_perturbations, check_run_inputs
from .scenario import Scenario, implausible_inputs
from .sumo_config import run_source, without_options
from .warm_state import resolve_warm_state, warm_state_cache_dir

__all__ = ["RunResult", "apply_perturbations", "build_parser", "build_wind_source", "build_zones",
           "check_run_inputs", "checked_envelope", "main", "parse_run_options", "run_scenario", "write_outputs_for"]
from .windsource import FieldWind
from .zones import DEFAULT_ACTIVATION_GUST_MPS, zones_from_gust_profile

#: chainage step of the gust profile from which the zones are built [m]
ZONE_PROFILE_STEP_M = 10.0
#: the height at which zones are judged [m]: a car's mid-height (the lowest vehicles; a conservative
#: choice would be the tallest class's, which sees more wind: the activation speed has the margin)
ZONE_HEIGHT_M = 1.0


@dataclass
class RunResult:
    """A finished run: its folder, whether it ran to its end, its record (run.json) and its files."""

    out_dir: Path
    complete: bool
    info: dict
    paths: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------------------------
# wind and zones
def build_wind_source(scenario: Scenario, site, duration_s: float):
    """The run's wind: the site's WindField (crosswind_traci.wind.field) through :class:`FieldWind`.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario (its wind and seeds).
    site : Site
        Its site.
    duration_s : float
        The run's length [s] (the turbulence's period).

    Returns
    -------
    FieldWind
    """
    return FieldWind.for_scenario(scenario, site, duration_s=duration_s)


def build_zones(scenario: Scenario, site, wind) -> tuple:
    """Gust zones of every carriageway from the wind's zone gust profile at ``ZONE_HEIGHT_M``.

    Every ``ZONE_PROFILE_STEP_M`` of chainage: a zone opens where the gust reaches the activation gust and
    closes below it minus the hysteresis, with a run-in (:func:`~crosswind_traci.coupling.zones.
    zones_from_gust_profile`); tunnels are never part of a zone (docs/glossary.md, "Gust zones").

    Parameters
    ----------
    scenario : Scenario
        The run's scenario (its ``[zones]``).
    site : Site
        Its site (carriageways, tunnel entrances).
    wind : WindSource
        The run's wind (its ``zone_gust_mps``).

    Returns
    -------
    tuple of GustZone
    """
    act = scenario.zones.activation_gust_mps
    act = DEFAULT_ACTIVATION_GUST_MPS if act is None else act
    zones = []
    for ci, cw in enumerate(site.carriageways):
        x = np.arange(0.0, cw.length_m + ZONE_PROFILE_STEP_M, ZONE_PROFILE_STEP_M)
        x = np.minimum(x, cw.length_m)
        gust = wind.zone_gust_mps(np.full(x.shape, ci), x, np.full(x.shape, ZONE_HEIGHT_M))
        # tunnels are never part of a zone (the inside of a tunnel: portal to portal + length)
        tunnel = np.zeros(x.shape, dtype=bool)
        for f in site.features_on(cw.name, kind="tunnel_entrance"):
            # one profile step early, so that the zone closes at or before the portal
            tunnel |= (x > f.chainage_m - ZONE_PROFILE_STEP_M) & (x <= f.chainage_m + f.length_m)
        zones += zones_from_gust_profile(cw.name, x, gust, activation_mps=act,
                                         hysteresis_mps=scenario.zones.hysteresis_mps,
                                         run_in_m=scenario.zones.run_in_m, carriageway_length_m=cw.length_m,
                                         excluded=tunnel)
    return tuple(zones)


# ------------------------------------------------------------------------------------------------
# the run
def run_scenario(path_or_config, out_dir, *, end_s: float | None = None, seed: int | None = None,
                 mode: str | None = None, wind_speed_mps: float | None = None,
                 wind_direction_deg: float | None = None, load_state=None, save_state=None,
                 backend: str = "libsumo", fcd_output=None, fleet=None, wind=None, coupled: bool = True,
                 progress: bool = False, overwrite: bool = False) -> RunResult:
    """Run one scenario and write DIR/events.parquet, exposure.parquet, run.json, conflicts.xml as one set.

    Parameters
    ----------
    path_or_config : str or Path or dict or Scenario
        A scenario TOML file, its parsed dict, or a :class:`Scenario`.
    out_dir : str or Path
        The output folder (created); its name is the run's id. One that holds another run's results is
        refused unless ``overwrite``.
    end_s, seed, mode, wind_speed_mps, wind_direction_deg : optional
        CLI-style overrides (``--end`` [s], ``--seed``, ``--mode``, ``--wind-speed`` [m/s],
        ``--wind-direction`` [deg]).
    load_state, save_state : str or Path, optional
        A warm state file to start from / to save the warm state to.
    backend : {"libsumo", "traci"}
        libsumo in this process, or the ``sumo`` binary over a socket.
    fcd_output : str or Path, optional
        SUMO's FCD output (``posLat`` equals the model's offsets in interactive mode).
    fleet : physics Fleet, optional
        The coupling's fleet (default: a new ``Fleet``, or the scenario's perturbed one).
    wind : WindSource, optional
        The run's wind (default: :func:`build_wind_source`).
    coupled : bool
        False runs plain SUMO (the benchmark's baseline), with the same loop and outputs.
    progress : bool
        Show a progress bar.
    overwrite : bool
        Replace the results of another run in ``out_dir`` (``--overwrite``).

    Returns
    -------
    RunResult
        Its ``info`` is what run.json says, counts of events included.

    Raises
    ------
    ConfigError
        A bad scenario, override or output folder, or a class that would meet a speed and local mean wind
        outside its drivers' stable set (:func:`checked_envelope`), before SUMO starts (nothing written).
    StorageError
        The output folder or the warm-state cache cannot take a file (a full disk); the folder is named.
    SimulationError
        An error mid-run, after the partial outputs are written (``run.json``: ``"complete": false``).
    RunInterrupted
        SIGINT or SIGTERM (a ``KeyboardInterrupt``), after the partial outputs are written (``run.json``:
        ``"complete": false``, ``"reason": "interrupted"``).

    Notes
    -----
    The outputs are one set (:mod:`~crosswind_traci.coupling.output_set`): run.json is written first, with
    ``"complete": false`` and the run's parameters, and last, when every other file is in place.
    """
    wall0 = time.perf_counter()
    overrides = dict(end_s=end_s, seed=seed, mode=mode, wind_speed_mps=wind_speed_mps,
                     wind_direction_deg=wind_direction_deg)
    _stage(progress, "checking the inputs")
    scenario, site, fleet = _checked_inputs(path_or_config, overrides, fleet, wind, coupled, load_state)
    _stage(progress and coupled, "operating envelope (the drivers' stable set)")
    envelope = checked_envelope(scenario, site, wind) if coupled else {}
    out_dir = prepare_out_dir(out_dir, overwrite=overwrite)
    run_id = out_dir.resolve().name
    outputs = OutputSet(out_dir)
    info = _initial_info(scenario, run_id, backend, coupled, load_state)
    info["operating_envelope"] = {cls: env.record() for cls, env in envelope.items()}
    outputs.start(info)
    loop = _Loop()
    failure = None
    with Interruptible() as guard:
        try:
            _simulate(scenario, site, fleet, wind, coupled, loop, info, backend=backend, load_state=load_state,
                      save_state=save_state, fcd_output=fcd_output, progress=progress, run_id=run_id)
            info["complete"] = True
            info.pop("reason", None)
        # any error (SUMO's TraCIException / FatalTraCIError, ours, a full disk) and SIGINT / SIGTERM
        # (RunInterrupted, a KeyboardInterrupt): the partial outputs are written before it is reported
        except (Exception, KeyboardInterrupt) as exc:
            failure = exc
            _record_failure(info, exc, loop)
        with guard.deferred():  # a signal now waits until the outputs are in place
            _close(loop)
            _record_run(info, scenario, loop, loop.wind, timings={
                "setup": loop.t_setup - wall0, "warm_state": loop.t_warm - loop.t_setup,
                "total": time.perf_counter() - wall0, "sumo_steps": loop.sumo_seconds, "loop": loop.loop_seconds,
                "loop_cpu": loop.loop_cpu_seconds})
            try:
                paths = write_outputs_for(out_dir, run_id, scenario.mode, loop.coupling, info, output_set=outputs)
            except StorageError as err:
                if failure is None:
                    raise
                raise err from failure
    if failure is not None:
        if isinstance(failure, (KeyboardInterrupt, CrosswindError)):
            raise failure
        raise SimulationError(f"run {run_id} stopped at t = {info.get('stopped_at_s')} s: {info['error']}; "
                              f"partial outputs in {out_dir} (run.json: complete = false)") from failure
    return RunResult(out_dir, info["complete"], info, paths)


def _initial_info(scenario: Scenario, run_id: str, backend: str, coupled: bool, load_state) -> dict:
    """The run's record as it stands before the warm state: every input (with its digest), the seeds, the
    versions, and what looked implausible."""
    return {"run_id": run_id, "complete": False, "scenario": scenario.to_dict(),
            "scenario_file": str(scenario.file) if scenario.file else None,
            "seeds": {"sumo": scenario.seed, "drivers_base": scenario.seed, "wind": scenario.wind_seed},
            "backend": backend, "coupled": coupled, "mode": scenario.mode,
            "inputs": input_digests(scenario, Path(load_state) if load_state else None),
            "warnings": implausible_inputs(scenario),
            "package_versions": package_versions(), "python": platform.python_version()}


def _record_failure(info: dict, exc: BaseException, loop: "_Loop") -> None:
    """What ended the run early, in run.json: ``reason`` (``interrupted`` or ``error``), the error, the time."""
    info["complete"] = False
    info["reason"] = "interrupted" if isinstance(exc, KeyboardInterrupt) else "error"
    text = str(exc) if isinstance(exc, RunInterrupted) else f"{type(exc).__name__}: {exc}"
    info["error"] = text if str(exc) else type(exc).__name__
    info["stopped_at_s"] = loop.now


def _simulate(scenario: Scenario, site, fleet, wind, coupled: bool, loop: "_Loop", info: dict, *, backend: str,
              load_state, save_state, fcd_output, progress: bool, run_id: str) -> None:
    """The warm state, SUMO from it to ``end_s`` with the coupling and the policy; what it reaches is kept in
    ``loop`` (also when it stops early)."""
    loop.t_setup = loop.t_warm = time.perf_counter()
    _stage(progress, "warm state (cached after the first run; building it runs SUMO to the warm-up's end)")
    state, state_origin = resolve_warm_state(scenario, Path(load_state) if load_state else None,
                                             Path(save_state) if save_state else None, backend)
    loop.t_warm = time.perf_counter()
    info["warm_state"] = {"file": str(state) if state else None, "origin": state_origin}
    if state is not None:
        info["inputs"]["warm_state"] = {"path": str(state), "blake2b": file_digest(state)}
    traci = sumo_module(backend)
    args = _sumo_command(scenario, backend, state, fcd_output)
    info["sumo_args"] = args
    warm_end = scenario.begin_s + scenario.warmup_s
    _stage(progress, f"starting SUMO ({backend})")
    traci.start(args)
    loop.traci = traci
    t_start = float(traci.simulation.getTime())
    loop.counts["loaded_at_start"] = int(traci.vehicle.getIDCount())
    loop.count_from_s = max(t_start, warm_end) if state is None else t_start
    if coupled:
        _stage(progress, "wind field (synthesis of the turbulence) and the coupling (first use compiles the "
                         "physics kernel)")
        wind = wind if wind is not None else build_wind_source(scenario, site, duration_s=scenario.end_s - t_start + 1.0)
        loop.wind = wind
        loop.coupling, loop.policy = _attach(traci, scenario, site, wind, fleet, loop.count_from_s, run_id, info)
    _step_loop(traci, scenario.end_s, t_start, loop, progress)
    loop.counts["running_at_end"] = int(traci.vehicle.getIDCount())
    loop.counts["diverted_removed"] = sum(1 for d in (loop.policy.diverted.values() if loop.policy else ())
                                          if d["where"] == "insertion")
    loop.counts["pending_insertions_at_end"] = len(traci.simulation.getPendingVehicles())
    loop.counts["incident_removed"] = len(loop.coupling.removed_vehicles) if loop.coupling else 0


def _close(loop: "_Loop") -> None:
    """The coupling's last events and SUMO closed (if it was started)."""
    if loop.coupling is not None:
        loop.coupling.finish()
    if loop.traci is not None:
        try:
            loop.traci.close()
        except sumo_errors(loop.traci):  # the simulation is gone already
            pass


def checked_envelope(scenario: Scenario, site, wind=None) -> dict:
    """The run's operating envelope checked before SUMO starts (:mod:`~crosswind_traci.coupling.envelope`):
    every class's highest speed and local mean wind in the run's zones against its drivers' stable set.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario (after its overrides and perturbations).
    site : Site
        Its site.
    wind : WindSource, optional
        The run's wind; default: the scenario's wind field without its turbulence
        (:func:`~crosswind_traci.coupling.envelope.mean_wind`: the local means and zones need none).

    Returns
    -------
    dict of str to ClassEnvelope
        Per class (recorded in run.json, ``operating_envelope``).

    Raises
    ------
    ConfigError
        Field ``operating envelope``: a (class, speed, local mean wind) outside the stable set, with the
        margins and what to change (nothing is written, SUMO is not started).
    """
    w = wind if wind is not None else mean_wind(scenario, site)
    return run_envelope(scenario, site, w, build_zones(scenario, site, w))


def _checked_inputs(path_or_config, overrides: dict, fleet, wind, coupled: bool, load_state):
    """The scenario with its overrides and perturbations, its site and the fleet, every check done before
    SUMO starts (:func:`check_run_inputs`)."""
    scenario, site = check_run_inputs(path_or_config, overrides, coupled=coupled, load_state=load_state)
    for text in implausible_inputs(scenario):
        warnings.warn(text, ImplausibleInputWarning, stacklevel=3)
    try:
        scenario, site, fleet = apply_perturbations(scenario, site, fleet, wind)
    except OSError as exc:  # the mixed route file's folder (the user cache) is full or read-only
        raise StorageError(warm_state_cache_dir().parent / "route_files", "the mixed route file",
                           exc.strerror or str(exc)) from None
    return scenario, site, fleet


def _sumo_command(scenario: Scenario, backend: str, state: Path | None, fcd_output) -> list[str]:
    """SUMO's command line of the run: from the warm state, with the FCD output if asked."""
    args = scenario.sumo_args(binary=sumo_binary(backend), load_state=state)
    if state is not None:
        # a loaded state sets SUMO's clock; --begin must not lie after it
        i = args.index("--begin")
        del args[i:i + 2]
    if fcd_output is not None:
        # posLat is not among FCD's default attributes (SUMO 1.28): name it
        args = without_options(args, "--fcd-output", "--fcd-output.attributes")  # a .sumocfg's own FCD is replaced
        args += ["--fcd-output", str(fcd_output), "--fcd-output.attributes", "x,y,angle,speed,pos,lane,posLat"]
    return args


def _attach(traci, scenario: Scenario, site, wind, fleet, count_from_s: float, run_id: str, info: dict):
    """The gust zones, the coupling and (with a policy) the policy controller of a started simulation."""
    zones = build_zones(scenario, site, wind)
    coupling = CrosswindCoupling(traci, site, wind, zones, fleet=fleet, mode=scenario.mode,
                                 run_seed=scenario.seed, count_from_s=count_from_s,
                                 near_miss_gap_m=scenario.near_miss_gap_m,
                                 anemometer=wind.anemometer_reading, run_id=run_id,
                                 vtype_classes=dict(scenario.vtype_classes),
                                 driver_population=scenario.drivers.population(),
                                 friction_scale=scenario.friction_scale)
    info["zones"] = [dict(name=z.name, carriageway=z.carriageway, start_chainage_m=z.start_chainage_m,
                          end_chainage_m=z.end_chainage_m) for z in zones]
    info["zone_edges"] = len(coupling.zone_map.edges)
    policy = None
    if scenario.policy.active:
        policy = PolicyController(traci, scenario.policy, site, wind, zones,
                                  vtype_classes=dict(scenario.vtype_classes))
    return coupling, policy


@dataclass
class _Loop:
    """What the run keeps: SUMO (once started), the coupling and policy, SUMO's counts, the vehicle samples,
    its timings, and the last time reached (also after an error)."""

    coupling: CrosswindCoupling | None = None
    policy: PolicyController | None = None
    counts: dict = field(default_factory=lambda: {"loaded_at_start": 0, "departed": 0, "arrived": 0,
                                                  "teleports": 0, "collisions": 0})
    samples: list = field(default_factory=list)
    count_from_s: float | None = None
    now: float | None = None
    sumo_seconds: float = 0.0
    loop_seconds: float | None = None
    loop_cpu_seconds: float | None = None
    traci: object = None  # the started TraCI module (None before SUMO starts)
    wind: object = None
    t_setup: float = 0.0
    t_warm: float = 0.0


def _step_loop(traci, end_s: float, t_start: float, loop: _Loop, progress: bool) -> None:
    """SUMO's steps to ``end_s``, the policy and the coupling after each one."""
    counts, sim = loop.counts, traci.simulation
    bar = _progress(progress, end_s - t_start)
    t_loop = time.perf_counter()
    c_loop = time.process_time()
    while sim.getTime() < end_s - 1e-9:
        ts = time.perf_counter()
        traci.simulationStep()
        loop.sumo_seconds += time.perf_counter() - ts
        now = loop.now = float(sim.getTime())
        counts["departed"] += sim.getDepartedNumber()
        counts["arrived"] += sim.getArrivedNumber()
        counts["teleports"] += sim.getStartingTeleportNumber()
        counts["collisions"] += sim.getCollidingVehiclesNumber()
        if loop.policy is not None:  # first: a vehicle diverted at insertion never enters a zone
            loop.policy.step(now)
        if loop.coupling is not None:
            loop.coupling.step()
        if int(round(now * 10)) % 100 == 0:
            loop.samples.append(int(traci.vehicle.getIDCount()))
        if bar is not None and int(now - t_start) > bar.n:   # whole simulated seconds
            bar.update(int(now - t_start) - bar.n)
    loop.loop_seconds = time.perf_counter() - t_loop
    loop.loop_cpu_seconds = time.process_time() - c_loop


def _record_run(info: dict, scenario: Scenario, loop: _Loop, wind, timings: dict) -> None:
    """The run's counts, timings, coupling and policy figures into ``info`` (run.json)."""
    coupling, policy = loop.coupling, loop.policy
    info["counts"] = loop.counts
    info["vehicles_mean"] = float(np.mean(loop.samples)) if loop.samples else 0.0
    info["end_time_s"] = scenario.end_s
    info["counted_from_s"] = loop.count_from_s
    info["timings_s"] = timings
    if coupling is not None:
        info["timings_s"]["coupling"] = coupling.timings.seconds
        info["timings_s"]["physics"] = coupling.timings.physics_seconds
        info["coupling"] = {"zone_vehicle_steps": coupling.timings.zone_vehicle_steps,
                            "steps": coupling.timings.calls,
                            "overhead_us_per_zone_vehicle_step": coupling.overhead_us_per_zone_vehicle_step(),
                            "untrimmed_entries": coupling.untrimmed_entries,
                            "incidents": dict(coupling.incidents), "handbacks": dict(coupling.handbacks),
                            "lane_changes_in_zones": dict(coupling.lane_changes),
                            "step_parts_s": dict(coupling.timings.parts)}
        info["wind"] = wind.describe()
    if policy is not None:
        info["policy_log"] = policy.log
        info["policy_counts"] = policy.counts()


def write_outputs_for(out_dir, run_id, mode, coupling, info, output_set=None):
    """Write a run's outputs (:func:`~crosswind_traci.coupling.outputs.write_outputs`) from its coupling.

    Parameters
    ----------
    out_dir : str or Path
        The output folder.
    run_id : str
        The run's id.
    mode : {"fast", "interactive"}
        The coupling mode.
    coupling : CrosswindCoupling or None
        The run's coupling (None: a plain SUMO run, no events, no exposure).
    info : dict
        The run's record (run.json); its event counts are added in place.
    output_set : OutputSet, optional
        The run's started output set (default: a new one).

    Returns
    -------
    dict
        The written files' paths by kind.
    """
    # outputs (pandas, pyarrow) is imported only here, after the warm state is built: with pyarrow loaded
    # before an in-process warm-up, the process's next interactive (sublane) run is not reproducible
    # (measured, SUMO 1.28 / pyarrow 23; libsumo links libarrow too)
    from .outputs import write_outputs

    events = coupling.events.rows if coupling is not None else []
    exposure = coupling.exposure_rows() if coupling is not None else []
    from .sumo_outputs import SumoOutputs

    return write_outputs(out_dir, run_id=run_id, mode=mode, event_rows=events, exposure_rows=exposure, info=info,
                         output_set=output_set, sumo=SumoOutputs.of(coupling))


def _progress(enabled: bool, total: float):
    if not enabled:
        return None
    return tqdm(total=int(math.ceil(total - 1e-9)), unit="sim-s", desc="crosswind run")


def _stage(enabled: bool, text: str) -> None:
    """One line on stderr saying what the run's setup is doing (with the progress bar)."""
    if enabled:
        print(f"crosswind run: {text} ...", file=sys.stderr, flush=True)


# ------------------------------------------------------------------------------------------------
# CLI
def build_parser() -> argparse.ArgumentParser:
    """The options of ``crosswind run`` (SUMO's style: they override the scenario file).

    Returns
    -------
    argparse.ArgumentParser
    """
    p = argparse.ArgumentParser(prog="crosswind run", description="Run one coupled SUMO scenario.")
    p.add_argument("scenario", nargs="?", help="scenario TOML (e.g. sumo_nets/expressway/scenario.toml); or "
                   "--sumo-config with --site")
    p.add_argument("--sumo-config", metavar="CFG", help="a SUMO configuration (.sumocfg): its network, routes, "
                   "additional files and options (coupling.sumo_config); needs --site")
    p.add_argument("--site", metavar="SITE", help="the site file of --sumo-config's network (crosswind make-site)")
    p.add_argument("--warmup", type=float, metavar="SECONDS", help="plain SUMO before the coupled run, not "
                   "counted (default: the scenario's demand.warmup_s; none for --sumo-config)")
    p.add_argument("--out", required=True, help="output folder (created; one with another run's results "
                   "needs --overwrite)")
    p.add_argument("--overwrite", action="store_true", help="replace another run's results in --out")
    p.add_argument("--end", type=float, metavar="SECONDS", help="end time (SUMO's --end)")
    p.add_argument("--seed", type=int, metavar="N", help="SUMO's --seed and the base of every derived seed")
    p.add_argument("--mode", choices=("fast", "interactive"))
    p.add_argument("--wind-speed", type=float, metavar="MPS", help="U10 [m/s] (wind.speed_mps)")
    p.add_argument("--wind-direction", type=float, metavar="DEG", help="wind direction, from [deg]")
    p.add_argument("--load-state", metavar="FILE", help="start from this SUMO state instead of the cache")
    p.add_argument("--save-state", metavar="FILE", help="also save the warm state to FILE")
    p.add_argument("--backend", choices=("libsumo", "traci"), default="libsumo")
    p.add_argument("--fcd-output", metavar="FILE", help="SUMO's FCD output")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    return p


def parse_run_options(options) -> dict:
    """The ``crosswind run`` options among ``options`` that differ from their defaults, parsed as the run
    parses them (abbreviations and ``--opt=value`` included).

    Parameters
    ----------
    options : sequence of str
        Options of ``crosswind run`` (without the scenario, ``--out`` or ``--seed``).

    Returns
    -------
    dict
        Option (``"--wind-speed"``) -> its value.

    Raises
    ------
    ConfigError
        An option ``crosswind run`` does not take, or a value it cannot read.
    """
    parser = build_parser()

    def refuse(message):
        raise ConfigError("run options", list(options), f"options of `crosswind run` ({message})")

    parser.error = refuse
    defaults = vars(parser.parse_args(["SCENARIO", "--out", "OUT"]))
    given = vars(parser.parse_args(["SCENARIO", "--out", "OUT", *options]))
    by_dest = {a.dest: a.option_strings[0] for a in parser._actions if a.option_strings}
    return {by_dest[k]: v for k, v in given.items() if v != defaults[k] and k in by_dest}


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        with warnings.catch_warnings():  # said at once, in the CLI's words (an implausible U10, ...)
            warnings.simplefilter("always", ImplausibleInputWarning)
            warnings.showwarning = _print_warning
            source = run_source(args.scenario, args.sumo_config, args.site, args.warmup)  # issue 11
            res = run_scenario(source, args.out, end_s=args.end, seed=args.seed, mode=args.mode,
                               wind_speed_mps=args.wind_speed, wind_direction_deg=args.wind_direction,
                               load_state=args.load_state, save_state=args.save_state, backend=args.backend,
                               fcd_output=args.fcd_output, progress=not args.no_progress, overwrite=args.overwrite)
    except RunInterrupted as exc:
        print(f"crosswind run: {exc}: partial outputs in {args.out} (run.json: complete = false, reason "
              "interrupted)", file=sys.stderr)
        return exc.exit_status
    c = res.info["counts"]
    print(f"crosswind run: {res.out_dir}: complete={res.complete}, "
          + ", ".join(f"{k.removeprefix('events_')}={c[k]}" for k in c if k.startswith("events_")))
    return 0 if res.complete else 1


def _print_warning(message, category, filename, lineno, file=None, line=None):
    print(f"crosswind run: warning: {message}", file=sys.stderr)
