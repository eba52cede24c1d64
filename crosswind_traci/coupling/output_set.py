"""A run's output folder DIR and its outputs as one set: nothing lost, nothing mixed.

The set is ``events.parquet``, ``exposure.parquet``, ``conflicts.xml`` and ``run.json``; ``run.json``'s
``complete`` says whether the others are this run's whole set.

- :func:`prepare_out_dir`: ``--out`` is a folder this process can write to (not a file, not below one, not
  read-only), created if need be; one that holds another run's results is refused unless the caller says
  ``overwrite``.
- :meth:`OutputSet.start`, before the warm state and SUMO: ``run.json`` with ``"complete": false``, the
  run's parameters and the reason ``running`` replaces the previous set's, whose other files are then
  removed; a small reserve file is written next to it (see below).
- :meth:`OutputSet.commit` at the end: every file written under a temporary name, then renamed into place,
  ``run.json`` last (``complete`` true, or false with the reason: ``error``, ``interrupted``).
- :meth:`OutputSet.record_failure` when the files cannot be written: the temporary files are removed, the
  reserve is given back and ``run.json`` says ``complete = false`` with the reason; a
  :class:`~crosswind_traci.errors.StorageError` names the folder.

So at any moment DIR holds either the previous complete set untouched (the run stopped before it started)
or this run's set, partial and marked ``complete: false`` with its reason until the last rename. The reserve
(``.crosswind-run.reserve``, 256 kB) is there so that a full disk still leaves room for that reason; a run
killed by SIGKILL leaves it (and its ``running`` run.json), and the next run into DIR removes it.

This module imports neither pandas nor pyarrow: it runs before the warm state is built (coupling.run).
"""
from __future__ import annotations

import json
import os
import uuid
from importlib import metadata
from pathlib import Path

import numpy as np

from ..errors import ConfigError, StorageError

#: a run's output set, ``run.json`` last
OUTPUT_FILES = ("events.parquet", "exposure.parquet", "conflicts.xml", "run.json")
RESERVE_NAME = ".crosswind-run.reserve"
RESERVE_BYTES = 256 * 1024
#: the reason ``run.json`` gives while the run goes on (and keeps after a SIGKILL or a power loss)
RUNNING_REASON = ("running: the run has not ended (a run killed by SIGKILL or a power loss keeps this "
                  "reason: its outputs were never written)")


