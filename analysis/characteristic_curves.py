"""Characteristic wind curves (EN 14067-6 style) of every shipped vehicle class over relative wind angles
60-150 deg, from the standalone model; each class's answer is the minimum over the angles.

    python analysis/characteristic_curves.py [--scenario SCENARIO.toml] [--out results/characteristic]
        [--speeds 60 80 100 120] [--angles 60 75 90 105 120 135 150] [--classes compact_car coach ...]
        [--criteria protrusion ltr_warning] [--no-progress]

The scenario's network gives the lane width of the protrusion criterion and names the report. Writes
characteristic_wind_curves.csv, characteristic_minimum_over_angle.csv, characteristic_*.png and report.html.
"""
import argparse

from _common import DEFAULT_SCENARIO, add_scenario
from crosswind_traci import vehicle_classes
from crosswind_traci.studies.characteristic import DEFAULT_ANGLES_DEG, characteristic_wind_curves
from crosswind_traci.studies.characteristic_report import characteristic_report
from crosswind_traci.studies.facts import scenario_facts
from crosswind_traci.studies.report import Report


def main(argv=None):
    p = add_scenario(argparse.ArgumentParser(description=__doc__.splitlines()[0]), str(DEFAULT_SCENARIO))
    p.add_argument("--out", default="results/characteristic")
    p.add_argument("--classes", nargs="+", default=None, help="default: every shipped class")
    p.add_argument("--speeds", type=float, nargs="+", default=[60.0, 80.0, 100.0, 120.0])
    p.add_argument("--angles", type=float, nargs="+", default=list(DEFAULT_ANGLES_DEG))
    p.add_argument("--criteria", nargs="+", default=["protrusion", "ltr_warning"])
    p.add_argument("--no-progress", action="store_true")
    a = p.parse_args(argv)
    facts = scenario_facts(a.scenario)
    table = characteristic_wind_curves(a.classes or vehicle_classes(), speeds_kmh=a.speeds, wind_angles_deg=a.angles,
                                       criteria=a.criteria, lane_width_m=facts.lane_width_m,
                                       progress=not a.no_progress)
    report = Report(f"Characteristic wind curves of road vehicles in the {facts.lane_width_m:g} m lanes of "
                    f"{facts.site_name}", subtitle=facts.road_text())
    characteristic_report(table, a.out, report, lane_width_m=facts.lane_width_m)
    print(f"report: {report.write(f'{a.out}/report.html')}")


if __name__ == "__main__":
    main()
