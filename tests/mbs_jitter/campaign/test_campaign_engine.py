"""Engine and store: determinism over worker counts, resume, failures, store integrity."""

from __future__ import annotations

import json
import math
import os
import signal
import sys
import time
import uuid

import pytest

from mbs_jitter.config.campaign import CampaignConfig
from mbs_jitter.campaign.engine import run_tasks
from mbs_jitter.campaign.plan import sample_values
from mbs_jitter.campaign.store import CampaignStore, StoreError

CFG = CampaignConfig.model_validate({
    "parameters": {"tilt_deg": {"low": 0.0, "high": 90.0}, "sadm.mu": {"values": [4, 8, 16]}},
    "samples": 12, "plan": "lhs", "seed": 7})


class CheapTask:
    """A pure function of the sample index (a synthetic RPE from the sample's parameters)."""

    def __init__(self, cfg: CampaignConfig, fail_on: frozenset = frozenset(), calls_dir=None) -> None:
        self.cfg, self.fail_on, self.calls_dir = cfg, fail_on, calls_dir

    def __call__(self, i: int) -> dict:
        if self.calls_dir is not None:  # the task is serialised to the workers: count calls on disk
            (self.calls_dir / f"call_{i}_{uuid.uuid4().hex}").touch()
        if i in self.fail_on:
            raise FloatingPointError(f"diverged at sample {i}")
        p = sample_values(self.cfg, i)
        r = 1e-8 * (1.0 + math.sin(math.radians(p["tilt_deg"]))) * 16.0 / p["sadm.mu"]
        return {"parameters": p, "rpe_rad": {"x": r / 10, "y": r, "z": r / 100},
                "ape_rad": {"x": r, "y": 10 * r, "z": r}}


def _strip(recs):
    return [{k: v for k, v in r.items() if k != "task_wall_s"} for r in recs]


def test_same_results_with_one_and_two_workers(tmp_path):
    runs = []
    for w in (1, 2):
        store = CampaignStore(tmp_path / f"w{w}", {"c": 1})
        res = run_tasks(CheapTask(CFG), CFG.samples, store, workers=w, threads=True)
        assert res.workers == w
        runs.append(_strip(store.records()))
    assert runs[0] == runs[1]  # exact equality: same floats whatever the worker count
    assert [r["index"] for r in runs[0]] == list(range(CFG.samples))


def test_resume_computes_only_the_missing_samples(tmp_path):
    task = CheapTask(CFG)
    store = CampaignStore(tmp_path, {"c": 1})
    first = run_tasks(task, CFG.samples, store, workers=2, threads=True, stop_after=5)
    assert first.interrupted
    assert len(first.computed) == 5
    stored_first = set(first.computed)
    assert CampaignStore(tmp_path, {"c": 1}).done() == stored_first  # index rebuilt from the sample files
    calls = tmp_path.parent / f"{tmp_path.name}-calls"
    calls.mkdir()
    task2 = CheapTask(CFG, calls_dir=calls)
    store2 = CampaignStore(tmp_path, {"c": 1})
    second = run_tasks(task2, CFG.samples, store2, workers=2, threads=True)
    assert not second.interrupted
    assert second.skipped == 5
    ran = [int(p.name.split("_")[1]) for p in calls.iterdir()]
    assert set(ran) == set(range(CFG.samples)) - stored_first  # only the missing ones ran
    assert len(ran) == CFG.samples - 5  # each once
    files = sorted(p.name for p in (tmp_path / "samples").glob("sample_*.json"))
    assert len(files) == CFG.samples  # every sample exactly once
    assert not list(tmp_path.rglob("*.tmp*"))  # nothing half-written (mbs_io temporaries: .<name>.*.tmp.json)
    index = json.loads((tmp_path / "index.json").read_text())
    assert sorted(int(k) for k in index["samples"]) == list(range(CFG.samples))
    # a resumed campaign's results are those of a campaign run in one go
    whole = CampaignStore(tmp_path / "whole", {"c": 1})
    run_tasks(CheapTask(CFG), CFG.samples, whole, workers=1, threads=True)
    assert _strip(store2.records()) == _strip(whole.records())


def test_failing_sample_is_recorded_and_campaign_finishes(tmp_path):
    store = CampaignStore(tmp_path, {"c": 1})
    res = run_tasks(CheapTask(CFG, fail_on=frozenset({2, 9})), CFG.samples, store, workers=2, threads=True)
    assert not res.interrupted
    recs = {r["index"]: r for r in store.records()}
    assert len(recs) == CFG.samples
    assert {i for i, r in recs.items() if r["status"] == "failed"} == {2, 9}
    assert "FloatingPointError: diverged at sample 2" in recs[2]["error"]
    assert all("rpe_rad" in r for i, r in recs.items() if i not in (2, 9))


