"""Public API (issue 2, Sec. 3) and bad input."""
import math
import shutil

import numpy as np
import pandas as pd
import pytest

import crosswind_traci as cw
from crosswind_traci.errors import ConfigError
from crosswind_traci.physics import classes
from crosswind_traci.physics.classes import parameters_sha256
from crosswind_traci.physics.fleet import Fleet
from crosswind_traci.physics.stability import linearise
from crosswind_traci.wind import pulse, section


def test_simulate_vehicle_columns_and_classes():
    assert "compact_car" in cw.vehicle_classes()
    df = cw.simulate_vehicle(vehicle="compact_car", speed_kmh=80.0, wind=pulse(20, 0.5, 1.0), duration_s=3.0,
                             driver=True, dt_s=None, wind_angle_deg=90.0)
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == ["t_s", "x_m", "lateral_offset_m", "yaw_angle_deg", "yaw_rate_degps",
                                "steering_wheel_angle_deg", "lateral_accel_mps2", "load_transfer_ratio",
                                "vehicle_load_transfer_ratio", "friction_use", "regime"]
    assert set(df["regime"]) == {"full"}
    assert df["t_s"].iloc[0] == 0.0 and df["t_s"].iloc[-1] == pytest.approx(3.0)
    assert df["lateral_offset_m"].iloc[0] == 0.0
    # the car is pushed right, yaws nose-right (leeward) first, accelerates to the right
    first = df[df.t_s <= 0.8]
    assert first["lateral_accel_mps2"].min() < -0.3 and first["yaw_rate_degps"].min() < -0.5


def test_simulate_vehicle_is_the_fleet_loop():
    # the same inputs through a mixed fleet give bit-identical results for the car (no cross-talk)
    w = section(22.5, 30.0, 15.0)
    df = cw.simulate_vehicle("compact_car", 90.0, w, 4.0, dt_s=0.1)
    classes = ["coach", "compact_car", "light_van"] if "coach" in cw.vehicle_classes() else ["compact_car"] * 3
    f = Fleet()
    s = f.add(classes, 90 / 3.6)
    pts = f.body_sample_points_m(s)
    ys = []
    for k in range(40):
        x = f.x_m[s][:, None] - pts
        wind = np.where(np.isfinite(pts), w(x, k * 0.1), np.nan)
        f.advance(s, 0.1, 90 / 3.6, wind, math.pi / 2)
        ys.append(f.lateral_offset_m[s[1]])
    np.testing.assert_array_equal(np.array(ys), df["lateral_offset_m"].to_numpy()[1:])


def test_gust_front_builds_the_load_up_along_the_body():
    # a section's edge reaches the sample points one after the other: the first ~0.16 s at 90 km/h
    # see a partial load and a nose-leeward yaw moment from the front points
    f = Fleet()
    s = f.add("compact_car", 25.0, x_m=0.0)
    pts = f.body_sample_points_m(s)[0]
    n = int(np.isfinite(pts).sum())
    wind = np.zeros((1, f.sample_points))
    wind[0, 0] = 20.0               # only the front point in the wind
    f.advance(s, 0.05, 25.0, wind, math.pi / 2)
    r_front = f.yaw_rate_radps[s[0]]
    f2 = Fleet()
    s2 = f2.add("compact_car", 25.0)
    wind2 = np.zeros((1, f2.sample_points))
    wind2[0, :n] = 20.0             # uniform
    f2.advance(s2, 0.05, 25.0, wind2, math.pi / 2)
    a_front, a_all = f.lateral_accel_mps2[s[0]], f2.lateral_accel_mps2[s2[0]]
    assert 0 < a_front / a_all < 0.5          # a quarter of the side force (plus the tires' reaction)
    assert r_front < 0                        # nose turned to leeward (right)


@pytest.mark.parametrize("kwargs, field", [
    ({"vehicle": "hovercraft"}, "vehicle"),
    ({"speed_kmh": -5.0}, "speed_kmh"),
    ({"speed_kmh": float("nan")}, "speed_kmh"),
    ({"wind": lambda x, t: np.zeros(3)}, "wind"),
    ({"wind": lambda x, t: np.zeros((2, 2))}, "wind"),
    ({"wind": "strong"}, "wind"),
    ({"driver": "sleepy"}, "driver"),
    ({"dt_s": 0.0}, "dt_s"),
    ({"wind_angle_deg": float("inf")}, "wind_angle_deg"),
])
def test_bad_input_names_argument_value_and_allowed(kwargs, field):
    args = {"vehicle": "compact_car", "speed_kmh": 80.0, "wind": pulse(10, 0, 1), "duration_s": 0.5}
    args.update(kwargs)
    with pytest.raises(ValueError) as exc:
        cw.simulate_vehicle(**args)
    assert isinstance(exc.value, ConfigError)
    assert exc.value.field == field
    assert "allowed" in str(exc.value) and str(exc.value.allowed)
    if field == "vehicle":
        assert "hovercraft" in str(exc.value) and "compact_car" in str(exc.value)


