"""The storm replay's outputs: the tables, the timeline plot and the report sections of finished runs."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from .report import pyplot
from .storm_study import StormStudy, compress_policy
from .storm_timeline import align_events, regime_summary, rule_intervals


def read_run(folder: Path):
    """A finished run's record, events and policy log.

    Parameters
    ----------
    folder : Path
        The run's output folder.

    Returns
    -------
    tuple
        (run.json as a dict, events DataFrame, actions DataFrame: ``time_s``, ``rule``, ``on``,
        ``reading_mps``).
    """
    info = json.loads((folder / "run.json").read_text())
    events = pd.read_parquet(folder / "events.parquet")
    actions = pd.DataFrame(info.get("policy_log", []), columns=["time_s", "rule", "on", "reading_mps"])
    return info, events, actions


def _rule_label(rule: str, policy: dict) -> str:
    if rule.startswith("speed_limit["):
        i = int(rule[12:-1])
        return f"{rule} ({policy['speed_limit'][i]['speed_kmh']:g} km/h)"
    if rule.startswith("ban["):
        i = int(rule[4:-1])
        return f"{rule} ({', '.join(policy['ban'][i]['classes'])})"
    return rule


def _iu_text(study: StormStudy) -> str:
    return ("the site terrain's (EN 1991-1-4)" if study.turbulence_intensity is None
            else f"{study.turbulence_intensity:g}")


def plot_timeline(study: StormStudy, readings: pd.DataFrame, runs: dict, start_s: float, bin_s: float):
    """The storm, the reading the rule sees and the rule's actions (top), and the events per hour in bins
    with and without the rule (bottom), against real storm minutes.

    Parameters
    ----------
    study : StormStudy
        The study.
    readings : pandas.DataFrame
        What the operator saw (``reading_series``).
    runs : dict
        Run label -> :func:`read_run`.
    start_s : float
        The storm's start on SUMO's clock [s].
    bin_s : float
        Width of the event-rate bins [s].

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()

    c = study.compression
    to_min = lambda t: (np.asarray(t, float) - start_s) * c / 60.0  # noqa: E731  (real storm minutes)
    fig, axes = plt.subplots(2, 1, figsize=(10.0, 6.5), sharex=True, gridspec_kw={"height_ratios": [1.1, 1.0]})
    ax = axes[0]
    ax.plot(readings["storm_time_min"], readings["u10_mps"], color="0.4", lw=1.2, label="U10 (storm's 10-min mean)")
    ax.plot(readings["storm_time_min"], readings["reading_mps"], color="C0", lw=1.5,
            label=f"operator's reading ({study.policy.get('reading', 'mean')}, lagged)")
    pol = compress_policy(study.policy, c)
    colours = {"closure": "C3", "speed_limit": "C1", "ban": "C4"}
    info, _, actions = runs["with_policy"]
    iv = rule_intervals(actions, info["end_time_s"])
    for k, r in iv.reset_index(drop=True).iterrows():
        kind = r["rule"].split("[")[0]
        ax.axvspan(to_min(r["start_s"]), to_min(r["end_s"]), color=colours.get(kind, "C2"), alpha=0.12 + 0.05 * (k % 2))
    for _, a in actions.iterrows():
        ax.axvline(to_min(a["time_s"]), color=colours.get(a["rule"].split("[")[0], "C2"), lw=1.0,
                   ls="-" if a["on"] else "--")
        ax.annotate(f"{_rule_label(a['rule'], pol)} {'on' if a['on'] else 'off'}", (to_min(a["time_s"]), ax.get_ylim()[1]),
                    rotation=90, fontsize=6.5, va="top", ha="right")
    for key in ("speed_limit", "ban"):
        for r in pol.get(key, []):
            ax.axhline(r["threshold_mps"], color=colours[key], lw=0.7, ls=":")
    if "closure" in pol:
        ax.axhline(pol["closure"]["threshold_mps"], color=colours["closure"], lw=0.8, ls=":")
        ax.axhline(pol["closure"]["release_mps"], color=colours["closure"], lw=0.6, ls="-.")
    ax.set_ylabel("wind [m/s]")
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, alpha=0.3)
    ax.set_title("storm, reading and the rule's actions (solid: on, dashed: off; dotted: thresholds)", fontsize=9)
    ax = axes[1]
    edges = np.arange(start_s, info["end_time_s"] + bin_s, bin_s)
    for label, (inf, ev, _) in runs.items():
        for e, style in (("protrusion", "-"), ("conflict", "--")):
            t = ev.loc[ev["event_type"] == e, "start_time_s"].to_numpy(float)
            counts, _ = np.histogram(t, edges)
            rate = np.where(counts > 0, counts / (bin_s / 3600.0), np.nan)  # log axis: empty bins left out
            ax.step(to_min(edges[:-1]), rate, where="post", ls=style,
                    color="C0" if label == "with_policy" else "0.5",
                    label=f"{e}s, {label.replace('_', ' ')}")
    ax.set_yscale("log")
    ax.set_xlabel(f"storm time [min] (simulated compressed x{c:g}: 10-min windows last {600.0 / c:g} s)")
    ax.set_ylabel("events per hour of simulation")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    return fig


