"""Every stored sample is verified before it is used: its content hash, its plan, its index, the
campaign's count; a store file that is not a record is named; ``campaign --out`` takes only a folder
of its own store."""

from __future__ import annotations

import json
import math
import shutil

import pytest
from typer.testing import CliRunner

from mbs_jitter.campaign.engine import run_tasks
from mbs_jitter.campaign.plan import parameter_names, sample_values
from mbs_jitter.campaign.store import CampaignStore, StoreError, content_hash
from mbs_jitter.campaign.summary import summarise
from mbs_jitter.cli import app
from mbs_jitter.config.campaign import CampaignConfig

N = 6
CFG = CampaignConfig.model_validate({
    "parameters": {"tilt_deg": {"low": 0.0, "high": 90.0}, "sadm.mu": {"values": [4, 8, 16]}},
    "samples": N, "plan": "lhs", "seed": 3})
DEFN = {"c": 1}
REQ = {"ape_rad": 180e-6, "rpe_rad": 25e-9}


class CheapTask:
    """A pure function of the sample index (a synthetic RPE from the sample's parameters)."""

    def __init__(self, cfg: CampaignConfig = CFG) -> None:
        self.cfg = cfg

    def __call__(self, i: int) -> dict:
        p = sample_values(self.cfg, i)
        r = 1e-8 * (1.0 + math.sin(math.radians(p["tilt_deg"]))) * 16.0 / p["sadm.mu"]
        return {"parameters": p, "rpe_rad": {"x": r / 10, "y": r, "z": r / 100},
                "ape_rad": {"x": r, "y": 10 * r, "z": r}}


def _strip(recs):
    return [{k: v for k, v in r.items() if k not in ("task_wall_s", "wall_s")} for r in recs]


def _stats(store):
    return summarise(store.records(), parameter_names(CFG), REQ, n_samples=N).to_dict()


@pytest.fixture
def whole(tmp_path):
    """A finished store of N samples, and its records and statistics (the undamaged ones)."""
    store = CampaignStore(tmp_path / "whole", DEFN, n_samples=N)
    run_tasks(CheapTask(), N, store, workers=1, threads=True)
    return tmp_path / "whole", _strip(store.records()), _stats(store)


def _reopen_and_resume(folder, expect_rerun):
    """Open the store again (its problems), resume it; the indices re-run and the store."""
    store = CampaignStore(folder, DEFN, n_samples=N)
    problems = list(store.problems)
    assert store.missing(N) == sorted(expect_rerun)
    res = run_tasks(CheapTask(), N, store, workers=1, threads=True)
    assert sorted(res.computed) == sorted(expect_rerun)  # each damaged sample run again, once; nothing else
    return problems, CampaignStore(folder, DEFN, n_samples=N)


def test_every_sample_carries_its_plan_and_a_hash_of_its_content(whole):
    folder, _, _ = whole
    rec = json.loads((folder / "samples" / "sample_0000002.json").read_text())
    store = CampaignStore(folder, DEFN, n_samples=N)
    assert rec["plan"] == store.plan and rec["index"] == 2
    assert rec["sha256"] == content_hash(rec) and rec["sha256"].startswith("sha256:")
    assert store.problems == [] and len(store.records()) == N
    defn = json.loads((folder / "campaign.json").read_text())
    assert defn["sha256"] == content_hash(defn)


def test_an_edited_metric_is_reported_and_run_again(whole):
    folder, recs, stats = whole
    path = folder / "samples" / "sample_0000002.json"
    rec = json.loads(path.read_text())
    rec["rpe_rad"]["y"] = 1e-12  # the sample made to meet the requirement, its hash left as it was
    path.write_text(json.dumps(rec, indent=2))
    problems, store = _reopen_and_resume(folder, [2])
    assert problems == [f"{path}: its content does not match its sha256 (edited after it was written?): "
                        "not used, the sample is run again"]
    assert _strip(store.records()) == recs and store.problems == []
    assert _stats(store) == stats  # the summary of the undamaged store, exactly


def test_a_copied_sample_beyond_the_count_is_not_counted(whole):
    folder, recs, stats = whole
    extra = folder / "samples" / f"sample_{N:07d}.json"
    shutil.copy(folder / "samples" / "sample_0000001.json", extra)
    problems, store = _reopen_and_resume(folder, [])
    assert problems == [f"{extra}: sample {N} is beyond the campaign's {N} samples (0 .. {N - 1}): not used"]
    assert store.done() == set(range(N)) and _strip(store.records()) == recs
    s = _stats(store)
    assert (s["n_done"], s["n_samples"]) == (N, N) and s == stats  # n_done never beyond n_samples
    with pytest.raises(StoreError, match="beyond"):
        store.write(N + 3, {"status": "ok"})


