"""The coupling as SUMO's ``traci.StepListener``: ``traci.addStepListener(CrosswindListener(...))``.

The same object works with libsumo and with the socket client (``traci``): both call ``listener.step(t)``
after each ``simulationStep()`` and ``listener.cleanUp()`` when it is removed (``removeStepListener``), which
closes the open events (:meth:`CrosswindCoupling.finish`). Remove it before ``close()``: the socket
client's ``close()`` removes its listeners, libsumo's does not (SUMO 1.28: a listener left there steps on in
the next simulation the process starts)::

    import libsumo as traci                      # or: import traci
    traci.start(["sumo", "-c", "my.sumocfg", *fcd_options("fcd.xml")])
    listener = CrosswindListener(traci, site, wind, zones, run_seed=42)
    listener_id = traci.addStepListener(listener)
    while traci.simulation.getMinExpectedNumber() > 0:
        traci.simulationStep()                   # the coupling steps after each one
    traci.removeStepListener(listener_id)        # cleanUp: the open events are closed
    traci.close()
    rows = listener.coupling.events.rows

**FCD with ``posLat``.** SUMO's FCD output does not write ``posLat`` (the lateral position in the lane,
where the coupling's offsets show) unless it is named: :func:`fcd_options` gives the options
(``--fcd-output FILE --fcd-output.attributes ...,posLat``) for SUMO's command line or a ``.sumocfg``
(``<fcd-output.attributes value="x,y,angle,speed,pos,lane,posLat"/>``).
"""
from __future__ import annotations

import traci

from .plugin import CrosswindCoupling

__all__ = ["FCD_ATTRIBUTES", "CrosswindListener", "fcd_options"]

#: FCD attributes with the lateral position in the lane (SUMO's defaults leave ``posLat`` out)
FCD_ATTRIBUTES = "x,y,angle,speed,pos,lane,posLat"


def fcd_options(path) -> list[str]:
    """SUMO options for an FCD output that shows the coupling's lateral offsets (``posLat``).

    Parameters
    ----------
    path : str or Path
        The FCD file.

    Returns
    -------
    list of str
        ``["--fcd-output", path, "--fcd-output.attributes", FCD_ATTRIBUTES]``.
    """
    return ["--fcd-output", str(path), "--fcd-output.attributes", FCD_ATTRIBUTES]


class CrosswindListener(traci.StepListener):
    """A :class:`~crosswind_traci.coupling.plugin.CrosswindCoupling` that SUMO steps itself.

    Parameters
    ----------
    traci_module : module
        ``libsumo`` or ``traci``, started.
    site : Site or sequence of Carriageway
        As for CrosswindCoupling.
    wind : WindSource
        As for CrosswindCoupling.
    zones : sequence of GustZone
        As for CrosswindCoupling.
    policy : PolicyController, optional
        Stepped before the coupling (as ``crosswind run`` does).
    **coupling_options
        Every keyword of CrosswindCoupling (``mode``, ``run_seed``, ``fleet``, ...).

    Attributes
    ----------
    coupling : CrosswindCoupling
    """

    def __init__(self, traci_module, site, wind, zones, *, policy=None, **coupling_options):
        self.traci = traci_module
        self.policy = policy
        self.coupling = CrosswindCoupling(traci_module, site, wind, zones, **coupling_options)
        self.finished = False

    def step(self, t=0):
        """One coupling step after SUMO's (``traci`` calls it); keeps the listener active.

        Parameters
        ----------
        t : float
            The time ``simulationStep`` was asked to reach (SUMO's argument; unused: the coupling reads
            SUMO's clock).

        Returns
        -------
        bool
            True (stay active).
        """
        if self.policy is not None:
            self.policy.step(float(self.traci.simulation.getTime()))
        self.coupling.step()
        return True

    def cleanUp(self):
        """Close the open events (``removeStepListener`` calls it; the socket client's ``close()`` too)."""
        if not self.finished:
            self.coupling.finish()
            self.finished = True
