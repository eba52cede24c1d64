"""The sweep with the real `crosswind run` (libsumo) on analysis/sweeps/smoke.toml.

End to end: resume after a killed run and a killed sweep, failed runs recorded, and a Dask LocalCluster sweep
equal to the process-pool sweep. The same engine paths are covered SUMO-free by test_sweep_engine.py.
"""
import dataclasses
import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

import crosswind_traci
from crosswind_traci.sweep import dataset
from crosswind_traci.sweep.engine import run_sweep
from crosswind_traci.errors import ConfigError
from crosswind_traci.sweep.spec import RunSpec, load_sweep, run_id_of, seed_of

ROOT = Path(crosswind_traci.__file__).resolve().parent.parent
SMOKE = ROOT / "analysis" / "sweeps" / "smoke.toml"
SCENARIO = ROOT / "sumo_nets" / "expressway" / "scenario.toml"

pytestmark = pytest.mark.sumo


def _subset(tmp_path: Path, grid: str, extra_fixed: str = "") -> Path:
    """A smaller copy of the smoke sweep (same base scenario, same run length)."""
    text = SMOKE.read_text().replace('scenario = "../../sumo_nets/expressway/scenario.toml"',
                                     f'scenario = "{SCENARIO}"')
    head, _ = text.split("[grid]")
    path = tmp_path / "sweep.toml"
    path.write_text(head.replace("[fixed]", "[fixed]\n" + extra_fixed) + "[grid]\n" + grid + "\n")
    return path


def _tables(out):
    ev = dataset.read_table(out, "events")
    ex = dataset.read_table(out, "exposure")
    ev = ev.sort_values(list(ev.columns)).reset_index(drop=True)  # all columns: a total order
    ex = ex.sort_values(list(ex.columns)).reset_index(drop=True)
    return ev, ex


def _lock_free(out: Path) -> bool:
    """Whether no process holds the sweep's lock on ``out`` (engine.py's flock on .sweep.lock)."""
    with open(out / ".sweep.lock", "a") as handle:
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        fcntl.flock(handle, fcntl.LOCK_UN)
        return True


def _wait_for(predicate, timeout):
    end = time.time() + timeout
    while time.time() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The smoke sweep run once, uninterrupted, with the local pool: the results every other test must match."""
    spec = load_sweep(SMOKE)
    out = tmp_path_factory.mktemp("smoke") / "reference"
    result = run_sweep(spec, out, workers=2, progress=False)
    assert result.complete, result.completeness
    return spec, out


def test_smoke_sweep_resumes_after_kills_with_every_run_once_and_the_same_results(tmp_path, reference):
    spec, ref_dir = reference
    assert len(spec.runs) == 8
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "crosswind_traci.cli", "sweep", str(SMOKE), "--out", str(out),
                             "--workers", "2", "--no-progress"], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    # kill one run (a worker process) mid-way, then, once a run is published, the whole sweep
    assert _wait_for(lambda: bool(list((out / "runs").glob(".tmp-*/pid"))) if (out / "runs").is_dir()
                     else False, 120)
    time.sleep(1.0)
    victim = next((out / "runs").glob(".tmp-*/pid"))
    os.kill(int(victim.read_text()), signal.SIGKILL)
    assert _wait_for(lambda: len(list((out / "runs").glob("run-*"))) >= 1, 240)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert len(list((out / "runs").glob("run-*"))) < 8
    # the killed sweep's pool workers (forked: they share its lock on the output folder) die shortly after it;
    # on a loaded machine that takes a moment, and a resume before then is (rightly) refused as a second sweep
    assert _wait_for(lambda: _lock_free(out), 60), "the killed sweep's workers still hold its lock"

    result = run_sweep(spec, out, workers=2, progress=False)
    assert result.complete, result.completeness
    states = {p.stem: json.loads(p.read_text()) for p in (out / "state").glob("*.json")}
    assert len(states) == 8 and all(s["state"] == "done" for s in states.values())
    assert any(h["state"] == "crashed" for s in states.values() for h in s["history"])
    resumed, ref = _tables(out), _tables(ref_dir)
    # the comparison must compare something: every run's exposure rows (zone passages of its 30 s) are there
    ids = {r.run_id for r in spec.runs}
    for exposure in (resumed[1], ref[1]):
        assert len(exposure) > 0 and set(exposure["run_id"]) == ids
    for a, b in zip(resumed, ref):
        pd.testing.assert_frame_equal(a, b)


def test_failed_run_is_recorded_and_the_others_complete(tmp_path, reference):
    # policy.reading must be 'mean' or 'gust': the sweep refuses it when expanded (sweep/run_check.py); a run
    # given to the engine anyway fails in `crosswind run` with the same ConfigError, recorded, not retried
    bad = 'policy = [{ reading = "mean" }, { reading = "median" }]'
    with pytest.raises(ConfigError, match="grid.policy"):
        load_sweep(_subset(tmp_path, 'wind_speed_mps = [25.0]\nwind_direction_deg = [90.0]\n' + bad))
    path = _subset(tmp_path, 'wind_speed_mps = [25.0]\nwind_direction_deg = [90.0]\npolicy = [{ reading = "mean" }]')
    spec = load_sweep(path)
    good = next(r for r in spec.runs if r.parameters["replicate"] == 0)
    params = {**good.parameters, "policy": {"reading": "median"}}
    spec = dataclasses.replace(spec, runs=(good, RunSpec(run_id_of(params), params, seed_of(params, ()))))
    out = tmp_path / "out"
    result = run_sweep(spec, out, workers=2, progress=False)
    states = {p.stem: json.loads(p.read_text()) for p in (out / "state").glob("*.json")}
    failed = [s for s in states.values() if s["state"] == "failed"]
    assert len(failed) == 1 and "policy.reading" in failed[0]["error"] and failed[0]["attempts"] == 1
    assert result.completeness["done"] == 1 and not result.complete
    assert list(result.completeness["missing"]) == [failed[0]["run_id"]]


def test_dask_local_cluster_equals_process_pool_with_real_runs(tmp_path, reference):
    distributed = pytest.importorskip("distributed")
    spec, ref_dir = reference
    # two of the smoke runs: same parameters, hence the same run ids and seeds as in the reference
    subset = dataclasses.replace(spec, runs=spec.runs[:2])
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        remote = tmp_path / "dask"
        assert run_sweep(subset, remote, scheduler=client, progress=False).complete
    ids = {r.run_id for r in subset.runs}
    for a, b in zip(_tables(remote), _tables(ref_dir)):
        b = b[b["run_id"].isin(ids)].reset_index(drop=True)
        pd.testing.assert_frame_equal(a, b)
