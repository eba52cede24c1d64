"""The warm state of a run: the network full of traffic after the warm-up, built once and cached.

Every run starts from a SUMO state saved after ``demand.warmup_s`` of plain SUMO (``simulation.saveState``),
so the warm-up is never counted as exposure and is not simulated again for runs that share it: the state is
cached per network + demand + seed + SUMO options (:func:`warm_state_key`) in :func:`warm_state_cache_dir`;
``--load-state`` / ``--save-state`` name one explicitly.

The state is saved through a FIFO that a child process copies into the cache (:func:`make_warm_state`): SUMO
cannot catch an error of its own write (a full disk aborts libsumo), the copy can, so a full disk is a
:class:`~crosswind_traci.errors.StorageError` that names the folder and leaves no partial file.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import uuid
from pathlib import Path

from ..errors import ConfigError, StorageError
from ._traci_calls import sumo_binary, sumo_module
from .provenance import file_digest
from .scenario import Scenario, xml_root


def warm_state_key(scenario: Scenario) -> str:
    """Hash of what the warm state depends on: network and demand files, seed, warm-up, SUMO options.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.

    Returns
    -------
    str
        24 hex digits.
    """
    h = hashlib.blake2b(digest_size=12)
    for p in (scenario.net_file, *scenario.route_files, *scenario.additional_files):
        h.update(str(p).encode())
        h.update(file_digest(p).encode())   # by content, as run.json records the inputs
    h.update(json.dumps([scenario.seed, scenario.begin_s, scenario.warmup_s, scenario.sumo_option_dict()],
                        sort_keys=True, default=str).encode())
    return h.hexdigest()


def warm_state_cache_dir() -> Path:
    """The cache folder of warm states: ``$CROSSWIND_CACHE_DIR/warm_states`` (default: under
    ``$XDG_CACHE_HOME`` or ``~/.cache``, ``crosswind_traci``)."""
    base = os.environ.get("CROSSWIND_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "crosswind_traci")
    return Path(base) / "warm_states"


#: the child process that copies SUMO's state from a FIFO into the cache: it keeps reading to the end whatever
#: happens to its writes, so that SUMO never meets a write error (which aborts libsumo: std::ios_failure)
_SINK = """
import os, sys
src, dst = sys.argv[1], sys.argv[2]
err = None
with open(src, "rb") as r:
    try:
        w = open(dst, "wb")
    except OSError as e:
        err, w = e, None
    for chunk in iter(lambda: r.read(1 << 16), b""):
        if err is None:
            try:
                w.write(chunk)
            except OSError as e:
                err = e
    if w is not None:
        try:
            w.close()
        except OSError as e:
            err = err or e
if err is not None:
    try:
        os.unlink(dst)
    except OSError:
        pass
    sys.stderr.write(err.strerror or str(err))
    sys.exit(3)
