"""A risk-curve CSV read back for the closure study: a missing or garbage file is an error naming the file
and the column, and `analysis/closure_thresholds.py --curves` says so without a traceback (issue 12)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.studies.risk_curves_file import read_risk_curves

ROOT = Path(__file__).resolve().parents[2]
GOOD = pd.DataFrame({"vehicle_class": ["coach"], "event_type": ["protrusion"], "reading_lo_mps": [20.0],
                     "reading_hi_mps": [22.0], "count": [3], "rate_per_mvkm": [12.5]})


@pytest.mark.parametrize("content, field", [
    (None, "--curves"),                                            # missing
    (b"", "(file)"),                                               # empty
    (b"\xff\xfe\x00garbage\x00\x81", "(file)"),                   # not text
    (b"a,b\n1,2\n", "vehicle_class"),                              # another table
    (GOOD.assign(count=["many"]).to_csv(index=False).encode(), "count"),  # not numbers
])
def test_missing_or_garbage_curves_name_the_file_and_column(tmp_path, content, field):
    path = tmp_path / "risk_curves.csv"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ConfigError) as info:
        read_risk_curves(path)
    assert info.value.field == field and str(path) in str(info.value)


def test_good_curves_are_read_and_the_script_refuses_bad_ones_in_one_line(tmp_path):
    GOOD.to_csv(tmp_path / "good.csv", index=False)
    pd.testing.assert_frame_equal(read_risk_curves(tmp_path / "good.csv"), GOOD, check_dtype=False)
    (tmp_path / "bad.csv").write_text("a,b\n1,2\n")
    run = subprocess.run([sys.executable, str(ROOT / "analysis" / "closure_thresholds.py"), "--curves",
                          str(tmp_path / "bad.csv"), "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert run.returncode == 2 and "Traceback" not in run.stderr and "vehicle_class" in run.stderr
