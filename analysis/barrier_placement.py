"""Wind-barrier placement on the default network: layouts (TOML) compared on common random numbers, cost,
and the best layout for a given barrier length.

    python analysis/barrier_placement.py [analysis/sweeps/barriers.toml] [--scenario SCENARIO.toml] [--out results/barriers]
        [--cost-per-m 2000] [--length 2200] [--u10 25] [--replicates 1] [--end 480] [--verify]
        [--workers N] [--no-progress]

Writes barrier_layouts.csv, barrier_candidates.csv, barrier_layout_features.csv, barrier_layouts.png and
report.html into --out (the sweep in --out/sweep: resumable, re-run the same command after an interruption).
Options override the study file's [study] values.
"""
import argparse
import dataclasses
from pathlib import Path

from _common import ROOT, add_common
from crosswind_traci.studies.barriers import load_study, run_study


def main(argv=None):
    p = add_common(argparse.ArgumentParser(description=__doc__.splitlines()[0]), "results/barriers")
    p.add_argument("study", nargs="?", default=str(ROOT / "analysis" / "sweeps" / "barriers.toml"))
    p.add_argument("--cost-per-m", type=float, default=None, help="barrier cost per metre (default: the file's)")
    p.add_argument("--length", type=float, default=None, help="searched layout's largest barrier length [m]")
    p.add_argument("--u10", type=float, nargs="+", default=None)
    p.add_argument("--replicates", type=int, default=None)
    p.add_argument("--end", type=float, default=None, help="SUMO end time per run [s] (counting from 300 s)")
    p.add_argument("--verify", action="store_true", help="also simulate the searched layout")
    a = p.parse_args(argv)
    study = load_study(a.study)
    if a.scenario:
        study = dataclasses.replace(study, scenario=Path(a.scenario).resolve())
    changes = {k: v for k, v in (("cost_per_m", a.cost_per_m), ("search_length_m", a.length),
                                 ("wind_speed_mps", tuple(a.u10) if a.u10 else None),
                                 ("replicates", a.replicates), ("end_s", a.end)) if v is not None}
    study = dataclasses.replace(study, **changes)
    result = run_study(study, Path(a.out), workers=a.workers, progress=not a.no_progress, verify=a.verify)
    print(f"report: {result['report']}")


if __name__ == "__main__":
    main()
