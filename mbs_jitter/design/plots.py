"""The co-design's trade-space figure (a matplotlib Figure; nothing shown or saved)."""

from __future__ import annotations

import math
from typing import Sequence

__all__ = ["plot_trade_space"]


def plot_trade_space(points: Sequence, front: Sequence, recommended=None, *, rpe_margin: float = 0.0):
    """Power against the robust RPE margin of every evaluation, coloured by micro-step ratio.

    Designs with the mirror are drawn as triangles, without as circles; the front's points are
    ringed, the recommended design is a star; the asked margin is a dashed line.

    Parameters
    ----------
    points : sequence of FrontPoint
        every ``ok`` evaluation of the search.
    front : sequence of FrontPoint
        the non-dominated feasible ones.
    recommended : CandidateCheck or None, optional
        the recommended design (its screen figures are drawn).
    rpe_margin : float, optional
        the asked RPE margin [-].

    Returns
    -------
    matplotlib.figure.Figure
        the figure.
    """
    from matplotlib import colormaps
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure
    from matplotlib.cm import ScalarMappable

    fig = Figure(figsize=(8, 5.5), layout="constrained")
    ax = fig.subplots()
    mus = sorted({p.mu for p in points}) or [1]
    norm = Normalize(math.log2(min(mus)), max(math.log2(max(mus)), math.log2(min(mus)) + 1))
    cmap = colormaps["viridis"]
    for mirror, marker, label in ((0, "o", "no mirror"), (1, "^", "with the mirror")):
        sel = [p for p in points if p.mirror == mirror]
        if sel:
            ax.scatter([p.rpe_margin for p in sel], [p.power_W for p in sel], c=[math.log2(p.mu) for p in sel],
                       cmap=cmap, norm=norm, marker=marker, s=28, alpha=0.8, label=label)
    if front:
        ax.scatter([p.rpe_margin for p in front], [p.power_W for p in front], facecolors="none", edgecolors="k",
                   s=90, linewidths=1.2, label="front (feasible, non-dominated)")
    if recommended is not None:
        by_trial = {p.trial: p for p in points}
        p = by_trial.get(recommended.trial)
        if p is not None:
            ax.scatter([p.rpe_margin], [p.power_W], marker="*", s=260, c="r", edgecolors="k", label="recommended")
    ax.axvline(rpe_margin, color="r", ls="--", lw=1, label="asked RPE margin")
    ax.set_xscale("symlog", linthresh=1.0)
    ax.set_yscale("log")
    ax.set_xlabel("robust RPE margin (requirement / screen RPE - 1) [-]")
    ax.set_ylabel("drive electrical power, both wings [W]")
    bar = fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax)
    bar.set_label("log2(micro-step ratio mu)")
    ax.legend(fontsize=8, loc="best")
    ax.set_title(f"Co-design of the drive: {len(points)} evaluations, {len(front)} on the front")
    return fig
