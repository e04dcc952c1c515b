"""``mbs-jitter hifi [SCENARIO]``: the Exudyn model against the linear model, and a nonlinear run with the SADM."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import load_scenario_or_fail, parse_list, print_json, run_job
from mbs_jitter.config.limits import MAX_ANGLE_DEG

__all__ = ["command"]


def _table(res) -> str:
    study, figs = res.study, res.to_dict()
    lines = [f"{'tilt_deg':>8} {'f1_exudyn_hz':>13} {'f1_lft_hz':>10} {'max_rel_freq_err':>17} {'max_rel_frf_err':>16} "
             f"{'att_err_off_res':>16}"]
    for r in study.comparison:
        lines.append(f"{r.tilt_deg:8g} {r.freq_hz_exudyn[0]:13.6f} {r.freq_hz_lft[0]:10.6f} "
                     f"{r.max_rel_freq_err:17.2e} {r.max_rel_frf_err:16.2e} {r.max_rel_frf_err_attitude_off_resonance:16.2e}")
    lines.append(f"bodies: {study.bodies} path ({study.bodies_detail})")
    if study.run is not None:
        lines.append(f"ape_max_rad {figs['ape_max_rad']:.4e} (budget {figs['ape_max_rad_budget']:.4e}, "
                     f"replayed linear {figs['ape_max_rad_linear']:.4e})")
        lines.append(f"rpe_max_rad {figs['rpe_max_rad']:.4e} (budget {figs['rpe_max_rad_budget']:.4e}, "
                     f"replayed linear {figs['rpe_max_rad_linear']:.4e})")
        lines.append(f"with mirror: ape_max_rad {figs['ape_max_rad_fsm']:.4e}, rpe_max_rad {figs['rpe_max_rad_fsm']:.4e}")
        lines.append(f"real_time_factor {figs['real_time_factor']:.2f}")
        if not res.complete:
            lines.append(f"interrupted: {figs['duration_s']:g} s computed")
    if res.slew is not None:
        sl = res.slew
        lines.append(f"{sl.label} ({sl.bodies} bodies, tilt {sl.tilt_start_deg:.1f} to {sl.tilt_end_deg:.1f} deg while "
                     f"measured): ape_max_rad {sl.ape_max_rad:.4e} (budget envelope {max(sl.ape_max_rad_budget):.4e}, "
                     f"{sl.ape_rel_diff_budget:+.1%}), rpe_max_rad {sl.rpe_max_rad:.4e} (budget envelope "
                     f"{max(sl.rpe_max_rad_budget):.4e}, {sl.rpe_rel_diff_budget:+.1%}; convention {sl.convention!r})")
        lines.append(f"slew rpe: replay of the run's SADM torques on the linear model {sl.rpe_rel_diff_replay:+.1%} from "
                     f"the run (structure, kinematics), {sl.rpe_rel_diff_coupling:+.1%} from the budget (SADM coupling)")
    lines += [f"wrote {w}" for w in res.written]
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(None, help="scenario TOML file (default: the built-in reference case)"),
    duration_s: float = typer.Option(200.0, "--duration-s", help="nonlinear run length, s, in [0, 3600] (0: comparison only)"),
    compare_tilts: str = typer.Option("0,30,60,90", "--compare-tilts", help="tilts of the comparison, deg, comma-separated"),
    as_json: bool = typer.Option(False, "--json", help="print the figures as JSON"),
    out: Optional[Path] = typer.Option(None, "--out", help="folder for the report (table, PNG overlays, netCDF run)"),
    bodies: str = typer.Option("hybrid", "--bodies", help="flexible bodies: hybrid (the linear model's modal data, "
                               "fast) or mesh (the wings' mesh through Exudyn's FEM module)"),
    slew_rate_deg_s: float = typer.Option(0.0, "--slew-rate-deg-s", help="also run a slew of the arrays at this "
                                          "output speed, deg/s, in [0, 10] (0: none), against the budget"),
    slew_deg: float = typer.Option(90.0, "--slew-deg", help=f"angle of the slew run, deg, in (0, {MAX_ANGLE_DEG:g}]"),
    overwrite: bool = typer.Option(False, "--overwrite", help="replace an --out folder that holds other files whole "
                                   "(an earlier hifi report is replaced without it)"),
) -> None:
    """Linearise the Exudyn model at the tilts and compare with the linear model; run it with the SADM and
    PD. Ctrl-C ends the run and keeps what was computed. Bad input exits with status 2."""
    import signal
    import sys

    from mbs_jitter.jobs.hifi import HifiOptions, run_hifi

    tilts = parse_list(compare_tilts, float, "--compare-tilts")
    options = run_job(HifiOptions, duration_s=duration_s, compare_tilts_deg=tuple(tilts), out_dir=out, bodies=bodies,
                      slew_rate_deg_s=slew_rate_deg_s, slew_deg=slew_deg, overwrite=overwrite)
    scen = load_scenario_or_fail(scenario)
    bar = None
    progress = None
    if options.duration_s > 0 and sys.stderr.isatty() and not as_json:
        from rich.progress import Progress

        bar = Progress(transient=True)
        task = bar.add_task("hifi run", total=1.0)
        bar.start()
        progress = lambda f: bar.update(task, completed=f)  # noqa: E731
    # Ctrl-C ends the run at the next poll; the figures and files are those of the part computed
    flag = {"stop": False}

    def _on_interrupt(signum, frame):
        flag["stop"] = True

    old = signal.signal(signal.SIGINT, _on_interrupt)
    try:
        res = run_job(run_hifi, scen, options, progress=progress, stop=lambda: flag["stop"])
    finally:
        signal.signal(signal.SIGINT, old)
        if bar is not None:
            bar.stop()
    if as_json:
        print_json(res)
    else:
        typer.echo(_table(res))
