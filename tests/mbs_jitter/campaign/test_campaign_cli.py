"""``mbs-jitter campaign`` end to end on the budget (short time-domain samples, and two fast samples with
their time-domain check)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from mbs_jitter.cli import app

CAMPAIGN = """
[campaign]
samples = 2
plan = "random"
seed = 5
metric = "fast"
check_samples = 1
record_s = 10.0
settle_s = 5.0
time_duration_s = 3.0
time_settle_s = 1.0
[campaign.parameters]
tilt_deg = { low = 0.0, high = 90.0 }
"sadm.mu" = { values = [8, 16] }
"""


def _records(out):
    return [{k: v for k, v in json.loads(p.read_text()).items() if k not in ("task_wall_s", "wall_s")}
            for p in sorted((out / "samples").glob("sample_*.json"))]


@pytest.fixture
def umask_022():
    import os

    old = os.umask(0o022)
    yield
    os.umask(old)


def test_campaign_cli_runs_resumes_and_is_worker_independent(tmp_path, umask_022):
    cfile = tmp_path / "c.toml"
    cfile.write_text(CAMPAIGN)
    runner = CliRunner()
    outs = {}
    for w in (1, 2):
        out = tmp_path / f"out{w}"
        r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(out), "--workers", str(w), "--json"])
        assert r.exit_code == 0, r.output
        outs[w] = json.loads(r.stdout)
    s = outs[2]
    for key in ("n_samples", "n_done", "n_failed", "metrics", "prob_rpe_ok", "worst", "sensitivity"):
        assert key in s
    assert (s["n_samples"], s["n_done"], s["n_failed"], s["computed_now"]) == (2, 2, 0, 2)
    assert s["metrics"]["rpe_rad"]["y"]["p100"] > s["metrics"]["rpe_rad"]["x"]["p100"]  # y is the SADM axis
    # the fast screen's probability comes with its time-domain check on the worst sample
    c = s["time_check"]
    assert (c["indices"], c["n_checked"], c["n_failed"]) == ([s["worst"][0]["index"]], 1, 0)
    (cs,) = c["samples"]
    assert cs["fast_rpe_rad"] == s["worst"][0]["rpe_rad"]
    assert c["rpe_ratio"]["median"] == pytest.approx(max(cs["fast_rpe_rad"].values()) / max(cs["time_rpe_max_rad"].values()),
                                                     rel=1e-12, abs=0)
    assert c["duration_s"] == pytest.approx(3.0, rel=0, abs=0) and c["settle_s"] == pytest.approx(1.0, rel=0, abs=0)
    assert s["prob_rpe_ok"]["of"] == 2 and "time_check" in s["assumptions"]
    assert (tmp_path / "out2" / "time_check" / "samples" / f"sample_{cs['index']:07d}.json").is_file()
    assert sorted(s["figures"]) == ["histograms.png", "rpe_scatter.png"]
    assert s["campaign_table"] == str(cfile)
    # every file of the report is readable by others (mode 0644 under umask 022, as ordinary files)
    written = [p for p in (tmp_path / "out2").rglob("*") if p.is_file()]
    assert {p.name for p in written} >= {"summary.json", "campaign.json", "index.json", "histograms.png"}
    assert {oct(p.stat().st_mode & 0o777) for p in written} == {"0o644"}
    assert json.loads((tmp_path / "out2" / "summary.json").read_text())["metrics"] == s["metrics"]
    assert _records(tmp_path / "out1") == _records(tmp_path / "out2")  # same samples, same results
    # resume of a finished campaign: nothing recomputed, same summary; the worst sample in the time domain
    r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(tmp_path / "out2"), "--json",
                            "--verify-worst", "1"])
    assert r.exit_code == 0, r.output
    again = json.loads(r.stdout)
    (v,) = again["worst_time_domain"]
    assert v["index"] == s["worst"][0]["index"] and v["duration_s"] == pytest.approx(3.0, rel=0, abs=0)
    assert max(v["time_rpe_max_rad"], key=v["time_rpe_max_rad"].get) == "y"
    assert v["time_rpe_ok"] == (max(v["time_rpe_max_rad"].values()) <= 25e-9)
    assert again["computed_now"] == 0 and again["skipped_stored"] == 2
    assert again["metrics"] == s["metrics"]  # exact: the stored values themselves
    assert again["time_check"] == s["time_check"]  # the check's store resumed too
    # the same time-domain run; --verify-worst runs in the command's process, whose BLAS is multi-threaded
    # (Dask's worker processes run one BLAS thread): the sums' order, not the model, differs (measured 0.1 %)
    for a in "xyz":
        assert v["time_rpe_max_rad"][a] == pytest.approx(c["samples"][0]["time_rpe_max_rad"][a], rel=1e-2, abs=0)
    # the same folder refuses another campaign
    r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--seed", "6", "--out", str(tmp_path / "out2")])
    assert r.exit_code == 2 and "another campaign" in r.output


def test_campaign_cli_bad_option(tmp_path):
    cfile = tmp_path / "c.toml"
    cfile.write_text(CAMPAIGN)
    r = CliRunner().invoke(app, ["campaign", "--campaign", str(cfile), "--plan", "sobol", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "plan" in r.output and "grid" in r.output


@pytest.mark.parametrize("args,msg", [
    (["--samples", "200000"], "--samples = 200000: must be at most 100000: a campaign stores one file per sample"),
    (["--samples", "0"], "--samples = 0: must be a whole number in [1, inf)"),
    (["--workers", "65"], "--workers = 65: must be a whole number in [1, 64]"),
    (["--verify-worst", "-1"], "--verify-worst = -1: must be a whole number in [0, 100]"),
    (["--metric", "rms"], "--metric = 'rms': must be one of 'time', 'fast', 'both'"),
    (["--interval-width", "1.5"], "--interval-width = 1.5: must be a number in [1e-06, 0.999]"),
    (["--rerun", "-1"], "--rerun = -1: must be a whole number in [0, 99999]"),
    (["--check-samples", "0"], "--check-samples = 0: must be a whole number in [1, 1000]"),
    (["--scheduler", "not an address"], "--scheduler = 'not an address': must be a scheduler address"),
    # without a port Dask would wait, then fail: refused at once
    (["--scheduler", "garbage"], "--scheduler = 'garbage': must be a scheduler address with its port"),
    (["--scheduler", "tcp://10.0.0.5"], "--scheduler = 'tcp://10.0.0.5': must be a scheduler address with its port"),
])
def test_bad_options_are_one_line_and_exit_2(tmp_path, args, msg):
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", "--out", str(out), *args])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {msg}")  # one line, naming the option and the bounds
    assert not out.exists()  # refused before any work


def test_out_must_be_a_folder_and_verify_lft_needs_uncertainty(tmp_path):
    from pathlib import Path

    f = tmp_path / "a_file"
    f.write_text("x")
    r = CliRunner().invoke(app, ["campaign", "--out", str(f)])
    assert r.exit_code == 2 and f"--out {f}: exists and is not a folder" in r.output
    example = Path(__file__).resolve().parents[3] / "examples" / "direct_entry.toml"
    out = tmp_path / "lft"
    r = CliRunner().invoke(app, ["campaign", str(example), "--verify-lft", "--out", str(out)])
    assert r.exit_code == 2 and "--verify-lft needs an [uncertainty] table" in r.output
    assert not out.exists()  # refused before the samples


ALL_FAIL = """
[campaign]
samples = 2
[campaign.parameters]
"aocs.zeta" = { values = [-1.0] }
"""


def test_a_campaign_whose_samples_all_fail_exits_1(tmp_path):
    cfile = tmp_path / "c.toml"
    cfile.write_text(ALL_FAIL)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(out), "--threads",
                                 "--workers", "1"])
    assert r.exit_code == 1, r.output
    assert "every one of the 2 samples failed" in r.output and "zeta" in r.output
    summary = json.loads((out / "summary.json").read_text())
    assert (summary["n_done"], summary["n_failed"], summary["n_ok"]) == (2, 2, 0)
    assert not (out / "histograms.png").exists()


def test_ctrl_c_is_quiet_and_says_where_the_store_is(tmp_path, monkeypatch):
    import mbs_jitter.campaign.study as study

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(study, "run_campaign", interrupted)
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", "--out", str(out)])
    assert r.exit_code == 130
    # a line when the samples start (before the cluster), a line when they stop
    assert [ln for ln in r.output.splitlines() if ln.strip()] == [
        f"campaign: 200 samples on 2 local worker processes; they are stored in {out} as they finish",  # the built-in table
        f"interrupted: the samples stored so far are in {out}; run the same command again to resume"]
    assert "Traceback" not in r.output


def test_time_and_fast_metrics_of_one_sample():
    from mbs_jitter.config.campaign import CampaignConfig
    from mbs_jitter.campaign.task import GAUSSIAN_FACTOR, evaluate_sample
    from mbs_jitter.scenario import load_scenario

    cfg = CampaignConfig.model_validate({"parameters": {"sadm.mu": {"values": [16]}}, "samples": 1, "metric": "both",
                                         "record_s": 10.0, "settle_s": 5.0, "time_duration_s": 4.0,
                                         "time_settle_s": 1.0})
    scenario = load_scenario()
    r = evaluate_sample(scenario, cfg, 0)
    assert r["parameters"] == {"sadm.mu": 16.0}
    assert r["time"]["duration_s"] == pytest.approx(4.0, rel=0, abs=0)
    # with both, the figure of merit is the time domain's maxima; the frequency domain's RMS kept aside
    assert r["rpe_rad"] == r["time"]["rpe_max_rad"]
    assert max(r["rpe_rad"], key=r["rpe_rad"].get) == "y"  # the SADM axis
    f = r["fast"]["rpe_rms_rad"]
    assert f["y"] > 0 and max(f, key=f.get) == "y"
    only_f = evaluate_sample(scenario, cfg.with_updates(metric="fast"), 0)
    assert only_f["rpe_rad"] == {a: GAUSSIAN_FACTOR * v for a, v in only_f["fast"]["rpe_rms_rad"].items()}
    assert only_f["fast"] == r["fast"]  # pure: same sample, same numbers
    assert r["time"]["convention"] == scenario.budget.convention  # the reference's [budget] RPE convention


def test_the_job_takes_the_scenario_object_and_never_reads_it_again(tmp_path, monkeypatch):
    import pickle

    import mbs_jitter.scenario as scenario_module
    from mbs_jitter.campaign.task import SampleTask
    from mbs_jitter.campaign.tables import read_campaign_file
    from mbs_jitter.jobs.campaign import CampaignOptions, run_campaign_job

    cfile = tmp_path / "c.toml"
    cfile.write_text(CAMPAIGN)
    scenario = scenario_module.load_scenario()
    table = read_campaign_file(cfile)
    assert len(pickle.dumps(SampleTask(scenario, table.config))) < 20_000  # what travels to the workers, once

    def no_reading(*args, **kwargs):
        raise AssertionError("the scenario file was read again")

    monkeypatch.setattr(scenario_module, "load_scenario", no_reading)
    seen = []
    s = run_campaign_job(scenario, table, CampaignOptions(samples=1, out=tmp_path / "out", threads=True, workers=1,
                                                          plot=False),
                         on_sample=lambda i, rec: seen.append((i, rec["status"])))
    assert seen == [(0, "ok")]
    assert (s.statistics.n_ok, s.run.computed_now, s.campaign_table, s.figures) == (1, 1, str(cfile), None)
    assert s.statistics.metrics.rpe_rad.y.p100 == s.statistics.worst[0].rpe_rad.y  # one sample: max = its value
    assert s.to_dict()["n_ok"] == 1 and "figures" not in s.to_dict()


TIME = """
[campaign]
samples = 2
plan = "random"
seed = 2
time_duration_s = 2.0
time_settle_s = 0.5
[campaign.parameters]
"sadm.mu" = { values = [16, 32] }
"""


def test_the_default_metric_is_the_time_domain_and_an_edited_scenario_is_not_resumed(tmp_path):
    from mbs_jitter.scenario import load_scenario, reference_scenario_path

    scen = tmp_path / "s.toml"
    ref = reference_scenario_path().read_text(encoding="utf-8")
    scen.write_text(ref + TIME, encoding="utf-8")
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", str(scen), "--out", str(out), "--threads", "--workers", "1", "--json",
                                 "--no-plot"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["metric"] == "time" and d["time_check"] is None  # no screen to check
    convention = load_scenario(scen).budget.convention  # the reference's [budget] table gives it
    assert d["assumptions"]["figure_of_merit"] == ("maxima of the time-domain budget over 2 s after 0.5 s "
                                                   f"({convention} RPE windows)")
    rec = json.loads(next((out / "samples").glob("sample_*.json")).read_text())
    assert rec["rpe_rad"] == rec["time"]["rpe_max_rad"] and "fast" not in rec
    assert d["prob_rpe_ok"]["of"] == 2
    p = d["prob_rpe_ok"]
    assert p["target_width"] == pytest.approx(0.05, rel=0, abs=0) and p["samples_needed"] >= 1
    for sens in d["sensitivity"]:
        assert sens["interval"] is None or sens["interval"][0] <= sens["spearman_rho"] <= sens["interval"][1]
    # any sample again, in one command: its full parameter set, the same figures as stored (same process, threads)
    r = CliRunner().invoke(app, ["campaign", str(scen), "--out", str(out), "--rerun", "1", "--json"])
    assert r.exit_code == 0, r.output
    again = json.loads(r.stdout)
    stored = json.loads((out / "samples" / "sample_0000001.json").read_text())
    assert (again["index"], again["metric"], again["same_as_stored"]) == (1, "time", True)
    assert again["parameters"] == stored["parameters"] and again["rpe_rad"] == stored["rpe_rad"]
    r = CliRunner().invoke(app, ["campaign", str(scen), "--out", str(out), "--rerun", "2"])
    assert r.exit_code == 2 and r.output.strip() == ("error: --rerun = 2: must be a sample of this campaign, 0 .. 1")
    digest = json.loads((out / "campaign.json").read_text())["digest"]
    assert digest.startswith("sha256:") and len(digest) == 7 + 64
    # the same content at another path resumes (the content identifies the campaign) ...
    scen2 = tmp_path / "copy.toml"
    scen2.write_text(scen.read_text(encoding="utf-8"), encoding="utf-8")
    r = CliRunner().invoke(app, ["campaign", str(scen2), "--out", str(out), "--threads", "--workers", "1", "--json",
                                 "--no-plot"])
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["computed_now"] == 0
    # ... an edited scenario does not: both digests named
    edited = ref.replace("w_des_rad_s = 0.06", "w_des_rad_s = 0.07")
    assert edited != ref
    scen.write_text(edited + TIME, encoding="utf-8")
    r = CliRunner().invoke(app, ["campaign", str(scen), "--out", str(out), "--threads", "--workers", "1"])
    assert r.exit_code == 2, r.output
    assert f"stored digest {digest}" in r.output and "another campaign" in r.output
    assert r.output.count("sha256:") == 2


def test_a_parameter_the_scenario_lacks_names_the_file_and_line(tmp_path):
    cfile = tmp_path / "c.toml"
    cfile.write_text('[campaign]\nsamples = 2\n[campaign.parameters]\n"sadm.mu" = { values = [8] }\n'
                     '"appendages.east_wing.mass_scale" = { low = 0.9, high = 1.1 }\n')
    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(out)])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1
    # the line of the parameter, or at least of the [campaign.parameters] table that holds it
    assert lines[0].startswith(f"error: {cfile}:") and int(lines[0].split(":")[2]) in (3, 5)
    assert ("key 'campaign.parameters.appendages.east_wing.mass_scale': parameter "
            "'appendages.east_wing.mass_scale': no appendage 'east_wing' in the scenario") in lines[0]
    assert not (out / "samples").exists()  # refused before any sample


def test_scenario_with_sources_is_refused_before_any_sample(tmp_path):
    """The samples are the SADM case: a scenario with wheels or other sources would have them left out
    of every sample, so the campaign refuses it (never a verdict without a declared source)."""
    from pathlib import Path

    example = Path(__file__).resolve().parents[3] / "examples" / "wheels.toml"
    out = tmp_path / "c"
    r = CliRunner().invoke(app, ["campaign", str(example), "--samples", "2", "--out", str(out)])
    assert r.exit_code == 2, r.output
    assert "[sources] declares disturbance sources beside the SADM" in r.output and str(example) in r.output
    assert not out.exists()
