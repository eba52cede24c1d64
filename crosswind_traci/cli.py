"""The ``crosswind`` console script: a thin dispatcher to subcommands.

Each subcommand lives in its own module and exposes ``main(argv: list[str]) -> int``; this file only maps
names to modules, so adding a subcommand touches one line here. No ``sys.exit`` below this module.
"""
from __future__ import annotations

import importlib
import sys

from .errors import CrosswindError

#: subcommand -> (module, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "validate-paper": ("crosswind_traci.validation.paper", "reproduce the seed paper's Figs. 4, 7, 12, 14"),
    "build-nets": ("crosswind_traci.network.build", "run netconvert on sumo_nets/ sources, write zone polygons"),
    "make-site": ("crosswind_traci.network.make_site", "write a site file for a SUMO network (NET.net.xml)"),
    "plot-site": ("crosswind_traci.network.plot_site", "plot a network's mean wind and gust profiles and zones"),
    "run": ("crosswind_traci.coupling.run", "run one coupled SUMO scenario (SCENARIO.toml)"),
    "sweep": ("crosswind_traci.sweep.cli", "run a batch sweep of scenarios (SWEEP.toml)"),
}


def _usage() -> str:
    lines = ["usage: crosswind SUBCOMMAND [options]", "", "subcommands:"]
    lines += [f"  {name:<16} {help_}" for name, (_, help_) in SUBCOMMANDS.items()]
    lines += ["", "crosswind SUBCOMMAND --help for a subcommand's options"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in SUBCOMMANDS:
        print(f"crosswind: unknown subcommand {name!r}\n\n{_usage()}", file=sys.stderr)
        return 2
    module_name, _ = SUBCOMMANDS[name]
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name and module_name.startswith(exc.name):
            print(f"crosswind: subcommand {name!r} is not available in this version", file=sys.stderr)
            return 2
        raise
    try:
        return int(module.main(rest) or 0)
    except CrosswindError as exc:
        print(f"crosswind {name}: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:  # Ctrl-C (or SIGTERM during a run): no traceback, the shell's status
        print(f"crosswind {name}: {exc or 'interrupted'}", file=sys.stderr)
        return int(getattr(exc, "exit_status", 130))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
