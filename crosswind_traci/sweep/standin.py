"""A stand-in for ``crosswind run`` that exercises the sweep engine without SUMO.

``python -m crosswind_traci.sweep.standin SCENARIO.toml --out DIR --seed N [--end S] [--wind-speed MPS]
[--mode M]`` accepts the options ``crosswind run`` takes and writes outputs of the same shape
(``events.parquet``, ``exposure.parquet``, ``run.json``, ``conflicts.xml``). Its events are *synthetic*: a
seeded Poisson draw whose mean grows with ``wind.speed_mps``; they carry no physics and must never be read
as results. It exists to test and benchmark the engine (parallelism, resume, atomicity, failure handling)
on its own; every table it writes says ``synthetic = true``.

Its behaviour is set by the scenario's ``[standin]`` table (``sweep.standin`` in SWEEP.toml):

- ``work`` (int): units of pure-Python CPU work (one unit ~ 1e5 arithmetic steps), for the benchmark;
- ``sleep_s``: seconds to sleep before writing (a run that can be killed mid-way);
- ``fail_above_mps``: exit with a ConfigError (status 1) when ``U10`` exceeds this (a deterministic failure);
- ``crash_once_marker``: a file path; if absent, create it and die by SIGKILL (a crash that a retry cures).
"""
from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .. import seeds
from .._toml import check_number, check_table, integer, number, read_toml, string
from ..errors import ConfigError

CLASSES = ("compact_car", "light_van", "box_truck_laden", "coach")


def _work(units: int) -> int:
    acc = 0
    for i in range(int(units) * 100_000):
        acc = (acc * 1103515245 + i) & 0x7FFFFFFF
    return acc


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="crosswind_traci.sweep.standin")
    parser.add_argument("scenario")
    parser.add_argument("--out", required=True)
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--end", type=float, default=None)
    parser.add_argument("--wind-speed", type=float, default=None)
    parser.add_argument("--mode", default=None)
    args = parser.parse_args(argv)
    file = args.scenario
    scenario = read_toml(file, "scenario")
    conf = check_table(scenario, "standin", file)
    wind = check_table(scenario, "wind", file)
    if args.wind_speed is not None:
        u10 = check_number(args.wind_speed, "wind.speed_mps", file, lo=0.0)
    else:
        u10 = number(wind, "wind.speed_mps", file, default=20.0, lo=0.0)
    fail_above = number(conf, "standin.fail_above_mps", file)
    if fail_above is not None and u10 > fail_above:
        raise ConfigError("wind.speed_mps", u10, f"<= {conf['fail_above_mps']} (standin fail_above_mps)", file=file)
    marker = string(conf, "standin.crash_once_marker", file)
    if marker and not Path(marker).exists():
        Path(marker).write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    t0 = time.perf_counter()
    sleep_s = number(conf, "standin.sleep_s", file, default=0.0, lo=0.0)
    if sleep_s:
        time.sleep(sleep_s)
    checksum = _work(integer(conf, "standin.work", file, default=0, lo=0))
    end_s = float(args.end if args.end is not None else 600.0)

    rng = seeds.generator(args.seed, "standin-events")
    vehicle_km = {c: end_s / 3600.0 * share * 4000.0 * 5.0 for c, share in zip(CLASSES, (0.7, 0.15, 0.1, 0.05))}
    rows = []
    for cls in CLASSES:
        mean = vehicle_km[cls] * 1e-4 * (u10 / 10.0) ** 4 * (3.0 if cls != "compact_car" else 1.0)
        for k in range(int(rng.poisson(mean))):
            start = float(rng.uniform(0.0, end_s))
            kind = str(rng.choice(["protrusion", "conflict", "sideslip"]))
            rows.append({"run_id": "", "vehicle_id": f"{cls}.{k}", "vehicle_class": cls, "event_type": kind,
                         "conflict_kind": str(rng.choice(["contact", "near_miss"])) if kind == "conflict" else "",
                         "start_time_s": start, "end_time_s": start + float(rng.uniform(0.2, 2.0)),
                         "peak_excursion_m": float(rng.exponential(0.2)),
                         "anemometer_mean_mps": u10 * 0.9, "synthetic": True})
    events = pd.DataFrame(rows, columns=["run_id", "vehicle_id", "vehicle_class", "event_type", "conflict_kind",
                                         "start_time_s",
                                         "end_time_s", "peak_excursion_m", "anemometer_mean_mps", "synthetic"])
    events = events.astype({"run_id": "str", "vehicle_id": "str", "vehicle_class": "str", "event_type": "str",
                            "conflict_kind": "str",
                            "start_time_s": "float64", "end_time_s": "float64", "peak_excursion_m": "float64",
                            "anemometer_mean_mps": "float64", "synthetic": "bool"})
    exposure = pd.DataFrame({"vehicle_class": list(CLASSES),
                             "vehicle_km": [vehicle_km[c] for c in CLASSES],
                             "passages": [vehicle_km[c] / 5.0 for c in CLASSES],
                             # binned like the coupling's exposure: 2 m/s bins labelled by their centres
                             "anemometer_mean_mps": [(np.floor(u10 * 0.9 / 2.0) + 0.5) * 2.0] * len(CLASSES),
                             "synthetic": True})
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    events.to_parquet(out / "events.parquet", index=False)
    exposure.to_parquet(out / "exposure.parquet", index=False)
    (out / "conflicts.xml").write_text('<?xml version="1.0"?>\n<crosswindConflicts synthetic="true"/>\n')
    (out / "run.json").write_text(json.dumps({"complete": True, "seed": args.seed, "synthetic": True,
                                              "wind_speed_mps": u10, "end_s": end_s, "checksum": checksum,
                                              "counted_from_s": 0.0, "end_time_s": end_s,
                                              "mode": str(args.mode or "standin"),
                                              "seconds": time.perf_counter() - t0}, indent=1))
    return 0


if __name__ == "__main__":  # pragma: no cover
    try:
        sys.exit(main())
    except ConfigError as exc:
        print(f"crosswind run (standin): error: {exc}", file=sys.stderr)
        sys.exit(1)
