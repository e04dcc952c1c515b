"""The samples' drive fidelity and the switched re-run of a campaign's worst and borderline samples.

The samples run :data:`~mbs_jitter.config.campaign.DEFAULT_SAMPLE_FIDELITY` (the fast drive level; a
stand-in name until that level exists): every test reads that constant, never its value, and needs only
that it is not the switched model, so the tests hold when the default changes.
"""

from __future__ import annotations

import json
import pickle
import uuid

import pytest
from typer.testing import CliRunner

from mbs_jitter.campaign.plan import sample_values
from mbs_jitter.campaign.rerun import RERUN_FOLDER, merge_records, rerun_choice
from mbs_jitter.config.campaign import DEFAULT_SAMPLE_FIDELITY, SWITCHED_FIDELITY, CampaignConfig
from mbs_jitter.results import Requirements
from mbs_jitter.scenario import load_scenario

REQ = Requirements(180e-6, 25e-9)  # the reference scenario's [budget] APE and RPE requirements

#: designed figures of 10 samples: (worst-axis RPE y [nrad], APE y [urad]); sample 9 fails. With the band
#: 0.1: |RPE / 25 - 1| = 0.02 (2), 0.04 (3), 0.12 (5, outside), 0.08 (7); |APE / 180 - 1| = 0.0278 (6)
FAST = {0: (100.0, 1.0), 1: (60.0, 1.0), 2: (25.5, 1.0), 3: (24.0, 1.0), 4: (30.0, 1.0), 5: (22.0, 1.0),
        6: (10.0, 175.0), 7: (27.0, 1.0), 8: (5.0, 1.0)}
#: the switched figures of the re-run samples, as factors on the fast ones (RPE, APE): 2 passes (24.7 nrad),
#: 3 fails (25.2 nrad), 6 fails on its APE (183.75 urad); 0, 1, 7 keep their verdicts
SWITCHED = {0: (1.03, 1.0), 1: (0.98, 1.0), 2: (0.97, 1.0), 3: (1.05, 1.0), 6: (1.0, 1.05), 7: (1.01, 1.0)}

CFG = CampaignConfig.model_validate({"parameters": {"tilt_deg": {"low": 0.0, "high": 90.0}}, "samples": 10,
                                     "plan": "lhs", "seed": 3, "switched_worst": 2, "switched_band": 0.1})


def _figures(rpe_nrad: float, ape_urad: float) -> dict:
    r, a = rpe_nrad * 1e-9, ape_urad * 1e-6
    return {"rpe_rad": {"x": r / 10, "y": r, "z": r / 100}, "ape_rad": {"x": a / 10, "y": a, "z": a / 100}}


class FastTask:
    """The samples on the fast drive: the designed figures (sample 9 raises)."""

    def __call__(self, i: int) -> dict:
        if i == 9:
            raise FloatingPointError("diverged")
        return {"parameters": sample_values(CFG, i), "fidelity": DEFAULT_SAMPLE_FIDELITY, **_figures(*FAST[i])}


class SwitchedTask:
    """The re-runs: the fast figures times the designed factors; each call leaves a file in ``calls``."""

    def __init__(self, calls=None) -> None:
        self.calls = calls

    def __call__(self, i: int) -> dict:
        if self.calls is not None:
            (self.calls / f"call_{i}_{uuid.uuid4().hex}").touch()
        (fr, fa), (kr, ka) = FAST[i], SWITCHED[i]
        return {"parameters": sample_values(CFG, i), "fidelity": SWITCHED_FIDELITY, **_figures(fr * kr, fa * ka)}


def _records():
    recs = [{"index": i, "status": "ok", "parameters": {"tilt_deg": float(i)}, **_figures(*FAST[i])} for i in FAST]
    return recs + [{"index": 9, "status": "failed", "error": "E"}]


@pytest.fixture(scope="module")
def scenario():
    return load_scenario()


def test_the_scenario_requirements_are_the_ones_designed_against(scenario):
    from mbs_jitter.campaign.study import requirements_of

    assert requirements_of(scenario) == REQ


