"""SIGINT and SIGTERM during a run: the run ends with its partial outputs and the reason ``interrupted``.

Inside :class:`Interruptible` both signals raise :class:`RunInterrupted` (a ``KeyboardInterrupt``) in the
main thread, between two SUMO steps; inside :meth:`Interruptible.deferred` a signal is held until the block
ends, so that the outputs being written are never cut in half. A signal the process was started to ignore
(``nohup``, a background job) stays ignored. ``crosswind run`` exits with 128 + the signal's number (130 for
SIGINT, 143 for SIGTERM), the status a shell reports for a process ended by that signal.
"""
from __future__ import annotations

import contextlib
import signal
import threading

#: the signals that end a run with its partial outputs
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class RunInterrupted(KeyboardInterrupt):
    """A run ended by SIGINT or SIGTERM (a ``KeyboardInterrupt``, so that callers who stop on Ctrl-C stop).

    Parameters
    ----------
    signum : int
        The signal's number.
    """

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(f"interrupted by {signal.Signals(self.signum).name}")

    @property
    def exit_status(self) -> int:
        """128 + the signal's number: the shell's status of a process ended by that signal."""
        return 128 + self.signum


class Interruptible:
    """A context in which SIGINT and SIGTERM raise :class:`RunInterrupted` (main thread only).

    Outside the main thread (where Python cannot set signal handlers) it changes nothing. The previous
    handlers are restored on exit.
    """

    def __init__(self):
        self._saved: dict = {}
        self._defer = 0
        self._pending: int | None = None

    def __enter__(self) -> "Interruptible":
        if threading.current_thread() is threading.main_thread():
            for sig in SIGNALS:
                old = signal.getsignal(sig)
                if old is not signal.SIG_IGN:  # ignored on purpose by whoever started us: keep it so
                    self._saved[sig] = old
                    signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc) -> None:
        for sig, old in self._saved.items():
            signal.signal(sig, old)
        self._saved.clear()

    def _handle(self, signum, frame) -> None:
        if self._defer:
            self._pending = signum
            return
        raise RunInterrupted(signum)

    @contextlib.contextmanager
    def deferred(self):
        """A block that a signal does not cut: a signal received inside it is raised when it ends."""
        self._defer += 1
        try:
            yield
        finally:
            self._defer -= 1
            if not self._defer and self._pending is not None:
                signum, self._pending = self._pending, None
                raise RunInterrupted(signum)
