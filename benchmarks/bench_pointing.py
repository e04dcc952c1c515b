"""Speed of the time-domain pointing metrics on long histories (cumulative-sum windows)."""

from __future__ import annotations

import time

import numpy as np

from mbs_jitter.pointing import pointing_metrics


def _best_of(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def run() -> dict:
    """Wall time of APE/MPE/RPE statistics on 1e6 samples x 3 axes, both window conventions."""
    n = 1_000_000
    dt = 1e-3  # 1000 s at 1 kHz, the budget's reference run
    t = np.arange(n) * dt
    rng = np.random.default_rng(0)
    e = 1e-8 * (np.sin(2 * np.pi * 3.024 * t)[:, None] + 0.1 * rng.standard_normal((n, 3)))
    out = {"samples": n, "axes": 3}
    for conv in ("centred", "disjoint"):
        out[f"{conv}_1e6x3_s"] = _best_of(lambda: pointing_metrics(t, e, window_s=0.1, settle_s=100.0, convention=conv))
    copy_s = _best_of(lambda: e.copy())
    out["centred_over_array_copy_ratio"] = out["centred_1e6x3_s"] / copy_s
    return out
