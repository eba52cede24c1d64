"""The tables of docs/validation.md ("Anchors", "Standalone responses", "How much the answer moves",
"Stability"), printed as Markdown by ``python -m crosswind_traci.validation.anchor_tables [TABLE ...]``.

Each table is one function of the anchors (:mod:`crosswind_traci.validation.anchors`), the stability
checks (``physics.stability``) and the seed paper's cases (:mod:`crosswind_traci.validation.cases`), with
the sizes of docs/validation.md (the tests run the same functions on smaller samples). Tables:
``standalone``, ``turbulence``, ``thresholds``, ``sensitivity``, ``tunay``, ``stability``, ``admittance``.
"""
from __future__ import annotations

import sys
from dataclasses import replace

from ..network import load_network_site
from ..physics.driver import DriverPopulation, default_driver, named_population, population_names
from ..physics.stability import stable_set
from ..wind.profile import minimum_height_m
from ..wind.spectra import VEHICLE_REFERENCE_HEIGHT_M, integral_length_scale_m
from . import anchors as A

CLASSES = ("compact_car", "light_van", "box_truck_empty", "box_truck_laden", "coach")
#: the speeds of the per-class tables [km/h] (the trucks' 90 km/h is the EU speed limiter's, Directive
#: 92/6/EEC as amended; an assumption of the tables, not of the model)
SPEEDS = {"compact_car": (80, 100, 120), "light_van": (80, 100, 120), "box_truck_empty": (80, 90),
          "box_truck_laden": (80, 90), "coach": (80, 100)}
#: the delay test's 2-s gusts from calm [m/s] (about where each class deviates ~0.5-0.8 m)
TUNAY_WINDS = {"compact_car": 15.0, "light_van": 7.5, "box_truck_empty": 7.5, "box_truck_laden": 10.0,
               "coach": 10.0}


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def standalone_table() -> list[str]:
    """The standalone responses per class (:data:`anchors.STANDALONE_CASES`), largest |offset| [m] and, in
    brackets, the largest axle load transfer ratio.

    Returns
    -------
    list of str
        Markdown lines.
    """
    lines = [_row(("case (largest \\|offset\\| of the c.g. [m]; largest axle LTR)",) + CLASSES),
             _row(("---",) * (len(CLASSES) + 1))]
    for name, (v, mean, wind, dur, total) in A.STANDALONE_CASES.items():
        cells = []
        for c in CLASSES:
            r = A.standalone_response(c, v, mean, wind, dur, total)
            note = f" ({r['incidents']} incidents)" if r["incidents"] else ""
            cells.append(f"{r['max_offset_m']:.2f} ({r['max_axle_ltr']:.2f}){note}")
        lines.append(_row((name,) + tuple(cells)))
    lines.append(_row(("lane margin (3.6 - width) / 2",) + tuple(f"{A.lane_margin_m(c):.3f}" for c in CLASSES)))
    return lines


