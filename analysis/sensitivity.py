"""Sensitivity of the main results (protrusion threshold, coupled protrusion and conflict rates) to the
uncertain inputs, one at a time, as a tornado plot and tables.

    python analysis/sensitivity.py [analysis/sweeps/sensitivity.toml] [--scenario SCENARIO.toml] [--out results/sensitivity]
        [--standalone-only] [--u10 25] [--end 360] [--replicates 1] [--workers N] [--no-progress]

Writes sensitivity_inputs.csv, sensitivity_standalone.csv, sensitivity_coupled.csv, sensitivity_tornado.png
and report.html into --out (the coupled sweep in --out/sweep: resumable).
"""
import argparse
import dataclasses
from pathlib import Path

from _common import ROOT, add_common
from crosswind_traci.studies.sensitivity import load_study, run_study


def main(argv=None):
    p = add_common(argparse.ArgumentParser(description=__doc__.splitlines()[0]), "results/sensitivity")
    p.add_argument("study", nargs="?", default=str(ROOT / "analysis" / "sweeps" / "sensitivity.toml"))
    p.add_argument("--standalone-only", action="store_true", help="skip the coupled SUMO runs")
    p.add_argument("--u10", type=float, default=None, help="reference U10 of the coupled runs [m/s]")
    p.add_argument("--end", type=float, default=None, help="SUMO end time per coupled run [s] (counting from 300 s)")
    p.add_argument("--replicates", type=int, default=None)
    a = p.parse_args(argv)
    study = load_study(a.study)
    if a.scenario:
        study = dataclasses.replace(study, scenario=Path(a.scenario).resolve())
    changes = {k: v for k, v in (("wind_speed_mps", a.u10), ("end_s", a.end), ("replicates", a.replicates))
               if v is not None}
    if a.standalone_only:
        changes["coupled"] = False
    study = dataclasses.replace(study, **changes)
    result = run_study(study, Path(a.out), workers=a.workers, progress=not a.no_progress)
    print(f"report: {result['report']}")


if __name__ == "__main__":
    main()
