"""Figures of a campaign (take the stored records, return a matplotlib Figure; nothing shown)."""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

__all__ = ["plot_histograms", "plot_rpe_scatter"]


def _ok(records: Sequence[Mapping]) -> list[Mapping]:
    return [r for r in records if r.get("status") == "ok"]


def plot_histograms(records: Sequence[Mapping], requirements: Mapping[str, float], *, bins: int = 20):
    """Histograms of APE and RPE (rad, log scale of the value) per axis with the requirement lines."""
    from matplotlib.figure import Figure

    ok = _ok(records)
    fig = Figure(figsize=(10, 6), layout="constrained")
    axs = fig.subplots(2, 3)
    for row, m in enumerate(("ape_rad", "rpe_rad")):
        for col, a in enumerate("xyz"):
            ax = axs[row, col]
            v = np.array([r[m][a] for r in ok], float)
            v = v[v > 0]
            if v.size:
                ax.hist(v * 1e9, bins=np.geomspace(v.min() * 1e9, v.max() * 1e9 * 1.0001, bins + 1))
                ax.set_xscale("log")
            ax.axvline(requirements[m] * 1e9, color="r", ls="--", label="requirement")
            ax.set_xlabel(f"{m.split('_')[0].upper()} {a} [nrad]")
            ax.set_ylabel("samples")
    axs[0, 0].legend()
    fig.suptitle(f"Campaign: {len(ok)} samples")
    return fig


def plot_rpe_scatter(records: Sequence[Mapping], parameter: str, requirement_rad: float, *, axis: str = "y"):
    """RPE on ``axis`` (nrad) against one parameter, the requirement as a line."""
    from matplotlib.figure import Figure

    ok = _ok(records)
    x = np.array([r["parameters"][parameter] for r in ok], float)
    y = np.array([r["rpe_rad"][axis] for r in ok], float) * 1e9
    fig = Figure(figsize=(6, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.scatter(x, y, s=12)
    ax.axhline(requirement_rad * 1e9, color="r", ls="--", label="requirement")
    ax.set_xlabel(parameter)
    ax.set_ylabel(f"RPE {axis} [nrad]")
    ax.set_yscale("log")
    ax.legend()
    return fig
