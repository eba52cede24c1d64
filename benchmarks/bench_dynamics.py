"""Benchmark of the physics core (issue 2, section 6): throughput and step accuracy of ``Fleet``.

Run ``python benchmarks/bench_dynamics.py [--quick]``. Progress lines go to stdout; the LAST line is JSON:

    {"vehicle_seconds_per_s": {"30": ..., "1000": ..., "10000": ...}, "dt_s": ...,
     "peak_offset_error": ..., "peak_yaw_rate_error": ..., ...}

1. Throughput: simulated vehicle-seconds per wall-clock second of the full model with the driver, on one
   core (NUMBA_NUM_THREADS=1, set before numba loads), for N = 30, 1000 and 10 000 vehicles of mixed
   classes (every shipped class, drawn uniformly) at speeds uniform in 40-120 km/h, in turbulent wind
   given as (N, P) arrays at the default sub-step, advanced in SUMO-like 0.1 s coupling steps. The wind
   arrays are made before the clock starts (the coupling gets them from the wind field; their cost is not
   the physics core's) and their making is timed separately.
   The turbulent wind is a simple seeded synthetic one (not the production generator of
   crosswind_traci/wind/turbulence.py, so that this benchmark measures the physics core alone): per
   vehicle a mean speed uniform in 5-15 m/s, a direction uniform in 60-120 deg relative to the lane, and
   an AR(1) gust signal (integral time scale 2 s, intensity 0.15) seen by the front bumper; each body
   sample point sees it delayed by its distance behind the bumper over the vehicle speed (frozen field).
   Speeds and wind come from numpy.random.Generator seeded through crosswind_traci.seeds.
2. Accuracy: relative errors of the default step (ETD2, DEFAULT_SUBSTEP_S) in peak lateral offset and
   peak yaw rate (running peaks over every sub-step, Fleet.peak_abs_*) against a fine-step reference (classical RK4 at 2 ms) of the same model, both fed the
   same wind held over the same 0.1 s coupling steps, on the paper's Fig. 12 cases (compact car with the
   default driver, 80 / 100 / 120 km/h, uniform wind from calm for 2 s at 12-30 m/s, 10 s): the largest
   error over the cases is reported. Targets (issue 2): >= 4e4 vehicle-s/s, <= 0.5 % and <= 1 %.
"""
from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")   # one core (before numba is imported)

import argparse  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from crosswind_traci.physics import fleet as fleet_module  # noqa: E402
from crosswind_traci.physics.classes import vehicle_classes  # noqa: E402
from crosswind_traci.physics.fleet import Fleet  # noqa: E402
from crosswind_traci.seeds import generator  # noqa: E402

BASE_SEED = 20060601
COUPLING_STEP_S = 0.1
#: simulated duration per fleet size [s], so that each measurement takes a few seconds of wall time
DURATIONS_S = {30: 2000.0, 1000: 40.0, 10000: 8.0}
QUICK_DURATIONS_S = {30: 40.0, 1000: 4.0, 10000: 1.0}
GUST_TIME_SCALE_S = 2.0
GUST_INTENSITY = 0.15
FIG12_SPEEDS_KMH = (80.0, 100.0, 120.0)
FIG12_WINDS_MPS = (12.0, 16.0, 20.0, 24.0, 28.0)
REFERENCE_SUBSTEP_S = 0.002


def log(msg: str) -> None:
    print(msg, flush=True)


