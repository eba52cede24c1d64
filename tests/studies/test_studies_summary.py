"""The executive summary: unbracketed answers in red, the summary box before the body. (The whole report on
the test track, and that it never names the default network: test_studies_pipeline.py.)"""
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
