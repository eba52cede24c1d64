"""Benchmark of the coupling: its cost per vehicle-step in a zone, against plain SUMO.

Runs the default scenario (sumo_nets/expressway/scenario.toml: peak demand, U10 = 20 m/s, turbulence on)
for 600 s simulated from the warm state, four ways, each in its own process (libsumo runs one simulation
per process): plain libsumo, coupled "fast", plain libsumo with the sublane model, coupled "interactive".
Only the step loop is timed, in CPU time of the run's process (robust against other processes on the
machine; SUMO and the coupling run in that one thread); the warm state is built before, the wind field
and the numba kernels are built/compiled outside the loop. Prints as its last line JSON:

    {"fast_over_plain", "interactive_over_plain_sublane", "overhead_us_per_zone_vehicle_step",
     "vehicles_in_zones_mean", "vehicles_mean"}

overhead_us_per_zone_vehicle_step = (loop time coupled fast - loop time plain) / vehicle-steps in zones:
everything the coupling adds (physics, wind, TraCI calls, events, bookkeeping, and what SUMO's own step
spends more on the moved vehicles). The line before it (stderr) is the detail: the coupling's CPU time by
part of its step per zone vehicle-step (``StepTimings.parts``: traci_read, leave, enter, bookkeeping,
exposure, events, wind, physics_core, traci_write), per-vehicle-step costs of the four runs, the
interactive run's vehicles, and the machine's load average before and after.

Usage: python benchmarks/bench_coupling.py [--duration 600] [--scenario PATH]
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SCENARIO = ROOT / "sumo_nets" / "expressway" / "scenario.toml"


def _one(kind: str, scenario: str, duration: float, out: str, queue) -> None:
    from crosswind_traci.coupling.run import run_scenario
    from crosswind_traci.coupling.scenario import load_scenario

    sc = load_scenario(scenario)
    end = sc.begin_s + sc.warmup_s + duration
    coupled = kind.startswith("coupled")
    mode = "interactive" if kind in ("coupled_interactive", "plain_sublane") else "fast"
    if coupled:  # load the compiled kernels before the timed loop (numba caches them on disk)
        _load_kernels()
    res = run_scenario(sc, out, end_s=end, mode=mode, coupled=coupled, progress=False)
    info = res.info
    step_s = float(sc.sumo_option_dict()["step-length"])
    coupling = info.get("coupling", {})
    queue.put({"kind": kind, "loop_s": info["timings_s"]["loop_cpu"], "wall_s": info["timings_s"]["loop"], "vehicles_mean": info["vehicles_mean"],
               "zone_vehicle_steps": coupling.get("zone_vehicle_steps", 0),
               "steps": coupling.get("steps", int(round(duration / step_s))), "step_s": step_s,
               "coupling_s": info["timings_s"].get("coupling"), "physics_s": info["timings_s"].get("physics"),
               "parts_s": coupling.get("step_parts_s", {}), "complete": res.complete})


def _load_kernels() -> None:
    """Call every compiled kernel of the hot path once on a toy input: advance, trim (zone entry trimmed
    to the mean wind) and the wind field's body-point sampler. Loading them from numba's cache costs
    ~0.3 s per process, a one-off that does not belong to the per-step cost."""
    import numpy as np

    from crosswind_traci.network import load_network_site
    from crosswind_traci.physics import Fleet
    from crosswind_traci.wind.field import WindField

    f = Fleet()
    s = f.add(["compact_car"], 25.0, trim_wind_speed_mps=5.0)
    f.advance(s, 0.1, np.array([25.0]), np.zeros((1, f.sample_points)), np.array([1.57]))
    track = WindField(load_network_site("test_track"), u10_mps=10.0, direction_from_deg=0.0, duration_s=2.0)
    track.body_point_speeds_mps(np.zeros(1, np.int64), np.array([50.0]), np.zeros((1, 1)), 0.1, np.ones(1))


def run(kind: str, scenario: str, duration: float, out: str) -> dict:
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_one, args=(kind, scenario, duration, out, q))
    p.start()
    result = q.get()
    p.join()
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(DEFAULT_SCENARIO))
    ap.add_argument("--duration", type=float, default=600.0, help="simulated seconds after the warm state")
    args = ap.parse_args(argv)
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        results = {}
        for kind in ("plain", "coupled_fast", "plain_sublane", "coupled_interactive"):
            results[kind] = run(kind, args.scenario, args.duration, os.path.join(tmp, kind))
            r = results[kind]
            print(f"{kind:20s} loop {r['loop_s']:8.2f} s  vehicles {r['vehicles_mean']:7.1f}  "
                  f"zone vehicle-steps {r['zone_vehicle_steps']}", file=sys.stderr)
    plain, fast = results["plain"], results["coupled_fast"]
    sub, inter = results["plain_sublane"], results["coupled_interactive"]
    zvs = max(1, fast["zone_vehicle_steps"])
    summary = {
        "fast_over_plain": fast["loop_s"] / plain["loop_s"],
        "interactive_over_plain_sublane": inter["loop_s"] / sub["loop_s"],
        "overhead_us_per_zone_vehicle_step": 1e6 * (fast["loop_s"] - plain["loop_s"]) / zvs,
        "vehicles_in_zones_mean": fast["zone_vehicle_steps"] / max(1, fast["steps"]),
        "vehicles_mean": plain["vehicles_mean"],
    }
    steps = args.duration / plain["step_s"]

    def per_vehicle_step(r):
        return r["loop_s"] / max(1.0, r["vehicles_mean"] * steps)

    # the interactive run carries more vehicles (neighbours brake for protruding vehicles, traffic slows):
    # a real effect, shown apart from the cost per vehicle-step
    detail = {"physics_us_per_zone_vehicle_step": 1e6 * (fast["physics_s"] or 0.0) / zvs,
              "coupling_us_per_zone_vehicle_step": 1e6 * (fast["coupling_s"] or 0.0) / zvs,
              "plain_us_per_vehicle_step": 1e6 * per_vehicle_step(plain),
              "plain_sublane_us_per_vehicle_step": 1e6 * per_vehicle_step(sub),
              "interactive_us_per_vehicle_step": 1e6 * per_vehicle_step(inter),
              "interactive_vehicles_mean": inter["vehicles_mean"], "plain_sublane_vehicles_mean": sub["vehicles_mean"],
              "interactive_over_plain_sublane_vehicles": inter["vehicles_mean"] / max(1e-9, sub["vehicles_mean"]),
              "interactive_over_plain_sublane_per_vehicle_step": per_vehicle_step(inter) / per_vehicle_step(sub),
              # the coupling's CPU time by part of its step, per zone vehicle-step (fast and interactive)
              "fast_parts_us_per_zone_vehicle_step": {k: 1e6 * v / zvs for k, v in fast["parts_s"].items()},
              "interactive_parts_us_per_zone_vehicle_step": {
                  k: 1e6 * v / max(1, inter["zone_vehicle_steps"]) for k, v in inter["parts_s"].items()},
              "interactive_coupling_s": inter["coupling_s"],
              # CPU time is per process, but the machine's load (other processes on its cores) still shows
              "loadavg_1_5_15_before": load_before, "loadavg_1_5_15_after": os.getloadavg()}
    print(json.dumps(detail), file=sys.stderr)
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
