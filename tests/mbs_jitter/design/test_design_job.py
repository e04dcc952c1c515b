"""The design job and command on short runs: the recommended design written and accepted by budget and campaign,
an interrupted run resumed, a space without a feasible point, bad input refused before any evaluation."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from mbs_jitter.config.design import DesignConfig
from mbs_jitter.jobs.design import DesignOptions, DesignTable, run_design_job

#: a short verification (20 s after 10 s): 1/4 micro-stepping passes the screen but not these runs, whose
#: start-up transient is still in the record; 1/16 passes both
SMALL = {"evaluations": 8, "population": 4, "seed": 2, "uncertainty_samples": 1, "verify": 2, "verify_samples": 1,
         "verify_duration_s": 20.0, "verify_settle_s": 10.0, "verify_fidelity": "averaged",
         "variables": {"mu": {"values": [4, 16]}, "n_red": {"values": [180.0]},
                       "i_peak_A": {"low": 2.0, "high": 2.5}, "k_gear_N_m_per_rad": {"low": 1e3, "high": 1.5e3}}}
ROOT = Path(__file__).resolve().parents[3]


def _table(**changes):
    return DesignTable(DesignConfig.model_validate({**SMALL, **changes}), "test space")


@pytest.fixture(scope="module")
def scenario():
    from mbs_jitter.scenario import load_scenario

    return load_scenario()


@pytest.fixture(scope="module")
def small_run(scenario, tmp_path_factory):
    out = tmp_path_factory.mktemp("design") / "out"
    return run_design_job(scenario, _table(), DesignOptions(out=out, workers=1, threads=True)), out


def _cli(*args, cwd):
    return subprocess.run([sys.executable, "-m", "mbs_jitter", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=900)


def test_the_recommended_design_is_verified_written_and_reported(small_run):
    result, out = small_run
    d = result.to_dict()
    rec = result.run.recommended
    assert rec is not None and rec.passed and rec.screen_passed
    # the best 1/4 design passed the screen and failed these short runs: verified first, never recommended
    first = result.run.candidates[0]
    assert first.params["mu"] == 4.0 and first.screen_passed and not first.passed and "RPE" in first.why
    assert rec.params["mu"] == 16.0 and f"trial {first.trial}" in result.run.recommendation
    assert rec.runs_ok == 2 and rec.runs_failed == 0 and rec.lost_steps is False   # nominal and 1 campaign sample
    assert rec.time_rpe_rad <= 25e-9 and rec.time_rpe_margin == pytest.approx(25e-9 / rec.time_rpe_rad - 1, rel=1e-12)
    assert rec.screen_over_time_rpe == pytest.approx(rec.screen_rpe_rad / rec.time_rpe_rad, rel=1e-12)
    assert {"design.json", "front.csv", "trade_space.png", "recommended.toml"} <= set(d["files"])
    assert json.loads((out / "design.json").read_text())["recommended"]["trial"] == rec.trial
    # the front: feasible and non-dominated, its CSV one line per point
    assert d["front"] and all(p["feasible"] for p in d["front"])
    assert len((out / "front.csv").read_text().splitlines()) == len(d["front"]) + 1
    # the ladder at N_red = 180 on the reference drive: the screen meets the RPE from 1/4 on (the paper's finding)
    assert [s["mu"] for s in d["mu_ladder"]] == [4, 16] and d["smallest_mu_met"] == 4
    assert {s["variable"] for s in d["sensitivity"]} == set(SMALL["variables"])
    assert "ECSS-E-ST-33-01C" in d["assumptions"]["torque_margin"]


def test_the_written_scenario_holds_the_design_and_budget_and_campaign_accept_it(small_run, tmp_path):
    from mbs_jitter.scenario import load_scenario

    result, out = small_run
    rec = result.run.recommended
    sc = load_scenario(out / "recommended.toml")
    assert sc.sadm.mu == int(rec.params["mu"]) and sc.sadm.i_peak_A == rec.params["i_peak_A"]
    assert sc.sadm.k_gear_N_m_per_rad == rec.params["k_gear_N_m_per_rad"] and sc.budget.mu == (sc.sadm.mu,)
    b = _cli("budget", str(out / "recommended.toml"), "--json", cwd=tmp_path)
    assert b.returncode == 0, b.stderr
    case = json.loads(b.stdout)["cases"][0]
    # the budget's case is the verification's nominal run (same scenario; worker processes with one BLAS thread
    # against this process's: the last digits may differ)
    assert max(case["rpe_max_rad"][a] for a in "xyz") == pytest.approx(rec.nominal_time_rpe_rad, rel=1e-3)
    c = _cli("campaign", str(out / "recommended.toml"), "--out", str(tmp_path / "camp"), "--json", "--no-plot",
             "--workers", "1", cwd=tmp_path)
    assert c.returncode == 0, c.stderr
    summary = json.loads(c.stdout)
    assert summary["n_ok"] == 1 and summary["prob_rpe_ok"]["estimate"] == 1.0
    # its one sample is the verification's campaign sample (y the worst axis)
    assert summary["metrics"]["rpe_rad"]["y"]["p100"] == pytest.approx(rec.campaign_rpe_rad, rel=1e-3)


def test_an_interrupted_run_resumes_without_evaluating_again(scenario, tmp_path):
    from mbs_jitter.errors import InputError

    out = tmp_path / "out"
    space = _table(verify=0)
    part = run_design_job(scenario, space, DesignOptions(out=out, workers=1, threads=True, stop_after=3))
    assert part.interrupted and part.run.n_evaluations == 3
    with pytest.raises(InputError, match="--resume"):
        run_design_job(scenario, space, DesignOptions(out=out, workers=1, threads=True))
    done = run_design_job(scenario, space, DesignOptions(out=out, workers=1, threads=True, resume=True))
    assert not done.interrupted and done.run.n_evaluations == 8
    assert done.run.skipped_stored == 3
    fresh = run_design_job(scenario, space, DesignOptions(out=tmp_path / "fresh", workers=1, threads=True))
    assert [p.to_dict() for p in done.run.front] == [p.to_dict() for p in fresh.run.front]


def test_a_space_without_a_feasible_point_is_a_result_with_the_best_miss(scenario, tmp_path):
    r = run_design_job(scenario, _table(rpe_margin=50.0, uncertainty_samples=0), DesignOptions(out=tmp_path / "o", workers=1, threads=True))
    run = r.run
    assert run.n_feasible == 0 and run.recommended is None and not run.candidates and not run.front
    best = run.best_infeasible
    assert best is not None and best.violation["rpe"] > 0
    assert best.violation["rpe"] == min(max(p.violation.values()) for p in
                                        [__import__("mbs_jitter.design.study", fromlist=["FrontPoint"]).FrontPoint.of(x)
                                         for x in r.records if x["status"] == "ok"])
    assert "misses by" in run.recommendation


def test_a_design_the_screen_passes_and_the_time_domain_fails_is_not_passed():
    from mbs_jitter.design.verify import check_candidate
    from mbs_jitter.results import Requirements

    screen = {"params": {"mu": 4.0}, "rpe_rad": 20e-9, "ape_rad": 1e-7, "feasible": True, "mirror": 0}
    nominal = {"status": "ok", "ape_rad": {"x": 1e-7, "y": 2e-7, "z": 0.0}, "rpe_rad": {"x": 1e-9, "y": 30e-9, "z": 0.0},
               "tracking": {"departure_rad": {"w": 1e-6}, "full_step_output_rad": 1e-4, "lost_steps": False}}
    c = check_candidate(0, screen, "x.toml", nominal, [], DesignConfig(), Requirements(180e-6, 25e-9))
    assert c.screen_passed and not c.passed and "RPE 30 nrad" in c.why
    assert c.screen_over_time_rpe == pytest.approx(20 / 30, rel=1e-12)
    lost = {**nominal, "rpe_rad": {"x": 0.0, "y": 10e-9, "z": 0.0},
            "tracking": {**nominal["tracking"], "lost_steps": True}}
    c = check_candidate(0, screen, "x.toml", lost, [], DesignConfig(), Requirements(180e-6, 25e-9))
    assert not c.passed and "lost steps" in c.why


def test_bad_input_exits_2_in_one_line_and_costs_no_evaluation(tmp_path):
    space = tmp_path / "space.toml"
    space.write_text("[design]\n[design.variables]\npole_count = { values = [2, 4] }\n", encoding="utf-8")
    res = _cli("design", "--space", str(space), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == ["error: design.variables.pole_count: the drive model has no variable "
                                               "'pole_count'; allowed: mu, n_red, alpha_full_deg, i_peak_A, "
                                               "k_detent_N_m, k_gear_N_m_per_rad, b_dyn_gear_N_m_s_per_rad, mirror, "
                                               "fsm_delay_ms, fsm_frame_rate_hz"]
    assert not (tmp_path / "out").exists()
    space.write_text("[design]\n[design.variables]\nk_gear_N_m_per_rad = { low = 1e3, high = 5e9 }\n", encoding="utf-8")
    res = _cli("design", "--space", str(space), "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert res.returncode == 2 and "5e+09 N m/rad is not accepted by the drive model" in res.stderr
    assert not (tmp_path / "out").exists()


def test_the_command_prints_the_front_and_the_ladder(tmp_path):
    space = tmp_path / "space.toml"
    space.write_text("[design]\nevaluations = 4\npopulation = 4\nuncertainty_samples = 0\nverify = 0\n"
                     "[design.variables]\nmu = { values = [2, 4] }\n", encoding="utf-8")
    res = _cli("design", "--space", str(space), "--out", str(tmp_path / "out"), "--threads", "--workers", "1",
               cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "design: 4 evaluations" in res.stdout
    assert "micro-step ladder at N_red = 180" in res.stdout and "smallest ratio meeting the RPE: robust 1/4" in res.stdout
    assert "no candidate verified (verify = 0)" in res.stdout


@pytest.mark.slow
def test_the_default_search_on_the_reference_case(tmp_path):
    # what `mbs-jitter design` runs by default (about half an hour on the 2 shared cores): the paper's finding
    # on the ladder (1/4 the smallest ratio meeting the RPE at N_red = 180) and a verified recommendation that
    # `mbs-jitter budget` confirms on its written scenario
    res = _cli("design", "--out", str(tmp_path / "des"), "--json", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["smallest_mu_met"] == 4 and d["smallest_mu_met_nominal"] == 4
    assert d["recommended"] is not None and d["recommended"]["passed"]
    b = _cli("budget", str(tmp_path / "des" / "recommended.toml"), "--json", cwd=tmp_path)
    assert b.returncode == 0, b.stderr
    case = json.loads(b.stdout)["cases"][0]
    assert max(case["rpe_max_rad"][a] for a in "xyz") <= 25e-9
