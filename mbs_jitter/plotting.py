"""Figures of the linear model. Compute elsewhere; these functions only draw.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot state, no
window, works headless); :func:`write_singular_values` writes the one the ``model`` command draws
(through :func:`mbs_io.save_figure`, atomic).
"""

from __future__ import annotations

import numpy as np

from pathlib import Path

from mbs_jitter.linear import SingularValueResponse

__all__ = ["plot_singular_values", "new_figure", "write_singular_values"]


def new_figure(figsize=(8.0, 5.0)):
    """A new matplotlib Figure with one Axes, without pyplot."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    return fig, fig.subplots()


def plot_singular_values(resp: SingularValueResponse, title: str | None = None):
    """Singular values (dB) of a channel over frequency, one colour per label (paper Fig. 4).

    Returns the matplotlib Figure.
    """
    fig, ax = new_figure()
    for k, (label, sv) in enumerate(resp.singular_values.items()):
        for j in range(sv.shape[1]):
            ax.semilogx(resp.frequency_hz, 20 * np.log10(np.maximum(sv[:, j], 1e-300)), color=f"C{k}",
                        lw=1.2, label=label if j == 0 else None)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"singular values [dB re 1 {resp.units}]")
    ax.set_title(title or f"{', '.join(resp.inputs)} -> {', '.join(resp.outputs)}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def write_singular_values(resp: SingularValueResponse, path: str | Path, *, title: str | None = None) -> Path:
    """Draw the singular values (:func:`plot_singular_values`) and write them as PNG to ``path``.

    Parameters
    ----------
    resp : the singular values over frequency (e.g. hub torque -> attitude per tilt, paper Fig. 4).
    path : the PNG file (written atomically, :func:`mbs_io.save_figure`).
    title : the figure's title (default: the channel).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    mbs_io.OutputWriteError
        The file cannot be written (its previous content, if any, is kept).
    """
    from mbs_io import save_figure

    return save_figure(plot_singular_values(resp, title=title), path)
