"""``mbs-jitter validate [--out DIR] [--quick] [--json]``: the verification cases and their report."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import parse_list, print_json, run_job

__all__ = ["command"]


def _table(result) -> str:
    from mbs_jitter.validation.report import counts

    lines = []
    for c in result.cases:
        lines.append(f"{c.area} ({result.area_s.get(c.area, 0.0):.1f} s)")
        for r in c.rows:
            tool = r.tool if isinstance(r.tool, str) else f"{r.tool:.6g}"
            ref = r.reference if isinstance(r.reference, str) else f"{r.reference:.6g}"
            if isinstance(r.tool, str):
                lines.append(f"  {r.status:<14}  {r.compared}")
            else:
                lines.append(f"  {r.status:<14}  {r.compared}: {tool} against {ref} {r.unit} ({r.tolerance})")
    n = counts(result.rows)
    lines.append(f"{len(result.rows)} rows: {n['pass']} pass, {n['not reproduced']} not reproduced, "
                 f"{n['not run']} not run, {n['fail']} fail; {result.wall_s:.1f} s "
                 f"({'quick' if result.quick else 'full'} form)")
    lines.append("verdict: " + ("FAIL" if result.failed else "PASS"))
    return "\n".join(lines)


def command(
    out: Path = typer.Option(Path("validation-report"), "--out",
                             help="folder of the report: report.md, validation.json, the figures"),
    quick: bool = typer.Option(False, "--quick", help="every area, the expensive ones shortened (a few minutes)"),
    only: Optional[str] = typer.Option(
        None, "--only", help="comma-separated areas to run: paper, beam, plate, assembly, lft, mu, nastran, "
                             "exudyn, sadm, drive, wheels, mirror (default: all)"),
    overwrite: bool = typer.Option(False, "--overwrite", help="take an OUT folder holding another command's report "
                                   "(an earlier validation report is replaced without it)"),
    as_json: bool = typer.Option(False, "--json", help="print validation.json's object"),
) -> None:
    """The verification cases: each row the tool's figure against an independent one, within a tolerance.

    Exit status 0 when every row passes or is explained (a paper finding not reproduced, with
    the calibration record's reason; a comparison whose data are absent), 1 when a row fails,
    2 for bad input.
    """
    from mbs_io import check_output
    from mbs_jitter.jobs.validate import ValidateOptions, run_validate

    names = parse_list(only, str, "--only") or []
    options = run_job(ValidateOptions, out_dir=out, quick=quick, only=tuple(names), overwrite=overwrite)
    run_job(check_output, out, kind="dir", option="--out")
    if not as_json:
        typer.echo(f"mbs-jitter validate: {'quick' if quick else 'full'} form into {out}/")

    def done(name, case, wall_s):
        if not as_json:
            bad = sum(r.failed for r in case.rows)
            typer.echo(f"  {case.area}: {len(case.rows)} rows, {bad} failing ({wall_s:.1f} s)", err=True)

    result = run_job(run_validate, options, on_area_done=done)
    if as_json:
        print_json(result)
    else:
        typer.echo(_table(result))
        typer.echo(f"wrote {', '.join(result.files)}")
    if result.failed:
        raise typer.Exit(1)
