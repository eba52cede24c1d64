"""A self-contained ``report.html`` for road operators: text, tables and plots (PNG inlined as base64).

The report is one file with no external resources, so it can be mailed or archived as is. Each study adds
what was simulated, the assumptions, the results with their uncertainty and the caveats; every report
carries the standing caveats (fast-mode conflicts are upper bounds; classes other than the seed paper's car
are extrapolated). A demonstration report is labelled as such at the top.
"""
from __future__ import annotations

import base64
import contextlib
import datetime as _dt
import html
import io
import re
from pathlib import Path

import pandas as pd

from .. import __version__

#: the caveats every report carries
STANDING_CAVEATS = (
    "Conflicts from the coupling's fast mode are unmitigated upper bounds: no neighbouring vehicle reacts to a "
    "protruding one. The interactive mode lets SUMO's neighbours react.",
    "Only the seed paper's compact car is calibrated against published results (Maruyama & Yamazaki 2006); "
    "vans, lorries and buses are extrapolated from literature coefficients (docs/references.md): treat their "
    "numbers as indicative.",
    "Thresholds and risk curves refer to the site anemometer's readings (10-minute mean, or 3-s gust where "
    "stated), not to the wind the vehicles meet; the two differ by the site's exposure.",
    "Rates of rare events come with exact Poisson (Garwood) 95 % intervals; a count of zero still has an upper "
    "bound above zero.",
)

_CSS = """body{font-family:system-ui,sans-serif;max-width:62rem;margin:2rem auto;padding:0 1rem;color:#222}
h1{font-size:1.6rem}h2{font-size:1.25rem;border-bottom:1px solid #ccc;margin-top:2rem}h3{font-size:1.05rem}
.scroll{overflow-x:auto;max-width:100%;margin:.5rem 0}
table{border-collapse:collapse;font-size:.85rem}td,th{border:1px solid #ccc;padding:.2rem .45rem;
text-align:right;white-space:nowrap}th{background:#f2f2f2;white-space:normal;min-width:4rem}
td:first-child,th:first-child{text-align:left}td.wrap{white-space:normal;min-width:9rem;text-align:left}
p.caption{font-size:.85rem;color:#444;margin:.8rem 0 .2rem}
.banner{background:#fff3cd;border:1px solid #e0c060;padding:.6rem 1rem;font-weight:600}
.front{border:2px solid #345;border-radius:6px;padding:.2rem 1.2rem 1rem;margin:1rem 0;background:#f8fafc}
.bad{color:#b00020;font-weight:600}p.bad{border-left:4px solid #b00020;padding-left:.6rem}
figure{margin:1rem 0}figcaption{font-size:.85rem;color:#444}img{max-width:100%}.small{font-size:.85rem;color:#555}"""

#: the text of a cell that the report shows in red: an answer the runs do not bracket
_RED_CELL = re.compile(r"^(not bracketed|below \d)")
#: units of column names by their endings (the tidy CSV names stay as they are; the report shows the units)
_UNITS = (("_vehicle_hours_per_year", "veh-h/year"), ("_vehicle_hours", "veh-h/year"), ("_hours_per_year", "h/year"),
          ("_per_mvkm", "per million veh-km"), ("_per_passage", "per passage"), ("_per_h_per_km", "per h per km"),
          ("_per_year", "per year"), ("_per_h", "per h"), ("vehicle_km", "veh-km"), ("_mps", "m/s"),
          ("_kmh", "km/h"), ("_deg", "deg"), ("_pct", "%"), ("_km", "km"), ("_m", "m"), ("_s", "s"), ("_h", "h"))


def _number(v: float) -> str:
    """A float for a table: 3 significant digits, thousands separated from 1000 on."""
    return f"{v:,.0f}" if abs(v) >= 999.5 else f"{v:.3g}"


