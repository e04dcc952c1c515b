"""The figure files of ``mbs-jitter fsm --plot DIR``, written through :mod:`mbs_io` (atomic).

Layout of ``DIR``::

    fsm_open_loop_bode_nichols.png  the open loops of the mirror's designs (:func:`mbs_jitter.fsm.plots.bode_nichols_figure`)
    fsm_fig17.png                   paper Fig. 17: the corrected lines of sight, when a budget case was run
                                    (:func:`mbs_jitter.fsm.plots.fig17_figure`)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = ["write_report"]


def write_report(plot_dir: str | Path, designs: Sequence[Any], corrections: Sequence[Any], budget: Any) -> tuple[str, ...]:
    """The Bode/Nichols figure of the designs and, with corrections, Fig. 17.

    Parameters
    ----------
    plot_dir : str or Path
        The folder (created when absent).
    designs : sequence of PiDesign
        The mirror's PI designs (:class:`mbs_jitter.fsm.design.PiDesign`).
    corrections : sequence of FsmCorrection
        The corrected lines of sight (:class:`mbs_jitter.fsm.correction.FsmCorrection`), or empty.
    budget : BudgetConfig
        The ``[budget]`` table (window, convention and requirements of Fig. 17).

    Returns
    -------
    tuple of str
        The files written.

    Raises
    ------
    mbs_io.OutputWriteError
        A file that cannot be written (its previous content, if any, is kept).
    """
    from mbs_io import save_figure
    from mbs_jitter.fsm.design import open_loop_frequency_response
    from mbs_jitter.fsm.plots import bode_nichols_figure

    plot_dir = Path(plot_dir)
    out = [save_figure(bode_nichols_figure([open_loop_frequency_response(d) for d in designs]),
                       plot_dir / "fsm_open_loop_bode_nichols.png")]
    if corrections:
        from mbs_jitter.fsm.plots import fig17_figure

        out.append(save_figure(fig17_figure(corrections, window_s=budget.window_s, convention=budget.convention,
                                            ape_requirement_rad=budget.ape_requirement_rad,
                                            rpe_requirement_rad=budget.rpe_requirement_rad),
                               plot_dir / "fsm_fig17.png"))
    return tuple(str(p) for p in out)
