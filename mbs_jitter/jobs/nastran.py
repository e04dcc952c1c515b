"""The ``nastran`` job: what a Nastran run holds, and its cantilever hybrid model at a grid."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mbs_io import to_jsonable
from mbs_jitter.config.limits import MAX_GRID_ID
from mbs_jitter.jobs._base import JobResult, OptionError, check_number

__all__ = ["NastranOptions", "NastranReport", "run_nastran", "MAX_WTMASS", "MAX_GRID_ID"]

#: PARAM WTMASS converts the run's weight units to mass: 1 (mass units) or 1/g (0.00259 in
#: in-lbf-s, 0.10197 in kgf-s); a value above this is a typing error, not a unit system
MAX_WTMASS = 1.0e3


@dataclass(frozen=True)
class NastranOptions:
    """Options of :func:`run_nastran`.

    Attributes
    ----------
    deck : the run's bulk-data deck (bdf/dat), optional.
    interface_grid : grid of the interface point P: build the hybrid model there (0: the basic
        origin, the MEFFMASS reference point of a run printed without its deck; the model at the
        clamped grid moved rigidly there).
    units : the run's unit system (needed with ``interface_grid``; a run does not state it).
    punch : punch file with a DMIG mass matrix (MAAX), optional.
    n_modes : modes kept in the hybrid model (default: every MEFFMASS mode, else the leading
        modes with printed eigenvectors).
    wtmass : PARAM WTMASS of the run, when neither the deck nor the f06 says it.
    allow_unclamped_interface : build the hybrid model even when the run's constraints do not
        clamp the interface grid (a warning instead of the refusal).
    interface_mass : (M, I11, I22, I33), deck units: mass and inertias about the interface grid
        (basic axes) added to D_P as a CONM2 on the clamped grid would be; for a run whose
        rigid-body mass lacks them (a planar CBAR model has no inertia about the beam axis).
    """

    deck: Path | None = None
    interface_grid: int | None = None
    units: str | None = None
    punch: Path | None = None
    n_modes: int | None = None
    wtmass: float | None = None
    allow_unclamped_interface: bool = False
    interface_mass: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        from nastran_io.units import UNIT_PRESETS

        if self.interface_grid is not None:
            check_number("--interface", self.interface_grid, low=0, high=MAX_GRID_ID, integer=True)
            if self.units is None:
                raise OptionError("--units", None, "given with --interface (the run's unit system: "
                                  + ", ".join(UNIT_PRESETS) + ")")
        else:  # what only the hybrid model uses must not be ignored silently
            for option, value in (("--units", self.units), ("--punch", self.punch), ("--n-modes", self.n_modes),
                                  ("--wtmass", self.wtmass), ("--interface-mass", self.interface_mass)):
                if value is not None:
                    raise OptionError(option, str(value), "given with --interface GRID (it is used only by the "
                                      "hybrid model at that grid)")
            if self.allow_unclamped_interface:
                raise OptionError("--allow-unclamped-interface", True, "given with --interface GRID")
        if self.units is not None and self.units not in UNIT_PRESETS:
            raise OptionError("--units", self.units, "one of " + ", ".join(UNIT_PRESETS))
        if self.n_modes is not None:
            check_number("--n-modes", self.n_modes, low=1, high=MAX_GRID_ID, integer=True)
        if self.wtmass is not None:
            check_number("--wtmass", self.wtmass, low=0.0, low_open=True, high=MAX_WTMASS)
        if self.interface_mass is not None:
            v = self.interface_mass
            ok = isinstance(v, (tuple, list)) and len(v) == 4
            if ok:
                for x in v:
                    check_number("--interface-mass", x, low=0.0)
            if not ok or not any(x > 0 for x in v):
                raise OptionError("--interface-mass", v, "four numbers M,I11,I22,I33 >= 0, not all zero (mass and "
                                  "inertias about the interface grid along the basic axes, deck units)")
        for option, path in (("--deck", self.deck), ("--punch", self.punch)):
            if path is not None and not Path(path).is_file():
                raise OptionError(option, str(path), "an existing file")


@dataclass(frozen=True)
class NastranReport(JobResult):
    """What :func:`run_nastran` found.

    Attributes
    ----------
    file : the f06 read.
    summary : :meth:`nastran_io.F06Result.summary` (flavour, version, per subcase the eigenvalues
        and the MEFFMASS tables or null, the weight checks per DOF set, blocks read and skipped).
    deck : grids, elements, WTMASS and unsupported cards of the deck, or None.
    hybrid : the hybrid model at the interface grid (SI units, stated), or None.
    warnings : one line each: the blocks skipped, a file without END OF JOB, the hybrid
        model's warnings (an interface the run does not clamp, ...).
    """

    file: str
    summary: dict[str, Any]
    deck: dict[str, Any] | None = None
    hybrid: dict[str, Any] | None = None
    warnings: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The summary, with ``deck``, ``hybrid`` and ``warnings`` added, as plain JSON data."""
        out = dict(self.summary)
        if self.deck is not None:
            out["deck"] = self.deck
        if self.hybrid is not None:
            out["hybrid"] = self.hybrid
        out["warnings"] = list(self.warnings)
        return to_jsonable(out)


def run_nastran(path: str | Path, options: NastranOptions = NastranOptions()) -> NastranReport:
    """Read the f06 at ``path`` (and the deck, and the hybrid model at ``options.interface_grid``).

    Parameters
    ----------
    path : the f06 file.
    options : :class:`NastranOptions`.

    Returns
    -------
    NastranReport

    Raises
    ------
    nastran_io.NastranParseError
        A damaged file (names the file, line and block).
    nastran_io.NastranError, ValueError
        What is asked is not in the run, or is inconsistent.
    """
    from nastran_io import read_bdf, read_f06

    result = read_f06(path)
    summary = result.summary()
    warnings: list[str] = []
    if result.blocks_skipped:
        warnings.append(f"{len(result.blocks_skipped)} block(s) not read (skipped): "
                        + ", ".join(f"{n} (line {ln})" for n, ln in result.blocks_skipped))
    if not result.end_of_job:
        warnings.append(f"{path} has no END OF JOB line: it may be cut after line {result.n_lines} "
                        "(blocks printed after that are missing)")
    deck = None
    if options.deck is not None:
        model = read_bdf(options.deck)
        deck = {"file": str(options.deck), "grids": len(model.grids), "elements": len(model.elements),
                "wtmass": model.wtmass, "unsupported": dict(model.unsupported)}
    hybrid = None
    if options.interface_grid is not None:
        from structures.nastran import hybrid_from_nastran

        h = hybrid_from_nastran(path, interface_grid=options.interface_grid, units=options.units, zeta=0.0,
                                bdf=options.deck, punch=options.punch, n_modes=options.n_modes, with_shapes=False,
                                wtmass=options.wtmass, interface_mass=options.interface_mass,
                                require_clamped_interface=not options.allow_unclamped_interface)
        hybrid = {"interface_grid": options.interface_grid, "n_modes": h.n_modes, "D_P": h.D_P, "L_P": h.L_P,
                  "omega_rad_s": h.omega_rad_s, "assumptions": list(h.assumptions),
                  "units": "D_P kg, kg m, kg m^2; L_P kg^1/2, kg^1/2 m"}
        warnings += [a[len("WARNING: "):] for a in h.assumptions if a.startswith("WARNING:")]
    return NastranReport(file=str(path), summary=summary, deck=deck, hybrid=hybrid, warnings=tuple(warnings))
