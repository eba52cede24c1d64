"""The sweep coordinator: plan, skip what is done, execute the rest in parallel, collect, check.

One code path for both executors: a local pool (one supervising thread per core, each running one
``crosswind run`` subprocess at a time) and a Dask distributed cluster (``--scheduler tcp://HOST:PORT``; each
task runs :func:`~crosswind_traci.sweep.runner.execute_run` on a worker, which starts the same subprocess;
DIR must be on a filesystem the workers share). Only the coordinator writes the state store and the
dataset, so the two executors cannot differ in what they record.
"""
from __future__ import annotations

import concurrent.futures as cf
import fcntl
import json
import os
import re
import shutil
import socket
import uuid
import warnings
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from ..errors import ConfigError
from . import dataset
from .runner import execute_run, kill_live_runs
from .scenario import load_base, run_options, run_scenario_text
from .spec import RUNNERS, SweepSpec, file_digest
from .state import StateStore, write_json_atomic


class LocalExecutor:
    """A pool of supervising threads on this machine (the runs themselves are processes).

    Parameters
    ----------
    workers : int, optional
        Pool size (default: the number of cores).
    """

    def __init__(self, workers: int | None = None):
        self.workers = int(workers or os.cpu_count() or 1)
        self._pool = cf.ThreadPoolExecutor(max_workers=self.workers, thread_name_prefix="sweep-run")

    def submit(self, task: dict):
        """Start :func:`~.runner.execute_run` of ``task`` on a free thread.

        Parameters
        ----------
        task : dict
            One run (:func:`~.runner.execute_run`).

        Returns
        -------
        concurrent.futures.Future
        """
        return self._pool.submit(execute_run, task)

    @staticmethod
    def wait_first(futures):
        """Wait until at least one of ``futures`` is done.

        Parameters
        ----------
        futures : iterable of Future
            Submitted runs.

        Returns
        -------
        set of Future
            The done ones.
        """
        done, _ = cf.wait(list(futures), return_when=cf.FIRST_COMPLETED)
        return done

    def close(self):
        """Wait for the running threads; cancel what has not started."""
        self._pool.shutdown(wait=True, cancel_futures=True)


class DaskExecutor:
    """Tasks on a Dask distributed cluster; run one thread per worker (``dask worker --nthreads 1``).

    Parameters
    ----------
    scheduler : str or distributed.Client
        The scheduler's address (``tcp://HOST:PORT``; the client is closed with the executor) or a client.
    """

    def __init__(self, scheduler):
        from distributed import Client  # heavy, and only a Dask sweep needs it

        self._own = isinstance(scheduler, str)
        try:
            self.client = Client(scheduler, timeout="20s") if self._own else scheduler
        except (OSError, TimeoutError, ValueError) as exc:
            raise ConfigError("--scheduler", scheduler, f"the address of a running Dask scheduler, "
                              f"tcp://HOST:PORT ({type(exc).__name__}: {exc})") from None
        self.workers = max(1, sum(self.client.nthreads().values()))

    def submit(self, task: dict):
        """Submit :func:`~.runner.execute_run` of ``task`` to the cluster.

        Parameters
        ----------
        task : dict
            One run (:func:`~.runner.execute_run`).

        Returns
        -------
        distributed.Future
        """
        key = f"crosswind-{task['run_id']}-{uuid.uuid4().hex[:8]}"
        return self.client.submit(execute_run, task, key=key, pure=False)

    @staticmethod
    def wait_first(futures):
        """Wait until at least one of ``futures`` is done.

        Parameters
        ----------
        futures : iterable of distributed.Future
            Submitted runs.

        Returns
        -------
        set of distributed.Future
            The done ones.
        """
        from distributed import wait  # heavy, and only a Dask sweep needs it

        return wait(list(futures), return_when="FIRST_COMPLETED").done

    def close(self):
        """Close the client if this executor opened it."""
        if self._own:
            self.client.close()


@dataclass
class SweepResult:
    """What a sweep invocation did and what the dataset now holds.

    Attributes
    ----------
    out_dir : Path
        The sweep directory.
    planned : int
        Runs in the sweep file.
    skipped_done : int
        Runs skipped as already done (or failed, without ``retry_failed``).
    executed : int
        Executions in this invocation (retries of crashed runs included).
    completeness : dict
        :func:`~.dataset.check_completeness`.
    """

    out_dir: Path
    planned: int
    skipped_done: int
    executed: int
    completeness: dict

    @property
    def complete(self) -> bool:
        """Every planned run is done and in the dataset."""
        return bool(self.completeness["complete"])

    @property
    def report(self) -> dict:
        """Alias of ``completeness`` (the dict written to DIR/dataset/completeness.json)."""
        return self.completeness


