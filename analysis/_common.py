"""Shared bits of the analysis scripts: argument helpers and sweep execution (package API only)."""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from crosswind_traci.sweep.engine import run_sweep, summary  # noqa: E402
from crosswind_traci.sweep.spec import parse_sweep  # noqa: E402
from crosswind_traci.sweep.study_file import DEFAULT_SCENARIO  # noqa: E402


def run_table(table: dict, out_dir, name: str, *, workers=None, progress=True):
    """Run a sweep given as a table (as SWEEP.toml would hold it) into ``out_dir``; resumable."""
    spec = parse_sweep(table, file=f"<{name} sweep>")
    result = run_sweep(spec, out_dir, workers=workers, progress=progress)
    print(summary(result))
    return result


def add_scenario(parser, default=None):
    """``--scenario``: the base scenario (default: the study file's, or the default expressway scenario)."""
    parser.add_argument("--scenario", default=default,
                        help=f"base scenario TOML (default: {'the study file' if default is None else default}'s)")
    return parser


def add_common(parser, default_out, *, scenario_default=None):
    parser.add_argument("--out", default=default_out, help=f"output folder (default {default_out})")
    parser.add_argument("--workers", type=int, default=None, help="parallel runs (default: cores)")
    parser.add_argument("--no-progress", action="store_true")
    add_scenario(parser, scenario_default)
    return parser
