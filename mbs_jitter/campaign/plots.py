"""Figures of a campaign (take the stored records, return a matplotlib Figure; nothing shown),
and :func:`write_figures`, which decides what a campaign's report shows and writes it."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

__all__ = ["plot_histograms", "plot_rpe_scatter", "scatter_parameter", "write_figures", "FIGURES"]

FIGURES = ("histograms.png", "rpe_scatter.png")


def _ok(records: Sequence[Mapping]) -> list[Mapping]:
    return [r for r in records if r.get("status") == "ok"]


def plot_histograms(records: Sequence[Mapping], requirements: Mapping[str, float], *, bins: int = 20):
    """Histograms of APE and RPE (rad, log scale of the value) per axis with the requirement lines.

    Parameters
    ----------
    records : sequence of mapping
        the stored sample records; only those of status ``ok`` are drawn.
    requirements : mapping of str to float
        the ``ape_rad`` and ``rpe_rad`` requirements [rad].
    bins : int, optional
        number of bins of each histogram.

    Returns
    -------
    matplotlib.figure.Figure
        the 2 x 3 histograms (APE, RPE by axis x, y, z).
    """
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
    """RPE on ``axis`` (nrad) against one parameter, the requirement as a line.

    Parameters
    ----------
    records : sequence of mapping
        the stored sample records; only those of status ``ok`` are drawn.
    parameter : str
        the campaign parameter of the abscissa.
    requirement_rad : float
        the RPE requirement [rad].
    axis : str, optional
        the hub axis (``x``, ``y`` or ``z``) of the RPE.

    Returns
    -------
    matplotlib.figure.Figure
        the scatter plot.
    """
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


def scatter_parameter(statistics) -> str:
    """The parameter the RPE scatter is drawn against: the most influential one (the first of the
    sensitivity ranking), the first by name when there are too few samples to rank.

    Parameters
    ----------
    statistics : CampaignStatistics
        the campaign's statistics (:func:`mbs_jitter.campaign.summary.summarise`).

    Returns
    -------
    str
        the parameter's name; ``""`` when there is no sample to take it from.
    """
    ranked = [s.parameter for s in statistics.sensitivity]
    if ranked:
        return ranked[0]
    return sorted(statistics.worst[0].parameters)[0] if statistics.worst else ""


def write_figures(records: Sequence[Mapping], statistics, out_dir: str | Path, *, dpi: int = 110) -> tuple[str, ...]:
    """Write ``histograms.png`` and ``rpe_scatter.png`` into ``out_dir`` (:func:`mbs_io.save_figure`).

    Nothing is written when no sample is ``ok``.

    Parameters
    ----------
    records : sequence of mapping
        the stored sample records.
    statistics : CampaignStatistics
        the campaign's statistics (requirements, sensitivity ranking, ``n_ok``).
    out_dir : str or Path
        the folder the figures are written into.
    dpi : int, optional
        resolution of the PNG files.

    Returns
    -------
    tuple of str
        the names written.
    """
    from mbs_io import save_figure

    if statistics.n_ok == 0:
        return ()
    req = statistics.requirements
    figs = {"histograms.png": plot_histograms(records, {"ape_rad": req.ape_rad, "rpe_rad": req.rpe_rad}),
            "rpe_scatter.png": plot_rpe_scatter(records, scatter_parameter(statistics), req.rpe_rad)}
    for name, fig in figs.items():
        save_figure(fig, Path(out_dir) / name, dpi=dpi)
    return tuple(sorted(figs))
