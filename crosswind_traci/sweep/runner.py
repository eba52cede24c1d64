"""Executing one run: a supervised subprocess whose outputs appear atomically.

:func:`execute_run` is the single code path of every executor (the local pool and Dask workers): it writes
the run's scenario into a fresh temporary folder ``DIR/runs/.tmp-RUN-XXXX``, runs ``crosswind run`` there as
a subprocess (libsumo holds one simulation per process and is not thread-safe: SUMO issues #7694, #14176),
and, only when the run finished and its outputs are complete, renames the folder to ``DIR/runs/RUN``. A
rename within one filesystem is atomic, so a run folder either holds a complete run or does not exist.

Outcome states (as the state store records them):

- ``done``: exit status 0, the required outputs present, and ``run.json`` not marked incomplete;
- ``failed``: the run ended by itself with an error (exit status > 0, or outputs missing or incomplete).
  A seeded run fails the same way again, so it is recorded with its error and not retried;
- ``crashed``: killed by a signal (or ended by SIGINT / SIGTERM: exit status 130 / 143), timed out, or its
  worker was lost. Not the run's fault: retried.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path

#: outputs every `crosswind run` writes
REQUIRED_OUTPUTS = ("events.parquet", "exposure.parquet", "run.json")
SCENARIO_NAME = "sweep_scenario.toml"
LOG_NAME = "run.log"
#: the exit status of a `crosswind run` ended by a signal (128 + its number: coupling.interrupts)
INTERRUPTED_STATUS = {128 + signal.SIGINT: "SIGINT", 128 + signal.SIGTERM: "SIGTERM"}
#: numeric libraries one thread each: the sweep's parallelism is one run per core
SINGLE_THREAD_ENV = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                     "NUMBA_NUM_THREADS": "1"}


_LIVE: set = set()
_LIVE_LOCK = threading.Lock()


def kill_live_runs() -> None:
    """Kill every run this process is supervising (on Ctrl-C or an error in the coordinator)."""
    with _LIVE_LOCK:
        procs = list(_LIVE)
    for proc in procs:
        _kill_group(proc)


def _tail(path: Path, lines: int = 25) -> str:
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError:
        return ""
    return "\n".join(text.strip().splitlines()[-lines:])


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    proc.wait()


def _check_outputs(folder: Path) -> str | None:
    missing = [name for name in REQUIRED_OUTPUTS if not (folder / name).is_file()]
    if missing:
        return "run finished but did not write " + ", ".join(missing)
    try:
        meta = json.loads((folder / "run.json").read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return f"run.json unreadable: {exc}"
    # `crosswind run` writes run.json first with "complete": false (coupling/output_set.py) and last with
    # true; the stand-in writes true; a custom sweep.command that writes no such key is judged by its exit
    # status and outputs alone
    if meta.get("complete", True) is False:
        return "run.json marks the run incomplete"
    return None


def execute_run(task: dict) -> dict:
    """Run one sweep run in a subprocess and publish its outputs atomically.

    Parameters
    ----------
    task : dict
        ``run_id``, ``out_dir`` (the sweep's DIR, on a filesystem every worker shares), ``scenario_text``
        (the run's scenario TOML), ``command`` (argv prefix), ``options`` (extra argv), ``seed``,
        ``timeout_s``.

    Returns
    -------
    dict
        ``run_id``, ``state`` (done / failed / crashed), ``error`` (text or None), ``returncode``,
        ``seconds``, ``host``, ``pid`` (of the run's process).
    """
    runs_dir = Path(task["out_dir"]) / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    final = runs_dir / task["run_id"]
    result = {"run_id": task["run_id"], "state": "crashed", "error": None, "returncode": None,
              "seconds": 0.0, "host": os.uname().nodename, "pid": None}
    if final.is_dir():  # already published (a duplicate execution): never run or count it twice
        result.update(state="done", error=None)
        return result
    # DIR/runs/.tmp-RUN-XXXX/RUN/ is the run's --out: the coupling names the run after its folder, and the
    # rename of that folder to DIR/runs/RUN publishes it in one step
    tmp = runs_dir / f".tmp-{task['run_id']}-{uuid.uuid4().hex[:8]}"
    work = tmp / task["run_id"]
    work.mkdir(parents=True)
    scenario = work / SCENARIO_NAME
    scenario.write_text(task["scenario_text"], encoding="utf-8")
    argv = [*task["command"], str(scenario), "--out", str(work), "--seed", str(task["seed"]),
            *task.get("options", [])]
    start = time.perf_counter()
    returncode = _supervise(argv, work, tmp, float(task["timeout_s"]), result)
    result["seconds"] = time.perf_counter() - start
    result["returncode"] = returncode
    result.update(_outcome(returncode, work, task["timeout_s"]))
    _publish(result, work, final, Path(task["out_dir"]) / "failed" / task["run_id"])
    shutil.rmtree(tmp, ignore_errors=True)
    return result


def _supervise(argv: list, work: Path, tmp: Path, timeout_s: float, result: dict) -> int | None:
    """Run ``argv`` in ``work`` (its own process group, logged to run.log) until it ends or times out; the
    exit status, or None when it was killed for the timeout. The pid goes to ``result`` and ``tmp/pid``."""
    env = {**os.environ, **SINGLE_THREAD_ENV, "PYTHONUNBUFFERED": "1"}
    with open(work / LOG_NAME, "w", encoding="utf-8") as log:
        log.write("$ " + " ".join(argv) + "\n")
        log.flush()
        proc = subprocess.Popen([sys.executable, "-m", "crosswind_traci.sweep._launch", *argv], stdout=log,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, env=env, cwd=work,
                                start_new_session=True)
        with _LIVE_LOCK:
            _LIVE.add(proc)
        result["pid"] = proc.pid
        # written whole, then renamed: whoever sees tmp/pid (a supervisor, a test killing the run) reads a pid
        (tmp / "pid.part").write_text(str(proc.pid))
        os.replace(tmp / "pid.part", tmp / "pid")
        try:
            return proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            _kill_group(proc)
            return None
        except BaseException:
            _kill_group(proc)
            raise
        finally:
            with _LIVE_LOCK:
                _LIVE.discard(proc)


def _outcome(returncode: int | None, work: Path, timeout_s) -> dict:
    """The run's state and error from its exit status and outputs (module docstring)."""
    if returncode is None:
        return {"state": "crashed", "error": f"timed out after {timeout_s} s"}
    if returncode < 0:
        return {"state": "crashed", "error": f"killed by signal {-returncode}"}
    if returncode in INTERRUPTED_STATUS:  # `crosswind run` ended by SIGINT / SIGTERM: not the run's fault
        return {"state": "crashed", "error": f"interrupted by {INTERRUPTED_STATUS[returncode]} (exit status "
                                             f"{returncode})"}
    if returncode > 0:
        tail = _tail(work / LOG_NAME)
        last = tail.splitlines()[-1] if tail else ""
        return {"state": "failed", "error": f"exit status {returncode}: {last}\n{tail}"}
    problem = _check_outputs(work)
    return {"state": "failed" if problem else "done", "error": problem}


def _publish(result: dict, work: Path, final: Path, failed: Path) -> None:
    """A done run's folder renamed to ``final`` (atomic); a failed one's moved to ``failed`` for inspection."""
    if result["state"] == "done":
        try:
            os.rename(work, final)
        except OSError:
            if not final.is_dir():
                raise
            # another execution published it first: keep that one, never two copies
    elif result["state"] == "failed":
        result["error"] = (result["error"] or "").replace(str(work), str(failed))
        failed.parent.mkdir(parents=True, exist_ok=True)
        shutil.rmtree(failed, ignore_errors=True)
        os.rename(work, failed)  # kept for inspection; never read into the dataset
