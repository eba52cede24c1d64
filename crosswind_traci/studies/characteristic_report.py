"""The characteristic-curve study's outputs: the table (CSV), the minimum over wind angle, plots with one
style per class, and the report section."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .characteristic import DEFAULT_LANE_WIDTH_M, minimum_over_angle
from .report import pyplot
from .style import class_style

#: the vehicle speed whose angle dependence is plotted when it was simulated [km/h]
REFERENCE_SPEED_KMH = 80.0


def plot_characteristic_curves(table: pd.DataFrame, criterion: str):
    """Left: the critical gust speed's minimum over wind angle against vehicle speed, one line per class,
    each point labelled with its angle. Right: the critical gust speed against wind angle at the reference
    speed, one line per class.

    Parameters
    ----------
    table : DataFrame
        :func:`.characteristic.characteristic_wind_curves`.
    criterion : str
        The criterion plotted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = pyplot()
    sub = table[table["criterion"] == criterion]
    low = minimum_over_angle(sub)
    classes = sorted(sub["vehicle_class"].unique())
    speeds = sorted(sub["speed_kmh"].unique())
    ref = REFERENCE_SPEED_KMH if REFERENCE_SPEED_KMH in speeds else speeds[len(speeds) // 2]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12.0, 4.4))
    angles = sorted(sub["wind_angle_deg"].unique())
    for i, cls in enumerate(classes):
        st = class_style(cls, classes)
        # each class a little sideways of the next, so that classes with equal answers stay visible
        share = (i - 0.5 * (len(classes) - 1)) * 0.012
        g = low[low["vehicle_class"] == cls].sort_values("speed_kmh")
        x = g["speed_kmh"] + share * (speeds[-1] - speeds[0])
        y = g["critical_wind_min_mps"].replace(math.inf, np.nan)
        a1.plot(x, y, label=cls, ms=5, **st)
        for xi, (_, r) in zip(x, g.iterrows()):
            if np.isfinite(r["critical_wind_min_mps"]):
                a1.annotate(f"{r['at_wind_angle_deg']:g}°", (xi, r["critical_wind_min_mps"]), fontsize=6,
                            xytext=(3, 3), textcoords="offset points", color=st["color"])
        h = sub[(sub["vehicle_class"] == cls) & np.isclose(sub["speed_kmh"], ref)].sort_values("wind_angle_deg")
        a2.plot(h["wind_angle_deg"] + share * (angles[-1] - angles[0]), h["critical_wind_mps"].replace(math.inf, np.nan),
                label=cls, ms=5, **st)
    a1.set_xlabel("vehicle speed [km/h]")
    a1.set_ylabel("critical gust speed, minimum over angle [m/s]")
    a1.set_title("lowest over the wind angles (label: the angle)", fontsize=10)
    a2.set_xlabel("relative wind angle [deg] (90: from the left; > 90: against the travel)")
    a2.set_ylabel("critical gust speed [m/s]")
    a2.set_title(f"by wind angle at {ref:g} km/h", fontsize=10)
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle(f"characteristic wind curves: {criterion.replace('_', ' ')} (2-s gust from calm, default drivers)",
                 fontsize=11)
    fig.tight_layout()
    return fig


def characteristic_report(table: pd.DataFrame, out_dir, report, *, lane_width_m: float = DEFAULT_LANE_WIDTH_M) -> dict:
    """Write the tables (CSV) and one plot per criterion (PNG) and add a section to ``report``.

    Parameters
    ----------
    table : DataFrame
        :func:`.characteristic.characteristic_wind_curves`.
    out_dir : str or Path
        The output folder.
    report : Report
        The report the section is added to.
    lane_width_m : float
        The lane width the protrusion criterion used [m] (stated in the text).

    Returns
    -------
    dict
        Criterion -> the path of its PNG, and ``minimum`` (the minimum-over-angle table).
    """
    plt = pyplot()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    table.to_csv(out_dir / "characteristic_wind_curves.csv", index=False)
    low = minimum_over_angle(table)
    low.to_csv(out_dir / "characteristic_minimum_over_angle.csv", index=False)
    angles = f"{table['wind_angle_deg'].min():g}-{table['wind_angle_deg'].max():g} deg"
    report.heading("Characteristic wind curves")
    report.paragraph(f"The gust speed at which each vehicle class just protrudes from a {lane_width_m:g} m lane, or "
                     "just unloads its windward wheels (load transfer ratio 0.9, as EN 14067-6 does for trains), "
                     f"against vehicle speed and relative wind angle ({angles}), from the standalone vehicle-driver "
                     "model; each class's answer is the minimum over the angles. The gust is idealised (uniform, on "
                     "from calm for 2 s, as in the seed paper's Fig. 12): these are properties of the vehicles, not "
                     "closure thresholds. Infinity: not reached below the highest gust tried (for protrusion, "
                     "possibly because the vehicle lifts off first).")
    paths = {"minimum": low}
    for criterion in sorted(set(table["criterion"])):
        fig = plot_characteristic_curves(table, criterion)
        path = out_dir / f"characteristic_{criterion}.png"
        report.figure(fig, path=path,
                      caption=f"{criterion.replace('_', ' ')}: the lower a class's line, the more sensitive it is; "
                           "the left panel's labels show the wind angle of each minimum (beyond 90 deg the wind "
                           "blows against the travel); the right panel shows how much the angle matters. The classes' "
                           "points are set slightly apart sideways so that equal answers stay visible (the table "
                           "below has the values).")
        plt.close(fig)
        paths[criterion] = path
    shown = low.assign(answer=[f"{v:.1f} at {a:g} deg" if np.isfinite(v) else "not reached"
                               for v, a in zip(low["critical_wind_min_mps"], low["at_wind_angle_deg"])])
    pivot = shown.pivot_table(index=["vehicle_class", "criterion"], columns="speed_kmh", values="answer",
                              aggfunc="first").reset_index()
    pivot.columns = [c if isinstance(c, str) else f"{c:g} km/h [m/s, at angle]" for c in pivot.columns]
    report.table(pivot, f"Critical gust speed, minimum over {angles}, by vehicle speed: read across a row to see how "
                        "speed lowers a class's answer",
                 labels={c: c.replace("_", " ") for c in pivot.columns})
    extrapolated = sorted(set(table.loc[table["calibration"] != "paper", "vehicle_class"]))
    if extrapolated:
        report.caveat("Classes " + ", ".join(extrapolated) + " are extrapolated (not calibrated against measured "
                      "responses): their characteristic curves are indicative.")
    return paths
