"""Closure thresholds: every library operating rule on a site climate, with its Pareto front and storm replays.

    python analysis/closure_thresholds.py --curves results/risk_curves/risk_curves.csv
        [--out results/closure] [--climate WEIBULL.toml] [--records ANEMOMETER.csv] [--storm STORM.csv]
        [--flow 2500] [--value-of-time 20] [--cost-contact 60000] [--cost-lift-off 600000] [--cost-sideslip 200000]

Risk curves come from analysis/risk_curves.py. Climate, records and storm default to the shipped synthetic
files (crosswind_traci/data/climate/); records are CSV with columns time, mean_mps, gust_mps, direction_deg.
"""
import argparse

from _common import ROOT  # noqa: F401
from crosswind_traci.network import load_network_site
from crosswind_traci.studies.climate import load_storm, load_synthetic_year, load_weibull, read_anemometer_csv
from crosswind_traci.studies.closure_study import closure_study, default_traffic, exposed_length_km
from crosswind_traci.studies.evaluate import UnitCosts
from crosswind_traci.coupling.policy_library import shipped_class_heights
from crosswind_traci.studies.report import Report
from crosswind_traci.studies.risk_curves_file import risk_curves_argument


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--curves", required=True, type=risk_curves_argument, help="risk_curves.csv of analysis/risk_curves.py")
    p.add_argument("--out", default="results/closure")
    p.add_argument("--climate", default=None)
    p.add_argument("--records", default=None)
    p.add_argument("--storm", default=None)
    p.add_argument("--flow", type=float, default=2500.0, help="year-average flow, both directions [veh/h]")
    p.add_argument("--length-km", type=float, default=None, help="exposed length (default: from the site)")
    p.add_argument("--value-of-time", type=float, default=20.0)
    p.add_argument("--cost-contact", type=float, default=60_000.0)
    p.add_argument("--cost-lift-off", type=float, default=600_000.0)
    p.add_argument("--cost-sideslip", type=float, default=200_000.0)
    a = p.parse_args(argv)
    curves = a.curves
    if a.length_km is None:
        a.length_km = exposed_length_km(load_network_site("expressway"))
    classes = sorted(set(curves["vehicle_class"]))
    traffic = default_traffic(classes, shipped_class_heights(), a.length_km, flow_vph=a.flow)
    costs = UnitCosts(per_event={"conflict_contact": a.cost_contact, "conflict_near_miss": 0.0,
                                 "lift_off": a.cost_lift_off, "sideslip": a.cost_sideslip, "protrusion": 0.0},
                      value_of_time_per_vehicle_hour=a.value_of_time)
    report = Report("Closure thresholds and operating rules for crosswind")
    closure_study(curves, a.out, report, climate=load_weibull(a.climate),
                  records=read_anemometer_csv(a.records) if a.records else load_synthetic_year(),
                  storm=read_anemometer_csv(a.storm) if a.storm else load_storm(), traffic=traffic, costs=costs)
    print(f"report: {report.write(f'{a.out}/report.html')}")


if __name__ == "__main__":
    main()
