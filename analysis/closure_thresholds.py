"""Closure thresholds: every library operating rule on a site's directional climate, with its Pareto front,
the recommended rule, 95 % intervals and storm replays.

    python analysis/closure_thresholds.py --curves results/risk_curves/risk_curves.csv
        [--scenario SCENARIO.toml] [--out results/closure] [--climate WEIBULL.toml] [--records ANEMOMETER.csv]
        [--storm STORM.csv] [--flow 2500] [--currency EUR] [--value-of-time 20] [--cost-contact 60000]
        [--cost-lift-off 600000] [--cost-sideslip 200000] [--draws 400]

Risk curves come from analysis/risk_curves.py (per wind direction: each climate sector uses the curves of the
nearest simulated direction). The scenario gives the exposed road length and names the report. Climate,
records and storm default to the shipped synthetic files (crosswind_traci/data/climate/); records are CSV
with columns time, mean, gust, direction.
"""
import argparse

from _common import DEFAULT_SCENARIO, add_scenario
from crosswind_traci.studies.climate import load_storm, load_synthetic_year, load_weibull, read_anemometer_csv
from crosswind_traci.studies.closure_study import closure_study, default_traffic
from crosswind_traci.studies.evaluate import UnitCosts
from crosswind_traci.coupling.policy_library import shipped_class_heights
from crosswind_traci.studies.facts import scenario_facts
from crosswind_traci.studies.report import Report
from crosswind_traci.studies.risk_curves_file import risk_curves_argument


def main(argv=None):
    p = add_scenario(argparse.ArgumentParser(description=__doc__.splitlines()[0]), str(DEFAULT_SCENARIO))
    p.add_argument("--curves", required=True, type=risk_curves_argument, help="risk_curves.csv of analysis/risk_curves.py")
    p.add_argument("--out", default="results/closure")
    p.add_argument("--climate", default=None)
    p.add_argument("--records", default=None)
    p.add_argument("--storm", default=None)
    p.add_argument("--flow", type=float, default=2500.0, help="year-average flow, both directions [veh/h]")
    p.add_argument("--length-km", type=float, default=None, help="exposed length (default: from the scenario's site)")
    p.add_argument("--currency", default="EUR", help="the currency of the cost values")
    p.add_argument("--value-of-time", type=float, default=20.0, help="per vehicle-hour, in --currency")
    p.add_argument("--cost-contact", type=float, default=60_000.0)
    p.add_argument("--cost-lift-off", type=float, default=600_000.0)
    p.add_argument("--cost-sideslip", type=float, default=200_000.0)
    p.add_argument("--draws", type=int, default=400, help="draws of the rates for the 95 %% intervals")
    a = p.parse_args(argv)
    curves = a.curves
    facts = scenario_facts(a.scenario)
    length = a.length_km if a.length_km is not None else facts.exposed_length_km
    classes = sorted(set(curves["vehicle_class"]))
    traffic = default_traffic(classes, shipped_class_heights(), length, flow_vph=a.flow)
    costs = UnitCosts(per_event={"conflict_contact": a.cost_contact, "conflict_near_miss": 0.0,
                                 "lift_off": a.cost_lift_off, "sideslip": a.cost_sideslip, "protrusion": 0.0},
                      value_of_time_per_vehicle_hour=a.value_of_time, currency=a.currency)
    report = Report(f"Closure thresholds and operating rules for crosswind: {facts.title_text()}",
                    subtitle=facts.road_text(), currency=a.currency)
    result = closure_study(curves, a.out, report, climate=load_weibull(a.climate),
                           records=read_anemometer_csv(a.records) if a.records else load_synthetic_year(),
                           storm=read_anemometer_csv(a.storm) if a.storm else load_storm(), traffic=traffic,
                           costs=costs, draws=a.draws)
    best = result["recommended"]
    print(f"recommended rule: {best['policy']}: {best['cost_per_year']:,.0f} {a.currency} per year")
    print(f"report: {report.write(f'{a.out}/report.html')}")


if __name__ == "__main__":
    main()
