"""``mbs-jitter fsm``: PI designs of the mirror loop per CCD delay, and ``fsm identify`` of bench data.

Without a sub-command, ``mbs-jitter fsm`` prints the designs (``delay_ms``, ``kp``, ``ki``,
``pm_deg``, ``gm_db``, ``crossover_hz`` and more). The corrected-pointing figures of a
design (``rpe_max_rad``, ``ape_max_rad``, ``rpe_ok``) need the closed-loop jitter budget
and are reported as pending.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np
import typer

from mbs_jitter.fsm.bench import CsvFormatError, read_io_csv
from mbs_jitter.fsm.design import DesignRequirements, open_loop_frequency_response, synthesize_pi_per_delay
from mbs_jitter.fsm.ident import IdentificationError, fsm_parameters_from_estimate, srivc
from mbs_jitter.fsm.model import FsmParameterError, identified_parameters, theoretical_parameters

__all__ = ["app"]

app = typer.Typer(
    name="fsm",
    help="Fast steering mirror: PI design per CCD delay (default) and identification of bench data.",
    add_completion=False,
)

PENDING = (
    "rpe_max_rad, ape_max_rad and rpe_ok of the corrected line of sight need the closed-loop "
    "jitter budget (N_red = 160, mu = 64) and are not computed by this command yet"
)


def _parse_delays(text: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise typer.BadParameter(f"--delays-ms must be a comma-separated list of numbers, got {text!r}") from None
    if not vals or any(not np.isfinite(v) or v < 0 for v in vals):
        raise typer.BadParameter(f"--delays-ms must list finite delays >= 0 ms, got {text!r}")
    return vals


def _save_figure(fig, path: Path) -> None:
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


@app.callback(invoke_without_command=True)
def fsm(
    ctx: typer.Context,
    delays_ms: str = typer.Option("1,10,20", "--delays-ms", help="CCD delays, ms, comma-separated."),
    mirror: str = typer.Option("identified", "--mirror", help="Mirror parameters: identified (Eq. 17) or theoretical (Eq. 16)."),
    json_out: bool = typer.Option(False, "--json", help="Machine-readable output."),
    plot: Path | None = typer.Option(None, "--plot", help="Directory for the Bode/Nichols figure."),
) -> None:
    """PI synthesis per CCD delay: PM >= 45 deg, GM >= 6 dB, damping >= 0.7, highest bandwidth."""
    if ctx.invoked_subcommand is not None:
        return
    delays = _parse_delays(delays_ms)
    if mirror == "identified":
        params = identified_parameters()
    elif mirror == "theoretical":
        params = theoretical_parameters()
    else:
        raise typer.BadParameter(f"--mirror must be 'identified' or 'theoretical', got {mirror!r}")
    if plot is not None and not plot.is_dir():
        raise typer.BadParameter(f"--plot directory {str(plot)!r} does not exist")
    req = DesignRequirements()
    try:
        designs = synthesize_pi_per_delay(params, [1e-3 * d for d in delays], requirements=req)
    except FsmParameterError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    rows = [d.as_dict() for d in designs]
    figure_path = None
    if plot is not None:
        from mbs_jitter.fsm.plots import bode_nichols_figure

        figure_path = plot / "fsm_open_loop_bode_nichols.png"
        _save_figure(bode_nichols_figure([open_loop_frequency_response(d) for d in designs]), figure_path)
    out = {
        "designs": rows,
        "mirror": params.as_dict(),
        "ccd_bandwidth_hz": designs[0].loop.ccd.bandwidth_hz if designs else None,
        "requirements": {"pm_min_deg": req.pm_min_deg, "gm_min_db": req.gm_min_db, "damping_min": req.damping_min},
        "margins": "exact delay in the frequency domain",
        "pending": PENDING,
        "figure": None if figure_path is None else str(figure_path),
    }
    if json_out:
        typer.echo(json.dumps(out, indent=2))
        return
    typer.echo(f"mirror: {params.source}")
    typer.echo(f"{'delay_ms':>9} {'kp V/rad':>12} {'ki V/rad/s':>12} {'pm_deg':>7} {'gm_db':>6} "
               f"{'crossover_hz':>12} {'bandwidth_hz':>12} {'damping':>7}")
    for r in rows:
        typer.echo(
            f"{r['delay_ms']:9.3g} {r['kp']:12.5g} {r['ki']:12.5g} {r['pm_deg']:7.2f} {r['gm_db']:6.2f} "
            f"{r['crossover_hz']:12.4g} {r['bandwidth_hz']:12.4g} {r['damping']:7.3f}"
        )
    typer.echo(f"note: {PENDING}")
    if figure_path is not None:
        typer.echo(f"figure: {figure_path}")


@app.command("identify")
def identify(
    data: Path = typer.Argument(..., help="CSV file: time (s), input, output."),
    poles: int = typer.Option(..., "--poles", help="Number of poles."),
    zeros: int = typer.Option(..., "--zeros", help="Number of zeros."),
    delay_s: float = typer.Option(0.0, "--delay-s", help="Known input delay, s."),
    estimate_delay: bool = typer.Option(False, "--estimate-delay", help="Estimate the input delay."),
    intersample: str = typer.Option("zoh", "--intersample", help="Input between samples: zoh or foh."),
    json_out: bool = typer.Option(False, "--json", help="Machine-readable output."),
) -> None:
    """Continuous-time transfer function from (time, input, output) data by SRIVC."""
    try:
        io = read_io_csv(data)
        est = srivc(io.t_s, io.u, io.y, poles, zeros, delay_s=delay_s, estimate_delay=estimate_delay,
                    intersample=intersample)
    except (CsvFormatError, IdentificationError) as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(2) from None
    out = {"file": str(data), "samples": int(io.t_s.size), "estimate": est.as_dict()}
    phys = None
    if poles == 3 and zeros == 0:
        try:
            phys = fsm_parameters_from_estimate(est, source=f"SRIVC on {data}")
            out["fsm_parameters"] = phys.as_dict()
        except IdentificationError as exc:
            out["fsm_parameters"] = f"not of the form of Eq. (15): {exc}"
    if json_out:
        typer.echo(json.dumps(out, indent=2))
        return
    typer.echo(f"{data}: {io.t_s.size} samples, SRIVC, {poles} poles, {zeros} zeros, delay {est.delay_s:.6g} s")
    typer.echo("numerator (highest power first):")
    for c, s in zip(est.num, est.num_std):
        typer.echo(f"  {c: .8e} +- {s:.2e}")
    typer.echo("denominator (monic, highest power first):")
    for c, s in zip(est.den, est.den_std):
        typer.echo(f"  {c: .8e} +- {s:.2e}")
    typer.echo("poles (rad/s): " + ", ".join(f"{p:.6g}" for p in est.poles()))
    typer.echo(f"fit: {est.fit_percent:.3f} %  (iterations {est.iterations}, converged {est.converged})")
    if phys is not None:
        typer.echo("Eq. (15) parameters:")
        for name, sd in phys.std:
            typer.echo(f"  {name:16s} {getattr(phys.parameters, name): .6e} +- {sd:.2e}")
