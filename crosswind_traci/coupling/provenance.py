"""What a run read, by content: the digest of every input file, recorded in ``run.json`` (``inputs``).

A run reads its scenario file, the network, the route files (a ``demand.vehicle_mix`` run: the mixed route
file written into the user's cache), the additional files, the site file, the warm state and the package's
parameter files (vehicle classes, tires, aerodynamic curves, drivers: ``crosswind_traci/data``, climate
records excepted, which no run reads). Each is recorded with its path and a BLAKE2b digest of its bytes, so
that a run folder says exactly which inputs made it even after a cache was cleared or a file was edited.
"""
from __future__ import annotations

import functools
import hashlib
from pathlib import Path

#: the package's parameter files (docs/data_files.md)
DATA_DIR = Path(__file__).resolve().parents[1] / "data"
#: parts of DATA_DIR that no run reads (the studies' climate records)
_NOT_READ_BY_RUNS = ("climate",)


@functools.lru_cache(maxsize=256)
def _digest(path: str, _mtime_ns: int, _size: int) -> str:
    h = hashlib.blake2b(digest_size=16)
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return "blake2b:" + h.hexdigest()


def file_digest(path) -> str:
    """The BLAKE2b digest (16 bytes) of a file's bytes, cached per path, modification time and size.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str
        ``"blake2b:"`` and 32 hex digits.
    """
    p = Path(path).resolve()
    st = p.stat()
    return _digest(str(p), st.st_mtime_ns, st.st_size)


def data_files_digest() -> dict:
    """One digest of the package's parameter files (each file's relative path and bytes, in sorted order).

    Returns
    -------
    dict
        ``folder``, ``files`` (how many) and ``blake2b``.
    """
    files = sorted(p for p in DATA_DIR.rglob("*") if p.is_file()
                   and p.relative_to(DATA_DIR).parts[0] not in _NOT_READ_BY_RUNS and "__pycache__" not in p.parts)
    h = hashlib.blake2b(digest_size=16)
    for p in files:
        h.update(p.relative_to(DATA_DIR).as_posix().encode() + b"\0")
        h.update(file_digest(p).encode() + b"\0")
    return {"folder": "crosswind_traci/data", "files": len(files), "blake2b": h.hexdigest()}


def input_digests(scenario, warm_state: Path | None = None) -> dict:
    """Path and digest of every file a run reads.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario after its perturbations (its route files are the mixed ones when it has a
        ``demand.vehicle_mix``).
    warm_state : Path, optional
        The SUMO state the run starts from.

    Returns
    -------
    dict
        ``scenario_file``, ``net_file``, ``site_file``, ``warm_state`` (each ``{"path", "blake2b"}`` or
        None), ``route_files`` and ``additional_files`` (lists of them), ``data_files``
        (:func:`data_files_digest`).
    """
    def one(p):
        return None if p is None else {"path": str(Path(p).resolve()), "blake2b": file_digest(p)}

    return {"scenario_file": one(scenario.file), "net_file": one(scenario.net_file),
            "route_files": [one(p) for p in scenario.route_files],
            "additional_files": [one(p) for p in scenario.additional_files],
            "site_file": one(scenario.site_file), "warm_state": one(warm_state),
            "data_files": data_files_digest()}
