"""``mbs-jitter design [SCENARIO]``: the co-design of the drive (SADM, gearbox, mirror) against the pointing requirement."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import fail, load_scenario_or_fail, print_json, run_job

__all__ = ["command"]

_FRONT_LINES = 12


def _params(p: dict) -> str:
    return ", ".join(f"{k} {v:.4g}" for k, v in sorted(p.items()))


def _table(d: dict, out: Path) -> str:
    lines = [f"design: {d['n_evaluations']} evaluations ({d['n_failed']} failed), {d['n_feasible']} meeting every "
             f"constraint on the screen, {len(d['front'])} on the front; {d['computed_now']} computed now, "
             f"{d['skipped_stored']} stored, {d['wall_s']:.1f} s on {d['workers']} workers; results in {out}",
             f"  space: {d['design_table']}"]
    if d["front"]:
        lines.append("  front (power W | RPE margin | mu | mirror | design):")
        for p in d["front"][:_FRONT_LINES]:
            lines.append(f"    {p['power_W']:9.4g} | {p['rpe_margin']:+8.3f} | {p['mu']:3d} | {p['mirror']} | "
                         f"{_params(p['params'])}")
        if len(d["front"]) > _FRONT_LINES:
            lines.append(f"    ... {len(d['front']) - _FRONT_LINES} more in {out}/front.csv")
    b = d.get("best_infeasible")
    if b:
        lines.append(f"  no design meets the requirements on the screen; the best (trial {b['trial']}) misses: "
                     + ", ".join(f"{k} by {v:.3g}" for k, v in b["violation"].items() if v > 0))
    for c in d["candidates"]:
        t = "n/a" if c["time_rpe_rad"] is None else f"{c['time_rpe_rad'] * 1e9:.4g}"
        lines.append(f"  candidate trial {c['trial']}: screen RPE {c['screen_rpe_rad'] * 1e9:.4g} nrad, time domain "
                     f"{t} nrad -> {'passed' if c['passed'] else 'failed: ' + c['why']}")
    r = d.get("recommended")
    lines.append(f"  recommended: {_params(r['params']) if r else 'none'}")
    lines.append(f"    {d['recommendation']}")
    if r:
        lines.append(f"    scenario: {out}/recommended.toml (run mbs-jitter budget / campaign on it)")
    if d["mu_ladder"]:
        lines.append("  micro-step ladder at N_red = 180 (robust screen RPE, nrad): " + ", ".join(
            f"1/{s['mu']} {s['rpe_rad'] * 1e9:.3g}{'' if s['met'] else ' (missed)'}" for s in d["mu_ladder"]))
        lines.append(f"    smallest ratio meeting the RPE: robust 1/{d['smallest_mu_met']}, nominal "
                     f"1/{d['smallest_mu_met_nominal']}")
    if d["sensitivity"]:
        lines.append("  sensitivity of the RPE margin (spread over each variable's values): " + ", ".join(
            f"{s['variable']} {s['spread']:.3g}" for s in d["sensitivity"]))
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(None, help="Scenario TOML (default: the reference case)."),
    space: Optional[Path] = typer.Option(
        None, "--space", help="TOML file with a [design] table: the design variables and the search (default: the "
                              "scenario's [design], else the paper's variables around the reference case)."),
    budget_evaluations: Optional[int] = typer.Option(
        None, "--budget-evaluations", help="Evaluations of the search (each a robust frequency-domain screen)."),
    workers: int = typer.Option(2, "--workers", help="Worker processes of the local cluster (1 .. 64)."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", "--address",
                                            help="Address of an existing Dask scheduler, e.g. tcp://HOST:8786."),
    threads: bool = typer.Option(False, "--threads", help="Local workers as threads of this process."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Seed of the search and of its uncertainty samples."),
    out: Path = typer.Option(Path("design-output"), "--out", help="Results folder."),
    resume: bool = typer.Option(False, "--resume", help="Continue the design run OUT holds (stored evaluations "
                                "and time-domain runs are not computed again)."),
    overwrite: bool = typer.Option(False, "--overwrite", help="Replace an --out folder that holds another command's "
                                   "report."),
    plot: bool = typer.Option(True, "--plot/--no-plot", help="Write trade_space.png in OUT."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
) -> None:
    """Search the drive's design space on the frequency-domain screen (robust over [uncertainty]), verify the
    best candidates in the time domain, and print the front, the recommended design (written as
    OUT/recommended.toml), the micro-step ladder and the sensitivity. Bad input exits with status 2,
    Ctrl-C with 130 (run again with --resume)."""
    from mbs_jitter.jobs.design import DesignOptions, read_space_file, run_design_job
    from mbs_jitter.parallel import ParallelError

    options = run_job(DesignOptions, budget_evaluations=budget_evaluations, workers=workers, scheduler=scheduler,
                      threads=threads, seed=seed, out=out, resume=resume, overwrite=overwrite, plot=plot)
    scen = load_scenario_or_fail(scenario)
    table = run_job(read_space_file, space) if space is not None else None
    try:
        result = run_job(run_design_job, scen, table, options,
                         on_stage=lambda name: typer.echo(f"design: {name}", err=True))
    except KeyboardInterrupt:
        typer.echo(f"interrupted: the evaluations stored so far are in {out}; run again with --resume", err=True)
        raise typer.Exit(130) from None
    except ParallelError as exc:
        fail(str(exc), code=1)
    d = result.to_dict()
    for line in d.get("store_problems") or []:
        typer.echo(f"warning: {line}", err=True)
    if as_json:
        print_json(d)
    else:
        typer.echo(_table(d, out))
    if result.interrupted:
        typer.echo(f"interrupted: the evaluations stored so far are in {out}; run again with --resume", err=True)
        raise typer.Exit(130)
