"""The time-domain budget with the SADM and the sources together (superposition on the budget's closed loop).

The case is the budget's own (:func:`mbs_jitter.budget.sources.simulate_case_with_sources`); its
per-source figures are checked against the frequency-domain budget of the same loop.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from mbs_jitter.budget.sources import (case_sources, frequency_source_budget, simulate_case_with_sources,
                                       with_wheel_momentum, wrench_response)
from mbs_jitter.scenario import build_spacecraft, load_scenario

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.mark.slow
def test_sadm_and_sources_together():
    scenario = load_scenario(EXAMPLES / "wheels.toml")
    sadm, aocs, budget = scenario.tables()
    budget = budget.with_updates(duration_s=40.0, settle_s=10.0, mu=(16,))
    chosen = case_sources(scenario, ["sadm", "wheels", "cryocooler"])
    case = simulate_case_with_sources(scenario, sadm, aocs, budget, mu=16, n_red=180.0, select=chosen)
    assert set(case.contributions) == {"sadm", "rw1", "rw2", "rw3", "rw4", "cryocooler"}
    # the loop the case ran on: the spacecraft with every wheel's momentum on the hub
    sc, _, _ = with_wheel_momentum(scenario, build_spacecraft(scenario), chosen.every)
    resp = wrench_response(sc, sadm, aocs)
    fb = frequency_source_budget(resp, chosen.selected, window_s=budget.window_s)
    # each source alone in the time domain (started in its steady state): its APE RMS is the frequency domain's
    for name in ("rw1", "rw2", "rw3", "rw4", "cryocooler"):
        for a in ("x", "y"):
            assert case.contributions[name]["ape_rms_rad"][a] == pytest.approx(fb[name].metrics.ape.rms_exact()[a],
                                                                              rel=0.05)
    # independent sources: RMS RPE^2 of the total is the sum of the sources' (SADM lines apart from the wheels')
    total = case.summary().to_dict()
    for a in ("x", "y"):
        s = sum(c["rpe_rms_rad"][a] ** 2 for c in case.contributions.values())
        assert case.metrics.rpe.rms_rad()[a] ** 2 == pytest.approx(s, rel=0.1)
    assert total["contributions"] == case.contributions
