"""The README's main job: a small demonstration of risk curves, closure thresholds and barrier placement.

    python analysis/demo.py [--out results/demo] [--scenario SCENARIO.toml] [--workers N] [--full]

Same as `python -m crosswind_traci.studies.demo`: prints the bracketed readings per class and event type, the
recommended rule with its cost and the comparison with operators' practice, then the report's path.
`--full` runs the full study (hours) instead of the demonstration.
"""
import sys

from _common import ROOT  # noqa: F401
from crosswind_traci.studies.demo import main

if __name__ == "__main__":
    sys.exit(main())
