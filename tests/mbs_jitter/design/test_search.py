"""The search on the parallel engine: reproducible with a seed, the same on 1 and 2 workers, resumed without
re-evaluating, failures recorded, another search's folder refused."""

import math

import pytest

from mbs_jitter.config.design import DesignConfig
from mbs_jitter.design.search import distributions, objectives, run_search
from mbs_jitter.design.study import FrontPoint, pareto_front


#: every call of a Cheap task (the engine copies the task it sends to its worker threads)
CALLS: list = []


class Cheap:
    """A pure, cheap stand-in for the robust screen: power I^2, margin 1/(1 + k) - 0.3 + 0.1 log2(mu)."""

    def __init__(self, fail_mu=None):
        self.fail_mu = fail_mu

    @property
    def calls(self):
        return CALLS

    def __call__(self, params):
        CALLS.append(dict(params))
        mu = int(params["mu"])
        if mu == self.fail_mu:
            raise RuntimeError("this micro-step ratio diverges")
        margin = 1.0 / (1.0 + params["k_gear_N_m_per_rad"]) - 0.3 + 0.1 * math.log2(mu)
        return {"params": dict(params), "power_W": 40.0 * params["i_peak_A"] ** 2, "rpe_margin": margin, "ape_margin": 10.0,
                "mu": mu, "mirror": 0, "n_red": 180.0, "rpe_rad": 25e-9 / (1 + margin), "feasible": margin >= 0,
                "violation": {"rpe": -margin, "ape": -10.0, "torque": -1.0}, "torque": {"margin": 1.0}}


CFG = DesignConfig.model_validate({"evaluations": 20, "population": 6, "seed": 4, "variables": {
    "mu": {"values": [1, 2, 4, 8]}, "i_peak_A": {"low": 0.5, "high": 3.0},
    "k_gear_N_m_per_rad": {"low": 0.1, "high": 10.0, "log": True}}})


@pytest.fixture(scope="module")
def scenario():
    from mbs_jitter.scenario import load_scenario

    return load_scenario()


def _strip(records):
    return [{k: v for k, v in r.items() if k not in ("wall_s", "task_wall_s")} for r in records]


def test_same_seed_same_trials_and_front_on_1_and_2_workers(scenario, tmp_path):
    a = run_search(scenario, CFG, ({},), tmp_path / "a", threads=True, workers=1, task=Cheap())
    b = run_search(scenario, CFG, ({},), tmp_path / "b", threads=True, workers=2, task=Cheap())
    assert a.computed_now == b.computed_now == 20 and not a.interrupted
    assert _strip(a.records) == _strip(b.records)
    fa = pareto_front([FrontPoint.of(r) for r in a.records if r["status"] == "ok" and r["feasible"]])
    fb = pareto_front([FrontPoint.of(r) for r in b.records if r["status"] == "ok" and r["feasible"]])
    assert fa == fb and fa
    other = run_search(scenario, CFG.with_updates(seed=5), ({},), tmp_path / "c", threads=True, workers=1, task=Cheap())
    assert [r["params"] for r in other.records] != [r["params"] for r in a.records]


def test_an_interrupted_search_resumes_without_evaluating_again(scenario, tmp_path):
    whole = run_search(scenario, CFG, ({},), tmp_path / "whole", threads=True, workers=1, task=Cheap())
    first = Cheap()
    CALLS.clear()
    part = run_search(scenario, CFG, ({},), tmp_path / "part", threads=True, workers=1, task=first, stop_after=8)
    # 8 stored; the generation's other tasks may have run (as after Ctrl-C) but are not stored
    assert part.interrupted and part.computed_now == 8 and len(part.records) == 8
    stored = {r["index"] for r in part.records}
    CALLS.clear()
    second = Cheap()
    rest = run_search(scenario, CFG, ({},), tmp_path / "part", threads=True, workers=1, task=second)
    assert not rest.interrupted and rest.computed_now == 12 and rest.skipped_stored == 8
    missing = [r["params"] for r in whole.records if r["index"] not in stored]
    assert len(second.calls) == 12 and sorted(map(str, second.calls)) == sorted(map(str, missing))
    assert _strip(rest.records) == _strip(whole.records)
    again = Cheap()
    CALLS.clear()
    done = run_search(scenario, CFG, ({},), tmp_path / "part", threads=True, workers=1, task=again)
    assert done.computed_now == 0 and not again.calls and _strip(done.records) == _strip(whole.records)


def test_a_failed_evaluation_is_recorded_and_the_search_goes_on(scenario, tmp_path):
    run = run_search(scenario, CFG, ({},), tmp_path / "f", threads=True, workers=1, task=Cheap(fail_mu=2))
    failed = [r for r in run.records if r["status"] == "failed"]
    assert failed and all(r["params"]["mu"] == 2.0 for r in failed)
    assert "diverges" in failed[0]["error"]
    assert len(run.records) == 20


def test_a_folder_of_another_search_is_refused(scenario, tmp_path):
    from mbs_jitter.campaign.store import StoreError

    run_search(scenario, CFG, ({},), tmp_path / "s", threads=True, workers=1, task=Cheap())
    with pytest.raises(StoreError, match="another campaign"):
        run_search(scenario, CFG.with_updates(seed=9), ({},), tmp_path / "s", threads=True, workers=1, task=Cheap())


def test_the_space_as_optuna_distributions_and_the_objectives():
    from optuna.distributions import CategoricalDistribution, FloatDistribution

    d = distributions(CFG)
    assert isinstance(d["mu"], CategoricalDistribution) and d["mu"].choices == (1.0, 2.0, 4.0, 8.0)
    assert isinstance(d["k_gear_N_m_per_rad"], FloatDistribution) and d["k_gear_N_m_per_rad"].log and (d["k_gear_N_m_per_rad"].low, d["k_gear_N_m_per_rad"].high) == (0.1, 10.0)
    rec = Cheap()({"mu": 8.0, "i_peak_A": 1.0, "k_gear_N_m_per_rad": 1.0})
    assert objectives(rec) == [40.0, -(0.5 - 0.3 + 0.3), 3.0, 0.0]


def test_the_front_keeps_the_non_dominated_points():
    def p(trial, power, margin, mu=4, mirror=0):
        return FrontPoint(trial, {}, power, margin, 1.0, 1.0, 1e-9, mu, 180.0, mirror, True, {})

    pts = [p(0, 10, 0.5), p(1, 20, 1.0), p(2, 20, 0.4), p(3, 5, 0.1, mu=8), p(4, 30, 2.0, mirror=1)]
    assert [q.trial for q in pareto_front(pts)] == [3, 0, 1, 4]   # trial 2 is dominated by trial 0
