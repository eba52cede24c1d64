"""The demonstration study (the README's main job), and the full study one option away.

    python -m crosswind_traci.studies.demo [--out results/demo] [--scenario SCENARIO.toml] [--workers N]
        [--counted 120] [--full] [--standin] [--no-progress]

On the default network in about four minutes on 2 cores: coupled SUMO runs over U10 and the four wind
quadrants (extended to lower U10 wherever an answer is not bracketed), an 80 km/h limit, the characteristic
curves of every class over wind angles 60-150 deg, every library rule on the site's directional climate with
its Pareto front, and three barrier layouts. It prints and writes, first in ``report.html``, the reading per
class and event type at which the tolerable level is reached (bracketed, or said not to be), the recommended
rule with its cost, and the comparison with operators' practice; CSV tables and PNG plots go next to it.
``--full`` runs the full study instead (hours: U10 5-30 m/s, 15 min counted, 2 replicates, both limits in
every direction, every characteristic speed, every barrier layout). ``--standin`` replaces ``crosswind
run`` by the SUMO-free stand-in (synthetic events: pipeline checks only).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..coupling.scenario import load_scenario
from ..errors import ConfigError
from ..network.site import load_site
from ..physics import load_vehicle_class
from ..sweep.dataset import read_table
from . import barriers
from .characteristic import DEFAULT_ANGLES_DEG, characteristic_wind_curves
from .characteristic_report import characteristic_report
from .closure_study import closure_study
from .facts import duration_text, run_facts, site_facts
from ..coupling.policy_library import shipped_class_heights
from .report import Report, pyplot
from .risk_report import risk_report
from .risk_study import (DEFAULT_SCENARIO, TOLERABLE_PER_MVKM, RiskDesign, reading_per_u10, risk_curves_from_sweep,
                         run_bracketed)
from .site_map import plot_site_map
from .summary import add_summary, summary_lines, summary_tables
from .uncertainty import dispersion_map, replicate_dispersion

#: multiples of the coupling's 2 m/s exposure bins (WIND_BIN_WIDTH_MPS), so that events (binned here by their
#: reading) and exposure (binned by the coupling) fall in the same bins
READING_EDGES_MPS = np.arange(0.0, 44.0, 2.0)
#: the barrier study file and the layouts the demonstration compares
BARRIER_STUDY = Path(__file__).resolve().parents[2] / "analysis" / "sweeps" / "barriers.toml"
DEMO_LAYOUTS = ("none", "exposed_features", "bridge_gaps_at_towers")
#: counted simulated time per run of the demonstration and of the full study [s]
DEMO_COUNTED_S = 120.0
FULL_COUNTED_S = 900.0


def demo_design(scenario, counted_s: float, full: bool) -> RiskDesign:
    """The risk-curve design of the demonstration or of the full study.

    Parameters
    ----------
    scenario : Scenario
        The base scenario (its warm-up sets the runs' end time).
    counted_s : float
        Counted simulated time per run [s].
    full : bool
        The full study: U10 5-30 m/s, 2 replicates, the 80 and 50 km/h limits in every direction.

    Returns
    -------
    RiskDesign
    """
    end_s = scenario.begin_s + scenario.warmup_s + counted_s
    if full:
        return RiskDesign(u10_mps=(5.0, 10.0, 15.0, 20.0, 25.0, 30.0), replicates=2, end_s=end_s,
                          scenario=str(scenario.file))
    return RiskDesign(u10_mps=(10.0, 15.0, 20.0, 25.0), limit_policies=("always_80kmh",),
                      limit_u10_mps=(15.0, 20.0, 25.0), limit_directions_deg=(0.0,), replicates=1, end_s=end_s,
                      scenario=str(scenario.file))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="crosswind-demo", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="results/demo", help="output folder (default results/demo)")
    parser.add_argument("--scenario", default=str(DEFAULT_SCENARIO), help="base scenario (default: the expressway)")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: cores)")
    parser.add_argument("--counted", type=float, default=None,
                        help=f"counted simulated time per run after the scenario's warm-up [s] (default "
                             f"{DEMO_COUNTED_S:g}; {FULL_COUNTED_S:g} with --full)")
    parser.add_argument("--full", action="store_true", help="the full study (hours) instead of the demonstration")
    parser.add_argument("--standin", action="store_true", help="SUMO-free stand-in runs (pipeline check)")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    scenario = load_scenario(args.scenario)
    site = load_site(scenario.site_file, net_file=scenario.net_file)
    facts = site_facts(site, scenario)
    counted = args.counted if args.counted is not None else (FULL_COUNTED_S if args.full else DEMO_COUNTED_S)
    if counted <= 0:
        raise ConfigError("--counted", counted, "a counted time > 0 s")
    report = _report(args, facts)
    def say(text):
        print(f"{text} [{time.perf_counter() - t0:.0f} s]", flush=True)

    say(f"[1/5] risk curves on {facts.title_text()}")
    design, curves, risk_dir, dispersion = _risk_curves(args, demo_design(scenario, counted, args.full), out, report,
                                                        site)
    say("[2/5] characteristic curves of every class over wind angles "
        f"{DEFAULT_ANGLES_DEG[0]:g}-{DEFAULT_ANGLES_DEG[-1]:g} deg")
    classes = sorted(set(curves["vehicle_class"])) if len(curves) else []
    _characteristic(args, classes, facts, out, report)
    say("[3/5] closure rules on the site's directional climate")
    closure = closure_study(curves, out / "closure", report, length_km=facts.exposed_length_km,
                            dispersion=dispersion)
    say("[4/5] wind-barrier layouts")
    _barriers(args, scenario, site, counted, out, report)
    say("[5/5] the summary")
    worst = pd.read_csv(out / "risk" / "tolerable_readings_worst_direction.csv")
    heights = shipped_class_heights()
    masses = {c: float(load_vehicle_class(c).mass_kg) for c in classes if c in heights}
    tables = summary_tables(worst, curves, closure, {c: heights.get(c, 2.0) for c in classes}, masses)
    runs = run_facts(risk_dir)
    add_summary(report, tables, facts=facts, design_text=_design_text(design, runs),
                tolerable_per_mvkm=TOLERABLE_PER_MVKM, currency=closure["costs"].currency)
    for line in summary_lines(tables, tolerable_per_mvkm=TOLERABLE_PER_MVKM, currency=closure["costs"].currency):
        print(line)
    report.paragraph(f"Computed in {time.perf_counter() - t0:.0f} s.")
    path = report.write(out / "report.html")
    say("done")
    print(f"report: {path.resolve()}")
    return 0


def _design_text(design: RiskDesign, runs: dict) -> str:
    low = sorted({u for _, u in design.lower_u10_mps})
    u10 = sorted(set(design.u10_mps) | set(low))
    return (f"{runs['runs']} coupled SUMO runs: U10 {', '.join(f'{u:g}' for u in u10)} m/s from "
            f"{', '.join(f'{d:g}' for d in design.directions_deg)} deg"
            + (f" ({', '.join(f'{u:g}' for u in low)} m/s only where an answer was not yet bracketed)" if low else "")
            + f", {design.replicates} replicate(s), {duration_text(runs['counted_s'])} counted after a warm-up of "
            f"{duration_text(runs['warmup_s'])} each ({', '.join(runs['modes']) or design.mode} mode); the same "
            "seeds for every treatment (common random numbers).")


def _report(args, facts) -> Report:
    """The report with its introduction."""
    kind = "Full study" if args.full else "Demonstration study"
    report = Report(f"Crosswind risk, closure rules and wind barriers: {facts.title_text()}",
                    demonstration=not args.full,
                    subtitle=f"{kind} of {facts.scenario_name} ({facts.scenario_file}) with a synthetic site climate "
                             "and stated unit costs. " + (facts.site_description or ""))
    if args.standin:
        report.caveat("STAND-IN RUNS: the events of this report are synthetic draws, not simulations; the "
                      "report only checks the pipeline.")
    return report


def _risk_curves(args, design: RiskDesign, out: Path, report: Report, site):
    """The risk-curve sweep (bracketed), its curves, the replicates' dispersion, the site map and the risk
    curves' report section."""
    risk_dir = out / "sweeps" / "risk"
    design, curves, result = run_bracketed(design, risk_dir, READING_EDGES_MPS, tolerable_per_mvkm=TOLERABLE_PER_MVKM,
                                           workers=args.workers, progress=not args.no_progress, standin=args.standin,
                                           say=lambda text: print(text, flush=True))
    if result.completeness["done"] == 0:
        raise ConfigError("demo", str(risk_dir), "at least one completed run (see the sweep's completeness.json)")
    runs = pd.read_parquet(risk_dir / "dataset" / "runs.parquet")
    runs = runs[runs["state"] == "done"]
    events = read_table(risk_dir, "events")
    if "event_type" not in events:
        events["event_type"] = pd.Series([], dtype=object)
        events["vehicle_class"] = pd.Series([], dtype=object)
    disp = replicate_dispersion(events, read_table(risk_dir, "exposure"), runs)
    disp.to_csv(out / "replicate_dispersion.csv", index=False)
    by_feature = None if args.standin else risk_curves_from_sweep(risk_dir, READING_EDGES_MPS, by_feature=True)
    runs_info = run_facts(risk_dir)
    _site_map(site, risk_dir, out, report)
    risk_report(curves, out / "risk", report, tolerable_per_mvkm=TOLERABLE_PER_MVKM, ratio=reading_per_u10(risk_dir),
                by_feature=by_feature, description=(
                    "Rates of wind-induced events per million vehicle-km by vehicle class, wind direction and "
                    f"anemometer reading: {_design_text(design, runs_info)}"))
    if (disp["dof"] == 0).all():
        report.caveat("One replicate per point: the spread of counts between runs beyond Poisson could not be "
                      "measured and is assumed Poisson (dispersion 1) in the intervals.")
    return design, curves, risk_dir, dispersion_map(disp)


def _site_map(site, risk_dir: Path, out: Path, report: Report) -> None:
    """The site map with where the risk runs' events happen."""
    events = read_table(risk_dir, "events")
    fig = plot_site_map(site, events)
    (out / "site").mkdir(parents=True, exist_ok=True)
    report.heading("The site and where events happen")
    report.figure(fig, path=out / "site" / "site_map.png",
                  caption="Top: the road in plan, coloured by exposure (tunnel, bridge deck, viaduct, embankment, "
                       "cutting), with its features and anemometers; circles: events per 200 m of road, all risk "
                       "runs pooled. Below: the same events along each carriageway by chainage, stacked by class: "
                       "look for the stretches that carry most of them.")
    pyplot().close(fig)


def _characteristic(args, classes, facts, out: Path, report: Report) -> None:
    """The characteristic curves of every class (a smaller grid in the demonstration)."""
    if not classes:
        return
    kw = {} if args.full else dict(speeds_kmh=(80.0, 100.0), wind_angles_deg=(60.0, 90.0, 120.0, 150.0),
                                   criteria=("protrusion",), max_wind_mps=46.0, step_mps=0.5)
    table = characteristic_wind_curves(classes, lane_width_m=facts.lane_width_m, progress=not args.no_progress, **kw)
    characteristic_report(table, out / "characteristic", report, lane_width_m=facts.lane_width_m)


def _barriers(args, scenario, site, counted: float, out: Path, report: Report) -> None:
    """Barrier placement: the layouts of the barrier study file that fit the site (not with stand-in runs)."""
    if args.standin:
        report.paragraph("Barrier placement is not shown with stand-in runs (they ignore the site).")
        return
    study = barriers.load_study(BARRIER_STUDY)
    keep = [lay for lay in study.layouts if args.full or lay.name in DEMO_LAYOUTS]
    fitting = []
    for lay in keep:
        try:
            barriers.layout_site(site, lay, file=study.file)
        except ConfigError:
            continue
        fitting.append(lay)
    skipped = [lay.name for lay in keep if lay not in fitting]
    if len(fitting) < 2:
        report.heading("Wind-barrier placement")
        report.paragraph(f"Not run: the barrier study's layouts do not fit {site.name} ({', '.join(skipped)}).")
        return
    study = dataclasses.replace(study, scenario=Path(scenario.file), layouts=tuple(fitting),
                                end_s=scenario.begin_s + scenario.warmup_s + counted,
                                **({} if args.full else {"wind_speed_mps": (22.0,), "replicates": 1}))
    report.heading("Wind-barrier placement (the sections below, up to the caveats)")
    if skipped:
        report.paragraph(f"Layouts that do not fit {site.name} were left out: {', '.join(skipped)}.")
    barriers.run_study(study, out / "barriers", workers=args.workers, progress=not args.no_progress,
                       report=report, demonstration=True)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