def test_the_fast_level_error_bound_covers_every_recorded_miss():
    """``FAST_FIDELITY_ERROR`` against the figures ``benchmarks/bench_drive.py`` and
    ``benchmarks/bench_campaign.py`` last recorded (``benchmarks/results.json``): the largest APE or RPE
    miss about x and y against the switched drive at 500 kHz over every verified case, and the
    campaign's own switched re-runs. A benchmark that measures a larger miss makes this fail until the
    bound, and with it the default borderline band, follows."""
    from pathlib import Path

    from mbs_jitter.config.campaign import DEFAULT_SWITCHED_BAND, FAST_FIDELITY_ERROR, SWITCHED_BAND_SAFETY

    recorded = json.loads((Path(__file__).parents[3] / "benchmarks" / "results.json").read_text())["benchmarks"]
    drive_miss = recorded["drive"]["largest_metric_difference_los_axes_refined"]
    rerun_miss = max(abs(v) for v in recorded["campaign"]["campaign_rerun_rpe_relative_difference_min_median_max"])
    assert 0.0 < drive_miss <= FAST_FIDELITY_ERROR
    assert 0.0 < rerun_miss <= FAST_FIDELITY_ERROR
    assert DEFAULT_SWITCHED_BAND == pytest.approx(FAST_FIDELITY_ERROR * SWITCHED_BAND_SAFETY)
    assert DEFAULT_SWITCHED_BAND >= 3.0 * drive_miss  # a verdict flips only beyond three times the worst miss


def test_rerun_choice_is_the_worst_and_the_band():
    recs = _records()
    c = rerun_choice(recs, REQ, worst=2, band=0.1, cap=20)
    assert c.worst == (0, 1)  # 100 and 60 nrad
    assert c.borderline == (2, 3, 6, 7)  # 5 (0.12) is outside, 6 by its APE, the failed 9 never
    assert (c.indices, c.borderline_not_rerun) == ((0, 1, 2, 3, 6, 7), ())
    # the cap: the worst first, then the borderline nearest their requirement (2: 0.02, 6: 0.028, 3: 0.04, 7: 0.08)
    c = rerun_choice(recs, REQ, worst=2, band=0.1, cap=4)
    assert (c.indices, c.borderline_not_rerun) == ((0, 1, 2, 6), (3, 7))
    c = rerun_choice(recs, REQ, worst=2, band=0.1, cap=1)
    assert (c.indices, c.borderline_not_rerun) == ((0,), (2, 3, 6, 7))
    assert rerun_choice(recs, REQ, worst=2, band=0.0, cap=20).indices == (0, 1)
    assert rerun_choice(recs, REQ, worst=0, band=0.1, cap=20).indices == (2, 3, 6, 7)
    # a band of 0.13 takes sample 5 (|22 / 25 - 1| = 0.12) too
    assert rerun_choice(recs, REQ, worst=0, band=0.13, cap=20).indices == (2, 3, 5, 6, 7)
    assert rerun_choice([recs[-1]], REQ, worst=2, band=0.1, cap=20).indices == ()


def test_merged_records_carry_the_switched_figures_and_keep_the_fast_ones():
    recs = _records()
    sw = [{"index": 2, "status": "ok", "fidelity": SWITCHED_FIDELITY, **_figures(24.0, 2.0)},
          {"index": 3, "status": "failed", "error": "E"}]
    merged = {r["index"]: r for r in merge_records(recs, sw)}
    assert merged[2]["rpe_rad"] == sw[0]["rpe_rad"] and merged[2]["ape_rad"] == sw[0]["ape_rad"]
    assert merged[2]["fidelity"] == SWITCHED_FIDELITY
    assert merged[2]["fast_fidelity"]["rpe_rad"] == recs[2]["rpe_rad"]
    assert merged[3] == recs[3]  # a failed re-run leaves the fast figure
    assert merged[9] == recs[9]


def _run(scenario, out, **kw):
    from mbs_jitter.campaign.study import run_campaign

    return run_campaign(scenario, CFG, out, workers=1, threads=True, task=FastTask(), **kw)


