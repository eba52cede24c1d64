"""One style per plotted series, so that no legend is ambiguous, and the same class in the same style in
every plot of a report.

A style is a colour, a marker and a line style. Vehicle classes get fixed styles (:func:`class_style`:
the shipped classes by name, others by their order); a second dimension of a plot (wind angle, direction,
speed limit, layout) changes the line style and marker (:func:`series_styles`), and any list of series
gets distinct (colour, marker, line style) triples (:func:`distinct_styles`) even beyond ten colours.
"""
from __future__ import annotations

#: the colours (matplotlib's tab10, colour-blind-safe order), markers and line styles used
COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray",
           "tab:olive", "tab:cyan")
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")
LINESTYLES = ("-", "--", "-.", ":")

#: fixed styles of the shipped vehicle classes (colour, marker)
CLASS_STYLES = {"compact_car": ("tab:blue", "o"), "light_van": ("tab:orange", "s"),
                "box_truck_empty": ("tab:red", "^"), "box_truck_laden": ("tab:purple", "D"),
                "coach": ("tab:green", "v")}


def distinct_styles(n: int) -> list[dict]:
    """``n`` styles that differ pairwise in colour, marker or line style.

    Parameters
    ----------
    n : int
        The number of series.

    Returns
    -------
    list of dict
        ``color``, ``marker``, ``linestyle`` (matplotlib keywords); distinct for n <= 320.

    Notes
    -----
    Series i gets colour i mod 10, marker (i + i // 10) mod 8 and line style (i // 80) mod 4: within a block
    of 80 two series with the same colour differ by 10 k (k = 1..7) and so by 11 k mod 8 != 0 in marker.
    """
    return [{"color": COLOURS[i % 10], "marker": MARKERS[(i + i // 10) % 8], "linestyle": LINESTYLES[(i // 80) % 4]}
            for i in range(int(n))]


def class_style(vehicle_class: str, order=()) -> dict:
    """The fixed style of a vehicle class (solid line).

    Parameters
    ----------
    vehicle_class : str
        The class.
    order : sequence of str
        The classes of the plot: an unshipped class takes a style by its position among the unshipped ones.

    Returns
    -------
    dict
        ``color``, ``marker``, ``linestyle``.
    """
    if vehicle_class in CLASS_STYLES:
        colour, marker = CLASS_STYLES[vehicle_class]
        return {"color": colour, "marker": marker, "linestyle": "-"}
    others = [c for c in order if c not in CLASS_STYLES] or [vehicle_class]
    i = others.index(vehicle_class) if vehicle_class in others else 0
    spare = [c for c in COLOURS if c not in {s[0] for s in CLASS_STYLES.values()}]
    return {"color": spare[i % len(spare)], "marker": MARKERS[(i + 5) % len(MARKERS)], "linestyle": "-"}


def series_styles(classes, variants) -> dict:
    """Styles of (class, variant) series: the class sets the colour, the variant the line style and the
    marker's fill, so every pair is distinct for up to 8 variants.

    Parameters
    ----------
    classes : sequence of str
        The vehicle classes.
    variants : sequence
        The second dimension's values (e.g. wind angles).

    Returns
    -------
    dict
        (class, variant) -> ``color``, ``marker``, ``linestyle``, ``markerfacecolor``.
    """
    classes, variants = list(classes), list(variants)
    out = {}
    for c in classes:
        base = class_style(c, classes)
        for j, v in enumerate(variants):
            out[(c, v)] = {**base, "linestyle": LINESTYLES[j % 4],
                           "markerfacecolor": base["color"] if (j // 4) % 2 == 0 else "white"}
    return out
