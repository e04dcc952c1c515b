"""From a Nastran normal-modes run to the cantilever hybrid model and mode shapes.

The run must be a cantilever at the interface grid P (the interface clamped, or the
modes otherwise computed with P fixed). Conventions (see :mod:`structures.hybrid`):
the appendage frame Ra is the Nastran basic frame translated to P, SI units inside.

* The interface: the constraints of the run (SPC / SPC1 of the case-control SPC set, GRID
  PS, SUPORT; from the deck or the f06 echoes) must clamp P in all six components, else
  the participation factors at P are those of other modes and the run is refused
  (``require_clamped_interface=False``: a loud ``WARNING:`` assumption instead). When the
  run does not print its constraints, P is taken as clamped, with a warning if the
  MEFFMASS reference point is another grid.
* D_P: the grid point weight generator M0 (or the G set of a weight check; WTMASS divided
  out by Nastran, so multiplied back here) moved from its reference point to P,
  ``D_P = T^T M0 T`` with T the rigid transformation from P to the reference point; without
  it, the MEFFMASS A-set rigid body mass matrix (run units; it leaves out the mass on the
  constrained degrees of freedom, which moves rigidly with the interface: said in the
  assumptions); else the rigid mass of the deck's lumped mass matrix. ``interface_mass``
  (M, I11, I22, I33, deck units) is added as a CONM2 on the clamped interface grid would
  be: it moves with the interface, so it changes neither the cantilever modes nor L_P.
  A D_P without mass along a direction or without rotational inertia about an axis through
  the centre of mass (a straight beam of CBAR elements with Nastran's lumped mass has none
  about its axis) is refused, naming the directions and what to give.
* L_P: from the MEFFMASS participation factors when printed (``L = Gamma sqrt(m_gen)``;
  the reader has checked them against the effective masses), else ``(Phi^T M R_P)^T``
  from the printed eigenvectors scaled to unit generalised mass and a mass matrix: a DMIG
  matrix from a punch file (e.g. MAAX), or the deck's lumped mass matrix. The generalised
  masses ``phi^T M phi`` are checked against the eigenvalue table (2 %).
* WTMASS (needed for the GPWG and the deck's masses only): given, else the deck's or the
  f06 echo's PARAM WTMASS, else the MEFFMASS effective mass / effective weight ratio;
  a WTMASS that contradicts that ratio is refused.
* omega from the RADIANS column, zeta given by the caller.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from pydantic import BaseModel, ConfigDict, Field

from nastran_io import BdfModel, F06Result, NastranDataError, parse_bdf_lines, read_bdf, read_f06
from nastran_io.fields import nastran_float
from nastran_io.modal import (lumped_mass_matrix, participation_factors, rigid_body_modes,
                              rigid_transform, shell_corner_thickness, shell_thickness_means, skew3,
                              vectors_in_basic)
from nastran_io.punch import read_dmig_punch
from nastran_io.units import UNIT_PRESETS, NastranUnits
from structures.beam import BeamSection, assemble_frame, point_mass_matrix
from structures.errors import StructuresInputError
from structures.hybrid import CantileverHybridModel, ModeShapes
from structures.solid import SolidMaterial, SolidMesh, cholesky_solver, mesh_flat_plate

__all__ = ["NastranAppendageSource", "hybrid_from_nastran", "hybrid_from_source",
           "mode_shapes_from_nastran", "NastranRun", "load_run", "DeckRebuild", "spc_components",
           "frame_from_deck", "plate_solid_from_deck", "run_constraints", "check_interface"]

#: relative tolerance of the generalised-mass check of L_P from eigenvectors
GEN_MASS_RTOL = 0.02
#: relative tolerance between a stated WTMASS and the MEFFMASS effective mass / weight ratio
WTMASS_RTOL = 1e-5
#: a principal mass of D_P below this fraction of the largest, or a principal inertia about the
#: centre of mass below this fraction of the largest inertia about the interface, is zero to the
#: printed precision (7 digits; the inertia about the centre of mass is a difference of printed values)
RIGID_MASS_RTOL = 1e-6
#: an eigenvalue below this fraction of the median |eigenvalue| of its table (or negative) is a
#: rigid-body mode: a cantilever has none (0.001 Hz beside modes of 1000 Hz is still a flexible
#: mode; the median, not the largest, as residual vectors or large-mass SPOINTs print huge ones)
RIGID_MODE_RTOL = 1e-12


class NastranRun:
    """A parsed run: the f06 result and, when available, the deck (given or f06 echo).

    Parameters
    ----------
    f06 : F06Result
        the f06 result (kept as the attribute of the same name, as are the others).
    deck : BdfModel or None
        the deck, or None.
    deck_source : str
        where the deck came from (``deck <path>``, ``f06 sorted bulk data echo``, ``none``).
    params_only : bool, optional
        True when the deck is an f06 echo of PARAM cards only (no grids, no constraints).
    """

    def __init__(self, f06: F06Result, deck: BdfModel | None, deck_source: str, params_only: bool = False) -> None:
        self.f06 = f06
        self.deck = deck
        self.deck_source = deck_source
        self.params_only = params_only


def load_run(f06, bdf=None) -> NastranRun:
    """Read an f06 and its deck; without a deck, the f06 sorted bulk echo when printed (with
    the f06's case-control echo, which selects the SPC set).

    Parameters
    ----------
    f06 : str or path-like
        path of the f06 file.
    bdf : str or path-like or None, optional
        path of the deck.

    Returns
    -------
    NastranRun
        NastranRun with ``deck`` None when there is neither a deck nor a bulk echo.
    """
    result = read_f06(f06)
    if bdf is not None:
        return NastranRun(result, read_bdf(bdf), f"deck {bdf}")
    if result.bulk_echo:
        deck = parse_bdf_lines(result.bulk_echo, f"{f06} (sorted bulk echo)")
        if result.case_control:
            deck = replace(deck, case_control=tuple(result.case_control))
        if result.bulk_echo_params_only:
            return NastranRun(result, deck, "f06 sorted bulk data echo (PARAM cards only)", params_only=True)
        return NastranRun(result, deck, "f06 sorted bulk data echo")
    return NastranRun(result, None, "none")


def _meff_wtmass(meff) -> float | None:
    r = None if meff is None else meff.weight_per_mass
    return None if r is None or not (np.isfinite(r) and r > 0) else 1.0 / r


def _wtmass(run: NastranRun, wtmass: float | None, meff, notes: list[str], needed: bool) -> float | None:
    """WTMASS: given, the deck's or echo's PARAM WTMASS, else the MEFFMASS mass / weight ratio."""
    from_meff = _meff_wtmass(meff)
    if wtmass is not None:
        if not (np.isfinite(wtmass) and wtmass > 0):
            raise NastranDataError(f"wtmass = {wtmass!r} must be a finite number > 0")
        w, src = float(wtmass), "given"
    elif run.deck is not None:
        w = run.deck.wtmass
        src = ("PARAM WTMASS of the " if run.deck.has_wtmass else "Nastran default, no PARAM WTMASS in the ") + run.deck_source
    elif from_meff is not None:
        w, src = from_meff, "MEFFMASS effective mass / effective weight"
    else:
        if not needed:
            return None
        raise NastranDataError(
            f"{run.f06.path}: WTMASS unknown: the f06 has no bulk echo, no MEFFMASS effective weight, and no deck was "
            "given; pass the deck or wtmass explicitly (mbs-jitter nastran --wtmass W)")
    if from_meff is not None and abs(from_meff / w - 1.0) > WTMASS_RTOL:
        raise NastranDataError(
            f"{run.f06.path}: WTMASS = {w:g} ({src}) but the MEFFMASS effective masses / effective weights "
            f"give {from_meff:.7g}: give the run's WTMASS")
    notes.append(f"WTMASS = {w:g} ({src})")
    return w


def _position(run: NastranRun, grid: int, what: str) -> np.ndarray:
    if grid <= 0:
        return np.zeros(3)
    if run.deck is None or (run.params_only and grid not in run.deck.grids):
        why = ("the f06's sorted bulk echo holds PARAM cards only (ECHO = SORT(PARAM)?): it prints no GRID"
               if run.params_only else "the f06 prints no bulk echo")
        raise NastranDataError(f"{run.f06.path}: the position of {what} grid {grid} is needed and {why}: give the deck")
    return run.deck.grid_basic(grid)


def _relative(run: NastranRun, grid: int, P: int, what: str) -> np.ndarray:
    """Position of ``grid`` (0: basic origin) relative to the interface grid P."""
    if grid == P:
        return np.zeros(3)
    return _position(run, grid, what) - _position(run, P, "interface")


def run_constraints(run: NastranRun) -> tuple[dict[int, str], dict[int, str]] | None:
    """The run's constraints: ({grid: SPC components}, {grid: SUPORT components}), or None when
    the run does not print them (no deck, no bulk echo, or an echo of PARAM cards only).

    Parameters
    ----------
    run : NastranRun
        the parsed run (:func:`load_run`).

    Returns
    -------
    tuple[dict[int, str], dict[int, str]] or None
        (spc, suport) dicts of sorted component digits, or None.
    """
    if run.deck is None or run.params_only:
        return None
    spc = spc_components(run.deck)
    sup: dict[int, set[str]] = {}
    for c in run.deck.constraints:
        if c.type == "SUPORT":
            sup.setdefault(c.grid, set()).update(c.components)
    return spc, {g: "".join(sorted(v)) for g, v in sorted(sup.items())}


def check_interface(run: NastranRun, P: int, meff_ref: int | None, require: bool, notes: list[str]) -> None:
    """The interface grid must be where the run is clamped (see the module docstring).

    Parameters
    ----------
    run : NastranRun
        the parsed run (:func:`load_run`).
    P : int
        the interface grid (0: the basic origin).
    meff_ref : int or None
        the MEFFMASS reference point, or None.
    require : bool
        refuse an interface the run does not clamp (else a ``WARNING:`` note).
    notes : list[str]
        the list the statements are appended to.

    Returns
    -------
    None
        None; what was found (clamped, constrained elsewhere, unknown) is appended to ``notes``.

    Raises
    ------
    NastranDataError
        With ``require``, when the run's constraints do not clamp P in 123456.
    """
    info = run_constraints(run)
    if info is None:
        why = ("its sorted bulk echo holds PARAM cards only" if run.params_only
               else "neither a deck nor a bulk echo is available")
        if meff_ref is not None and meff_ref != P:
            notes.append(f"WARNING: the run's constraints are unknown ({why}) and the MEFFMASS reference point is "
                         f"{_where(meff_ref)}, not the interface {_where(P)}: if the run is not clamped at {_where(P)} "
                         f"its participation factors are not those of the cantilever at {_where(P)}; give the deck to "
                         "check")
        elif P == 0:
            notes.append(f"the run's constraints are unknown ({why}): the interface is the basic origin (grid 0), the "
                         "MEFFMASS reference point; D_P and L_P there are those of the cantilever at its clamped "
                         "grid moved rigidly to the origin, valid when the constraints clamp a rigid interface")
        else:
            notes.append(f"the run's constraints are unknown ({why}): taken to be clamped at the interface grid {P}"
                         + (" (the MEFFMASS reference point)" if meff_ref == P else ""))
        return
    spc, sup = info
    comps = spc.get(P, "")
    if comps != "123456":
        where = ", ".join(f"{g} ({c})" for g, c in spc.items()) or "no grid"
        msg = (f"{run.f06.path}: the run is constrained at grid(s) {where}"
               + (f" and SUPORT {sup}" if sup else "") + f"; the interface {_where(P)} is "
               + ("not constrained" if not comps else f"constrained in {comps} only")
               + f": the modes are not those of the appendage clamped at {_where(P)}, so its participation factors "
               "there mean something else")
        if require:
            clamped = [g for g, c in spc.items() if c == "123456"]
            hint = (f"take the clamped grid {clamped[0]} as the interface" if len(clamped) == 1 else
                    f"take one of the clamped grids {clamped} as the interface" if clamped else
                    "no grid is clamped in 123456 (a free or symmetric model: not a cantilever)")
            raise NastranDataError(msg + f"; {hint}, or rerun clamped at {_where(P)}")
        notes.append("WARNING: " + msg)
        return
    others = [g for g, c in spc.items() if g != P and set(c) & set("123")]
    notes.append(f"the run is clamped at the interface grid {P} (SPC 123456, {run.deck_source})"
                 + (f"; grid(s) {others} are also constrained: taken to move rigidly with the interface"
                    if others else ""))
    if sup:
        notes.append(f"SUPORT at {sup}")


def _where(P: int) -> str:
    """The interface point in words: ``grid P``, or the basic origin for P = 0."""
    return f"grid {P}" if P > 0 else "the basic origin (grid 0)"


def _direction(v) -> str:
    """A unit vector in words: ``x``, ``y``, ``z`` when it is one of the basic axes, else its components."""
    v = np.asarray(v, float)
    k = int(np.argmax(np.abs(v)))
    if abs(v[k]) > 1.0 - 1e-6:
        return "xyz"[k]
    v = v * np.sign(v[k])
    return "(" + ", ".join(f"{x:.3g}" for x in v) + ")"


def _interface_mass_matrix(interface_mass, wtmass: float) -> np.ndarray:
    """6x6 rigid mass (run units) of ``interface_mass`` = (M, I11, I22, I33) in deck units at the interface."""
    try:
        vals = np.array(interface_mass, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        vals = np.array([np.nan])
    if vals.size != 4 or not np.all(np.isfinite(vals)) or np.any(vals < 0.0) or not np.any(vals > 0.0):
        raise NastranDataError(
            f"interface_mass = {interface_mass!r}: must be four numbers M, I11, I22, I33 >= 0, not all zero "
            "(mass and inertias about the interface grid along the basic axes, deck units, as on a CONM2)")
    return wtmass * np.diag(np.r_[np.full(3, vals[0]), vals[1:]])


def _rigid_mass_gaps(D) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray, np.ndarray]:
    """Directions in which the rigid-body mass ``D`` (6x6 at P) has no mass, and axes through the
    centre of mass about which it has no rotational inertia (to :data:`RIGID_MASS_RTOL`).

    Returns
    -------
    tuple[list[ndarray], list[ndarray], ndarray, ndarray]
        (directions without mass, axes without inertia, centre of mass from P (3,) (NaN if undefined),
        principal inertias about the centre of mass (3,)).
    """
    D = 0.5 * (np.asarray(D, float) + np.asarray(D, float).T)
    Dt, C, Dr = D[:3, :3], D[3:, :3], D[3:, 3:]
    mt, Vt = np.linalg.eigh(Dt)
    top = float(mt.max())
    no_mass = [Vt[:, k] for k in range(3) if mt[k] <= RIGID_MASS_RTOL * top] if top > 0.0 else list(np.eye(3))
    # inertia about the centre of mass: the Schur complement of the translational block (on the
    # directions that have mass; C = m skew(c) for a mass isotropic in translation)
    J = Dr - C @ np.linalg.pinv(Dt, rcond=RIGID_MASS_RTOL) @ C.T
    lam, V = np.linalg.eigh(0.5 * (J + J.T))
    scale = max(float(np.linalg.eigvalsh(Dr).max()), 0.0)
    no_inertia = [V[:, k] for k in range(3) if lam[k] <= RIGID_MASS_RTOL * scale] if scale > 0.0 else list(np.eye(3))
    m = float(np.trace(Dt)) / 3.0
    c = np.array([C[2, 1], C[0, 2], C[1, 0]]) / m if not no_mass and m > 0.0 else np.full(3, np.nan)
    return no_mass, no_inertia, c, lam


def _check_rigid_mass(run: NastranRun, P: int, D: np.ndarray, source: str) -> None:
    """Refuse a singular rigid-body mass D_P (run units), saying which directions lack mass or
    inertia, why, and what to give."""
    no_mass, no_inertia, c, lam = _rigid_mass_gaps(D)
    if not no_mass and not no_inertia:
        return
    parts = []
    if no_mass:
        parts.append("no mass along " + " and ".join(_direction(v) for v in no_mass))
    if no_inertia:
        about = " and ".join(_direction(v) for v in no_inertia)
        where = ("" if np.any(np.isnan(c)) else
                 " through the centre of mass, at (" + ", ".join(f"{x:.6g}" for x in c)
                 + f") from {_where(P)} (run length units)")
        parts.append(f"no rotational inertia about {about}{where}")
    why = []
    if no_inertia and not no_mass and len(no_inertia) == 1:
        why.append(f"the mass lies on the line along {_direction(no_inertia[0])} through the centre of mass with no "
                   "inertia about it: a straight beam of CBAR or CBEAM elements with Nastran's lumped mass (a "
                   "CBAR's lumped mass has no torsional inertia) and CONM2s without inertia about that axis")
    elif no_inertia and not no_mass:
        why.append("all the mass is at the centre of mass, without rotational inertia (point masses)")
    if no_mass:
        why.append("the run's mass acts on some components only (scalar masses such as CMASS or DMIG, or a "
                   "GPWG with direction masses that differ)")
    deck = run.deck
    if deck is not None and not run.params_only:
        counts: dict[str, int] = {}
        for e in deck.elements.values():
            counts[e.type] = counts.get(e.type, 0) + 1
        if deck.masses:
            counts["CONM2"] = len(deck.masses)
        scalar = {k: int(n) for k, n in deck.unsupported.items()
                  if k in ("CMASS1", "CMASS2", "CMASS3", "CMASS4", "CONM1", "DMIG")}
        if counts or scalar:
            coup = deck.params.get("COUPMASS")
            why.append(f"the {run.deck_source} has " + ", ".join(f"{n} {t}" for t, n in sorted(counts.items()))
                       + (", " if counts and scalar else "")
                       + ", ".join(f"{n} {t}" for t, n in sorted(scalar.items()))
                       + (" (CMASS, CONM1 and DMIG cards are not read here: their mass is in the printed weight "
                          "output only)" if scalar else "")
                       + (("; PARAM COUPMASS" if coup else "; no PARAM COUPMASS (lumped mass)")
                          if {"CBAR", "CBEAM", "CROD"} & set(counts) else ""))
    lam_txt = ", ".join(f"{x:.4g}" for x in lam)
    raise NastranDataError(
        f"{run.f06.path}: the rigid-body mass D_P at {_where(P)} ({source}) is singular: " + "; ".join(parts)
        + f" (principal inertias about the centre of mass {lam_txt}, run units). Why: " + "; ".join(why)
        + ". The hybrid model needs a positive-definite D_P: give the missing mass and inertia at the interface, "
        "interface_mass = (M, I11, I22, I33) in deck units about the interface grid along the basic axes "
        "(mbs-jitter nastran --interface-mass M,I11,I22,I33; scenario key interface_mass), added as a CONM2 on the "
        "clamped interface grid would be, which changes neither the cantilever modes nor L_P (e.g. the beam's "
        "rho J L about its axis); or rerun with that inertia in the model (CONM2 inertia, CBEAM / PBEAM whose "
        "lumped mass carries rho (I1 + I2) L about the axis, PBEAM NSI)")


def _table_vectors(run: NastranRun, table) -> list:
    """The eigenvector blocks of an eigenvalue table: those the reader matched to it
    (``Eigenvectors.matched_table``: a SOL 146 run prints the table without SUBCASE and the
    vectors under SUBCASE 10, a superelement run the system modes under the component's
    label), else those printed under its subcase and superelement."""
    key = (table.superelement, table.subcase, table.line)
    hits = [e for e in run.f06.eigenvectors if e.matched_table == key]
    return hits or [e for e in run.f06.eigenvectors
                    if e.subcase == table.subcase and e.superelement == table.superelement]


def _select_modes(run: NastranRun, subcase: int | None, n_modes: int | None, meff=None):
    table = run.f06.modes(subcase)
    n_avail = table.n_modes
    if n_modes is None:
        if meff is not None and meff.participation_factors is not None:
            n_modes = min(meff.n_modes, n_avail)      # MEFFMASS: every mode of its tables
        else:
            # the leading modes that have printed eigenvectors (all of them without vectors)
            printed = {int(v) for e in _table_vectors(run, table) for v in e.mode}
            n_modes = n_avail
            if printed:
                n_modes = next((k for k, m in enumerate(table.mode) if int(m) not in printed), n_avail)
        n_modes = max(n_modes, 1)
    if not 1 <= n_modes <= n_avail:
        raise NastranDataError(f"n_modes = {n_modes} outside 1..{n_avail} (modes in subcase {table.subcase})")
    return table, n_modes


def _vector_block(run: NastranRun, table, n_modes: int):
    blocks = _table_vectors(run, table)
    if not blocks:
        raise NastranDataError(f"{run.f06.path}: no REAL EIGENVECTOR output for the modes of subcase {table.subcase}"
                               f" (superelement {table.superelement})")
    vecs = blocks[-1]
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


def _factors_from_meff(run, table, n_modes, meff, notes) -> np.ndarray:
    """L = Gamma sqrt(m_gen), (6, N) about the MEFFMASS reference point."""
    pf = meff.participation_factors
    if pf.n_modes < n_modes or np.any(np.abs(pf.frequency_hz[:n_modes] - table.cycles[:n_modes])
                                      > 1e-6 * np.abs(table.cycles[:n_modes])):
        raise NastranDataError(f"{run.f06.path}: the MEFFMASS tables ({pf.n_modes} modes) are not those of the "
                               f"eigenvalue table of subcase {table.subcase} ({table.n_modes} modes)")
    gm = table.generalized_mass[:n_modes]
    if np.any(gm <= 0.0):
        raise NastranDataError(f"{run.f06.path}: a mode has generalized mass <= 0: the MEFFMASS factors cannot be "
                               "normalised")
    notes.append("participation factors: MEFFMASS Gamma x sqrt(generalized mass)"
                 + (", checked against the effective mass table (Gamma^2 m_gen) by the reader"
                    if meff.effective_mass is not None else "; no effective mass table printed to check them"))
    return (pf.values[:n_modes] * np.sqrt(gm)[:, None]).T


def _factors_from_vectors(run, table, n_modes, ref_point_xyz, wtmass, punch, matrix_name, notes):
    vecs, phi = _vector_block(run, table, n_modes)
    if (vecs.subcase, vecs.superelement) != (table.subcase, table.superelement):
        notes.append(f"eigenvectors printed under subcase {vecs.subcase} (superelement {vecs.superelement}): their "
                     f"EIGENVALUEs are those of the table of subcase {table.subcase} (superelement "
                     f"{table.superelement})")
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
        if run.deck is None or run.params_only:
            raise NastranDataError(f"{run.f06.path}: no MEFFMASS participation factors: a deck or a DMIG punch mass "
                                   "matrix is needed for L_P" + (" (the f06's bulk echo holds PARAM cards only)"
                                                                 if run.params_only else ""))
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
    require_clamped_interface: bool = True,
    interface_mass=None,
) -> CantileverHybridModel:
    """Cantilever hybrid model of a Nastran normal-modes run at ``interface_grid``.

    Parameters
    ----------
    f06 : str or path-like
        the run's f06 file.
    interface_grid : int
        grid id of the interface point P (clamped in the run).
    units : NastranUnits or str
        the run's unit system (:class:`NastranUnits` or a preset name, e.g. ``"mm-t-s"``).
    zeta : float or array_like
        modal damping ratio, scalar or (N,).
    bdf : str or path-like or None, optional
        the deck (geometry, constraints, WTMASS, GRDPNT location, lumped mass); default the f06 echo.
    punch : str or path-like or None, optional
        a punch file with a DMIG mass matrix (``mass_matrix``, default MAAX) for L_P.
    mass_matrix : str, optional
        the name of that DMIG matrix.
    n_modes : int or None, optional
        number of modes kept (default: every MEFFMASS mode; without MEFFMASS the leading
        modes with printed eigenvectors, or all modes of the subcase when no eigenvector is printed).
    subcase : int or None, optional
        subcase id (default: the last one of the residual structure).
    wtmass : float or None, optional
        PARAM WTMASS when neither the deck nor the f06 echo gives it.
    name : str or None, optional
        appendage name (default the f06 file stem).
    with_shapes : bool, optional
        attach mode shapes on the grid geometry when a deck and eigenvectors are available.
    require_clamped_interface : bool, optional
        refuse a run whose constraints do not clamp the interface grid
        (False: build it anyway, with a ``WARNING:`` assumption).
    interface_mass : tuple[float, float, float, float], optional
        (M, I11, I22, I33) in deck units (multiplied by WTMASS, like a CONM2): a
        mass and inertias about the interface grid along the basic axes added to D_P, as a
        CONM2 on the clamped interface grid would be (it moves with the interface: the
        cantilever modes and L_P are unchanged). For a run whose D_P lacks them (a planar
        CBAR model has no inertia about the beam axis).

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel in SI units, frame Ra = basic axes with origin at P; its
        ``assumptions`` list the units, WTMASS, the constraints and where D_P and L_P came from
        (warnings start with ``WARNING:``).

    Raises
    ------
    NastranParseError, NastranDataError, HybridModelError (all ValueError). A singular D_P
    (no mass along a direction, no rotational inertia about an axis through the centre of
    mass) is a NastranDataError naming the directions, the likely cause and what to give.
    """
    u = NastranUnits.preset(units) if isinstance(units, str) else units
    run = load_run(f06, bdf)
    P = int(interface_grid)
    notes: list[str] = [u.describe(), f"run: {run.f06.product} {run.f06.version} ({run.f06.flavour})",
                        "frame Ra: Nastran basic axes, origin at the interface grid"]
    if run.params_only:
        notes.append("the f06's sorted bulk echo holds PARAM cards only: no grid positions, no constraints")
    table0 = run.f06.modes(subcase)
    meff = run.f06.meff(table0.subcase, table0.superelement)
    if meff is not None and meff.participation_factors is None and meff.a_set_rigid_body_mass_matrix is None:
        meff = None
    table, n = _select_modes(run, subcase, n_modes, meff)
    omega = u.omega_to_si(table.radians[:n])
    if np.any(omega <= 0.0):
        k = int(np.flatnonzero(omega <= 0.0)[0])
        raise NastranDataError(f"{run.f06.path}: mode {int(table.mode[k])} has zero frequency: the run is not "
                               f"a cantilever at grid {interface_grid}")
    lam = np.asarray(table.eigenvalue[:n], float)
    rigid = np.flatnonzero(lam <= RIGID_MODE_RTOL * float(np.median(np.abs(table.eigenvalue))))
    if rigid.size:
        k = int(rigid[0])
        raise NastranDataError(
            f"{run.f06.path}: mode {int(table.mode[k])} has eigenvalue {lam[k]:.6E} (rad/s)^2 "
            + ("< 0" if lam[k] < 0 else f"<= {RIGID_MODE_RTOL:g} x the median of the table")
            + f": a rigid-body mode ({rigid.size} such in subcase {table.subcase}), so the run is free or "
            f"supported (SUPORT), not a cantilever at {_where(P)}: rerun it clamped at the interface grid")
    grd = run.deck.grdpnt if run.deck is not None else -1
    gpwg = [w for w in run.f06.gpwg if w.is_g_set]
    mref = None
    if meff is not None:
        mref = meff.reference_point if meff.reference_point is not None else (
            grd if grd >= 0 else (run.f06.weight().reference_point if gpwg else 0))
    check_interface(run, P, mref, require_clamped_interface, notes)
    aset = meff.a_set_rigid_body_mass_matrix if meff is not None else None
    w = _wtmass(run, wtmass, meff, notes, needed=bool(gpwg) or aset is None or interface_mass is not None or
                meff is None or meff.participation_factors is None)
    # rigid mass at its reference point, then moved to P
    if gpwg:
        gw = run.f06.weight()
        r_ref = _relative(run, gw.reference_point, P, "GPWG reference")
        D_ref = w * np.asarray(gw.M0)
        d_source = f"{gw.kind} M0 x WTMASS"
        notes.append(f"D_P from the {gw.kind} M0 (reference point {gw.reference_point}) x WTMASS")
        if aset is not None:
            dm = D_ref[0, 0] - aset[0, 0]
            notes.append(f"the MEFFMASS A-set rigid body mass (mass {aset[0, 0]:.7g}) leaves out {dm:.4g} run mass "
                         "units on the constrained degrees of freedom; D_P includes it (it moves with the interface)")
    elif aset is not None:
        r_ref = _relative(run, mref, P, "MEFFMASS reference")
        D_ref = np.asarray(aset, dtype=float)
        d_source = "MEFFMASS A-SET RIGID BODY MASS MATRIX"
        notes.append(f"D_P from the MEFFMASS A-SET RIGID BODY MASS MATRIX (reference point {mref}, run units, WTMASS "
                     "applied): it excludes the mass on the constrained degrees of freedom (the interface grid's own "
                     "mass), which D_P then lacks")
    else:
        if run.deck is None or run.params_only:
            raise NastranDataError(f"{run.f06.path}: no GPWG output, no MEFFMASS A-set rigid body mass and no deck: "
                                   "D_P cannot be formed" + (" (the f06's bulk echo holds PARAM cards only)"
                                                             if run.params_only else ""))
        r_ref = np.zeros(3)
        D_ref = _rigid_mass_from_deck(run, _position(run, P, "interface"), w)
        d_source = "the deck's lumped mass x WTMASS"
        notes.append("D_P from the deck's lumped mass matrix x WTMASS")
    T = rigid_transform(r_ref)
    D_P = T.T @ D_ref @ T
    if interface_mass is not None:
        D_P = D_P + _interface_mass_matrix(interface_mass, w)
        m_i = [float(x) for x in np.asarray(interface_mass, float).reshape(-1)]
        notes.append(f"interface mass added to D_P at {_where(P)}: M = {m_i[0]:g}, I11, I22, I33 = {m_i[1]:g}, "
                     f"{m_i[2]:g}, {m_i[3]:g} (deck units x WTMASS), as a CONM2 on the clamped interface grid: the "
                     "cantilever modes and L_P are unchanged")
        d_source += " + interface_mass"
    _check_rigid_mass(run, P, D_P, d_source)
    if meff is not None and meff.participation_factors is not None:
        r_m = _relative(run, mref, P, "MEFFMASS reference")
        L_ref = _factors_from_meff(run, table, n, meff, notes)
        notes.append(f"L_P from the MEFFMASS participation factors (reference grid {mref})")
    else:
        if not _table_vectors(run, table):
            printed = ("MEFFMASS without participation factors (SUMMARY / FRACSUM only: their signs are not "
                       "printed)" if run.f06.meff(table.subcase, table.superelement) is not None else "no MEFFMASS")
            raise NastranDataError(
                f"{run.f06.path}: L_P cannot be formed: the run prints {printed} and no eigenvector of subcase "
                f"{table.subcase}; rerun with MEFFMASS(PRINT,PARTFAC) = YES, or with DISPLACEMENT = ALL and the "
                "deck (or a DMIG mass matrix)")
        r_m = np.zeros(3)
        ref_xyz = _position(run, P, "interface")
        L_ref = _factors_from_vectors(run, table, n, ref_xyz, w, punch, mass_matrix, notes)
    L_P = rigid_transform(r_m).T @ L_ref
    D_si = u.mass_matrix_to_si(0.5 * (D_P + D_P.T))
    L_si = u.factors_to_si(L_P)
    z = np.broadcast_to(np.asarray(zeta, float), (n,)).copy()
    notes.append(f"{n} modes of subcase {table.subcase} (superelement {table.superelement}); zeta given"
                 + ("; the table is after augmentation: residual vectors are kept as modes"
                    if table.augmentation == "after" else ""))
    shapes = None
    if with_shapes and run.deck is not None and not run.params_only and run.f06.eigenvectors:
        printed = {int(m) for e in _table_vectors(run, table) for m in e.mode}
        if all(int(m) in printed for m in table.mode[:n]):
            shapes = mode_shapes_from_nastran(run, interface_grid=interface_grid, units=u,
                                              n_modes=n, subcase=table.subcase)
        else:
            notes.append(f"no mode shapes: eigenvectors printed for {len(printed)} of the {n} modes")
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

    Parameters
    ----------
    run : NastranRun
        the parsed run (:func:`load_run`), with a deck or a bulk echo.
    interface_grid : int
        grid id of the interface point P (origin of the node positions).
    units : NastranUnits or str
        the run's unit system.
    n_modes, subcase : int or None, optional
        as in :func:`hybrid_from_nastran`.

    Returns
    -------
    ModeShapes
        ModeShapes: nodes (n, 3) m from P, phi (N, n, 3), triangles, edges.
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
    or ``{length_m, mass_kg, time_s}``. ``interface_mass = [M, I11, I22, I33]`` (deck units)
    adds a mass and inertias at the interface grid (see :func:`hybrid_from_nastran`).
    The fields are the parameters of :func:`hybrid_from_nastran` of the same names.

    Attributes
    ----------
    f06 : str
        the run's f06 file.
    bdf : str or None
        its deck (None: the f06's echo).
    punch : str or None
        a punch file with a DMIG mass matrix.
    mass_matrix : str
        the DMIG matrix's name.
    interface_grid : int
        grid id of the interface point P.
    n_modes : int or None
        number of modes kept.
    zeta : float
        modal damping ratio of every mode.
    units : str or dict[str, float]
        a preset name or ``{length_m, mass_kg, time_s}``.
    subcase : int or None
        subcase id.
    wtmass : float or None
        PARAM WTMASS when neither the deck nor the f06 echo gives it.
    require_clamped_interface : bool
        refuse a run whose constraints do not clamp the interface grid.
    interface_mass : tuple[float, float, float, float] or None
        (M, I11, I22, I33) added at the interface grid, deck units.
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
    require_clamped_interface: bool = True
    interface_mass: tuple[float, float, float, float] | None = None


def hybrid_from_source(name: str, source: NastranAppendageSource | dict, base_dir=None) -> CantileverHybridModel:
    """The scenario-file entry point: a validated ``[appendages.<name>.nastran]`` table to a
    :class:`CantileverHybridModel` (relative paths resolved against ``base_dir``).

    Parameters
    ----------
    name : str
        appendage name (the model's name).
    source : NastranAppendageSource or dict
        the table, validated or as a dict (validated here; extra keys refused).
    base_dir : str or path-like or None, optional
        directory of the scenario file (default: the working directory).

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel, as :func:`hybrid_from_nastran`.
    """
    src = source if isinstance(source, NastranAppendageSource) else NastranAppendageSource.model_validate(source)
    base = Path(base_dir) if base_dir is not None else Path.cwd()

    def path(p):
        return None if p is None else (Path(p) if Path(p).is_absolute() else base / p)

    if isinstance(src.units, str):
        units = UNIT_PRESETS[src.units]
    else:
        extra = set(src.units) - {"length_m", "mass_kg", "time_s"}
        if extra or not {"length_m", "mass_kg"} <= set(src.units):
            raise StructuresInputError(f"appendage {name!r}: nastran.units table needs length_m, mass_kg "
                                       f"(time_s optional), got {sorted(src.units)}")
        units = NastranUnits("custom", src.units["length_m"], src.units["mass_kg"], src.units.get("time_s", 1.0))
    return hybrid_from_nastran(
        path(src.f06), interface_grid=src.interface_grid, units=units, zeta=src.zeta, bdf=path(src.bdf),
        punch=path(src.punch), mass_matrix=src.mass_matrix, n_modes=src.n_modes, subcase=src.subcase,
        wtmass=src.wtmass, name=name, require_clamped_interface=src.require_clamped_interface,
        interface_mass=src.interface_mass)


# --------------------------------------------------------------------------------------------
# Rebuilding a deck with the structures elements (frames of bars and beams; flat plates as
# thin solids), to check the elements against a Nastran run.
# --------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class DeckRebuild:
    """Stiffness and mass of a deck rebuilt with the structures elements, SI, constraints applied.

    Attributes
    ----------
    K, M : scipy.sparse.csr_matrix
        (d, d) csr stiffness (N/m, N, N m blocks) and mass on the kept DOFs.
    dofs : ndarray, shape (d, 2)
        int, what each kept DOF is: (grid id, component 1..6) for grid DOFs, and
        (-1 - node index, 1..3) for translations of solid nodes (:attr:`mesh`).
    mesh : SolidMesh or None
        the solid mesh of a plate rebuild (``None`` for a frame).
    expand : scipy.sparse.csr_matrix or None
        (3 n_nodes, d) csr, the kept DOFs to the solid's nodal DOFs (``None`` for a frame).
    assumptions : tuple of str
        how the deck was mapped (elements, mass model, constraints, units).
    """

    K: sp.csr_matrix
    M: sp.csr_matrix
    dofs: np.ndarray
    mesh: SolidMesh | None
    expand: sp.csr_matrix | None
    assumptions: tuple[str, ...]

    @property
    def n_dof(self) -> int:
        """Number of kept DOFs."""
        return int(self.K.shape[0])

    def frequencies_hz(self, n_modes: int) -> np.ndarray:
        """The ``n_modes`` lowest natural frequencies, Hz (ascending).

        A singular mass (lumped bar masses carry no bending rotary inertia, as Nastran's)
        is handled: up to 3000 DOFs the dense problem ``M x = (1 / omega^2) K x`` is solved;
        above, NGSolve's sparse Cholesky of K drives shift-invert Lanczos about 0.

        Parameters
        ----------
        n_modes : int
            the number of frequencies.

        Returns
        -------
        ndarray, shape (n_modes,)
            the frequencies, Hz, ascending.
        """
        if not 1 <= int(n_modes) <= self.n_dof:
            raise StructuresInputError(f"n_modes = {n_modes!r} outside 1..{self.n_dof}")
        if self.n_dof <= 3000:
            mu = sla.eigh(self.M.toarray(), self.K.toarray(), eigvals_only=True)
            mu = mu[mu > 1e-12 * mu.max()]
            omega = np.sort(1.0 / np.sqrt(mu))
            if omega.size < n_modes:
                raise StructuresInputError(f"only {omega.size} modes have mass; n_modes = {n_modes}")
            return omega[:n_modes] / (2.0 * np.pi)
        solve = cholesky_solver(self.K)
        op = spla.LinearOperator(self.K.shape, matvec=solve, dtype=float)
        lam = spla.eigsh(self.K, k=int(n_modes), M=self.M, sigma=0.0, which="LM", OPinv=op,
                         return_eigenvectors=False)
        return np.sqrt(np.sort(lam)) / (2.0 * np.pi)


def _stress_scale(u: NastranUnits) -> float:
    """Pa per stress unit of the run: mass / (length time^2)."""
    return u.mass_kg / (u.length_m * u.time_s ** 2)


def _case_spc_set(deck: BdfModel) -> int | None:
    """The SPC set selected in the deck's case control (the first ``SPC = n``), else None."""
    for line in deck.case_control:
        text = line.split("$", 1)[0].replace(" ", "").upper()
        if text.startswith("SPC="):
            try:
                return int(text[4:])
            except ValueError:
                raise NastranDataError(f"{deck.path}: case-control line {line.strip()!r}: SPC set is not an integer") from None
    return None


def spc_components(deck: BdfModel, spc_set: int | None = None) -> dict[int, str]:
    """The constrained components of every grid: the SPC / SPC1 entries of one set plus
    the GRID permanent constraints (PS field).

    Parameters
    ----------
    deck : BdfModel
        the deck.
    spc_set : int or None, optional
        the SPC set id (default: the case control's ``SPC = n``; with no such line,
        the only set of the deck; several sets and no choice is an error).

    Returns
    -------
    dict[int, str]
        {grid id: sorted digits, e.g. "12345"}; grids without constraint are absent.
    """
    sets = sorted({c.sid for c in deck.constraints if c.type in ("SPC", "SPC1")})
    sid = spc_set if spc_set is not None else _case_spc_set(deck)
    if sid is None:
        if len(sets) > 1:
            raise NastranDataError(f"{deck.path}: SPC sets {sets} and no SPC = n in case control: give spc_set")
        sid = sets[0] if sets else None
    elif sid not in sets:
        hint = " (SPCADD, which combines sets, is not read)" if "SPCADD" in deck.unsupported else ""
        raise NastranDataError(f"{deck.path}: SPC set {sid} is not in the deck (sets {sets}){hint}")
    out: dict[int, set[str]] = {}
    for c in deck.constraints:
        if c.type in ("SPC", "SPC1") and c.sid == sid:
            out.setdefault(c.grid, set()).update(c.components)
    for g in deck.grids.values():
        if g.ps:
            out.setdefault(g.id, set()).update(g.ps)
    return {g: "".join(sorted(v)) for g, v in sorted(out.items()) if v}


def _beam_section(deck: BdfModel, e, u: NastranUnits, lumped: bool) -> BeamSection:
    p = deck.property_of(e.id, e.pid)
    if p.type not in ("PBAR", "PBARL", "PBEAM", "PBEAML"):
        raise NastranDataError(f"{deck.path}: {e.type} {e.id}: property {p.type} {p.id} is not a bar/beam property")
    if p.I12 != 0.0:
        raise NastranDataError(f"{deck.path}: property {p.id}: I12 = {p.I12:g} (unsymmetric section) is not rebuilt")
    try:
        mat = deck.materials[p.mid]
    except KeyError:
        raise NastranDataError(f"{deck.path}: property {p.id} refers to undefined material {p.mid}") from None
    L2, L4 = u.length_m ** 2, u.length_m ** 4
    pa = _stress_scale(u)
    A = p.A * L2
    # Nastran's lumped mass (no COUPMASS): a CBAR carries no torsional inertia, a CBEAM
    # rho (I1 + I2) L / 2 about its axis at each end (nastran_io.modal.lumped_mass_matrix)
    ip = 0.0 if (lumped and e.type == "CBAR") else None
    w = deck.wtmass
    return BeamSection(
        A, p.I2 * L4, p.I1 * L4, p.J * L4, mat.E * pa, mat.G * pa,
        mat.rho * w * u.mass_kg / u.length_m ** 3, nsm_kg_m=p.nsm * w * u.mass_kg / u.length_m, ip_m4=ip,
        # transverse shear stiffness K1 A G in plane 1 (shear along y_e, with I1) and K2 A G in
        # plane 2 (QRG PBAR remark 4); None: no shear flexibility
        shear_area_y_m2=None if p.k1 is None else p.k1 * A,
        shear_area_z_m2=None if p.k2 is None else p.k2 * A)


def frame_from_deck(deck: BdfModel, units: NastranUnits | str, *, spc_set: int | None = None) -> DeckRebuild:
    """Rebuild a deck of CBAR / CBEAM elements and CONM2 masses with :mod:`structures.beam`.

    Bars and beams: the shear-deformable frame element with the property's K1 / K2 shear
    areas (:attr:`nastran_io.bdf.Property.k1`), orientation vector or G0 of the card (no
    offsets, no pin flags); mass: Nastran's default lumped mass, or with PARAM COUPMASS > 0
    the consistent Euler-Bernoulli mass (an approximation of Nastran's coupled bar mass).
    CONM2: rigid 6x6 mass with offset and inertia. Constraints: :func:`spc_components`;
    grids with neither element nor mass are dropped (as AUTOSPC does).

    Parameters
    ----------
    deck : BdfModel
        the deck (``read_bdf``).
    units : NastranUnits or str
        the deck's units (:class:`NastranUnits` or preset name).
    spc_set : int or None, optional
        SPC set id (default: the case control's).

    Returns
    -------
    DeckRebuild
        DeckRebuild with 6 DOF a grid.

    Raises
    ------
    NastranDataError
        On elements other than CBAR / CBEAM (CROD, shells, solids), RBE2, unsymmetric
        sections, or undefined grids, properties and materials.
    """
    u = NastranUnits.preset(units) if isinstance(units, str) else units
    others = sorted({e.type for e in deck.elements.values()} - {"CBAR", "CBEAM"})
    if others or deck.rbe2:
        raise NastranDataError(f"{deck.path}: frame_from_deck rebuilds CBAR / CBEAM and CONM2 only; "
                               f"the deck also has {others + (['RBE2'] if deck.rbe2 else [])}")
    coup = deck.params.get("COUPMASS")
    lumped = not (coup and coup[0] and nastran_float(coup[0]) > 0)
    used = sorted({g for e in deck.elements.values() for g in e.nodes} | {m.grid for m in deck.masses.values()})
    ids, xyz = deck.grids_basic(used)
    index = {int(g): k for k, g in enumerate(ids)}
    elems, secs, oris = [], [], []
    for e in sorted(deck.elements.values(), key=lambda e: e.id):
        a, b = e.nodes
        if e.g0 is not None:
            v = deck.grid_basic(e.g0) - deck.grid_basic(a)
        elif e.orientation is not None:
            v = deck.displacement_axes(a) @ np.asarray(e.orientation, float)
        else:
            raise NastranDataError(f"{deck.path}: {e.type} {e.id} has no orientation vector")
        elems.append((index[a], index[b]))
        secs.append(_beam_section(deck, e, u, lumped))
        oris.append(v)
    fm = assemble_frame(xyz * u.length_m, elems, secs, oris, lumped=lumped)
    K, M = fm.K.tolil(), fm.M.tolil()
    w = deck.wtmass
    for cm in deck.masses.values():
        k = index[cm.grid]
        if cm.cid == -1:
            off, A = np.asarray(cm.offset, float) - xyz[k], np.eye(3)
        else:
            A = deck.coord(cm.cid).axes
            off = A @ np.asarray(cm.offset, float)
        M[6 * k:6 * k + 6, 6 * k:6 * k + 6] = M[6 * k:6 * k + 6, 6 * k:6 * k + 6].toarray() + point_mass_matrix(
            cm.mass * w * u.mass_kg, off * u.length_m, A @ cm.inertia @ A.T * w * u.mass_kg * u.length_m ** 2)
    spc = spc_components(deck, spc_set)
    dofs = np.array([(int(g), c) for g in ids for c in range(1, 7)], dtype=int)
    fixed = np.zeros(dofs.shape[0], bool)
    for g, comps in spc.items():
        if g in index:
            if deck.grids[g].cd != 0:
                raise NastranDataError(f"{deck.path}: grid {g} is constrained in its displacement frame "
                                       f"{deck.grids[g].cd}: not rebuilt")
            for ch in comps:
                fixed[6 * index[g] + int(ch) - 1] = True
    keep = np.flatnonzero(~fixed)
    K, M = K.tocsr()[keep][:, keep], M.tocsr()[keep][:, keep]
    notes = (u.describe(), f"WTMASS = {w:g}",
             "CBAR/CBEAM: structures.beam shear-deformable frame element (Przemieniecki), K1/K2 shear areas",
             "mass: Nastran lumped (CBAR translational, CBEAM + torsional inertia), CONM2 rigid" if lumped
             else "mass: consistent Euler-Bernoulli (PARAM COUPMASS), CONM2 rigid",
             f"constraints {spc}; grids without element or mass dropped ({len(deck.grids) - len(ids)})")
    return DeckRebuild(K, M, dofs[keep], None, None, notes)


def _free_edges(elements) -> dict[tuple[int, int], int]:
    """Shell edges that belong to one element only: {(grid a, grid b) sorted: element id}."""
    count: dict[tuple[int, int], list[int]] = {}
    for e in elements:
        k = len(e.nodes)
        for i in range(k):
            key = tuple(sorted((e.nodes[i], e.nodes[(i + 1) % k])))
            count.setdefault(key, []).append(e.id)
    return {k: v[0] for k, v in count.items() if len(v) == 1}


def plate_solid_from_deck(deck: BdfModel, units: NastranUnits | str, *, maxh_m: float,
                          spc_set: int | None = None) -> DeckRebuild:
    """Rebuild a flat plate of CQUAD4 / CTRIA3 shells as a thin solid (:func:`structures.solid.mesh_flat_plate`).

    The mapping from the shell deck to the solid:

    * geometry: one prism per shell element, of the PSHELL thickness T, on the elements'
      plane (mid-surface), glued into one conforming solid of quadratic tetrahedra;
    * corner thicknesses (CQUAD4 / CTRIA3 T1..T4, TFLAG): each element keeps the prism of
      thickness T with an equivalent material: ``E (t_b / T)^3`` so that its bending
      stiffness is that of the mean ``t_b^3`` of the interpolated thickness, and density
      ``rho t_m / T`` with ``t_m`` the mean thickness, so that its mass is exact (membrane
      and transverse-shear stiffness of tapered elements are then not exact; they hardly
      enter the bending modes of a thin plate);
    * material: MAT1 E, nu, rho x WTMASS (PSHELL NSM added to the density); PSHELL must
      have MID2 = MID1 and 12I/T^3 = 1;
    * constraints (:func:`spc_components`): a shell grid has six DOFs, a solid node three.
      Every free edge of the shell mesh (an edge of one element only) with an end grid
      constrained in a component 1-5 is kept as the shell edge it is: the solid nodes on
      that edge's side face follow the edge's kinematics, displacement linear along the
      edge between its two end grids and each through-thickness fibre rigid
      (``u = sum_a N_a (u_a + theta_a x (x - x_a))``), the end grids keeping six DOFs;
      the deck's constrained components are then removed from those grid DOFs. So a root
      clamped at some grids is clamped exactly as the shell edge is, grids left free by
      the deck stay free. A constraint on component 6 only (the drilling rotation, which a
      solid does not have) is not mapped; a translational constraint on a grid that is not
      on a free edge is refused.

    Parameters
    ----------
    deck : BdfModel
        the deck (flat plate of CQUAD4 / CTRIA3 with PSHELL, MAT1).
    units : NastranUnits or str
        the deck's units.
    maxh_m : float
        largest element size passed to netgen, m.
    spc_set : int or None, optional
        SPC set id (default: the case control's).

    Returns
    -------
    DeckRebuild
        DeckRebuild with the solid nodes' translations and the edge grids' DOFs; its mass is
        the consistent mass of the solid.

    Raises
    ------
    NastranDataError, SolidError (both ValueError).
    """
    u = NastranUnits.preset(units) if isinstance(units, str) else units
    shells = sorted((e for e in deck.elements.values() if e.type in ("CQUAD4", "CTRIA3")), key=lambda e: e.id)
    others = sorted({e.type for e in deck.elements.values()} - {"CQUAD4", "CTRIA3"})
    if not shells or others or deck.masses or deck.rbe2:
        raise NastranDataError(f"{deck.path}: plate_solid_from_deck rebuilds decks of CQUAD4 / CTRIA3 only "
                               f"(found {len(shells)} shells and {others + (['CONM2'] if deck.masses else [])}"
                               f"{' RBE2' if deck.rbe2 else ''})")
    w, L, pa = deck.wtmass, u.length_m, _stress_scale(u)
    facets, t_geo, mats = [], [], []
    base_mat = None
    for e in shells:
        p = deck.properties.get(e.pid)
        if p is None or p.type != "PSHELL":
            raise NastranDataError(f"{deck.path}: shell {e.id}: property {e.pid} is not a PSHELL")
        if p.mid2 != p.mid or p.bending_ratio != 1.0:
            raise NastranDataError(f"{deck.path}: PSHELL {p.id}: MID2 = {p.mid2} and 12I/T^3 = {p.bending_ratio:g}; "
                                   f"only a homogeneous plate (MID2 = MID1, 12I/T^3 = 1) is rebuilt")
        mat = deck.materials.get(p.mid)
        if mat is None:
            raise NastranDataError(f"{deck.path}: PSHELL {p.id} refers to undefined material {p.mid}")
        P = np.array([deck.grid_basic(g) for g in e.nodes])
        T = p.t
        t_m, t3 = shell_thickness_means(P, shell_corner_thickness(deck, e))
        t_b = t3 ** (1.0 / 3.0)
        rho_si = (mat.rho * t_m + p.nsm) / T * w * u.mass_kg / L ** 3
        facets.append(P * L)
        t_geo.append(T * L)
        mats.append(SolidMaterial(float(mat.E * pa * (t_b / T) ** 3), float(mat.nu), float(rho_si)))
        base_mat = mat
    spc = spc_components(deck, spc_set)
    clamped = {g for g, c in spc.items() if set(c) & set("12345")}
    shell_grids = {g for e in shells for g in e.nodes}
    edges = [k for k in _free_edges(shells) if k[0] in clamped or k[1] in clamped]
    on_edge = {g for k in edges for g in k}
    for g in sorted(clamped):
        if g in shell_grids and g not in on_edge:
            raise NastranDataError(f"{deck.path}: grid {g} is constrained ({spc[g]}) but is not on a free edge "
                                   "of the plate: only edge constraints are mapped to the solid")
    sm = mesh_flat_plate(facets, np.array(t_geo), mats, maxh_m)
    X = sm.nodes_m
    n_nodes = X.shape[0]
    _, normal = _plate_normal(facets)
    size = float(np.ptp(X, axis=0).max())
    edge_grids = sorted(on_edge)
    gpos = {g: k for k, g in enumerate(edge_grids)}
    gxyz = {g: deck.grid_basic(g) * L for g in edge_grids}
    # solid nodes on the side faces of the constrained free edges
    tied: dict[int, tuple[int, int, float]] = {}
    tol = 1e-6 * size
    for a, b in edges:
        xa, xb = gxyz[a], gxyz[b]
        d = xb - xa
        s = (X - xa) @ d / float(d @ d)
        r = X - xa - s[:, None] * d
        r_in = r - (r @ normal)[:, None] * normal
        hit = np.flatnonzero((np.linalg.norm(r_in, axis=1) <= tol) & (s >= -1e-9) & (s <= 1 + 1e-9))
        for i in hit:
            tied.setdefault(int(i), (a, b, float(np.clip(s[i], 0.0, 1.0))))
    free_nodes = np.array(sorted(set(range(n_nodes)) - set(tied)), dtype=int)
    n_solid = 3 * free_nodes.size
    n_red = n_solid + 6 * len(edge_grids)
    rows, cols, vals = [], [], []
    for k, i in enumerate(free_nodes):
        for c in range(3):
            rows.append(3 * i + c)
            cols.append(3 * k + c)
            vals.append(1.0)
    for i, (a, b, s) in tied.items():
        for g, N in ((a, 1.0 - s), (b, s)):
            if N == 0.0:
                continue
            base = n_solid + 6 * gpos[g]
            A = deck.displacement_axes(g)     # grid DOFs in its displacement frame
            S = skew3(X[i] - gxyz[g])         # theta x r = -S theta
            Tt, Tr = N * A, -N * S @ A
            for c in range(3):
                for d in range(3):
                    if Tt[c, d] != 0.0:
                        rows.append(3 * i + c); cols.append(base + d); vals.append(Tt[c, d])  # noqa: E702
                    if Tr[c, d] != 0.0:
                        rows.append(3 * i + c); cols.append(base + 3 + d); vals.append(Tr[c, d])  # noqa: E702
    Tm = sp.csr_matrix((vals, (rows, cols)), shape=(3 * n_nodes, n_red))
    fixed = np.zeros(n_red, bool)
    for g in edge_grids:
        for ch in spc.get(g, ""):
            fixed[n_solid + 6 * gpos[g] + int(ch) - 1] = True
    keep = np.flatnonzero(~fixed)
    Tm = Tm[:, keep].tocsr()
    K = (Tm.T @ sm.K @ Tm).tocsr()
    M = (Tm.T @ sm.M @ Tm).tocsr()
    labels = np.array([(-1 - int(i), c + 1) for i in free_nodes for c in range(3)]
                      + [(g, c) for g in edge_grids for c in range(1, 7)], dtype=int).reshape(-1, 2)[keep]
    dropped = sorted(g for g in spc if g not in on_edge)
    notes = (u.describe(), f"WTMASS = {w:g}",
             f"thin solid of quadratic tetrahedra from {len(shells)} shells: {sm.description}",
             f"MAT1 {base_mat.id}: E, nu = {base_mat.nu:.6g}, rho x WTMASS; corner thicknesses by an "
             "equivalent material per element (bending t^3 mean, mass t mean)",
             f"constrained free edges {edges}: side-face nodes follow the shell edge (linear along the edge, "
             f"rigid fibres), grid DOFs kept at {edge_grids}, deck constraints applied on them",
             f"constraints not mapped (drilling rotation only or not on a constrained edge): grids {dropped}",
             "consistent solid mass (a Nastran run with PARAM COUPMASS has a coupled mass; without, lumped)",
             "ASET / Guyan reduction of the run, if any, is not reproduced")
    return DeckRebuild(K, M, labels, sm, Tm, notes)


def _plate_normal(facets) -> tuple[np.ndarray, np.ndarray]:
    pts = np.vstack(facets)
    c = pts.mean(axis=0)
    n = np.linalg.svd(pts - c, full_matrices=False)[2][2]
    return c, n
