"""The budget's case with the selected sources (the hook of ``budget --sources``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from mbs_jitter.budget.sources import (disturbance_responses, simulate_case_with_sources, with_wheel_momentum,
                                       wrench_response)
from mbs_jitter.config import BudgetConfig
from mbs_jitter.scenario import build_spacecraft, load_scenario
from mbs_jitter.sources import source_set

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"

SOURCES = """
[sources.wheel_models.w]
polar_inertia_kg_m2 = 0.06
radial_force = { harmonics = [1.0, 2.0], coefficients = [1.0e-5, 1.0e-6], unit = "kg m" }
[sources.wheels.rw1]
model = "w"
position_m = [0.4, 0.4, -0.6]
axis = [0.0, 0.0, 1.0]
speed = { profile = "constant", rpm = 1200.0 }
[sources.harmonic.cryo]
kind = "force"
position_m = [0.0, 0.0, 1.2]
direction = [1.0, 0.0, 0.0]
fundamental_hz = 50.0
harmonics = [1.0]
amplitudes = [0.2]
"""


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    p = tmp_path_factory.mktemp("case") / "s.toml"
    p.write_text((EXAMPLES / "direct_entry.toml").read_text() + SOURCES)
    return load_scenario(p)


def test_sources_alone(scenario):
    sadm, aocs, _ = scenario.tables()
    budget = BudgetConfig(duration_s=12.0, settle_s=2.0)
    case = simulate_case_with_sources(scenario, sadm, aocs, budget, mu=16, n_red=180.0, select=("wheels", "cryo"))
    assert set(case.contributions) == {"rw1", "cryo"}
    # the total is the sum of the sources' histories through the loop (with the wheels' momentum on the hub)
    ss = source_set(scenario.sources)
    sc, h, _ = with_wheel_momentum(scenario, build_spacecraft(scenario), ss)
    np.testing.assert_allclose(h, [0.0, 0.0, 0.06 * 1200 * 2 * np.pi / 60], rtol=1e-12)
    ys = disturbance_responses(wrench_response(sc, sadm, aocs), ss, budget.structure_dt_s, case.t_s.size - 1)
    np.testing.assert_allclose(case.att_rad, ys["rw1"] + ys["cryo"], rtol=1e-12, atol=1e-20)
    # the stored attitude is the total's at the storage instants
    k = int(round(budget.store_dt_s / budget.structure_dt_s))
    np.testing.assert_allclose(case.outputs[:, :3], case.att_rad[::k][: case.outputs.shape[0]], rtol=1e-12)
    row = case.summary().to_dict()
    assert row["contributions"]["cryo"]["rpe_max_rad"]["y"] > 0.0 and "rpe_max_rad_by_convention" in row
    # the contributions are each source alone under the case's convention; they do not add in variance, and the
    # ratio reported is the sum of their squared RPE RMS over the total's, recomputed here from the histories
    from mbs_jitter.pointing import pointing_metrics

    assert row["contributions_convention"] == budget.convention == row["convention"]
    assert row["contributions_add_in_variance"] is False
    settle = min(budget.settle_s, max(0.0, case.t_s[-1] - budget.window_s))
    alone = {n: pointing_metrics(case.t_s, ys[n], window_s=budget.window_s, settle_s=settle,
                                 convention=budget.convention, axes=("x", "y", "z")).rpe.rms_rad() for n in ys}
    for a in "xyz":
        s = sum(alone[n][a] ** 2 for n in ys)
        assert row["contributions_rpe_rms_sum_of_squares_ratio"][a] == pytest.approx(s / row["rpe_rms_rad"][a] ** 2,
                                                                                    rel=1e-9)
    ds = case.to_dataset()
    assert "contributions" in ds.attrs["summary_json"]


def test_unknown_source(scenario):
    sadm, aocs, _ = scenario.tables()
    with pytest.raises(ValueError, match="no source named 'nope'"):
        simulate_case_with_sources(scenario, sadm, aocs, BudgetConfig(duration_s=12.0, settle_s=2.0), mu=16,
                                   n_red=180.0, select=("sadm", "nope"))


@pytest.mark.slow
def test_with_the_sadm(scenario):
    from mbs_jitter.budget.closed_loop import simulate_case

    sadm, aocs, _ = scenario.tables()
    budget = BudgetConfig(duration_s=30.0, settle_s=5.0)
    case = simulate_case_with_sources(scenario, sadm, aocs, budget, mu=16, n_red=180.0,
                                      select=("sadm", "wheels", "cryo"))
    ss = source_set(scenario.sources)
    sc, _, _ = with_wheel_momentum(scenario, build_spacecraft(scenario), ss)
    alone = simulate_case(sc, sadm, aocs, budget, mu=16, n_red=180.0)
    # the SADM's contribution is the SADM case itself; the sources add to it
    for a in "xyz":
        assert case.contributions["sadm"]["rpe_max_rad"][a] == pytest.approx(alone.rpe_max_rad[a], rel=1e-12)
    ys = disturbance_responses(wrench_response(sc, sadm, aocs), ss, budget.structure_dt_s, case.t_s.size - 1)
    np.testing.assert_allclose(case.att_rad, np.asarray(alone.att_rad) + ys["rw1"] + ys["cryo"], rtol=1e-9,
                               atol=1e-15)


def test_source_selection(scenario):
    from mbs_jitter.budget.sources import source_selection

    assert source_selection(scenario, None) == ("sadm", "rw1", "cryo")
    assert source_selection(load_scenario(EXAMPLES / "direct_entry.toml"), None) is None
    assert source_selection(scenario, ["sadm", "wheels", "sadm"]) == ("sadm", "wheels")
    with pytest.raises(ValueError, match="--sources = 'sadm,nope': no source named 'nope'; known: sadm, wheels, rw1"):
        source_selection(scenario, ["sadm", "nope"])
    with pytest.raises(ValueError, match="--sources = '': empty"):
        source_selection(scenario, [])


def test_momentum_of_unselected_wheels(scenario):
    # a wheel spins whether or not its disturbance is in the budget: the hub keeps its momentum
    sadm, aocs, _ = scenario.tables()
    case = simulate_case_with_sources(scenario, sadm, aocs, BudgetConfig(duration_s=3.0, settle_s=1.0), mu=16,
                                      n_red=180.0, select=("cryo",))
    assert set(case.contributions) == {"cryo"}
    hz = 0.06 * 1200 * 2 * np.pi / 60
    assert f"{round(hz, 6)}" in case.assumptions["hub_angular_momentum_N_m_s"]


def test_budget_assumptions_name_the_sources_run(scenario, tmp_path):
    """The budget's top-level ``disturbances`` are the sources its cases ran with, not the SADM's alone."""
    import json

    import xarray as xr

    from mbs_io import netcdf_engine
    from mbs_jitter.budget.sources import case_sources
    from mbs_jitter.budget.study import SADM_ONLY, SweepTables
    from mbs_jitter.jobs.budget import BudgetOptions, run_budget

    result = run_budget(scenario, BudgetOptions(mu=(8,), duration_s=3.0, settle_s=1.0, workers=1, out_dir=tmp_path))
    top = result.assumptions["disturbances"]
    assert top.startswith("selected sources: sadm, rw1, cryo (the SADM in closed loop, the others' responses added")
    assert "SADM torques only" not in top
    # the case's own assumptions name the same sources; budget.json and summary.md carry the top-level line
    with xr.open_dataset(result.cases[0].file, engine=netcdf_engine()) as ds:
        assert json.loads(ds.attrs["assumptions_json"])["disturbances"] == "selected sources: sadm, rw1, cryo"
    assert json.loads((tmp_path / "budget.json").read_text(encoding="utf-8"))["assumptions"]["disturbances"] == top
    assert f"- disturbances: {top}" in (tmp_path / "summary.md").read_text(encoding="utf-8")
    # "SADM torques only" exactly when it is true: --sources sadm, or a scenario without [sources]
    sadm, aocs, budget = scenario.tables()
    assert SweepTables(sadm, aocs, budget, case_sources(scenario, ("sadm",))).disturbances() == SADM_ONLY
    assert SweepTables.of(load_scenario(EXAMPLES / "direct_entry.toml")).disturbances() == SADM_ONLY
    wheels = SweepTables(sadm, aocs, budget, case_sources(scenario, ("wheels",))).disturbances()
    assert wheels.startswith("selected sources: rw1 (the SADM drives not simulated)")
