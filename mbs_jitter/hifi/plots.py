"""Figures of the high-fidelity model: FRF overlays of the comparison, line-of-sight histories.

Every function takes data and returns a matplotlib Figure (matplotlib imported inside).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_frf_overlay", "plot_line_of_sight"]


def plot_frf_overlay(row, max_channels: int = 4):
    """Magnitude overlay, Exudyn linearisation vs linear model, of the first channels of a comparison row.

    Parameters
    ----------
    row : ComparisonRow
        a row of :func:`mbs_jitter.hifi.compare.compare_at_tilt`.
    max_channels : int, optional
        number of (input, output) channels drawn.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    from matplotlib.figure import Figure

    k = min(max_channels, len(row.frf_channels))
    fig = Figure(figsize=(8, 2.4 * k + 0.6), layout="constrained")
    axs = fig.subplots(k, 1, squeeze=False)[:, 0]
    f = row.frequency_hz
    for i in range(k):
        u, y = row.frf_channels[i]
        ax = axs[i]
        ax.loglog(f, np.abs(row.frf_lft[:, i]), "k-", lw=2.0, label="linear model (LFT at this tilt)")
        ax.loglog(f, np.abs(row.frf_exudyn[:, i]), "C1--", lw=1.2, label="Exudyn linearised")
        ax.set_ylabel(f"|{y} / {u}|")
        ax.grid(True, which="both", alpha=0.3)
    axs[0].set_title(f"tilt {row.tilt_deg:g} deg: max rel. FRF error {row.max_rel_frf_err:.2e}, "
                     f"freq. error {row.max_rel_freq_err:.2e}")
    axs[0].legend(loc="lower left", fontsize=8)
    axs[-1].set_xlabel("frequency [Hz]")
    return fig


def plot_line_of_sight(t_s, series: dict, title: str = ""):
    """Line of sight about x_b and y_b of several runs (name -> (n, 2) array, rad) against time.

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        the time grid, s.
    series : dict[str, ndarray]
        run name -> (n, 2) line of sight about x_b and y_b, rad.
    title : str, optional
        the figure's title.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 5), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for j, axis in enumerate(("x_b", "y_b")):
        for name, los in series.items():
            axs[j].plot(t_s, 1e6 * np.asarray(los)[:, j], lw=0.8, label=name)
        axs[j].set_ylabel(f"LOS about {axis} [urad]")
        axs[j].grid(True, alpha=0.3)
    axs[0].legend(fontsize=8)
    axs[0].set_title(title)
    axs[1].set_xlabel("time [s]")
    return fig
