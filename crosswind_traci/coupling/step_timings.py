"""CPU time of the coupling's steps, by part (what ``benchmarks/bench_coupling.py`` reports)."""
from __future__ import annotations

import time
from dataclasses import dataclass
from dataclasses import field as dataclass_field


@dataclass
class StepTimings:
    """CPU time of the coupling's steps: in all, in the physics (wind sampling + Fleet.advance), and by part
    (``parts``: traci_read, leave, enter, bookkeeping, exposure, events, wind, physics_core, traci_write
    (hand-backs included);
    what ``benchmarks/bench_coupling.py`` reports per zone vehicle-step)."""

    calls: int = 0
    zone_vehicle_steps: int = 0
    seconds: float = 0.0
    physics_seconds: float = 0.0
    parts: dict = dataclass_field(default_factory=dict)
    _last: float = 0.0

    def start(self) -> float:
        """Start timing a step; returns the CPU clock [s]."""
        self._last = time.process_time()
        return self._last

    def lap(self, part: str) -> None:
        """Add the CPU time since the last start or lap to ``parts[part]``.

        Parameters
        ----------
        part : str
            The part of the step that just ended.
        """
        now = time.process_time()
        self.parts[part] = self.parts.get(part, 0.0) + (now - self._last)
        self._last = now