def test_a_diverged_sample_is_recorded_as_failed(tmp_path):
    # the sample task's own failures (mbs_jitter.errors.SimulationError, its SADM's divergence) are data:
    # the sample is recorded as failed with the error, the campaign goes on
    from mbs_jitter.errors import SimulationError
    from mbs_jitter.sadm.simulate import SadmDivergenceError

    class DivergingTask(CheapTask):
        def __call__(self, i: int) -> dict:
            if i == 3:
                raise SadmDivergenceError("SADM simulation diverged at t = 0.000600 s (wing 0)", 6e-4, 0, {})
            if i == 5:
                raise SimulationError("non-finite rpe_rad.y: the simulation diverged")
            return super().__call__(i)

    store = CampaignStore(tmp_path, {"c": 1})
    res = run_tasks(DivergingTask(CFG), CFG.samples, store, workers=2, threads=True)
    assert not res.interrupted
    recs = {r["index"]: r for r in store.records()}
    assert len(recs) == CFG.samples
    assert {i for i, r in recs.items() if r["status"] == "failed"} == {3, 5}
    assert recs[3]["error"].startswith("SadmDivergenceError: SADM simulation diverged at t = 0.000600 s")
    assert recs[5]["error"] == "SimulationError: non-finite rpe_rad.y: the simulation diverged"


def test_store_refuses_duplicates_and_other_campaigns(tmp_path):
    store = CampaignStore(tmp_path, {"c": 1})
    store.write(0, {"status": "ok", "v": 1.0})
    with pytest.raises(StoreError, match="already stored"):
        store.write(0, {"status": "ok", "v": 2.0})
    with pytest.raises(StoreError, match="status"):
        store.write(1, {"status": "maybe"})
    with pytest.raises(StoreError, match="another campaign"):
        CampaignStore(tmp_path, {"c": 2})
    assert store.records()[0]["v"] == pytest.approx(1.0, rel=0, abs=0)


class SlowTask:
    """A sample that takes a little time (so a worker can be killed while it runs)."""

    def __call__(self, i: int) -> dict:
        time.sleep(0.3)
        return {"square": float(i * i)}


def test_killed_worker_campaign_completes_with_every_sample_once(tmp_path):
    import cloudpickle
    from distributed import LocalCluster

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import the test module
    n = 10
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None, silence_logs=50) as cluster:
        victim = list(cluster.workers.values())[0].process.process.pid
        killed = []

        def on_done(i, rec):
            if not killed:  # kill one worker (its nanny restarts it) while the others' samples run
                os.kill(victim, signal.SIGKILL)
                killed.append(i)

        store = CampaignStore(tmp_path, {"c": "kill"})
        res = run_tasks(SlowTask(), n, store, scheduler=cluster.scheduler_address, on_done=on_done)
    assert killed
    assert not res.interrupted and sorted(res.computed) == list(range(n))  # each sample stored once
    recs = store.records()
    assert [r["index"] for r in recs] == list(range(n))
    assert all(r["status"] == "ok" for r in recs)
    assert [r["square"] for r in recs] == pytest.approx([float(i * i) for i in range(n)], rel=0, abs=0)


def test_ctrl_c_leaves_a_consistent_store(tmp_path):
    store = CampaignStore(tmp_path, {"c": 1})

    def interrupt(i, rec):
        if len(store.done()) == 3:
            raise KeyboardInterrupt

    res = run_tasks(CheapTask(CFG), CFG.samples, store, workers=2, threads=True, on_done=interrupt)
    assert res.interrupted and len(res.computed) == 3
    assert not list(tmp_path.rglob("*.tmp*"))
    again = CampaignStore(tmp_path, {"c": 1})
    assert again.done() == set(res.computed)
    assert json.loads((tmp_path / "index.json").read_text())["samples"] == {str(i): "ok" for i in sorted(res.computed)}


class NanTask:
    """A sample whose simulation 'diverged': NaN in its values."""

    def __call__(self, i: int) -> dict:
        return {"rpe_rad": {"x": float("nan") if i == 1 else 1e-9, "y": 1e-9, "z": 1e-9}}


def test_a_value_json_cannot_hold_is_a_failed_sample(tmp_path):
    store = CampaignStore(tmp_path, {"c": "nan"})
    res = run_tasks(NanTask(), 3, store, workers=1, threads=True)
    recs = {r["index"]: r for r in store.records()}
    assert sorted(res.computed) == [0, 1, 2] and not res.interrupted
    assert recs[1]["status"] == "failed"
    assert "result not storable" in recs[1]["error"] and "NaN or infinite" in recs[1]["error"]
    assert recs[0]["status"] == recs[2]["status"] == "ok"


def test_store_files_are_readable_by_others_under_umask_022(tmp_path):
    old = os.umask(0o022)
    try:
        store = CampaignStore(tmp_path / "s", {"c": 1})
        store.write(0, {"status": "ok", "v": 1.0})
        store.flush()
    finally:
        os.umask(old)
    files = [tmp_path / "s" / n for n in ("campaign.json", "index.json")] + [store.sample_path(0)]
    assert {oct(p.stat().st_mode & 0o777) for p in files} == {"0o644"}
