"""Result objects of the f06 reader (frozen, arrays read-only).

Units: every value is as printed in the f06, in the run's consistent units, except the
grid point weight generator (GPWG / WEIGHT CHECK) output, which Nastran prints with
PARAM,WTMASS divided out (mass in the deck's mass units). ``units`` attributes say so;
conversion to SI is done by the caller with :class:`nastran_io.units.NastranUnits`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import NastranDataError, NastranError

__all__ = [
    "EigenvalueTable", "Eigenvectors", "GridPointWeight", "ModalTable", "MeffMass",
    "ComplexEigenvalues", "F06Result",
]


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        a.setflags(write=False)


@dataclass(frozen=True)
class EigenvalueTable:
    """A ``R E A L   E I G E N V A L U E S`` table (all its pages).

    Attributes
    ----------
    superelement, subcase : the page-header context (0 and 1 when not printed).
    augmentation : ``"before"`` / ``"after"`` augmentation of residual vectors, or ``""``.
    mode, extraction_order : (N,) int.
    eigenvalue : (N,) (rad/s)^2; radians : (N,) rad/s; cycles : (N,) Hz.
    generalized_mass, generalized_stiffness : (N,), run units (0.0 for modes without vectors).
    line : line of the table title.
    """

    superelement: int
    subcase: int
    augmentation: str
    mode: np.ndarray
    extraction_order: np.ndarray
    eigenvalue: np.ndarray
    radians: np.ndarray
    cycles: np.ndarray
    generalized_mass: np.ndarray
    generalized_stiffness: np.ndarray
    line: int
    units: str = "eigenvalue (rad/s)^2, radians rad/s, cycles Hz, generalized mass in run mass units"

    def __post_init__(self) -> None:
        _frozen(self.mode, self.extraction_order, self.eigenvalue, self.radians, self.cycles,
                self.generalized_mass, self.generalized_stiffness)

    @property
    def n_modes(self) -> int:
        """Number of modes in the table."""
        return int(self.mode.size)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """The CYCLES column (Hz), as printed."""
        return self.cycles


@dataclass(frozen=True)
class Eigenvectors:
    """The ``R E A L   E I G E N V E C T O R`` blocks of one subcase.

    Attributes
    ----------
    superelement, subcase : page-header context.
    mode : (N,) mode numbers, in the order printed.
    eigenvalue, cycles : (N,) as printed above each vector.
    grid_ids : (n,) grid ids (in the order of the first vector).
    values : (N, n, 6) T1 T2 T3 R1 R2 R3 in each grid's displacement frame (NaN where a
        vector does not list a grid).
    scalar_ids : (s,) scalar/extra point ids (the values of one printed line are taken
        as consecutive ids); scalar_values : (N, s).
    """

    superelement: int
    subcase: int
    mode: np.ndarray
    eigenvalue: np.ndarray
    cycles: np.ndarray
    grid_ids: np.ndarray
    values: np.ndarray
    scalar_ids: np.ndarray
    scalar_values: np.ndarray
    line: int
    units: str = "as printed (normalisation of the run: MASS, MAX or POINT)"

    def __post_init__(self) -> None:
        _frozen(self.mode, self.eigenvalue, self.cycles, self.grid_ids, self.values,
                self.scalar_ids, self.scalar_values)

    @property
    def n_modes(self) -> int:
        """Number of vectors."""
        return int(self.mode.size)

    def grid_index(self, grid: int) -> int:
        """Column of ``grid`` in ``values``; ``NastranDataError`` when it is not printed."""
        hit = np.flatnonzero(self.grid_ids == grid)
        if hit.size == 0:
            raise NastranDataError(f"grid {grid} is not in the eigenvectors of subcase {self.subcase}")
        return int(hit[0])


@dataclass(frozen=True)
class GridPointWeight:
    """GRID POINT WEIGHT GENERATOR or WEIGHT CHECK output.

    Attributes
    ----------
    kind : ``"GRID POINT WEIGHT GENERATOR"`` or ``"WEIGHT CHECK"``.
    reference_point : grid id of the reference point (0: basic origin).
    M0 : (6, 6) rigid-body mass matrix about the reference point, basic frame, with
        WTMASS divided out (deck mass units).
    S : (3, 3) transformation to the mass axis system.
    direction_mass : (3,) mass in directions X, Y, Z of S.
    direction_cg : (3, 3) row k: the X-, Y-, Z-C.G. printed for direction k.
    I_S : (3, 3) inertia about the centre of gravity in S; I_Q : (3,) principal; Q : (3, 3).
    """

    kind: str
    reference_point: int
    M0: np.ndarray
    S: np.ndarray
    direction_mass: np.ndarray
    direction_cg: np.ndarray
    I_S: np.ndarray
    I_Q: np.ndarray
    Q: np.ndarray
    superelement: int
    subcase: int
    line: int
    units: str = "deck units, WTMASS divided out (multiply by WTMASS for run mass units)"

    def __post_init__(self) -> None:
        _frozen(self.M0, self.S, self.direction_mass, self.direction_cg, self.I_S, self.I_Q, self.Q)

    @property
    def mass(self) -> float:
        """Total mass M0[0, 0], deck mass units (WTMASS divided out)."""
        return float(self.M0[0, 0])

    @property
    def cg_from_reference(self) -> np.ndarray:
        """Centre of gravity relative to the reference point (3,), from M0, deck length units."""
        m = self.mass
        if m <= 0.0:
            raise NastranDataError("GPWG mass is not positive: no centre of gravity")
        return np.array([self.M0[1, 5], -self.M0[0, 5], self.M0[0, 4]]) / m


@dataclass(frozen=True)
class ModalTable:
    """One MEFFMASS table: mode (N,), frequency_hz (N,), values (N, 6) for T1..R3."""

    title: str
    mode: np.ndarray
    frequency_hz: np.ndarray
    values: np.ndarray
    line: int

    def __post_init__(self) -> None:
        _frozen(self.mode, self.frequency_hz, self.values)


@dataclass(frozen=True)
class MeffMass:
    """MEFFMASS output of one subcase (tables as printed, about the GRDPNT reference point).

    ``participation_factors`` is Gamma = m_gen^-1 Phi^T M D (MSC definition), so the
    mass-normalised factors are ``Gamma * sqrt(m_gen)``; ``effective_mass`` (Gamma^2 m_gen,
    possibly with WTMASS divided out) serves to check that normalisation.
    """

    superelement: int
    subcase: int
    participation_factors: ModalTable | None
    effective_mass: ModalTable | None
    effective_mass_fraction: ModalTable | None


@dataclass(frozen=True)
class ComplexEigenvalues:
    """A ``C O M P L E X   E I G E N V A L U E   S U M M A R Y`` table."""

    superelement: int
    subcase: int
    root: np.ndarray
    extraction_order: np.ndarray
    real: np.ndarray
    imag: np.ndarray
    cycles: np.ndarray
    damping: np.ndarray
    line: int

    def __post_init__(self) -> None:
        _frozen(self.root, self.extraction_order, self.real, self.imag, self.cycles, self.damping)


@dataclass(frozen=True)
class F06Result:
    """Everything read from one f06 file.

    Attributes
    ----------
    path : the file.
    flavour : ``"MSC"``, ``"NX"`` (NX Nastran and Simcenter Nastran) or ``"unknown"``.
    product : the product name as printed (``"Simcenter Nastran"``, ``"MSC/NASTRAN"``...).
    version : version as printed in the banner, else the page-header date stamp.
    eigenvalues, eigenvectors, gpwg, meffmass, complex_eigenvalues : the blocks read.
    bulk_echo : lines of the SORTED BULK DATA ECHO (card text), if printed.
    blocks_seen : names of every titled block met, in order of first appearance.
    blocks_read : the subset that was parsed (others were skipped).
    complete : False when this is the part read before a parse error (``error`` set).
    """

    path: str
    flavour: str
    product: str
    version: str
    eigenvalues: tuple[EigenvalueTable, ...]
    eigenvectors: tuple[Eigenvectors, ...]
    gpwg: tuple[GridPointWeight, ...]
    meffmass: tuple[MeffMass, ...]
    complex_eigenvalues: tuple[ComplexEigenvalues, ...]
    bulk_echo: tuple[str, ...]
    blocks_seen: tuple[str, ...]
    blocks_read: tuple[str, ...]
    n_lines: int
    complete: bool = True
    error: Exception | None = field(default=None, compare=False)

    @property
    def wtmass(self) -> float | None:
        """PARAM WTMASS from the sorted bulk echo: its value, 1.0 (Nastran default) when the echo
        has no PARAM WTMASS, None when no echo was printed (then the deck must say)."""
        if not self.bulk_echo:
            return None
        from .bdf import parse_bdf_lines  # local: results stay importable without the deck reader

        params = [line for line in self.bulk_echo if line[:5].upper() == "PARAM"]
        return parse_bdf_lines(params, f"{self.path} (echo PARAM cards)").wtmass

    def subcase_ids(self) -> list[tuple[int, int]]:
        """(superelement, subcase) pairs with real eigenvalues, in order of appearance."""
        out: list[tuple[int, int]] = []
        for t in self.eigenvalues:
            if (t.superelement, t.subcase) not in out:
                out.append((t.superelement, t.subcase))
        return out

    def modes(self, subcase: int | None = None, superelement: int | None = None) -> EigenvalueTable:
        """The final real-eigenvalue table of a subcase.

        With several tables for the subcase (residual-vector augmentation), the last one
        printed (after augmentation) is returned. Defaults: the last subcase of the
        residual structure (superelement 0) when present, else the last table.
        """
        tables = [t for t in self.eigenvalues
                  if (subcase is None or t.subcase == subcase)
                  and (superelement is None or t.superelement == superelement)]
        if superelement is None and subcase is None:
            residual = [t for t in tables if t.superelement == 0]
            tables = residual or tables
        if not tables:
            raise NastranDataError(
                f"{self.path}: no REAL EIGENVALUES table for subcase {subcase}, superelement "
                f"{superelement} (have {self.subcase_ids()})")
        return tables[-1]

    def vectors(self, subcase: int | None = None, superelement: int | None = None) -> Eigenvectors:
        """The real eigenvectors of a subcase (same defaults as :meth:`modes`)."""
        vecs = [v for v in self.eigenvectors
                if (subcase is None or v.subcase == subcase)
                and (superelement is None or v.superelement == superelement)]
        if superelement is None and subcase is None:
            residual = [v for v in vecs if v.superelement == 0]
            vecs = residual or vecs
        if not vecs:
            raise NastranDataError(f"{self.path}: no REAL EIGENVECTOR output for subcase {subcase}")
        return vecs[-1]

    def weight(self) -> GridPointWeight:
        """The last grid point weight (GPWG or WEIGHT CHECK) output."""
        if not self.gpwg:
            raise NastranDataError(f"{self.path}: no GRID POINT WEIGHT GENERATOR / WEIGHT CHECK output")
        return self.gpwg[-1]

    def meff(self, subcase: int | None = None) -> MeffMass | None:
        """MEFFMASS output for a subcase (last one when None), or None when absent."""
        hits = [m for m in self.meffmass if subcase is None or m.subcase == subcase]
        return hits[-1] if hits else None

    def summary(self) -> dict:
        """A JSON-ready summary (used by the command line)."""
        subcases = []
        for t in self.eigenvalues:
            n_vec = sum(v.n_modes for v in self.eigenvectors
                        if v.subcase == t.subcase and v.superelement == t.superelement)
            subcases.append({
                "id": t.subcase, "superelement": t.superelement, "augmentation": t.augmentation,
                "n_modes": t.n_modes, "frequencies_hz": [float(x) for x in t.cycles],
                "n_eigenvectors": n_vec,
            })
        out: dict = {
            "file": self.path, "flavour": self.flavour, "product": self.product,
            "version": self.version, "subcases": subcases, "meffmass": bool(self.meffmass),
            "complex_roots": sum(int(c.root.size) for c in self.complex_eigenvalues),
            "blocks_seen": list(self.blocks_seen), "blocks_read": list(self.blocks_read),
            "complete": self.complete,
        }
        try:
            out["wtmass_from_echo"] = self.wtmass
        except NastranError as exc:  # a damaged echo: say so, the rest of the summary stands
            out["wtmass_from_echo"] = f"unreadable: {exc}"
        if self.gpwg:
            w = self.gpwg[-1]
            out["gpwg"] = {
                "kind": w.kind, "mass": w.mass, "reference_point": w.reference_point,
                "center_of_gravity": [float(x) for x in w.cg_from_reference] if w.mass > 0 else None,
                "units": w.units,
            }
        return out
