"""SIGINT, SIGTERM and SIGKILL of a real `crosswind run` (libsumo, the test track) in its own process group:
SIGINT / SIGTERM end it with its partial outputs, reason ``interrupted``, exit status 130 / 143; after a
SIGKILL its folder still says what it was (run.json ``complete: false`` with its parameters) and the next
run there needs ``--overwrite`` (issue 12)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import pandas as pd
import pytest

from crosswind_traci.coupling.output_set import OUTPUT_FILES, RESERVE_NAME

TRACK = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"

pytestmark = pytest.mark.sumo


def _scenario(tmp_path: Path) -> Path:
    from crosswind_traci.sweep.scenario import dumps_toml

    raw = tomllib.loads((TRACK / "scenario.toml").read_text())
    raw["network"] = {k: str(TRACK / v) for k, v in raw["network"].items()}
    raw["demand"]["route_files"] = [str(TRACK / f) for f in raw["demand"]["route_files"]]
    raw["scenario"]["end_s"] = 3000.0  # minutes of simulation: the signal always lands mid-run
    raw["wind"]["speed_mps"] = 20.0
    path = tmp_path / "scenario.toml"
    path.write_text(dumps_toml(raw))
    return path


def _start(scenario: Path, out: Path, *extra: str) -> tuple[subprocess.Popen, threading.Event]:
    """`crosswind run` in its own session (its own process group), SIGINT at its default; the event is set
    once its progress bar (drawn when the step loop starts) has been redrawn."""
    proc = subprocess.Popen([sys.executable, "-m", "crosswind_traci.cli", "run", str(scenario), "--out", str(out),
                             *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    stepping = threading.Event()
    err: list[bytes] = []

    def watch():
        for chunk in iter(lambda: proc.stderr.read1(4096), b""):
            err.append(chunk)
            if b"".join(err).count(b"sim-s") >= 2:  # the bar drawn, then redrawn: SUMO is stepping
                stepping.set()

    threading.Thread(target=watch, daemon=True).start()
    proc.err = err
    return proc, stepping


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_sigint_and_sigterm_end_the_run_with_its_partial_outputs(tmp_path, sig, status):
    out = tmp_path / "out"
    proc, stepping = _start(_scenario(tmp_path), out)
    try:
        assert stepping.wait(120), b"".join(proc.err).decode(errors="replace")
        time.sleep(1.0)
        os.killpg(proc.pid, sig)
        assert proc.wait(60) == status, b"".join(proc.err).decode(errors="replace")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    info = json.loads((out / "run.json").read_text())
    assert info["complete"] is False and info["reason"] == "interrupted"
    assert info["error"] == f"interrupted by {signal.Signals(sig).name}" and 0.0 < info["stopped_at_s"] < 3000.0
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)  # the set, no temporary file
    exposure = pd.read_parquet(out / "exposure.parquet")
    assert exposure["vehicle_km"].sum() > 0  # what ran up to the signal is kept
    assert b"Traceback" not in b"".join(proc.err)


def test_a_run_killed_with_its_process_group_leaves_a_marked_folder(tmp_path):
    scenario = _scenario(tmp_path)
    out = tmp_path / "out"
    proc, stepping = _start(scenario, out)
    try:
        assert stepping.wait(120), b"".join(proc.err).decode(errors="replace")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(60)
    info = json.loads((out / "run.json").read_text())
    assert info["complete"] is False and info["reason"].startswith("running")
    assert info["scenario"]["wind"]["speed_mps"] == 20.0 and info["inputs"]["net_file"]["blake2b"]
    assert sorted(p.name for p in out.iterdir()) == sorted(["run.json", RESERVE_NAME])
    # the next run there is refused without --overwrite, and replaces it all with it
    again = subprocess.run([sys.executable, "-m", "crosswind_traci.cli", "run", str(scenario), "--out", str(out),
                            "--end", "20", "--no-progress"], capture_output=True, text=True)
    assert again.returncode == 1 and "--overwrite" in again.stderr
    again = subprocess.run([sys.executable, "-m", "crosswind_traci.cli", "run", str(scenario), "--out", str(out),
                            "--end", "20", "--no-progress", "--overwrite"], capture_output=True, text=True)
    assert again.returncode == 0, again.stderr
    assert json.loads((out / "run.json").read_text())["complete"] is True
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)
