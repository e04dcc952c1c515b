"""The jitter budget: the SADM-driven flexible spacecraft in closed loop, its pointing metrics and studies.

Modules
-------
closed_loop the user tier: discretised structure, one case -> :class:`CaseResult` and its row; the
            compiled multi-rate loop it drives is :mod:`mbs_jitter._kernels.closed_loop`
study       sweeps over micro-step ratio and reduction (on :mod:`mbs_jitter.parallel`), results files
frequency   the frequency-domain budget (stationary line spectra), the SADM harmonics
calibrate   the search of assumed gearbox values for the paper's findings
plots       figures (matplotlib imported lazily)
report      the report folder of a budget result

The ``[aocs]`` and ``[budget]`` tables are :mod:`mbs_jitter.config.budget` (re-exported here);
the jobs that run all this are :mod:`mbs_jitter.jobs.budget`, ``jobs.calibrate`` and ``jobs.demo``.
"""

from mbs_jitter.config.budget import AocsConfig, BudgetConfig

__all__ = ["AocsConfig", "BudgetConfig"]
