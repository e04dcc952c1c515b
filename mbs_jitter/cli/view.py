"""``mbs-jitter view [SCENARIO]``: 3D views in the browser (meshcat), served on 127.0.0.1 or written to HTML."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import fail, load_scenario_or_fail, print_json, run_job

__all__ = ["command"]


def command(
    scenario: Optional[Path] = typer.Argument(None, metavar="SCENARIO", help="scenario TOML file (default: the built-in reference case)"),
    appendage: Optional[str] = typer.Option(None, "--appendage", help="show this appendage alone (cantilever modes)"),
    mode: Optional[int] = typer.Option(None, "--mode", help="animate cantilever mode K (from 1) of --appendage/--nastran"),
    coupled: Optional[int] = typer.Option(None, "--coupled", help="animate coupled mode K (from 1) of the spacecraft"),
    result: Optional[Path] = typer.Option(None, "--result", help="play back a saved result (netCDF/HDF5)"),
    nastran: Optional[Path] = typer.Option(None, "--nastran", help="f06 of a cantilever normal-modes run"),
    deck: Optional[Path] = typer.Option(None, "--deck", help="the run's bulk-data deck (geometry; default the "
                                                           "f06's sorted bulk data echo)"),
    interface_grid: Optional[int] = typer.Option(None, "--interface-grid", help="clamped interface grid of --nastran"),
    units: Optional[str] = typer.Option(None, "--units", help="unit system of --nastran: SI, mm-t-s, mm-kg-s, in-lbf-s..."),
    tilt_deg: Optional[float] = typer.Option(None, "--tilt-deg", help="solar array tilt [deg], for every revolute joint"),
    fe: bool = typer.Option(False, "--fe", help="use the finite-element reference appendages (structures) in place "
                                                "of typed-in modal data"),
    scale: float = typer.Option(0.08, "--scale", help="largest displacement of a mode / size of the scene"),
    joints: str = typer.Option("locked", "--joints", help="coupled modes with the drives 'locked' or 'free'"),
    frames: bool = typer.Option(False, "--frames", help="draw the frames Rb and Ra"),
    drive_axes: bool = typer.Option(False, "--drive-axes", help="draw the drive (joint) axes"),
    time_scale: float = typer.Option(1.0, "--time-scale", help="playback: display seconds per simulated second"),
    magnification: float = typer.Option(1.0, "--magnification", help="playback: factor on the deformations"),
    attitude_magnification: float = typer.Option(1.0, "--attitude-magnification",
                                                  help="playback: factor on the hub attitude"),
    max_triangles: int = typer.Option(20000, "--max-triangles", help="triangles per appendage (decimated above)"),
    html: Optional[Path] = typer.Option(None, "--html", help="write one self-contained page (opens offline)"),
    port: int = typer.Option(7000, "--port", help="serve on 127.0.0.1:P (0: any free port)"),
    as_json: bool = typer.Option(False, "--json", help="print the scene's title, modes and notes as JSON"),
) -> None:
    """Show the spacecraft (or one appendage) in 3D: a mode, a coupled mode or a saved result.
    Without --html the view is served on 127.0.0.1 until Ctrl-C."""
    import sys

    from mbs_jitter.jobs.view import ViewOptions, run_view

    options = run_job(ViewOptions, appendage=appendage, mode=mode, coupled=coupled, result=result, nastran=nastran,
                      deck=deck, interface_grid=interface_grid, units=units, tilt_deg=tilt_deg, fe=fe, scale=scale,
                      joints=joints, frames=frames, drive_axes=drive_axes, time_scale=time_scale,
                      magnification=magnification, attitude_magnification=attitude_magnification,
                      max_triangles=max_triangles, html=html)
    if html is None and not 0 <= port <= 65535:
        fail(f"--port = {port}: must be a whole number in [0, 65535]")
    sc = load_scenario_or_fail(scenario) if nastran is None or scenario is not None else None
    try:
        report = run_job(run_view, sc, options)
    except OSError as exc:
        fail(f"{exc.filename or ''}: cannot read: {exc.strerror or exc}".lstrip(": "))
    if as_json:
        print_json(report)
    else:
        typer.echo(report.title)
        for i, (label, f) in enumerate(report.modes, start=1):
            typer.echo(f"  {'>' if i == report.shown_mode else ' '} {label:>8}  {f:12.6g} Hz")
        for n in report.notes:
            typer.echo(f"  - {n}")
    if report.html is not None:
        if not as_json:
            typer.echo(f"wrote {report.html}")
        return
    from mbs_jitter.viewer import meshcat_adapter as mc

    try:
        mc.serve(report.scene, port,
                 on_ready=lambda url: (typer.echo(f"serving {url} (Ctrl-C to stop)"), sys.stdout.flush()))
    except OSError as exc:  # the port in use or not allowed (its range was checked above)
        fail(f"cannot serve on 127.0.0.1:{port}: {exc}")