def turbulent_wind(rng: np.random.Generator, speed_mps: np.ndarray, points_m: np.ndarray,
                   n_steps: int, step_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(n_steps, N, P) wind speeds at the body points and (N,) wind angles [rad] (see module docstring).

    The AR(1) gust signal g (unit variance, correlation exp(-dt / T_L)) is generated on a grid of
    ``step_s / 5`` covering the run plus the longest delay; point p at time t reads g(t - x_p / u)
    (linear interpolation); NaN points (past a class's own P) stay NaN."""
    n = speed_mps.size
    mean = rng.uniform(5.0, 15.0, n)
    angle = np.radians(rng.uniform(60.0, 120.0, n))
    fine = step_s / 5.0
    max_delay = np.nanmax(points_m) / speed_mps.min()
    n_fine = int(math.ceil((n_steps * step_s + max_delay) / fine)) + 2
    a = math.exp(-fine / GUST_TIME_SCALE_S)
    noise = rng.standard_normal((n_fine, n)) * math.sqrt(1.0 - a * a)
    g = np.empty((n_fine, n))
    g[0] = rng.standard_normal(n)
    for k in range(1, n_fine):
        g[k] = a * g[k - 1] + noise[k]
    delay = points_m / speed_mps[:, None]                      # (N, P), NaN past a class's P
    out = np.empty((n_steps, n, points_m.shape[1]))
    cols = np.arange(n)[:, None]
    for k in range(n_steps):
        pos = (k * step_s + max_delay - delay) / fine             # index into g, >= 0
        pos = np.where(np.isfinite(pos), pos, 0.0)
        i0 = np.minimum(pos.astype(np.int64), n_fine - 2)
        fr = pos - i0
        val = g[i0, cols] * (1.0 - fr) + g[i0 + 1, cols] * fr
        out[k] = mean[:, None] * (1.0 + GUST_INTENSITY * val)
    out[:, ~np.isfinite(points_m)] = np.nan
    return out, angle


def throughput(n_vehicles: int, duration_s: float, classes=None) -> tuple[float, dict]:
    """Vehicle-seconds per wall-second for one fleet size (classes drawn uniformly from ``classes``,
    default every shipped class); returns (rate, details)."""
    rng = generator(BASE_SEED, "bench_dynamics", n_vehicles)
    classes = vehicle_classes() if classes is None else list(classes)
    names = [classes[i] for i in rng.integers(0, len(classes), n_vehicles)]
    speed = rng.uniform(40.0, 120.0, n_vehicles) / 3.6
    fleet = Fleet(capacity=n_vehicles)
    slots = fleet.add(names, speed, driver=True)
    n_steps = int(round(duration_s / COUPLING_STEP_S))
    t0 = time.perf_counter()
    wind, angle = turbulent_wind(rng, speed, fleet.body_sample_points_m(slots), n_steps, COUPLING_STEP_S)
    t_wind = time.perf_counter() - t0
    fleet.advance(slots, 0.0, speed, wind[0], angle)             # compiled already; touch the arrays
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(n_steps):
        fleet.advance(slots, COUPLING_STEP_S, speed, wind[k], angle)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    rate = n_vehicles * n_steps * COUPLING_STEP_S / wall
    frozen = int(np.count_nonzero(fleet.frozen[slots]))
    h_eff = effective_substep_s(fleet, slots, speed)
    # CPU-time rate: what the wall-clock rate would be on an idle core (a diagnostic when the machine is
    # shared; the target is on wall-clock time)
    return rate, {"wall_s": wall, "cpu_s": cpu, "cpu_rate": n_vehicles * n_steps * COUPLING_STEP_S / cpu,
                  "wind_arrays_s": t_wind, "frozen": frozen, "steps": n_steps,
                  "substep_s": (float(h_eff.min()), float(h_eff.max()))}


def effective_substep_s(fleet, slots, speed_mps) -> np.ndarray:
    """The sub-step the fleet's integrator takes per vehicle: the Fleet's own ``substep_s`` (0.1 s by
    default) for both integrators ("etd2" and "rk4")."""
    return np.full(np.shape(slots), fleet.substep_s)


def fig12_case(speed_kmh: float, wind_mps: float, integrator: str, substep_s: float) -> tuple[float, float]:
    """Peak |lateral offset| [m] and peak |yaw rate| [rad/s] of the compact car in a 2 s uniform pulse from
    calm, with the default driver, 10 s, advanced in 0.1 s coupling steps."""
    fleet = Fleet(capacity=1, substep_s=substep_s, integrator=integrator)
    u = speed_kmh / 3.6
    slot = fleet.add("compact_car", u, driver=True)
    p = fleet.sample_points
    used = np.isfinite(fleet.body_sample_points_m(slot))
    peak_y = peak_r = 0.0
    n_steps = int(round(10.0 / COUPLING_STEP_S))
    for k in range(n_steps):
        w = wind_mps if k * COUPLING_STEP_S < 2.0 - 1e-9 else 0.0
        row = np.where(used, w, np.nan).reshape(1, p)
        fleet.advance(slot, COUPLING_STEP_S, [u], row, [math.pi / 2])
        # running peaks over every sub-step of the call (Fleet.peak_abs_*), not just the 0.1 s samples
        peak_y = max(peak_y, float(fleet.peak_abs_offset_m[slot[0]]))
        peak_r = max(peak_r, float(fleet.peak_abs_yaw_rate_radps[slot[0]]))
    return peak_y, peak_r


def accuracy() -> tuple[float, float, list[dict]]:
    rows = []
    for v in FIG12_SPEEDS_KMH:
        for w in FIG12_WINDS_MPS:
            y0, r0 = fig12_case(v, w, "etd2", fleet_module.DEFAULT_SUBSTEP_S)
            y1, r1 = fig12_case(v, w, "rk4", REFERENCE_SUBSTEP_S)
            rows.append({"speed_kmh": v, "wind_mps": w, "peak_offset_m": y1, "peak_yaw_rate_degps":
                         math.degrees(r1), "offset_error": abs(y0 - y1) / y1, "yaw_rate_error":
                         abs(r0 - r1) / r1})
            log(f"  accuracy {v:5.0f} km/h {w:4.0f} m/s: peak offset {y1:6.3f} m (err {rows[-1]['offset_error']:.2e}),"
                f" peak yaw rate {math.degrees(r1):6.2f} deg/s (err {rows[-1]['yaw_rate_error']:.2e})")
    return max(r["offset_error"] for r in rows), max(r["yaw_rate_error"] for r in rows), rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="short runs (a smoke test, not a measurement)")
    args = parser.parse_args(argv)
    durations = QUICK_DURATIONS_S if args.quick else DURATIONS_S
    log(f"bench_dynamics: classes {vehicle_classes()}, NUMBA_NUM_THREADS={os.environ['NUMBA_NUM_THREADS']}, "
        f"default sub-step {fleet_module.DEFAULT_SUBSTEP_S} s, coupling step {COUPLING_STEP_S} s")
    t0 = time.perf_counter()
    warm = Fleet(capacity=2)
    s = warm.add(["compact_car", "coach"], [25.0, 25.0])
    warm.advance(s, 0.1, [25.0, 25.0], np.zeros((2, warm.sample_points)), [math.pi / 2] * 2)
    fig12_case(80.0, 20.0, "rk4", 0.01)
    log(f"warm-up (numba compile or cache load): {time.perf_counter() - t0:.1f} s")
    rates, details = {}, {}
    for n, dur in durations.items():
        rate, det = throughput(n, dur)
        rates[str(n)] = rate
        details[str(n)] = det
        log(f"  N = {n:6d}: {rate:10.0f} vehicle-s/s ({det['steps']} steps of {COUPLING_STEP_S} s in "
            f"{det['wall_s']:.2f} s wall, {det['cpu_s']:.2f} s CPU = {det['cpu_rate']:.0f} vehicle-s per CPU-s; "
            f"sub-steps {det['substep_s'][0] * 1e3:.0f}-{det['substep_s'][1] * 1e3:.0f} ms; "
            f"wind arrays {det['wind_arrays_s']:.2f} s, not timed; {det['frozen']} vehicles frozen)")
    car_rate, det = throughput(1000, durations[1000], classes=["compact_car"])
    log(f"  (diagnostic) N =   1000, compact car only: {car_rate:10.0f} vehicle-s/s ({det['wall_s']:.2f} s wall)")
    err_y, err_r, _ = accuracy()
    target = 4e4
    log(f"throughput target >= {target:.0e} vehicle-s/s: "
        + ("met" if min(rates.values()) >= target else "NOT met") + f" (min {min(rates.values()):.0f})")
    log(f"step errors: peak offset {err_y:.2e} (target <= 5e-3), peak yaw rate {err_r:.2e} (target <= 1e-2)")
    result = {"vehicle_seconds_per_s": rates, "dt_s": fleet_module.DEFAULT_SUBSTEP_S,
              "peak_offset_error": err_y, "peak_yaw_rate_error": err_r,
              "coupling_step_s": COUPLING_STEP_S, "compact_car_only_1000": car_rate,
              "vehicle_seconds_per_cpu_s": {k: d["cpu_rate"] for k, d in details.items()},
              "effective_substep_s": [min(d["substep_s"][0] for d in details.values()),
                                      max(d["substep_s"][1] for d in details.values())],
              "load_average_1min": os.getloadavg()[0], "reference": f"rk4 at {REFERENCE_SUBSTEP_S} s",
              "quick": bool(args.quick)}
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
