"""``mbs-jitter model [SCENARIO]``: the linear spacecraft model (mass properties, frequencies, signals, Fig. 4)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import load_scenario_or_fail, print_json, run_job
from mbs_jitter.config.limits import MAX_ANGLE_DEG

__all__ = ["command"]


def _table(report) -> str:
    import numpy as np

    d = report.summary.to_dict()
    lines = [f"{d['name']}  tilts (deg): {d['tilts_deg']}",
             f"total mass {d['total_mass_kg']:.3f} kg, centre of mass {np.round(d['com_m'], 4).tolist()} m",
             "inertia about the centre of mass (kg m^2):"]
    lines += ["  " + "  ".join(f"{x:12.4f}" for x in row) for row in d["inertia_com_kg_m2"]]
    if any(d["angular_momentum_N_m_s"]) or any("rotor_momentum_N_m_s" in a for a in d["appendages"]):
        lines.append(f"embedded angular momentum {np.round(d['angular_momentum_N_m_s'], 6).tolist()} N m s (hub axes; "
                     "the gyroscopic modes are listed with the flexible ones)")
    fl, ff = d["frequencies_locked_hz"], d["frequencies_free_hz"]
    lines += ["flexible modes of the free-floating spacecraft (Hz)",
              f"  {'#':>3}  {'drives locked':>13}  {'drives free':>13}"]
    for i in range(max(len(fl), len(ff))):
        lo = f"{fl[i]:.4f}" if i < len(fl) else ""
        fr = f"{ff[i]:.4f}" if i < len(ff) else ""
        lines.append(f"  {i + 1:>3}  {lo:>13}  {fr:>13}")
    lines += [f"inverse model: {d['n_states']} states; inputs {d['inputs']}", f"outputs {d['outputs']}"]
    for o in report.other_tilts:
        lines.append(f"tilt {o.tilts_deg}: locked {np.round(o.frequencies_locked_hz[:6], 4).tolist()} Hz ...")
    return "\n".join(lines)


def command(
    scenario: Optional[Path] = typer.Argument(None, metavar="SCENARIO", help="scenario TOML file (default: the built-in reference case)"),
    tilt_deg: Optional[list[float]] = typer.Option(
        None, "--tilt-deg", help=f"solar array tilt [deg] in [{-MAX_ANGLE_DEG:g}, {MAX_ANGLE_DEG:g}], for every drive (CMG gimbals keep theirs); repeat for several"),
    as_json: bool = typer.Option(False, "--json", help="print one JSON object"),
    plot: Optional[Path] = typer.Option(
        None, "--plot", help="write the hub torque -> attitude singular values at the tilts (PNG, paper Fig. 4)"),
) -> None:
    """The linear model: mass properties, frequencies, the inverse model's signals."""
    from mbs_jitter.jobs.model import ModelOptions, run_model

    options = run_job(ModelOptions, tilts_deg=tuple(tilt_deg or ()), plot=plot)
    report = run_job(run_model, load_scenario_or_fail(scenario), options)
    if as_json:
        print_json(report)
    else:
        typer.echo(_table(report))
        if report.plot is not None:
            typer.echo(f"wrote {report.plot}")
