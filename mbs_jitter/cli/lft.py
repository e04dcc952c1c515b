"""``mbs-jitter lft [SCENARIO]``: one LFT for every tilt and the uncertain parameters, and its robustness verdict."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import load_scenario_or_fail, print_json, run_job

__all__ = ["command"]


def _fmt(x, spec: str = ".4g", none: str = "none") -> str:
    return none if x is None else format(x, spec)


def _table(d: dict) -> str:
    lines = [f"LFT of {d['name']}: {d['n_states']} states, built in {d['build_s']:.2f} s"]
    for k, v in d["blocks"].items():
        lines.append(f"  {k:28s} repetitions {v['before']:4d} -> {v['after']:4d}")
    lines.append(f"check against the direct builder: max relative error {d['max_eval_error']:.2e}")
    lines.append(f"mu peak: upper {d['mu_peak_upper']:.4g} at {d['mu_peak_freq_hz']:.4g} Hz, lower "
                 f"{d['mu_peak_lower']:.4g} at {d['mu_peak_lower_freq_hz']:.4g} Hz (ratio {_fmt(d['mu_peak_ratio'])}); "
                 f"{d['mu_grid_points']} frequencies ({d['mu_grid_initial_points']} before the refinement around the peaks), "
                 f"{d['mu_lmi_solves']} LMI solves ({d['mu_upper_solver']}), {d['mu_modes_per_appendage']} modes per appendage; "
                 f"upper bound at the peak proven by {d['mu_upper_method']}")
    if d["mu_peak_lower_parameters"]:
        lines.append(f"  lower bound's perturbation: {d['mu_peak_lower_parameters']}")
    lp = d.get("mu_lower_power")
    if lp:
        lines.append(f"  power iteration: mu >= {lp['mu_lower']:.4g} at {lp['frequency_hz']:.4g} Hz, perturbation "
                     f"{lp['perturbation_values']}: pole {lp['pole_real_part_rad_s']:.2e} "
                     f"{lp['pole_imag_rad_s']:+.4g}j rad/s")
    m = d["robust_stability_margin"]
    verdict = "robustly stable on the whole box" if m["robustly_stable_on_box"] else "not proven robustly stable on the box"
    lines.append(f"robust stability margin: guaranteed {m['guaranteed']:.4g} x the box, destabilising found at "
                 f"{_fmt(m['destabilising_found'], '.4g', 'none (searched to ' + format(m['searched_to'], 'g') + ')')}"
                 f" ({verdict})")
    for key, wt in d["worst_tilt"].items():
        lines.append(f"worst tilt for the {wt['criterion']}: {wt['worst_tilt_deg']:.4g} deg, {_fmt(wt['value'])} "
                     f"{wt['unit']} at {_fmt(wt['frequency_hz'])} Hz with {wt['parameters']}")
    wc = d["worst_case_gain"]
    lines.append(f"worst-case gain {wc['inputs']} -> {wc['outputs']}: {wc['gain']:.4g} rad/(N m) at "
                 f"{wc['frequency_hz']:.4g} Hz (nominal {wc['nominal_gain']:.4g}) with {wc['parameters']}")
    td = d.get("time_domain")
    if td:
        for label in ("nominal", "lft_worst_case"):
            r = td["rpe_max_rad"][label]
            lines.append(f"time domain ({td['duration_s']:g} s, mu {td['mu']}), {label}: RPE max "
                         + ", ".join(f"{a} {r[a]:.3g}" for a in "xyz") + f" rad "
                         f"({'meets' if td['rpe_ok'][label] else 'exceeds'} {td['rpe_requirement_rad']:.3g} rad)")
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(None, help="Scenario TOML with an [uncertainty] table (default: the reference case)."),
    as_json: bool = typer.Option(False, "--json", help="Print one JSON object."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="Singular-value envelope over tilt and uncertainty (PNG)."),
    mu_plot: Optional[Path] = typer.Option(None, "--mu-plot", help="mu bounds over frequency (PNG)."),
    n_freq: int = typer.Option(60, "--n-freq", help="Initial frequency points of the mu sweep (20 to 2000), refined around each peak."),
    mu_modes: int = typer.Option(4, "--mu-modes", help="Modes per appendage in the mu analysis."),
    refine: int = typer.Option(3, "--refine", help="Bisections of the grid around each local maximum of the mu upper bound."),
    lmi_solves: int = typer.Option(10, "--lmi-solves", help="SDP solves allowed for the LMI upper bound (0: descent only)."),
    solver: str = typer.Option("SCS", "--solver", help="SDP solver of the LMI: SCS or CLARABEL."),
    lmi_max_size: int = typer.Option(400, "--lmi-max-size", help="Solve the LMI only when the sum of the squared repetitions is at most this (the reference loop: 1280, minutes per frequency)."),
    bnb_boxes: int = typer.Option(20000, "--bnb-boxes", help="Sub-boxes per frequency for the branch and bound over the parameter box, at the points whose bound is above the target (0: not run)."),
    bnb_time_s: float = typer.Option(300.0, "--bnb-time-s", help="Wall time per frequency for the branch and bound, s (0: no limit)."),
    bnb_workers: int = typer.Option(0, "--bnb-workers", help="Processes of the branch and bound (0: one per core)."),
    tilts: int = typer.Option(13, "--tilts", help="Tilts of the worst-tilt searches over [-180, 180] deg."),
    time_domain: bool = typer.Option(True, "--time-domain/--no-time-domain", help="Simulate the worst pointing case with the budget."),
    duration_s: float = typer.Option(110.0, "--duration-s", help="Length of that simulation, s."),
    settle_s: float = typer.Option(100.0, "--settle-s", help="Transient left out of its metrics, s."),
    seed: int = typer.Option(0, "--seed", help="Seed of the random searches."),
) -> None:
    """Build the LFT, check it against the direct builder, and give the robustness verdict of the
    PD attitude loop: mu bounds, robust stability margin, worst tilts, worst case in the time
    domain. Bad input exits with status 2."""
    from mbs_jitter.jobs.lft import LftOptions, run_lft

    options = run_job(LftOptions, n_freq=n_freq, mu_modes=mu_modes, refine_levels=refine, max_lmi_solves=lmi_solves,
                      solver=solver.upper(), lmi_max_unknowns=lmi_max_size, bnb_boxes=bnb_boxes, bnb_time_s=bnb_time_s, bnb_workers=bnb_workers, n_tilts=tilts, time_domain=time_domain,
                      duration_s=duration_s, settle_s=settle_s, seed=seed, plot=plot, mu_plot=mu_plot)
    scen = load_scenario_or_fail(scenario)
    say = (lambda m: None) if as_json else (lambda m: typer.echo(f"  {m}", err=True))
    report = run_job(run_lft, scen, options, progress=say)
    d = report.to_dict()
    if as_json:
        print_json(d)
        return
    typer.echo(_table(d))
    for p in report.figures:
        typer.echo(f"wrote {p}")
