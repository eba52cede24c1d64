"""Sweeps that cannot go silently wrong (issue 12): run options that would override a parameter, 15 vs 15.0,
bad distributions, a base scenario that is not TOML or that `crosswind run` would refuse (checked at
expansion, ``--list`` included), a second sweep into a folder, a stale lock, interrupted runs."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.sweep.engine import run_sweep
from crosswind_traci.sweep.runner import _outcome
from crosswind_traci.sweep.spec import load_sweep, parse_sweep

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "sumo_nets" / "expressway" / "scenario.toml"


def _standin(**tables):
    data = {"sweep": {"runner": "standin", **tables.pop("sweep", {})}}
    data.update(tables)
    return parse_sweep(data, file="s.toml")


def _real(tmp_path: Path, body: str, scenario: Path = SCENARIO) -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(f'[sweep]\nscenario = "{scenario}"\n' + textwrap.dedent(body))
    return path


# ---------------------------------------------------------------------------------------------------------
# run options
@pytest.mark.parametrize("options, table", [
    (["--wind-speed", "0"], {"grid": {"wind_speed_mps": [15.0, 30.0]}}),
    (["--wind-speed=0"], {"grid": {"wind_speed_mps": [15.0, 30.0]}}),
    (["--end", "400"], {"fixed": {"end_s": 360.0}, "grid": {"wind_speed_mps": [15.0]}}),
    (["--mode", "interactive"], {"grid": {"mode": ["fast"], "wind_speed_mps": [15.0]}}),
    (["--wind-direction", "0"], {"random": {"samples": 2, "wind_direction_deg": {"distribution": "uniform",
                                                                               "low": 0.0, "high": 90.0}}}),
])
def test_run_options_that_set_a_swept_or_fixed_parameter_are_refused(options, table):
    with pytest.raises(ConfigError) as info:
        _standin(sweep={"run_options": options}, **table)
    assert info.value.field == "sweep.run_options" and info.value.file == "s.toml"
    assert "override" in info.value.allowed


def test_run_options_of_crosswind_run_are_parsed_as_it_parses_them(tmp_path):
    # an abbreviation argparse would take for --wind-speed, and an option crosswind run does not have
    for options, words in ((["--wind-sp", "0"], "override"), (["--no-such-option"], "crosswind run")):
        path = _real(tmp_path, f"run_options = {json.dumps(options)}\n[grid]\nwind_speed_mps = [15.0]\n")
        with pytest.raises(ConfigError) as info:
            load_sweep(path)
        assert info.value.field == "sweep.run_options" and words in info.value.allowed
    # an option that sets nothing the sweep sets is fine
    assert _standin(sweep={"run_options": ["--mode", "fast"]}, grid={"wind_speed_mps": [15.0]}).run_options == (
        "--mode", "fast")


# ---------------------------------------------------------------------------------------------------------
# 15 == 15.0
def test_integers_and_floats_of_a_real_parameter_are_one_grid_point():
    ints = _standin(grid={"wind_speed_mps": [15, 22.5]}, fixed={"end_s": 600})
    floats = _standin(grid={"wind_speed_mps": [15.0, 22.5]}, fixed={"end_s": 600.0})
    assert [(r.run_id, r.seed) for r in ints.runs] == [(r.run_id, r.seed) for r in floats.runs]
    assert all(isinstance(r.parameters["wind_speed_mps"], float) for r in ints.runs)
    # the ids and seeds of float-written values are those they had before the normalisation
    assert [(r.run_id, r.seed) for r in floats.runs] == [("run-390c63588b49", 1806516137),
                                                          ("run-7b55741f4c6b", 1540177207)]
    with pytest.raises(ConfigError, match="15.0 included"):
        _standin(grid={"wind_speed_mps": [15, 15.0]})
    assert [r.parameters["replicate"] for r in _standin(grid={"wind_speed_mps": [15]},
                                                        sweep={"replicates": 2}).runs] == [0, 1]


# ---------------------------------------------------------------------------------------------------------
# distributions
@pytest.mark.parametrize("dist, field", [
    ({"distribution": "loguniform", "low": 0, "high": 1.0}, "random.wind_speed_mps.low"),
    ({"distribution": "integers", "low": 1, "high": "x"}, "random.wind_speed_mps.high"),
    ({"distribution": "integers", "low": 1.5, "high": 3}, "random.wind_speed_mps.low"),
    ({"distribution": "uniform", "low": 20.0, "high": 10.0}, "random.wind_speed_mps.high"),
    ({"distribution": "normal", "mean": 20.0, "std": -1.0}, "random.wind_speed_mps.std"),
    ({"distribution": "uniform", "low": 1.0, "high": 2.0, "hihg": 3.0}, "random.wind_speed_mps.hihg"),
])
def test_bad_distribution_parameters_name_the_field(dist, field):
    with pytest.raises(ConfigError) as info:
        _standin(random={"samples": 2, "wind_speed_mps": dist})
    assert info.value.field == field and info.value.file == "s.toml"


# ---------------------------------------------------------------------------------------------------------
# the base scenario, checked at expansion (and --list)
def test_a_base_scenario_that_is_not_toml_is_refused_before_plan_json(tmp_path):
    bad = tmp_path / "scenario.toml"
    bad.write_text("this is [not toml")
    path = _real(tmp_path, "[grid]\nwind_speed_mps = [15.0]\n", scenario=bad)
    with pytest.raises(ConfigError) as info:
        load_sweep(path)
    assert info.value.file == str(bad) and "TOML" in info.value.allowed
    standin = tmp_path / "standin.toml"  # a stand-in sweep with that scenario: refused by run_sweep, nothing written
    standin.write_text(f'[sweep]\nrunner = "standin"\nscenario = "{bad}"\n[grid]\nwind_speed_mps = [15.0]\n')
    with pytest.raises(ConfigError):
        run_sweep(load_sweep(standin), tmp_path / "out", progress=False)
    assert not (tmp_path / "out").exists()


def _base_with(tmp_path: Path, **patch) -> Path:
    from crosswind_traci.sweep.scenario import dumps_toml, load_base

    raw = load_base(str(SCENARIO))
    for dotted, value in patch.items():
        section, key = dotted.split("__")
        raw.setdefault(section, {})[key] = value
    path = tmp_path / "base.toml"
    path.write_text(dumps_toml(raw))
    return path


def test_a_run_crosswind_run_would_refuse_is_refused_at_expansion_and_by_list(tmp_path, capsys):
    from crosswind_traci import cli

    base = _base_with(tmp_path, policy__anemometer="nope")
    path = _real(tmp_path, "[grid]\nwind_speed_mps = [15.0]\n", scenario=base)
    with pytest.raises(ConfigError) as info:
        load_sweep(path)
    assert info.value.field == "policy.anemometer" and info.value.file == str(base)
    assert cli.main(["sweep", str(path), "--out", str(tmp_path / "out"), "--list"]) == 1
    assert "policy.anemometer" in capsys.readouterr().err and not (tmp_path / "out").exists()
    # a parameter of the sweep that the run would refuse: the sweep file and the parameter are named
    for body, field in (("[fixed]\nend_s = 100.0\n[grid]\nwind_speed_mps = [15.0]\n", "fixed.end_s"),
                        ('[grid]\npolicy = [{ speed_limit = [1, 2] }]\n', "grid.policy"),
                        ('[grid]\npolicy = [{ closure = 3 }]\n', "grid.policy"),
                        ('[grid]\nvehicle_mix = [{ tractor = 1.0 }]\n', "grid.vehicle_mix")):
        path = _real(tmp_path, body)
        with pytest.raises(ConfigError) as info:
            load_sweep(path)
        assert info.value.field == field and info.value.file == str(path), str(info.value)


def test_a_u10_that_looks_like_km_per_h_warns_at_expansion(tmp_path):
    from crosswind_traci.errors import ImplausibleInputWarning

    with pytest.warns(ImplausibleInputWarning, match="20.0 m/s"):
        load_sweep(_real(tmp_path, "[grid]\nwind_speed_mps = [72.0]\n"))


# ---------------------------------------------------------------------------------------------------------
# one sweep per folder
def _standin_file(folder: Path, speeds, extra: str = "") -> Path:
    path = folder / f"sweep-{len(list(folder.glob('sweep-*')))}.toml"
    path.write_text(f'[sweep]\nrunner = "standin"\n{extra}\n[fixed]\nend_s = 600.0\n[grid]\n'
                    f"wind_speed_mps = {list(speeds)}\n")
    return path


def test_a_second_sweep_file_into_a_sweep_folder_is_refused(tmp_path):
    out = tmp_path / "out"
    assert run_sweep(load_sweep(_standin_file(tmp_path, [10.0, 15.0])), out, workers=2, progress=False).complete
    plan = (out / "plan.json").read_text()
    for speeds, extra, words in (([20.0, 25.0], "", "another sweep file"),
                                 ([10.0], "", "another sweep file"),
                                 ([10.0, 15.0], 'run_options = ["--mode", "fast"]', "other run options"),
                                 ([10.0, 15.0], "common_random_numbers = []", "reseed")):
        with pytest.raises(ConfigError) as info:
            run_sweep(load_sweep(_standin_file(tmp_path, speeds, extra)), out, workers=2, progress=False)
        assert info.value.field == "--out" and words in info.value.allowed, info.value.allowed
        assert (out / "plan.json").read_text() == plan
    # the same sweep extended (more grid values) is the folder's own
    more = run_sweep(load_sweep(_standin_file(tmp_path, [10.0, 15.0, 20.0])), out, workers=2, progress=False)
    assert more.complete and more.executed == 1 and more.skipped_done == 2
    assert not more.completeness["extra_runs"]


# ---------------------------------------------------------------------------------------------------------
# the lock
_HOLDER = """
import fcntl, json, sys, time
handle = open(sys.argv[1], "a+")
fcntl.flock(handle, fcntl.LOCK_EX)
handle.seek(0); handle.truncate()
handle.write(json.dumps({"pid": int(sys.argv[2]), "host": sys.argv[3], "start": sys.argv[4]}))
handle.flush()
print("locked", flush=True)
time.sleep(120)
"""


def _hold_lock(out: Path, pid: int, start: str) -> subprocess.Popen:
    import socket

    out.mkdir(parents=True, exist_ok=True)
    proc = subprocess.Popen([sys.executable, "-c", _HOLDER, str(out / ".sweep.lock"), str(pid), socket.gethostname(),
                             start], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_a_stale_lock_whose_owner_is_gone_is_taken_over_with_a_message(tmp_path):
    from crosswind_traci.sweep.engine import _process_start

    spec = load_sweep(_standin_file(tmp_path, [10.0]))
    gone = subprocess.Popen([sys.executable, "-c", "pass"])
    gone.wait()
    holder = _hold_lock(tmp_path / "stale", gone.pid, "1")  # held by a process the dead owner "left"
    try:
        with pytest.warns(RuntimeWarning, match="is gone.*taking the lock over"):
            assert run_sweep(spec, tmp_path / "stale", workers=1, progress=False).complete
    finally:
        holder.kill()
        holder.wait()
    live = _hold_lock(tmp_path / "live", os.getpid(), _process_start(os.getpid()))  # the owner is alive
    try:
        with pytest.raises(ConfigError, match=f"held by pid {os.getpid()}"):
            run_sweep(spec, tmp_path / "live", workers=1, progress=False)
    finally:
        live.kill()
        live.wait()


# ---------------------------------------------------------------------------------------------------------
# interrupted runs are crashes (retried), not failures
def test_a_run_ended_by_sigint_or_sigterm_is_a_crash_and_retried(tmp_path):
    for status in (130, 143):
        outcome = _outcome(status, tmp_path, 60.0)
        assert outcome["state"] == "crashed" and "interrupted" in outcome["error"]
    assert _outcome(1, tmp_path, 60.0)["state"] == "failed"