def test_fleet_bad_input():
    f = Fleet()
    s = f.add(["compact_car"] * 2, 20.0)
    with pytest.raises(ConfigError, match="wind_speed_mps"):
        f.advance(s, 0.1, 20.0, np.zeros((2, f.sample_points + 1)), 0.0)
    with pytest.raises(ConfigError, match="speed_mps"):
        f.advance(s, 0.1, [20.0, -1.0], np.zeros((2, f.sample_points)), 0.0)
    nan_wind = np.zeros((2, f.sample_points))
    nan_wind[1, 0] = np.nan          # a point the car uses: refused, never silently zeroed
    with pytest.raises(ConfigError, match="wind_speed_mps"):
        f.advance(s, 0.1, 20.0, nan_wind, 0.0)
    if f.sample_points > 4:          # points past the car's own 4 may be NaN (body_sample_points_m)
        pad = np.zeros((2, f.sample_points))
        pad[:, 4:] = np.nan
        f.advance(s, 0.1, 20.0, pad, 0.0)
        assert np.all(np.isfinite(f.state[s]))
    with pytest.raises(ConfigError, match="vehicle"):
        f.add("tank", 20.0)
    with pytest.raises(ConfigError, match="friction_scale"):
        f.add("compact_car", 20.0, friction_scale=3.0)


def test_fleet_add_remove_reuse_and_shift_reference():
    f = Fleet(capacity=2)
    s = f.add(["compact_car"] * 5, 25.0)      # grows
    assert len(set(s.tolist())) == 5 and f.capacity >= 5
    f.remove(s[:2])
    s2 = f.add("compact_car", 25.0)
    assert s2[0] in s[:2]
    f.state[s[3], 0] = 0.4
    f.shift_reference(s[3:4], 3.6)           # SUMO moved it one lane to the left
    assert f.lateral_offset_m[s[3]] == pytest.approx(0.4 - 3.6)


def test_parameters_hash_changes_with_the_files(tmp_path, monkeypatch):
    h = parameters_sha256()
    assert len(h) == 64 and h == parameters_sha256()
    assert parameters_sha256(extra={"tau_s": 1.0}) != h
    # a copy of the data folder hashes the same; one changed number in an aero curve CSV changes the hash
    copy = tmp_path / "data"
    shutil.copytree(classes.data_dir(), copy)
    csv = copy / "aero" / "compact_car.csv"
    text = csv.read_text(encoding="utf-8")
    assert "1.0,0.045000," in text
    classes.load_vehicle_class.cache_clear()
    classes.load_tire_set.cache_clear()
    try:
        monkeypatch.setattr(classes, "data_dir", lambda: copy)
        assert classes.parameter_files()[0].is_relative_to(copy)
        assert parameters_sha256() == h
        csv.write_text(text.replace("1.0,0.045000,", "1.0,0.034977,", 1), encoding="utf-8")
        classes.load_vehicle_class.cache_clear()
        classes.load_tire_set.cache_clear()
        assert parameters_sha256() != h
    finally:
        monkeypatch.undo()
        classes.load_vehicle_class.cache_clear()
        classes.load_tire_set.cache_clear()
    assert parameters_sha256() == h


def test_trim_with_a_singular_newton_jacobian_is_a_config_error():
    """The empty box truck at 80 km/h in a 41 m/s side wind: the trim's Newton Jacobian turns singular
    (it used to escape as numpy's LinAlgError); it means no steady state, i.e. the ConfigError."""
    f = Fleet()
    with pytest.raises(ConfigError, match="trim_wind_speed_mps"):
        f.add("box_truck_empty", 80.0 / 3.6, trim_wind_speed_mps=41.0)
    assert not f.active.any()
    with pytest.raises(ConfigError, match="wind_mps"):
        linearise(classes.load_vehicle_class("box_truck_empty"), 80.0 / 3.6, wind_mps=41.0)


def test_parameter_files_name_the_aero_sets_own_curve_file(tmp_path, monkeypatch):
    """Without an explicit ``curve_file`` the aero set's CSV is ``<aero set>.csv`` (box_truck.csv for the
    box_truck_empty class), and the hash covers that file, not one named after the vehicle class."""
    vc = classes.load_vehicle_class("box_truck_empty")
    assert vc.aero_curves == "box_truck" and vc.aero.curve_file.endswith("box_truck.csv")
    copy = tmp_path / "data"
    shutil.copytree(classes.data_dir(), copy)
    toml = copy / "aero" / "box_truck.toml"
    lines = toml.read_text(encoding="utf-8").splitlines(keepends=True)
    kept = [ln for ln in lines if not ln.startswith("curve_file")]
    assert len(kept) == len(lines) - 1
    toml.write_text("".join(kept), encoding="utf-8")
    classes.load_vehicle_class.cache_clear()
    classes.load_tire_set.cache_clear()
    try:
        monkeypatch.setattr(classes, "data_dir", lambda: copy)
        files = classes.parameter_files(["box_truck_empty"])
        assert copy / "aero" / "box_truck.csv" in files
        assert all(f.exists() for f in files)
    finally:
        monkeypatch.undo()
        classes.load_vehicle_class.cache_clear()
        classes.load_tire_set.cache_clear()