def _process_start(pid: int) -> str | None:
    """The start time of a live process on this machine (``/proc/PID/stat``), None if there is none."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return None
        except PermissionError:
            return "unknown"
        return "unknown"  # no /proc: alive, start unknown
    fields = stat.rsplit(")", 1)[1].split()
    return None if fields[0] == "Z" else fields[19]  # a zombie is gone; field 22 of stat: start time


def _owner_gone(owner: dict) -> bool:
    """Whether the sweep that wrote a lock's owner record has ended (same machine only: elsewhere unknown)."""
    if owner.get("host") != socket.gethostname() or not isinstance(owner.get("pid"), int):
        return False
    start = _process_start(owner["pid"])
    return start is None or (start != "unknown" and start != owner.get("start"))


def _lock(out_dir: Path):
    """Hold ``DIR/.sweep.lock`` (flock) for this sweep, with its owner (host, pid, start) written in it.

    A lock still held although its owner is gone (a process the killed owner left behind holds the file)
    is taken over with a warning: the file is replaced by a new one, which the old holder does not lock."""
    path = out_dir / ".sweep.lock"
    for _ in range(2):
        handle = open(path, "a+", encoding="utf-8")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            try:
                owner = json.loads(handle.read() or "{}")
            except ValueError:
                owner = {}
            handle.close()
            if owner and _owner_gone(owner):
                warnings.warn(f"{path}: the sweep that held this lock (pid {owner['pid']} on {owner['host']}) is gone, "
                              "but a process it left still holds the lock; taking the lock over", RuntimeWarning,
                              stacklevel=3)
                path.unlink(missing_ok=True)
                continue
            who = f" (held by pid {owner['pid']} on {owner.get('host')})" if owner.get("pid") else ""
            raise ConfigError("--out", str(out_dir), f"a directory no other sweep is writing to right now{who}") from None
        if not path.is_file() or os.stat(path).st_ino != os.fstat(handle.fileno()).st_ino:
            handle.close()  # replaced while we waited (another sweep took a stale lock over): try again
            continue
        handle.seek(0)
        handle.truncate()
        handle.write(json.dumps({"pid": os.getpid(), "host": socket.gethostname(),
                                 "start": _process_start(os.getpid())}))
        handle.flush()
        return handle
    raise ConfigError("--out", str(out_dir), "a directory no other sweep is writing to right now")


def _task(spec: SweepSpec, base: dict, run, out_dir: Path) -> dict:
    return {"run_id": run.run_id, "out_dir": str(out_dir), "seed": run.seed,
            "scenario_text": run_scenario_text(base, run.parameters,
                                               {"standin": spec.standin} if spec.standin else None),
            "command": list(spec.command),
            "options": [*run_options(run.parameters), *spec.run_options,
                        *(["--no-progress"] if spec.command == tuple(RUNNERS["crosswind-run"]) else [])],
            "timeout_s": spec.timeout_s}


def run_sweep(spec: SweepSpec, out_dir: str | Path, *, workers: int | None = None, scheduler=None,
              progress: bool = True, retry_failed: bool = False) -> SweepResult:
    """Execute a sweep into ``out_dir`` (resumable: done runs are skipped, crashed ones retried).

    Parameters
    ----------
    spec : SweepSpec
        From :func:`~crosswind_traci.sweep.spec.load_sweep`.
    out_dir : str or Path
        The sweep directory (shared by all workers when ``scheduler`` is given).
    workers : int, optional
        Local pool size (default: the number of cores). Ignored with ``scheduler``.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``tcp://HOST:PORT``) or a client: run on that cluster instead.
    progress : bool
        Show a tqdm progress bar.
    retry_failed : bool
        Also run again the runs that failed deterministically (after the input was fixed).

    Returns
    -------
    SweepResult
        What was done and the completeness of the dataset (``DIR/dataset/completeness.json``).
    """
    out_dir = Path(out_dir).resolve()
    base = load_base(spec.scenario)  # a base scenario that is not TOML: refused before anything is written
    out_dir.mkdir(parents=True, exist_ok=True)
    lock = _lock(out_dir)
    try:
        _prepare(spec, out_dir)
        store = StateStore(out_dir)
        records, todo, skipped = _skip_done(spec, store, out_dir, retry_failed)
        executed = 0
        if todo:
            executed = _execute(spec, todo, records, store, base, out_dir, workers=workers, scheduler=scheduler,
                                progress=progress, skipped=skipped)
        dataset.write_runs_table(out_dir, spec.runs, records)
        report = dataset.check_completeness(out_dir, spec.runs, records)
        return SweepResult(out_dir, len(spec.runs), skipped, executed, report)
    finally:
        lock.close()