def test_statistics_use_the_switched_figures_and_list_the_changed_verdicts(scenario, tmp_path):
    run = _run(scenario, tmp_path, rerun_task=SwitchedTask())
    sw = run.switched_rerun
    assert (sw.fidelity, sw.reference) == (DEFAULT_SAMPLE_FIDELITY, SWITCHED_FIDELITY) != (SWITCHED_FIDELITY,) * 2
    assert sw.choice.indices == (0, 1, 2, 3, 6, 7) and (sw.n_rerun, sw.n_failed, sw.complete) == (6, 0, True)
    assert sw.verdict_changed == (2, 3, 6)  # RPE 25.5 -> 24.7 nrad, 24 -> 25.2 nrad; APE 175 -> 183.75 urad
    s = {x.index: x for x in sw.samples}
    assert (s[2].fast_rpe_ok, s[2].switched_rpe_ok, s[3].fast_rpe_ok, s[3].switched_rpe_ok) == (False, True, True,
                                                                                                 False)
    assert (s[6].fast_ape_ok, s[6].switched_ape_ok, s[6].fast_rpe_ok, s[6].switched_rpe_ok) == (True, False, True,
                                                                                                 True)
    assert s[0].reasons == ("worst",) and s[3].reasons == ("borderline",)
    assert s[0].rpe_difference_rad.y == pytest.approx(3e-9, rel=1e-12)  # 103 - 100 nrad
    assert s[3].rpe_relative_difference == pytest.approx(0.05, rel=1e-12)
    # worst-axis relative differences 0.03, -0.02, -0.03, 0.05, 0, 0.01: median (0 + 0.01) / 2
    r = sw.rpe_relative_difference
    assert (r.min, r.median, r.max) == pytest.approx((-0.03, 0.005, 0.05), rel=1e-9, abs=1e-15)
    st = run.statistics
    # RPE met by 2 (24.7), 5 (22), 6 (10), 8 (5) of the 9 ok (the fast figures: 3, 5, 6, 8); APE by 8 of 9 (not 6)
    assert (st.prob_rpe_ok.met, st.prob_rpe_ok.of) == (4, 9)
    assert (st.prob_ape_ok.met, st.prob_ape_ok.of) == (8, 9)
    assert st.worst[0].index == 0 and st.worst[0].rpe_rad.y == pytest.approx(103e-9, rel=1e-12)
    assert st.metrics.rpe_rad.y.p100 == pytest.approx(103e-9, rel=1e-12)
    assert "switched_rerun" in run.assumptions and DEFAULT_SAMPLE_FIDELITY in run.assumptions["drive_fidelity"]
    d = run.to_dict()
    assert d["switched_rerun"]["verdict_changed"] == [2, 3, 6]
    assert (tmp_path / RERUN_FOLDER / "samples" / "sample_0000003.json").is_file()
    # the summary line of the command says it
    from mbs_jitter.cli.campaign import _table

    text = _table({**d, "campaign_table": "t"}, tmp_path)
    assert "6 of 6 worst and borderline samples re-run on the switched drive" in text
    assert "verdict changed #3: RPE y 24 -> 25.2 nrad, RPE met -> not met" in text


def test_the_switched_drive_has_no_rerun(scenario, tmp_path):
    from mbs_jitter.campaign.study import run_campaign

    cfg = CFG.with_updates(fidelity=SWITCHED_FIDELITY)
    run = run_campaign(scenario, cfg, tmp_path, workers=1, threads=True, task=FastTask(), rerun_task=SwitchedTask())
    assert run.switched_rerun is None and not (tmp_path / RERUN_FOLDER).exists()
    assert run.statistics.prob_rpe_ok.met == 4  # the samples' own figures: 3, 5, 6, 8


def test_resume_does_not_run_stored_reruns_again(scenario, tmp_path):
    seen = []

    def stop(i, rec):
        seen.append(i)
        if len(seen) == 2:
            raise KeyboardInterrupt

    first = _run(scenario, tmp_path, rerun_task=SwitchedTask(), on_rerun=stop)
    assert first.interrupted and not first.switched_rerun.complete and first.switched_rerun.n_rerun == 2
    calls = tmp_path.parent / f"{tmp_path.name}-calls"
    calls.mkdir()
    second = _run(scenario, tmp_path, rerun_task=SwitchedTask(calls))
    ran = sorted(int(p.name.split("_")[1]) for p in calls.iterdir())
    assert ran == sorted(set((0, 1, 2, 3, 6, 7)) - set(seen))  # only the missing re-runs, each once
    assert second.computed_now == 0 and second.switched_rerun.complete and second.switched_rerun.n_rerun == 6
    one_go = _run(scenario, tmp_path.parent / f"{tmp_path.name}-one-go", rerun_task=SwitchedTask())
    assert second.switched_rerun == one_go.switched_rerun  # resumed = run in one go
    assert second.statistics.to_dict() == one_go.statistics.to_dict()