def column_label(name: str, currency: str = "EUR") -> str:
    """A table header with its unit, from a tidy column name: ``reading_central_mps`` -> ``reading central
    [m/s]``, ``cost_per_year_hi`` -> ``cost, 95 % high [EUR/year]``.

    Parameters
    ----------
    name : str
        The column name.
    currency : str
        The currency of cost columns.

    Returns
    -------
    str
    """
    base, bound = name, ""
    for suffix, text in (("_lo", ", 95 % low"), ("_hi", ", 95 % high")):
        if base.endswith(suffix):
            base, bound = base[: -len(suffix)], text
    unit = ""
    if base == "vehicle_km":
        base, unit = "exposure", "veh-km"
    elif base.startswith("capital_per_"):
        base, unit = base.removesuffix("_per_h"), f"{currency} per (event/h)"
    elif "cost" in base:
        unit = f"{currency}/year" if base.endswith("_per_year") or base.startswith("annual") else currency
        base = base.removesuffix("_per_year")
    else:
        for suffix, text in _UNITS:
            if base.endswith(suffix):
                unit = text
                base = base[: -len(suffix)] if not base == suffix.lstrip("_") else base
                break
    words = base.replace("_", " ").strip()
    return f"{words}{bound} [{unit}]" if unit else f"{words}{bound}"


def pyplot():
    """``matplotlib.pyplot`` on the non-interactive Agg backend, for the studies' plots.

    Returns
    -------
    module
        ``matplotlib.pyplot``.
    """
    import matplotlib  # heavy: loaded when a study first plots, not when it is imported

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_png(fig, dpi: int = 110) -> bytes:
    """A matplotlib figure as PNG bytes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    dpi : int
        Resolution [dots per inch].

    Returns
    -------
    bytes
    """
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return buf.getvalue()


