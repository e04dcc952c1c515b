"""Calibration of the reference case's assumed values (never the paper's) to the paper's findings.

Modules
-------
parameters  the assumed values, each with its plausible range and basis; applied to a scenario
findings    the paper's findings as the objective: evaluated on a case's figures, and scored
paper       the reference case's calibration (``calibrate --paper``): screen, short and full stages, the record
probe       the probe stage (``calibrate --paper --record FILE --probes``): what the search could not reach
gearbox     the earlier grid over the gearbox alone (``calibrate``), the calibrated scenario file (tomlkit)

The names below are re-exported here; the jobs that run them are :mod:`mbs_jitter.jobs.calibrate`.
"""

from mbs_jitter.budget.calibrate.findings import (FINDINGS, PAPER_CASES, CaseFigures, Finding, FindingResult,
                                                  Objective, evaluate_findings, objective)
from mbs_jitter.budget.calibrate.gearbox import (DECISIVE, RANGES, TRIALS, Calibration, Trial, TrialCase, TrialTask,
                                                 calibrate, calibrated_scenario_text, check_trials)
from mbs_jitter.budget.calibrate.paper import (DECISIVE_SHORT, NOT_REACHABLE, PAPER_GRID, SEARCH_MARGIN,
                                               PaperCalibration, PaperCaseTask, PaperTrial, calibrate_paper,
                                               screen_point)
from mbs_jitter.budget.calibrate.parameters import PARAMETERS, Parameter, apply_values, parameter
from mbs_jitter.budget.calibrate.probe import (MIRROR_NOT_REACHABLE, PAPER_PROBES, PROBE_COMMAND, PROBE_FRAME_RATES_HZ,
                                               PROBE_S, Probe, add_probe_stage, probe_paper)

__all__ = ["RANGES", "TRIALS", "DECISIVE", "TrialCase", "Trial", "Calibration", "TrialTask", "calibrate",
           "check_trials", "calibrated_scenario_text",
           "Parameter", "PARAMETERS", "PAPER_GRID", "PAPER_CASES", "DECISIVE_SHORT", "Finding", "FINDINGS",
           "SEARCH_MARGIN", "CaseFigures", "FindingResult", "Objective", "PaperTrial", "PaperCalibration",
           "evaluate_findings", "objective", "apply_values", "screen_point", "PaperCaseTask", "calibrate_paper",
           "parameter", "NOT_REACHABLE",
           "Probe", "PAPER_PROBES", "PROBE_S", "PROBE_FRAME_RATES_HZ", "PROBE_COMMAND", "probe_paper",
           "add_probe_stage", "MIRROR_NOT_REACHABLE"]