def test_the_fidelity_is_part_of_the_store_key_and_the_rerun_keys_are_not(scenario, tmp_path):
    from mbs_jitter.campaign.store import CampaignStore, StoreError
    from mbs_jitter.campaign.study import content_digest, definition

    fast, switched = CFG, CFG.with_updates(fidelity=SWITCHED_FIDELITY)
    assert content_digest(scenario, fast) != content_digest(scenario, switched)
    CampaignStore(tmp_path, definition(scenario, switched), n_samples=10)
    with pytest.raises(StoreError, match="another campaign"):  # switched samples are not resumed as fast ones
        CampaignStore(tmp_path, definition(scenario, fast), n_samples=10)
    # the keys that choose the re-run do not reach the samples: a store of the same samples resumes
    other = fast.with_updates(switched_worst=7, switched_band=0.3, switched_max=3)
    assert content_digest(scenario, other) == content_digest(scenario, fast)


def test_the_fidelity_reaches_the_worker_and_the_drive(scenario):
    """A short time-domain sample through the pickled task (as the engine sends it) against the closed
    loop run directly on the drive table with that fidelity, and against the switched drive."""
    import numpy as np

    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_jitter.budget.closed_loop import discretise_structure, simulate_case, with_gear_inertia
    from mbs_jitter.campaign.task import SampleTask, apply_parameters
    from mbs_jitter.scenario import build_spacecraft

    cfg = CampaignConfig.model_validate({"parameters": {"sadm.mu": {"values": [32]}}, "samples": 1,
                                         "time_duration_s": 2.0, "time_settle_s": 0.5})
    assert cfg.fidelity == DEFAULT_SAMPLE_FIDELITY != SWITCHED_FIDELITY
    rec = pickle.loads(pickle.dumps(SampleTask(scenario, cfg)))(0)
    assert rec["fidelity"] == DEFAULT_SAMPLE_FIDELITY
    scen, sadm, aocs, budget, tilt = apply_parameters(scenario, {"sadm.mu": 32.0})
    assert sadm.fidelity == SWITCHED_FIDELITY  # the scenario's [sadm] table stays the budget's
    sc = build_spacecraft(scen, tilt_deg=tilt)
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    b = budget.with_updates(duration_s=2.0, settle_s=0.5, convention=rec["time"]["convention"])
    direct = {}
    for fid in (DEFAULT_SAMPLE_FIDELITY, SWITCHED_FIDELITY):
        case = simulate_case(sc, sadm.with_updates(fidelity=fid), aocs, b, mu=32, n_red=sadm.n_red, structure=st)
        direct[fid] = {a: float(case.rpe_max_rad[a]) for a in "xyz"}
        assert case.assumptions["sadm_fidelity"] == fid
    assert rec["rpe_rad"] == direct[DEFAULT_SAMPLE_FIDELITY]  # the same run, bit for bit
    assert direct[DEFAULT_SAMPLE_FIDELITY] != direct[SWITCHED_FIDELITY]  # and another drive than the switched one
    sw = pickle.loads(pickle.dumps(SampleTask(scenario, cfg.with_updates(fidelity=SWITCHED_FIDELITY))))(0)
    assert sw["rpe_rad"] == direct[SWITCHED_FIDELITY] and sw["fidelity"] == SWITCHED_FIDELITY
    assert np.isfinite(list(rec["ape_rad"].values())).all()


@pytest.mark.parametrize("args,msg", [
    (["--fidelity", "fast"], "--fidelity = 'fast': must be one of 'switched', "),
    (["--switched-worst", "-1"], "--switched-worst = -1: must be a whole number in [0, 1000]"),
    (["--switched-max", "1001"], "--switched-max = 1001: must be a whole number in [0, 1000]"),
    (["--switched-band", "1.0"], "--switched-band = 1.0: must be a number in [0, 0.999]"),
])
def test_bad_fidelity_options_are_one_line_and_exit_2(tmp_path, args, msg):
    from mbs_jitter.cli import app

    out = tmp_path / "out"
    r = CliRunner().invoke(app, ["campaign", "--out", str(out), *args])
    assert r.exit_code == 2, r.output
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {msg}")
    assert not out.exists()


