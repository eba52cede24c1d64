"""A run's outputs as one set, on real libsumo (the test track, a few seconds a run): run.json first as
``complete: false`` with the parameters, last as ``true``; another run's results refused unless
``overwrite``; a failing run leaves its own partial set marked incomplete, never a mix; the counts that
run.json has are printed and in ``RunResult.info``; every input recorded with its digest (issue 12)."""
from __future__ import annotations

import json
import os
import re
import tomllib
from pathlib import Path

import pandas as pd
import pytest

from crosswind_traci.coupling import run as R
from crosswind_traci.coupling.output_set import OUTPUT_FILES, RESERVE_NAME
from crosswind_traci.coupling.provenance import data_files_digest, file_digest
from crosswind_traci.errors import ConfigError, SimulationError

TRACK = Path(__file__).resolve().parents[2] / "sumo_nets" / "test_track"
END_S = 40.0

pytestmark = pytest.mark.sumo


def _raw(**wind) -> dict:
    raw = tomllib.loads((TRACK / "scenario.toml").read_text())
    raw["network"] = {k: str(TRACK / v) for k, v in raw["network"].items()}
    raw["demand"]["route_files"] = [str(TRACK / f) for f in raw["demand"]["route_files"]]
    raw["scenario"]["end_s"] = END_S
    raw["wind"].update(wind)
    return raw


def _listing(folder: Path) -> dict:
    return {p.name: file_digest(p) for p in sorted(folder.iterdir())}


def test_printed_summary_and_result_carry_the_counts_of_run_json(tmp_path, capsys):
    from crosswind_traci import cli
    from crosswind_traci.sweep.scenario import dumps_toml

    scenario = tmp_path / "scenario.toml"
    scenario.write_text(dumps_toml(_raw(speed_mps=20.0)))
    assert cli.main(["run", str(scenario), "--out", str(tmp_path / "cli"), "--no-progress"]) == 0
    counts = json.loads((tmp_path / "cli" / "run.json").read_text())["counts"]
    assert counts["events_protrusion"] > 0  # the test track at U10 20 m/s: the count is not a stray 0
    printed = capsys.readouterr().out
    assert f"protrusion={counts['events_protrusion']}," in printed and f"conflict={counts['events_conflict']}," in printed
    res = R.run_scenario(_raw(speed_mps=20.0), tmp_path / "api", progress=True)
    shown = capsys.readouterr().err   # the setup's stages, then a bar in whole simulated seconds
    for stage in ("checking the inputs", "operating envelope", "warm state", "starting SUMO", "wind field"):
        assert f"crosswind run: {stage}" in shown, stage
    assert re.search(r"\b\d+/\d+ \[", shown) and not re.search(r"\d\.\d{3,}/", shown)
    on_disk = json.loads((tmp_path / "api" / "run.json").read_text())
    assert res.info["counts"] == on_disk["counts"] and res.info["counts"]["events_protrusion"] > 0
    events = pd.read_parquet(tmp_path / "api" / "events.parquet")
    assert (events["event_type"] == "protrusion").sum() == res.info["counts"]["events_protrusion"]


def test_run_json_comes_first_with_the_parameters_and_last_complete(tmp_path, monkeypatch):
    seen = {}
    resolve = R.resolve_warm_state

    def look(*a, **k):  # the folder as it stands when the warm state is asked for, before SUMO starts
        seen["files"] = sorted(p.name for p in (tmp_path / "out").iterdir())
        seen["run"] = json.loads((tmp_path / "out" / "run.json").read_text())
        return resolve(*a, **k)

    monkeypatch.setattr(R, "resolve_warm_state", look)
    res = R.run_scenario(_raw(speed_mps=15.0), tmp_path / "out")
    assert seen["files"] == sorted([RESERVE_NAME, "run.json"])
    assert seen["run"]["complete"] is False and seen["run"]["reason"].startswith("running")
    assert seen["run"]["scenario"]["wind"]["speed_mps"] == 15.0 and seen["run"]["seeds"]["sumo"] == 1
    assert res.complete and sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(OUTPUT_FILES)
    info = json.loads((tmp_path / "out" / "run.json").read_text())
    assert info["complete"] is True and "reason" not in info


def test_a_folder_with_another_runs_results_needs_overwrite(tmp_path):
    out = tmp_path / "out"
    R.run_scenario(_raw(speed_mps=15.0), out)
    before = _listing(out)
    with pytest.raises(ConfigError) as info:
        R.run_scenario(_raw(speed_mps=30.0), out)
    assert info.value.field == "--out" and "--overwrite" in info.value.allowed
    assert _listing(out) == before  # untouched
    res = R.run_scenario(_raw(speed_mps=30.0), out, overwrite=True)
    assert res.complete and json.loads((out / "run.json").read_text())["scenario"]["wind"]["speed_mps"] == 30.0
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)


