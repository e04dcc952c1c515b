"""Jitter budget speed: one 1000 s closed-loop case, the 7-case sweep in two processes, the split of a case.

Goals of the issue: one 1000 s case in under 30 s; the whole 7-case micro-step sweep (N_red = 180,
1000 s each) in under 3 minutes on the 2-core machine, cases on two worker processes of the
project's parallel engine (mbs_jitter.parallel, Dask; the cluster's start and stop included). Also measured
in the same run: the SADM kernel alone on the same 1000 s (two wings, rigid load) and the
structure loop's share (the difference), and the load average (the machine is shared). Then the
structure's step in its two forms (issue 29) inside the fast drive's 1000 s case: the exact order the
switched drive's histories keep to the bit against the reassociated form that drive's loop takes,
alternated three times in one run (a compiled loop of the step's functions alone measured 0.5 to 1.1 of
the exact order's time from run to run, too noisy here to be the figure).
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
        **structure_step_forms(sc, sadm, aocs, budget, st),
    }


def structure_step_forms(sc, sadm, aocs, budget, st, repeats: int = 3) -> dict:
    """The fast drive's 1000 s case with the structure stepped in its two forms, alternated in one run [s].

    The reference case at mu = 4 on the ``averaged-multirate`` drive, its closed loop's wall time with the
    reassociated structure step (the loop's choice on that drive) and with the exact order (the same kernel
    arrays without the reassociated ones, as the switched drive steps it), ``repeats`` times each in
    turn. Returns the medians, their ratio and every run's figure.
    """
    import numpy as np

    from mbs_jitter.budget.closed_loop import simulate_case

    fast = sadm.with_updates(fidelity="averaged-multirate")
    reassociated = st.kernel_arrays()
    exact = reassociated._replace(fast_pairs=np.zeros((4, 0)))

    class _With:  # the discretised structure, its kernel arrays replaced
        def __init__(self, arrays):
            self._arrays = arrays

        def __getattr__(self, name):
            return getattr(st, name)

        def kernel_arrays(self):
            return self._arrays

    def wall(arrays, duration_s):
        return simulate_case(sc, fast, aocs, budget, mu=4, n_red=180.0, structure=_With(arrays),
                             duration_s=duration_s).wall_s

    short = budget.settle_s + budget.window_s + 1.0
    wall(exact, short), wall(reassociated, short)  # compiled, or loaded from the cache
    runs_e, runs_r = [], []
    for _ in range(repeats):
        runs_e.append(wall(exact, budget.duration_s))
        runs_r.append(wall(reassociated, budget.duration_s))
    e, r = float(np.median(runs_e)), float(np.median(runs_r))
    return {"fast_case_loop_exact_structure_s": e, "fast_case_loop_reassociated_structure_s": r,
            "fast_case_reassociated_over_exact_structure": r / e,
            "fast_case_structure_forms_runs_s": {"exact_order": runs_e, "reassociated": runs_r}}
