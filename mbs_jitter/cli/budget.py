"""``mbs-jitter budget [SCENARIO]``: the jitter budget of a scenario (paper sections 3-4.3).

Runs the micro-step sweep (cases on worker processes, each case written to its results file as
soon as it finishes; Ctrl-C keeps the finished cases and writes the report of those, exit 130)
and prints ``cases`` (``mu``, ``n_red``, ``ape_max_rad`` and ``rpe_max_rad`` as ``{x, y, z}``,
``ape_ok``, ``rpe_ok``), ``requirements``, ``window_s``, ``assumptions``, ``wall_s``.
Also the progress bar the ``calibrate`` and ``demo`` commands share.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
from typing import Iterator, Optional

import typer

from mbs_jitter.cli._common import fail, load_scenario_or_fail, parse_list, print_json, run_job

__all__ = ["command", "progress_bar", "table"]


@contextmanager
def progress_bar(label: str, unit: str, *, quiet: bool = False) -> Iterator:
    """A rich progress bar on stderr fed by a job's callback ``(item, n_done, n_total)``.

    Yields the callback. The bar appears at the first call (the job's checks come before it, so an
    input error prints its one line alone); ``quiet`` (e.g. with ``--json``) shows nothing.
    """
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total} " + unit),
                   TimeElapsedColumn(), console=Console(stderr=True), transient=False, disable=quiet)
    task = bar.add_task(label, total=None)
    started = []

    def update(item, n_done: int, n_total: int) -> None:
        if not started:
            bar.start()
            started.append(True)
        text = label if item is None else f"{label}: {getattr(item, 'label', item)} done"
        bar.update(task, completed=n_done, total=n_total, description=text)

    try:
        yield update
    finally:
        if started:
            bar.stop()


def table(result) -> str:
    """The plain-text report of a :class:`~mbs_jitter.jobs.budget.BudgetResult`."""
    r = result.requirements
    lines = [f"{result.scenario}: APE <= {r.ape_rad:.3g} rad, RPE <= {r.rpe_rad:.3g} rad over "
             f"{result.window_s:g} s; {result.duration_s:g} s per case, settling {result.settle_s:g} s; "
             f"RPE met on the {result.convention!r} window convention"]
    lines += result.table_lines()
    conv = result.convention_table_lines()
    if len(conv) > 2:
        lines += ["RPE max [nrad] by window convention:"] + conv
    if result.fsm is not None:
        for d in result.fsm.designs:
            lines.append(f"FSM delay {d['delay_ms']:g} ms: RPE max x {d['rpe_max_rad']['x']:.3g}, "
                         f"y {d['rpe_max_rad']['y']:.3g} rad, {'met' if d['rpe_ok'] else 'NOT met'}")
    if result.missing:
        lines.append(f"{'interrupted' if result.interrupted else 'not finished'}: not run {list(result.missing)}")
    if result.report_dir is not None:
        lines.append(f"report: {result.report_dir}")
    lines.append(f"wall time {result.wall_s:.1f} s")
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(None, help="Scenario TOML file (default: the built-in reference case)."),
    mu: Optional[str] = typer.Option(None, "--mu", help="Micro-step ratios, comma-separated (default: the [budget] table)."),
    n_red: Optional[str] = typer.Option(None, "--n-red", help="Gearbox reductions, comma-separated (default: the [budget] table)."),
    duration_s: Optional[float] = typer.Option(None, "--duration-s", help="Simulated time per case, s."),
    settle_s: Optional[float] = typer.Option(None, "--settle-s", help="Settling time discarded, s."),
    convention: Optional[str] = typer.Option(
        None, "--convention", help="Window convention of the RPE that decides rpe_ok: all, centred, trailing or "
        "disjoint (default: the [budget] table's; every convention is reported)."),
    fsm: bool = typer.Option(False, "--fsm", help="Also run the mirror case of the [budget] table (N_red 160, mu 64) and its designs."),
    workers: int = typer.Option(2, "--workers", help="Worker processes."),
    sources: Optional[str] = typer.Option(
        None, "--sources", help="Disturbance sources, comma-separated: sadm, wheels or names of the scenario's "
        "[sources] (default: every source; the per-case contributions, each source alone under the deciding convention, which do not add up to the total, are in --json)."),
    as_json: bool = typer.Option(False, "--json", help="Machine-readable output."),
    out: Optional[Path] = typer.Option(None, "--out", help="Report folder (table, figures, results files, summary)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace a --out folder that holds other files whole "
                                   "(an earlier budget report is replaced without it)."),
) -> None:
    """Simulate the closed loop per case and compare the APE/RPE maxima with the requirements.

    Bad input exits with status 2 and one line; Ctrl-C keeps the finished cases (exit 130).
    """
    from mbs_jitter.jobs.budget import BudgetOptions, run_budget

    options = run_job(BudgetOptions, mu=parse_list(mu, int, "--mu"), n_red=parse_list(n_red, float, "--n-red"),
                      duration_s=duration_s, settle_s=settle_s, convention=convention, with_fsm=fsm, workers=workers,
                      out_dir=out, overwrite=overwrite,
                      sources=None if sources is None else tuple(parse_list(sources, str, "--sources")))
    scen = load_scenario_or_fail(scenario)
    with progress_bar("budget", "cases", quiet=as_json) as on_case_done:
        result = run_job(run_budget, scen, options, on_case_done=on_case_done)
    if as_json:
        print_json(result)
    else:
        typer.echo(table(result))
    if result.interrupted:
        raise typer.Exit(130)
    if result.failed:
        fail("cases failed: " + "; ".join(str(f) for f in result.failed), code=1)
