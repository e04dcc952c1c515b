"""The scenario tables the budget needs, with the reference values when a table is absent."""

from __future__ import annotations

from mbs_jitter.budget.config import AocsConfig, BudgetConfig
from mbs_jitter.sadm.params import SadmConfig

__all__ = ["scenario_tables"]


def scenario_tables(scenario) -> tuple[SadmConfig, AocsConfig, BudgetConfig]:
    """``([sadm], [aocs], [budget])`` of a scenario.

    A missing table is the reference case's (the paper's values and this project's stated
    assumptions); the budget's assumptions say which tables were absent.
    """
    sadm = scenario.sadm if scenario.sadm is not None else SadmConfig()
    aocs = scenario.aocs if scenario.aocs is not None else AocsConfig()
    budget = scenario.budget if scenario.budget is not None else BudgetConfig()
    return sadm, aocs, budget


def absent_tables(scenario) -> list[str]:
    """Names of the budget's tables the scenario does not give (reference values used)."""
    return [n for n in ("sadm", "aocs", "budget") if getattr(scenario, n) is None]
