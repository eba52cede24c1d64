"""The executive summary: unbracketed answers in red, the summary box before the body. (The whole report on
the test track, and that it never names the default network: test_studies_pipeline.py.)"""
import dataclasses
from pathlib import Path

import pandas as pd

from crosswind_traci.network import NETS_DIR
from crosswind_traci.studies.facts import scenario_facts

TEST_TRACK = NETS_DIR / "test_track" / "scenario.toml"


def test_summary_marks_unbracketed_answers_in_red(tmp_path):
    from crosswind_traci.studies.report import Report
    from crosswind_traci.studies.summary import add_summary

    readings = pd.DataFrame({"vehicle_class": ["van"], "lane exit (protrusion)": ["not bracketed: below 5 m/s"]})
    tables = {"readings": readings, "not_bracketed": readings, "rule": None, "open": None,
              "practice": pd.DataFrame({"vehicle_class": ["van"]}), "unrestricted": pd.DataFrame()}
    r = Report("t")
    add_summary(r, tables, facts=scenario_facts(TEST_TRACK), design_text="", tolerable_per_mvkm=10.0)
    r.paragraph("body")
    html = r.write(tmp_path / "r.html").read_text()
    assert '<td class="bad">not bracketed: below 5 m/s</td>' in html
    assert html.index('class="front"') < html.index("<p>body</p>")
    assert Path(tmp_path / "r.html").stat().st_size > 0


def test_a_bracketing_sweep_run_again_resumes_with_its_added_lower_winds(tmp_path):
    """run_bracketed adds lower U10 to its sweep; the same study run again into the same folder starts from
    those additions (read back from plan.json), so the sweep engine resumes it instead of refusing it as
    another sweep."""
    import json

    from crosswind_traci.studies.risk_study import RiskDesign, earlier_additions

    design = RiskDesign(u10_mps=(10.0, 15.0), directions_deg=(0.0, 90.0), limit_policies=(), replicates=1,
                        end_s=420.0)
    assert earlier_additions(design, tmp_path) == design  # no plan yet
    extended = dataclasses.replace(design, lower_u10_mps=((0.0, 5.0),))
    plan = {"runs": [{"run_id": r.run_id, "parameters": r.parameters} for r in extended.spec().runs]}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    again = earlier_additions(design, tmp_path)
    assert again.lower_u10_mps == ((0.0, 5.0),)
    assert {r.run_id for r in again.spec().runs} == {r["run_id"] for r in plan["runs"]}