def test_a_bad_fidelity_in_the_table_names_the_key(tmp_path):
    from mbs_jitter.campaign.tables import read_campaign_file
    from mbs_jitter.errors import InputError

    f = tmp_path / "c.toml"
    f.write_text('[campaign]\nfidelity = "fast"\n[campaign.parameters]\ntilt_deg = { low = 0.0, high = 1.0 }\n')
    with pytest.raises(InputError, match=r"c\.toml:2.*campaign\.fidelity.*'switched'"):
        read_campaign_file(f)


CAMPAIGN = """
[campaign]
samples = 2
plan = "random"
seed = 5
time_duration_s = 3.0
time_settle_s = 1.0
switched_worst = 1
switched_band = 0.0
[campaign.parameters]
tilt_deg = { low = 0.0, high = 90.0 }
"sadm.mu" = { values = [16, 32] }
"""


def test_campaign_command_reruns_its_worst_sample_switched(tmp_path):
    """Two short samples on the default drive, the worst re-run switched: the re-run is the switched
    campaign's own sample (same worker, same bits), and the summary, the JSON and the figures show it."""
    from mbs_jitter.cli import app

    cfile = tmp_path / "c.toml"
    cfile.write_text(CAMPAIGN)
    runner = CliRunner()
    r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(tmp_path / "fast"), "--workers", "1",
                            "--json"])
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    sw = d["switched_rerun"]
    fast = {p: json.loads((tmp_path / "fast" / "samples" / f"sample_{p:07d}.json").read_text()) for p in (0, 1)}
    assert {f["fidelity"] for f in fast.values()} == {DEFAULT_SAMPLE_FIDELITY}
    worst = max(fast, key=lambda i: max(fast[i]["rpe_rad"].values()))
    assert sw["choice"]["indices"] == [worst] and sw["choice"]["worst"] == [worst]
    assert sw["fidelity"] == DEFAULT_SAMPLE_FIDELITY and sw["reference"] == SWITCHED_FIDELITY
    rerun = json.loads((tmp_path / "fast" / RERUN_FOLDER / "samples" / f"sample_{worst:07d}.json").read_text())
    (s,) = sw["samples"]
    assert s["fast_rpe_rad"] == fast[worst]["rpe_rad"] and s["switched_rpe_rad"] == rerun["rpe_rad"]
    assert s["rpe_difference_rad"]["y"] == rerun["rpe_rad"]["y"] - fast[worst]["rpe_rad"]["y"]
    # the statistics take the switched figure of the re-run sample
    assert {w["index"]: w["rpe_rad"] for w in d["worst"]}[worst] == rerun["rpe_rad"]
    assert "switched_rerun" in d["assumptions"]
    assert sorted(d["figures"]) == ["histograms.png", "rpe_scatter.png"]
    # the switched campaign of the same table: another store key, no re-run, and the re-run's very sample
    r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(tmp_path / "fast"),
                            "--fidelity", SWITCHED_FIDELITY])
    assert r.exit_code == 2 and "another campaign" in r.output
    r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(tmp_path / "switched"),
                            "--workers", "1", "--fidelity", SWITCHED_FIDELITY, "--json"])
    assert r.exit_code == 0, r.output
    ds = json.loads(r.stdout)
    assert ds["switched_rerun"] is None
    ref = json.loads((tmp_path / "switched" / "samples" / f"sample_{worst:07d}.json").read_text())
    strip = ("wall_s", "task_wall_s")
    assert {k: v for k, v in ref.items() if k not in strip} == {k: v for k, v in rerun.items() if k not in strip}
    # resumed: nothing computed again, the same re-run
    r = runner.invoke(app, ["campaign", "--campaign", str(cfile), "--out", str(tmp_path / "fast"), "--json"])
    again = json.loads(r.stdout)
    assert r.exit_code == 0 and again["computed_now"] == 0 and again["switched_rerun"] == sw
