"""Risk curves: rates by vehicle class, event type, wind direction and anemometer reading, from a sweep over
U10 that is extended to lower U10 wherever an answer is not yet bracketed.

    python analysis/risk_curves.py [--scenario SCENARIO.toml] [--out results/risk_curves]
        [--u10 10 15 20 25 30] [--directions 0 90 180 270] [--floor 5] [--replicates 2] [--counted 900]
        [--tolerable 10] [--no-speed-limits] [--mode fast] [--workers N] [--no-progress]

Writes risk_curves.csv, risk_curves_by_feature.csv, tolerable_readings.csv (per class, event type and
direction, with the bracketing status), tolerable_readings_worst_direction.csv, risk_*.png and report.html
into --out (the sweep itself in --out/sweep, resumable: re-run the same command after an interruption).
"""
import argparse

import numpy as np

from _common import DEFAULT_SCENARIO, add_common
from crosswind_traci.coupling.scenario import load_scenario
from crosswind_traci.studies.facts import site_facts
from crosswind_traci.network.site import load_site
from crosswind_traci.studies.report import Report
from crosswind_traci.studies.risk_report import risk_report
from crosswind_traci.studies.risk_study import (BRACKET_FLOOR_MPS, DEFAULT_U10_MPS, LIMIT_POLICIES, QUADRANTS_DEG,
                                                TOLERABLE_PER_MVKM, RiskDesign, reading_per_u10,
                                                risk_curves_from_sweep, run_bracketed)

EDGES = np.arange(0.0, 44.0, 2.0)


def main(argv=None):
    p = add_common(argparse.ArgumentParser(description=__doc__.splitlines()[0]), "results/risk_curves",
                   scenario_default=str(DEFAULT_SCENARIO))
    p.add_argument("--u10", type=float, nargs="+", default=list(DEFAULT_U10_MPS))
    p.add_argument("--directions", type=float, nargs="+", default=list(QUADRANTS_DEG))
    p.add_argument("--floor", type=float, default=BRACKET_FLOOR_MPS,
                   help="lowest U10 the bracketing adds where an answer is not bracketed [m/s]")
    p.add_argument("--replicates", type=int, default=2)
    p.add_argument("--counted", type=float, default=900.0, help="counted time per run after the warm-up [s]")
    p.add_argument("--tolerable", type=float, default=TOLERABLE_PER_MVKM,
                   help="tolerable rate per million vehicle-km (illustrative assumption, not a regulatory value)")
    p.add_argument("--no-speed-limits", action="store_true", help="skip the 80/50 km/h runs")
    p.add_argument("--mode", default="fast", choices=("fast", "interactive"))
    a = p.parse_args(argv)
    scenario = load_scenario(a.scenario)
    facts = site_facts(load_site(scenario.site_file, net_file=scenario.net_file), scenario)
    design = RiskDesign(u10_mps=tuple(a.u10), directions_deg=tuple(a.directions),
                        limit_policies=() if a.no_speed_limits else tuple(LIMIT_POLICIES), replicates=a.replicates,
                        end_s=scenario.begin_s + scenario.warmup_s + a.counted, mode=a.mode, scenario=str(scenario.file))
    sweep_dir = f"{a.out}/sweep"
    design, curves, _ = run_bracketed(design, sweep_dir, EDGES, tolerable_per_mvkm=a.tolerable, floor_mps=a.floor,
                                      workers=a.workers, progress=not a.no_progress)
    report = Report(f"Crosswind risk curves: {facts.title_text()}", subtitle=facts.road_text())
    by_feature = risk_curves_from_sweep(sweep_dir, EDGES, by_feature=True)
    risk_report(curves, a.out, report, tolerable_per_mvkm=a.tolerable, ratio=reading_per_u10(sweep_dir), mode=a.mode,
                by_feature=by_feature)
    print(f"report: {report.write(f'{a.out}/report.html')}")


if __name__ == "__main__":
    main()
