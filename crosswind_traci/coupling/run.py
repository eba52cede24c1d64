"""``crosswind run SCENARIO.toml --out DIR`` and :func:`run_scenario`: a thin loop around the plugin.

1. load and validate the scenario (ConfigError before SUMO starts), apply CLI overrides;
2. the warm state: the network full of traffic after ``demand.warmup_s`` of plain SUMO, saved with
   ``simulation.saveState`` and cached per network + demand + seed + SUMO options (``--load-state`` /
   ``--save-state`` name one explicitly); the warm-up is never counted as exposure;
3. SUMO (libsumo, or the ``sumo`` binary over a socket with ``--backend traci``) from the warm state to
   ``end_s``, calling :class:`~crosswind_traci.coupling.plugin.CrosswindCoupling` after every step and the
   policy controller every step;
4. the outputs (``events.parquet``, ``exposure.parquet``, ``run.json``, ``conflicts.xml``). A SUMO error
   mid-run flushes the partial outputs, marks ``run.json`` ``"complete": false`` and raises
   :class:`~crosswind_traci.errors.SimulationError` (``crosswind run`` exits 1).
"""
from __future__ import annotations

import argparse
import platform
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
from tqdm import tqdm

from ..errors import ConfigError, SimulationError
from ..network.demand import write_mixed_route_file
from ..network.site import load_site
from ..network.site_edit import scale_shelter
from ..physics.perturb import perturbed_fleet
from ._traci_calls import sumo_binary, sumo_errors, sumo_module
from .plugin import CrosswindCoupling
from .policy import PolicyController
from .scenario import Scenario, load_scenario, with_overrides
from .warm_state import resolve_warm_state, warm_state_cache_dir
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
# the scenario's perturbation keys
def apply_perturbations(scenario: Scenario, site, fleet=None, wind=None):
    """Apply the scenario's ``demand.vehicle_mix``, ``site.shelter_factor_scale`` and
    ``physics.aero_coefficient_scale`` (read and checked by coupling.scenario); returns (scenario, site,
    fleet).

    - vehicle mix: the route files are rewritten by network.demand.write_mixed_route_file (same flows per
      route, the mix's split over vTypes) into the cache folder, named by content, so equal mixes share
      one file and one warm state;
    - shelter scale: network.site_edit.scale_shelter on the loaded site, in memory (the wind field and the
      event labels see the scaled shelter factors); a caller's own ``wind`` (built from a site of the
      caller's) cannot also take a scale;
    - aero scale: a physics.perturb.perturbed_fleet; a caller's own ``fleet`` cannot also take a scale.

    Parameters
    ----------
    scenario : Scenario
        The checked scenario.
    site : Site
        Its loaded site.
    fleet : physics Fleet, optional
        A caller's own fleet.
    wind : WindSource, optional
        A caller's own wind.

    Returns
    -------
    tuple
        (scenario, site, fleet).

    Raises
    ------
    ConfigError
        A scale together with a caller's own fleet or wind.
    """
    if scenario.vehicle_mix:
        folder = warm_state_cache_dir().parent / "route_files"
        files = tuple(write_mixed_route_file(rf, dict(scenario.vehicle_mix), folder)
                      for rf in scenario.route_files)
        scenario = replace(scenario, route_files=files)
    if scenario.shelter_factor_scale != 1.0:
        if wind is not None:
            raise ConfigError("site.shelter_factor_scale", scenario.shelter_factor_scale,
                              "1 when run_scenario is given its own wind (build that wind from "
                              "crosswind_traci.network.site_edit.scale_shelter(site, factor) instead)", file=scenario.file)
        site = scale_shelter(site, scenario.shelter_factor_scale)
    if scenario.aero_coefficient_scale != 1.0:
        if fleet is not None:
            raise ConfigError("physics.aero_coefficient_scale", scenario.aero_coefficient_scale,
                              "1 when run_scenario is given its own fleet (build that fleet with "
                              "crosswind_traci.physics.perturb.perturbed_fleet instead)", file=scenario.file)
        fleet = perturbed_fleet(aero_coefficient_scale=scenario.aero_coefficient_scale)
    return scenario, site, fleet