def _plan(spec: SweepSpec) -> dict:
    """What ``DIR/plan.json`` says of a sweep: its file, base scenario (path and content digest), runner,
    run options, seed rule and runs."""
    return {"sweep_file": spec.file, "scenario": spec.scenario,
            "scenario_digest": file_digest(spec.scenario) if spec.scenario else None,
            "command": list(spec.command), "run_options": list(spec.run_options),
            "common_random_numbers": list(spec.common_random_numbers),
            "runs": [{"run_id": r.run_id, "seed": r.seed, "parameters": r.parameters} for r in spec.runs]}


def _python(argv0: str) -> bool:
    return re.fullmatch(r"python[\d.]*", Path(argv0).name) is not None


def plan_difference(old: dict, new: dict) -> str | None:
    """How a sweep's plan differs from the plan a folder holds, in words; None when the new plan is the
    folder's own sweep, resumed or extended (the same base scenario content, runner, run options and seed
    rule, and every run of the folder's plan still in it).

    Parameters
    ----------
    old : dict
        The folder's ``plan.json``.
    new : dict
        The sweep's plan.

    Returns
    -------
    str or None
    """
    if sorted(old.get("common_random_numbers", [])) != sorted(new["common_random_numbers"]):
        return ("another seed rule (sweep.common_random_numbers): resuming would reseed runs, "
                f"{old.get('common_random_numbers')} there, {new['common_random_numbers']} here")
    if old.get("scenario_digest") and new["scenario_digest"] and old["scenario_digest"] != new["scenario_digest"]:
        return f"another base scenario ({old.get('scenario')} there, {new['scenario']} here, by content)"
    oc, nc = old.get("command", []), new["command"]
    if oc[1:] != nc[1:] or (oc[:1] != nc[:1] and not (oc and _python(oc[0]) and _python(nc[0]))):
        return f"another runner ({' '.join(oc)} there, {' '.join(nc)} here)"
    if "run_options" in old and old["run_options"] != new["run_options"]:
        return f"other run options ({old['run_options']} there, {new['run_options']} here)"
    gone = sorted({r["run_id"] for r in old.get("runs", [])} - {r["run_id"] for r in new["runs"]})
    if gone:
        return (f"{len(gone)} of its {len(old.get('runs', []))} runs are not in this sweep (e.g. {gone[0]}): "
                "another sweep file")
    return None


def _prepare(spec: SweepSpec, out_dir: Path) -> None:
    """``DIR/runs`` without the temporary folders of a killed sweep, and the plan ``DIR/plan.json``; a folder
    that holds the plan of another sweep is refused (:func:`plan_difference`)."""
    plan = _plan(spec)
    if (out_dir / "plan.json").is_file():
        old = load_plan(out_dir)
        why = plan_difference(old, plan)
        if why is not None:
            raise ConfigError("--out", str(out_dir), f"the folder of this sweep; it holds the results of the sweep "
                              f"{old.get('sweep_file')}, which differs: {why}. Use another --out DIR (a "
                              "results folder holds one sweep; more grid values, samples or replicates of the "
                              "same sweep are fine)")
    runs_dir = out_dir / "runs"
    runs_dir.mkdir(exist_ok=True)
    for stale in runs_dir.glob(".tmp-*"):  # left by a killed sweep: never published, never read
        shutil.rmtree(stale, ignore_errors=True)
    write_json_atomic(out_dir / "plan.json", plan)


