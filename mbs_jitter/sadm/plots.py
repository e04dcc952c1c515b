"""Figures of the SADM rigid-load study (paper Fig. 8, 9, 10): data in, matplotlib Figure out.

matplotlib is imported inside each function (never at module import) and
nothing is shown or saved here: the caller saves the returned figure.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from mbs_jitter.sadm.simulate import SadmRun
from mbs_jitter.sadm.spectra import Spectrum

__all__ = ["plot_spectra", "plot_torque_histories", "plot_position_rate"]


def _figure(nrows: int, ncols: int = 1, height: float = 2.2):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, max(3.0, height * nrows)), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def plot_spectra(spectra: Mapping[int, Spectrum], drive_train_mode_hz: float | None = None, f_max_hz: float = 60.0):
    """Output torque amplitude spectra, one panel per micro-step ratio (paper Fig. 8).

    Parameters
    ----------
    spectra : mapping[int, Spectrum]
        mu -> amplitude spectrum [N m].
    drive_train_mode_hz : float or None, optional
        marks the drive-train mode when given [Hz].
    f_max_hz : float, optional
        upper frequency of the plots [Hz].

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    mus = sorted(spectra)
    fig, axes = _figure(len(mus), height=1.5)
    for ax, mu in zip(axes[:, 0], mus):
        s = spectra[mu]
        ax.plot(s.f_hz, s.amp, lw=0.8)
        if drive_train_mode_hz is not None:
            ax.axvline(drive_train_mode_hz, color="0.6", ls=":", lw=0.8)
        ax.set_xlim(0.0, f_max_hz)
        ax.set_ylabel("N m")
        ax.set_title("full step" if mu == 1 else f"1/{mu} micro-step", fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("frequency [Hz]")
    fig.suptitle("SADM output torque amplitude spectra, rigid load")
    return fig


def plot_torque_histories(runs: Mapping[str, SadmRun], t_window_s: tuple[float, float] | None = None, wing: int = 0):
    """Electromagnetic, detent and motor torque histories (paper Fig. 9), one column per run.

    Parameters
    ----------
    runs : mapping[str, SadmRun]
        label -> rigid-load run (e.g. ``{"full step": ..., "1/64": ...}``).
    t_window_s : tuple[float, float] or None, optional
        (start, end) time range shown [s] (default: the whole run).
    wing : int, optional
        the index of the drive whose torques are drawn.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    labels = list(runs)
    fig, axes = _figure(3, len(labels))
    for j, label in enumerate(labels):
        r = runs[label]
        t = r.time_s
        keep = np.ones(t.size, bool) if t_window_s is None else (t >= t_window_s[0]) & (t <= t_window_s[1])
        tem = r.signal("torque_em_N_m", wing)[keep]
        tdet = r.signal("torque_detent_N_m", wing)[keep]
        for i, (y, name) in enumerate(((tem, "electromagnetic"), (tdet, "detent"), (tem + tdet, "motor (em + detent)"))):
            ax = axes[i, j]
            ax.plot(t[keep], y, lw=0.7)
            ax.set_title(f"{label}: {name}", fontsize=9, loc="left")
            ax.set_ylabel("N m")
            ax.grid(alpha=0.3)
        axes[-1, j].set_xlabel("time [s]")
    fig.suptitle("SADM motor torques, rigid load")
    return fig


def plot_position_rate(runs: Mapping[str, SadmRun], t_window_s: tuple[float, float] | None = None, wing: int = 0):
    """Array (gearbox output) position and rate against time (paper Fig. 10), all runs overlaid.

    Parameters
    ----------
    runs : mapping[str, SadmRun]
        label -> run.
    t_window_s : tuple[float, float] or None, optional
        (start, end) time range shown [s] (default: the whole run).
    wing : int, optional
        the index of the drive whose array is drawn.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    fig, axes = _figure(2)
    for label, r in runs.items():
        t = r.time_s
        keep = np.ones(t.size, bool) if t_window_s is None else (t >= t_window_s[0]) & (t <= t_window_s[1])
        axes[0, 0].plot(t[keep], np.degrees(r.signal("output_angle_rad", wing)[keep]), lw=0.8, label=label)
        axes[1, 0].plot(t[keep], np.degrees(r.signal("output_rate_rad_s", wing)[keep]), lw=0.8, label=label)
    axes[0, 0].set_ylabel("array angle [deg]")
    axes[1, 0].set_ylabel("array rate [deg/s]")
    axes[1, 0].set_xlabel("time [s]")
    for ax in axes[:, 0]:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("SADM step response, rigid load")
    return fig
