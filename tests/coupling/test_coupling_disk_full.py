"""A full disk, on a small tmpfs (root only; skipped elsewhere): outputs and the warm-state cache.

- the outputs: a complete run at U10 15, then a run at U10 30 into the same folder (``overwrite``) whose disk
  fills while it runs: an error naming the folder, and the folder holds only the second run's run.json,
  ``complete: false`` with the reason, no temporary file (before: the new tables, the old conflicts.xml and
  run.json ``complete: true`` of U10 15, and a ``.tmp`` left behind);
- a disk full before the run starts: an error naming the folder before SUMO starts, the previous set
  untouched;
- the warm-state cache: an error naming the cache folder, no abort of libsumo (exit 134) and no ``.part``
  file (issue 12).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from crosswind_traci.coupling import run as R
from crosswind_traci.coupling.provenance import file_digest
from crosswind_traci.errors import StorageError

TRACK = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"

pytestmark = pytest.mark.sumo


@pytest.fixture
def small_disk(tmp_path):
    """A 2 MB tmpfs, unmounted afterwards; skipped unless this runs as root and may mount."""
    if os.geteuid() != 0:
        pytest.skip("needs root to mount a small tmpfs (a full disk is simulated on it)")
    mount = tmp_path / "disk"
    mount.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(mount)], capture_output=True).returncode:
        pytest.skip("root, but mounting a tmpfs is not permitted here")
    try:
        yield mount
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=True)


def _fill(folder: Path) -> None:
    """Fill the filesystem of ``folder`` to the last byte."""
    fd = os.open(folder / "filler", os.O_WRONLY | os.O_CREAT | os.O_APPEND)
    try:
        for size in (1 << 16, 4096, 1):
            try:
                while True:
                    os.write(fd, b"\0" * size)
            except OSError:
                pass
    finally:
        os.close(fd)


def _raw(u10: float, end_s: float = 40.0) -> dict:
    raw = tomllib.loads((TRACK / "scenario.toml").read_text())
    raw["network"] = {k: str(TRACK / v) for k, v in raw["network"].items()}
    raw["demand"]["route_files"] = [str(TRACK / f) for f in raw["demand"]["route_files"]]
    raw["scenario"]["end_s"] = end_s
    raw["wind"]["speed_mps"] = u10
    return raw


def test_a_disk_that_fills_mid_run_leaves_this_runs_marked_set_only(small_disk, monkeypatch):
    from crosswind_traci.coupling.plugin import CrosswindCoupling

    out = small_disk / "run"
    assert R.run_scenario(_raw(15.0), out).complete
    step = CrosswindCoupling.step

    def filling_step(self):
        step(self)
        if self.traci.simulation.getTime() == 20.0:
            _fill(small_disk)

    monkeypatch.setattr(CrosswindCoupling, "step", filling_step)
    with pytest.raises(StorageError) as info:
        R.run_scenario(_raw(30.0), out, overwrite=True)
    assert str(out) in str(info.value) and "No space left" in str(info.value)
    assert sorted(p.name for p in out.iterdir()) == ["run.json"]  # no table of the first run, no .tmp
    meta = json.loads((out / "run.json").read_text())
    assert meta["complete"] is False and meta["scenario"]["wind"]["speed_mps"] == 30.0
    assert "No space left" in meta["reason"]
    assert meta["counts"]["departed"] > 0  # the record of the run, not the one written at its start


def test_a_full_disk_before_the_run_leaves_the_previous_set_untouched(small_disk, monkeypatch):
    out = small_disk / "run"
    assert R.run_scenario(_raw(15.0), out).complete
    before = {p.name: file_digest(p) for p in out.iterdir()}
    _fill(small_disk)

    def no_sumo(*a, **k):
        raise AssertionError("SUMO was started")

    monkeypatch.setattr(R, "sumo_module", no_sumo)
    with pytest.raises(StorageError) as info:
        R.run_scenario(_raw(30.0), out, overwrite=True)
    assert str(out) in str(info.value)
    assert {p.name: file_digest(p) for p in out.iterdir()} == before


def test_a_full_warm_state_cache_is_an_error_naming_it(small_disk, tmp_path):
    """`crosswind run` in a subprocess (so that an abort of libsumo could not take the tests with it)."""
    from crosswind_traci.sweep.scenario import dumps_toml

    raw = _raw(15.0, end_s=40.0)
    raw["demand"]["warmup_s"] = 30.0
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(dumps_toml(raw))
    cache = small_disk / "cache"
    (cache / "warm_states").mkdir(parents=True)
    _fill(small_disk)
    run = subprocess.run([sys.executable, "-m", "crosswind_traci.cli", "run", str(scenario), "--out",
                          str(tmp_path / "out"), "--no-progress"], capture_output=True, text=True,
                         env={**os.environ, "CROSSWIND_CACHE_DIR": str(cache)}, timeout=300)
    assert run.returncode == 1, (run.returncode, run.stderr[-2000:])  # not 134 (std::ios_failure: abort)
    assert str(cache / "warm_states") in run.stderr and "No space left" in run.stderr
    assert sorted(p.name for p in (cache / "warm_states").iterdir()) == []  # no .part
    meta = json.loads((tmp_path / "out" / "run.json").read_text())
    assert meta["complete"] is False and "warm state" in meta["error"]
