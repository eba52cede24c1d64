"""The study pipeline end to end on SUMO-free stand-in runs, on the second network (the test track): sweep ->
risk curves -> closure study -> report.html (self-contained), which says the scenario it was given and shows
its executive summary first. Checks the plumbing, not the physics."""
import base64
import re

import pandas as pd
import pytest

from crosswind_traci.network import NETS_DIR
from crosswind_traci.studies import demo
from crosswind_traci.studies.facts import scenario_facts
from crosswind_traci.studies.report import Report

TEST_TRACK = NETS_DIR / "test_track" / "scenario.toml"
#: what only the default network's report may say (its names, length, structures, anemometer, files)
DEFAULT_NETWORK = (r"expressway-peak-storm", r"sumo_nets/expressway", r"12\.6 km", r"suspension bridge",
                   r"default expressway", r"bridge_midspan", r"two towers", r"5-min warm-up", r"\bon expressway\b",
                   r"\bexpressway:")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert demo.main(["--out", str(out), "--scenario", str(TEST_TRACK), "--standin", "--no-progress",
                          "--workers", "2", "--counted", "60"]) == 0
    return out, buf.getvalue(), (out / "report.html").read_text()


def _text(html: str) -> str:
    """The report's visible text (images and tags dropped)."""
    return re.sub(r"<[^>]+>", " ", re.sub(r'src="data:[^"]+"', "", html))


def test_demo_pipeline_on_stand_in_runs_writes_a_self_contained_report(run):
    out, printed, text = run
    assert f"report: {(out / 'report.html').resolve()}" in printed
    assert "Demonstration, not for decisions" in text and "STAND-IN RUNS" in text
    assert "upper bounds" in text and "extrapolated" in text  # the standing caveats
    assert not re.search(r'src="(?!data:)', text)  # no external resources
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    assert len(images) >= 5 and all(base64.b64decode(i)[:8] == b"\x89PNG\r\n\x1a\n" for i in images)
    curves = pd.read_csv(out / "risk" / "risk_curves.csv")
    # zero counts keep finite upper bounds; every rate lies inside its interval
    ok = curves["vehicle_km"] > 0
    assert (curves.loc[ok, "rate_per_mvkm_lo"] <= curves.loc[ok, "rate_per_mvkm"]).all()
    assert (curves.loc[ok, "rate_per_mvkm"] <= curves.loc[ok, "rate_per_mvkm_hi"]).all()
    assert (curves.loc[ok & (curves["count"] == 0), "rate_per_mvkm_hi"] > 0).all()
    assert set(curves["wind_direction_deg"]) == {0.0, 90.0, 180.0, 270.0}  # the four quadrants
    policies = pd.read_csv(out / "closure" / "policies_weibull.csv")
    open_row = policies.set_index("policy").loc["open"]
    assert open_row["closure_hours_per_year"] == 0 and not open_row["dominated"]
    assert (policies["conflict_contact_per_year"] <= open_row["conflict_contact_per_year"] + 1e-9).all()
    assert (policies["incidents_per_year_lo"] <= policies["incidents_per_year"]).all()
    tol = pd.read_csv(out / "risk" / "tolerable_readings.csv")
    assert set(tol["status_central"]) <= {"bracketed", "not_bracketed", "not_reached", "no_data"}


def test_no_report_text_names_the_default_network_on_another_scenario(run):
    out, printed, html = run
    text = _text(html)
    for pattern in DEFAULT_NETWORK:
        assert not re.search(pattern, text), f"the test-track report says {pattern!r}"
        assert not re.search(pattern, printed), f"the demo prints {pattern!r} on the test track"
    facts = scenario_facts(TEST_TRACK)
    assert facts.scenario_name == "test-track" and "test-track" in text and "test_track" in text
    assert f"{facts.length_km:.1f} km" in text  # its length
    assert "60 s counted" in text and "warm-up of 0 s" in text  # its durations, from the runs


def test_the_executive_summary_comes_first_and_is_printed(run):
    _, printed, html = run
    text = _text(html)
    front = text.index("Summary for the operator")
    assert front < text.index("Risk curves") and front < text.index("Characteristic wind curves")
    for part in ("At what wind", "Which rule", "Does the model agree with practice?", "Recommended rule:"):
        assert part in text
    assert "Recommended rule:" in printed and "Against practice" in printed and "lane exit (protrusion)" in printed


def test_report_escapes_text_and_marks_infinite_values(tmp_path):
    r = Report("<title>")
    r.paragraph("a < b & c").table(pd.DataFrame({"x": [float("inf"), float("nan"), 1.5]}), "t")
    html = r.write(tmp_path / "r.html").read_text()
    assert "&lt;title&gt;" in html and "a &lt; b &amp; c" in html and "&infin;" in html


def test_report_headers_carry_units_and_currency():
    from crosswind_traci.studies.report import column_label

    assert column_label("reading_central_mps") == "reading central [m/s]"
    assert column_label("cost_per_year_hi", "JPY") == "cost, 95 % high [JPY/year]"
    assert column_label("closure_hours_per_year") == "closure [h/year]"
    assert column_label("capital_cost", "EUR") == "capital cost [EUR]"
