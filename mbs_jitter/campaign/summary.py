"""Summary of a campaign: metric distributions, probability of meeting each requirement with
its Wilson interval, the worst samples and a sensitivity ranking (Spearman rank correlation).
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np

__all__ = ["wilson_interval", "summarise", "spearman_ranking", "AXES"]

AXES = ("x", "y", "z")
PERCENTILES = (5.0, 50.0, 95.0, 99.0, 100.0)


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927, JASA 22:209).

    ``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`` with ``p = successes / n``
    and ``z`` the two-sided normal quantile of ``confidence``.
    """
    from scipy.stats import norm

    if n < 1 or not (0 <= successes <= n):
        raise ValueError(f"need 0 <= successes <= n and n >= 1, got successes = {successes}, n = {n}")
    if not (0.0 < confidence < 1.0):
        raise ValueError(f"confidence = {confidence} must lie in (0, 1)")
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)


def spearman_ranking(params: np.ndarray, names: Sequence[str], y: np.ndarray) -> list[dict]:
    """Parameters by decreasing |Spearman rho| with ``y``; a constant column has rho None."""
    from scipy.stats import spearmanr

    out = []
    for j, n in enumerate(names):
        x = params[:, j]
        if y.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
            out.append({"parameter": n, "spearman_rho": None, "p_value": None})
            continue
        r = spearmanr(x, y)
        out.append({"parameter": n, "spearman_rho": float(r.statistic), "p_value": float(r.pvalue)})
    return sorted(out, key=lambda d: -abs(d["spearman_rho"]) if d["spearman_rho"] is not None else 1.0)


def summarise(records: Sequence[Mapping], names: Sequence[str], requirements: Mapping[str, float], *,
              n_samples: int, n_worst: int = 5, confidence: float = 0.95) -> dict:
    """The campaign's summary from its stored records.

    Each ``ok`` record holds ``parameters`` (name -> value) and ``ape_rad`` / ``rpe_rad`` (axis ->
    value, the sample's pointing figure of merit); ``requirements`` holds ``ape_rad`` and
    ``rpe_rad``. A requirement is met by a sample when every axis is at or below it. Worst =
    largest RPE over the axes. Sensitivity on the worst-axis RPE.
    """
    ok = [r for r in records if r.get("status") == "ok"]
    failed = [r for r in records if r.get("status") == "failed"]
    out: dict = {"n_samples": int(n_samples), "n_done": len(records), "n_ok": len(ok), "n_failed": len(failed),
                 "failed": [{"index": r["index"], "error": r.get("error")} for r in failed],
                 "requirements": dict(requirements), "confidence": confidence}
    if not ok:
        out.update(metrics={}, worst=[], sensitivity=[], prob_ape_ok=None, prob_rpe_ok=None)
        return out
    metrics = {}
    for m in ("ape_rad", "rpe_rad"):
        metrics[m] = {}
        for a in AXES:
            v = np.array([r[m][a] for r in ok], float)
            metrics[m][a] = {f"p{p:g}": float(np.percentile(v, p)) for p in PERCENTILES} | {"mean": float(v.mean())}
    out["metrics"] = metrics
    for m, key in (("ape_rad", "prob_ape_ok"), ("rpe_rad", "prob_rpe_ok")):
        k = sum(1 for r in ok if max(r[m][a] for a in AXES) <= requirements[m])
        lo, hi = wilson_interval(k, len(ok), confidence)
        out[key] = {"estimate": k / len(ok), "met": k, "of": len(ok), "interval": [lo, hi],
                    "method": f"Wilson score interval, {confidence:.0%}"}
    worst_rpe = np.array([max(r["rpe_rad"][a] for a in AXES) for r in ok])
    order = np.argsort(-worst_rpe, kind="stable")[:n_worst]
    out["worst"] = [{"index": ok[i]["index"], "parameters": ok[i]["parameters"], "rpe_rad": ok[i]["rpe_rad"],
                     "ape_rad": ok[i]["ape_rad"]} for i in order]
    P = np.array([[r["parameters"][n] for n in names] for r in ok], float).reshape(len(ok), len(names))
    out["sensitivity"] = spearman_ranking(P, names, worst_rpe)
    return out
