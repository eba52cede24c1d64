"""What a run reads, checked before SUMO starts, and the scenario's perturbation keys applied.

:func:`check_run_inputs` is every check of ``crosswind run`` / :func:`~crosswind_traci.coupling.run.run_scenario`
that needs no SUMO: the scenario with its overrides, its site (network, anemometers), the drivers'
stability, the run length and a ``--load-state`` file; a sweep calls it for each of its runs when it is
expanded. :func:`apply_perturbations` applies ``demand.vehicle_mix``, ``site.shelter_factor_scale`` and
``physics.aero_coefficient_scale``.
"""
from __future__ import annotations

import functools
import os
from dataclasses import replace
from pathlib import Path

from ..errors import ConfigError
from ..network.demand import write_mixed_route_file
from ..network.site import load_site
from ..network.site_edit import scale_shelter
from ..physics.perturb import perturbed_fleet
from .scenario import Scenario, load_scenario, with_overrides
from .warm_state import check_state_file, warm_state_cache_dir


def check_run_inputs(path_or_config, overrides: dict | None = None, *, coupled: bool = True, load_state=None,
                     base_dir=None) -> tuple[Scenario, object]:
    """Everything a run checks before SUMO starts, without running anything: the scenario and its
    overrides, the site (its network, its anemometers), the drivers' stability, the run length, the state
    file. A sweep calls it for every run when it is expanded.

    Parameters
    ----------
    path_or_config : str or Path or dict or Scenario
        A scenario TOML file, its parsed dict, or a :class:`Scenario`.
    overrides : dict, optional
        ``end_s``, ``seed``, ``mode``, ``wind_speed_mps``, ``wind_direction_deg``
        (:func:`~crosswind_traci.coupling.scenario.with_overrides`).
    coupled : bool
        The run is coupled (its drivers are checked).
    load_state : str or Path, optional
        ``--load-state``.
    base_dir : str or Path, optional
        The folder a dict's relative paths start from.

    Returns
    -------
    tuple
        (Scenario, Site): the scenario with its overrides (before its perturbations), its loaded site.

    Raises
    ------
    ConfigError
        Naming the file, the field (``--end`` when the end came from that option), the value and what is
        allowed.
    """
    overrides = {k: v for k, v in (overrides or {}).items() if v is not None}
    scenario = with_overrides(load_scenario(path_or_config, base_dir=base_dir), **overrides)
    if scenario.site_file is None:
        raise ConfigError("network.site_file", None, "a site file (the gust zones and the wind need it)",
                          file=scenario.file)
    site = _site(scenario.site_file, scenario.net_file)
    names = [a.name for a in site.anemometers]
    if scenario.policy.anemometer is not None and scenario.policy.anemometer not in names:
        raise ConfigError("policy.anemometer", scenario.policy.anemometer, "an anemometer of the site file "
                          f"{scenario.site_file}: " + (", ".join(names) or "(it has none)"), file=scenario.file)
    if coupled:
        scenario.drivers.check(dict(scenario.vtype_classes).values(), file=scenario.file,
                               aero_scale=scenario.aero_coefficient_scale)
    warm_end = scenario.begin_s + scenario.warmup_s
    if load_state is None and scenario.end_s <= warm_end:
        by_option = "end_s" in overrides
        raise ConfigError("--end" if by_option else "scenario.end_s", scenario.end_s,
                          f"> scenario.begin_s + demand.warmup_s = {warm_end:g} s (the warm-up is not counted)",
                          file=None if by_option else scenario.file)
    if load_state is not None:
        check_state_file(load_state)
    return scenario, site


@functools.lru_cache(maxsize=32)
def _site_cached(site_file: str, net_file: str, _stamp: tuple):
    return load_site(site_file, net_file=net_file)


def _site(site_file: Path, net_file: Path):
    """The loaded site (cached per file, network and their modification times: a sweep checks many runs)."""
    stamp = tuple(os.stat(p).st_mtime_ns for p in (site_file, net_file))
    return _site_cached(str(site_file), str(net_file), stamp)


def apply_perturbations(scenario: Scenario, site, fleet=None, wind=None):
    """Apply the scenario's ``demand.vehicle_mix``, ``site.shelter_factor_scale`` and
    ``physics.aero_coefficient_scale`` (read and checked by coupling.scenario); returns (scenario, site,
    fleet).

    - vehicle mix: the route files are rewritten by network.demand.write_mixed_route_file (same flows per
      route, the mix's split over vTypes) into the cache folder, named by content, so equal mixes share
      one file and one warm state;
    - shelter scale: network.site_edit.scale_shelter on the loaded site, in memory (the wind field and the
      event labels see the scaled shelter factors); a caller's own ``wind`` (built from a site of the
      caller's) cannot also take a scale;
    - aero scale: a physics.perturb.perturbed_fleet; a caller's own ``fleet`` cannot also take a scale.

    Parameters
    ----------
    scenario : Scenario
        The checked scenario.
    site : Site
        Its loaded site.
    fleet : physics Fleet, optional
        A caller's own fleet.
    wind : WindSource, optional
        A caller's own wind.

    Returns
    -------
    tuple
        (scenario, site, fleet).

    Raises
    ------
    ConfigError
        A scale together with a caller's own fleet or wind.
    """
    if scenario.vehicle_mix:
        folder = warm_state_cache_dir().parent / "route_files"
        files = tuple(write_mixed_route_file(rf, dict(scenario.vehicle_mix), folder)
                      for rf in scenario.route_files)
        scenario = replace(scenario, route_files=files)
    if scenario.shelter_factor_scale != 1.0:
        if wind is not None:
            raise ConfigError("site.shelter_factor_scale", scenario.shelter_factor_scale,
                              "1 when run_scenario is given its own wind (build that wind from "
                              "crosswind_traci.network.site_edit.scale_shelter(site, factor) instead)", file=scenario.file)
        site = scale_shelter(site, scenario.shelter_factor_scale)
    if scenario.aero_coefficient_scale != 1.0:
        if fleet is not None:
            raise ConfigError("physics.aero_coefficient_scale", scenario.aero_coefficient_scale,
                              "1 when run_scenario is given its own fleet (build that fleet with "
                              "crosswind_traci.physics.perturb.perturbed_fleet instead)", file=scenario.file)
        fleet = perturbed_fleet(aero_coefficient_scale=scenario.aero_coefficient_scale)
    return scenario, site, fleet
