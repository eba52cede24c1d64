"""Risk curves: rates by vehicle class, event type and anemometer reading, from a sweep over U10.

    python analysis/risk_curves.py [--out results/risk_curves] [--u10 15 20 25 30] [--replicates 2]
                                   [--end 900] [--tolerable 10] [--no-speed-limits]

Writes risk_curves.csv, risk_curves_by_feature.csv, tolerable_readings.csv, risk_*.png and report.html into --out (the sweep itself in
--out/sweep, resumable: re-run the same command after an interruption).
"""
import argparse

import numpy as np

from _common import add_common, run_table
from crosswind_traci.studies.report import Report
from crosswind_traci.studies.risk_study import (TOLERABLE_PER_MVKM, reading_per_u10, risk_curves_from_sweep, risk_report,
                                                 risk_sweep)


def main(argv=None):
    p = add_common(argparse.ArgumentParser(description=__doc__.splitlines()[0]), "results/risk_curves")
    p.add_argument("--u10", type=float, nargs="+", default=[15.0, 20.0, 25.0, 30.0])
    p.add_argument("--directions", type=float, nargs="+", default=[0.0])
    p.add_argument("--replicates", type=int, default=2)
    p.add_argument("--end", type=float, default=900.0, help="SUMO end time per run [s] (counting from 300 s)")
    p.add_argument("--tolerable", type=float, default=TOLERABLE_PER_MVKM,
                   help="tolerable rate per million vehicle-km (illustrative assumption, not a regulatory value)")
    p.add_argument("--no-speed-limits", action="store_true", help="skip the 80/50 km/h runs")
    p.add_argument("--mode", default="fast", choices=("fast", "interactive"))
    a = p.parse_args(argv)
    table = risk_sweep(a.u10, directions_deg=a.directions, replicates=a.replicates, end_s=a.end,
                       speed_limits=not a.no_speed_limits, mode=a.mode)
    sweep_dir = f"{a.out}/sweep"
    run_table(table, sweep_dir, "risk", workers=a.workers, progress=not a.no_progress)
    curves = risk_curves_from_sweep(sweep_dir, np.arange(0.0, 44.0, 2.0))
    report = Report("Crosswind risk curves")
    by_feature = risk_curves_from_sweep(sweep_dir, np.arange(0.0, 44.0, 2.0), by_feature=True)
    risk_report(curves, a.out, report, tolerable_per_mvkm=a.tolerable, ratio=reading_per_u10(sweep_dir), mode=a.mode,
                by_feature=by_feature)
    print(f"report: {report.write(f'{a.out}/report.html')}")


if __name__ == "__main__":
    main()
