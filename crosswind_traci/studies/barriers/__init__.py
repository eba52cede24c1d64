"""Wind-barrier placement: layouts as data, their effect on common random numbers, conflicts and
protrusions avoided per km of barrier, cost, and the best layout for a given length.

- :mod:`.layouts`: the ``[[layout]]`` tables, their barriers as site features, the layout site files;
- :mod:`.effects`: counts, events avoided, cost and annuity, the best subset of barrier candidates;
- :mod:`.report`: CSV tables, plots and the report sections;
- :mod:`.study`: the study file, its sweep and :func:`run_study`.
"""
from __future__ import annotations

from .effects import (DEFAULT_COST_PER_M, DEFAULT_DISCOUNT_RATE, DEFAULT_LIFE_YEARS, annuity_factor, best_subset,
                      candidate_effects, count_table, layout_effects, retrim_length_m)
from .layouts import (ALL_CANDIDATES, DEFAULT_POROSITY, EXPOSED_KINDS, Layout, barrier_length_m, candidates_layout,
                      layout_features, layout_site, parse_layout, write_layout_site)
from .report import WHERE_BIN_M, protrusions_by_chainage, summary_text, write_outputs
from .study import BarrierStudy, load_results, load_study, parse_study, prepare_layouts, run_study, sweep_table

__all__ = ["ALL_CANDIDATES", "DEFAULT_COST_PER_M", "DEFAULT_DISCOUNT_RATE", "DEFAULT_LIFE_YEARS", "DEFAULT_POROSITY",
           "EXPOSED_KINDS", "WHERE_BIN_M", "BarrierStudy", "Layout", "annuity_factor", "barrier_length_m",
           "best_subset", "candidate_effects", "candidates_layout", "count_table", "layout_effects",
           "layout_features", "layout_site", "load_results", "load_study", "parse_layout", "parse_study",
           "prepare_layouts", "protrusions_by_chainage", "retrim_length_m", "run_study", "summary_text", "sweep_table",
           "write_layout_site", "write_outputs"]
