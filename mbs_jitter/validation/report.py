"""The validation report's page (``report.md``) and figures, generated from the cases' rows.

Figures are built with :func:`mbs_jitter.plotting.new_figure` (no pyplot); the caller saves
them (:func:`mbs_io.save_figure`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mbs_jitter.validation.cases import Case
from mbs_jitter.validation.rows import Row

__all__ = ["RULE", "report_markdown", "case_figure", "figure_name", "counts"]

#: how a row's verdict is read (the page states it)
RULE = ("A row passes when the tool's figure and the reference agree within the tolerance. "
        "\"not reproduced\" marks a finding of the paper the tool does not reproduce, with the calibration "
        "record's reason: an explained difference of the model, not a failure of the tool. \"not run\" marks a "
        "comparison whose data are absent here, with the reason. The report passes (exit status 0) when no row "
        "fails; a failing row gives exit status 1.")


def counts(rows: Sequence[Row]) -> dict[str, int]:
    """Rows per verdict.

    Parameters
    ----------
    rows : sequence of Row
        the report's rows.

    Returns
    -------
    dict
        verdict -> number of rows (every verdict of :data:`~mbs_jitter.validation.rows.STATUSES`).
    """
    from mbs_jitter.validation.rows import STATUSES

    return {s: sum(r.status == s for r in rows) for s in STATUSES}


def figure_name(case: Case) -> str | None:
    """The PNG file of a case's figure (None: the case has none).

    Parameters
    ----------
    case : Case
        a case's result.

    Returns
    -------
    str or None
        the file name, or None.
    """
    kind = case.figure.get("kind") if case.figure else None
    if kind is None:
        return None
    return {"fe": "fe_against_closed_forms.png", "lft": "lft_against_direct.png"}[kind]


def case_figure(cases: Sequence[Case], kind: str) -> Any:
    """The figure of the cases of one kind (``"fe"``: relative errors of every FE frequency or
    eigenvalue against its closed form; ``"lft"``: the LFT's error against the direct model over the tilt).

    Parameters
    ----------
    cases : sequence of Case
        the cases whose ``figure["kind"]`` is ``kind``.
    kind : str
        ``"fe"`` or ``"lft"``.

    Returns
    -------
    matplotlib.figure.Figure
        the figure, unsaved.
    """
    from mbs_jitter.plotting import new_figure

    fig, ax = new_figure((8.0, 4.5))
    if kind == "fe":
        labels: list[str] = []
        errs: list[float] = []
        for c in cases:
            labels += list(c.figure["labels"])
            errs += [100.0 * (a / b - 1.0) for a, b in zip(c.figure["fe"], c.figure["closed_form"])]
        x = np.arange(len(labels))
        ax.bar(x, errs, color=["C0" if not lab.startswith("plate") else "C1" for lab in labels])
        ax.set_xticks(x, labels, rotation=45, ha="right")
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_ylabel("finite elements / closed form - 1 [%]")
        ax.set_title("beam (Blevins, tolerance 0.5 %) and plate (Leissa, tolerance 3 %)")
    elif kind == "lft":
        for c in cases:
            ax.semilogy(c.figure["tilts_deg"], np.maximum(c.figure["errors"], 1e-17), "o-", label="LFT vs direct")
        ax.axhline(1e-8, color="C3", ls="--", label="tolerance 1e-8")
        ax.set_xlabel("tilt theta [deg] (tau = tan(theta / 4))")
        ax.set_ylabel("largest response difference / channel scale")
        ax.set_title("reference case: LFT against the model built at each tilt")
        ax.legend()
    else:
        raise ValueError(f"figure kind {kind!r}: expected 'fe' or 'lft'")
    ax.grid(True, which="both", alpha=0.3)
    return fig


def _fmt(v: float | str) -> str:
    if isinstance(v, str):
        return v.replace("|", "/")
    return f"{v:.6g}"


def _cell(text: str) -> str:
    return text.replace("|", "/").replace("\n", " ")


def report_markdown(cases: Sequence[Case], *, quick: bool, wall_s: float, area_s: Mapping[str, float],
                    figures: Mapping[str, str], version: str) -> str:
    """The page of the report: the rule, the counts, then one table per area with its figure and reasons.

    Parameters
    ----------
    cases : sequence of Case
        the areas run, in order.
    quick : bool
        the quick form was run.
    wall_s : float
        the run's wall time, s.
    area_s : mapping
        area -> its wall time, s.
    figures : mapping
        area -> the file of its figure (relative to the page).
    version : str
        the tool's version.

    Returns
    -------
    str
        Markdown.
    """
    rows = [r for c in cases for r in c.rows]
    n = counts(rows)
    lines = ["# Validation report", "",
             f"mbs-jitter {version}, {'quick' if quick else 'full'} form (`mbs-jitter validate"
             f"{' --quick' if quick else ''}`): {len(rows)} rows, {n['pass']} pass, {n['not reproduced']} not "
             f"reproduced, {n['not run']} not run, {n['fail']} fail; run time {wall_s:.1f} s.", "",
             f"Verdict: {'FAIL' if n['fail'] else 'PASS'}.", "", RULE, "",
             "Each row names the test of the project that holds the same comparison (`path::name`); "
             "`validation.json` holds the same rows.", ""]
    for c in cases:
        lines += [f"## {c.area}", "", f"({area_s.get(c.area, 0.0):.1f} s)", ""]
        lines += [f"- {note}" for note in c.notes]
        if c.notes:
            lines.append("")
        if c.area in figures:
            lines += [f"![{c.area}]({figures[c.area]})", ""]
        lines += ["| compared | tool | reference | unit | tolerance | verdict | held by | reference source |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in c.rows:
            held = "<br>".join(f"`{h}`" for h in r.held_by)
            lines.append(f"| {_cell(r.compared)} | {_fmt(r.tool)} | {_fmt(r.reference)} | {r.unit} | "
                         f"{_cell(r.tolerance)} | {r.status} | {held} | {_cell(r.source)} |")
        explained = [r for r in c.rows if r.reason]
        if explained:
            lines += ["", "Why:", ""]
            lines += [f"- **{_cell(r.compared)}** ({r.status}): {_cell(r.reason)}" for r in explained]
        lines.append("")
    return "\n".join(lines)