# ------------------------------------------------------------------------------------------------
# the run
def run_scenario(path_or_config, out_dir, *, end_s: float | None = None, seed: int | None = None,
                 mode: str | None = None, wind_speed_mps: float | None = None,
                 wind_direction_deg: float | None = None, load_state=None, save_state=None,
                 backend: str = "libsumo", fcd_output=None, fleet=None, wind=None, coupled: bool = True,
                 progress: bool = False) -> RunResult:
    """Run one scenario and write DIR/events.parquet, exposure.parquet, run.json, conflicts.xml.

    Parameters
    ----------
    path_or_config : str or Path or dict or Scenario
        A scenario TOML file, its parsed dict, or a :class:`Scenario`.
    out_dir : str or Path
        The output folder (created; may already exist); its name is the run's id.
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

    Returns
    -------
    RunResult

    Raises
    ------
    ConfigError
        A bad scenario or override, before SUMO starts.
    SimulationError
        An error mid-run, after the partial outputs are written (``run.json``: ``"complete": false``).
    """
    wall0 = time.perf_counter()
    scenario, site, fleet = _checked_inputs(path_or_config, dict(
        end_s=end_s, seed=seed, mode=mode, wind_speed_mps=wind_speed_mps, wind_direction_deg=wind_direction_deg),
        fleet, wind, coupled, load_state)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    run_id = out_dir.resolve().name
    t_setup = time.perf_counter()
    state, state_origin = resolve_warm_state(scenario, Path(load_state) if load_state else None,
                                             Path(save_state) if save_state else None, backend)
    t_warm = time.perf_counter()

    traci = sumo_module(backend)
    errors = sumo_errors(traci)
    info: dict = {"run_id": run_id, "complete": False, "scenario": scenario.to_dict(),
                  "scenario_file": str(scenario.file) if scenario.file else None,
                  "seeds": {"sumo": scenario.seed, "drivers_base": scenario.seed, "wind": scenario.wind_seed},
                  "backend": backend, "coupled": coupled, "mode": scenario.mode,
                  "warm_state": {"file": str(state) if state else None, "origin": state_origin},
                  "package_versions": _package_versions(), "python": platform.python_version()}
    loop = _Loop()
    args = _sumo_command(scenario, backend, state, fcd_output)
    info["sumo_args"] = args
    sumo_error = None
    warm_end = scenario.begin_s + scenario.warmup_s
    traci.start(args)
    try:
        t_start = float(traci.simulation.getTime())
        loop.counts["loaded_at_start"] = int(traci.vehicle.getIDCount())
        loop.count_from_s = max(t_start, warm_end) if state is None else t_start
        if coupled:
            wind = wind if wind is not None else build_wind_source(scenario, site, duration_s=scenario.end_s - t_start + 1.0)
            loop.coupling, loop.policy = _attach(traci, scenario, site, wind, fleet, loop.count_from_s, run_id, info)
        _step_loop(traci, scenario.end_s, t_start, loop, progress)
        loop.counts["running_at_end"] = int(traci.vehicle.getIDCount())
        loop.counts["diverted_removed"] = sum(1 for d in (loop.policy.diverted.values() if loop.policy else ())
                                              if d["where"] == "insertion")
        loop.counts["pending_insertions_at_end"] = len(traci.simulation.getPendingVehicles())
        loop.counts["incident_removed"] = len(loop.coupling.removed_vehicles) if loop.coupling else 0
        info["complete"] = True
    except Exception as exc:  # any error mid-run, SUMO's (TraCIException, FatalTraCIError) or ours: the
        sumo_error = exc      # partial outputs are written before it is reported
        info["complete"] = False
        info["error"] = f"{type(exc).__name__}: {exc}"
        info["stopped_at_s"] = loop.now
    finally:
        if loop.coupling is not None:
            loop.coupling.finish()
        try:
            traci.close()
        except errors:  # the simulation is gone already
            pass
    _record_run(info, scenario, loop, wind, timings={
        "setup": t_setup - wall0, "warm_state": t_warm - t_setup, "total": time.perf_counter() - wall0,
        "sumo_steps": loop.sumo_seconds, "loop": loop.loop_seconds, "loop_cpu": loop.loop_cpu_seconds})
    paths = write_outputs_for(out_dir, run_id, scenario.mode, loop.coupling, info)
    if sumo_error is not None:
        raise SimulationError(f"run {run_id} stopped at t = {info.get('stopped_at_s')} s: {info['error']}; "
                              f"partial outputs in {out_dir} (run.json: complete = false)") from sumo_error
    return RunResult(out_dir, info["complete"], info, paths)


