"""The coupling's compiled fast paths give the numpy paths' results to the last bit.

- ``WindField.body_point_speeds_mps`` (one compiled pass over every body point) equals ``speed_mps`` at the
  used points, NaN elsewhere, on the expressway site (barriers, tunnels, both carriageways, clipping past
  the ends), with and without turbulence; ``point_values_mps`` equals ``local_mean_mps`` /
  ``expected_gust_mps``.
- ``ZoneMap.locate_rows`` (compiled) equals ``ZoneMap.locate`` (zone ends included).
- ``exposure._exposure_keys`` equals the exposure key formula written in numpy.
- ``Fleet`` checks a driver's stability once per (class, driver without its phase), and never caches a
  failure; ``Fleet.prepare`` does what the first ``add`` of a class would.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from crosswind_traci.coupling import exposure as E
from crosswind_traci.coupling.windsource import FieldWind
from crosswind_traci.coupling.zones import GustZone, ZoneMap
from crosswind_traci.errors import ConfigError
from crosswind_traci.network import load_network_site
from crosswind_traci.physics import Fleet
from crosswind_traci.physics import fleet as fleet_module
from crosswind_traci.physics.driver import default_driver
from crosswind_traci.wind.field import KIND_GUST, KIND_MEAN, WindField


@pytest.fixture(scope="module")
def site():
    return load_network_site("expressway")


def _vehicles(site, n, rng):
    """Random vehicles: carriageway, front-bumper chainage (a few metres past both ends too), sample points
    behind the bumper (4 or 12 of them, NaN past a class's own) and heights around the barriers' (~1-3 m)."""
    cw = rng.integers(0, len(site.carriageways), n)
    length = np.array([c.length_m for c in site.carriageways])
    chain = rng.uniform(-20.0, length[cw] + 20.0)
    points = np.full((n, 12), np.nan)
    for r, k in enumerate(rng.choice([4, 12], n)):
        points[r, :k] = np.sort(rng.uniform(0.0, 12.0, k))
    height = rng.choice([0.7, 1.2, 1.6, 2.5, 3.5], n)
    return cw, chain, points, height


@pytest.mark.parametrize("turbulent", [True, False])
def test_compiled_body_point_speeds_equal_the_numpy_path(site, turbulent):
    field = WindField(site, u10_mps=20.0, direction_from_deg=30.0, seed=3, duration_s=30.0,
                      turbulence_intensity=0.15, turbulence=turbulent)
    wind = FieldWind(field, site)
    rng = np.random.default_rng(5)
    cw, chain, points, height = _vehicles(site, 800, rng)
    used = ~np.isnan(points)
    row = np.nonzero(used)[0]
    for t in (0.0, 7.35, 29.95):
        expected = np.full(points.shape, np.nan)
        expected[used] = wind.speed_mps(cw[row], (chain[:, None] - points)[used], t, height[row])
        got = wind.body_point_speeds_mps(cw, chain, points, t, height)
        assert np.array_equal(np.isnan(got), ~used)
        assert np.array_equal(got[used], expected[used])      # bit for bit
        assert np.ptp(expected[used]) > 5.0                    # not a trivial field (features, gusts)


def test_compiled_point_values_equal_local_mean_and_expected_gust(site):
    field = WindField(site, u10_mps=25.0, direction_from_deg=350.0, seed=1, duration_s=10.0, turbulence=False)
    wind = FieldWind(field, site)
    rng = np.random.default_rng(8)
    cw, chain, _, height = _vehicles(site, 3000, rng)
    for t in (0.0, 5.0):
        mean = wind.local_mean_mps(cw, chain, height, t)
        gust = wind.local_gust_mps(cw, chain, height, t)
        assert np.array_equal(wind.local_mean_at_mps(cw, chain, height, t), mean)
        assert np.array_equal(wind.local_gust_at_mps(cw, chain, height, t), gust)
        assert np.all(gust >= mean) and np.any(mean == 0.0) and mean.max() > 15.0   # tunnels and open road
    assert np.array_equal(field.point_values_mps(KIND_MEAN, cw[:1], chain[:1], height[:1], 0.0),
                          wind.local_mean_mps(cw[:1], chain[:1], height[:1], 0.0))
    assert np.array_equal(field.point_values_mps(KIND_GUST, cw[:1], chain[:1], height[:1], 0.0),
                          wind.local_gust_mps(cw[:1], chain[:1], height[:1], 0.0))


def test_compiled_zone_search_equals_zone_map_locate(site):
    zones = [GustZone("EB_a", "EB", 100.0, 900.0), GustZone("EB_b", "EB", 900.0, 2500.0),
             GustZone("EB_c", "EB", 4000.0, 4000.5), GustZone("WB_a", "WB", 0.0, 3000.0)]
    cws = site.carriageways[:2]
    zmap = ZoneMap(cws, zones)
    rng = np.random.default_rng(2)
    ends = np.array([100.0, 900.0, 2500.0, 4000.0, 4000.5, 0.0, 3000.0])
    chain = np.concatenate([rng.uniform(-50.0, 5000.0, 4000), ends, np.nextafter(ends, -np.inf),
                            np.nextafter(ends, np.inf)])
    cw = rng.integers(0, 2, chain.size)
    out = np.full(chain.size, -2, dtype=np.int64)
    rows = np.arange(chain.size)
    zmap.locate_rows(cw.astype(np.int64), chain, rows, out)
    expected = zmap.locate(cw, chain)
    assert np.array_equal(out, expected)
    assert set(expected.tolist()) == {-1, 0, 1, 2, 3}


def test_compiled_exposure_keys_equal_the_numpy_formula():
    rng = np.random.default_rng(4)
    cap, n_cw, n_cls, nz, nf = 300, 2, 3, 5, 7
    s_cw = rng.integers(0, n_cw, cap)
    s_cls = rng.integers(0, n_cls, cap)
    s_zone = rng.integers(0, nz, cap)
    length = np.array([1200, 900])
    s_ch = rng.uniform(-3.0, length[s_cw] + 3.0)
    ftab_len = length + 2
    ftab = rng.integers(0, nf, int(ftab_len.sum()))
    ftab_off = np.array([0, ftab_len[0]])
    mean_off = np.full(n_cw * E.MAX_CLASSES, -1, dtype=np.int64)
    tables = []
    for c in range(n_cw * n_cls):
        cw, cls = divmod(c, n_cls)
        mean_off[cw * E.MAX_CLASSES + cls] = sum(t.size for t in tables)
        tables.append(rng.uniform(0.0, 40.0, ftab_len[cw]))
    mean_concat = np.concatenate(tables)
    slots = rng.choice(cap, 200, replace=False).astype(np.int64)
    dist = np.where(rng.random(200) < 0.3, 0.0, rng.uniform(0.0, 3.0, 200))
    passages = (rng.random(200) < 0.2).astype(np.int64)
    anem_key = 7
    keys, d_out, p_out = np.empty(200, np.int64), np.empty(200), np.empty(200, np.int64)
    m = E._exposure_keys(slots, dist, passages, s_cw, s_cls, s_zone, s_ch, mean_off, mean_concat, ftab, ftab_off,
                         ftab_len, nz, nf, anem_key, keys, d_out, p_out)
    # the formula of the exposure table, in numpy
    keep = (dist > 0.0) | (passages > 0)
    sl = slots[keep]
    k = np.clip(s_ch[sl].astype(np.int64), 0, ftab_len[s_cw[sl]] - 1)
    mean = mean_concat[mean_off[s_cw[sl] * E.MAX_CLASSES + s_cls[sl]] + k]
    fcode = ftab[ftab_off[s_cw[sl]] + k]
    b = np.clip(np.floor(mean / E.WIND_BIN_WIDTH_MPS).astype(np.int64), 0, 999)
    expected = (((s_cls[sl] * nz + s_zone[sl]) * nf + fcode) * 1000 + b) * E._ANEM_KEYS + anem_key
    assert m == keep.sum() > 100
    assert np.array_equal(keys[:m], expected)
    assert np.array_equal(d_out[:m], dist[keep]) and np.array_equal(p_out[:m], passages[keep])
    # a (carriageway, class) without a table is reported, not read
    mean_off[s_cw[sl[0]] * E.MAX_CLASSES + s_cls[sl[0]]] = -1
    assert E._exposure_keys(slots, dist, passages, s_cw, s_cls, s_zone, s_ch, mean_off, mean_concat, ftab,
                            ftab_off, ftab_len, nz, nf, anem_key, keys, d_out, p_out) == -1


def test_fleet_checks_each_driver_once_and_never_caches_a_failure(monkeypatch):
    calls = []
    real = fleet_module.check_driver

    def counting(name, driver):
        calls.append((name, driver.key()))
        real(name, driver)

    monkeypatch.setattr(fleet_module, "check_driver", counting)
    fleet = Fleet()
    base, coach = default_driver("compact_car"), default_driver("coach")
    for phase in (0.0, 0.3, 0.7):   # the phase does not change the check: one check for all three adds
        fleet.add(["compact_car"], 25.0, driver=[replace(base, phase=phase)])
    assert calls == [("compact_car", base.key())]
    fleet.add(["compact_car", "coach"], 25.0, driver=[base, coach])
    assert calls == [("compact_car", base.key()), ("coach", coach.key())]
    # a driver that fails the check fails on every add (the failure is not remembered as a pass)
    unstable = replace(base, gain_scale=8.0)   # too high a gain at highway speeds
    for _ in range(2):
        with pytest.raises(ConfigError):
            fleet.add(["compact_car"], 25.0, driver=[unstable])
    assert calls.count(("compact_car", unstable.key())) == 2


def test_fleet_prepare_is_what_the_first_add_does(monkeypatch):
    calls = []
    real = fleet_module.check_driver
    monkeypatch.setattr(fleet_module, "check_driver", lambda name, d: (calls.append(name), real(name, d)))
    fleet = Fleet()
    van = default_driver("light_van")
    fleet.prepare(["light_van"], [van])
    assert calls == ["light_van"] and "light_van" in fleet._class_index
    fleet.add(["light_van"], 25.0, driver=[replace(van, phase=0.5)])
    assert calls == ["light_van"]
    with pytest.raises(ConfigError):
        fleet.prepare(["no_such_class"])