def _skip_done(spec: SweepSpec, store: StateStore, out_dir: Path, retry_failed: bool):
    """Every run's record, the runs still to execute, and how many are skipped (published, or failed).

    A published run whose record does not say done (the coordinator died between the two) is repaired, and
    its dataset partition written if missing."""
    runs_dir = out_dir / "runs"
    records, todo, skipped = {}, [], 0
    for run in spec.runs:
        rec = store.ensure(run.run_id, run.parameters, run.seed)
        if (runs_dir / run.run_id).is_dir():
            if rec["state"] != "done":
                rec = store.mark_done(run.run_id, "found published after an interrupted sweep")
            if any(not dataset.partition_path(out_dir, t, run.run_id).is_file() for t in dataset.TABLES):
                dataset.publish_run(out_dir, run.run_id)
            skipped += 1
        elif rec["state"] == "failed" and not retry_failed:
            skipped += 1
        else:
            todo.append(run)
        records[run.run_id] = rec
    return records, todo, skipped


def _execute(spec: SweepSpec, todo: list, records: dict, store: StateStore, base: dict, out_dir: Path, *,
             workers, scheduler, progress: bool, skipped: int) -> int:
    """Execute ``todo`` and record each result as it comes, publishing done runs and resubmitting crashed ones
    up to ``spec.max_retries`` times; returns the number of executions. On any error (Ctrl-C included) every
    live run is killed."""
    executor = DaskExecutor(scheduler) if scheduler is not None else LocalExecutor(workers)
    bar = tqdm(total=len(spec.runs), initial=skipped, desc=f"sweep {spec.name}", unit="run",
               disable=not progress, dynamic_ncols=True)
    tries = {run.run_id: 0 for run in todo}
    pending = {}
    executed = 0
    try:
        for run in todo:
            pending[executor.submit(_task(spec, base, run, out_dir))] = run
        while pending:
            for future in executor.wait_first(pending):
                run = pending.pop(future)
                try:
                    result = future.result()
                except Exception as exc:  # worker lost, cancelled, ...: not the run's fault
                    result = {"run_id": run.run_id, "state": "crashed", "error": f"{type(exc).__name__}: {exc}"}
                tries[run.run_id] += 1
                executed += 1
                records[run.run_id] = store.record(run.run_id, result)
                if result["state"] == "done":
                    dataset.publish_run(out_dir, run.run_id)
                if result["state"] == "crashed" and tries[run.run_id] <= spec.max_retries:
                    pending[executor.submit(_task(spec, base, run, out_dir))] = run
                    continue
                bar.update(1)
                bar.set_postfix_str(", ".join(
                    f"{s} {sum(1 for r in records.values() if r['state'] == s)}"
                    for s in ("failed", "crashed") if any(r["state"] == s for r in records.values())))
    except BaseException:
        kill_live_runs()
        raise
    finally:
        bar.close()
        executor.close()
    return executed


def summary(result: SweepResult) -> str:
    """A few lines for the terminal: counts, and what is missing with the reason.

    Parameters
    ----------
    result : SweepResult
        From :func:`run_sweep`.

    Returns
    -------
    str
    """
    c = result.completeness
    lines = [f"sweep: {c['done']}/{c['planned']} runs done ({result.skipped_done} skipped as already done or "
             f"failed, {result.executed} executed); dataset {result.out_dir / 'dataset'}"]
    for run_id, reason in sorted(c["missing"].items()):
        lines.append(f"  missing {run_id}: {reason}")
    for run_id, table in sorted(c["row_mismatch"].items()):
        lines.append(f"  row count mismatch {run_id}: {table}")
    if c["extra_runs"]:
        lines.append(f"  note: dataset also holds {len(c['extra_runs'])} runs not in this sweep file")
    lines.append("complete" if c["complete"] else
                 f"INCOMPLETE: see {result.out_dir / 'dataset' / 'completeness.json'}; "
                 "re-run the same command to retry crashed runs")
    return "\n".join(lines)


def load_plan(out_dir: str | Path) -> dict:
    """The plan of the last sweep written into ``out_dir`` (``DIR/plan.json``).

    Parameters
    ----------
    out_dir : str or Path
        The sweep directory.

    Returns
    -------
    dict
        ``sweep_file``, ``scenario``, ``scenario_digest``, ``command``, ``run_options``,
        ``common_random_numbers`` and ``runs`` (id, seed, parameters).
    """
    return json.loads((Path(out_dir) / "plan.json").read_text(encoding="utf-8"))
