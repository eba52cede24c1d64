"""What a run writes into its output folder DIR.

- ``events.parquet``: one row per event (:data:`~crosswind_traci.coupling.events.EVENT_COLUMNS`);
- ``exposure.parquet``: vehicle-km and passages by class, zone, direction, feature kind and wind bin;
- ``run.json``: every input, seeds, SUMO options, package versions, timings, ``complete``;
- ``conflicts.xml``: an SSM-like XML log of the conflicts (SUMO's SSM device ignores lateral conflicts
  with neighbouring lanes' traffic: this log fills that gap; naming ``device.ssm.*`` -> ``crosswind.*``).

In fast mode no SUMO neighbour reacts to a protruding vehicle, so every conflict is an *unmitigated upper
bound*: the events table says so per row (``unmitigated_upper_bound``) and in its file metadata, the XML
log in its root element, and run.json in ``notes``.
"""
from __future__ import annotations

import json
import math
import os
import xml.etree.ElementTree as ET
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .events import EVENT_COLUMNS, EVENT_TYPES

EXPOSURE_COLUMNS = ("run_id", "vehicle_class", "zone", "direction", "feature_kind", "local_mean_bin_mps",
                    "anemometer_mean_mps", "vehicle_km", "passages")

FAST_MODE_NOTE = ("mode 'fast': no SUMO neighbour reacts to a protruding vehicle (its lateral offset is "
                  "invisible to SUMO's lane-change and car-following models), so every conflict is an "
                  "unmitigated upper bound")
INTERACTIVE_NOTE = ("mode 'interactive': SUMO's sublane model sees each offset and neighbours react; "
                    "conflicts are mitigated by SUMO's models")


def mode_note(mode: str) -> str:
    """What a mode's conflicts mean, in words (the outputs' note).

    Parameters
    ----------
    mode : {"fast", "interactive"}
        The coupling mode.

    Returns
    -------
    str
    """
    return FAST_MODE_NOTE if mode == "fast" else INTERACTIVE_NOTE


_STR_COLS = {"run_id", "vehicle_id", "vehicle_class", "event_type", "direction", "zone", "feature_kind", "side",
             "beyond", "other_vehicle", "conflict_kind", "mode"}


def events_frame(rows: list[dict]) -> pd.DataFrame:
    """The events as a DataFrame with the fixed columns and dtypes (also when empty).

    Parameters
    ----------
    rows : list of dict
        Event rows (``EventTracker.rows``).

    Returns
    -------
    pandas.DataFrame
        Columns :data:`~crosswind_traci.coupling.events.EVENT_COLUMNS`, sorted by start time, vehicle, type
        and side.
    """
    df = pd.DataFrame(list(rows), columns=list(EVENT_COLUMNS))
    for c in EVENT_COLUMNS:
        if c in _STR_COLS:
            df[c] = df[c].astype("string")
        elif c == "unmitigated_upper_bound":
            df[c] = df[c].fillna(False).astype(bool)
        else:
            df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
    return df.sort_values(["start_time_s", "vehicle_id", "event_type", "side"], kind="stable",
                          na_position="first").reset_index(drop=True)


def exposure_frame(rows: list[dict], run_id: str) -> pd.DataFrame:
    """The exposure rows as a DataFrame with the fixed columns and dtypes.

    Parameters
    ----------
    rows : list of dict
        Exposure rows (``CrosswindCoupling.exposure_rows``).
    run_id : str
        The run's id, added to every row.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`EXPOSURE_COLUMNS`.
    """
    df = pd.DataFrame([{**r, "run_id": run_id} for r in rows], columns=list(EXPOSURE_COLUMNS))
    for c in ("run_id", "vehicle_class", "zone", "direction", "feature_kind"):
        df[c] = df[c].astype("string")
    for c in ("local_mean_bin_mps", "anemometer_mean_mps", "vehicle_km"):
        df[c] = pd.to_numeric(df[c], errors="coerce").astype(float)
    df["passages"] = pd.to_numeric(df["passages"], errors="coerce").fillna(0).astype("int64")
    return df


def write_parquet(df: pd.DataFrame, path: Path, metadata: dict[str, str]) -> None:
    """Write a table to Parquet atomically, with ``crosswind.*`` keys in its file metadata.

    Parameters
    ----------
    df : pandas.DataFrame
        The table.
    path : Path
        The file.
    metadata : dict
        Key -> value, stored as ``crosswind.<key>``.
    """
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta.update({f"crosswind.{k}".encode(): str(v).encode() for k, v in metadata.items()})
    tmp = Path(str(path) + ".tmp")
    pq.write_table(table.replace_schema_metadata(meta), tmp)
    os.replace(tmp, path)


