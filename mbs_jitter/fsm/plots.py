"""Plots of the mirror loop: open-loop Bode and Nichols with the margins, corrected line of sight.

Each function takes computed data and returns a matplotlib Figure (matplotlib is imported
here, lazily, only when a plot is asked for; nothing is shown).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from mbs_jitter.fsm.design import OpenLoopFrequencyResponse
from mbs_jitter.fsm.loop import FsmLoopResult
from mbs_jitter.fsm.model import FsmParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

__all__ = ["bode_nichols_figure", "los_correction_figure"]


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(**kw)


def bode_nichols_figure(responses: Sequence[OpenLoopFrequencyResponse]) -> "Figure":
    """Open-loop Bode (magnitude, phase) and Nichols charts with the exact-delay margins.

    Parameters
    ----------
    responses : one open-loop response per design (see
        :func:`~mbs_jitter.fsm.design.open_loop_frequency_response`).

    Returns
    -------
    matplotlib.figure.Figure
        Three axes: |L| in dB and phase in deg against frequency in Hz, and the Nichols chart;
        the gain crossover (phase margin) and phase crossover (gain margin) are marked.
    """
    if len(responses) == 0:
        raise FsmParameterError("bode_nichols_figure: responses must hold at least one open-loop response")
    fig = _figure(figsize=(12, 6), layout="constrained")
    grid = fig.add_gridspec(2, 2)
    ax_mag = fig.add_subplot(grid[0, 0])
    ax_ph = fig.add_subplot(grid[1, 0], sharex=ax_mag)
    ax_n = fig.add_subplot(grid[:, 1])
    for r in responses:
        f_hz = r.omega_rad_s / (2 * np.pi)
        m = r.margins
        label = f"{r.label}: PM {m.pm_deg:.1f} deg, GM {m.gm_db:.1f} dB"
        (line,) = ax_mag.semilogx(f_hz, r.magnitude_db, label=label)
        ax_ph.semilogx(f_hz, r.phase_deg, color=line.get_color())
        ax_n.plot(r.phase_deg, r.magnitude_db, color=line.get_color(), label=label)
        if np.isfinite(m.crossover_rad_s):
            fc = m.crossover_rad_s / (2 * np.pi)
            ph_c = -180.0 + m.pm_deg
            ax_ph.vlines(fc, -180.0, ph_c, color=line.get_color(), linestyles=":")
            ax_ph.plot([fc], [ph_c], "o", color=line.get_color())
            ax_n.plot([ph_c], [0.0], "o", color=line.get_color())
        if np.isfinite(m.phase_crossover_rad_s):
            fp = m.phase_crossover_rad_s / (2 * np.pi)
            ax_mag.vlines(fp, -m.gm_db, 0.0, color=line.get_color(), linestyles=":")
            ax_mag.plot([fp], [-m.gm_db], "s", color=line.get_color())
            ax_n.plot([-180.0], [-m.gm_db], "s", color=line.get_color())
    ax_mag.axhline(0.0, color="k", lw=0.8)
    ax_ph.axhline(-180.0, color="k", lw=0.8)
    ax_mag.set_ylabel("|L| (dB)")
    ax_ph.set_ylim(-720.0, 0.0)
    ax_ph.set_ylabel("phase of L (deg)")
    ax_ph.set_xlabel("frequency (Hz)")
    ax_mag.legend(loc="lower left")
    ax_mag.set_title("Mirror loop, open loop with the exact CCD delay")
    ax_n.axhline(0.0, color="k", lw=0.8)
    ax_n.axvline(-180.0, color="k", lw=0.8)
    ax_n.set_xlim(-540.0, 0.0)
    ax_n.set_ylim(-60.0, 60.0)
    ax_n.set_xlabel("phase of L (deg)")
    ax_n.set_ylabel("|L| (dB)")
    ax_n.set_title("Nichols (o: gain crossover, s: phase crossover)")
    ax_n.legend(loc="upper left")
    for ax in (ax_mag, ax_ph, ax_n):
        ax.grid(True, which="both", alpha=0.3)
    return fig


def los_correction_figure(result: FsmLoopResult) -> "Figure":
    """Line of sight without and with the mirror loop, one panel per axis (urad against s)."""
    k = len(result.axes)
    fig = _figure(figsize=(10, 2.8 * k), layout="constrained")
    axes = fig.subplots(k, 1, sharex=True, squeeze=False)[:, 0]
    for j, ax in enumerate(axes):
        ax.plot(result.t_s, 1e6 * result.los_open_rad[:, j], lw=0.8, label="without mirror")
        ax.plot(result.t_s, 1e6 * result.los_rad[:, j], lw=0.8, label="with mirror")
        ax.axvline(result.switch_on_s, color="k", ls=":", lw=0.8)
        ax.set_ylabel(f"LOS {result.axes[j]} (urad)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right")
    axes[0].set_title(f"Mirror loop switched on at {result.switch_on_s:g} s, CCD delay {result.delay_steps} steps")
    axes[-1].set_xlabel("time (s)")
    return fig
