"""Events in the physics core as docs/glossary.md ("Events") defines them: wheel lift and friction saturation
are simulated through; only the vehicle's load transfer ratio >= 1 held 0.5 s (lift-off) or an axle at its
friction limit held 0.5 s (sideslip) is an incident that takes the vehicle out of the physics."""
import math
from dataclasses import replace

import numpy as np
import pytest

from crosswind_traci.physics import columns as C
from crosswind_traci.physics.driver import default_driver
from crosswind_traci.physics.fleet import Fleet
from crosswind_traci.physics.incidents import INCIDENT_HOLD_S, LTR_WARNING_LEVEL, SLIDE_FRACTION, WHEEL_LIFT_LTR
from crosswind_traci.physics.simulate import COLUMNS, simulate_vehicle


def _gust_run(cls, speed_kmh, mean, gust, duration_s, total_s=6.0, angle=math.pi / 2, phases=1):
    """Trimmed in ``mean``, a gust to ``gust`` from t = 1 s for ``duration_s``, 0.1 s coupling steps; the
    per-call event quantities of every vehicle (rows: calls, columns: driver phases)."""
    d = default_driver(cls)
    f = Fleet()
    s = f.add([cls] * phases, speed_kmh / 3.6, driver=[replace(d, phase=k / phases) for k in range(phases)],
              trim_wind_speed_mps=mean, trim_wind_angle_rad=angle)
    out = {k: [] for k in ("axle", "vehicle", "friction", "hold", "status", "y")}
    for k in range(int(round(total_s / 0.1))):
        t = k * 0.1
        w = gust if 1.0 <= t < 1.0 + duration_s else mean
        f.advance(s, 0.1, np.full(phases, speed_kmh / 3.6), np.full((phases, f.sample_points), w),
                  np.full(phases, angle))
        out["axle"].append(f.peak_axle_ltr[s].copy())
        out["vehicle"].append(f.peak_vehicle_ltr[s].copy())
        out["friction"].append(f.friction_use[s].copy())
        out["hold"].append(f.lift_hold_s[s].copy())
        out["status"].append(f.status[s].copy())
        out["y"].append(f.lateral_offset_m[s].copy())
    return f, s, {k: np.array(v) for k, v in out.items()}


def test_levels_are_the_glossarys():
    assert (LTR_WARNING_LEVEL, WHEEL_LIFT_LTR, INCIDENT_HOLD_S) == (0.9, 1.0, 0.5)
    assert 0.9 < SLIDE_FRACTION < 1.0


def test_short_wheel_lift_recovers_and_is_no_incident():
    # empty box truck, 80 km/h, trimmed in 15 m/s, a 0.7 s gust to 30 m/s: the front axle's windward wheels
    # lift (axle LTR 1 at the sub-step ends of ~0.2 s) while the vehicle's LTR stays ~0.78: a warning
    f, s, r = _gust_run("box_truck_empty", 80.0, 15.0, 30.0, 0.7)
    lifted_calls = int((r["axle"][:, 0] >= WHEEL_LIFT_LTR).sum())
    assert 1 <= lifted_calls <= 3
    assert r["vehicle"].max() < 1.0 and r["hold"].max() == 0.0
    assert f.regime(s)[0] == "full" and f.incident[s][0] == 0 and np.isnan(f.incident_time_s[s][0])
    assert r["axle"][-1, 0] < LTR_WARNING_LEVEL        # back on all wheels, still simulated


def test_vehicle_on_one_side_shorter_than_the_hold_recovers():
    # a 0.7 s gust to 38 m/s puts the whole vehicle on its leeward wheels (vehicle LTR 1) for 0.3 s:
    # shorter than the 0.5 s hold, so the vehicle is steered back and stays in the physics
    f, s, r = _gust_run("box_truck_empty", 80.0, 15.0, 38.0, 0.7)
    assert 0.2 <= r["hold"].max() < INCIDENT_HOLD_S
    assert f.regime(s)[0] == "full" and not f.frozen[s][0]
    assert r["vehicle"][-1, 0] < 0.8


