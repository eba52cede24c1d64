"""``crosswind build-nets``: build the SUMO networks from their XML sources, and their derived files.

A network is a folder ``NAME/`` with a netconvert configuration ``NAME.netccfg``: one of the network
folder's (``sumo_nets/``, or ``CROSSWIND_NETS_DIR``), named by ``--net NAME``, or any folder, named by its
path (``--net path/to/NAME``). For each:

1. ``netconvert -c NAME.netccfg -o NAME.net.xml`` with the netconvert binary of the pinned
   ``eclipse-sumo`` package (``sumo.SUMO_HOME/bin``; no system SUMO or SUMO_HOME needed);
2. ``NAME.site.add.xml``: the site's features, candidate gust zones and anemometers as SUMO polygons and
   POIs (sumo-gui shows them; polygon ids can drive ``--fcd-output.filter-shapes``);
3. ``NAME.<level>.rou.xml`` for each demand level of ``NAME.demand.toml`` (when there is one), and
   ``NAME.vtypes.xml`` (the vTypes alone), with vType dimensions generated from the vehicle class files
   ``crosswind_traci/data/vehicles/*.toml``.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import sumo  # the eclipse-sumo wheel: its netconvert binary and SUMO_HOME

from ..errors import ConfigError, SimulationError
from . import NETS_DIR
from . import nets_dir as current_nets_dir
from .demand import write_route_files
from .polygons import write_site_additional
from .site import load_site

__all__ = ["available_networks", "build_network", "main", "netconvert_binary", "network_source", "run_netconvert"]


def netconvert_binary() -> Path:
    """Path of the pinned ``eclipse-sumo`` package's netconvert (SimulationError if it is missing)."""
    exe = Path(sumo.SUMO_HOME) / "bin" / ("netconvert.exe" if os.name == "nt" else "netconvert")
    if not exe.exists():
        raise SimulationError(f"netconvert not found at {exe} (is eclipse-sumo installed?)")
    return exe


def _sumo_env() -> dict[str, str]:
    env = dict(os.environ)
    env["SUMO_HOME"] = str(sumo.SUMO_HOME)  # lets netconvert find its XML schemas (no warning)
    proj = Path(sumo.SUMO_HOME) / "data" / "proj"
    if proj.is_dir():
        env.setdefault("PROJ_LIB", str(proj))  # the wheel's PROJ database, for geo-referenced imports (OSM)
    return env


def available_networks(folder: Path | None = None) -> list[str]:
    """The networks of a network folder: its sub-folders ``NAME`` that hold a ``NAME.netccfg``.

    Parameters
    ----------
    folder : Path, optional
        The network folder (default :func:`~crosswind_traci.network.nets_dir`).

    Returns
    -------
    list of str
        Their names, sorted.
    """
    folder = current_nets_dir() if folder is None else Path(folder)
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if (p / f"{p.name}.netccfg").is_file())


def network_source(net: str, folder: Path | None = None) -> tuple[str, Path]:
    """The name and source folder of a ``--net`` value: a network of the network folder, or a folder.

    Parameters
    ----------
    net : str
        A network name under ``folder`` (``expressway``), or the path of a folder that holds a
        ``NAME.netccfg`` (its own name's, or its only one).
    folder : Path, optional
        The network folder (default :func:`~crosswind_traci.network.nets_dir`).

    Returns
    -------
    tuple
        (NAME, the folder with ``NAME.netccfg``).

    Raises
    ------
    ConfigError
        Neither: the message lists the networks of ``folder``.
    """
    folder = current_nets_dir() if folder is None else Path(folder)
    if (folder / net / f"{net}.netccfg").is_file():
        return net, folder / net
    path = Path(net).resolve()
    if path.is_dir():
        if (path / f"{path.name}.netccfg").is_file():
            return path.name, path
        configs = sorted(path.glob("*.netccfg"))
        if len(configs) == 1:
            return configs[0].stem, path
        raise ConfigError("--net", net, f"a folder with one NAME.netccfg (found {len(configs)} in {path})")
    names = available_networks(folder)
    raise ConfigError("--net", net, f"a network of {folder} ({', '.join(names) if names else 'none there'}), or a "
                                    "folder with a NAME.netccfg")


