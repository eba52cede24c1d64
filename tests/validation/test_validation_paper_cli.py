"""``crosswind validate-paper`` end to end on the reduced grid, and the dynamics benchmark's output format."""
from __future__ import annotations

import io
import json
import math
import re
import runpy
import sys
from contextlib import redirect_stdout
from pathlib import Path

import pandas as pd
import pytest

from crosswind_traci import cli
from crosswind_traci.physics.classes import parameters_sha256
from crosswind_traci.physics.driver import default_driver

REPO = Path(__file__).resolve().parents[2]
EXPECTED_FILES = {
    "fig4_max_yaw_rate.csv": {"speed_kmh", "wind_mps", "max_yaw_rate_degps"},
    "fig4_lateral_displacement.csv": {"speed_kmh", "t_s", "lateral_offset_m"},
    "fig7_first_peak.csv": {"condition", "phase", "first_peak_s"},
    "fig12_responses.csv": {"speed_kmh", "wind_mps", "max_deviation_m", "max_yaw_angle_deg"},
    "fig12_protrusion.csv": {"speed_kmh", "protrusion_wind_mps"},
    "fig12_protrusion_per_phase.csv": {"speed_kmh", "phase", "protrusion_wind_mps"},
    "fig14_series.csv": {"ramp_m", "t_s", "x_m", "wind_mps", "lateral_offset_m"},
    "fig14_max_deviation.csv": {"ramp_m", "max_deviation_m"},
    "comparison.csv": {"quantity", "unit", "reported", "simulated", "gap", "tolerance", "agrees"},
}
PNGS = ("fig4.png", "fig7.png", "fig12.png", "fig14.png", "comparison.png")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    buf = io.StringIO()
    with redirect_stdout(buf):
        code = cli.main(["validate-paper", "--out", str(out), "--quick"])
    return code, out, buf.getvalue()


def test_validate_paper_writes_every_file(quick_run):
    code, out, log = quick_run
    assert code == 0
    for name, columns in EXPECTED_FILES.items():
        df = pd.read_csv(out / name)
        assert len(df) > 0 and columns <= set(df.columns), name
    for name in PNGS:
        data = (out / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["files"]) >= set(EXPECTED_FILES) | set(PNGS) | {"summary.json"}
    # a progress indication: one numbered line per task
    steps = re.findall(r"validate-paper \[\s*(\d+)/(\d+)\]", log)
    assert steps and int(steps[-1][0]) == int(steps[-1][1]) >= 10


def test_summary_has_every_key_and_the_parameter_hash(quick_run):
    _, out, _ = quick_run
    s = json.loads((out / "summary.json").read_text())
    assert s["tau_s"] == default_driver("compact_car").preview_time_s == s["driver"]["preview_time_s"]
    assert re.fullmatch(r"[0-9a-f]{64}", s["parameters_sha256"])
    assert s["parameters_sha256"] == parameters_sha256(["compact_car"])
    assert set(s["fig12_protrusion_wind_mps"]) == {"80", "100", "120"}
    assert set(s["fig14_max_deviation_m"]) == {"50", "100", "300", "500"}
    values = [*s["fig12_protrusion_wind_mps"].values(), *s["fig14_max_deviation_m"].values(),
              s["fig7_first_peak_s"], s["fig7_first_peak_section_s"]]
    assert all(isinstance(v, float) and math.isfinite(v) and v > 0 for v in values)
    # the hashed files are the compact car's class, tire and aero files and the driver file
    assert any(f.endswith("vehicles/compact_car.toml") for f in s["parameter_files"])
    assert any(f.startswith("data/drivers/") for f in s["parameter_files"])


def test_tables_agree_with_summary(quick_run):
    _, out, _ = quick_run
    s = json.loads((out / "summary.json").read_text())
    prot = pd.read_csv(out / "fig12_protrusion.csv")
    for row in prot.itertuples():
        assert s["fig12_protrusion_wind_mps"][f"{row.speed_kmh:.0f}"] == pytest.approx(row.protrusion_wind_mps,
                                                                                       rel=1e-5)
    per_phase = pd.read_csv(out / "fig12_protrusion_per_phase.csv")
    mean = per_phase.groupby("speed_kmh")["protrusion_wind_mps"].mean()
    for v, value in mean.items():
        assert value == pytest.approx(s["fig12_protrusion_wind_mps"][f"{v:.0f}"], rel=1e-5)
    peaks = pd.read_csv(out / "fig7_first_peak.csv").groupby("condition")["first_peak_s"].mean()
    assert peaks["pulse"] == pytest.approx(s["fig7_first_peak_s"], rel=1e-5)
    assert peaks["real_car"] == pytest.approx(s["fig7_first_peak_section_s"], rel=1e-5)
    assert peaks["section"] == pytest.approx(s["fig7_first_peak_section_table1_s"], rel=1e-5)
    comp = pd.read_csv(out / "comparison.csv")
    row = comp[comp["key"] == "fig12_protrusion_80"].iloc[0]
    assert float(row["reported"]) == 22.0
    assert float(row["gap"]) == pytest.approx(s["fig12_protrusion_wind_mps"]["80"] - 22.0, rel=1e-5)


def test_bad_arguments_are_refused(tmp_path, capsys):
    assert cli.main(["validate-paper", "--out", str(tmp_path / "x"), "--phases", "0"]) == 1
    assert "--phases" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli.main(["validate-paper"])                     # --out is required (argparse exits with 2)


def test_bench_dynamics_quick_prints_the_json_last(monkeypatch):
    path = REPO / "benchmarks" / "bench_dynamics.py"
    monkeypatch.setattr(sys, "argv", [str(path), "--quick"])
    buf = io.StringIO()
    with redirect_stdout(buf), pytest.raises(SystemExit) as exit_info:
        runpy.run_path(str(path), run_name="__main__")
    assert exit_info.value.code == 0
    lines = buf.getvalue().strip().splitlines()
    assert len(lines) > 3
    result = json.loads(lines[-1])
    assert set(result["vehicle_seconds_per_s"]) == {"30", "1000", "10000"}
    assert all(v > 0 for v in result["vehicle_seconds_per_s"].values())
    assert result["dt_s"] > 0
    # the step-error targets of the integrator (bench_dynamics: etd2 at 0.1 s against RK4 at 2 ms on the
    # Fig. 12 cases; measured 1.4e-4 and 3.1e-3, deterministic, --quick shortens only the throughput runs)
    assert 0 <= result["peak_offset_error"] < 5e-3 and 0 <= result["peak_yaw_rate_error"] < 1e-2
