"""The example scenario examples/wheels.toml: contributions that add up, and the time domain (issue's check)."""

from __future__ import annotations

from pathlib import Path

import pytest

from mbs_jitter.jobs.sources import SourcesOptions, run_sources
from mbs_jitter.scenario import load_scenario

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


@pytest.mark.slow
def test_example_budget_adds_up_and_matches_the_time_domain():
    r = run_sources(load_scenario(EXAMPLES / "wheels.toml"), SourcesOptions(speeds_rpm=(1000.0, 2000.0)))
    b = r.budget
    assert {c.name for c in b.contributions} == {"rw1", "rw2", "rw3", "rw4", "cryocooler", "mechanisms", "sadm"}
    for metric in ("APE", "RPE"):
        for a in "xyz":
            assert sum(c.variance_rad2(metric)[a] for c in b.contributions) == pytest.approx(
                b.total_variance_rad2(metric)[a], rel=1e-12)
    for a in "xyz":  # the sources simulated together (stationary: constant speeds) against the frequency domain
        assert r.time_check.ratio_rpe[a] == pytest.approx(1.0, abs=0.05)
        assert r.time_check.ratio_ape[a] == pytest.approx(1.0, abs=0.05)