def run_netconvert(name: str, out_dir: Path, nets_dir: Path = NETS_DIR, src_dir: Path | None = None) -> Path:
    """Run netconvert on a network's configuration ``NAME.netccfg``.

    Parameters
    ----------
    name : str
        The network.
    out_dir : Path
        Where ``NAME.net.xml`` is written (created if missing).
    nets_dir : Path, optional
        The network folder (default :data:`~crosswind_traci.network.NETS_DIR`).
    src_dir : Path, optional
        The folder with ``NAME.netccfg`` and the sources (default ``nets_dir / name``).

    Returns
    -------
    Path
        The written ``out_dir/NAME.net.xml``.

    Raises
    ------
    ConfigError
        No such configuration.
    SimulationError
        netconvert failed (its error output is the message).
    """
    src = Path(nets_dir) / name if src_dir is None else Path(src_dir)
    cfg = src / f"{name}.netccfg"
    if not cfg.is_file():
        raise ConfigError("--net", name, f"a network with a {name}.netccfg in {src.parent}")
    out_dir.mkdir(parents=True, exist_ok=True)
    out = (out_dir / f"{name}.net.xml").resolve()
    # relative to the sources (netconvert runs there): the network's header records no machine's path
    cmd = [str(netconvert_binary()), "-c", cfg.name, "--output-file", os.path.relpath(out, src.resolve())]
    proc = subprocess.run(cmd, cwd=src, env=_sumo_env(), capture_output=True, text=True)
    if proc.returncode != 0:
        raise SimulationError(f"netconvert failed for {name}:\n{proc.stderr.strip()}")
    return out


def build_network(name: str, out_dir: Path | None = None, nets_dir: Path = NETS_DIR,
                  polygons: bool = True, demand: bool = True, log=print, src_dir: Path | None = None) -> dict[str, Path]:
    """Build one network and its derived files.

    Parameters
    ----------
    name : str
        The network.
    out_dir : Path, optional
        Where the files are written (default: its source folder).
    nets_dir : Path, optional
        The network folder (default :data:`~crosswind_traci.network.NETS_DIR`).
    polygons : bool, optional
        Write the site polygons ``NAME.site.add.xml`` (when there is a site file).
    demand : bool, optional
        Write the vTypes and route files (when there is a demand file).
    log : callable, optional
        Called with one progress line per file (default print).
    src_dir : Path, optional
        The network's source folder (default ``nets_dir / name``; :func:`network_source` gives it for a
        ``--net`` value).

    Returns
    -------
    dict of str to Path
        The written files by role (``net``, ``polygons``, ``vtypes``, ``routes:<level>``).
    """
    src = Path(nets_dir) / name if src_dir is None else Path(src_dir)
    out_dir = src if out_dir is None else Path(out_dir)
    written: dict[str, Path] = {}
    t0 = time.perf_counter()
    written["net"] = run_netconvert(name, out_dir, src_dir=src)
    log(f"{name}: {written['net']} ({time.perf_counter() - t0:.1f} s)")
    site_toml = src / f"{name}.site.toml"
    if polygons and site_toml.is_file():
        site = load_site(site_toml, net_file=written["net"])
        written["polygons"] = write_site_additional(site, out_dir / f"{name}.site.add.xml")
        log(f"{name}: {written['polygons']}")
    demand_toml = src / f"{name}.demand.toml"
    if demand and demand_toml.is_file():
        for level, path in write_route_files(demand_toml, out_dir, log=log).items():
            written["vtypes" if level == "vtypes" else f"routes:{level}"] = path
            log(f"{name}: {path}")
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="crosswind build-nets",
        description="Build SUMO networks with netconvert (eclipse-sumo): those of the network folder (sumo_nets/, "
        "or CROSSWIND_NETS_DIR) or a folder of your own with a NAME.netccfg; and write each network's site polygons "
        "(NAME.site.add.xml) and demand route files (NAME.<level>.rou.xml) where it has a site or demand file.",
    )
    parser.add_argument("--net", action="append", metavar="NAME|FOLDER",
                        help="network to build: a name in the network folder, or a folder with a NAME.netccfg "
                             f"(repeatable; default: every network of {current_nets_dir()})")
    parser.add_argument("--out-dir", type=Path, default=None,
                        help="write the built files here (one sub-folder per network) instead of each network's own "
                             "folder")
    parser.add_argument("--no-polygons", action="store_true", help="skip the site polygon file")
    parser.add_argument("--no-demand", action="store_true", help="skip the demand route files")
    args = parser.parse_args(argv)
    folder = current_nets_dir()
    if args.net:
        sources = [network_source(net, folder) for net in args.net]
    else:
        sources = [(name, folder / name) for name in available_networks(folder)]
        if not sources:
            raise ConfigError("--net", None, f"a network to build: {folder} holds no NAME/NAME.netccfg (give --net "
                                             "FOLDER, or set CROSSWIND_NETS_DIR)")
    for name, src in sources:
        out = None if args.out_dir is None else args.out_dir / name
        build_network(name, out, polygons=not args.no_polygons, demand=not args.no_demand, src_dir=src)
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
