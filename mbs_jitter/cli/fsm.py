"""``mbs-jitter fsm [SCENARIO]`` and ``mbs-jitter fsm-identify DATA.csv``: the fast steering mirror.

``fsm`` prints the camera (model, frame rate, exposure, Nyquist frequency), the PI designs per CCD
delay (``delay_ms``, ``kp``, ``ki``, ``pm_deg``, ``gm_db``, ``crossover_hz`` and more, with the
rejection of the mirror case's SADM lines) and the corrected pointing of each design: the closed-loop jitter
budget of the scenario's mirror case (``[budget]`` table: N_red = 160, mu = 64 in the reference
case) is simulated, the mirror loop is applied to its line of sight from the switch-on time, and
``rpe_max_rad`` and ``ape_max_rad`` (``{x, y}``) and ``rpe_ok`` are reported. ``--designs-only``
skips the budget (the fields are then ``null``). ``fsm-identify`` estimates a continuous-time
transfer function from bench data by SRIVC.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import load_scenario_or_fail, parse_list, print_json, run_job
from mbs_jitter.config.limits import MAX_FSM_DELAY_MS, MAX_FSM_FRAME_RATE_HZ

__all__ = ["command", "identify_command"]


def _table(res) -> str:
    d = res.to_dict()
    cam = d["camera"] or {}
    if d["camera_model"] == "sampled":
        cam_line = (f"camera: sampled, {cam['frame_rate_hz']:g} frames/s, exposure {1e3 * cam['exposure_s']:g} ms, "
                    f"PI at the frame rate; Nyquist {cam['nyquist_hz']:g} Hz (no crossover above it)")
    else:
        cam_line = (f"camera: paper-lowpass, first-order low-pass at {cam.get('ccd_bandwidth_hz', float('nan')):g} Hz "
                    "and pure delay, continuous PI (the paper's literal reading; not a sampled camera)")
    lines = [f"mirror: {res.mirror.source}", cam_line,
             f"{'delay_ms':>9} {'kp V/rad':>12} {'ki V/rad/s':>12} {'pm_deg':>7} {'gm_db':>6} "
             f"{'crossover_hz':>12} {'bandwidth_hz':>12} {'damping':>7}"]
    for r in d["designs"]:
        lines.append(f"{r['delay_ms']:9.3g} {r['kp']:12.5g} {r['ki']:12.5g} {r['pm_deg']:7.2f} {r['gm_db']:6.2f} "
                     f"{r['crossover_hz']:12.4g} {r['bandwidth_hz']:12.4g} {r['damping']:7.3f}")
    if d["line_frequencies_hz"]:
        lines.append("jitter left at the SADM lines of the mirror case (ratio at the same frequency; < 1 rejected):")
        lines.append(f"{'delay_ms':>9} " + " ".join(f"{f:>9.4g} Hz" for f in d["line_frequencies_hz"]))
        for r in d["designs"]:
            lines.append(f"{r['delay_ms']:9.3g} " + " ".join(f"{x['residual_ratio']:12.3g}" for x in r["line_rejection"]))
    if res.case is None:
        lines.append(f"note: {d['budget']}")
    else:
        b = res.case
        lines.append(f"corrected line of sight: mu = {b.mu}, N_red = {b.n_red:g}, mirror on at {b.switch_on_s:g} s, "
                     f"statistics from {b.statistics_from_s:g} s to {b.duration_s:g} s")
        lines.append(f"{'delay_ms':>9} {'RPE x rad':>11} {'RPE y rad':>11} {'APE x rad':>11} {'APE y rad':>11} rpe_ok")
        for r in d["designs"]:
            lines.append(f"{r['delay_ms']:9.3g} {r['rpe_max_rad']['x']:11.4g} {r['rpe_max_rad']['y']:11.4g} "
                         f"{r['ape_max_rad']['x']:11.4g} {r['ape_max_rad']['y']:11.4g} {r['rpe_ok']}")
        o = b.rpe_open_max_rad
        lines.append(f"without the mirror: RPE x {o['x']:.4g}, y {o['y']:.4g} rad")
    lines += [f"figure: {f}" for f in res.figures]
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(
        None, help="scenario TOML file (default: the built-in reference case); its [budget] table is used"),
    delays_ms: Optional[str] = typer.Option(
        None, "--delays-ms", help=f"CCD delays, ms, comma-separated, each in [0, {MAX_FSM_DELAY_MS:g}] (default: [budget] fsm_delays_ms, "
                                  "1,10,20 in the reference case)"),
    frame_rate_hz: Optional[float] = typer.Option(
        None, "--frame-rate-hz", help=f"camera frames per second, in (0, {MAX_FSM_FRAME_RATE_HZ:g}] (paper: 10; a fine-guidance sensor 100 "
                                      "to 1000; default: [budget] fsm_frame_rate_hz)"),
    camera: Optional[str] = typer.Option(
        None, "--camera", help="camera model: sampled (exposure, frames, delay, PI at the frame rate) or "
                               "paper-lowpass (the paper's literal low-pass and pure delay); default: [budget] fsm_camera"),
    exposure_fraction: Optional[float] = typer.Option(
        None, "--exposure-fraction", help="exposure over frame period, in (0, 1] (sampled camera; default: [budget] "
                                          "fsm_exposure_fraction)"),
    mirror: str = typer.Option("identified", "--mirror", help="mirror parameters: identified (Eq. 17) or theoretical (Eq. 16)"),
    as_json: bool = typer.Option(False, "--json", help="machine-readable output"),
    plot: Optional[Path] = typer.Option(None, "--plot", help="folder for the Bode/Nichols and Fig. 17 figures"),
    duration_s: Optional[float] = typer.Option(
        None, "--duration-s", help="simulated time of the mirror case, s (default: [budget] duration_s)"),
    switch_on_s: Optional[float] = typer.Option(
        None, "--switch-on-s", help="mirror switched on, s; must leave 10 s of loop settling plus one RPE window "
                                    "before the end (default: [budget] fsm_switch_on_s)"),
    designs_only: bool = typer.Option(False, "--designs-only", help="only the PI designs, no jitter budget"),
) -> None:
    """PI synthesis per CCD delay (PM >= 45 deg, GM >= 6 dB, damping >= 0.7, highest bandwidth; discrete at the
    frame rate for the sampled camera) and the corrected pointing of the scenario's mirror case. Bad input exits
    with status 2."""
    from mbs_jitter.jobs.fsm import FsmOptions, run_fsm

    delays = parse_list(delays_ms, float, "--delays-ms")
    options = run_job(FsmOptions, delays_ms=None if delays is None else tuple(delays), mirror=mirror,
                      duration_s=duration_s, switch_on_s=switch_on_s, designs_only=designs_only, plot_dir=plot,
                      frame_rate_hz=frame_rate_hz, camera=camera, exposure_fraction=exposure_fraction)
    scen = load_scenario_or_fail(scenario)
    res = run_job(run_fsm, scen, options)
    if as_json:
        print_json(res)
    else:
        typer.echo(_table(res))


def identify_command(
    data: Path = typer.Argument(..., help="CSV file: time (s), input, output"),
    poles: int = typer.Option(..., "--poles", help="number of poles, 1 to 10"),
    zeros: int = typer.Option(..., "--zeros", help="number of zeros, 0 to the number of poles"),
    delay_s: float = typer.Option(0.0, "--delay-s", help="known input delay, s"),
    estimate_delay: bool = typer.Option(False, "--estimate-delay", help="estimate the input delay"),
    intersample: str = typer.Option("zoh", "--intersample", help="input between samples: zoh or foh"),
    as_json: bool = typer.Option(False, "--json", help="machine-readable output"),
) -> None:
    """Continuous-time transfer function from (time, input, output) data by SRIVC; with 3 poles and
    no zero, the mirror's Eq. (15) parameters. Bad input exits with status 2."""
    from mbs_jitter.jobs.fsm import IdentifyOptions, run_identify

    options = run_job(IdentifyOptions, poles=poles, zeros=zeros, delay_s=delay_s, estimate_delay=estimate_delay,
                      intersample=intersample)
    res = run_job(run_identify, data, options)
    if as_json:
        print_json(res)
        return
    est = res.estimate
    lines = [f"{data}: {res.samples} samples, SRIVC, {poles} poles, {zeros} zeros, delay {est.delay_s:.6g} s",
             "numerator (highest power first):"]
    lines += [f"  {c: .8e} +- {s:.2e}" for c, s in zip(est.num, est.num_std)]
    lines.append("denominator (monic, highest power first):")
    lines += [f"  {c: .8e} +- {s:.2e}" for c, s in zip(est.den, est.den_std)]
    lines.append("poles (rad/s): " + ", ".join(f"{p:.6g}" for p in est.poles()))
    lines.append(f"fit: {est.fit_percent:.3f} %  (iterations {est.iterations}, converged {est.converged})")
    phys = res.fsm_parameters
    if phys is not None and not isinstance(phys, str):
        lines.append("Eq. (15) parameters:")
        lines += [f"  {name:16s} {getattr(phys.parameters, name): .6e} +- {sd:.2e}" for name, sd in phys.std]
    typer.echo("\n".join(lines))
