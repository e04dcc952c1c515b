"""The scenario's tables as validated, frozen parameter sets (pydantic), below everything that uses them.

Modules
-------
limits       the literals, bounds and unit factors more than one module checks (no pydantic: the floor)
sadm         ``[sadm]``: motor, driver, gearbox, rigid load, simulation (:class:`SadmConfig`)
budget       ``[aocs]`` and ``[budget]``: attitude control, requirements, sweep, steps
uncertainty  ``[uncertainty]``: the uncertain parameters of the LFT
campaign     ``[campaign]``: uncertain parameters, plan and metric of a campaign

Each field carries its unit and its source (``paper`` or ``assumption``). The scenario
loader (:mod:`mbs_jitter.scenario`) is built on these; nothing here imports it, the
capabilities' packages or any engine.

The tables are imported when first asked for (``from mbs_jitter.config import SadmConfig``),
so that importing :mod:`mbs_jitter.config.limits` alone loads no pydantic (the command line
reads its bounds at start-up).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from mbs_jitter.config.budget import AocsConfig, BudgetConfig
    from mbs_jitter.config.campaign import CampaignConfig, ParameterSpec
    from mbs_jitter.config.limits import FIDELITIES
    from mbs_jitter.config.sadm import SadmConfig, SadmConfigError
    from mbs_jitter.config.uncertainty import UncertaintyConfig

__all__ = ["AocsConfig", "BudgetConfig", "CampaignConfig", "ParameterSpec", "FIDELITIES", "SadmConfig",
           "SadmConfigError", "UncertaintyConfig"]

#: name -> the module of this package that defines it
_HOME = {"AocsConfig": "budget", "BudgetConfig": "budget", "CampaignConfig": "campaign",
         "ParameterSpec": "campaign", "FIDELITIES": "limits", "SadmConfig": "sadm", "SadmConfigError": "sadm",
         "UncertaintyConfig": "uncertainty"}


#: the modules of this package (``mbs_jitter.config.budget`` after ``import mbs_jitter.config``)
_MODULES = ("budget", "campaign", "limits", "sadm", "sources", "uncertainty")


def __getattr__(name: str) -> Any:
    if name in _MODULES:
        return importlib.import_module(f"{__name__}.{name}")
    home = _HOME.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{home}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
