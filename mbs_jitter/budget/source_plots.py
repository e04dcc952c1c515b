"""Figures of the sources' budget: RPE against wheel speed, Campbell diagram, per-source contributions.

Each ``plot_*`` function takes the data objects of :mod:`mbs_jitter.budget.sources` and returns a
matplotlib figure built without pyplot (:func:`mbs_jitter.plotting.new_figure`: no global state,
no window); nothing is shown. :func:`write_report` writes the figures of a ``sources`` result.
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_speed_sweep", "plot_campbell", "plot_contributions", "write_report", "FIGURES"]

_NRAD = 1e9
#: the files of :func:`write_report`: the speed sweep, the Campbell diagram (with wheels), the contributions
FIGURES = ("wheels_speed_sweep.png", "wheels_campbell.png", "sources_contributions.png")


def plot_speed_sweep(sweep, title: str = ""):
    """Line-of-sight RMS RPE and the bound of its maximum against the wheel speed, with the requirement.

    Parameters
    ----------
    sweep : SpeedSweep
        :class:`mbs_jitter.budget.sources.SpeedSweep`.
    title : str, optional
        figure title.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    from mbs_jitter.plotting import new_figure

    fig, ax = new_figure(figsize=(8.0, 4.2))
    sp = np.asarray(sweep.speeds_rpm)
    for i, a in enumerate("xyz"):
        if a not in sweep.los_axes:
            continue
        ax.semilogy(sp, _NRAD * sweep.rpe_rms_rad[:, i], lw=1.2, label=f"RMS RPE {a}")
        ax.semilogy(sp, _NRAD * sweep.rpe_peak_bound_rad[:, i], lw=0.8, ls="--", label=f"bound of max RPE {a}")
    ax.axhline(_NRAD * sweep.requirement_rad, color="k", lw=1.0, label=f"requirement {_NRAD * sweep.requirement_rad:g} nrad")
    for v in np.asarray(sweep.speeds_to_avoid_rpm):
        ax.axvline(v, color="r", alpha=0.25, lw=2.0)
    for v in np.asarray(sweep.speeds_to_watch_rpm):
        ax.axvline(v, color="orange", alpha=0.25, lw=2.0)
    top = max(2.0 * _NRAD * sweep.requirement_rad, 1.5 * _NRAD * float(np.max(sweep.rpe_peak_bound_rad)))
    ax.set_ylim(top=top)
    w = sweep.worst
    ax.annotate(f"worst RMS ({'-'.join(sweep.los_axes)}) {w['speed_rpm']:.0f} rpm\n{w['dominant_line']} at "
                f"{w['dominant_line_hz']:.2f} Hz",
                xy=(w["speed_rpm"], _NRAD * w["rpe_rms_los_rad"]), xytext=(0.45, 0.62), textcoords="axes fraction",
                arrowprops={"arrowstyle": "->", "lw": 0.8}, fontsize=8)
    ax.set_xlabel("wheel speed [rpm] (every wheel)")
    ax.set_ylabel("line-of-sight RPE [nrad]")
    ax.set_xscale("log")
    ax.set_title(title or "Reaction wheels: line-of-sight RPE against wheel speed\nsolid: RMS (weight 1 - sinc^2); dashed: "
                          "bound of the max; red: speeds to avoid; orange: margin below 2",
                 fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    return fig


def plot_campbell(sweep, f_max_hz: float | None = None, title: str = ""):
    """Campbell / waterfall diagram: each line's RPE-weighted line-of-sight amplitude against speed and frequency.

    The loop's lightly damped modes are horizontal lines, the wheels' own modes (rocking whirls)
    curves; where a harmonic ray meets a mode the colour shows the amplification.

    Parameters
    ----------
    sweep : SpeedSweep
        :class:`mbs_jitter.budget.sources.SpeedSweep`.
    f_max_hz : float or None, optional
        top of the frequency axis, Hz (default: the highest line).
    title : str, optional
        figure title.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    from matplotlib.colors import LogNorm

    from mbs_jitter.plotting import new_figure

    fig, ax = new_figure(figsize=(8.0, 5.0))
    sp = np.asarray(sweep.speeds_rpm)
    f = np.asarray(sweep.line_freq_hz)
    a = np.asarray(sweep.line_los_rpe_rad) * _NRAD
    fmax = float(f_max_hz or np.max(f) * 1.02)
    X = np.repeat(sp[:, None], f.shape[1], axis=1)
    pos = a > 0
    lo = max(np.max(a) * 1e-4, np.min(a[pos])) if np.any(pos) else 1e-6
    for m in np.asarray(sweep.modes_hz):
        if m <= fmax:
            ax.axhline(m, color="0.8", lw=0.5, zorder=0)
    for name, fm in sweep.wheel_modes_hz.items():
        ax.plot(sp, fm, lw=1.0, ls="--", label=name)
    sc = ax.scatter(X.ravel(), f.ravel(), c=np.maximum(a.ravel(), lo), s=4, cmap="viridis",
                    norm=LogNorm(vmin=lo, vmax=max(np.max(a), lo * 10)), zorder=2)
    fig.colorbar(sc, ax=ax, label="RPE-weighted line-of-sight amplitude per line [nrad]")
    for v in np.asarray(sweep.speeds_to_avoid_rpm):
        ax.axvline(v, color="r", alpha=0.25, lw=2.0)
    for v in np.asarray(sweep.speeds_to_watch_rpm):
        ax.axvline(v, color="orange", alpha=0.25, lw=2.0)
    ax.set_ylim(0.0, fmax)
    ax.set_xlim(sp.min(), sp.max())
    ax.set_xlabel("wheel speed [rpm]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title(title or "Campbell diagram: wheel harmonics against the loop's modes (grey)\nand the wheels' own "
                          "(dashed)",
                 fontsize=9)
    if sweep.wheel_modes_hz:
        ax.legend(fontsize=7, loc="upper left")
    return fig


def plot_contributions(budget, title: str = ""):
    """Stacked bars of the per-source RPE and APE variances per axis (they add up to the total's).

    Parameters
    ----------
    budget : FrequencySourceBudget
        :class:`mbs_jitter.budget.sources.FrequencySourceBudget`.
    title : str, optional
        figure title.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    from mbs_jitter.plotting import new_figure

    fig, _ = new_figure(figsize=(9.0, 4.0))
    fig.clear()
    axes = fig.subplots(1, 2)
    x = np.arange(3)
    for ax, metric in zip(axes, ("RPE", "APE")):
        bottom = np.zeros(3)
        for c in budget.contributions:
            v = np.array([c.variance_rad2(metric)[a] for a in "xyz"]) * _NRAD ** 2
            ax.bar(x, v, 0.6, bottom=bottom, label=c.name)
            bottom += v
        tot = np.array([budget.total_variance_rad2(metric)[a] for a in "xyz"]) * _NRAD ** 2
        ax.plot(x, tot, "k_", ms=30, mew=1.5, label="total")
        ax.set_xticks(x, ["x", "y", "z"])
        ax.set_ylabel(f"{metric} variance [nrad^2]")
        ax.set_title(f"{metric}: per-source variance (RMS total " + ", ".join(
            f"{a} {np.sqrt(t):.3g}" for a, t in zip("xyz", tot)) + " nrad)", fontsize=8)
        ax.grid(True, axis="y", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(title or "Per-source contributions, frequency domain (RPE weight 1 - sinc^2)", fontsize=9)
    return fig


def write_report(result, out_dir) -> list[str]:
    """Write the figures of a ``sources`` result into ``out_dir`` (:data:`FIGURES`).

    Parameters
    ----------
    result : SourcesResult
        :class:`mbs_jitter.jobs.sources.SourcesResult`.
    out_dir : str or pathlib.Path
        the folder (checked by the caller, e.g. :func:`mbs_io.check_output`).

    Returns
    -------
    list of str
        The files written: the speed sweep and the Campbell diagram when the scenario has wheels,
        the contributions when there is a frequency-domain budget.

    Raises
    ------
    OSError
        A file that cannot be written.
    """
    from pathlib import Path

    from mbs_io import save_figure

    out = Path(out_dir)
    figs = []
    if result.sweep is not None:
        figs += [(FIGURES[0], plot_speed_sweep(result.sweep)), (FIGURES[1], plot_campbell(result.sweep))]
    if result.budget is not None:
        figs.append((FIGURES[2], plot_contributions(result.budget)))
    return [str(save_figure(fig, out / name)) for name, fig in figs]
