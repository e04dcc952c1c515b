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


def plot_rpe_scatter(records: Sequence[Mapping], parameter: str, requirement_rad: float, *, axis: str = "y",
                     switched=None):
    """RPE on ``axis`` (nrad) against one parameter, the requirement as a line.

    With ``switched`` (the campaign's switched re-run), each re-run sample is drawn at its switched
    figure (filled) and at its fast one (hollow), joined by a line; the records hold the switched
    figures already (:func:`mbs_jitter.campaign.rerun.merge_records`).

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
    switched : SwitchedRerun or None, optional
        the switched re-run (:class:`mbs_jitter.campaign.rerun.SwitchedRerun`), marked on the plot.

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
    ax.scatter(x, y, s=12, label=None if switched is None else f"samples ({switched.fidelity} drive; re-run ones "
                                                               f"at their {switched.reference} figure)")
    at = {int(r["index"]): float(r["parameters"][parameter]) for r in ok}
    shown = [] if switched is None else [w for w in switched.samples if w.index in at]
    if shown:
        px = np.array([at[w.index] for w in shown])
        fy = np.array([w.fast_rpe_rad[axis] for w in shown]) * 1e9
        sy = np.array([w.switched_rpe_rad[axis] for w in shown]) * 1e9
        ax.vlines(px, np.minimum(fy, sy), np.maximum(fy, sy), color="k", lw=0.6)
        ax.scatter(px, fy, s=28, facecolors="none", edgecolors="k", label=f"re-run: {switched.fidelity}")
        ax.scatter(px, sy, s=28, color="tab:orange", edgecolors="k", label=f"re-run: {switched.reference}")
        changed = np.array([w.verdict_changed for w in shown])
        if changed.any():
            ax.scatter(px[changed], sy[changed], s=90, facecolors="none", edgecolors="r", label="verdict changed")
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


def write_figures(records: Sequence[Mapping], statistics, out_dir: str | Path, *, dpi: int = 110,
                  switched=None) -> tuple[str, ...]:
    """Write ``histograms.png`` and ``rpe_scatter.png`` into ``out_dir`` (:func:`mbs_io.save_figure`).

    The records are those the statistics use (with the switched re-run's figures in place); the
    scatter marks the re-run samples (:func:`plot_rpe_scatter`) and the histograms' title says how
    many carry a switched figure.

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
    switched : SwitchedRerun or None, optional
        the campaign's switched re-run.

    Returns
    -------
    tuple of str
        the names written.
    """
    from mbs_io import save_figure

    if statistics.n_ok == 0:
        return ()
    req = statistics.requirements
    hist = plot_histograms(records, {"ape_rad": req.ape_rad, "rpe_rad": req.rpe_rad})
    if switched is not None:
        hist.suptitle(f"Campaign: {statistics.n_ok} samples on the {switched.fidelity} drive, {switched.n_rerun} of "
                      f"them at their {switched.reference} re-run's figures")
    figs = {"histograms.png": hist,
            "rpe_scatter.png": plot_rpe_scatter(records, scatter_parameter(statistics), req.rpe_rad,
                                                switched=switched)}
    for name, fig in figs.items():
        save_figure(fig, Path(out_dir) / name, dpi=dpi)
    return tuple(sorted(figs))
