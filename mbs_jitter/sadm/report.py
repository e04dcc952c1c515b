"""The files of ``mbs-jitter sadm --plot DIR``: paper Fig. 8-10 as PNG, written through :mod:`mbs_io` (atomic).

Layout of ``DIR``::

    sadm_spectra.png        output torque spectra, one panel per micro-step ratio (Fig. 8)
    sadm_torques.png        torque histories at full step and 1/64 micro-step (Fig. 9)
    sadm_position_rate.png  output position and rate of the same runs (Fig. 10)

The figures are drawn by :mod:`mbs_jitter.sadm.plots` from the job's figure data
(:class:`mbs_jitter.jobs.sadm.SadmFigureData`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["FIGURES", "write_report"]

#: the figures' file names, in the order they are written
FIGURES = ("sadm_spectra.png", "sadm_torques.png", "sadm_position_rate.png")


def write_report(figure_data: Any, out_dir: str | Path) -> list[str]:
    """Draw Fig. 8-10 from the job's figure data and write them into ``out_dir`` (created when absent).

    Parameters
    ----------
    figure_data : SadmFigureData
        The job's :class:`~mbs_jitter.jobs.sadm.SadmFigureData` (spectra by micro-step ratio, the
        drive-train mode, the two short runs and their time window).
    out_dir : str or Path
        The folder.

    Returns
    -------
    list of str
        The files written, in the order of :data:`FIGURES`.

    Raises
    ------
    mbs_io.OutputWriteError
        A file that cannot be written (its previous content, if any, is kept).
    """
    from mbs_io import save_figure
    from mbs_jitter.sadm.plots import plot_position_rate, plot_spectra, plot_torque_histories

    out = Path(out_dir)
    figs = (plot_spectra(figure_data.spectra, figure_data.drive_train_mode_hz),
            plot_torque_histories(figure_data.runs, figure_data.window_s),
            plot_position_rate(figure_data.runs, figure_data.window_s))
    return [str(save_figure(fig, out / name)) for name, fig in zip(FIGURES, figs)]
