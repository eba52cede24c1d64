"""The report says the scenario it was given: on the test track nothing names the default network, and the
executive summary comes first with its bracketed (or red) readings, the rule and the practice comparison."""
import re
from pathlib import Path

import pandas as pd

from crosswind_traci.network import NETS_DIR
from crosswind_traci.studies import demo
from crosswind_traci.studies.facts import scenario_facts

TEST_TRACK = NETS_DIR / "test_track" / "scenario.toml"
#: what only the default network's report may say (its names, length, structures, anemometer, files)
DEFAULT_NETWORK = (r"expressway-peak-storm", r"sumo_nets/expressway", r"12\.6 km", r"suspension bridge",
                   r"default expressway", r"bridge_midspan", r"two towers", r"5-min warm-up",
                   r"\bon expressway\b", r"\bexpressway:")


def _text(html: str) -> str:
    """The report's visible text (images and tags dropped)."""
    return re.sub(r"<[^>]+>", " ", re.sub(r'src="data:[^"]+"', "", html))


def test_no_report_text_names_the_default_network_on_another_scenario(tmp_path, capsys):
    assert demo.main(["--out", str(tmp_path), "--scenario", str(TEST_TRACK), "--standin", "--no-progress",
                      "--workers", "2", "--counted", "60"]) == 0
    printed = capsys.readouterr().out
    text = _text((tmp_path / "report.html").read_text())
    for pattern in DEFAULT_NETWORK:
        assert not re.search(pattern, text), f"the test-track report says {pattern!r}"
        assert not re.search(pattern, printed), f"the demo prints {pattern!r} on the test track"
    facts = scenario_facts(TEST_TRACK)
    assert facts.scenario_name == "test-track" and "test-track" in text and "test_track" in text
    assert f"{facts.length_km:.1f} km" in text  # its length
    assert "60 s counted" in text and "warm-up of 0 s" in text  # its durations, from the runs
    # the executive summary comes first: before the risk curves' section, with its three parts
    front = text.index("Summary for the operator")
    assert front < text.index("Risk curves") and front < text.index("Characteristic wind curves")
    for part in ("At what wind", "Which rule", "Does the model agree with practice?", "Recommended rule:"):
        assert part in text
    assert "Recommended rule:" in printed and "Against practice" in printed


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
