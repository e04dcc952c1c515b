"""``mbs-jitter sources [SCENARIO]`` (also ``wheels``): the per-source budget and the wheel-speed sweep."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import load_scenario_or_fail, parse_list, print_json, run_job

__all__ = ["command", "WHEELS_HELP"]

#: the help of ``wheels``, the other name of the command
WHEELS_HELP = ("Another name of the sources command (same options, same output): the budget of the disturbance "
               "sources per source, and the wheel-speed sweep (RPE against speed, Campbell).")

def _n(x: float) -> str:
    return f"{x * 1e9:9.4g}"


def _table(r, figures: list[str]) -> str:
    import numpy as np

    lines = [f"scenario {r.scenario['name']} ({r.scenario['file']}): sources "
             + ", ".join(f"{n} ({k})" for n, k in r.sources.items())]
    h = r.angular_momentum_N_m_s
    lines.append(f"hub angular momentum {[round(v, 4) for v in h['value']]} N m s ({h['from']})")
    if r.budget is not None:
        b = r.budget
        lines.append(f"frequency-domain budget at the file's speeds (nrad; RMS, RPE weight 1 - sinc^2, window "
                     f"{b.window_s:g} s; variances add up):")
        lines.append(f"  {'source':<14} {'kind':<9} {'RPE x':>9} {'RPE y':>9} {'RPE z':>9} {'APE x':>9} {'APE y':>9} "
                     f"{'APE z':>9}  share of RPE var (x, y)")
        tot = b.total_variance_rad2("RPE")
        for c in b.contributions:
            rpe, ape = c.metrics.rpe.rms_exact(), c.metrics.ape.rms_exact()
            v = c.variance_rad2("RPE")
            share = ", ".join(f"{100 * v[a] / tot[a]:.1f} %" if tot[a] > 0 else "-" for a in ("x", "y"))
            lines.append(f"  {c.name:<14} {c.kind:<9} " + " ".join(_n(rpe[a]) for a in "xyz") + " "
                         + " ".join(_n(ape[a]) for a in "xyz") + f"  {share}")
        rpe, ape = b.total.rpe.rms_exact(), b.total.ape.rms_exact()
        lines.append(f"  {'total':<14} {'':<9} " + " ".join(_n(rpe[a]) for a in "xyz") + " "
                     + " ".join(_n(ape[a]) for a in "xyz"))
        lines.append("  bound of the RPE maximum (every window): "
                     + ", ".join(f"{a} {b.rpe_peak_bound_rad[a] * 1e9:.4g}" for a in "xyz")
                     + f" nrad; requirement {r.requirements['rpe_rad'] * 1e9:g} nrad: "
                     + ("met" if r.rpe_met() else "NOT met"))
    if r.time_check is not None:
        c = r.time_check
        lines.append(f"time-domain check ({c.record_s:g} s after {c.settle_s:g} s, step {c.dt_s:g} s, {c.wall_s:.1f} s): "
                     "frequency / time RMS RPE " + ", ".join(f"{a} {c.ratio_rpe[a]:.4f}" for a in "xyz")
                     + "; APE " + ", ".join(f"{a} {c.ratio_ape[a]:.4f}" for a in "xyz"))
    s = r.sweep
    if s is None:
        lines.append("speed sweep: none (the scenario has no wheel)")
        lines += [f"wrote {f}" for f in figures]
        lines.append("assumptions:")
        lines += [f"  {a}" for a in r.assumptions]
        return "\n".join(lines)
    w = s.worst
    lines.append(f"speed sweep: {len(s.speeds_rpm)} speeds {s.speeds_rpm.min():g} .. {s.speeds_rpm.max():g} rpm; worst "
                 f"{w['speed_rpm']:.1f} rpm, line-of-sight RMS RPE {w['rpe_rms_los_rad'] * 1e9:.4g} nrad "
                 f"({w['dominant_line']} at {w['dominant_line_hz']:.3f} Hz)")
    if s.speeds_to_avoid_rpm.size:
        lines.append("speeds to avoid (bound of the RPE maximum above the requirement): "
                     + ", ".join(f"{v:.0f}" for v in s.speeds_to_avoid_rpm) + " rpm")
    else:
        lines.append("speeds to avoid: none in the sweep (the bound of the RPE maximum stays below "
                     f"{s.requirement_rad * 1e9:g} nrad on {'-'.join(s.los_axes)}; largest {s.largest_bound_rad() * 1e9:.4g} nrad at "
                     f"{s.speeds_rpm[int(np.argmax(s.rpe_peak_bound_rad[:, s.los_index()].max(axis=1)))]:.1f} rpm)")
    if s.speeds_to_watch_rpm.size:
        lines.append(f"speeds to watch (bound above half the requirement): "
                     + ", ".join(f"{v:.0f}" for v in s.speeds_to_watch_rpm) + " rpm")
    lines += [f"wrote {f}" for f in figures]
    lines.append("assumptions:")
    lines += [f"  {a}" for a in r.assumptions]
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(
        None, metavar="SCENARIO", help="scenario TOML file with a [sources] table (e.g. examples/wheels.toml)"),
    speeds_rpm: Optional[str] = typer.Option(
        None, "--speeds-rpm", help="comma-separated wheel speeds of the sweep [rpm] (default 100 to 4000 by 25; with wheels only)"),
    no_crossings: bool = typer.Option(
        False, "--no-crossings", help="do not add the speeds where a harmonic meets a mode of the loop or of the wheel"),
    no_time_check: bool = typer.Option(False, "--no-time-check", help="skip the time-domain check of the budget"),
    no_sadm: bool = typer.Option(False, "--no-sadm", help="leave the SADMs out of the frequency-domain budget"),
    sadm_mu: Optional[int] = typer.Option(
        None, "--sadm-mu", help="micro-step ratio of the SADMs in the budget (default 16, or the [budget] sweep's finest)"),
    as_json: bool = typer.Option(False, "--json", help="machine-readable output"),
    plot: Optional[Path] = typer.Option(
        None, "--plot", help="folder for the PNG figures (contributions; with wheels, RPE against speed and the Campbell diagram)"),
) -> None:
    """Budget of the disturbance sources per source, and the wheel-speed sweep.

    Sources of any kind: wheels, cryocoolers, broadband sources; the wheel-speed sweep (RPE against
    speed, Campbell) when the scenario has wheels. Also named wheels.
    """
    from mbs_jitter.jobs.sources import SourcesOptions, run_sources

    speeds = parse_list(speeds_rpm, float, "--speeds-rpm")
    options = run_job(SourcesOptions, speeds_rpm=None if speeds is None else tuple(speeds),
                      crossings=not no_crossings, time_check=not no_time_check, sadm=not no_sadm, sadm_mu=sadm_mu,
                      plot_dir=plot)
    sc = load_scenario_or_fail(scenario)
    result = run_job(run_sources, sc, options)
    figures = list(result.figures)
    if as_json:
        print_json(result.to_dict())
    else:
        typer.echo(_table(result, figures))
