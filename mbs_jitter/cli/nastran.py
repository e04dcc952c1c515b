"""``mbs-jitter nastran FILE``: what a Nastran f06 holds, and its hybrid model at a grid."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from mbs_jitter.cli._common import print_json, run_job

__all__ = ["command"]


def _table(summary: dict) -> str:
    lines = [f"file       {summary['file']}",
             f"flavour    {summary['flavour']}  ({summary['product']})",
             f"version    {summary['version']}",
             f"complete   {summary['complete']}"]
    for sc in summary["subcases"]:
        f = sc["frequencies_hz"]
        aug = f" ({sc['augmentation']} augmentation)" if sc["augmentation"] else ""
        head = ", ".join(f"{x:.6g}" for x in f[:6]) + (" ..." if len(f) > 6 else "")
        lines.append(f"subcase    {sc['id']} (superelement {sc['superelement']}){aug}: {sc['n_modes']} modes, "
                     f"{sc['n_eigenvectors']} eigenvectors; Hz: {head}")
    if "gpwg" in summary:
        g = summary["gpwg"]
        cg = g["center_of_gravity"]
        lines.append(f"gpwg       {g['kind']}: mass {g['mass']:.7g} (WTMASS divided out), reference point "
                     f"{g['reference_point']}, c.g. from it {cg}")
    meff = [sc for sc in summary["subcases"] if sc.get("meffmass")]
    if not meff:
        lines.append("meffmass   absent")
    for sc in meff:
        m = sc["meffmass"]
        tables = [k for k in ("participation_factors", "effective_mass", "effective_weight", "effective_mass_fraction",
                              "effective_mass_matrix", "a_set_rigid_body_mass_matrix") if k in m]
        tf = m.get("total_effective_mass_fraction")
        lines.append(f"meffmass   subcase {sc['id']} (superelement {sc['superelement']}): {m['n_modes']} modes, "
                     f"reference point {m['reference_point']}; {', '.join(tables)}"
                     + (f"; total fraction T1..R3 {', '.join(f'{x:.4g}' for x in tf)}" if tf else ""))
    for w in summary.get("weight_checks", []):
        pc = w.get("percent_change_matrix")
        extra = (f", change from the G set {[row[i] for i, row in enumerate(pc)]} %" if pc else
                 f", mass {w['mass'][0]:.7g}" if "mass" in w else "")
        lines.append(f"weight     {w['kind']} set {w['set']} (superelement {w['superelement']}, subcase "
                     f"{w['subcase']}): M O mass {w['mass_matrix'][0][0]:.7g}{extra}")
    if summary.get("complex_roots"):
        lines.append(f"complex    {summary['complex_roots']} roots")
    lines.append(f"blocks     {', '.join(summary['blocks_seen'])}")
    if "deck" in summary:
        d = summary["deck"]
        lines.append(f"deck       {d['file']}: {d['grids']} grids, {d['elements']} elements, "
                     f"WTMASS {d['wtmass']}, unsupported cards {d['unsupported']}")
    if "hybrid" in summary:
        import numpy as np

        h = summary["hybrid"]
        with np.printoptions(precision=5, suppress=False, linewidth=140):
            lines.append(f"hybrid     interface grid {h['interface_grid']}, {h['n_modes']} modes, SI units")
            lines.append("D_P =\n" + str(np.array(h["D_P"])))
            lines.append("L_P =\n" + str(np.array(h["L_P"])))
        lines += [f"  - {a}" for a in h["assumptions"]]
    return "\n".join(lines)


def _four_numbers(option: str, text: str | None) -> tuple[float, ...] | None:
    """``"M,I11,I22,I33"`` as four floats (None stays None); anything else is an OptionError naming ``option``."""
    from mbs_jitter.jobs._base import OptionError

    if text is None:
        return None
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        vals = ()
    if len(vals) != 4:
        raise OptionError(option, text, "four numbers separated by commas, M,I11,I22,I33 (deck units)")
    return vals


def command(
    file: Path = typer.Argument(..., help="f06 file of a normal-modes run."),
    deck: Optional[Path] = typer.Option(None, "--deck", help="The run's bulk-data deck (bdf/dat)."),
    interface: Optional[int] = typer.Option(None, "--interface", "--interface-grid",
                                            help="Interface grid: print D_P and L_P there (0: the basic origin, "
                                                 "the MEFFMASS reference point of a run without its deck)."),
    units: Optional[str] = typer.Option(None, "--units", help="Run units for --interface: SI, mm-t-s, mm-kg-s, in-lbf-s..."),
    punch: Optional[Path] = typer.Option(None, "--punch", help="Punch file with a DMIG mass matrix (MAAX)."),
    n_modes: Optional[int] = typer.Option(None, "--n-modes", help="Modes kept in the hybrid model."),
    wtmass: Optional[float] = typer.Option(None, "--wtmass", help="The run's PARAM WTMASS, when neither the deck "
                                           "nor the f06 says it."),
    interface_mass: Optional[str] = typer.Option(None, "--interface-mass", metavar="M,I11,I22,I33",
                                                 help="Mass and inertias (deck units) added at the interface grid, "
                                                      "as a CONM2 there: for a run whose rigid-body mass lacks them "
                                                      "(a planar CBAR model has no inertia about its axis)."),
    allow_unclamped: bool = typer.Option(False, "--allow-unclamped-interface",
                                         help="Build the hybrid model even if the run does not clamp the interface "
                                              "grid (a warning instead of the refusal)."),
    as_json: bool = typer.Option(False, "--json", help="Machine-readable output."),
) -> None:
    """Summarise FILE: flavour, version, subcases, MEFFMASS tables, weight checks, blocks read and
    skipped (one warning line); with --interface the cantilever hybrid model's D_P and L_P (SI).
    Bad input, or a damaged block the summary needs, exits with status 2 (file, line, block)."""
    from mbs_jitter.jobs.nastran import NastranOptions, run_nastran

    options = run_job(NastranOptions, deck=deck, interface_grid=interface, units=units, punch=punch, n_modes=n_modes,
                      wtmass=wtmass, allow_unclamped_interface=allow_unclamped,
                      interface_mass=run_job(_four_numbers, "--interface-mass", interface_mass))
    report_obj = run_job(run_nastran, file, options)
    for w in report_obj.warnings:
        typer.echo(f"warning: {w}", err=True)
    report = report_obj.to_dict()
    if as_json:
        print_json(report)
    else:
        typer.echo(_table(report))
