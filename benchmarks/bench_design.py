"""Co-design speed: the default search of ``mbs-jitter design`` on the reference case, with 1 and 2 workers.

1. The search itself (the default space and search: 200 robust screens, each the nominal case and
   16 samples of the ``[uncertainty]`` box, then the micro-step ladder and the sensitivity; no
   time-domain verification, ``verify = 0``) on a local cluster of 1 and then 2 worker processes.
2. What ``mbs-jitter design --out DIR`` runs with default options, the search and the
   verification of the 2 best candidates (each its nominal budget and a 4-sample campaign over the
   scenario's 1000 s after 100 s, the campaign's default), on 2 worker processes (the default),
   timed stage by stage; its figures (front, candidates, ladder) are recorded beside the times.
   ``MBS_JITTER_BENCH_DESIGN_OUT`` keeps its folder. The verification's ten 1000 s runs are
   independent tasks on the campaign's engine, which the campaign's benchmark measured at a
   parallel efficiency of 0.998 on 2 workers: the full run is timed once, on the default 2 workers.

The machine is shared: the load average is recorded at the start and the end of each run.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

WORKERS = (1, 2)
_OUT = os.environ.get("MBS_JITTER_BENCH_DESIGN_OUT")


def _one(workers: int, out: Path, space=None) -> dict:
    from mbs_jitter.jobs.design import DesignOptions, run_design_job
    from mbs_jitter.scenario import load_scenario

    stages: dict[str, float] = {}
    t0 = time.perf_counter()
    load0 = os.getloadavg()[0]

    def stage(name: str) -> None:
        stages[name] = time.perf_counter() - t0

    result = run_design_job(load_scenario(), space, DesignOptions(out=out, workers=workers), on_stage=stage)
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
        the search alone on 1 and 2 workers (wall time, stages, evaluations, load average), the
        default run on 2 workers and its figures.
    """
    from mbs_jitter.config.design import DesignConfig
    from mbs_jitter.jobs.design import DesignTable

    out: dict = {}
    search_only = DesignTable(DesignConfig(verify=0), "the default space, verify = 0")
    for w in WORKERS:
        r = _one(w, Path(tempfile.mkdtemp()) / f"search-{w}", search_only)
        r.pop("result")
        out[f"search_workers_{w}"] = r
    a, b = out["search_workers_1"], out["search_workers_2"]
    out["search_speed_up_2_over_1"] = round(a["wall_s"] / b["wall_s"], 3)
    folder = Path(_OUT) if _OUT else Path(tempfile.mkdtemp()) / "design-2"
    r = _one(max(WORKERS), folder)
    res = r.pop("result")
    out["default_workers_2"] = r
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
    return out
