"""From a Nastran normal-modes run to the cantilever hybrid model and mode shapes.

The run must be a cantilever at the interface grid P (the interface clamped, or the
modes otherwise computed with P fixed). Conventions (see :mod:`structures.hybrid`):
the appendage frame Ra is the Nastran basic frame translated to P, SI units inside.

* D_P: the grid point weight generator M0 (WTMASS divided out by Nastran, so multiplied
  back here) moved from its reference point to P, ``D_P = T^T M0 T`` with T the rigid
  transformation from P to the reference point; without GPWG output, the rigid mass of
  the deck's lumped mass matrix (requires the deck).
* L_P: from the MEFFMASS participation factors when printed (``L = Gamma sqrt(m_gen)``,
  the normalisation checked against the effective-mass table), else ``(Phi^T M R_P)^T``
  from the printed eigenvectors scaled to unit generalised mass and a mass matrix: a DMIG
  matrix from a punch file (e.g. MAAX), or the deck's lumped mass matrix. The generalised
  masses ``phi^T M phi`` are checked against the eigenvalue table (2 %).
* omega from the RADIANS column, zeta given by the caller.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

from nastran_io import BdfModel, F06Result, NastranDataError, parse_bdf_lines, read_bdf, read_f06
from nastran_io.modal import (lumped_mass_matrix, participation_factors, rigid_body_modes,
                              rigid_transform, vectors_in_basic)
from nastran_io.punch import read_dmig_punch
from nastran_io.units import UNIT_PRESETS, NastranUnits
from structures.hybrid import CantileverHybridModel, ModeShapes

__all__ = ["NastranAppendageSource", "hybrid_from_nastran", "hybrid_from_source",
           "mode_shapes_from_nastran", "NastranRun", "load_run"]

#: relative tolerance of the generalised-mass check of L_P from eigenvectors
GEN_MASS_RTOL = 0.02


class NastranRun:
    """A parsed run: the f06 result and, when available, the deck (given or f06 echo)."""

    def __init__(self, f06: F06Result, deck: BdfModel | None, deck_source: str) -> None:
        self.f06 = f06
        self.deck = deck
        self.deck_source = deck_source


def load_run(f06, bdf=None) -> NastranRun:
    """Read an f06 and its deck; without a deck, the f06 sorted bulk echo when printed."""
    result = read_f06(f06)
    if bdf is not None:
        return NastranRun(result, read_bdf(bdf), f"deck {bdf}")
    if result.bulk_echo:
        return NastranRun(result, parse_bdf_lines(result.bulk_echo, f"{f06} (sorted bulk echo)"),
                          "f06 sorted bulk data echo")
    return NastranRun(result, None, "none")


def _wtmass(run: NastranRun, wtmass: float | None, notes: list[str]) -> float:
    if wtmass is not None:
        if not (np.isfinite(wtmass) and wtmass > 0):
            raise NastranDataError(f"wtmass = {wtmass!r} must be a finite number > 0")
        notes.append(f"WTMASS = {wtmass:g} (given)")
        return float(wtmass)
    if run.deck is None:
        raise NastranDataError(
            f"{run.f06.path}: WTMASS unknown: the f06 has no bulk echo and no deck was given; "
            "pass the deck or wtmass explicitly")
    w = run.deck.wtmass
    notes.append(f"WTMASS = {w:g} ({'PARAM WTMASS of the ' if run.deck.has_wtmass else 'Nastran default, no PARAM WTMASS in the '}"
                 f"{run.deck_source})")
    return w


def _position(run: NastranRun, grid: int, what: str) -> np.ndarray:
    if grid <= 0:
        return np.zeros(3)
    if run.deck is None:
        raise NastranDataError(f"{run.f06.path}: the position of {what} grid {grid} is needed: give the deck")
    return run.deck.grid_basic(grid)


def _select_modes(run: NastranRun, subcase: int | None, n_modes: int | None):
    table = run.f06.modes(subcase)
    n_avail = table.n_modes
    if n_modes is None:
        # default: the leading modes that have printed eigenvectors (all of them without vectors)
        printed = {int(v) for e in run.f06.eigenvectors
                   if e.subcase == table.subcase and e.superelement == table.superelement for v in e.mode}
        n_modes = n_avail
        if printed:
            n_modes = next((k for k, m in enumerate(table.mode) if int(m) not in printed), n_avail)
        n_modes = max(n_modes, 1)
    if not 1 <= n_modes <= n_avail:
        raise NastranDataError(f"n_modes = {n_modes} outside 1..{n_avail} (modes in subcase {table.subcase})")
    return table, n_modes


def _vector_block(run: NastranRun, table, n_modes: int):
    vecs = run.f06.vectors(table.subcase, table.superelement)
    pos = {int(m): k for k, m in enumerate(vecs.mode)}
    missing = [int(m) for m in table.mode[:n_modes] if int(m) not in pos]
    if missing:
        raise NastranDataError(f"{run.f06.path}: no eigenvector printed for mode(s) {missing[:5]} "
                               f"of subcase {table.subcase}; lower n_modes")
    rows = [pos[int(m)] for m in table.mode[:n_modes]]
    vals = vectors_in_basic(vecs, run.deck)[rows]
    if not np.all(np.isfinite(vals)):
        raise NastranDataError(f"{run.f06.path}: eigenvectors do not list every grid for every mode")
    gm = table.generalized_mass[:n_modes]
    bad = np.flatnonzero(gm <= 0.0)
    if bad.size:
        raise NastranDataError(f"{run.f06.path}: mode {int(table.mode[bad[0]])} has generalized mass "
                               f"{gm[bad[0]]:g}: cannot normalise")
    return vecs, vals / np.sqrt(gm)[:, None, None]


def _rigid_mass_from_deck(run: NastranRun, ref: np.ndarray, wtmass: float) -> np.ndarray:
    ids, M = lumped_mass_matrix(run.deck)
    _, xyz = run.deck.grids_basic(ids)
    R = rigid_body_modes(xyz, ref)
    return wtmass * (R.T @ M @ R)


def _factors_from_meff(run, table, n_modes, meff, wtmass, notes) -> np.ndarray:
    pf = meff.participation_factors
    pos = {int(m): k for k, m in enumerate(pf.mode)}
    missing = [int(m) for m in table.mode[:n_modes] if int(m) not in pos]
    if missing:
        raise NastranDataError(f"{run.f06.path}: MEFFMASS lacks mode(s) {missing[:5]}")
    rows = [pos[int(m)] for m in table.mode[:n_modes]]
    gamma = pf.values[rows]                      # (N, 6)
    gm = table.generalized_mass[:n_modes]
    if meff.effective_mass is not None:
        epos = {int(m): k for k, m in enumerate(meff.effective_mass.mode)}
        eff = meff.effective_mass.values[[epos[int(m)] for m in table.mode[:n_modes] if int(m) in epos]]
        pred = gamma[: eff.shape[0]] ** 2 * gm[: eff.shape[0], None]
        mask = pred > 1e-12 * max(float(pred.max()), 1e-300)
        if np.any(mask):
            ratio = float(np.median(eff[mask] / pred[mask]))
            # Gamma is a ratio of masses: WTMASS cancels in it, whichever way the effective mass is printed
            if abs(ratio * wtmass - 1.0) < 0.02 and abs(ratio - 1.0) >= 0.02:
                notes.append("MEFFMASS effective masses printed with WTMASS divided out")
            elif abs(ratio - 1.0) >= 0.02:
                raise NastranDataError(
                    f"{run.f06.path}: MEFFMASS effective mass / (Gamma^2 m_gen) = {ratio:.4g}, neither 1 "
                    f"nor 1/WTMASS: normalisation of the participation factors unknown")
            notes.append(f"participation factors checked against the effective-mass table (ratio {ratio:.6g})")
    return (gamma * np.sqrt(gm)[:, None]).T   # (6, N), about the reference point


def _factors_from_vectors(run, table, n_modes, ref_point_xyz, wtmass, punch, matrix_name, notes):
    vecs, phi = _vector_block(run, table, n_modes)
    gm_printed = np.ones(n_modes)  # phi is scaled to unit generalised mass
    if punch is not None:
        mats = read_dmig_punch(punch)
        if matrix_name not in mats:
            raise NastranDataError(f"{punch}: no DMIG matrix {matrix_name!r} (have {sorted(mats)})")
        dm = mats[matrix_name]
        dofs = dm.row_dofs
        comp = dofs[:, 1]
        if np.any(comp < 1) or np.any(comp > 6):
            raise NastranDataError(f"{punch}: DMIG {matrix_name} has scalar-point DOFs: not supported")
        grid_cols = np.array([vecs.grid_index(int(g)) for g in dofs[:, 0]])
        phi_d = phi[:, grid_cols, comp - 1]           # (N, d)
        xyz = np.array([_position(run, int(g), "DMIG") for g in dofs[:, 0]])
        R_all = rigid_body_modes(xyz, ref_point_xyz).reshape(-1, 6, 6)
        R = R_all[np.arange(dofs.shape[0]), comp - 1, :]  # (d, 6)
        M = np.asarray(dm.values)
        notes.append(f"L_P from the eigenvectors and DMIG {matrix_name} of {punch} (run mass units)")
    else:
        if run.deck is None:
            raise NastranDataError(f"{run.f06.path}: no MEFFMASS output: a deck or a DMIG punch mass matrix is needed for L_P")
        ids, Mfull = lumped_mass_matrix(run.deck, vecs.grid_ids)
        M = wtmass * Mfull
        _, xyz = run.deck.grids_basic(ids)
        R = rigid_body_modes(xyz, ref_point_xyz)
        phi_d = phi.reshape(n_modes, -1)
        coup = run.deck.params.get("COUPMASS")
        notes.append("L_P from the eigenvectors and the deck's lumped mass matrix"
                     + (" (the run used PARAM COUPMASS)" if coup else ""))
    gm = np.einsum("ij,jk,ik->i", phi_d, M, phi_d)
    err = np.abs(gm / gm_printed - 1.0)
    if np.max(err) > GEN_MASS_RTOL:
        k = int(np.argmax(err))
        raise NastranDataError(
            f"{run.f06.path}: the mass matrix does not reproduce the printed generalized mass of mode "
            f"{int(table.mode[k])} (ratio {gm[k]:.4g}); the run's mass model (e.g. PARAM COUPMASS) differs")
    notes.append(f"generalized masses reproduced within {np.max(err):.2e}")
    return participation_factors(phi_d, M, R)


def hybrid_from_nastran(
    f06,
    *,
    interface_grid: int,
    units: NastranUnits | str,
    zeta,
    bdf=None,
    punch=None,
    mass_matrix: str = "MAAX",
    n_modes: int | None = None,
    subcase: int | None = None,
    wtmass: float | None = None,
    name: str | None = None,
    with_shapes: bool = True,
) -> CantileverHybridModel:
    """Cantilever hybrid model of a Nastran normal-modes run at ``interface_grid``.

    Parameters
    ----------
    f06 : the run's f06 file.
    interface_grid : grid id of the interface point P (clamped in the run).
    units : the run's unit system (:class:`NastranUnits` or a preset name, e.g. ``"mm-t-s"``).
    zeta : modal damping ratio, scalar or (N,).
    bdf : the deck (geometry, WTMASS, GRDPNT location, lumped mass); default the f06 echo.
    punch : a punch file with a DMIG mass matrix (``mass_matrix``, default MAAX) for L_P.
    n_modes : number of modes kept (default: the leading modes with printed eigenvectors, or all
        modes of the subcase when no eigenvector is printed).
    subcase : subcase id (default: the last one of the residual structure).
    wtmass : PARAM WTMASS when neither the deck nor the f06 echo gives it.
    name : appendage name (default the f06 file stem).
    with_shapes : attach mode shapes on the grid geometry when a deck is available.

    Returns
    -------
    CantileverHybridModel in SI units, frame Ra = basic axes with origin at P; its
    ``assumptions`` list the units, WTMASS and where D_P and L_P came from.

    Raises
    ------
    NastranParseError, NastranDataError, HybridModelError (all ValueError).
    """
    u = NastranUnits.preset(units) if isinstance(units, str) else units
    run = load_run(f06, bdf)
    notes: list[str] = [u.describe(), f"run: {run.f06.product} {run.f06.version} ({run.f06.flavour})",
                        "frame Ra: Nastran basic axes, origin at the interface grid"]
    w = _wtmass(run, wtmass, notes)
    table, n = _select_modes(run, subcase, n_modes)
    P = _position(run, interface_grid, "interface")
    omega = u.omega_to_si(table.radians[:n])
    if np.any(omega <= 0.0):
        k = int(np.flatnonzero(omega <= 0.0)[0])
        raise NastranDataError(f"{run.f06.path}: mode {int(table.mode[k])} has zero frequency: the run is not "
                               f"a cantilever at grid {interface_grid}")
    # rigid mass at the reference point, then moved to P
    if run.f06.gpwg:
        gw = run.f06.weight()
        ref = _position(run, gw.reference_point, "GPWG reference")
        D_ref = w * np.asarray(gw.M0)
        notes.append(f"D_P from the {gw.kind} M0 (reference point {gw.reference_point}) x WTMASS")
    else:
        if run.deck is None:
            raise NastranDataError(f"{run.f06.path}: no GPWG output and no deck: D_P cannot be formed")
        ref = P
        D_ref = _rigid_mass_from_deck(run, ref, w)
        notes.append("D_P from the deck's lumped mass matrix x WTMASS")
    T = rigid_transform(ref - P)
    D_P = T.T @ D_ref @ T
    meff = run.f06.meff(table.subcase)
    if meff is not None and meff.participation_factors is not None:
        grd = run.deck.grdpnt if run.deck is not None else None
        mref_grid = grd if grd is not None else (run.f06.weight().reference_point if run.f06.gpwg else 0)
        mref = _position(run, max(mref_grid, 0), "MEFFMASS reference")
        L_ref = _factors_from_meff(run, table, n, meff, w, notes)
        notes.append(f"L_P from the MEFFMASS participation factors (reference grid {max(mref_grid, 0)})")
    else:
        mref = ref
        L_ref = _factors_from_vectors(run, table, n, ref, w, punch, mass_matrix, notes)
    L_P = rigid_transform(mref - P).T @ L_ref
    D_si = u.mass_matrix_to_si(0.5 * (D_P + D_P.T))
    L_si = u.factors_to_si(L_P)
    z = np.broadcast_to(np.asarray(zeta, float), (n,)).copy()
    notes.append(f"{n} modes of subcase {table.subcase} (superelement {table.superelement}); zeta given")
    shapes = None
    if with_shapes and run.deck is not None and run.f06.eigenvectors:
        shapes = mode_shapes_from_nastran(run, interface_grid=interface_grid, units=u,
                                          n_modes=n, subcase=table.subcase)
    return CantileverHybridModel(
        name or Path(f06).stem, D_si, L_si, omega, z,
        source=f"Nastran run {f06}" + (f" with deck {bdf}" if bdf else ""),
        assumptions=tuple(notes), shapes=shapes)


def _connectivity(deck: BdfModel, index: dict[int, int]):
    tris: list[tuple[int, int, int]] = []
    edges: list[tuple[int, int]] = []
    faces = {"CTETRA": [(0, 1, 2), (0, 1, 3), (1, 2, 3), (0, 2, 3)],
             "CPENTA": [(0, 1, 2), (3, 4, 5), (0, 1, 4), (0, 4, 3), (1, 2, 5), (1, 5, 4), (0, 2, 5), (0, 5, 3)],
             "CHEXA": [(0, 1, 2), (0, 2, 3), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5),
                       (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]}
    for e in deck.elements.values():
        if not all(g in index for g in e.nodes):
            continue
        k = [index[g] for g in e.nodes]
        if e.type in ("CBAR", "CBEAM", "CROD"):
            edges.append((k[0], k[1]))
        elif e.type == "CTRIA3":
            tris.append((k[0], k[1], k[2]))
        elif e.type == "CQUAD4":
            tris += [(k[0], k[1], k[2]), (k[0], k[2], k[3])]
        elif e.type in faces:
            tris += [(k[a], k[b], k[c]) for a, b, c in faces[e.type]]
    return (np.array(tris, dtype=int).reshape(-1, 3), np.array(edges, dtype=int).reshape(-1, 2))


def mode_shapes_from_nastran(run: NastranRun, *, interface_grid: int, units: NastranUnits | str,
                             n_modes: int | None = None, subcase: int | None = None) -> ModeShapes:
    """Mode shapes on the deck's grids (positions relative to the interface grid, SI), with
    triangles (CQUAD4, CTRIA3, solid faces) and edges (CBAR, CBEAM, CROD).

    The shapes are the printed eigenvectors scaled to unit generalised mass, translations
    only, converted to SI (kg^-1/2). Grids printed but absent from the deck are dropped.
    """
    u = NastranUnits.preset(units) if isinstance(units, str) else units
    if run.deck is None:
        raise NastranDataError(f"{run.f06.path}: mode shapes need the deck geometry")
    table, n = _select_modes(run, subcase, n_modes)
    vecs, phi = _vector_block(run, table, n)
    keep = [j for j, g in enumerate(vecs.grid_ids) if int(g) in run.deck.grids]
    ids = vecs.grid_ids[keep]
    _, xyz = run.deck.grids_basic(ids)
    P = _position(run, interface_grid, "interface")
    index = {int(g): k for k, g in enumerate(ids)}
    tris, edges = _connectivity(run.deck, index)
    return ModeShapes((xyz - P) * u.length_m, u.shapes_to_si(phi[:, keep, :3]), tris, edges)


class NastranAppendageSource(BaseModel):
    """The ``[appendages.<name>.nastran]`` table of a scenario file (extra keys refused).

    Paths are relative to the scenario file. ``units`` is required (a Nastran run does
    not state its units): a preset name (``SI``, ``mm-t-s``, ``mm-kg-s``, ``in-lbf-s``...)
    or ``{length_m, mass_kg, time_s}``.
    """

    model_config = ConfigDict(extra="forbid", frozen=True)

    f06: str = Field(min_length=1)
    bdf: str | None = None
    punch: str | None = None
    mass_matrix: str = "MAAX"
    interface_grid: int = Field(ge=0)
    n_modes: int | None = Field(default=None, ge=1)
    zeta: float = Field(ge=0.0, lt=1.0)
    units: Literal["SI", "m-kg-s", "mm-t-s", "mm-kg-s", "mm-kg-ms", "in-lbf-s"] | dict[str, float]
    subcase: int | None = Field(default=None, ge=1)
    wtmass: float | None = Field(default=None, gt=0.0)


def hybrid_from_source(name: str, source: NastranAppendageSource | dict, base_dir=None) -> CantileverHybridModel:
    """The scenario-file entry point: a validated ``[appendages.<name>.nastran]`` table to a
    :class:`CantileverHybridModel` (relative paths resolved against ``base_dir``)."""
    src = source if isinstance(source, NastranAppendageSource) else NastranAppendageSource.model_validate(source)
    base = Path(base_dir) if base_dir is not None else Path.cwd()

    def path(p):
        return None if p is None else (Path(p) if Path(p).is_absolute() else base / p)

    if isinstance(src.units, str):
        units = UNIT_PRESETS[src.units]
    else:
        extra = set(src.units) - {"length_m", "mass_kg", "time_s"}
        if extra or not {"length_m", "mass_kg"} <= set(src.units):
            raise ValueError(f"appendage {name!r}: nastran.units table needs length_m, mass_kg (time_s optional), "
                             f"got {sorted(src.units)}")
        units = NastranUnits("custom", src.units["length_m"], src.units["mass_kg"], src.units.get("time_s", 1.0))
    return hybrid_from_nastran(
        path(src.f06), interface_grid=src.interface_grid, units=units, zeta=src.zeta, bdf=path(src.bdf),
        punch=path(src.punch), mass_matrix=src.mass_matrix, n_modes=src.n_modes, subcase=src.subcase,
        wtmass=src.wtmass, name=name)
