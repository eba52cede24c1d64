"""Yoshimoto's driver (seed paper Eqs. 6-11) as parameters, its default per vehicle class and its
population.

- :class:`DriverParams` one driver: preview time tau, sampling period T, a gain scale on H of Eq. (11),
  the trim integral's time constant and the sampling phase (fraction of T at which the first sample falls
  after the vehicle enters the simulation).
- :class:`DriverPopulation` draws drivers from a seeded ``numpy.random.Generator``: by default only the
  phase varies (uniform over [0, 1) of T); spreads of tau and T are an explicit option.
- :func:`default_driver` the calibrated paper driver; ``default_driver(class_name)`` the class's own
  driver where ``data/drivers/<class_name>.toml`` exists (professional drivers of large vehicles:
  shorter sampling period, tighter gain; see that file's sources), else the paper driver.

The loop's stability (gain margins, ``check_driver``) is :mod:`crosswind_traci.physics.stability`.
"""
from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from .. import _toml
from ..errors import ConfigError
from .classes import VehicleClass, check_sources, data_dir

KGF_N = 9.80665          # 1 kgf in N (Eq. 11 gives H in kgf per m)


PAPER_DRIVER_FILE = "yoshimoto_paper"


def _driver_path(name: str = PAPER_DRIVER_FILE):
    return data_dir() / "drivers" / f"{name}.toml"


@functools.lru_cache(maxsize=None)
def _driver_file(name: str = PAPER_DRIVER_FILE) -> dict:
    return _toml.read_toml(_driver_path(name), "driver file")


@functools.lru_cache(maxsize=None)
def class_driver_names() -> tuple[str, ...]:
    """Vehicle classes that ship their own default driver (``data/drivers/<class>.toml``)."""
    return tuple(sorted(p.stem for p in (data_dir() / "drivers").glob("*.toml") if p.stem != PAPER_DRIVER_FILE))


@dataclass(frozen=True)
class DriverParams:
    """One driver of Yoshimoto's model (defaults: ``data/drivers/yoshimoto_paper.toml``).

    Parameters
    ----------
    preview_time_s : float
        tau of Eqs. (6)-(7) and (11), in [0.2, 5] [s].
    sampling_period_s : float
        T of Eq. (8) and Table 3, in [0.05, 2] [s].
    gain_scale : float
        Multiplies H = (8/3) T / tau^2 kgf/m of Eq. (11), in (0, 10] [-].
    trim_time_constant_s : float
        T_i of the trim integral, f = H (eps + z / T_i), z' = -y [s]; 0 = off.
    phase : float
        First sampling instant as a fraction of T after the vehicle starts, in [0, 1).
    feedforward_gain : float
        k of the perception feed-forward, in [0, 2] [-]: the share of the wind's push
        (``feedforward.wind_push_rim_force``) the driver counters from what he feels; 0 = off.
    perception_lag_s : float
        tau_p, the time constant of the feed-forward's first-order perception lag, in [0.05, 2] [s].

    Notes
    -----
    The held rim force is f = H (eps + z / T_i) (Eq. 8 with the trim integral) plus the feed-forward
    f_ff, f_ff' = (k F_w - f_ff) / tau_p (Tsuchiya et al. 1976, phases 1-2; Wakasugi et al. 1998).

    Raises
    ------
    ConfigError
        A field outside its range.

    References
    ----------
    Maruyama & Yamazaki (2006), Eqs. (6)-(11), Table 3. Tsuchiya, Harada & Watari (1976); Wakasugi, Soma
    & Hiramatsu (1998) (docs/references.md, "Drivers").
    """

    preview_time_s: float
    sampling_period_s: float = 0.6
    gain_scale: float = 1.0
    trim_time_constant_s: float = 5.0
    phase: float = 0.0
    feedforward_gain: float = 0.0
    perception_lag_s: float = 0.4

    def __post_init__(self):
        for name, lo, hi in (("preview_time_s", 0.2, 5.0), ("sampling_period_s", 0.05, 2.0),
                             ("gain_scale", 0.0, 10.0), ("trim_time_constant_s", 0.0, 1e6),
                             ("phase", 0.0, 1.0), ("feedforward_gain", 0.0, 2.0),
                             ("perception_lag_s", 0.05, 2.0)):
            _toml.check_number(getattr(self, name), f"driver.{name}", None, lo, hi,
                               lo_open=name == "gain_scale", hi_open=name == "phase")

    def gain_n_per_m(self, vehicle: VehicleClass) -> float:
        """The driver's gain H on a vehicle class.

        Parameters
        ----------
        vehicle : VehicleClass
            The class (its ``steering.driver_gain_scale`` normalises the gain by steering sensitivity).

        Returns
        -------
        float
            H [N of steering-wheel rim force per m of deviation].

        Notes
        -----
        H = (8/3) T / tau^2 [kgf/m] (Eq. 11), times 9.80665 N/kgf, the driver's ``gain_scale`` and the
        class's ``steering.driver_gain_scale``.

        References
        ----------
        Maruyama & Yamazaki (2006), Eq. (11).
        """
        h_kgf = 8.0 / 3.0 * self.sampling_period_s / self.preview_time_s ** 2    # (11)
        return h_kgf * KGF_N * self.gain_scale * vehicle.steering.driver_gain_scale

    def key(self) -> tuple:
        """The driver without its phase (the phase does not change the loop's stability).

        Returns
        -------
        tuple
            (preview_time_s, sampling_period_s, gain_scale, trim_time_constant_s, feedforward_gain,
            perception_lag_s).
        """
        return (self.preview_time_s, self.sampling_period_s, self.gain_scale, self.trim_time_constant_s,
                self.feedforward_gain, self.perception_lag_s)


