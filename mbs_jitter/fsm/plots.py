"""Plots of the mirror loop: open-loop Bode and Nichols with the margins, corrected line of sight, Fig. 17.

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

__all__ = ["bode_nichols_figure", "los_correction_figure", "fig17_figure", "envelope"]


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(**kw)


def bode_nichols_figure(responses: Sequence[OpenLoopFrequencyResponse]) -> "Figure":
    """Open-loop Bode (magnitude, phase) and Nichols charts with the exact-delay margins.

    Parameters
    ----------
    responses : sequence of OpenLoopFrequencyResponse
        one open-loop response per design (see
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
    """Line of sight without and with the mirror loop, one panel per axis (urad against s).

    Parameters
    ----------
    result : FsmLoopResult
        the loop's simulation (:func:`~mbs_jitter.fsm.loop.simulate_fsm_loop`).

    Returns
    -------
    matplotlib.figure.Figure
        one panel per line-of-sight axis, the switch-on time marked.
    """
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


def envelope(t_s: np.ndarray, values: np.ndarray, max_points: int = 20000) -> tuple[np.ndarray, np.ndarray]:
    """Thin a history for plotting without losing its peaks: per block of samples, the sample of
    largest magnitude (its time and value); ``values`` is (n,) or (n, k), blocks shared by the columns
    (each column keeps its own peak).

    Parameters
    ----------
    t_s : ndarray, shape (n,)
        the times.
    values : ndarray, shape (n,) or (n, k)
        the history.
    max_points : int, optional
        the most points kept per column (blocks of ``ceil(n / max_points)`` samples).

    Returns
    -------
    times : ndarray, shape (m, k)
        the time of each block's peak, per column.
    values : ndarray, shape (m, k)
        each block's peak, per column.
    """
    t = np.asarray(t_s, float)
    v = np.asarray(values, float)
    if v.ndim == 1:
        v = v[:, None]
    n = t.size
    block = max(1, int(np.ceil(n / max_points)))
    if block == 1:
        return np.repeat(t[:, None], v.shape[1], axis=1), v
    nb = n // block
    vv = v[: nb * block].reshape(nb, block, v.shape[1])
    idx = np.argmax(np.abs(vv), axis=1)  # (nb, k)
    rows = np.arange(nb)[:, None] * block + idx
    tt = t[rows]  # (nb, k)
    out = np.take_along_axis(vv, idx[:, None, :], axis=1)[:, 0, :]
    return tt, out


def fig17_figure(corrections: Sequence, *, window_s: float, convention: str, ape_requirement_rad: float,
                 rpe_requirement_rad: float, max_points: int = 20000) -> "Figure":
    """Paper Fig. 17: APE and RPE histories of the line of sight about x and y, the nominal case
    (mirror off) and one curve per CCD delay, the mirror switched on part-way, requirement lines.

    Layout (as the paper): APE x, APE y on the top row, RPE x, RPE y below, time on the abscissa,
    the switch-on time marked; histories over the whole record (no settling cut), thinned to
    ``max_points`` per curve keeping each block's peak (:func:`envelope`); the RPE axes span the
    requirement and the histories from the corrected statistics' start (the switch-on transient
    is clipped).

    Parameters
    ----------
    corrections : sequence of FsmCorrection
        :class:`mbs_jitter.fsm.correction.FsmCorrection` per delay (same line of sight).
    window_s : float
        the RPE window (s).
    convention : str
        the RPE window convention.
    ape_requirement_rad, rpe_requirement_rad : float
        requirements, rad (drawn dashed, +-).
    max_points : int, optional
        the most points per curve (:func:`envelope`).

    Returns
    -------
    matplotlib.figure.Figure
        the four panels.
    """
    from mbs_jitter.pointing import metric_histories

    if len(corrections) == 0:
        raise FsmParameterError("fig17_figure: corrections must hold at least one corrected line of sight")
    first = corrections[0].loop
    axes = ("x", "y")

    def hist(t, los):
        return metric_histories(t, los, window_s=window_s, settle_s=0.0, convention=convention, axes=axes)

    curves = [("FSM off (nominal)", hist(first.t_s, first.los_open_rad))]
    for c in corrections:
        ccd = c.design.loop.ccd
        cam = f"{ccd.frame_rate_hz:g} frames/s" if ccd.sampled else "paper low-pass"
        curves.append((f"FSM on, CCD delay {1e3 * ccd.delay_s:g} ms ({cam})", hist(c.loop.t_s, c.loop.los_rad)))
    fig = _figure(figsize=(12, 7.5), layout="constrained")
    axs = fig.subplots(2, 2, sharex=True)
    for label, h in curves:
        ta, va = envelope(h.t_s, h.ape_rad, max_points)
        tr, vr = envelope(h.t_s, h.rpe_rad, max_points)
        for j, a in enumerate(axes):
            (line,) = axs[0, j].plot(ta[:, j], 1e6 * va[:, j], lw=0.7, label=label)
            axs[1, j].plot(tr[:, j], 1e9 * vr[:, j], lw=0.7, color=line.get_color(), label=label)
    on = first.switch_on_s
    settle = float(corrections[0].assumptions.get("statistics_from_s", on))
    for j, a in enumerate(axes):
        axs[0, j].set_title(f"APE about {a}")
        axs[1, j].set_title(f"RPE about {a} ({1e3 * window_s:g} ms, {convention} windows)")
        axs[0, j].set_ylabel(f"APE {a} (urad)")
        axs[1, j].set_ylabel(f"RPE {a} (nrad)")
        for sgn in (1, -1):
            axs[0, j].axhline(sgn * 1e6 * ape_requirement_rad, color="r", ls="--", lw=0.8)
            axs[1, j].axhline(sgn * 1e9 * rpe_requirement_rad, color="r", ls="--", lw=0.8)
        axs[1, j].set_xlabel("time (s)")
        for r in (0, 1):
            axs[r, j].axvline(on, color="k", ls=":", lw=0.8)
            axs[r, j].grid(True, alpha=0.3)
        # the APE requirement is far above the APE: keep the histories readable (the line off scale then);
        # the RPE axis shows the requirement and the histories after the loop's settling (the switch-on
        # transient is clipped)
        lim = max(np.max(np.abs(1e6 * h.ape_rad[:, j])) for _, h in curves)
        if lim > 0:
            axs[0, j].set_ylim(-1.1 * lim, 1.1 * lim)
        late = [np.max(np.abs(h.rpe_rad[h.t_s >= settle, j]), initial=0.0) for _, h in curves]
        rl = 1.3e9 * max(rpe_requirement_rad, *late)
        axs[1, j].set_ylim(-rl, rl)
    axs[1, 0].legend(fontsize=7, loc="upper right")
    fig.suptitle(f"Line of sight with the fast steering mirror switched on at {on:g} s "
                 f"(requirements dashed: APE {1e6 * ape_requirement_rad:g} urad, RPE {1e9 * rpe_requirement_rad:g} nrad)")
    return fig