def test_a_duplicate_of_another_sample_is_reported_and_run_again(whole):
    folder, recs, stats = whole
    path = folder / "samples" / "sample_0000003.json"
    shutil.copy(folder / "samples" / "sample_0000001.json", path)  # sample 1 twice, sample 3 gone
    other = folder / "samples" / "sample_1.json"                   # and a copy under another name
    shutil.copy(folder / "samples" / "sample_0000001.json", other)
    problems, store = _reopen_and_resume(folder, [3])
    assert problems == [
        f"{path}: holds sample 1, not 3 (a copy of another sample?): not used, the sample is run again",
        f"{other}: not a sample file of this store (its name is not sample_NNNNNNN.json): not used"]
    assert _strip(store.records()) == recs and _stats(store) == stats


def test_a_sample_of_another_plan_is_reported_and_run_again(whole, tmp_path):
    folder, recs, stats = whole
    foreign = CampaignStore(tmp_path / "other", {"c": 2}, n_samples=N)  # another campaign, same index
    run_tasks(CheapTask(), N, foreign, workers=1, threads=True)
    path = folder / "samples" / "sample_0000004.json"
    shutil.copy(foreign.sample_path(4), path)
    problems, store = _reopen_and_resume(folder, [4])
    assert len(problems) == 1
    assert problems[0].startswith(f"{path}: belongs to another campaign (plan 'sha256:")
    assert problems[0].endswith(f"this campaign's {store.plan}): not used, the sample is run again")
    assert _strip(store.records()) == recs and _stats(store) == stats