@functools.lru_cache(maxsize=None)
def default_driver(vehicle: str | None = None) -> DriverParams:
    """The calibrated default driver, or a vehicle class's own default driver.

    Parameters
    ----------
    vehicle : str, optional
        A vehicle class name. With its own driver file ``data/drivers/<vehicle>.toml`` the result is that
        class's default driver (every field not given there is the paper driver's); without a file, or
        without a name, the paper driver (``data/drivers/yoshimoto_paper.toml``).

    Returns
    -------
    DriverParams
        The driver (phase 0).

    Raises
    ------
    ConfigError
        A driver file with an unknown field, a non-number or a value without a source.
    """
    fields = _driver_fields(PAPER_DRIVER_FILE, None)
    if vehicle is not None and vehicle in class_driver_names():
        fields.update(_driver_fields(vehicle, fields))
    return DriverParams(**fields)


def _driver_fields(name: str, allowed) -> dict[str, float]:
    """The numbers of ``data/drivers/NAME.toml``'s ``[driver]`` table, each with a source; ``allowed``:
    the keys the file may set (None: any)."""
    path = _driver_path(name)
    doc = _driver_file(name)
    d = _toml.check_table(doc, "driver", path)
    if allowed is not None:
        _toml.check_keys(d, allowed, "driver", path)
    check_sources(doc, ("driver",), path)
    return {k: _toml.check_number(v, f"driver.{k}", path) for k, v in d.items()}


def drivers_for(driver, names) -> list[DriverParams | None]:
    """One driver per vehicle from a ``driver`` argument (``Fleet.add``).

    Parameters
    ----------
    driver : bool, DriverParams, None or sequence
        True: each class's own default driver (:func:`default_driver`); False or None: no driver (steering
        wheel held); a DriverParams for every vehicle; or a sequence of those, one per vehicle.
    names : sequence of str
        The vehicles' class names.

    Returns
    -------
    list of DriverParams or None
        One entry per vehicle.

    Raises
    ------
    ConfigError
        Anything else, or a sequence of the wrong length.
    """
    n = len(names)
    def one(d, name):
        if d is True:
            return default_driver(name)
        if d is False or d is None:
            return None
        if isinstance(d, DriverParams):
            return d
        raise ConfigError("driver", d, "True, False or a DriverParams (or a sequence of those)")

    if isinstance(driver, (bool, DriverParams)) or driver is None:
        return [one(driver, name) for name in names]
    if isinstance(driver, Sequence) and len(driver) == n:
        return [one(d, name) for d, name in zip(driver, names)]
    raise ConfigError("driver", driver, f"True, False, a DriverParams or a sequence of {n} of those")


