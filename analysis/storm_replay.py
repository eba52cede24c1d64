"""Storm replay: a whole storm in SUMO, the operator's rule driven by the anemometer's lagged reading, and a
timeline of when the events happen relative to the rule's actions.

    python analysis/storm_replay.py [analysis/sweeps/storm.toml] [--scenario SCENARIO.toml] [--out results/storm]
        [--compression 10]
        [--scale 1.0] [--policy NAME] [--no-baseline] [--workers N]

Writes storm_timeline.png, storm_actions.csv, storm_events_<run>.csv, storm_regimes_<run>.csv,
storm_readings.csv, storm_totals.csv and report.html into --out (the runs in --out/runs). The full-length
storm: --compression 1 (roughly an hour of computing per run on these 2-core machines).
"""
import argparse
import dataclasses
from pathlib import Path

from _common import ROOT, add_scenario
from crosswind_traci.coupling.policy_library import POLICIES, scenario_table, shipped_class_heights
from crosswind_traci.studies.storm_replay import run_study
from crosswind_traci.studies.storm_study import load_study


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("study", nargs="?", default=str(ROOT / "analysis" / "sweeps" / "storm.toml"))
    add_scenario(p)
    p.add_argument("--out", default="results/storm")
    p.add_argument("--compression", type=float, default=None, help="storm time compression (1 = full length)")
    p.add_argument("--scale", type=float, default=None, help="factor on the storm's U10")
    p.add_argument("--policy", default=None, help="a named rule of crosswind_traci.coupling.policy_library.POLICIES")
    p.add_argument("--no-baseline", action="store_true", help="skip the run without the rule")
    p.add_argument("--workers", type=int, default=None)
    a = p.parse_args(argv)
    study = load_study(a.study)
    if a.scenario:  # the study's anemometer must exist on the scenario's site
        study = dataclasses.replace(study, scenario=Path(a.scenario).resolve())
    if a.compression is not None:
        study = dataclasses.replace(study, compression=a.compression)
    if a.scale is not None:
        study = dataclasses.replace(study, storm=study.storm.scaled(a.scale))
    if a.policy is not None:
        policy = scenario_table(POLICIES[a.policy], shipped_class_heights() or None)
        policy.setdefault("anemometer", study.policy.get("anemometer"))
        study = dataclasses.replace(study, policy=policy, policy_name=a.policy)
    if a.no_baseline:
        study = dataclasses.replace(study, compare_without_policy=False)
    result = run_study(study, Path(a.out), workers=a.workers)
    print(f"report: {result['report']}")


if __name__ == "__main__":
    main()
