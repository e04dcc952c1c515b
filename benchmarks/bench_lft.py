"""LFT benchmark: building the reference LFT, the robustness verdict's stages, one LMI solve.

Measured: the reference LFT's build; on the PD attitude loop with 2 and 4 modes per appendage,
the smallest destabilising perturbation (lower bound) and the mu sweep over 200 frequencies
(descent bound, neighbours' certificates, refinement around the peaks; the LMI is above its size
limit there, see :data:`mbs_jitter.lft.analysis.LMI_MAX_UNKNOWNS`) with the bounds' ratio; one
D-G LMI bound (6 bisection solves with cvxpy, SCS and Clarabel) on a 12-channel problem of three repeated real scalars. The
sweep's time per stage (frequency responses, upper bound, lower bound by the power iteration) and
the lower bound's perturbation checked on the system (real part of its pole on the axis), the
bounds' ratio; and, on the 4-mode loop, the sweep as ``lft --json`` runs it: the branch and bound
over the parameter box (:mod:`mbs_jitter.lft.mu_bnb`) at every point above 1.19 x the lower bound,
in frequency order with the partitions carried over (merged, reused, inherited, repaired before a
descent), on ``BNB_WORKERS`` processes: points proven, sub-boxes, descents, seconds, the bounds'
ratio, the load average beside them, the figures before the warm start (:data:`BNB_BEFORE`) and before the
two chains met from both ends of the grid with descents stopped below 0.95 (:data:`BNB_BEFORE_MEET`).
"""

from __future__ import annotations

import os
import time

import numpy as np


#: wall time allowed to the branch and bound at one point, s (the default of ``lft``)
BNB_TIME_S = 300.0
#: processes of the branch and bound
BNB_WORKERS = 2
#: the same sweep before the warm start checked each carried scaling by an eigenvalue problem and descended
#: every other sub-box (results.json of 2026-12-18, machine otherwise idle, load about 1): not re-run here,
#: it took 6.6 min
BNB_BEFORE = {"s": 398.5, "bnb_s": 370.8, "upper_s": 16.24, "boxes": 252282, "boxes_reused": 226704,
              "grid_points": 254}
#: the same branch and bound, warm-started, before its two chains met from both ends of the grid (the grid cut into
#: halves of equal points) and before its descents stopped below 0.95, in ``lft --json`` on the idle machine
#: (2026-12-25 00:13 UTC, load 0.3 to 1.1; 110 points): 198 s of 228 s, the sweep's descent 10 s. After
#: (02:15 to 02:27 UTC, load 0.8 to 1.8, three runs): 63 to 80 s of 85 to 107 s, the descent 4.9 to 6.3 s,
#: 28 201 to 28 302 sub-boxes, 4 993 to 5 105 descents
BNB_BEFORE_MEET = {"lft_json_s": 228.0, "bnb_s": 198.0, "upper_s": 10.0, "boxes": 30413, "descents": 5296,
                   "grid_points": 110}


