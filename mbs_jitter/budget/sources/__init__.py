"""Budgets over every disturbance source: per-source frequency domain, multi-source time domain, speed sweep.

Modules
-------
response     the closed loop from the hub wrench at the centre of mass to the hub attitude (modal form)
frequency    the frequency-domain budget per source (lines and PSDs), the SADMs' share
time_domain  every source's wrench history through the loop; the check of the frequency domain
sweep        every wheel at each speed: RPE against speed, Campbell data, speeds to avoid
case         the budget's time-domain cases with the SADM and the sources (superposition)

The names below are re-exported here; the sources themselves are :mod:`mbs_jitter.sources`.
"""

from mbs_jitter.budget.sources.case import (CaseSources, SourcesCaseResult, SourcesCaseSummary, case_sources,
                                            simulate_case_with_sources, source_selection, with_wheel_momentum)
from mbs_jitter.budget.sources.frequency import (FREQUENCY_WEIGHT_CONVENTION, FrequencySourceBudget,
                                                 SourceContribution, frequency_source_budget, rpe_peak_factor,
                                                 sadm_contribution)
from mbs_jitter.budget.sources.response import WrenchResponse, wrench_response
from mbs_jitter.budget.sources.sweep import (WATCH_FRACTION, SpeedSweep, crossing_speeds_rpm, speed_sweep,
                                             wheel_mode_crossings)
from mbs_jitter.budget.sources.time_domain import TimeCheck, disturbance_responses, time_domain_check

__all__ = ["WrenchResponse", "wrench_response", "rpe_peak_factor", "SourceContribution", "FrequencySourceBudget",
           "frequency_source_budget", "sadm_contribution", "crossing_speeds_rpm", "disturbance_responses", "TimeCheck",
           "time_domain_check", "SpeedSweep", "speed_sweep", "wheel_mode_crossings", "WATCH_FRACTION", "FREQUENCY_WEIGHT_CONVENTION",
           "with_wheel_momentum", "SourcesCaseSummary", "SourcesCaseResult", "simulate_case_with_sources",
           "source_selection", "CaseSources", "case_sources"]