def test_vehicle_ltr_held_for_the_hold_is_a_lift_off():
    # the same gust held 2 s: the vehicle LTR stays at 1 from t ~1.4 s; at the fifth consecutive sub-step
    # end (0.5 s held) the vehicle is a lift-off and leaves the physics, frozen
    f, s, r = _gust_run("box_truck_empty", 80.0, 15.0, 38.0, 2.0)
    first = int(np.flatnonzero(r["vehicle"][:, 0] >= 1.0)[0])
    assert f.regime(s)[0] == "lifted" and f.incident[s][0] == C.LIFTED
    t_onset = (first + 1) * 0.1
    assert f.incident_time_s[s][0] == pytest.approx(t_onset + INCIDENT_HOLD_S - 0.1, abs=1e-9)
    frozen_from = int(np.flatnonzero(r["status"][:, 0] == C.LIFTED)[0])
    assert np.all(r["y"][frozen_from:, 0] == r["y"][frozen_from, 0])          # state held


def test_friction_limit_held_is_a_sideslip():
    # 60 m/s side-on on the laden truck: the tires slide (past the force's peak) and it is a sideslip
    f, s, r = _gust_run("box_truck_laden", 100.0, 0.0, 60.0, 4.0)
    assert f.regime(s)[0] == "sideslip" and f.incident[s][0] == C.SIDESLIP
    assert r["friction"].max() >= SLIDE_FRACTION
    assert f.slide_hold_s[s][0] >= INCIDENT_HOLD_S - 1e-9


def test_event_quantities_are_mirror_symmetric():
    # 90 vs 270 deg: the LTRs, the friction use and the holds are the same (docs/glossary.md, mirror symmetry)
    _, _, a = _gust_run("box_truck_empty", 80.0, 15.0, 38.0, 0.7, total_s=3.0, phases=2)
    _, _, b = _gust_run("box_truck_empty", 80.0, 15.0, 38.0, 0.7, total_s=3.0, angle=3 * math.pi / 2, phases=2)
    for k in ("axle", "vehicle", "friction", "hold"):
        np.testing.assert_allclose(a[k], b[k], rtol=0, atol=1e-9, err_msg=k)
    np.testing.assert_allclose(a["y"], -b["y"], rtol=0, atol=1e-9)


def test_deck_gust_decays_without_any_event():
    # the compact car at 100 km/h trimmed in the deck's 27.7 m/s mean, a 3-s gust to 45 m/s, 8 driver
    # phases: a large excursion (a 17 m/s gust increment), no LTR warning, no friction limit, and the
    # motion decays instead of a growing limit cycle (late amplitude 0.04-0.07 m after 25 s)
    f, s, r = _gust_run("compact_car", 100.0, 27.7, 45.0, 3.0, total_s=40.0, phases=8)
    assert np.all(f.regime(s) == "full")
    assert r["axle"].max() < LTR_WARNING_LEVEL and r["friction"].max() < SLIDE_FRACTION
    t = np.arange(1, r["y"].shape[0] + 1) * 0.1
    mid = np.abs(r["y"][(t > 10) & (t < 25)]).max(axis=0)
    late = np.abs(r["y"][t > 25]).max(axis=0)
    assert np.all(late < 0.1) and np.all(late < 0.2 * mid)


def test_simulate_vehicle_columns_carry_the_event_quantities():
    assert {"vehicle_load_transfer_ratio", "friction_use", "regime"} <= set(COLUMNS)
    df = simulate_vehicle("box_truck_empty", 80.0, wind=lambda x, t: np.full(np.shape(x), 38.0 if t >= 1.0 else 0.0),
                          duration_s=3.0, dt_s=0.05)
    assert set(df["regime"]) <= {"full", "lifted", "sideslip"}
    assert (df["vehicle_load_transfer_ratio"] <= df["load_transfer_ratio"] + 1e-12).all()
    assert df["friction_use"].between(0.0, 1.0).all()
