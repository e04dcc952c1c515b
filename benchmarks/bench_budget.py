"""Jitter budget speed: one 1000 s closed-loop case, the 7-case sweep in two processes, the split of a case.

Goals of the issue: one 1000 s case in under 30 s; the whole 7-case micro-step sweep (N_red = 180,
1000 s each) in under 3 minutes on the 2-core machine, cases on two worker processes of the
project's parallel engine (mbs_jitter.parallel, Dask; the cluster's start and stop included). Also measured
in the same run: the SADM kernel alone on the same 1000 s (two wings, rigid load) and the
structure loop's share (the difference), and the load average (the machine is shared). Then the
structure's step alone in its two forms (issue 29): the exact order the switched drive's histories keep to
the bit, and the reassociated form of the averaged-multirate drive's loop, each a compiled loop of the
closed loop's own functions over 5e6 steps of the reference structure, alternated three times in one run.
"""

from __future__ import annotations

import os
import time


def run() -> dict:
    from mbs_jitter.budget.closed_loop import discretise_structure, simulate_case, with_gear_inertia
    from mbs_jitter.budget.study import CaseSpec, run_sweep
    from mbs_jitter.sadm.simulate import simulate_rigid
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    scen = load_scenario(None)
    sadm, aocs, budget = scen.tables()
    sc = build_spacecraft(scen)
    t0 = time.perf_counter()
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    t_disc = time.perf_counter() - t0
    simulate_case(sc, sadm, aocs, budget.with_updates(settle_s=1.0), mu=4, n_red=180.0, duration_s=2.0,
                  structure=st)  # compile / load from cache
    case = simulate_case(sc, sadm, aocs, budget, mu=4, n_red=180.0, structure=st)
    t0 = time.perf_counter()
    simulate_rigid(sadm.with_updates(mu=4, duration_s=budget.duration_s, n_wings=2))
    t_sadm = time.perf_counter() - t0
    load_before = os.getloadavg()[0]
    specs = [CaseSpec(m, 180.0) for m in budget.mu]
    sweep = run_sweep(scen, specs, None, workers=2)  # the scenario's tables (its [budget] duration and settling)
    return {
        "case_1000s_wall_s": case.wall_s,
        "case_structure_dt_s": budget.structure_dt_s,
        "case_n_states": int(st.ad.shape[0]),
        "discretisation_s": t_disc,
        "sadm_alone_1000s_two_wings_s": t_sadm,
        "structure_and_coupling_share_s": case.wall_s - t_sadm,
        "sweep_7_cases_2_processes_wall_s": sweep.wall_s,
        "sweep_cases": len(sweep.cases),
        "load_average_1min_before_sweep": load_before,
        "load_average_1min_after": os.getloadavg()[0],
        "cpus": os.cpu_count(),
        **structure_step_forms(st),
    }


def structure_step_forms(st, n_steps: int = 5_000_000, repeats: int = 3) -> dict:
    """The structure's step alone [us a step]: exact order against the reassociated form, alternated in one run.

    Each form is the closed loop's own functions (:mod:`mbs_jitter._kernels.closed_loop`) in a compiled loop
    over ``n_steps`` steps of the discretised structure ``st``, an input fed back from the first output (so
    that no step can be skipped), the rates formed every 50 steps in the reassociated form (the reference
    case's control period). Returns the medians, their ratio and every run's figure.
    """
    import numpy as np
    from numba import njit

    from mbs_jitter._kernels.closed_loop import _advance, _fast_advance, _fast_rows, _rows

    @njit
    def exact(k, n, x, u):
        y = np.zeros(k.rows_t.shape[1])
        tmp = np.zeros(k.ad_blocks.shape[1])
        acc = 0.0
        for _ in range(n):
            _rows(k.rows_t, x, y)
            u[0] = 1e-3 * y[0]
            _advance(k.starts, k.ad_blocks, k.pairs, k.bd_t, u, x, tmp)
            acc += y[0]
        return acc

    @njit
    def reassociated(k, n, xa, xb, u):
        y = np.zeros(k.rows_t.shape[1])
        acc = 0.0
        for i in range(n):
            u[0] = 1e-3 * y[0]
            _fast_advance(k.fast_pairs, k.fast_ba, k.fast_bb, u, xa, xb)
            _fast_rows(k.fast_ra, k.fast_rb, k.fast_dest, k.fast_seg[0], k.fast_seg[1], xa, xb, y)
            if (i + 1) % 50 == 0:
                _fast_rows(k.fast_ra, k.fast_rb, k.fast_dest, k.fast_seg[1], k.fast_seg[2], xa, xb, y)
            acc += y[0]
        return acc

    k = st.kernel_arrays()
    n, m, pp = k.bd_t.shape[1], k.bd_t.shape[0], k.fast_pairs.shape[1]
    exact(k, 10, np.zeros(n), np.full(m, 1e-3))
    reassociated(k, 10, np.zeros(pp), np.zeros(pp), np.full(m, 1e-3))
    runs_e, runs_r = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        exact(k, n_steps, np.zeros(n), np.full(m, 1e-3))
        runs_e.append((time.perf_counter() - t0) / n_steps * 1e6)
        t0 = time.perf_counter()
        reassociated(k, n_steps, np.zeros(pp), np.zeros(pp), np.full(m, 1e-3))
        runs_r.append((time.perf_counter() - t0) / n_steps * 1e6)
    e, r = float(np.median(runs_e)), float(np.median(runs_r))
    return {"structure_step_exact_order_us": e, "structure_step_reassociated_us": r,
            "structure_step_reassociated_over_exact": r / e,
            "structure_step_runs_us": {"exact_order": runs_e, "reassociated": runs_r}}