def turbulence_table(means=(10.0, 15.0, 20.0), intensities=(0.15, 0.20), n_vehicles=72, seeds=(1, 2, 3)) -> list[str]:
    """Lane keeping in synthetic turbulence per class, speed, local mean and intensity.

    Parameters
    ----------
    means : tuple of float, optional
        Local means [m/s].
    intensities : tuple of float, optional
        Turbulence intensities [-].
    n_vehicles : int, optional
        Vehicles per seed (default 72: 3 seeds give ~600 vehicle-km per cell).
    seeds : tuple of int, optional
        Field seeds.

    Returns
    -------
    list of str
        Markdown lines: protrusions, wheel lifts and incidents per vehicle-km, offset SD [m].
    """
    lines = [_row(("class", "km/h", "mean", "Iu", "vehicle-km", "protrusions / vkm", "wheel lifts / vkm",
                   "LTR warnings / vkm", "incidents / vkm", "offset SD [m]", "max axle LTR")),
             _row(("---",) * 11)]
    for c in CLASSES:
        for v in SPEEDS[c]:
            for mean in means:
                for iu in intensities:
                    rs = [A.turbulence_lane_keeping(c, v, mean, iu, n_vehicles=n_vehicles // len(seeds), seed=s)
                          for s in seeds]
                    vkm = sum(r["vehicle_km"] for r in rs)

                    def rate(key):
                        return sum(r[key] * r["vehicle_km"] for r in rs) / vkm
                    sd = (sum(r["offset_sd_m"] ** 2 for r in rs) / len(rs)) ** 0.5
                    lines.append(_row((c, v, f"{mean:g}", f"{iu:.2f}", f"{vkm:.0f}", f"{rate('protrusions_per_vkm'):.3f}",
                                       f"{rate('wheel_lifts_per_vkm'):.3f}", f"{rate('ltr_warnings_per_vkm'):.3f}",
                                       f"{rate('incidents_per_vkm'):.3f}", f"{sd:.3f}",
                                       f"{max(r['max_axle_ltr'] for r in rs):.2f}")))
    return lines


def _variants():
    return {"nominal": (lambda d: d, 1.0), "lag 0.3 s": (lambda d: replace(d, perception_lag_s=0.3), 1.0),
            "lag 0.5 s": (lambda d: replace(d, perception_lag_s=0.5), 1.0),
            "feed-forward x0.75": (lambda d: replace(d, feedforward_gain=0.75 * d.feedforward_gain), 1.0),
            "T + 0.1 s": (lambda d: replace(d, sampling_period_s=d.sampling_period_s + 0.1), 1.0),
            "aero x0.85": (lambda d: d, 0.85), "aero x1.15": (lambda d: d, 1.15)}


def thresholds_table(variants=("nominal",)) -> list[str]:
    """The exit and wheel-lift gusts (:func:`anchors.gust_thresholds`) per class and speed, per variant.

    Parameters
    ----------
    variants : tuple of str, optional
        Names of the driver and aerodynamic variants (nominal, lag 0.3 s, lag 0.5 s, feed-forward x0.75,
        T + 0.1 s, aero x0.85, aero x1.15).

    Returns
    -------
    list of str
        Markdown lines: "exit gust / lift gust" [m/s] per variant.
    """
    table = _variants()
    lines = [_row(("class, km/h",) + tuple(f"{name}: exit / lift gust [m/s]" for name in variants)),
             _row(("---",) * (len(variants) + 1))]
    for c in CLASSES:
        for v in SPEEDS[c]:
            cells = []
            for name in variants:
                change, scale = table[name]
                ex, lift = A.gust_thresholds(c, v, driver=change(default_driver(c)), aero_scale=scale)
                cells.append(f"{ex:.1f} / {lift:.1f}")
            lines.append(_row((f"{c}, {v}",) + tuple(cells)))
    return lines


def tunay_table() -> list[str]:
    """The delay sensitivity per class (:func:`anchors.delay_sensitivity`).

    Returns
    -------
    list of str
        Markdown lines: the largest offset at perception lags 0.5 and 1.0 s and their ratio.
    """
    lines = [_row(("class", "2-s gust from calm, 80 km/h [m/s]", "lag 0.5 s [m]", "lag 1.0 s [m]", "ratio")),
             _row(("---",) * 5)]
    for c in CLASSES:
        a, b = A.delay_sensitivity(c, TUNAY_WINDS[c])
        lines.append(_row((c, f"{TUNAY_WINDS[c]:g}", f"{a:.3f}", f"{b:.3f}", f"x{b / a:.2f}")))
    return lines


def stability_table(max_wind_mps: float = 30.0) -> list[str]:
    """The stable set per class over the shipped populations (``physics.stability.stable_set``).

    Parameters
    ----------
    max_wind_mps : float, optional
        The highest local mean wind [m/s] (default 30).

    Returns
    -------
    list of str
        Markdown lines: per class and local mean wind, the speeds that are stable, unstable, lifted or at
        the friction limit in the trim, over every drawable driver of every shipped population.
    """
    lines = [_row(("class", "local mean [m/s]", "stable [km/h]", "unstable (refused) [km/h]",
                   "wheel lift / friction limit / no trim in the mean wind alone [km/h]")), _row(("---",) * 5)]
    for c in CLASSES:
        merged = {}
        for name in population_names():
            for key, value in stable_set(c, DriverPopulation(**named_population(name)), max_wind_mps=max_wind_mps).items():
                order = ("unstable", "no trim", "friction limit", "wheel lift", "stable")
                merged[key] = min(merged.get(key, "stable"), value, key=order.index)
        for w in sorted({k[1] for k in merged}):
            speeds = sorted(k[0] for k in merged if k[1] == w)

            def which(*kinds):
                return ", ".join(f"{v:g}" for v in speeds if merged[(v, w)] in kinds) or "-"
            lines.append(_row((c, f"{w:g}", which("stable"), which("unstable"),
                               which("wheel lift", "friction limit", "no trim"))))
    return lines


def deck_length_scale_m(network: str = "expressway") -> float:
    """The Kaimal length scale the coupling gives vehicles on a shipped network's bridge deck.

    Parameters
    ----------
    network : str, optional
        A shipped network with a ``bridge_deck`` exposure section (default the expressway).

    Returns
    -------
    float
        L [m] at the deck's highest road height plus ``wind.spectra.VEHICLE_REFERENCE_HEIGHT_M`` over the
        site's terrain (EN 1991-1-4 Annex B; the expressway: 224 m at 52 m over z0 = 0.3 m).
    """
    exposure = load_network_site(network).exposure
    deck = max(max(s.road_height_m, s.end_road_height_m or 0.0) for s in exposure.sections if s.kind == "bridge_deck")
    z0 = exposure.roughness_length_m
    return float(integral_length_scale_m(deck + VEHICLE_REFERENCE_HEIGHT_M, z0, minimum_height_m(z0)))


def admittance_table(cases=((20.0, 0.15), (24.0, 0.12), (27.7, 0.12)), n_vehicles=48, seeds=(1, 2)) -> list[str]:
    """How much the body's averaging of the gusts moves lane keeping (:func:`anchors.turbulence_lane_keeping`
    with each ``body_averaging``), per class at 80 km/h in the expressway deck's Kaimal length scale
    (:func:`deck_length_scale_m`).

    Parameters
    ----------
    cases : tuple of (float, float), optional
        (local mean [m/s], turbulence intensity [-]) pairs (default: a 20 m/s mean at Iu 0.15, 24 and the
        demonstration deck's 27.7 m/s at 0.12).
    n_vehicles : int, optional
        Vehicles per seed (default 48).
    seeds : tuple of int, optional
        Field seeds.

    Returns
    -------
    list of str
        Markdown lines: offset SD [m], protrusions, wheel lifts and incidents per vehicle-km with the model's
        sample points, with no averaging along the body ("centre") and with the height-wise admittance
        added (an offset SD of 0 with incidents: every vehicle lifted off before the counting began).
    """
    lines = [_row(("class", "mean [m/s]", "Iu", "vehicle-km per variant")
                  + tuple(f"{q}: {how}" for q in ("offset SD [m]", "protrusions / vkm", "wheel lifts / vkm",
                                                  "incidents / vkm") for how in A.BODY_AVERAGING)),
             _row(("---",) * (4 + 4 * len(A.BODY_AVERAGING)))]
    ell = deck_length_scale_m()
    for c in CLASSES:
        for mean, iu in cases:
            sd, prot, lift, inc = {}, {}, {}, {}
            for how in A.BODY_AVERAGING:
                rs = [A.turbulence_lane_keeping(c, 80.0, mean, iu, n_vehicles=n_vehicles, seed=s, length_scale_m=ell,
                                                body_averaging=how) for s in seeds]
                vkm = sum(r["vehicle_km"] for r in rs)
                sd[how] = f"{(sum(r['offset_sd_m'] ** 2 for r in rs) / len(rs)) ** 0.5:.3f}"
                prot[how] = f"{sum(r['protrusions_per_vkm'] * r['vehicle_km'] for r in rs) / vkm:.3f}"
                lift[how] = f"{sum(r['wheel_lifts_per_vkm'] * r['vehicle_km'] for r in rs) / vkm:.3f}"
                inc[how] = f"{sum(r['incidents_per_vkm'] * r['vehicle_km'] for r in rs) / vkm:.3f}"
            lines.append(_row((c, f"{mean:g}", f"{iu:.2f}", f"{vkm:.0f}")
                              + tuple(d[how] for d in (sd, prot, lift, inc) for how in A.BODY_AVERAGING)))
    return lines


TABLES = {"standalone": standalone_table, "turbulence": turbulence_table, "thresholds": thresholds_table,
          "sensitivity": lambda: thresholds_table(tuple(_variants())), "tunay": tunay_table,
          "stability": stability_table, "admittance": admittance_table}


def main(argv=None) -> int:
    """Print the named tables (default: every one) as Markdown.

    Parameters
    ----------
    argv : list of str, optional
        Table names (:data:`TABLES`).

    Returns
    -------
    int
        0.
    """
    names = (sys.argv[1:] if argv is None else argv) or list(TABLES)
    for name in names:
        print(f"\n### {name}\n")
        print("\n".join(TABLES[name]()), flush=True)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
