"""Run ids and seeds do not depend on where a sweep's files lie (file-valued parameters count by content):
a finished sweep folder copied elsewhere with its sweep file and layout files resumes there re-running
nothing; a layout whose content changed is a new run."""
from __future__ import annotations

import shutil
import textwrap
import tomllib
from pathlib import Path

import pandas as pd
import pytest

from crosswind_traci.sweep import dataset
from crosswind_traci.sweep.engine import run_sweep
from crosswind_traci.sweep.scenario import dumps_toml
from crosswind_traci.sweep.spec import file_digest, load_sweep

ROOT = Path(__file__).resolve().parents[2]
TRACK = ROOT / "sumo_nets" / "test_track"


def _study(folder: Path, *, fixed: str = "end_s = 40.0") -> Path:
    """A study folder: sweep.toml and two layout site files of the test track (relative to it)."""
    site = tomllib.loads((TRACK / "test_track.site.toml").read_text())
    site["site"]["network"] = str(TRACK / site["site"]["network"])  # as studies.barriers writes them
    (folder / "layouts").mkdir(parents=True)
    (folder / "layouts" / "open.site.toml").write_text("# no barrier\n" + dumps_toml(site))
    site["feature"].append({"name": "fence", "kind": "barrier", "carriageway": "forward", "edge": "TT_runin",
                            "pos_m": 500.0, "length_m": 1000.0, "porosity": 0.3})
    (folder / "layouts" / "fence.site.toml").write_text("# a 1 km fence\n" + dumps_toml(site))
    sweep = folder / "sweep.toml"
    sweep.write_text(textwrap.dedent(f"""
        [sweep]
        name = "relocation"
        scenario = "{TRACK / 'scenario.toml'}"
        max_retries = 1
        timeout_s = 300
        [fixed]
        {fixed}
        [grid]
        barrier_layout = ["layouts/open.site.toml", "layouts/fence.site.toml"]
        """))
    return sweep


def test_ids_and_seeds_follow_content_not_location(tmp_path):
    a = load_sweep(_study(tmp_path / "a"))
    shutil.copytree(tmp_path / "a", tmp_path / "elsewhere" / "b")
    b_file = tmp_path / "elsewhere" / "b" / "sweep.toml"
    b = load_sweep(b_file)
    assert [r.run_id for r in a.runs] == [r.run_id for r in b.runs] and len(a.runs) == 2
    assert [r.seed for r in a.runs] == [r.seed for r in b.runs]
    # the runs read the files of their own folder (absolute paths, relative to the sweep file)
    assert all(r.parameters["barrier_layout"].startswith(str(tmp_path / "elsewhere" / "b")) for r in b.runs)
    # comments do not count, content does
    fence = tmp_path / "elsewhere" / "b" / "layouts" / "fence.site.toml"
    before = file_digest(fence)
    fence.write_text("# another comment\n" + fence.read_text())
    assert file_digest(fence) == before
    fence.write_text(fence.read_text().replace("porosity = 0.3", "porosity = 0.5"))
    c = load_sweep(b_file)
    assert c.runs[0].run_id == a.runs[0].run_id and c.runs[1].run_id != a.runs[1].run_id


def test_a_site_files_network_counts_by_content(tmp_path):
    """A layout file names its network by absolute path: moving the network file changes nothing, changing
    the network does."""
    net = tmp_path / "n1" / "test_track.net.xml"
    net.parent.mkdir()
    net.write_bytes((TRACK / "test_track.net.xml").read_bytes())
    site = tomllib.loads((TRACK / "test_track.site.toml").read_text())
    site["site"]["network"] = str(net)
    f1 = tmp_path / "one.site.toml"
    f1.write_text(dumps_toml(site))
    moved = tmp_path / "n2" / "test_track.net.xml"
    moved.parent.mkdir()
    moved.write_bytes(net.read_bytes())
    site["site"]["network"] = str(moved)
    f2 = tmp_path / "two.site.toml"
    f2.write_text(dumps_toml(site))
    assert file_digest(f1) == file_digest(f2)
    moved.write_bytes(net.read_bytes() + b"\n<!-- changed -->\n")
    assert file_digest(f1) != file_digest(f2)


@pytest.mark.sumo
def test_a_finished_sweep_copied_elsewhere_resumes_without_re_running(tmp_path):
    """Real `crosswind run` subprocesses on the test track (two 40-s runs, with the perturbation keys set so
    that they are exercised through the sweep too); the copy then resumes with nothing to do."""
    fixed = ('end_s = 40.0\nwind_speed_mps = 25.0\naero_coefficient_scale = 0.9\nshelter_factor_scale = 0.8\n'
             'vehicle_mix = { compact_car = 0.6, coach = 0.4 }')
    sweep = _study(tmp_path / "study", fixed=fixed)
    first = run_sweep(load_sweep(sweep), tmp_path / "study" / "out", workers=2, progress=False)
    assert first.complete and first.executed == 2, first.completeness
    shutil.copytree(tmp_path / "study", tmp_path / "moved" / "study")
    shutil.rmtree(tmp_path / "study")  # the old location is gone
    moved = tmp_path / "moved" / "study"
    again = run_sweep(load_sweep(moved / "sweep.toml"), moved / "out", workers=2, progress=False)
    assert again.complete and again.executed == 0 and again.skipped_done == 2, again.completeness
    runs = pd.read_parquet(moved / "out" / "dataset" / "runs.parquet")
    assert set(runs["state"]) == {"done"}
    assert all(p.startswith(str(moved)) for p in runs["param_barrier_layout"])  # current paths recorded
    ex = dataset.read_table(moved / "out", "exposure")
    assert set(ex["vehicle_class"]) <= {"compact_car", "coach"} and len(ex) > 0  # the sweep's vehicle mix