POPULATION_FIELDS = ("preview_time_spread_s", "sampling_period_spread_s")


def _population_path():
    return data_dir() / "driver_populations.toml"


@functools.lru_cache(maxsize=None)
def _population_file() -> dict:
    return _toml.read_toml(_population_path(), "driver population file")


def population_names() -> tuple[str, ...]:
    """Names of the shipped driver populations (``data/driver_populations.toml``)."""
    return tuple(k for k in _population_file() if k != "sources")


def named_population(name: str) -> dict[str, float]:
    """The spreads of a named driver population (``data/driver_populations.toml``).

    Parameters
    ----------
    name : str
        One of :func:`population_names`.

    Returns
    -------
    dict
        ``preview_time_spread_s`` and ``sampling_period_spread_s`` [s], half-widths of uniform spreads.
    """
    if name not in population_names():
        raise ConfigError("drivers.population", name, f"one of {', '.join(population_names())}",
                          file=str(_population_path()))
    table = _toml.check_table(_population_file(), name, _population_path())
    return {k: _toml.number(table, f"{name}.{k}", _population_path(), default=0.0) for k in POPULATION_FIELDS}


@dataclass(frozen=True)
class DriverPopulation:
    """Drivers drawn per vehicle: phase uniform over [0, 1) (always), tau and T uniform within
    ``+-spread`` around the base driver (off by default; a spread is an assumption).

    Parameters
    ----------
    base : DriverParams, optional
        The base driver of every class (default: each class's own default driver).
    preview_time_spread_s : float
        Half-width of the uniform spread of tau [s] (default 0).
    sampling_period_spread_s : float
        Half-width of the uniform spread of T [s] (default 0).
    preview_time_s : float, optional
        Without an explicit ``base``: replaces the preview time of every class's own default driver [s].
    """

    base: DriverParams | None = None
    preview_time_spread_s: float = 0.0
    sampling_period_spread_s: float = 0.0
    preview_time_s: float | None = None

    def base_driver(self, vehicle: str | None = None) -> DriverParams:
        """The driver the population draws around for a vehicle class.

        Parameters
        ----------
        vehicle : str, optional
            The vehicle class name (ignored with an explicit ``base``).

        Returns
        -------
        DriverParams
            The explicit base driver, else the class's default driver (``default_driver(vehicle)``) with
            ``preview_time_s`` replaced if given.
        """
        if self.base is not None:
            return self.base
        driver = default_driver(vehicle)
        return driver if self.preview_time_s is None else replace(driver, preview_time_s=self.preview_time_s)

    def draw(self, rng: np.random.Generator, n: int = 1, vehicle: str | None = None) -> list[DriverParams]:
        """Draw drivers around the base driver.

        Parameters
        ----------
        rng : numpy.random.Generator
            The run's generator (the same draws whatever the base).
        n : int, optional
            Number of drivers (default 1).
        vehicle : str, optional
            The vehicle class whose default driver is the base (without an explicit ``base``).

        Returns
        -------
        list of DriverParams
            n drivers: phase uniform over [0, 1), tau and T uniform within the spreads.
        """
        b = self.base_driver(vehicle)
        phase = rng.uniform(0.0, 1.0, n)
        tau = b.preview_time_s + rng.uniform(-1.0, 1.0, n) * self.preview_time_spread_s
        per = b.sampling_period_s + rng.uniform(-1.0, 1.0, n) * self.sampling_period_spread_s
        return [replace(b, preview_time_s=float(t), sampling_period_s=float(p), phase=float(min(ph, 0.999999)))
                for t, p, ph in zip(tau, per, phase)]