def package_versions() -> dict[str, str]:
    """The installed versions of the package and of what its results depend on (for run.json).

    Returns
    -------
    dict
        Distribution name -> version (``"not installed"`` when absent).
    """
    out = {}
    for name in ("crosswind-traci", "numpy", "scipy", "pandas", "numba", "pyarrow", "eclipse-sumo", "libsumo",
                 "sumolib", "traci"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def _default(o):
    if isinstance(o, np.integer):
        return int(o)
    if isinstance(o, np.floating):
        return float(o)
    return str(o)


def run_json_text(info: dict) -> str:
    """A run's record as JSON text (numpy numbers, paths and other objects converted).

    Parameters
    ----------
    info : dict
        The record.

    Returns
    -------
    str
    """
    return json.dumps(info, indent=2, sort_keys=False, default=_default, allow_nan=True)


def _first_existing(path: Path) -> Path:
    while not path.exists() and path != path.parent:
        path = path.parent
    return path


def prepare_out_dir(out_dir, *, overwrite: bool = False) -> Path:
    """Check a run's output folder and create it.

    Parameters
    ----------
    out_dir : str or Path
        ``--out``.
    overwrite : bool
        Replace another run's results in it (``--overwrite``).

    Returns
    -------
    Path
        The folder (it exists).

    Raises
    ------
    ConfigError
        ``--out`` is a file, lies below a file, cannot be created or written to, or holds another run's
        results (any of :data:`OUTPUT_FILES`) and ``overwrite`` is false.
    """
    path = Path(out_dir)
    if path.exists() and not path.is_dir():
        raise ConfigError("--out", str(path), "a folder (this is a file)")
    anchor = _first_existing(path.absolute())
    if not anchor.is_dir():
        raise ConfigError("--out", str(path), f"a folder path ({anchor} is a file)")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError("--out", str(path), f"a folder this process can create ({exc.strerror})") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise ConfigError("--out", str(path), "a folder this process can write to (it is read-only)")
    held = [name for name in OUTPUT_FILES if (path / name).exists()]
    if held and not overwrite:
        raise ConfigError("--out", str(path), f"a folder without another run's results (it holds {', '.join(held)}); "
                          "say --overwrite (run_scenario(..., overwrite=True)) to replace them, or choose another folder")
    return path


class OutputSet:
    """The output set of one run in its folder (module docstring).

    Parameters
    ----------
    out_dir : str or Path
        The run's folder (:func:`prepare_out_dir`).
    """

    def __init__(self, out_dir):
        self.out_dir = Path(out_dir)
        self._token = f"{os.getpid()}.{uuid.uuid4().hex[:8]}"
        self._temps: list[Path] = []

    @property
    def reserve(self) -> Path:
        """The reserve file that keeps room for the reason of a failed write."""
        return self.out_dir / RESERVE_NAME

    def _temp(self, name: str) -> Path:
        tmp = self.out_dir / f".{name}.{self._token}.tmp"
        self._temps.append(tmp)
        return tmp

    def _drop_temps(self) -> None:
        for tmp in self._temps:
            tmp.unlink(missing_ok=True)
        self._temps.clear()

    def _storage_error(self, exc: OSError, what: str) -> StorageError:
        return StorageError(self.out_dir, what, exc.strerror or str(exc))

    def start(self, info: dict) -> None:
        """Mark the folder as this run's: the reserve, then ``run.json`` (``complete`` false, reason
        ``running``) in place of the previous set's, whose other files and left-over temporary files go.

        Parameters
        ----------
        info : dict
            The run's record so far (its parameters); ``complete`` and ``reason`` are set in it.

        Raises
        ------
        StorageError
            The folder cannot take the reserve or run.json (the previous set is then untouched).
        """
        info["complete"] = False
        info["reason"] = RUNNING_REASON
        try:
            with open(self.reserve, "wb") as fh:
                fh.write(b"\0" * RESERVE_BYTES)
            tmp = self._temp("run.json")
            tmp.write_text(run_json_text(info), encoding="utf-8")
            os.replace(tmp, self.out_dir / "run.json")
        except OSError as exc:
            self._drop_temps()
            self.reserve.unlink(missing_ok=True)
            raise self._storage_error(exc, "the run's record (run.json)") from None
        self._temps.clear()
        for name in OUTPUT_FILES:
            if name != "run.json":
                (self.out_dir / name).unlink(missing_ok=True)
            for stale in self.out_dir.glob(f".{name}.*.tmp"):  # of a run killed while it wrote them
                stale.unlink(missing_ok=True)

    def commit(self, writers: dict, info: dict) -> dict:
        """Write the set: each file under a temporary name, then renamed into place, ``run.json`` last.

        Parameters
        ----------
        writers : dict
            File name (one of :data:`OUTPUT_FILES` but run.json) -> ``writer(path)`` that writes it.
        info : dict
            The run's record, written as run.json.

        Returns
        -------
        dict
            File name -> its path.

        Raises
        ------
        StorageError
            A file could not be written; run.json then says ``complete = false`` with the reason
            (:meth:`record_failure`).
        """
        paths = {name: self.out_dir / name for name in (*writers, "run.json")}
        try:
            temps = {}
            for name, write in writers.items():
                temps[name] = self._temp(name)
                write(temps[name])
            temps["run.json"] = self._temp("run.json")
            temps["run.json"].write_text(run_json_text(info), encoding="utf-8")
            for name in (*writers, "run.json"):  # run.json last: its "complete" covers the others
                os.replace(temps[name], paths[name])
        except OSError as exc:
            error = self._storage_error(exc, "the run's outputs")
            self.record_failure(info, f"outputs not written: {error}")
            raise error from None
        self._temps.clear()
        self.reserve.unlink(missing_ok=True)
        return paths

    def record_failure(self, info: dict, reason: str) -> None:
        """``run.json`` says ``complete = false`` and why; the temporary files and the reserve are removed
        first (room for run.json on a full disk). Best effort: if even that cannot be written, the run.json
        of :meth:`start` (reason ``running``) stays.

        Parameters
        ----------
        info : dict
            The run's record; ``complete``, ``reason`` set in it.
        reason : str
            Why the run's set is not complete.
        """
        self._drop_temps()
        self.reserve.unlink(missing_ok=True)
        info["complete"] = False
        info["reason"] = reason
        try:
            tmp = self._temp("run.json")
            tmp.write_text(run_json_text(info), encoding="utf-8")
            os.replace(tmp, self.out_dir / "run.json")
        except OSError:
            self._drop_temps()
        self._temps.clear()
