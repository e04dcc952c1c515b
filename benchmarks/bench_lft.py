"""LFT benchmark: building the reference LFT, and a mu sweep over 200 frequencies."""

from __future__ import annotations

import time

import numpy as np


def run() -> dict:
    from mbs_jitter.aocs import REFERENCE_PD
    from mbs_jitter.lft import robustness as rb
    from mbs_jitter.lft.spacecraft_lft import spacecraft_lft
    from mbs_jitter.lft.study import _truncated, closed_loop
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
        CL = closed_loop(spacecraft_lft(_truncated(sc, modes), s.uncertainty, positions="attitude"), REFERENCE_PD)
        t = time.perf_counter()
        mu = rb.mu_analysis(CL, w, lower=True)
        out[f"mu_sweep_200_freq_{modes}_modes_s"] = time.perf_counter() - t
        out[f"mu_sweep_{modes}_modes_delta_size"] = CL.S.order
        out[f"mu_peak_upper_{modes}_modes"] = mu.peak_upper
    return out
