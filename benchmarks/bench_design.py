"""Co-design speed: the default search of ``mbs-jitter design`` on the reference case, with 1 and 2 workers.

What ``mbs-jitter design --out DIR`` runs with default options (the default space: the paper's
variables around the reference case; 200 robust screens, each the nominal case and 16 samples of
the ``[uncertainty]`` box; the 2 best candidates verified in the time domain, each by its nominal
budget and a 4-sample campaign over the scenario's 1000 s after 100 s, the campaign's default),
timed stage by stage, on a local cluster of 1 and then 2 worker processes, each into a fresh
folder. The figures of the 2-worker run (front, candidates, ladder) are recorded beside the times;
``MBS_JITTER_BENCH_DESIGN_OUT`` keeps its folder.

The machine is shared: the load average is recorded at the start and the end of each run.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

WORKERS = (1, 2)
_OUT = os.environ.get("MBS_JITTER_BENCH_DESIGN_OUT")


def _one(workers: int, out: Path) -> dict:
    from mbs_jitter.jobs.design import DesignOptions, run_design_job
    from mbs_jitter.scenario import load_scenario

    stages: dict[str, float] = {}
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]

    def stage(name: str) -> None:
        stages[name] = time.perf_counter() - t0

    result = run_design_job(load_scenario(), None, DesignOptions(out=out, workers=workers), on_stage=stage)
    wall = time.perf_counter() - t0
    d = result.to_dict()
    marks = sorted(stages.items(), key=lambda kv: kv[1]) + [("end", wall)]
    split = {f"{a}_s": round(marks[i + 1][1] - t, 1) for i, (a, t) in enumerate(marks[:-1])}
    return {"wall_s": round(wall, 1), "stages_s": split, "evaluations": d["n_evaluations"],
            "computed": d["computed_now"], "load_average_start": round(load0, 2),
            "load_average_end": round(os.getloadavg()[0], 2), "result": d}


def run() -> dict:
    """The default search's wall time and evaluations with 1 and 2 workers (module docstring).

    Returns
    -------
    dict
        per worker count: wall time, stages, evaluations, load average; the 2-worker run's figures.
    """
    out: dict = {}
    keep = Path(_OUT) if _OUT else None
    for w in WORKERS:
        folder = keep if (keep is not None and w == max(WORKERS)) else Path(tempfile.mkdtemp()) / f"design-{w}"
        r = _one(w, folder)
        res = r.pop("result")
        out[f"workers_{w}"] = r
        if w == max(WORKERS):
            out["figures"] = {
                "n_feasible": res["n_feasible"], "front_points": len(res["front"]),
                "recommended": None if res["recommended"] is None else {
                    k: res["recommended"][k] for k in ("trial", "params", "screen_rpe_rad", "time_rpe_rad",
                                                       "screen_over_time_rpe", "passed")},
                "recommendation": res["recommendation"],
                "candidates": [{k: c[k] for k in ("trial", "params", "screen_rpe_rad", "time_rpe_rad",
                                                  "screen_over_time_rpe", "lost_steps", "passed", "why")}
                               for c in res["candidates"]],
                "mu_ladder_rpe_nrad": {s["mu"]: round(s["rpe_rad"] * 1e9, 3) for s in res["mu_ladder"]},
                "smallest_mu_met": res["smallest_mu_met"], "smallest_mu_met_nominal": res["smallest_mu_met_nominal"],
                "sensitivity_spread": {s["variable"]: round(s["spread"], 3) for s in res["sensitivity"]},
                "folder": str(folder)}
    a, b = out["workers_1"], out["workers_2"]
    out["speed_up_2_over_1"] = round(a["wall_s"] / b["wall_s"], 3)
    out["search_speed_up_2_over_1"] = round(a["stages_s"]["search_s"] / b["stages_s"]["search_s"], 3)
    return out