def write_conflicts_xml(events: pd.DataFrame, path: Path, mode: str, run_id: str) -> None:
    """An SSM-like log (SUMO's ``<SSMLog><conflict ...>`` shape) of the conflict events, written atomically.

    Parameters
    ----------
    events : pandas.DataFrame
        The run's events (:func:`events_frame`).
    path : Path
        The XML file.
    mode : {"fast", "interactive"}
        The coupling mode (fast: every conflict an unmitigated upper bound).
    run_id : str
        The run's id.
    """
    root = ET.Element("SSMLog", {"generator": "crosswind_traci", "run": run_id, "mode": mode,
                                 "unmitigatedUpperBound": "true" if mode == "fast" else "false",
                                 "note": mode_note(mode)})
    conf = events[events["event_type"] == "conflict"] if len(events) else events
    for r in conf.itertuples(index=False):
        c = ET.SubElement(root, "conflict", {"begin": _f(r.start_time_s), "end": _f(r.end_time_s),
                                             "ego": str(r.vehicle_id), "foe": str(r.other_vehicle),
                                             "type": "crosswind.lateral"})
        ET.SubElement(c, "crosswind.egoClass", {"value": str(r.vehicle_class)})
        ET.SubElement(c, "crosswind.side", {"value": str(r.side), "direction": str(r.direction),
                                            "zone": str(r.zone), "featureKind": str(r.feature_kind)})
        ET.SubElement(c, "crosswind.minLateralGap", {"value": _f(r.min_lateral_gap_m)})
        ET.SubElement(c, "crosswind.lateralTTC", {"value": _f(r.lateral_ttc_s)})
        ET.SubElement(c, "crosswind.kind", {"value": str(r.conflict_kind)})
        ET.SubElement(c, "crosswind.peakExcursion", {"value": _f(r.peak_excursion_m),
                                                     "chainage": _f(r.chainage_m)})
        ET.SubElement(c, "crosswind.wind", {"localMean": _f(r.local_mean_mps), "localGust": _f(r.local_gust_mps)})
    ET.indent(root)
    tmp = Path(str(path) + ".tmp")
    ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    os.replace(tmp, path)


def _f(v) -> str:
    try:
        x = float(v)
    except (TypeError, ValueError):
        return ""
    if math.isinf(x):
        return "INF"
    if math.isnan(x):
        return ""
    return f"{x:.6g}"


def package_versions() -> dict[str, str]:
    """The installed versions of the package and of what its results depend on (for run.json)."""
    out = {}
    for name in ("crosswind-traci", "numpy", "scipy", "pandas", "numba", "pyarrow", "eclipse-sumo", "libsumo",
                 "sumolib", "traci"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def write_run_json(path: Path, info: dict) -> None:
    """Write a run's record as JSON, atomically (numpy numbers and paths converted).

    Parameters
    ----------
    path : Path
        The file.
    info : dict
        The record.
    """
    def default(o):
        if isinstance(o, (np.integer,)):
            return int(o)
        if isinstance(o, (np.floating,)):
            return float(o)
        if isinstance(o, Path):
            return str(o)
        return str(o)

    tmp = Path(str(path) + ".tmp")
    tmp.write_text(json.dumps(info, indent=2, sort_keys=False, default=default, allow_nan=True))
    os.replace(tmp, path)


def write_outputs(out_dir: Path, *, run_id: str, mode: str, event_rows, exposure_rows, info: dict) -> dict:
    """Write the four outputs (atomically, each file on its own).

    Parameters
    ----------
    out_dir : Path
        The output folder (created).
    run_id : str
        The run's id.
    mode : {"fast", "interactive"}
        The coupling mode.
    event_rows, exposure_rows : list of dict
        The run's event and exposure rows.
    info : dict
        The run's record; ``notes`` and the event counts are added.

    Returns
    -------
    dict
        The paths of ``events``, ``exposure``, ``conflicts`` and ``run``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ev = events_frame(event_rows)
    ex = exposure_frame(exposure_rows, run_id)
    meta = {"mode": mode, "note": mode_note(mode), "run_id": run_id}
    paths = {"events": out_dir / "events.parquet", "exposure": out_dir / "exposure.parquet",
             "conflicts": out_dir / "conflicts.xml", "run": out_dir / "run.json"}
    write_parquet(ev, paths["events"], meta)
    write_parquet(ex, paths["exposure"], meta)
    write_conflicts_xml(ev, paths["conflicts"], mode, run_id)
    info = dict(info)
    info.setdefault("notes", []).append(mode_note(mode))
    info["counts"] = {**info.get("counts", {}),
                      **{f"events_{k}": int((ev["event_type"] == k).sum()) for k in EVENT_TYPES}}
    write_run_json(paths["run"], info)
    return paths
