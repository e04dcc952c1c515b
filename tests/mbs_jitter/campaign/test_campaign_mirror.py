"""The campaign's mirror stage: the table's keys and errors, the mirror statistics against hand
computation, the RPE convention of the samples, and a short mirror campaign end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from mbs_jitter.campaign.summary import summarise, wilson_interval
from mbs_jitter.results import Requirements
from mbs_jitter.config.campaign import CampaignConfig
from mbs_jitter.errors import ScenarioError
from mbs_jitter.scenario import load_scenario, reference_scenario_path

DELAY = {"fsm_delay_ms": {"values": [1.0, 20.0]}}


def _cfg(**kw):
    return CampaignConfig.model_validate({"parameters": {"tilt_deg": {"low": 0.0, "high": 1.0}}, **kw})


def test_the_mirror_is_on_when_asked_or_when_a_mirror_parameter_is_varied():
    from mbs_jitter.config.campaign import parameter_kind

    assert not _cfg().mirror_on
    assert _cfg(mirror=True, fsm_delay_ms=10.0).mirror_on
    assert CampaignConfig.model_validate({"parameters": DELAY}).mirror_on
    rate = CampaignConfig.model_validate({"parameters": {"fsm_frame_rate_hz": {"low": 10.0, "high": 100.0}},
                                          "fsm_delay_ms": 5})
    assert rate.mirror_on and rate.fsm_delay_ms == pytest.approx(5.0, rel=0, abs=0)  # TOML integer as ms
    assert parameter_kind("fsm_delay_ms") == parameter_kind("fsm_frame_rate_hz") == "fsm"


@pytest.mark.parametrize("table,msg", [
    ({"parameters": DELAY, "mirror": False}, "mirror = false but fsm_delay_ms varied"),
    ({"parameters": DELAY, "metric": "fast"}, "metric = \"time\" or \"both\""),
    ({"parameters": {"tilt_deg": {"low": 0, "high": 1}}, "mirror": True}, "needs the CCD delay"),
    ({"parameters": DELAY, "fsm_delay_ms": 1.0}, "both a fixed value of the table and a parameter"),
    ({"parameters": {"fsm_delay_ms": {"mean": 10.0, "std": 1.0}}}, "use truncated_normal or uniform"),
    ({"parameters": {"fsm_delay_ms": {"low": 1.0, "high": 150.0}}}, r"must lie in \[0, 100\]"),
    ({"parameters": {"fsm_frame_rate_hz": {"values": [0.0, 10.0]}}, "fsm_delay_ms": 1.0}, r"must lie in \(0, 1000\]"),
    ({"parameters": {"tilt_deg": {"low": 0, "high": 1}}, "fsm_delay_ms": 1.0}, "set mirror = true"),
    ({"parameters": {"tilt_deg": {"low": 0, "high": 1}}, "mirror": True, "fsm_delay_ms": 101.0},
     "less than or equal to 100"),
])
def test_bad_mirror_tables_are_refused(table, msg):
    with pytest.raises(ValueError, match=msg):
        CampaignConfig.model_validate(table)


def test_a_bad_mirror_key_names_the_file_and_line(tmp_path):
    p = tmp_path / "s.toml"
    text = reference_scenario_path().read_text(encoding="utf-8") + (
        "\n[campaign]\nsamples = 2\nfsm_frame_rate_hz = -5.0\nmirror = true\nfsm_delay_ms = 1.0\n"
        "[campaign.parameters]\ntilt_deg = { low = 0.0, high = 1.0 }\n")
    p.write_text(text, encoding="utf-8")
    line = text.splitlines().index("fsm_frame_rate_hz = -5.0") + 1
    with pytest.raises(ScenarioError, match=rf"{p}:{line}: key 'campaign.fsm_frame_rate_hz'"):
        load_scenario(p)


def test_a_switch_on_beyond_the_record_is_refused_before_any_sample(tmp_path):
    from mbs_jitter.campaign.tables import CampaignTable
    from mbs_jitter.jobs.campaign import CampaignOptions, run_campaign_job

    # 30 s samples: the loop's 10 s of settling and one 0.1 s window must follow the switch-on
    cfg = CampaignConfig.model_validate({"parameters": DELAY, "samples": 2, "time_duration_s": 30.0,
                                         "time_settle_s": 5.0, "fsm_switch_on_s": 25.0})
    out = tmp_path / "out"
    with pytest.raises(ScenarioError, match=r"campaign.fsm_switch_on_s = 25 s: must be in \[0, 19.9\] s"):
        run_campaign_job(load_scenario(), CampaignTable(cfg, "t.toml"), CampaignOptions(out=out, threads=True))
    assert not (out / "samples").exists()


def _record(i, rpe_open, rpe_fsm, ape_fsm, delay):
    return {"index": i, "status": "ok", "parameters": {"fsm_delay_ms": delay},
            "ape_rad": {"x": 1e-6, "y": 2e-6, "z": 1e-7}, "rpe_rad": {"x": 1e-9, "y": rpe_open, "z": 1e-10},
            "fsm": {"ape_max_rad": {"x": 1e-7, "y": ape_fsm}, "rpe_max_rad": {"x": 1e-10, "y": rpe_fsm},
                    "rpe_open_max_rad": {"x": 1e-9, "y": rpe_open}}}


def test_mirror_statistics_against_hand_computation():
    # five samples; the corrected RPE y grows with the delay: 10, 20, 24, 30, 40 nrad against 25 nrad
    rpe = [10e-9, 20e-9, 24e-9, 30e-9, 40e-9]
    opened = [100e-9, 60e-9, 48e-9, 45e-9, 40e-9]
    recs = [_record(i, o, r, 1e-6, d) for i, (o, r, d) in enumerate(zip(opened, rpe, [1.0, 5.0, 8.0, 12.0, 20.0]))]
    recs.append({"index": 5, "status": "failed", "error": "FsmParameterError: no gain"})
    s = summarise(recs, ["fsm_delay_ms"], Requirements(180e-6, 25e-9), n_samples=6, n_bootstrap=200)
    m = s.mirror
    assert m.n == 5
    assert (m.prob_rpe_ok.met, m.prob_rpe_ok.of) == (3, 5)  # 10, 20 and 24 nrad meet 25 nrad
    assert m.prob_rpe_ok.interval == wilson_interval(3, 5)
    assert (m.prob_ape_ok.met, m.prob_ape_ok.of) == (5, 5)
    assert m.rpe_rad.y.p50 == pytest.approx(24e-9, rel=1e-12)  # the median of five
    assert m.rpe_rad.y.p100 == pytest.approx(40e-9, rel=1e-12)
    assert m.rpe_rad.x.mean == pytest.approx(1e-10, rel=1e-12)
    # uncorrected / corrected: 10, 3, 2, 1.5, 1 -> median 2
    assert m.rpe_gain == pytest.approx(2.0, rel=1e-12)
    # the corrected RPE is a monotone function of the delay: Spearman rho = 1
    assert m.sensitivity[0].parameter == "fsm_delay_ms" and m.sensitivity[0].spearman_rho == pytest.approx(1.0)
    # without the mirror the campaign's own probability counts the uncorrected RPE: none of them meets 25 nrad
    assert s.prob_rpe_ok.met == 0
    d = s.to_dict()
    assert d["mirror"]["prob_rpe_ok"]["met"] == 3
    assert "mirror" not in summarise([{**r, "fsm": None} for r in recs[:5]], ["fsm_delay_ms"],
                                     Requirements(180e-6, 25e-9), n_samples=5).to_dict()


def test_the_samples_take_the_scenarios_convention_else_the_projects_default(tmp_path):
    from mbs_jitter.campaign.study import content_digest
    from mbs_jitter.campaign.task import sample_convention
    from mbs_jitter.pointing import DEFAULT_CONVENTION

    ref = reference_scenario_path().read_text(encoding="utf-8")
    lines = [ln for ln in ref.splitlines() if not ln.startswith("convention")]
    assert len(lines) == len(ref.splitlines()) - 1  # the reference gives one [budget] convention
    bare = tmp_path / "bare.toml"
    bare.write_text("\n".join(lines) + "\n", encoding="utf-8")
    given = tmp_path / "given.toml"
    given.write_text("\n".join(lines).replace("[budget]", '[budget]\nconvention = "disjoint"') + "\n",
                     encoding="utf-8")
    s_bare, s_given = load_scenario(bare), load_scenario(given)
    assert sample_convention(s_bare) == DEFAULT_CONVENTION
    assert sample_convention(s_given) == "disjoint"
    assert sample_convention(load_scenario()) == load_scenario().budget.convention
    cfg = _cfg()
    assert content_digest(s_bare, cfg) != content_digest(s_given, cfg)


MIRROR = """
[campaign]
samples = 2
plan = "grid"
time_duration_s = 10.6
time_settle_s = 0.4
fsm_frame_rate_hz = 200.0
[campaign.parameters]
fsm_delay_ms = { values = [1.07, 20.0] }
"""


@pytest.mark.slow
def test_a_mirror_campaign_end_to_end(tmp_path):
    """Two 10.6 s samples (the mirror on at 0.4 s, statistics from 10.4 s), delays 1.07 and 20 ms, a
    200 frames/s camera, the [budget] table's camera model."""
    from mbs_jitter.budget.closed_loop import simulate_case
    from mbs_jitter.cli import app
    from mbs_jitter.config.campaign import DEFAULT_SAMPLE_FIDELITY
    from mbs_jitter.fsm.correction import correct_line_of_sight
    from mbs_jitter.fsm.design import synthesize_pi
    from mbs_jitter.fsm.loop import CcdParameters
    from mbs_jitter.fsm.model import identified_parameters
    from mbs_jitter.scenario import build_spacecraft

    scen = tmp_path / "s.toml"
    scen.write_text(reference_scenario_path().read_text(encoding="utf-8") + MIRROR, encoding="utf-8")
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", str(scen), "--out", str(out), "--threads", "--workers", "1", "--json",
                                 "--no-plot"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    recs = {int(p.stem.split("_")[1]): json.loads(p.read_text()) for p in (out / "samples").glob("sample_*.json")}
    f1, f20 = recs[0]["fsm"], recs[1]["fsm"]
    # the delay line runs at the 0.2 ms structure step: 1.07 ms -> 5 steps = 1.0 ms (recorded beside the one asked)
    assert (f1["delay_asked_ms"], f1["delay_ms"]) == (1.07, pytest.approx(1.0, rel=1e-12))
    assert (f1["switch_on_s"], f1["statistics_from_s"]) == (pytest.approx(0.4), pytest.approx(10.4))
    _, _, btab = load_scenario(scen).tables()  # the camera the table does not set: the [budget] table's
    assert (f1["frame_rate_hz"], f1["camera"], f1["exposure_fraction"]) == (200.0, btab.fsm_camera,
                                                                             btab.fsm_exposure_fraction)
    # the mirror corrects the line of sight: at 1 ms it takes the RPE y well below the uncorrected one, and a
    # 20 ms delay (a lower crossover) corrects less
    assert f1["rpe_max_rad"]["y"] < 0.5 * f1["rpe_open_max_rad"]["y"]
    assert f20["rpe_max_rad"]["y"] > f1["rpe_max_rad"]["y"]
    assert f20["design"]["crossover_hz"] < f1["design"]["crossover_hz"]
    # the record's figures are mbs_jitter.fsm.correction's on the sample's own line of sight
    scenario = load_scenario(scen)
    sadm, aocs, budget = scenario.tables()
    b = budget.with_updates(duration_s=10.6, settle_s=0.4)
    # on the samples' drive, the campaign's default fidelity (not the scenario's [sadm] one, the budget's)
    case = simulate_case(build_spacecraft(scenario), sadm.with_updates(fidelity=DEFAULT_SAMPLE_FIDELITY), aocs, b,
                         mu=sadm.mu, n_red=sadm.n_red)
    design = synthesize_pi(identified_parameters(), CcdParameters(1e-3, 200.0, btab.fsm_camera,
                                                                  btab.fsm_exposure_fraction))
    c = correct_line_of_sight(case.t_s, case.att_rad, designs=[design], ape_requirement_rad=b.ape_requirement_rad,
                              rpe_requirement_rad=b.rpe_requirement_rad, window_s=b.window_s,
                              convention=b.convention, switch_on_s=0.4)[0]
    assert f1["rpe_max_rad"]["y"] == pytest.approx(c.rpe_max_rad["y"], rel=1e-9)
    assert f1["design"]["kp"] == pytest.approx(design.gains.kp_V_per_rad, rel=1e-12)
    # the summary's probability with the mirror: Wilson on the two corrected samples
    m = d["mirror"]
    met = sum(max(recs[i]["fsm"]["rpe_max_rad"].values()) <= b.rpe_requirement_rad for i in (0, 1))
    assert (m["n"], m["prob_rpe_ok"]["met"]) == (2, met)
    assert m["prob_rpe_ok"]["interval"] == list(wilson_interval(met, 2))
    assert "200 frames/s" in d["assumptions"]["mirror"] and btab.fsm_camera in d["assumptions"]["mirror_camera"]
    # --rerun compares the mirror's figures too
    r = CliRunner().invoke(app, ["campaign", str(scen), "--out", str(out), "--rerun", "0", "--json"])
    assert r.exit_code == 0, r.output
    again = json.loads(r.stdout)
    assert again["same_as_stored"] is True and again["record"]["fsm"]["rpe_max_rad"] == f1["rpe_max_rad"]
    assert np.isfinite(again["record"]["fsm"]["design"]["pm_deg"])


def test_the_readme_mirror_table_is_valid_for_the_reference_case():
    import re
    import tomllib
    from pathlib import Path

    from mbs_jitter.campaign.mirror import check_mirror

    readme = (Path(__file__).resolve().parents[3] / "mbs_jitter" / "campaign" / "README.md").read_text()
    block = readme[readme.index("## The mirror stage"):]
    block = block[block.index("    [campaign]\n"):]
    block = block[:block.index("\n\n")]
    cfg = CampaignConfig.model_validate(tomllib.loads(re.sub(r"^    ", "", block, flags=re.M))["campaign"])
    assert cfg.mirror_on and cfg.fsm_frame_rate_hz == pytest.approx(200.0, rel=0, abs=0)
    check_mirror(cfg, load_scenario().tables()[2])  # switch-on at the reference's 100 s settling: accepted
    main = readme[readme.index("## The `[campaign]` table"):]
    main = main[main.index("    [campaign]\n"):]
    main = main[:main.index("\n\n")]
    assert CampaignConfig.model_validate(tomllib.loads(re.sub(r"^    ", "", main, flags=re.M))["campaign"]).mirror_on
