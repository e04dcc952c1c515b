"""The ``validate`` job: the verification cases of :mod:`mbs_jitter.validation` and their report.

:func:`run_validate` runs the areas (all, or those asked), writes ``report.md`` (a table per
area, figures where they help), ``validation.json`` (the same rows) and the figures into a
folder claimed as the other commands claim theirs (:func:`mbs_io.claim_folder`), and returns
the rows. The report passes when no row fails (the rule: :data:`mbs_jitter.validation.report.RULE`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

from mbs_io import to_jsonable
from mbs_jitter.jobs._base import JobResult, OptionError

__all__ = ["ValidateOptions", "ValidateResult", "run_validate", "AREA_NAMES"]

#: the areas' short names, in the report's order (``--only``; the names of
#: :data:`mbs_jitter.validation.cases.AREAS`, kept here so the command's help loads no case)
AREA_NAMES = ("paper", "beam", "plate", "assembly", "lft", "mu", "nastran", "exudyn", "sadm", "drive", "wheels", "mirror")


@dataclass(frozen=True)
class ValidateOptions:
    """Options of :func:`run_validate`.

    Attributes
    ----------
    out_dir : Path or None
        the report folder (None: nothing written).
    quick : bool
        the quick form: every area, the expensive ones shortened (the LFT on 9 tilts instead
        of 37, the mu brute force on a 161-point grid instead of 1601).
    only : tuple of str
        the areas to run (names of :data:`AREA_NAMES`); empty: all.
    overwrite : bool
        take an ``out_dir`` holding another command's report (only its files are removed).
    """

    out_dir: Path | None = None
    quick: bool = False
    only: tuple[str, ...] = ()
    overwrite: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "only", tuple(self.only))
        for name in self.only:
            if name not in AREA_NAMES:
                raise OptionError("--only", name, "one of " + ", ".join(AREA_NAMES))
        if len(set(self.only)) != len(self.only):
            raise OptionError("--only", ",".join(self.only), "a list naming each area once")


@dataclass(frozen=True)
class ValidateResult(JobResult):
    """The rows of the report and what was written.

    Attributes
    ----------
    quick : bool
        the quick form was run.
    cases : tuple of mbs_jitter.validation.Case
        the areas run, in the report's order.
    area_s : mapping
        area -> wall time, s.
    wall_s : float
        wall time of the cases, s.
    out_dir : str or None
        the report folder.
    files : tuple of str
        the files written.
    """

    quick: bool
    cases: tuple[Any, ...]
    area_s: Mapping[str, float]
    wall_s: float
    out_dir: str | None = None
    files: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        object.__setattr__(self, "area_s", MappingProxyType(dict(self.area_s)))

    @property
    def rows(self) -> tuple[Any, ...]:
        """Every row, in the report's order."""
        return tuple(r for c in self.cases for r in c.rows)

    @property
    def failed(self) -> bool:
        """A row fails: the report fails (exit status 1)."""
        return any(r.failed for r in self.rows)

    def to_dict(self) -> dict[str, Any]:
        """The JSON of ``validation.json`` and ``--json``: verdict, counts, times, areas with their rows.

        Returns
        -------
        dict
            ``version``, ``quick``, ``passed``, ``rule``, ``counts``, ``wall_s``, ``areas`` (each with its
            ``rows``), ``out_dir``, ``files``.
        """
        from mbs_jitter import __version__
        from mbs_jitter.validation.report import RULE, counts

        return to_jsonable({
            "version": __version__, "quick": self.quick, "passed": not self.failed, "rule": RULE,
            "counts": counts(self.rows), "wall_s": self.wall_s,
            "areas": [{"area": c.area, "wall_s": self.area_s.get(c.area, 0.0), "notes": list(c.notes),
                       "rows": [r.to_dict() for r in c.rows]} for c in self.cases],
            "out_dir": self.out_dir, "files": list(self.files)})


def _merged(cases: list[Any]) -> list[Any]:
    """Consecutive cases of one area as one (rows joined; figures of one kind joined entry by entry)."""
    from dataclasses import replace

    out: list[Any] = []
    for c in cases:
        p = out[-1] if out else None
        if p is None or p.area != c.area:
            out.append(c)
            continue
        fig = dict(p.figure)
        if c.figure and fig and fig.get("kind") == c.figure.get("kind"):
            fig = {k: (v if k == "kind" else list(v) + list(c.figure[k])) for k, v in fig.items()}
        elif c.figure:
            fig = dict(c.figure) if not fig else fig
        out[-1] = replace(p, rows=p.rows + c.rows, figure=fig, notes=p.notes + c.notes)
    return out


def run_validate(options: ValidateOptions = ValidateOptions(), *,
                 on_area_done: Callable[[str, Any, float], None] | None = None) -> ValidateResult:
    """Run the verification cases and write their report.

    Parameters
    ----------
    options : ValidateOptions
        the folder, the form, the areas.
    on_area_done : callable or None
        called as ``on_area_done(name, case, wall_s)`` after each area.

    Returns
    -------
    ValidateResult
        the rows, their times and the files written.

    Raises
    ------
    mbs_io.OutputPathError
        ``out_dir`` cannot be a report folder (a file, not writable, another command's report):
        raised before any case runs.
    """
    from mbs_io import check_output, claim_folder, save_figure, seal_folder, write_json, write_text
    from mbs_jitter import __version__
    from mbs_jitter.validation.cases import AREAS
    from mbs_jitter.validation.report import case_figure, figure_name, report_markdown

    out = None
    if options.out_dir is not None:
        out = check_output(options.out_dir, kind="dir", option="--out")
        claim_folder(out, command="validate", overwrite=options.overwrite)
    t0 = time.perf_counter()
    cases: list[Any] = []
    area_s: dict[str, float] = {}
    for name, fn in AREAS:
        if options.only and name not in options.only:
            continue
        t = time.perf_counter()
        case = fn(options.quick)
        dt = time.perf_counter() - t
        cases.append(case)
        area_s[case.area] = area_s.get(case.area, 0.0) + dt
        if on_area_done is not None:
            on_area_done(name, case, dt)
    wall = time.perf_counter() - t0
    cases = _merged(cases)
    files: list[str] = []
    if out is not None:
        figures: dict[str, str] = {}
        by_kind: dict[str, list] = {}
        for c in cases:
            if figure_name(c) is not None:
                by_kind.setdefault(c.figure["kind"], []).append(c)
        for kind, group in by_kind.items():
            fname = figure_name(group[0])
            assert fname is not None
            files.append(str(save_figure(case_figure(group, kind), out / fname)))
            for c in group:
                figures.setdefault(c.area, fname)
        text = report_markdown(cases, quick=options.quick, wall_s=wall, area_s=area_s, figures=figures,
                               version=__version__)
        files.append(str(write_text(out / "report.md", text)))
        files.append(str(out / "validation.json"))
    result = ValidateResult(quick=options.quick, cases=tuple(cases), area_s=area_s, wall_s=wall,
                            out_dir=None if out is None else str(out), files=tuple(files))
    if out is not None:
        write_json(result.to_dict(), out / "validation.json")
        seal_folder(out, command="validate")
    return result
