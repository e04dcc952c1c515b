"""The report folder of a high-fidelity study: table, FRF overlays, line-of-sight figures, the run's netCDF.

Every file is written through :mod:`mbs_io` (atomic, the user's umask); matplotlib is imported by
:mod:`mbs_jitter.hifi.plots` inside its functions.
"""

from __future__ import annotations

from pathlib import Path

from mbs_io import save_figure, write_text

__all__ = ["report_text", "write_report"]

_DPI = 110


def report_text(study) -> str:
    """The Markdown report of a :class:`~mbs_jitter.hifi.study.HifiStudy`: comparison, pointing, assumptions.

    Parameters
    ----------
    study : HifiStudy
        the study reported.

    Returns
    -------
    str
        the report's Markdown text.
    """
    lines = ["# High-fidelity model: comparison and nonlinear run", "",
             f"Flexible bodies: **{study.bodies} path** ({study.bodies_detail}).", "",
             "| tilt [deg] | f1 Exudyn [Hz] | f1 linear [Hz] | max rel. freq. error (first 10) | max rel. FRF error | "
             "attitude FRF error off resonance | excluded points |",
             "|---|---|---|---|---|---|---|"]
    for r in study.comparison:
        lines.append(f"| {r.tilt_deg:g} | {r.freq_hz_exudyn[0]:.6f} | {r.freq_hz_lft[0]:.6f} | "
                     f"{r.max_rel_freq_err:.2e} | {r.max_rel_frf_err:.2e} | "
                     f"{r.max_rel_frf_err_attitude_off_resonance:.2e} | {r.excluded_points} |")
    if study.run is not None:
        lines += ["", "| line of sight | APE max x, y [rad] | RPE max x, y [rad] |", "|---|---|---|"]
        for p in (study.hifi, study.budget, study.linear, study.fsm):
            lines.append(f"| {p.label} | {p.ape_max_rad['x']:.3e}, {p.ape_max_rad['y']:.3e} | "
                         f"{p.rpe_max_rad['x']:.3e}, {p.rpe_max_rad['y']:.3e} |")
        lines += ["", f"real-time factor {study.run.real_time_factor:.2f} on the wall clock (wall {study.run.wall_s:.2f} s, "
                  f"of which the pre-step exchange with the SADM kernel {study.run.wall_prestep_s:.2f} s), "
                  f"{study.run.real_time_factor_cpu:.2f} on the process's CPU time ({study.run.cpu_s:.2f} s)"]
    lines += ["", "## Assumptions", ""] + [f"- {a}" for a in study.assumptions]
    return "\n".join(lines) + "\n"


def write_report(study, out_dir: str | Path) -> tuple[str, ...]:
    """Write the report folder of ``study`` into ``out_dir`` (created if needed).

    Parameters
    ----------
    study : HifiStudy
        the study reported.
    out_dir : str or Path
        the report folder.

    Returns
    -------
    tuple of str
        The paths written, in order: one ``hifi_frf_tilt<T>.png`` per tilt, then (with a run)
        ``hifi_run.nc``, ``hifi_line_of_sight.png``, ``hifi_line_of_sight_fsm.png``, and ``hifi_report.md``.
    """
    from mbs_jitter.hifi.io import save_dataset
    from mbs_jitter.hifi.plots import plot_frf_overlay, plot_line_of_sight

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for r in study.comparison:
        written.append(save_figure(plot_frf_overlay(r), out / f"hifi_frf_tilt{r.tilt_deg:g}.png", dpi=_DPI))
    if study.run is not None:
        written.append(save_dataset(study.run.dataset, out / "hifi_run.nc"))
        t, los = study.run.line_of_sight()
        t_f, los_f, lin = study.fsm_los
        written.append(save_figure(plot_line_of_sight(t, {"Exudyn": los, "linear, replayed SADM torques": lin},
                                                      "hub line of sight"), out / "hifi_line_of_sight.png", dpi=_DPI))
        written.append(save_figure(plot_line_of_sight(t_f, {"with mirror loop": los_f}, "line of sight, mirror loop on"),
                                   out / "hifi_line_of_sight_fsm.png", dpi=_DPI))
    written.append(write_text(out / "hifi_report.md", report_text(study)))
    return tuple(str(p) for p in written)