def _checked_inputs(path_or_config, overrides: dict, fleet, wind, coupled: bool, load_state):
    """The scenario with its overrides and perturbations, its site and the fleet, every check done before
    SUMO starts."""
    scenario = with_overrides(load_scenario(path_or_config), **overrides)
    if scenario.site_file is None:
        raise ConfigError("network.site_file", None, "a site file (the gust zones and the wind need it)",
                          file=scenario.file)
    site = load_site(scenario.site_file, net_file=scenario.net_file)
    scenario, site, fleet = apply_perturbations(scenario, site, fleet, wind)
    if coupled:
        scenario.drivers.check(dict(scenario.vtype_classes).values(), file=scenario.file,
                               aero_scale=scenario.aero_coefficient_scale)
    warm_end = scenario.begin_s + scenario.warmup_s
    if load_state is None and scenario.end_s <= warm_end:
        raise ConfigError("scenario.end_s", scenario.end_s, f"> begin_s + demand.warmup_s = {warm_end} s",
                          file=scenario.file)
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
    """What the step loop keeps: the coupling and policy, SUMO's counts, the vehicle samples, its timings,
    and the last time reached (also after an error)."""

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
        if bar is not None:
            bar.update(now - bar.n - t_start)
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


def write_outputs_for(out_dir, run_id, mode, coupling, info):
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
        The run's record (run.json).

    Returns
    -------
    dict
        The written files' paths by kind.
    """
    from .outputs import write_outputs  # pandas and pyarrow after the warm-up (see _package_versions)

    events = coupling.events.rows if coupling is not None else []
    exposure = coupling.exposure_rows() if coupling is not None else []
    return write_outputs(out_dir, run_id=run_id, mode=mode, event_rows=events, exposure_rows=exposure, info=info)


def _package_versions() -> dict:
    # outputs (pandas, pyarrow) is imported only here, after the warm state is built: with pyarrow loaded
    # before an in-process warm-up, the process's next interactive (sublane) run is not reproducible
    # (measured, SUMO 1.28 / pyarrow 23; libsumo links libarrow too)
    from .outputs import package_versions

    return package_versions()


def _progress(enabled: bool, total: float):
    if not enabled:
        return None
    return tqdm(total=total, unit="sim-s", desc="crosswind run")


# ------------------------------------------------------------------------------------------------
# CLI
def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="crosswind run", description="Run one coupled SUMO scenario.")
    p.add_argument("scenario", help="scenario TOML (e.g. sumo_nets/expressway/scenario.toml)")
    p.add_argument("--out", required=True, help="output folder (created; may exist)")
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


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    res = run_scenario(args.scenario, args.out, end_s=args.end, seed=args.seed, mode=args.mode,
                       wind_speed_mps=args.wind_speed, wind_direction_deg=args.wind_direction,
                       load_state=args.load_state, save_state=args.save_state, backend=args.backend,
                       fcd_output=args.fcd_output, progress=not args.no_progress)
    c = res.info.get("counts", {})
    print(f"crosswind run: {res.out_dir}: complete={res.complete}, "
          f"protrusions={c.get('events_protrusion', 0)}, conflicts={c.get('events_conflict', 0)}")
    return 0 if res.complete else 1
