"""Campaign speed: the time-domain sample against the SADM kernel, and a 200-sample time-domain campaign.

1. One time-domain campaign sample of the reference case (mu = 4, the scenario's 1000 s after
   100 s: :func:`mbs_jitter.campaign.task.evaluate_sample`) on the switched drive against the SADM
   kernel alone on the same 1000 s (two wings, rigid load, :func:`mbs_jitter.sadm.simulate.simulate_rigid`), in this
   process, after both are compiled; the sample split into the spacecraft's build, the structure's
   discretisation, the closed loop and the rest (metrics, records); then the metrics alone, by
   ``case_metrics`` (compiled passes) and by the array path (``pointing_metrics`` and
   ``rpe_by_convention``, the former ``case_metrics``) on the same record, and the case's netCDF written.
   Goals: the sample at most 2.5 times the kernel; issue 29, the closed loop at most 1.25 times the
   kernel and the metrics and records under 5 % of a case. Then the same sample on the campaign's
   default drive (:data:`mbs_jitter.config.campaign.DEFAULT_SAMPLE_FIDELITY`), its wall time over
   the switched one's. Last, the closed loops (switched and default drive) and the kernel alone in
   alternated rounds of 200 s, each ratio of the fastest runs (:func:`_alternated`).
2. The built-in campaign (``default_campaign.toml``: 200 LHS samples of tilt, gearbox stiffness and
   friction, hub inertia, mu) in the time domain on 2 local worker processes, each sample
   the table's default, the scenario's 1000 s after 100 s, on the default drive with its switched
   re-run of the worst and borderline samples, exactly what ``mbs-jitter campaign`` runs with
   default options (environment ``MBS_JITTER_BENCH_CAMPAIGN_S`` for a shorter duration;
   ``MBS_JITTER_BENCH_CAMPAIGN_OUT`` keeps the results folder, which ``mbs-jitter campaign --out``
   then resumes as done and plots).
3. The parallel engine on 30 fast-metric samples: 1 and 2 worker processes, 2 threads, the
   cluster's start and stop, the overhead per sample.
4. The switched re-run on a short campaign of the built-in table (20 samples of 60 s after 20 s, 2
   worker processes): the samples' phase and the re-run's, the samples re-run, their difference
   and the verdicts that change.

``MBS_JITTER_BENCH_CAMPAIGN_PARTS`` (comma-separated among ``case``, ``campaign``, ``engine``,
``rerun``; default all four) runs some parts only: the figures of a part not run are carried over from
``benchmarks/results.json`` (``carried_over`` names the parts and the date of their run), so that the
case's figures can be measured again without the hour-long campaign.

The machine is shared: the load average is recorded with the figures.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from _parts import asked_parts, carry_over

N_SAMPLES = 30  # engine figures: enough samples that the workers' one-off start-up does not dominate
_DURATION = os.environ.get("MBS_JITTER_BENCH_CAMPAIGN_S")  # unset: the table's default (the scenario's)
CAMPAIGN_DURATION_S = None if _DURATION is None else float(_DURATION)
CAMPAIGN_SETTLE_S = None if CAMPAIGN_DURATION_S is None else min(50.0, CAMPAIGN_DURATION_S / 2)
CAMPAIGN_OUT = os.environ.get("MBS_JITTER_BENCH_CAMPAIGN_OUT")
PARTS = ("case", "campaign", "engine", "rerun")
_ASKED = asked_parts("MBS_JITTER_BENCH_CAMPAIGN_PARTS", PARTS)
#: the figures of each part (a key of the previous results belongs to the part of its longest prefix here)
_PART_KEYS = {
    "case": ("sample_", "sadm_kernel_alone", "time_domain_sample_over", "closed_loop_over", "split_",
             "metrics_and_records_fraction", "case_"),
    "campaign": ("campaign_", "load_average_1min_before_campaign"),
    "engine": ("engine_", "cluster_start_stop", "fast_sample_mean", "task_overhead", "speedup_"),
    "rerun": ("campaign_rerun_short_",),
}
#: the short campaign of the re-run's figures (part 4): samples, duration and settling [s]
RERUN_SAMPLES, RERUN_DURATION_S, RERUN_SETTLE_S = 20, 60.0, 20.0


def _empty(i: int) -> dict:
    return {}


def _case_against_kernel(scenario) -> dict:
    import numpy as np

    from mbs_jitter.aocs import PDAttitudeControl
    from mbs_io import write_netcdf
    from mbs_jitter.budget.closed_loop import (case_metrics, discretise_structure, settle_time, simulate_case,
                                               with_gear_inertia)
    from mbs_jitter.pointing import CONVENTIONS, pointing_metrics, rpe_by_convention
    from mbs_jitter.campaign.task import apply_parameters, apply_structure, evaluate_sample
    from mbs_jitter.config.campaign import DEFAULT_SAMPLE_FIDELITY, SWITCHED_FIDELITY, CampaignConfig
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.scenario import build_spacecraft

    sadm, _, budget = scenario.tables()
    cfg = CampaignConfig.model_validate({"parameters": {"sadm.mu": {"values": [4]}}, "samples": 1,
                                         "fidelity": SWITCHED_FIDELITY})
    fast = cfg.with_updates(fidelity=DEFAULT_SAMPLE_FIDELITY)
    for c in (cfg, fast):
        evaluate_sample(scenario, c.with_updates(time_duration_s=2.0, time_settle_s=0.5), 0)  # compiled, cache warm
    simulate_rigid(sadm.with_updates(mu=4, duration_s=2.0, n_wings=2))
    t0 = time.perf_counter()
    simulate_rigid(sadm.with_updates(mu=4, duration_s=budget.duration_s, n_wings=2))
    t_sadm = time.perf_counter() - t0
    t0 = time.perf_counter()
    rec = evaluate_sample(scenario, cfg, 0)
    t_sample = time.perf_counter() - t0
    # the split, step by step as evaluate_sample does it
    values = {"sadm.mu": 4.0}
    t0 = time.perf_counter()
    scen, s, a, b, tilt = apply_parameters(scenario, values)
    sc = apply_structure(build_spacecraft(scen, tilt_deg=tilt), values)
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    st = discretise_structure(with_gear_inertia(sc, s.j_gear_kg_m2), b.structure_dt_s)
    t_disc = time.perf_counter() - t0
    PDAttitudeControl.from_config(a).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    t0 = time.perf_counter()
    case = simulate_case(sc, s, a, b, mu=s.mu, n_red=s.n_red, structure=st)
    t_case = time.perf_counter() - t0
    load_fast = os.getloadavg()[0]
    t0 = time.perf_counter()
    rec_fast = evaluate_sample(scenario, fast, 0)
    t_fast = time.perf_counter() - t0
    # the metrics alone (every convention, on the case's full-rate record), and the case's record written
    t0 = time.perf_counter()
    case_metrics(case.t_s, case.att_rad, b)
    t_metrics = time.perf_counter() - t0
    # the same figures by the array path (the histories formed, then their statistics): the metrics' before
    kw = {"window_s": b.window_s, "settle_s": settle_time(b, float(case.t_s[-1]))}
    t0 = time.perf_counter()
    pointing_metrics(case.t_s, case.att_rad, convention=b.convention, **kw)
    rpe_by_convention(case.t_s, case.att_rad, conventions=[c for c in CONVENTIONS if c != b.convention], **kw)
    t_metrics_arrays = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        write_netcdf(case.to_dataset(), Path(d) / "case.nc")
        t_record = time.perf_counter() - t0
    alternated = _alternated(sc, s, a, b, st)
    return {
        "sample_duration_s": budget.duration_s,
        "sample_time_domain_1000s_wall_s": t_sample,
        "sadm_kernel_alone_1000s_two_wings_s": t_sadm,
        "time_domain_sample_over_sadm_kernel": t_sample / t_sadm,
        "closed_loop_over_sadm_kernel": case.wall_s / t_sadm,
        "split_build_spacecraft_s": t_build,
        "split_discretisation_s": t_disc,
        "split_closed_loop_s": case.wall_s,
        "split_metrics_and_records_s": t_case - case.wall_s,
        "metrics_and_records_fraction_of_case": (t_case - case.wall_s) / t_case,
        "split_metrics_alone_s": t_metrics,
        "split_metrics_by_the_array_path_s": t_metrics_arrays,
        "metrics_one_pass_over_array_path": t_metrics / t_metrics_arrays,
        "split_netcdf_record_written_s": t_record,
        "sample_rpe_y_nrad": rec["rpe_rad"]["y"] * 1e9,
        "sample_fidelity": rec["fidelity"],
        "default_sample_fidelity": rec_fast["fidelity"],
        "sample_default_fidelity_1000s_wall_s": t_fast,
        "sample_default_fidelity_over_switched_wall": t_fast / t_sample,
        "sample_default_fidelity_rpe_y_nrad": rec_fast["rpe_rad"]["y"] * 1e9,
        "sample_default_fidelity_rpe_y_over_switched": rec_fast["rpe_rad"]["y"] / rec["rpe_rad"]["y"],
        "case_load_average_1min_before_default_fidelity_sample": load_fast,
        "case_load_average_1min_end": os.getloadavg()[0],
        **alternated,
    }


#: the alternated ratios: rounds of (kernel alone, switched closed loop, fast closed loop), each ALTERNATED_S long
ALTERNATED_ROUNDS, ALTERNATED_S = 5, 200.0


def _alternated(sc, sadm, aocs, budget, structure) -> dict:
    """The closed loops over the kernel alone from alternated runs, the fastest of each kind.

    One 1000 s run of each, minutes apart, moves by 10 to 30 % on this shared machine (the kernel alone
    took 14.4 s at 06:50 and 16.8 s at 09:05 UTC on 2026-12-25): here every round runs the three in turn
    over ``ALTERNATED_S`` (the same mu = 4 case and 2 wings), and each ratio is of the fastest run of each
    kind over ``ALTERNATED_ROUNDS`` rounds (the run least disturbed by the machine's other work).
    """
    from mbs_jitter.budget.closed_loop import simulate_case
    from mbs_jitter.config.campaign import DEFAULT_SAMPLE_FIDELITY
    from mbs_jitter.sadm.simulate import simulate_rigid

    runs: dict[str, list[float]] = {"kernel": [], "switched_loop": [], "fast_loop": []}
    for _ in range(ALTERNATED_ROUNDS):
        runs["kernel"].append(simulate_rigid(sadm.with_updates(mu=4, duration_s=ALTERNATED_S, n_wings=2)).wall_s)
        for key, fid in (("switched_loop", "switched"), ("fast_loop", DEFAULT_SAMPLE_FIDELITY)):
            case = simulate_case(sc, sadm.with_updates(fidelity=fid), aocs, budget, mu=4, n_red=sadm.n_red,
                                 structure=structure, duration_s=ALTERNATED_S)
            runs[key].append(case.wall_s)
    best = {k: min(v) for k, v in runs.items()}
    return {
        "case_alternated_duration_s": ALTERNATED_S,
        "case_alternated_runs_wall_s": {k: [round(x, 3) for x in v] for k, v in runs.items()},
        "closed_loop_over_sadm_kernel_alternated": best["switched_loop"] / best["kernel"],
        "case_alternated_fast_loop_over_switched_loop": best["fast_loop"] / best["switched_loop"],
    }


def _rerun_figures(run, folder: Path) -> dict:
    """The switched re-run's figures of a campaign run into ``folder``."""
    import json

    sw = run.switched_rerun
    if sw is None:
        return {"rerun": None}
    own = sum(json.loads(p.read_text())["wall_s"] for p in (folder / "switched" / "samples").glob("sample_*.json")
              if json.loads(p.read_text()).get("status") == "ok")
    r = sw.rpe_relative_difference
    return {
        "fidelity": sw.fidelity,
        "rerun_indices": list(sw.choice.indices),
        "rerun_worst": list(sw.choice.worst),
        "rerun_borderline": list(sw.choice.borderline),
        "rerun_borderline_not_rerun": list(sw.choice.borderline_not_rerun),
        "rerun_n_ok": sw.n_rerun,
        "rerun_n_failed": sw.n_failed,
        "rerun_samples_own_time_s": own,
        "rerun_rpe_relative_difference_min_median_max": None if r is None else [r.min, r.median, r.max],
        "rerun_verdict_changed": list(sw.verdict_changed),
    }


def _campaign_200(scenario, folder: Path) -> dict:
    from mbs_jitter.campaign.study import run_campaign
    from mbs_jitter.campaign.tables import select_table

    cfg = select_table(scenario).config
    if CAMPAIGN_DURATION_S is not None:
        cfg = cfg.with_updates(time_duration_s=CAMPAIGN_DURATION_S, time_settle_s=CAMPAIGN_SETTLE_S)
    duration, settle = cfg.time_window(scenario.tables()[2])
    load = os.getloadavg()[0]
    run = run_campaign(scenario, cfg, folder, workers=2)
    st = run.statistics
    recs = [r for r in (folder / "samples").glob("sample_*.json")]
    import json

    inner = sum(json.loads(p.read_text())["wall_s"] for p in recs)
    rpe = st.metrics.rpe_rad.y
    rerun = {f"campaign_{k}": v for k, v in _rerun_figures(run, folder).items()}
    return {
        "campaign_samples": cfg.samples,
        "campaign_metric": cfg.metric,
        **rerun,
        "campaign_sample_duration_s": duration,
        "campaign_sample_settle_s": settle,
        "campaign_200_time_domain_2_processes_wall_s": run.wall_s,
        "campaign_samples_own_time_s": inner,
        "campaign_parallel_efficiency": inner / (2 * run.wall_s),
        "campaign_failed": st.n_failed,
        "campaign_rpe_y_p50_nrad": rpe.p50 * 1e9,
        "campaign_rpe_y_p95_nrad": rpe.p95 * 1e9,
        "campaign_rpe_y_max_nrad": rpe.p100 * 1e9,
        "campaign_prob_rpe_ok": st.prob_rpe_ok.estimate,
        "campaign_prob_rpe_ok_interval": list(st.prob_rpe_ok.interval),
        "campaign_samples_for_0.05_interval": st.prob_rpe_ok.samples_needed,
        "campaign_sensitivity": {s.parameter: [s.spearman_rho, *(s.interval or ())] for s in st.sensitivity},
        "campaign_worst": [{"index": w.index, "rpe_y_nrad": w.rpe_rad.y * 1e9, "parameters": dict(w.parameters)}
                           for w in st.worst[:3]],
        "load_average_1min_before_campaign": load,
    }


def _rerun_short(scenario, folder: Path) -> dict:
    from mbs_jitter.campaign.study import run_campaign
    from mbs_jitter.campaign.tables import select_table

    cfg = select_table(scenario).config.with_updates(samples=RERUN_SAMPLES, time_duration_s=RERUN_DURATION_S,
                                                     time_settle_s=RERUN_SETTLE_S)
    load = os.getloadavg()[0]
    t0 = time.perf_counter()
    run = run_campaign(scenario, cfg.with_updates(switched_max=0), folder)  # the samples alone (no re-run)
    t_samples = time.perf_counter() - t0
    t0 = time.perf_counter()
    run = run_campaign(scenario, cfg, folder)  # resumed: the samples stored, the re-run computed
    t_rerun = time.perf_counter() - t0
    out = {"campaign_rerun_short_samples": cfg.samples, "campaign_rerun_short_duration_s": RERUN_DURATION_S,
           "campaign_rerun_short_settle_s": RERUN_SETTLE_S,
           "campaign_rerun_short_samples_phase_wall_s": t_samples,
           "campaign_rerun_short_rerun_phase_wall_s": t_rerun,
           "campaign_rerun_short_rerun_over_samples_wall": t_rerun / t_samples,
           "campaign_rerun_short_prob_rpe_ok": run.statistics.prob_rpe_ok.estimate,
           "campaign_rerun_short_load_average_1min_before": load}
    out.update({f"campaign_rerun_short_{k}": v for k, v in _rerun_figures(run, folder).items()})
    return out


def _engine(scenario, folder: Path) -> dict:
    from mbs_jitter.campaign.engine import run_tasks
    from mbs_jitter.campaign.store import CampaignStore
    from mbs_jitter.campaign.task import SampleTask, evaluate_sample
    from mbs_jitter.config.campaign import CampaignConfig

    cfg = CampaignConfig.model_validate({
        "parameters": {"tilt_deg": {"low": 0.0, "high": 90.0}, "sadm.mu": {"values": [8, 16]}},
        "samples": N_SAMPLES, "plan": "lhs", "seed": 2, "metric": "fast", "record_s": 60.0, "settle_s": 60.0,
        "fidelity": "switched"})  # the engine's figures on the drive they were measured on before
    evaluate_sample(scenario, cfg, 0)
    out: dict = {"engine_n_samples": N_SAMPLES}
    t0 = time.perf_counter()
    run_tasks(_empty, 1, CampaignStore(folder / "empty", {"c": 0}), workers=1)
    start_stop = time.perf_counter() - t0
    out["cluster_start_stop_s"] = start_stop
    walls = {}
    for label, w, threads in (("1_process", 1, False), ("2_processes", 2, False), ("2_threads", 2, True)):
        store = CampaignStore(folder / label, {"c": label})
        t0 = time.perf_counter()
        run_tasks(SampleTask(scenario, cfg), N_SAMPLES, store, workers=w, threads=threads)
        walls[label] = time.perf_counter() - t0
        out[f"engine_wall_{label}_s"] = walls[label]
        if label == "1_process":
            inner = sum(r["wall_s"] for r in store.records())
            out["fast_sample_mean_s"] = inner / N_SAMPLES
            out["task_overhead_fraction"] = (walls[label] - start_stop - inner) / inner
    out["speedup_2_processes_over_1"] = walls["1_process"] / walls["2_processes"]
    out["speedup_2_threads_over_1_process"] = walls["1_process"] / walls["2_threads"]
    return out


def run() -> dict:
    from mbs_jitter.scenario import load_scenario

    scenario = load_scenario()  # read once; the tasks carry it to the workers
    out: dict = {"load_average_1min_start": os.getloadavg()[0], "cpus": os.cpu_count()}
    if "case" in _ASKED:
        out.update(_case_against_kernel(scenario))
    with tempfile.TemporaryDirectory() as d:
        if "campaign" in _ASKED:
            out.update(_campaign_200(scenario, Path(CAMPAIGN_OUT) if CAMPAIGN_OUT else Path(d) / "campaign"))
        if "engine" in _ASKED:
            out.update(_engine(scenario, Path(d)))
        if "rerun" in _ASKED:
            out.update(_rerun_short(scenario, Path(d) / "rerun_short"))
    out["load_average_1min_end"] = os.getloadavg()[0]
    carry_over(out, "campaign", PARTS, _ASKED, _PART_KEYS)
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=1))