def storm_summary_text(tables: dict, study: StormStudy, start_s: float) -> str:
    """Plain-language summary of a replay: when the rule acted, and the events with and without it.

    Parameters
    ----------
    tables : dict
        Run label -> (aligned events, regime summary, actions, run.json).
    study : StormStudy
        The study.
    start_s : float
        The storm's start on SUMO's clock [s].

    Returns
    -------
    str
    """
    aligned, summ, acts, info = tables["with_policy"]
    parts = []
    for _, a in acts.iterrows():
        parts.append(f"{a['rule']} {'on' if a['on'] else 'off'} at storm minute {a['storm_time_min']:.0f} "
                     f"(reading {a['reading_mps']:.1f} m/s)")
    text = ("The rule acted: " + "; ".join(parts) + ".") if parts else "The rule never acted during this storm."
    n_with = int(aligned["event_type"].isin(["protrusion", "conflict", "lift_off", "sideslip"]).sum()) if len(aligned) else 0
    before = int((aligned["regime"] == "open").sum()) if len(aligned) else 0
    text += f" With the rule: {n_with} events, {before} of them before its first action."
    if "without_policy" in tables:
        al0 = tables["without_policy"][0]
        n0 = int(al0["event_type"].isin(["protrusion", "conflict", "lift_off", "sideslip"]).sum()) if len(al0) else 0
        if n0:
            text += (f" Without it (same storm, seeds and traffic): {n0} events; the rule avoided "
                     f"{100.0 * (n0 - n_with) / n0:.0f} % of them.")
    return text