def test_a_failing_run_over_a_complete_set_leaves_its_own_partial_set(tmp_path, monkeypatch):
    """U10 15 complete, then U10 30 into the same folder, failing mid-run: the folder holds the second run's
    files only (events of the second run up to the failure), run.json complete = false with the reason."""
    from crosswind_traci.coupling.plugin import CrosswindCoupling

    out = tmp_path / "out"
    R.run_scenario(_raw(speed_mps=15.0), out)
    step = CrosswindCoupling.step

    def failing_step(self):
        step(self)
        if self.traci.simulation.getTime() >= 20.0:
            self.traci.vehicle.getSpeed("crosswind-no-such-vehicle")  # a SUMO error (TraCIException)

    monkeypatch.setattr(CrosswindCoupling, "step", failing_step)
    with pytest.raises(SimulationError):
        R.run_scenario(_raw(speed_mps=30.0), out, overwrite=True)
    info = json.loads((out / "run.json").read_text())
    assert info["complete"] is False and info["reason"] == "error" and "TraCIException" in info["error"]
    assert info["scenario"]["wind"]["speed_mps"] == 30.0 and info["stopped_at_s"] == pytest.approx(20.0)
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUT_FILES)  # no temporary file, no reserve
    events = pd.read_parquet(out / "events.parquet")
    assert len(events) and events["start_time_s"].max() <= 20.0 + 1e-9  # this run's, up to the failure


def test_out_that_is_a_file_below_a_file_or_read_only_is_refused(tmp_path, monkeypatch):
    def no_sumo(*a, **k):
        raise AssertionError("SUMO was started")

    monkeypatch.setattr(R, "sumo_module", no_sumo)
    a_file = tmp_path / "file"
    a_file.write_text("x")
    for out, words in ((a_file, "this is a file"), (a_file / "below", "is a file")):
        with pytest.raises(ConfigError) as info:
            R.run_scenario(_raw(), out)
        assert info.value.field == "--out" and words in info.value.allowed
    read_only = tmp_path / "ro"
    read_only.mkdir()
    if os.geteuid() == 0:  # root writes through permission bits: a read-only filesystem instead
        import subprocess

        if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(read_only)]).returncode:
            pytest.skip("root, but cannot mount a read-only tmpfs here")
        try:
            with pytest.raises(ConfigError) as info:
                R.run_scenario(_raw(), read_only / "run")
        finally:
            subprocess.run(["umount", str(read_only)], check=True)
    else:
        read_only.chmod(0o555)
        try:
            with pytest.raises(ConfigError) as info:
                R.run_scenario(_raw(), read_only / "run")
        finally:
            read_only.chmod(0o755)
    assert info.value.field == "--out"


def test_run_json_records_every_input_by_digest(tmp_path, monkeypatch):
    """Scenario, network, route files (the demand.vehicle_mix file written to the user cache included),
    site file and the package's parameter files."""
    from crosswind_traci.sweep.scenario import dumps_toml

    monkeypatch.setenv("CROSSWIND_CACHE_DIR", str(tmp_path / "cache"))
    raw = _raw(speed_mps=15.0)
    raw["demand"]["vehicle_mix"] = {"compact_car": 0.5, "coach": 0.5}
    scenario = tmp_path / "scenario.toml"
    scenario.write_text(dumps_toml(raw))
    res = R.run_scenario(scenario, tmp_path / "out")
    inputs = json.loads((tmp_path / "out" / "run.json").read_text())["inputs"]
    assert inputs == res.info["inputs"]
    assert inputs["scenario_file"] == {"path": str(scenario.resolve()), "blake2b": file_digest(scenario)}
    assert inputs["net_file"]["blake2b"] == file_digest(TRACK / "test_track.net.xml")
    assert inputs["site_file"]["blake2b"] == file_digest(TRACK / "test_track.site.toml")
    (mixed,) = inputs["route_files"]
    assert Path(mixed["path"]).parent == tmp_path / "cache" / "route_files"  # the file in the cache, hashed
    assert mixed["blake2b"] == file_digest(mixed["path"]) != file_digest(TRACK / "test_track.mixed.rou.xml")
    assert inputs["data_files"] == data_files_digest() and inputs["data_files"]["files"] > 10
