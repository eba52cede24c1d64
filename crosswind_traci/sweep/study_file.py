"""Reading study and sweep files (TOML), in one place: the file, its tables and keys, numbers, the scenario.

Every study file of ``crosswind_traci.studies`` (barriers, sensitivity, storm replay) and the sweep file
(:mod:`.spec`) is read through :func:`load_study_file`, and their parsers check tables, keys, numbers and
the base scenario with the helpers below, so every error names the file, the field, the value and what is
allowed (ConfigError) in the same words. Paths in a study file are relative to the file.
"""
from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Callable, TypeVar

from ..errors import ConfigError
from ..network import NETS_DIR

__all__ = ["DEFAULT_SCENARIO", "check_keys", "check_tables", "load_study_file", "number", "study_scenario"]

#: the default scenario of the studies (issue #4: the expressway at peak demand)
DEFAULT_SCENARIO = NETS_DIR / "expressway" / "scenario.toml"

T = TypeVar("T")


def load_study_file(path, what: str, parse: Callable[..., T]) -> T:
    """Read the TOML file ``path`` and return ``parse(data, file=str(path), base_dir=path.parent)``.

    ``what`` names the kind of file in the error for a missing one (``"barrier study"``, ``"SWEEP"``).
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError(what, str(path), "an existing TOML file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError("(TOML syntax)", str(exc), "valid TOML", file=path) from None
    return parse(data, file=str(path), base_dir=path.parent)


def check_tables(data: dict, allowed, file, *, describe: str | None = None) -> None:
    """Every top-level key of ``data`` is one of ``allowed`` (the file's tables)."""
    for key in data:
        if key not in allowed:
            raise ConfigError(key, key, describe or "tables " + ", ".join(sorted(allowed)), file=file)


def check_keys(table: dict, allowed, where: str, file) -> None:
    """Every key of the table ``where`` (e.g. ``"study"``) is one of ``allowed``."""
    for key in table:
        if key not in allowed:
            raise ConfigError(f"{where}.{key}", key, "one of " + ", ".join(sorted(allowed)), file=file)


def number(value, field: str, file, lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False) -> float:
    """``value`` as a float if it is a finite number in [lo, hi] ((lo, hi] with ``lo_open``), else
    ConfigError naming ``field``."""
    ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if ok:
        ok = (value > lo if lo_open else value >= lo) and value <= hi
    if not ok:
        left = "(" if lo_open else "["
        raise ConfigError(field, value, f"a number in {left}{lo}, {hi}]", file=file)
    return float(value)


def study_scenario(table: dict, where: str, base_dir: Path, file) -> Path:
    """The base scenario a study names in ``table["scenario"]`` (relative to the study file; default
    :data:`DEFAULT_SCENARIO`), which must exist."""
    scenario = (Path(base_dir) / table["scenario"]).resolve() if "scenario" in table else DEFAULT_SCENARIO
    if not scenario.is_file():
        raise ConfigError(f"{where}.scenario", table.get("scenario"), "an existing scenario file", file=file)
    return scenario