class Report:
    """Collects sections and writes one self-contained HTML file.

    Parameters
    ----------
    title : str
        The report's title.
    demonstration : bool
        Label the report "demonstration, not for decisions" at the top.
    subtitle : str
        A line under the title.
    currency : str
        The currency named in the headers of cost columns (the cost data's: :class:`.evaluate.UnitCosts`).
    """

    def __init__(self, title: str, *, demonstration: bool = False, subtitle: str = "", currency: str = "EUR"):
        self.title = title
        self.demonstration = demonstration
        self.subtitle = subtitle
        self.currency = currency
        self.parts: list[str] = []
        self.front_parts: list[str] = []
        self.caveats: list[str] = []
        self._target = self.parts

    @contextlib.contextmanager
    def at_front(self):
        """Within this block, what is added goes to the front box, shown first under the title (an executive
        summary written after the studies that fill it).

        Yields
        ------
        Report
            This report.
        """
        previous, self._target = self._target, self.front_parts
        try:
            yield self
        finally:
            self._target = previous

    def alert(self, text: str) -> "Report":
        """Add a paragraph in red: something the reader must not miss (an answer the runs do not bracket).

        Parameters
        ----------
        text : str
            Plain text (escaped).

        Returns
        -------
        Report
            This report.
        """
        self._target.append(f'<p class="bad">{html.escape(text)}</p>')
        return self

    def heading(self, text: str) -> "Report":
        """Add a section heading.

        Parameters
        ----------
        text : str
            The heading.

        Returns
        -------
        Report
            This report.
        """
        self._target.append(f"<h2>{html.escape(text)}</h2>")
        return self

    def subheading(self, text: str) -> "Report":
        """Add a heading one level below :meth:`heading`.

        Parameters
        ----------
        text : str
            The heading.

        Returns
        -------
        Report
            This report.
        """
        self._target.append(f"<h3>{html.escape(text)}</h3>")
        return self

    def paragraph(self, text: str) -> "Report":
        """Add a paragraph.

        Parameters
        ----------
        text : str
            Plain text (escaped).

        Returns
        -------
        Report
            This report.
        """
        self._target.append(f"<p>{html.escape(text)}</p>")
        return self

    def bullets(self, items) -> "Report":
        """Add a bulleted list.

        Parameters
        ----------
        items : iterable
            The items (each as ``str``, escaped).

        Returns
        -------
        Report
            This report.
        """
        self._target.append("<ul>" + "".join(f"<li>{html.escape(str(i))}</li>" for i in items) + "</ul>")
        return self

    def table(self, frame: pd.DataFrame, caption: str = "", *, float_format: str | None = None,
              max_rows: int = 60, labels: dict | None = None, red=None) -> "Report":
        """Add a table (NaN as a dash, inf as infinity) that scrolls inside its box when it is wide.

        Headers carry their units (:func:`column_label`, or ``labels``); a cell whose text begins with
        "not bracketed" is shown in red.

        Parameters
        ----------
        frame : DataFrame
            The table.
        caption : str
            Its caption: what to look at.
        float_format : str, optional
            Format of floats (default: 3 significant digits, thousands separated from 1000 on).
        max_rows : int
            Rows shown; the rest are counted below (they are in the CSV table).
        labels : dict, optional
            Column name -> header (default: :func:`column_label` with the report's currency).
        red : DataFrame of bool, optional
            Cells shown in red (aligned with ``frame``).

        Returns
        -------
        Report
            This report.
        """
        shown = frame.head(max_rows)
        labels = labels or {}
        head = "".join(f"<th>{html.escape(labels.get(c, column_label(str(c), self.currency)))}</th>"
                       for c in shown.columns)
        mask = red.reindex_like(shown).fillna(False) if red is not None else None
        rows = []
        for i, (_, r) in enumerate(shown.iterrows()):
            cells = []
            for j, v in enumerate(r):
                if isinstance(v, float):
                    text = "&ndash;" if pd.isna(v) else ("&infin;" if v == float("inf") else
                                                          (float_format.format(v) if float_format else _number(v)))
                else:
                    text = html.escape(str(v))
                bad = bool(mask.iat[i, j]) if mask is not None else False
                bad = bad or (isinstance(v, str) and bool(_RED_CELL.match(v)))
                css = " ".join(c for c, on in (("bad", bad), ("wrap", isinstance(v, str) and len(v) > 28)) if on)
                cells.append(f'<td class="{css}">{text}</td>' if css else f"<td>{text}</td>")
            rows.append("<tr>" + "".join(cells) + "</tr>")
        more = (f'<p class="small">{len(frame) - max_rows} more rows in the CSV table.</p>'
                if len(frame) > max_rows else "")
        cap = f'<p class="caption">{html.escape(caption)}</p>' if caption else ""
        self._target.append(f'{cap}<div class="scroll"><table><tr>{head}</tr>{"".join(rows)}</table></div>{more}')
        return self

    def figure(self, fig_or_png, caption: str = "", *, path=None) -> "Report":
        """Add a figure, inlined as PNG (rendered once; also written to ``path`` if given).

        Parameters
        ----------
        fig_or_png : matplotlib.figure.Figure or bytes
            A figure, or PNG bytes.
        caption : str
            Its caption: what to look at.
        path : str or Path, optional
            Also write the PNG there.

        Returns
        -------
        Report
            This report.
        """
        png = fig_or_png if isinstance(fig_or_png, bytes) else figure_png(fig_or_png)
        if path is not None:
            Path(path).write_bytes(png)
        data = base64.b64encode(png).decode("ascii")
        self._target.append(f'<figure><img alt="{html.escape(caption)}" src="data:image/png;base64,{data}">'
                          f"<figcaption>{html.escape(caption)}</figcaption></figure>")
        return self

    def caveat(self, text: str) -> "Report":
        """Add a caveat to the report's caveats section (before the standing ones).

        Parameters
        ----------
        text : str
            The caveat.

        Returns
        -------
        Report
            This report.
        """
        self.caveats.append(text)
        return self

    def html(self) -> str:
        """The report as one self-contained HTML document."""
        banner = ('<p class="banner">Demonstration, not for decisions: a small, fast version of the study on a '
                  "synthetic site climate.</p>") if self.demonstration else ""
        caveats = "".join(f"<li>{html.escape(c)}</li>" for c in (*self.caveats, *STANDING_CAVEATS))
        stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
        sub = f"<p>{html.escape(self.subtitle)}</p>" if self.subtitle else ""
        front = f'<div class="front">{"".join(self.front_parts)}</div>' if self.front_parts else ""
        return (f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(self.title)}'
                f"</title><style>{_CSS}</style></head><body><h1>{html.escape(self.title)}</h1>{banner}{sub}"
                f"{front}{''.join(self.parts)}<h2>Caveats</h2><ul>{caveats}</ul>"
                f'<p class="small">crosswind-traci {__version__}, written {stamp}.</p></body></html>')

    def write(self, path: str | Path) -> Path:
        """Write the HTML to ``path`` (its folder is created).

        Parameters
        ----------
        path : str or Path
            The file.

        Returns
        -------
        Path
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.html(), encoding="utf-8")
        return path
