"""``mbs-jitter sadm [SCENARIO]``: the SADM on its rigid load (paper section 2, Fig. 8-10)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import load_scenario_or_fail, print_json, run_job
from mbs_jitter.config.limits import MAX_MU, MIN_MU

__all__ = ["command"]


def _with_progress(job, scenario, options, duration_s: float):
    """Run ``job`` with a progress bar on stderr when it is a terminal (Ctrl-C keeps what was computed)."""
    import sys

    if not sys.stderr.isatty():
        return run_job(job, scenario, options)
    from rich.progress import Progress

    with Progress(transient=True) as bar:
        task = bar.add_task("SADM", total=duration_s)
        return run_job(job, scenario, options, progress=lambda t: bar.update(task, completed=t))


def _table(report) -> str:
    s = report.summary
    eb = s.energy_balance
    rows = [
        ("mu", report.mu),
        ("fidelity", report.fidelity),
        ("fundamental_hz", f"{s.fundamental_hz:.6g}"),
        ("micro_steps_per_s (measured)", f"{s.micro_steps_per_s:.6g}"),
        ("drive_train_mode_hz", f"{s.drive_train_mode_hz:.4g}"),
        ("mean_output_speed_deg_s", f"{s.mean_output_speed_deg_s:.6g} (commanded {report.commanded_output_speed_deg_s:g})"),
        ("current_rms_error_A", f"{s.current_rms_error_A:.4g}"),
        ("energy residual (total, mechanical)", f"{eb['total_residual_rel']:.2e}, {eb['mechanical_residual_rel']:.2e}"),
        ("window_s", f"{s.window_s[0]:.3f} .. {s.window_s[1]:.3f}"),
        ("steps_per_s", f"{s.steps_per_s:.3g}"),
        ("wall_s", f"{s.wall_s:.3f}"),
    ]
    width = max(len(k) for k, _ in rows)
    lines = [f"{k:<{width}}  {v}" for k, v in rows]
    lines.append("torque_peaks (0-60 Hz, largest first):")
    lines += [f"  {pk.f_hz:9.4f} Hz  {pk.amp:.4e} N m" for pk in s.torque_peaks]
    lines.append("assumptions:")
    lines += [f"  {k} = {v}" for k, v in s.assumptions.items()]
    if report.tables_from_reference:
        lines.append("  the scenario has no [sadm] table: the reference case's values")
    lines += [f"wrote {f}" for f in report.figures]
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(
        None, metavar="SCENARIO", help="scenario TOML file (default: the built-in reference case); its [sadm] table is used"),
    mu: Optional[int] = typer.Option(None, "--mu", help=f"micro-steps per full step, {MIN_MU} (full step) to {MAX_MU}"),
    n_red: Optional[float] = typer.Option(None, "--n-red", help="gearbox reduction N_red"),
    duration_s: Optional[float] = typer.Option(None, "--duration-s", help="simulated duration [s]"),
    fidelity: Optional[str] = typer.Option(None, "--fidelity", help="driver fidelity: switched, averaged, ideal or averaged-multirate"),
    n_wings: Optional[int] = typer.Option(None, "--n-wings", help="motors fed by the driver (1 or 2)"),
    skip_s: Optional[float] = typer.Option(
        None, "--skip-s", help="start-up time excluded from the analysis [s] (default 20 % of the run)"),
    as_json: bool = typer.Option(False, "--json", help="machine-readable output"),
    plot: Optional[Path] = typer.Option(
        None, "--plot", help="folder for the PNG figures (spectra mu = 1..64, torques, position and rate)"),
) -> None:
    """Simulate the SADM on its rigid load and print its figures of merit."""
    from mbs_jitter.jobs.sadm import SadmOptions, run_sadm

    options = run_job(SadmOptions, mu=mu, n_red=n_red, duration_s=duration_s, fidelity=fidelity, n_wings=n_wings,
                      skip_s=skip_s, plot_dir=plot)
    sc = load_scenario_or_fail(scenario)
    report = _with_progress(run_sadm, sc, options, duration_s or sc.tables()[0].duration_s)
    if report.interrupted_at_s is not None:
        typer.echo(f"interrupted at t = {report.interrupted_at_s:.3f} s: analysing what was computed", err=True)
    if as_json:
        print_json(report)
    else:
        typer.echo(_table(report))
