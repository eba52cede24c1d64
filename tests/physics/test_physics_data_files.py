"""Broken data files are refused with a ConfigError that names the file, the field, the value and what is
allowed (vehicle class, tire set and driver files; the checks of crosswind_traci/_toml.py)."""
import shutil

import pytest

from crosswind_traci.errors import ConfigError
from crosswind_traci.physics import classes, driver


def _clear_caches():
    for f in (classes.load_vehicle_class, classes.load_tire_set, driver._driver_file, driver.class_driver_names,
              driver.default_driver):
        f.cache_clear()


@pytest.fixture
def data_copy(tmp_path, monkeypatch):
    """A copy of the shipped data folder that the loaders read instead (caches cleared before and after)."""
    copy = tmp_path / "data"
    shutil.copytree(classes.data_dir(), copy)
    _clear_caches()
    monkeypatch.setattr(classes, "data_dir", lambda: copy)
    monkeypatch.setattr(driver, "data_dir", lambda: copy)
    yield copy
    monkeypatch.undo()
    _clear_caches()


def _edit(path, old, new):
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


@pytest.mark.parametrize("old,new,field,allowed", [
    ("mass_kg = 1100.0", 'mass_kg = "heavy"', "vehicle.mass_kg", "a number"),
    ("mass_kg = 1100.0", "mass_kg = -1100.0", "vehicle.mass_kg", "(0.0, inf]"),
    ('calibration = "paper"', 'calibration = "guessed"', "vehicle.calibration", "paper, extrapolated"),
    ("wind_sample_points = ", "wind_sample_points = 0 #", "vehicle.wind_sample_points", "[1, 64]"),
    ("caster_trail_m = ", "caster_trail_m = -0.01 #", "steering.caster_trail_m", "[0.0, inf]"),
    ('"vehicle.mass_kg" = "seed paper Table 1"', "", 'sources."vehicle.mass_kg"', "[sources]"),
    ("[vehicle]", "[vehicle", "(TOML syntax)", "valid TOML"),
])
def test_broken_vehicle_file_names_file_field_and_allowed(data_copy, old, new, field, allowed):
    path = data_copy / "vehicles" / "compact_car.toml"
    _edit(path, old, new)
    with pytest.raises(ConfigError) as exc:
        classes.load_vehicle_class("compact_car")
    assert exc.value.field == field and exc.value.file == str(path)
    assert allowed in exc.value.allowed


def test_broken_tire_file_names_file_and_field(data_copy):
    path = data_copy / "tires" / "pacejka2012_205_60r15.toml"
    _edit(path, "symmetric = true", 'symmetric = "yes"')
    with pytest.raises(ConfigError) as exc:
        classes.load_tire_set("pacejka2012_205_60r15")
    assert exc.value.field == "tire.symmetric" and exc.value.file == str(path)
    assert exc.value.allowed == "true or false"


def test_broken_driver_file_names_file_and_field(data_copy):
    path = data_copy / "drivers" / "coach.toml"
    _edit(path, "gain_scale = 1.75", "gain_scale = 1.75\nreaction_time_s = 0.4")
    with pytest.raises(ConfigError) as exc:
        driver.default_driver("coach")
    assert exc.value.field == "driver.reaction_time_s" and exc.value.file == str(path)
    assert "gain_scale" in exc.value.allowed
    _edit(path, "reaction_time_s = 0.4", "")
    _edit(path, '"driver.gain_scale" = ', '"driver.gain" = ')
    driver._driver_file.cache_clear()
    with pytest.raises(ConfigError, match="sources") as exc:
        driver.default_driver("coach")
    assert exc.value.file == str(path)
