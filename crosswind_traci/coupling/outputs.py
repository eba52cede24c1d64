"""What a run writes into its output folder DIR.

- ``events.parquet``: one row per event (:data:`~crosswind_traci.coupling.events.EVENT_COLUMNS`);
- ``exposure.parquet``: vehicle-km and passages by class, zone, direction, feature kind and wind bin;
- ``run.json``: every input (with its digest), seeds, SUMO options, package versions, timings, counts,
  ``complete`` and, when false, the ``reason``;
- ``conflicts.xml``: an SSM-like XML log of the conflicts (SUMO's SSM device ignores lateral conflicts
  with neighbouring lanes' traffic: this log fills that gap; naming ``device.ssm.*`` -> ``crosswind.*``).

In fast mode no SUMO neighbour reacts to a protruding vehicle, so every conflict is an *unmitigated upper
bound*: the events table says so per row (``unmitigated_upper_bound``) and in its file metadata, the XML
log in its root element, and run.json in ``notes``.

The four files are one set (:mod:`~crosswind_traci.coupling.output_set`): written under temporary names and
renamed into place together, run.json last.
"""
from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .events import EVENT_COLUMNS
from .output_set import OutputSet, package_versions, run_json_text

__all__ = ["COUNTED_EVENT_TYPES", "EXPOSURE_COLUMNS", "event_counts", "events_frame", "exposure_frame", "mode_note",
           "package_versions", "write_conflicts_xml", "write_outputs", "write_parquet", "write_run_json"]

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
    tmp = Path(str(path) + ".tmp")
    _write_parquet(df, tmp, metadata)
    os.replace(tmp, path)


def _write_parquet(df: pd.DataFrame, path: Path, metadata: dict[str, str]) -> None:
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta.update({f"crosswind.{k}".encode(): str(v).encode() for k, v in metadata.items()})
    pq.write_table(table.replace_schema_metadata(meta), path)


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
    tmp = Path(str(path) + ".tmp")
    _write_conflicts_xml(events, tmp, mode, run_id)
    os.replace(tmp, path)


def _write_conflicts_xml(events: pd.DataFrame, path: Path, mode: str, run_id: str) -> None:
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
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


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


def write_run_json(path: Path, info: dict) -> None:
    """Write a run's record as JSON, atomically (numpy numbers and paths converted).

    Parameters
    ----------
    path : Path
        The file.
    info : dict
        The record.
    """
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(run_json_text(info), encoding="utf-8")
    os.replace(tmp, path)


#: the event types counted in run.json (``counts.events_<type>``), the printed summary and ``RunResult.info``
COUNTED_EVENT_TYPES = ("protrusion", "conflict", "lift_off", "lift_off_warning", "sideslip")


def event_counts(events: pd.DataFrame) -> dict[str, int]:
    """The number of events of each counted type.

    Parameters
    ----------
    events : pandas.DataFrame
        The run's events (:func:`events_frame`).

    Returns
    -------
    dict
        ``events_<type>`` -> count, for each of :data:`COUNTED_EVENT_TYPES`.
    """
    return {f"events_{k}": int((events["event_type"] == k).sum()) for k in COUNTED_EVENT_TYPES}


def write_outputs(out_dir: Path, *, run_id: str, mode: str, event_rows, exposure_rows, info: dict,
                  output_set: OutputSet | None = None) -> dict:
    """Write the four outputs as one set (:class:`~crosswind_traci.coupling.output_set.OutputSet`): each
    under a temporary name, then renamed into place, run.json last.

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
        The run's record; its ``notes`` and its ``counts`` (the event counts :func:`event_counts`) are
        updated in place, so that the caller's record says what run.json says.
    output_set : OutputSet, optional
        The run's output set (started by the run); default: a new one for ``out_dir``.

    Returns
    -------
    dict
        The paths of ``events``, ``exposure``, ``conflicts`` and ``run``.

    Raises
    ------
    StorageError
        A file could not be written (run.json then says ``complete = false`` with the reason).
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    ev = events_frame(event_rows)
    ex = exposure_frame(exposure_rows, run_id)
    meta = {"mode": mode, "note": mode_note(mode), "run_id": run_id}
    notes = info.setdefault("notes", [])
    if mode_note(mode) not in notes:
        notes.append(mode_note(mode))
    info["counts"] = {**info.get("counts", {}), **event_counts(ev)}
    writers = {"events.parquet": lambda p: _write_parquet(ev, p, meta),
               "exposure.parquet": lambda p: _write_parquet(ex, p, meta),
               "conflicts.xml": lambda p: _write_conflicts_xml(ev, p, mode, run_id)}
    written = (output_set or OutputSet(out_dir)).commit(writers, info)
    return {"events": written["events.parquet"], "exposure": written["exposure.parquet"],
            "conflicts": written["conflicts.xml"], "run": written["run.json"]}
