"""Figures of the LFT study (draw only; see :mod:`mbs_jitter.lft.study` for the data)."""

from __future__ import annotations

import numpy as np

from mbs_jitter.plotting import new_figure

__all__ = ["plot_envelope", "plot_mu"]


def plot_envelope(env: dict, title: str | None = None):
    """Largest singular value per tilt and the envelope over sampled parameters (paper Fig. 4 with a band).

    Parameters
    ----------
    env : dict
        an envelope of :func:`mbs_jitter.lft.study.envelope` (``omega_rad_s``, ``low``, ``high``,
        ``per_tilt``, ``inputs``, ``outputs``).
    title : str or None, optional
        the axes' title; None: the inputs and outputs.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    fig, ax = new_figure()
    f = env["omega_rad_s"] / (2 * np.pi)
    ax.fill_between(f, 20 * np.log10(env["low"]), 20 * np.log10(env["high"]), color="0.8",
                    label="envelope over sampled parameters")
    for k, (t, sv) in enumerate(env["per_tilt"].items()):
        ax.semilogx(f, 20 * np.log10(sv), color=f"C{k}", lw=1.0, label=f"tilt {t:g} deg")
    ax.set_xscale("log")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("largest singular value [dB re 1 rad/(N m)]")
    ax.set_title(title or f"{', '.join(env['inputs'])} -> {', '.join(env['outputs'])}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def plot_mu(mu, title: str | None = None):
    """mu upper and lower bounds over frequency.

    Parameters
    ----------
    mu : MuResult
        a result of :func:`mbs_jitter.lft.robustness.mu_analysis`.
    title : str or None, optional
        the axes' title.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, not saved.
    """
    fig, ax = new_figure()
    f = np.maximum(mu.frequency_hz, 1e-3)
    ax.loglog(f, np.maximum(mu.upper, 1e-12), label="upper bound")
    pos = mu.lower > 0  # the real-eigenvalue search finds no bound at most frequencies of a complex M
    ax.loglog(f[pos], mu.lower[pos], "o", label="lower bound (where one was found)")
    ax.axhline(1.0, color="k", lw=0.8, ls="--")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("mu")
    ax.set_title(title or "structured singular value bounds")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig
