"""Policy switching: thresholds with release below them, minimum durations (no SUMO needed)."""
from __future__ import annotations

import math

from crosswind_traci.coupling.rules import Closure, RuleState


def test_rule_switches_on_at_threshold_and_off_below_release_after_min_duration():
    r = RuleState(Closure(threshold_mps=25.0, release_mps=22.0, min_duration_s=600.0))
    assert r.update(24.9, 0.0) is None and not r.active
    assert r.update(25.0, 10.0) is True and r.active
    # below the threshold but above the release: stays on
    assert r.update(23.0, 1000.0) is None and r.active
    # below the release, but the minimum duration has not passed
    assert r.update(21.0, 500.0) is None and r.active
    assert r.update(21.0, 610.0) is False and not r.active
    # a missing reading (before the lagged window exists) changes nothing
    assert r.update(math.nan, 700.0) is None and not r.active
