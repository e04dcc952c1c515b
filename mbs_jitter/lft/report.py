"""The figure files of ``mbs-jitter lft --plot FILE --mu-plot FILE``, written through :mod:`mbs_io` (atomic).

``--plot``: the largest singular value of hub torque -> attitude per tilt and its envelope over
the uncertain parameters (:func:`mbs_jitter.lft.plots.plot_envelope`); ``--mu-plot``: the mu
bounds of the PD attitude loop over frequency (:func:`mbs_jitter.lft.plots.plot_mu`). Both are
drawn from the job's result (:class:`mbs_jitter.jobs.lft.LftReport`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["write_report"]


def write_report(report: Any, *, plot: str | Path | None = None, mu_plot: str | Path | None = None,
                 mu_modes: int) -> list[str]:
    """Draw and write the LFT's figures that are asked for.

    Parameters
    ----------
    report : LftReport
        The job's :class:`~mbs_jitter.jobs.lft.LftReport` (its ``envelope`` computed when ``plot``
        is given).
    plot : str, Path or None
        PNG file of the singular-value envelope over tilt and uncertainty, or None.
    mu_plot : str, Path or None
        PNG file of the mu bounds over frequency, or None.
    mu_modes : int
        Modes per appendage of the mu analysis (in the title of the mu figure).

    Returns
    -------
    list of str
        The files written: ``plot`` then ``mu_plot``, those given.

    Raises
    ------
    mbs_io.OutputWriteError
        A file that cannot be written (its previous content, if any, is kept).
    """
    from mbs_io import save_figure
    from mbs_jitter.lft.plots import plot_envelope, plot_mu

    written = []
    if plot is not None:
        written.append(save_figure(plot_envelope(report.envelope, title=f"{report.name}: hub torque -> attitude over "
                                                 "tilt and uncertainty"), plot))
    if mu_plot is not None:
        written.append(save_figure(plot_mu(report.study.mu, title=f"{report.name}: mu of the PD attitude loop "
                                           f"({mu_modes} modes per appendage)"), mu_plot))
    return [str(p) for p in written]
