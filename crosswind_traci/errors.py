"""The package's small exception hierarchy.

Every error raised for bad input names the file (when there is one), the field, the value and what is
allowed, so that a user can fix the input without reading the code.
"""
from __future__ import annotations


class CrosswindError(Exception):
    """Base class of the package's own errors."""


class ConfigError(CrosswindError, ValueError):
    """Bad input in a configuration file or argument.

    Parameters
    ----------
    field : str
        The field (dotted path in a TOML file, or the argument's name).
    value : object
        The offending value.
    allowed : str
        What is allowed, in words (a range, a list of names).
    file : str or path, optional
        The file the value came from.
    """

    def __init__(self, field: str, value: object, allowed: str, file: object = None):
        self.field = field
        self.value = value
        self.allowed = allowed
        self.file = None if file is None else str(file)
        where = f"{self.file}: " if self.file else ""
        super().__init__(f"{where}{field} = {value!r} is not valid; allowed: {allowed}")


class SimulationError(CrosswindError, RuntimeError):
    """A failure while a simulation runs (SUMO error, numerical breakdown)."""


class StorageError(CrosswindError, OSError):
    """A file could not be written (a full disk, a read-only folder); the message names the folder.

    Parameters
    ----------
    folder : str or path
        The folder that could not take the file.
    what : str
        What was being written, in words (``"the run's outputs"``, ``"the warm state"``).
    reason : str
        The operating system's reason (``"No space left on device"``).
    """

    def __init__(self, folder: object, what: str, reason: str):
        self.folder = str(folder)
        super().__init__(f"{self.folder}: cannot write {what}: {reason}")


class ImplausibleInputWarning(UserWarning):
    """A value inside its allowed range that is still very likely a mistake (e.g. km/h typed as m/s)."""
