"""The jitter budget: the SADM-driven flexible spacecraft in closed loop, its pointing metrics and studies.

Modules
-------
closed_loop the user tier: discretised structure, one case -> :class:`CaseResult` and its row; the
            compiled multi-rate loop it drives is :mod:`mbs_jitter._kernels.closed_loop`
study       sweeps over micro-step ratio and reduction (on :mod:`mbs_jitter.parallel`), results files
frequency   the frequency-domain budget (stationary line spectra), the SADM harmonics
frequency_check the report's closed loop built once, its torque response and harmonics, the
            frequency check of the stationary case
sources     budgets over every disturbance source (a package: response, frequency, time_domain,
            sweep, case): per source in the frequency domain, the cases with the SADM, the speed sweep
calibrate   the calibration of the assumed values to the paper's findings (a package: parameters,
            findings, paper, probe, gearbox): the ranges, the objective, the searches and their record
screen      the calibration's frequency-domain screen of the drive's lines
plots       figures (matplotlib imported lazily)
source_plots the sources' figures (without pyplot) and their report (``write_report``)
report      the report folder of a budget result (``write_report``), the table's text

The ``[aocs]`` and ``[budget]`` tables are :mod:`mbs_jitter.config.budget` (re-exported here);
the jobs that run all this are :mod:`mbs_jitter.jobs.budget`, ``jobs.calibrate``, ``jobs.sources`` and ``jobs.demo``.
"""

from mbs_jitter.config.budget import AocsConfig, BudgetConfig

__all__ = ["AocsConfig", "BudgetConfig"]