def run() -> dict:
    from mbs_jitter.aocs import REFERENCE_PD
    from mbs_jitter.lft import analysis as an
    from mbs_jitter.lft import mu_lmi
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.lft.study import closed_loop, truncated
    from mbs_jitter.scenario import build_spacecraft, load_scenario

    s = load_scenario()
    sc = build_spacecraft(s)  # finite-element appendages (from the cache after the first run)
    t = time.perf_counter()
    L = spacecraft_lft(sc, s.uncertainty)
    build = time.perf_counter() - t
    out = {"reference_lft_build_s": build, "reference_lft_states": L.system.n_states,
           "reference_lft_repetitions": sum(L.repetitions_after.values())}
    w = np.concatenate([[0.0], np.logspace(-2, np.log10(2 * np.pi * 100.0), 199)])
    for modes in (2, 4):
        CL = closed_loop(spacecraft_lft(truncated(sc, modes), s.uncertainty, positions="attitude"), REFERENCE_PD)
        t = time.perf_counter()
        d = an.smallest_destabilising(CL)
        out[f"destabilising_search_{modes}_modes_s"] = time.perf_counter() - t
        t = time.perf_counter()
        mu = an.mu_sweep(CL, w, extra_omega_rad_s=[2 * np.pi * d.frequency_hz] if d else [],
                         target=1.15 / d.scale if d else None)
        out[f"mu_sweep_200_freq_{modes}_modes_s"] = time.perf_counter() - t
        for stage, sec in mu.timing.items():  # where the time goes
            out[f"mu_sweep_{modes}_modes_{stage}"] = sec
        chk = an.axis_check(CL, mu)
        out[f"mu_lower_power_{modes}_modes"] = chk.mu_lower if chk else 0.0
        out[f"mu_lower_power_{modes}_modes_pole_real_part_rad_s"] = chk.pole_real_part if chk else None
        out[f"mu_sweep_{modes}_modes_delta_size"] = CL.S.order
        out[f"mu_sweep_{modes}_modes_grid_points"] = int(mu.omega_rad_s.size)
        out[f"mu_peak_upper_{modes}_modes"] = mu.peak_upper
        out[f"mu_peak_lower_{modes}_modes"] = max(mu.peak_lower, 1.0 / d.scale if d else 0.0)
        out[f"mu_peak_ratio_{modes}_modes"] = mu.peak_upper / out[f"mu_peak_lower_{modes}_modes"]
        if modes == 4 and d is not None:  # the sweep of lft --json: the branch and bound where still above 1.19 x
            out["load_average_1min_before_bnb"] = os.getloadavg()[0]
            t = time.perf_counter()
            mb = an.mu_sweep(CL, w, extra_omega_rad_s=[2 * np.pi * d.frequency_hz], target=1.19 / d.scale,
                             bnb_max_boxes=20000, bnb_time_s=BNB_TIME_S, bnb_workers=BNB_WORKERS)
            out["mu_sweep_bnb_4_modes_s"] = time.perf_counter() - t
            out["mu_sweep_bnb_4_modes"] = {**mb.bnb, "grid_points": int(mb.omega_rad_s.size),
                                           "peak_upper": mb.peak_upper, "peak_method": mb.peak_method,
                                           "ratio": mb.peak_upper / (1.0 / d.scale), **mb.timing}
            out["load_average_1min_after_bnb"] = os.getloadavg()[0]
            for key, before in BNB_BEFORE.items():  # against the cold-check figures, same sweep and target
                out[f"mu_sweep_bnb_4_modes_{key}_before"] = before
            out["mu_sweep_bnb_4_modes_bnb_s_ratio_to_before"] = mb.timing["bnb_s"] / BNB_BEFORE["bnb_s"]
            for key, before in BNB_BEFORE_MEET.items():  # against the warm start with the grid cut into halves
                out[f"lft_json_bnb_{key}_before_meet"] = before
            out["lft_json_bnb_bnb_over_upper_before_meet"] = BNB_BEFORE_MEET["bnb_s"] / BNB_BEFORE_MEET["upper_s"]
            # the load-independent figure: the branch and bound against the sweep's descent stage (code unchanged)
            # of the same run; before, 370.8 / 16.24 = 22.8
            out["mu_sweep_bnb_4_modes_bnb_over_upper"] = mb.timing["bnb_s"] / mb.timing["upper_s"]
            out["mu_sweep_bnb_4_modes_bnb_over_upper_before"] = BNB_BEFORE["bnb_s"] / BNB_BEFORE["upper_s"]
    rng = np.random.default_rng(0)
    M = rng.normal(size=(12, 12)) + 1j * rng.normal(size=(12, 12))
    labels = ["a"] * 4 + ["b"] * 4 + ["c"] * 4
    for solver in ("SCS", "CLARABEL"):  # the D-G LMI bound by 6 bisection solves, each solver, the same problem
        t = time.perf_counter()
        ub, _ = mu_lmi.mu_upper_lmi(M, labels, solver=solver, max_solves=6, rtol=0.01)
        out[f"lmi_6_solves_12_channels_{solver.lower()}_s"] = time.perf_counter() - t
        out[f"lmi_6_solves_12_channels_{solver.lower()}_bound"] = ub
    return out
