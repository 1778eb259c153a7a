"""Twin versus reduced equations: trajectory agreement, convergence orders, statistics, softness of the closure.

For a report section::

    from linkage.compare import run_comparison
    res = run_comparison("self", 0.06, 1.5, "report/compare", quick=True)   # dict; figures + summary.md

See :func:`linkage.compare.study.run_comparison` and docs/compare.md.
"""

from linkage.compare.cache import PartCache, settings_key
from linkage.compare.common import PAPER_CASES, place_state, state_distance
from linkage.compare.convergence import STUDIES, convergence_study, observed_order
from linkage.compare.statistics import block_permutation_test, compare_models, spectrum_test, z_test
from linkage.compare.study import PRESETS, compact, run_case, run_comparison, run_paper_study
from linkage.compare.trajectory import divergence, time_to_tolerance

__all__ = [
    "PAPER_CASES",
    "PRESETS",
    "STUDIES",
    "PartCache",
    "block_permutation_test",
    "compact",
    "compare_models",
    "convergence_study",
    "divergence",
    "observed_order",
    "place_state",
    "run_case",
    "run_comparison",
    "run_paper_study",
    "settings_key",
    "spectrum_test",
    "state_distance",
    "time_to_tolerance",
    "z_test",
]
