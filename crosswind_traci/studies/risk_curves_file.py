"""Reading a ``risk_curves.csv`` (written by :func:`~crosswind_traci.studies.risk_study.risk_report`) back.

:func:`read_risk_curves` refuses a missing file, a file that is not CSV and a table without the columns the
closure study needs (or with non-numeric values in them) with a :class:`~crosswind_traci.errors.ConfigError`
naming the file, the column and what is allowed; :func:`risk_curves_argument` is the same as an
``argparse`` type, so that a script says so in one line instead of a traceback.
"""
from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from ..errors import ConfigError

#: the columns of a risk-curve table that the closure study reads (:class:`~.evaluate.RiskModel`)
TEXT_COLUMNS = ("vehicle_class", "event_type")
NUMBER_COLUMNS = ("reading_lo_mps", "reading_hi_mps", "count", "rate_per_mvkm")


def read_risk_curves(path) -> pd.DataFrame:
    """A risk-curve CSV, checked.

    Parameters
    ----------
    path : str or Path
        ``risk_curves.csv`` of ``analysis/risk_curves.py``.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    ConfigError
        The file does not exist, is not CSV, is empty, or lacks a column of :data:`TEXT_COLUMNS` and
        :data:`NUMBER_COLUMNS` (or holds something other than numbers in the latter).
    """
    path = Path(path)
    if not path.is_file():
        raise ConfigError("--curves", str(path), "an existing risk_curves.csv (analysis/risk_curves.py writes it)")
    try:
        table = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise ConfigError("(file)", str(path), f"a CSV table of risk curves ({type(exc).__name__}: {exc})",
                          file=path) from None
    if table.empty:
        raise ConfigError("(rows)", 0, "one or more rows of risk curves", file=path)
    for column in (*TEXT_COLUMNS, *NUMBER_COLUMNS):
        if column not in table.columns:
            raise ConfigError(column, None, "a column of risk_curves.csv (it has " + ", ".join(map(str, table.columns))
                              + ")", file=path)
    for column in NUMBER_COLUMNS:
        values = pd.to_numeric(table[column], errors="coerce")
        bad = table[column][values.isna() & table[column].notna()]
        if len(bad):
            raise ConfigError(column, bad.iloc[0], "numbers", file=path)
        table[column] = values
    return table


def risk_curves_argument(path: str) -> pd.DataFrame:
    """:func:`read_risk_curves` as an ``argparse`` type (``type=risk_curves_argument``): a bad file is the
    parser's error message, not a traceback.

    Parameters
    ----------
    path : str
        The option's value.

    Returns
    -------
    pandas.DataFrame

    Raises
    ------
    argparse.ArgumentTypeError
        With the ConfigError's message.
    """
    try:
        return read_risk_curves(path)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
