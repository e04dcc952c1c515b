"""The report folder of ``mbs-jitter budget --out OUT`` and ``make demo``: table, figures, results files, summary.

Layout of ``OUT``::

    budget.json          the command's output (cases, requirements, window, assumptions, wall time)
    budget_table.md/.csv the table of the sweep (APE and RPE maxima per axis, met or not)
    figure13.png         paper Fig. 13 (APE and RPE against the micro-step ratio) at the main reduction
    figure13_nred<N>.png the same at the sweep's other reductions
    figure13_paper.png   Fig. 13 in the paper's layout: APE and RPE per axis against mu, one curve per N_red
    conventions_*.png    the RPE of one case (main reduction, mu nearest 4) under each window convention
    torque_to_los.png    SADM torque -> line of sight, with the SADM harmonics
    case_histories_*.png histories of one case (main reduction, mu nearest 4)
    fsm_fig17.png        paper Fig. 17 style (when the mirror case was run)
    cases/*.nc           one results file per case (written by the sweep as each case finishes)
    summary.md           one page: which requirements are met, on which assumptions

Everything here takes the job's result, :class:`mbs_jitter.jobs.budget.BudgetResult` (its
``cases`` are :class:`mbs_jitter.budget.closed_loop.CaseSummary`); every file is written
through :mod:`mbs_io` (atomic).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mbs_io import save_figure, write_json, write_text
from mbs_jitter.budget.closed_loop import CaseSummary
from mbs_jitter.config.budget import REFERENCE_N_RED

__all__ = ["table_lines", "convention_table_lines", "write_table", "findings", "summary_markdown", "write_report"]

#: the paper's case that misses the RPE at a finer reduction (section 4.3: 37.42 nrad on y)
PAPER_MIRROR_CASE = (64, 160.0)
#: dpi of the report's figures
DPI = 110


def _fmt(v: float) -> str:
    return f"{v:.3g}"


def _convention(cases: Sequence[CaseSummary]) -> str:
    conv = sorted({c.convention for c in cases})
    return conv[0] if len(conv) == 1 else "/".join(conv)


def table_lines(cases: Sequence[CaseSummary]) -> list[str]:
    """Markdown table of the cases (nrad for the RPE, urad for the APE); the RPE columns name the
    window convention that decides ``RPE met``.

    Parameters
    ----------
    cases : sequence of CaseSummary
        the cases' rows.

    Returns
    -------
    list of str
        the table's lines (reductions falling, then micro-step ratios rising).
    """
    cv = _convention(cases)
    out = ["| N_red | mu | APE x [urad] | APE y [urad] | APE z [urad] "
           + " ".join(f"| RPE {a} [nrad, {cv}]" for a in "xyz") + f" | APE met | RPE met ({cv}) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for c in sorted(cases, key=lambda c: (-c.n_red, c.mu)):
        a, p = c.ape_max_rad, c.rpe_max_rad
        out.append(f"| {c.n_red:g} | {c.mu} | " + " | ".join(_fmt(1e6 * a[k]) for k in "xyz") + " | "
                   + " | ".join(_fmt(1e9 * p[k]) for k in "xyz")
                   + f" | {'yes' if c.ape_ok else 'NO'} | {'yes' if c.rpe_ok else 'NO'} |")
    return out


def convention_table_lines(cases: Sequence[CaseSummary], los_axes: tuple[str, ...] = ("x", "y")) -> list[str]:
    """Markdown table of the RPE maximum [nrad] per window convention on the line-of-sight axes.

    Parameters
    ----------
    cases : sequence of CaseSummary
        the cases' rows (those without figures per convention are left out).
    los_axes : tuple[str, ...], optional
        the line-of-sight axes.

    Returns
    -------
    list of str
        the table's lines; ``decides`` is the budget's convention, ``largest`` the
        convention with the largest RPE (``all`` bounds the others from above).
    """
    from mbs_jitter.pointing import CONVENTIONS

    rows = [c for c in cases if c.rpe_max_rad_by_convention is not None]
    out = ["| N_red | mu | " + " | ".join(f"{cv} {a}" for cv in CONVENTIONS for a in los_axes)
           + " | decides | largest |", "|" + "---|" * (2 + len(CONVENTIONS) * len(los_axes) + 2)]
    for c in sorted(rows, key=lambda c: (-c.n_red, c.mu)):
        b = c.rpe_max_rad_by_convention
        out.append(f"| {c.n_red:g} | {c.mu} | " + " | ".join(_fmt(1e9 * b[cv][a]) for cv in CONVENTIONS for a in los_axes)
                   + f" | {c.convention} | {b.decides(los_axes)} |")
    return out


def write_table(cases: Sequence[CaseSummary], out: Path) -> None:
    """``budget_table.md`` and ``budget_table.csv`` in the folder ``out``.

    Parameters
    ----------
    cases : sequence of CaseSummary
        the cases' rows.
    out : pathlib.Path
        the report folder.
    """
    write_text(Path(out) / "budget_table.md", "\n".join(table_lines(cases)) + "\n")
    from mbs_jitter.pointing import CONVENTIONS

    lines = ["n_red,mu," + ",".join(f"ape_max_{k}_rad" for k in "xyz") + ","
             + ",".join(f"rpe_max_{k}_rad" for k in "xyz") + ",ape_ok,rpe_ok,convention,"
             + ",".join(f"rpe_max_{cv}_{k}_rad" for cv in CONVENTIONS for k in "xyz")]
    for c in cases:
        b = c.rpe_max_rad_by_convention
        lines.append(f"{c.n_red:g},{c.mu}," + ",".join(repr(c.ape_max_rad[k]) for k in "xyz") + ","
                     + ",".join(repr(c.rpe_max_rad[k]) for k in "xyz") + f",{c.ape_ok},{c.rpe_ok},{c.convention},"
                     + ",".join("" if b is None else repr(b[cv][k]) for cv in CONVENTIONS for k in "xyz"))
    write_text(Path(out) / "budget_table.csv", "\n".join(lines) + "\n")


#: where a finding that is not reproduced is explained: the calibration record and its keys
CALIBRATION_RECORD = "mbs_jitter/data/calibration/paper.json"
WHY_NOT_N160 = f"why: {CALIBRATION_RECORD}, why_not.rpe_y_n160_mu64 and probes"
WHY_NOT_MIRROR = f"why: {CALIBRATION_RECORD}, mirror_why_not"


def findings(cases: Sequence[CaseSummary]) -> list[tuple[str, bool | None, str]]:
    """The paper's findings checked on the cases; only those whose cases ran.

    Parameters
    ----------
    cases : sequence of CaseSummary
        the cases' rows.

    Returns
    -------
    list of tuple[str, bool or None, str]
        ``(statement, reproduced, detail)`` per finding.
    """
    out: list[tuple[str, bool | None, str]] = []
    n0 = REFERENCE_N_RED
    ref = sorted([c for c in cases if abs(c.n_red - n0) < 1e-9], key=lambda c: c.mu)
    by_mu = {c.mu: c for c in ref}
    if ref:
        out.append((f"APE met by every stepping mode (N_red = {n0:g})", all(c.ape_ok for c in ref),
                    ", ".join(f"mu={c.mu}: {'met' if c.ape_ok else 'not met'}" for c in ref)))
        fails = [m for m in (1, 2) if m in by_mu]
        meets = [m for m in by_mu if m >= 4]
        if fails or meets:
            ok = all(not by_mu[m].rpe_ok for m in fails) and all(by_mu[m].rpe_ok for m in meets)
            out.append(("RPE not met at full step and 1/2, met from 1/4 on", ok,
                        ", ".join(f"mu={m}: {1e9 * by_mu[m].rpe_max_rad.max(('x', 'y')):.3g} nrad"
                                  for m in sorted(by_mu))))
        worst = [max("xy", key=lambda a: c.rpe_max_rad[a]) for c in ref]
        out.append(("y is the worst axis", all(w == "y" for w in worst), f"worst axis per case: {worst}"))
        if len(ref) > 1:
            y = [c.rpe_max_rad.y for c in ref]
            out.append(("RPE falls as mu grows", bool(np.all(np.diff(y) < 0)),
                        "RPE y: " + ", ".join(f"{1e9 * v:.3g}" for v in y) + " nrad"))
    mu_m, n_m = PAPER_MIRROR_CASE
    mirror = [c for c in cases if abs(c.n_red - n_m) < 1e-9 and c.mu == mu_m]
    if mirror:
        detail = f"RPE y = {1e9 * mirror[0].rpe_max_rad.y:.3g} nrad"
        out.append((f"N_red = {n_m:g}, mu = {mu_m} does not meet the RPE (paper: 37.42 nrad on y)",
                    not mirror[0].rpe_ok, detail if not mirror[0].rpe_ok else f"{detail}; {WHY_NOT_N160}"))
    return out


#: the paper's mirror finding (section 4.3, Fig. 17): CCD delay [ms] -> RPE met with the mirror on
PAPER_MIRROR_RPE_OK = {1.0: True, 10.0: True, 20.0: False}


def mirror_findings(designs: Sequence[Mapping[str, Any]]) -> list[tuple[str, bool | None, str]]:
    """The paper's mirror finding, and whether the mirror made the RPE worse, on the mirror designs.

    Parameters
    ----------
    designs : sequence of dict
        the mirror case's design rows (``BudgetResult.fsm.designs``: ``delay_ms``,
        ``rpe_ok``, ``rpe_max_rad`` and ``rpe_open_max_rad`` per axis, the camera's model and rate).

    Returns
    -------
    list of tuple[str, bool or None, str]
        ``(statement, reproduced, detail)``: the paper's pattern (met at 1 and 10 ms, not at 20 ms)
        when those delays ran; then, per delay, a line when the corrected RPE exceeds the uncorrected one
        (the mirror adds jitter: e.g. a command held over a frame longer than a fraction of the window).
    """
    out: list[tuple[str, bool | None, str]] = []
    by_delay = {round(float(r["delay_ms"]), 9): r for r in designs}
    if all(d in by_delay for d in PAPER_MIRROR_RPE_OK):
        ok = all(bool(by_delay[d]["rpe_ok"]) == want for d, want in PAPER_MIRROR_RPE_OK.items())
        detail = ", ".join(f"{d:g} ms: {'met' if by_delay[d]['rpe_ok'] else 'not met'}" for d in PAPER_MIRROR_RPE_OK)
        out.append(("the mirror meets the RPE at 1 and 10 ms CCD delay, not at 20 ms", ok,
                    detail if ok else f"{detail}; {WHY_NOT_MIRROR}"))
    for r in designs:
        after = max(r["rpe_max_rad"][a] for a in ("x", "y"))
        before = max(r["rpe_open_max_rad"][a] for a in ("x", "y")) if r.get("rpe_open_max_rad") else None
        if before is not None and after > before:
            out.append((f"the mirror raises the RPE at {r['delay_ms']:g} ms CCD delay", False,
                        f"{1e9 * before:.3g} -> {1e9 * after:.3g} nrad with the {r['camera_model']} camera at "
                        f"{r['frame_rate_hz']:g} frames/s"))
    return out


def summary_markdown(result: Any, *, notes: Sequence[str] = (), level: int = 1) -> str:
    """The one-page summary (Markdown) of a budget result.

    Parameters
    ----------
    result : BudgetResult
        the job's :class:`~mbs_jitter.jobs.budget.BudgetResult`.
    notes : sequence of str, optional
        lines of the summary's notes.
    level : int, optional
        heading level of its title (2 inside the demo's summary; its sections one deeper).

    Returns
    -------
    str
        the Markdown text.
    """
    h1 = "#" * level
    h2 = "#" * (level + 1)
    req = result.requirements
    L = [f"{h1} Jitter budget: {result.scenario}", ""]
    L.append(f"Requirements: APE <= {req.ape_rad * 1e6:g} urad, RPE <= {req.rpe_rad * 1e9:g} nrad "
             f"over {result.window_s * 1e3:g} ms, on the line of sight (hub x_b, y_b; z_b reported). "
             f"{result.duration_s:g} s simulated per case, statistics after {result.settle_s:g} s. "
             f"Wall time {result.wall_s:.0f} s.")
    L += ["", f"{h2} Cases", "",
          f"RPE met is decided on the {result.convention!r} window convention "
          + (f"(every {result.window_s * 1e3:g} ms window placement and every instant in it, the strict reading "
             "of the requirement)."
             if result.convention == "all" else "."), ""] + table_lines(result.cases)
    conv_lines = convention_table_lines(result.cases, tuple(req.axes))
    if len(conv_lines) > 2:
        L += ["", f"{h2} RPE [nrad] by window convention", "",
              "'all' bounds the others from above; 'centred' cancels a linear trend within the window.", ""]
        L += conv_lines
    if result.missing:
        L += ["", f"Not run (interrupted or failed): {', '.join(result.missing)}"]
    L += ["", f"{h2} The paper's findings", ""]
    for text, ok, detail in findings(result.cases):
        L.append(f"- {'reproduced' if ok else 'NOT reproduced'}: {text} ({detail})")
    fsm = result.fsm
    if fsm is not None and fsm.designs:
        L += ["", f"{h2} Fast steering mirror (N_red = {fsm.n_red:g}, mu = {fsm.mu}, on at {fsm.switch_on_s:g} s)", "",
              "| delay [ms] | kp [V/rad] | ki [V/(rad s)] | PM [deg] | GM [dB] | RPE x [nrad] | RPE y [nrad] "
              "| APE x [urad] | APE y [urad] | RPE met |",
              "|---|---|---|---|---|---|---|---|---|---|"]
        for r in fsm.designs:
            L.append(f"| {r['delay_ms']:g} | {r['kp']:.4g} | {r['ki']:.4g} | {r['pm_deg']:.1f} | {r['gm_db']:.1f} | "
                     f"{1e9 * r['rpe_max_rad']['x']:.3g} | {1e9 * r['rpe_max_rad']['y']:.3g} | "
                     f"{1e6 * r['ape_max_rad']['x']:.3g} | {1e6 * r['ape_max_rad']['y']:.3g} | "
                     f"{'yes' if r['rpe_ok'] else 'NO'} |")
        L.append("")
        for text, ok, detail in mirror_findings(fsm.designs):
            L.append(f"- {'reproduced' if ok else 'NOT reproduced'}: {text} ({detail})" if text.startswith("the mirror meets")
                     else f"- warning: {text} ({detail})")
    if result.frequency_check is not None:
        L += ["", f"{h2} Frequency domain against time domain", "",
              *[f"- {k}: {v}" for k, v in result.frequency_check.to_dict().items()]]
    L += ["", f"{h2} Assumptions the results rest on", ""]
    for k, v in result.assumptions.items():
        L.append(f"- {k}: {'; '.join(v) if k == 'spacecraft' else v}")
    if notes:
        L += ["", f"{h2} Notes", "", *[f"- {n}" for n in notes]]
    L += ["", "Files: budget.json, budget_table.md/.csv, figure13.png, figure13_paper.png, conventions_*.png, "
          "torque_to_los.png, case_histories_*.png, cases/*.nc"
          + (", fsm_fig17.png" if fsm is not None else "")]
    return "\n".join(L) + "\n"


def write_report(result: Any, out_dir: str | Path, *, torque_to_los: tuple[np.ndarray, Mapping[str, np.ndarray]],
                 harmonics: Mapping[str, np.ndarray], notes: Sequence[str] = ()) -> list[Path]:
    """Write the report folder of a budget result (the cases' results files are already there).

    Parameters
    ----------
    result : BudgetResult
        the job's :class:`~mbs_jitter.jobs.budget.BudgetResult`.
    out_dir : str or pathlib.Path
        the folder.
    torque_to_los : tuple[ndarray, Mapping[str, ndarray]]
        ``(freq_hz, {axis: |LOS / torque| [rad/(N m)]})`` of the closed loop.
    harmonics : Mapping[str, ndarray]
        label -> SADM line frequencies [Hz] drawn on the torque response.
    notes : sequence of str, optional
        lines of the summary's notes.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    from mbs_io import netcdf_engine
    from mbs_jitter.budget import plots

    out = Path(out_dir)
    req = result.requirements
    cases = result.cases
    main = result.reference_n_red
    files: list[Path] = []
    write_table(cases, out)
    files += [out / "budget_table.md", out / "budget_table.csv"]
    for n in sorted({c.n_red for c in cases}):
        sel = [c for c in cases if c.n_red == n]
        if len(sel) > 1:
            name = "figure13.png" if abs(n - main) < 1e-9 else f"figure13_nred{n:g}.png"
            files.append(save_figure(plots.figure13(sel, req.ape_rad, req.rpe_rad, n), out / name, dpi=DPI))
    if cases:
        files.append(save_figure(plots.figure13_paper(cases, req.ape_rad, req.rpe_rad, result.convention),
                                 out / "figure13_paper.png", dpi=DPI))
    by_conv = sorted((c for c in cases if c.rpe_max_rad_by_convention is not None),
                     key=lambda c: (abs(c.n_red - main) > 1e-9, abs(c.mu - 4)))
    if by_conv:
        c = by_conv[0]
        files.append(save_figure(plots.conventions_bar_figure(c, req.rpe_rad),
                                 out / f"conventions_nred{c.n_red:g}_mu{c.mu}.png", dpi=DPI))
    with_file = sorted((c for c in cases if c.file), key=lambda c: (abs(c.n_red - main) > 1e-9, abs(c.mu - 4)))
    if with_file:
        import xarray as xr

        c = with_file[0]
        with xr.open_dataset(c.file, engine=netcdf_engine()) as ds:
            joints = [v[len("theta_"):] for v in ds.data_vars if v.startswith("theta_")]
            files.append(save_figure(plots.case_histories_figure(ds.load(), joints),
                                     out / f"case_histories_nred{c.n_red:g}_mu{c.mu}.png", dpi=DPI))
    freq_hz, mag = torque_to_los
    files.append(save_figure(plots.torque_to_los_figure(freq_hz, mag, harmonics), out / "torque_to_los.png", dpi=DPI))
    fsm = result.fsm
    if fsm is not None and fsm.corrections:
        from mbs_jitter.fsm.plots import fig17_figure  # the paper's Fig. 17 layout, as the fsm command draws it

        files.append(save_figure(fig17_figure(fsm.corrections, window_s=result.window_s, convention=result.convention,
                                              ape_requirement_rad=req.ape_rad, rpe_requirement_rad=req.rpe_rad),
                                 out / "fsm_fig17.png", dpi=DPI))
    files.append(write_json(result, out / "budget.json"))
    files.append(write_text(out / "summary.md", summary_markdown(result, notes=notes)))
    return files