@pytest.mark.parametrize("content,why", [
    ("[]", "a JSON list, not a record"),
    ("{}", "an empty JSON object, not a record"),
    ("", "an empty file (truncated?)"),
    ("TRUNCATE", "not valid JSON (truncated?): "),
    ("not json at all", "not valid JSON (truncated?): "),
    ('"a string"', "a JSON str, not a record"),
])
def test_a_sample_file_that_is_not_a_record_is_named_and_run_again(whole, content, why):
    folder, recs, stats = whole
    path = folder / "samples" / "sample_0000005.json"
    text = path.read_text()
    path.write_text(text[: len(text) // 2] if content == "TRUNCATE" else content)
    problems, store = _reopen_and_resume(folder, [5])
    assert len(problems) == 1
    assert problems[0].startswith(f"{path}: {why}") and problems[0].endswith(": not used, the sample is run again")
    assert "\n" not in problems[0]
    assert _strip(store.records()) == recs and _stats(store) == stats


def test_a_sample_without_a_hash_is_run_again(whole):
    folder, recs, _ = whole
    path = folder / "samples" / "sample_0000000.json"
    rec = json.loads(path.read_text())
    del rec["sha256"]
    path.write_text(json.dumps(rec))
    problems, store = _reopen_and_resume(folder, [0])
    assert problems == [f"{path}: no content hash (sha256): written by hand or by an earlier version: not used, "
                        "the sample is run again"]
    assert _strip(store.records()) == recs


@pytest.mark.parametrize("content,why", [
    ("[1, 2]", "a JSON list, not a record"),
    ("{}", "an empty JSON object, not a record"),
    ("", "an empty file (truncated?)"),
    ('{"c": 1, "sha', "not valid JSON (truncated?): "),
    ('{"c": 1, "sha256": "sha256:0"}', "its content does not match its sha256 (edited after it was written?)"),
])
def test_a_broken_campaign_json_refuses_the_store_naming_it(whole, content, why):
    folder, _, _ = whole
    path = folder / "campaign.json"
    path.write_text(content)
    with pytest.raises(StoreError) as exc:
        CampaignStore(folder, DEFN, n_samples=N)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{path}: {why}")
    assert msg.endswith("remove the folder (its samples cannot be attributed to a campaign) or use another --out")
    assert path.read_text() == content  # nothing written


# --- the command: its folder rule and the store's report, on a cheap task in place of the budget

TIME = """
[campaign]
samples = 4
plan = "random"
seed = 2
[campaign.parameters]
tilt_deg = { low = 0.0, high = 90.0 }
"sadm.mu" = { values = [4, 8, 16] }
"""


@pytest.fixture
def cheap_campaign(tmp_path, monkeypatch):
    """A campaign file, and the command's samples made cheap (the parameters' synthetic RPE)."""
    import mbs_jitter.campaign.study as study

    monkeypatch.setattr(study, "_task", lambda scenario, cfg: CheapTask(cfg))
    cfile = tmp_path / "c.toml"
    cfile.write_text(TIME)
    return cfile


def _campaign(cfile, out, *more):
    return CliRunner().invoke(
        app, ["campaign", "--campaign", str(cfile), "--out", str(out), "--threads", "--workers", "1", "--no-plot",
         "--json", *more])


def test_the_command_reports_a_damaged_sample_and_runs_it_again(cheap_campaign, tmp_path):
    out = tmp_path / "out"
    r = _campaign(cheap_campaign, out)
    assert r.exit_code == 0, r.output
    first = json.loads(r.stdout)
    assert (first["n_done"], first["computed_now"], first["store_problems"]) == (4, 4, [])
    path = out / "samples" / "sample_0000001.json"
    rec = json.loads(path.read_text())
    rec["rpe_rad"]["y"] *= 100.0
    path.write_text(json.dumps(rec))
    shutil.copy(out / "samples" / "sample_0000002.json", out / "samples" / "sample_0000009.json")
    r = _campaign(cheap_campaign, out)
    assert r.exit_code == 0, r.output
    again = json.loads(r.stdout)
    assert r.stderr.splitlines() == [
        f"campaign: 4 samples on 1 local worker threads; they are stored in {out} as they finish",
        f"warning: {path}: its content does not match its sha256 (edited after it was written?): not used, the "
        "sample is run again",
        f"warning: {out / 'samples' / 'sample_0000009.json'}: sample 9 is beyond the campaign's 4 samples (0 .. 3): "
        "not used"]
    assert (again["n_done"], again["n_samples"], again["computed_now"], again["skipped_stored"]) == (4, 4, 1, 3)
    assert again["metrics"] == first["metrics"] and again["worst"] == first["worst"]  # the undamaged values
    assert len(again["store_problems"]) == 2


def test_the_command_refuses_a_folder_holding_a_summary_of_the_user(cheap_campaign, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.json").write_text('{"mine": true}\n')
    r = _campaign(cheap_campaign, out)
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: --out {out}: holds 1 file(s) that mbs-jitter did not "
                                                   "write (e.g. summary.json)")
    assert (out / "summary.json").read_text() == '{"mine": true}\n'
    assert sorted(p.name for p in out.iterdir()) == ["summary.json"]  # nothing touched, nothing added


def test_the_command_refuses_a_campaign_folder_holding_a_file_of_the_user(cheap_campaign, tmp_path):
    out = tmp_path / "out"
    assert _campaign(cheap_campaign, out).exit_code == 0
    before = sorted(p.relative_to(out).as_posix() for p in out.rglob("*"))
    (out / "notes.txt").write_text("mine")
    r = _campaign(cheap_campaign, out)
    assert r.exit_code == 2 and "(e.g. notes.txt)" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == sorted(before + ["notes.txt"])
    (out / "notes.txt").unlink()
    r = _campaign(cheap_campaign, out)  # its own store and report: resumed
    assert r.exit_code == 0 and json.loads(r.stdout)["computed_now"] == 0


def test_the_command_replaces_another_report_only_with_overwrite(cheap_campaign, tmp_path):
    from mbs_io import claim_folder, seal_folder

    out = tmp_path / "report"
    claim_folder(out, command="budget")
    (out / "summary.json").write_text("{}\n")
    seal_folder(out, command="budget")
    r = _campaign(cheap_campaign, out)
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "holds the report of 'budget': give --overwrite" in r.stderr
    assert (out / "summary.json").read_text() == "{}\n"
    r = _campaign(cheap_campaign, out, "--overwrite")
    assert r.exit_code == 0, r.output
    assert json.loads((out / "summary.json").read_text())["n_done"] == 4


def test_the_command_refuses_a_broken_campaign_json_naming_it(cheap_campaign, tmp_path):
    out = tmp_path / "out"
    assert _campaign(cheap_campaign, out).exit_code == 0
    (out / "campaign.json").write_text("[]")
    r = _campaign(cheap_campaign, out)
    assert r.exit_code == 2
    assert r.stderr.strip().splitlines() == [
        f"error: {out / 'campaign.json'}: a JSON list, not a record: remove the folder (its samples cannot be "
        "attributed to a campaign) or use another --out"]
    assert "Traceback" not in r.output