def replay_report(study: StormStudy, out_dir, dirs: dict, report, readings: pd.DataFrame, start_s: float,
                  end_s: float, *, bin_s: float | None = None) -> dict:
    """Tables, the timeline plot and the report sections of finished replay runs.

    Parameters
    ----------
    study : StormStudy
        The study.
    out_dir : str or Path
        Where the tables and the plot go.
    dirs : dict
        Run label (``with_policy``, ``without_policy``) -> the run's output folder.
    report : Report
        The report the sections are added to.
    readings : pandas.DataFrame
        What the operator saw (:func:`~crosswind_traci.studies.storm_replay.reading_series`).
    start_s, end_s : float
        The storm's start and the runs' end on SUMO's clock [s].
    bin_s : float, optional
        Width of the plot's event-rate bins [s] (default: half a compressed window, at least 10 s).

    Returns
    -------
    dict
        ``tables`` (per run: aligned events, regime summary, actions, run.json), ``readings``, ``totals``.
    """
    plt = pyplot()

    out_dir = Path(out_dir).resolve()
    runs = {label: read_run(Path(d)) for label, d in dirs.items()}
    start, end = start_s, end_s
    readings.to_csv(out_dir / "storm_readings.csv", index=False)
    pol = compress_policy(study.policy, study.compression)
    tables = {}
    for label, (info, ev, actions) in runs.items():
        aligned = align_events(ev, actions, end)
        summ = regime_summary(aligned, actions, start, end)
        acts = actions.assign(storm_time_min=(actions["time_s"] - start) * study.compression / 60.0)
        aligned = aligned.assign(storm_time_min=(aligned["start_time_s"] - start) * study.compression / 60.0)
        keep = [c for c in ("start_time_s", "storm_time_min", "event_type", "vehicle_class", "direction", "zone",
                            "feature_kind", "chainage_m", "peak_excursion_m", "conflict_kind", "regime",
                            "last_action", "since_action_s", "anemometer_mean_mps") if c in aligned.columns]
        aligned[keep].to_csv(out_dir / f"storm_events_{label}.csv", index=False)
        summ.to_csv(out_dir / f"storm_regimes_{label}.csv", index=False)
        if label == "with_policy":
            acts.to_csv(out_dir / "storm_actions.csv", index=False)
        tables[label] = (aligned, summ, acts, info)
    fig = plot_timeline(study, readings, runs, start, bin_s or max(10.0, 600.0 / study.compression / 2.0))
    fig.savefig(out_dir / "storm_timeline.png", dpi=110, bbox_inches="tight")

    info = runs["with_policy"][0]
    report.heading("What was simulated")
    report.paragraph(
        f"One storm on the default expressway in SUMO with the crosswind coupling ({study.mode} mode): "
        f"{len(study.storm.u10_mps)} ten-minute means of U10 from {min(study.storm.u10_mps):.1f} to "
        f"{max(study.storm.u10_mps):.1f} m/s ({study.storm.source}), turbulence intensity "
        f"{_iu_text(study)}, peak-hour traffic. The storm is compressed x{study.compression:g}: "
        f"{study.duration_s / 3600.0:.1f} h of storm in {study.duration_s / study.compression / 60.0:.1f} min of "
        "simulation, with the rule's averaging, lag and minimum durations compressed alike.")
    rule_text = [f"reading: the {pol.get('reading', 'mean')} of anemometer {info['scenario']['policy']['anemometer'] or 'the first one'} "
                 f"over {study.policy.get('averaging_s', 600.0):g} s, available {study.policy.get('lag_s', 60.0):g} s late (real time)"]
    for key in ("speed_limit", "ban"):
        for i, r in enumerate(study.policy.get(key, [])):
            rule_text.append(f"{_rule_label(f'{key}[{i}]', study.policy)}: on at >= {r['threshold_mps']:g} m/s, off "
                             f"below {r.get('release_mps', r['threshold_mps']):g} m/s, at least {r.get('min_duration_s', 600):g} s")
    if "closure" in study.policy:
        r = study.policy["closure"]
        rule_text.append(f"closure: at >= {r['threshold_mps']:g} m/s, reopening below {r.get('release_mps', r['threshold_mps']):g} "
                         f"m/s after at least {r.get('min_duration_s', 600):g} s; diverted vehicles take a "
                         f"{r.get('detour_length_m', 10000) / 1000:g} km detour (not simulated)")
    report.paragraph(f"The operator's rule ({study.policy_name}):")
    report.bullets(rule_text)
    report.heading("Assumptions")
    report.bullets([
        f"Storm compressed x{study.compression:g} (see the caveats); the rule's time scales compressed alike, its "
        "thresholds not.",
        "The reading is the synthesised wind field at the anemometer mast (its height above the deck through the "
        "site's profile), averaged over the rule's window and available after the rule's lag.",
        "Diverted vehicles leave at the entry points (insertion, the upstream interchange) with the stated detour "
        "length and delay; the detour itself is not simulated. Vehicles already past the last entry point drive on.",
        f"Turbulence intensity {_iu_text(study)} at 10 m; the scenario's peak-hour demand throughout "
        "the storm (no storm-time demand reduction: an assumption on the safe side).",
    ])
    report.heading("Timeline")
    report.paragraph(storm_summary_text(tables, study, start))
    report.figure(fig, "Top: the storm's U10, the reading the rule sees, the rule's actions (shaded: in force). "
                       "Bottom: protrusions and conflicts per hour in bins, with the rule and (grey) without it "
                       "on the same seeds.")
    plt.close(fig)
    aligned, summ, acts, _ = tables["with_policy"]
    report.table(acts.assign(rule=[_rule_label(r, pol) for r in acts["rule"]])[["storm_time_min", "rule", "on", "reading_mps"]],
                 "The rule's actions (storm time in real minutes; reading at the decision)")
    cols = ["regime", "duration_h"] + [c for c in summ.columns if c.endswith("_count") or c in
                                       ("protrusion_per_h", "protrusion_per_h_lo", "protrusion_per_h_hi",
                                        "conflict_per_h", "conflict_per_h_lo", "conflict_per_h_hi")]
    report.table(summ[cols], "Events by rule state with the rule (per hour of simulated traffic, 95 % Poisson "
                             "intervals; durations in simulated hours)")
    totals = []
    for label, (al, sm, _, inf) in tables.items():
        row = {"run": label}
        for e in ("protrusion", "conflict", "lift_off", "sideslip"):
            row[e] = int((al["event_type"] == e).sum()) if len(al) else 0
        pc = inf.get("policy_counts", {})
        row["diverted_vehicles"] = pc.get("diverted", 0)
        row["detour_vehicle_h"] = pc.get("detour_delay_vehicle_h", 0.0)
        totals.append(row)
    totals = pd.DataFrame(totals)
    totals.to_csv(out_dir / "storm_totals.csv", index=False)
    report.table(totals, "Events over the whole (compressed) storm, with and without the rule (same seeds)")
    if len(aligned):
        closed = aligned[aligned["regime"].str.contains("closure")
                         & aligned["event_type"].isin(["protrusion", "conflict", "lift_off", "sideslip"])]
        if len(closed):
            report.paragraph(f"{len(closed)} events happened while the road was closed: vehicles already past the "
                             "entry points when the closure was decided drive out through the zones (nobody is "
                             "stranded); their events are counted.")
    report.caveat(f"Compressed storm (x{study.compression:g}): the sequence of the rule's actions is the storm's, "
                  "but the counts of events are those of a storm 1/compression as long; the per-hour rates by rule "
                  "state are not affected. Run with --compression 1 for the full storm.")
    report.caveat("The reading is the synthesised wind field at the anemometer (same turbulence as the road); a real "
                  "anemometer adds its own exposure and instrument errors.")
    return {"tables": tables, "readings": readings, "totals": totals}
