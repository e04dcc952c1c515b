"""Figures of the linear model. Compute elsewhere; these functions only draw.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot state, no
window, works headless); save them with ``fig.savefig(path)``.
"""

from __future__ import annotations

import numpy as np

from mbs_jitter.linear import SingularValueResponse

__all__ = ["plot_singular_values", "new_figure"]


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