"""


def _save_state(t, path: Path) -> None:
    """``t.simulation.saveState`` into ``path`` through a FIFO that a child process copies into the file:
    a full disk or a read-only folder is an error here, never an abort of SUMO (libsumo cannot catch its own
    write error). The file is whole or absent."""
    try:
        fifo_dir = Path(tempfile.mkdtemp(prefix="crosswind-state-"))
    except OSError:  # no room for a folder in the temporary folder: the FIFO (an inode, no data) goes here
        fifo_dir = Path(tempfile.mkdtemp(prefix=".crosswind-state-", dir=path.parent))
    fifo = fifo_dir / "state.xml.gz"  # the suffix tells SUMO to compress, as for the file itself
    os.mkfifo(fifo)
    sink = subprocess.Popen([sys.executable, "-c", _SINK, str(fifo), str(path)], stderr=subprocess.PIPE,
                            stdin=subprocess.DEVNULL)
    try:
        t.simulation.saveState(str(fifo))
    finally:
        try:  # a sink still waiting for a writer (SUMO failed before it opened the FIFO) sees the end now
            os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        except OSError:
            pass
        try:
            _, err = sink.communicate(timeout=120)
        except subprocess.TimeoutExpired:
            sink.kill()
            _, err = sink.communicate()
        shutil.rmtree(fifo_dir, ignore_errors=True)
    if sink.returncode != 0:
        path.unlink(missing_ok=True)
        raise StorageError(path.parent, "the warm state", err.decode(errors="replace").strip()
                           or f"copy exited with status {sink.returncode}")


def make_warm_state(scenario: Scenario, path: Path, backend: str = "libsumo") -> float:
    """Run plain SUMO for the warm-up and save its state.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario (its ``begin_s`` and ``warmup_s``).
    path : Path
        The state file (written whole under a per-process name, then renamed: concurrent runs may build the
        same one; no partial file stays behind).
    backend : {"libsumo", "traci"}
        The SUMO backend.

    Returns
    -------
    float
        The state's time [s].

    Raises
    ------
    StorageError
        The cache folder cannot take the state (a full disk, a read-only folder); the message names it.
    """
    t = sumo_module(backend)
    warm_end = scenario.begin_s + scenario.warmup_s
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise StorageError(path.parent, "the warm state", exc.strerror or str(exc)) from None
    # a per-process name: concurrent runs sharing a warm-state key must not write the same file
    tmp = path.with_name(f"{path.name}.{os.getpid()}.{uuid.uuid4().hex[:6]}.part.xml.gz")
    t.start(scenario.sumo_args(binary=sumo_binary(backend), end_s=warm_end + 1.0))
    try:
        while t.simulation.getTime() < warm_end - 1e-9:
            t.simulationStep()
        _save_state(t, tmp)
        now = float(t.simulation.getTime())
    except BaseException:  # an error or an interrupt (RunInterrupted): no partial file stays in the cache
        tmp.unlink(missing_ok=True)
        raise
    finally:
        t.close()
    try:
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise StorageError(path.parent, "the warm state", exc.strerror or str(exc)) from None
    return now


def check_state_file(path) -> Path:
    """A ``--load-state`` file: an existing SUMO state (XML, gzip-compressed or not, with a ``<snapshot>``
    root), checked before SUMO starts.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    Path

    Raises
    ------
    ConfigError
        Naming ``--load-state``: the file does not exist or is not a SUMO state.
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError("--load-state", str(path), "an existing SUMO state file")
    try:
        root = xml_root(path)
    except ValueError as exc:
        raise ConfigError("--load-state", str(path), f"a SUMO state file (saveState / --save-state; {exc})") from None
    if root != "snapshot":
        raise ConfigError("--load-state", str(path), f"a SUMO state file, XML with a <snapshot> root (its root is "
                          f"<{root}>)")
    return path


def _copy_atomic(source: Path, target: Path) -> None:
    """``source`` copied to ``target`` through a temporary file and a rename (``--save-state``)."""
    tmp = target.with_name(f".{target.name}.{os.getpid()}.{uuid.uuid4().hex[:6]}.part")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(source, tmp)
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise StorageError(target.parent, f"the warm state copy {target.name}", exc.strerror or str(exc)) from None


def resolve_warm_state(scenario: Scenario, load_state: Path | None, save_state: Path | None,
                       backend: str) -> tuple[Path | None, str]:
    """The state file a run starts from.

    Parameters
    ----------
    scenario : Scenario
        The run's scenario.
    load_state : Path, optional
        A state to start from instead of the cache (``--load-state``; :func:`check_state_file`).
    save_state : Path, optional
        Where to copy the warm state as well (``--save-state``).
    backend : {"libsumo", "traci"}
        The SUMO backend (to build a missing state).

    Returns
    -------
    tuple
        (state file or None without a warm-up, origin: ``none``, ``given``, ``cache`` or ``built``).

    Raises
    ------
    StorageError
        The cache or the ``--save-state`` folder cannot take the state.
    """
    if load_state is not None:
        return check_state_file(load_state), "given"
    if scenario.warmup_s <= 0:
        return None, "none"
    cached = warm_state_cache_dir() / f"{warm_state_key(scenario)}.xml.gz"
    origin = "cache"
    if not cached.is_file():
        make_warm_state(scenario, cached, backend)
        origin = "built"
    if save_state is not None:
        _copy_atomic(cached, Path(save_state))
    return cached, origin
