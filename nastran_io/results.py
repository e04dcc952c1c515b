"""Result objects of the f06 reader (frozen, arrays read-only).

Units: every value is as printed in the f06, in the run's consistent units, except the
grid point weight generator (GPWG / WEIGHT CHECK) output, which Nastran prints with
PARAM,WTMASS divided out (mass in the deck's mass units). ``units`` attributes say so;
conversion to SI is done by the caller with :class:`nastran_io.units.NastranUnits`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mbs_io import read_only

from .errors import NastranDataError, NastranError

__all__ = [
    "EigenvalueTable", "Eigenvectors", "GridPointWeight", "ModalTable", "MeffMass",
    "ComplexEigenvalues", "F06Result",
]


def _frozen(*arrays: np.ndarray) -> None:
    for a in arrays:
        read_only(a, None, copy=False)


@dataclass(frozen=True)
class EigenvalueTable:
    """A ``R E A L   E I G E N V A L U E S`` table (all its pages).

    Attributes
    ----------
    superelement, subcase : int
        the page-header context (0 and 1 when not printed).
    augmentation : str
        ``"before"`` / ``"after"`` augmentation of residual vectors, or ``""``.
    subtitle : str
        the parenthesised line under the title, its words (``"BEFORE AUGMENTATION OF
        RESIDUAL VECTORS"``, ``"ACTUAL MODES USED IN THE DYNAMIC ANALYSIS"`` in SOL 145/146:
        the modes kept of those computed), or ``""``.
    mode, extraction_order : ndarray, shape (N,)
        int.
    eigenvalue : ndarray, shape (N,)
        (rad/s)^2.
    radians : ndarray, shape (N,)
        rad/s.
    cycles : ndarray, shape (N,)
        Hz.
    generalized_mass, generalized_stiffness : ndarray
        (N,), run units (0.0 for modes without vectors).
    line : int
        line of the table title.
    units : str
        the units of the columns.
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
    subtitle: str = ""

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
    superelement, subcase : int
        page-header context.
    mode : ndarray, shape (N,)
        mode numbers, in the order printed.
    eigenvalue, cycles : ndarray, shape (N,)
        as printed above each vector.
    grid_ids : ndarray, shape (n,)
        grid ids (in the order of the first vector).
    values : ndarray, shape (N, n, 6)
        T1 T2 T3 R1 R2 R3 in each grid's displacement frame (NaN where a
        vector does not list a grid).
    scalar_ids : ndarray, shape (s,)
        scalar/extra point ids (the values of one printed line are taken
        as consecutive ids).
    scalar_values : ndarray, shape (N, s)
        their values.
    line : int
        line of the first vector's title.
    units : str
        the normalisation of the values.
    grid_groups : int
        how many times the subcase's vectors were printed for different grids
        (MSC SOL 145 prints every mode's structural grids, then every mode's aerodynamic
        grids): the groups are joined, their grids in print order.
    matched : str
        how the vectors were matched to an eigenvalue table (the table's superelement,
        subcase and line; said when it is not the vectors' own subcase's).
    matched_table : tuple[int, int, int] or None
        (superelement, subcase, title line) of that table, or None (no table in the file).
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
    grid_groups: int = 1
    matched: str = ""
    matched_table: tuple[int, int, int] | None = None

    def __post_init__(self) -> None:
        _frozen(self.mode, self.eigenvalue, self.cycles, self.grid_ids, self.values,
                self.scalar_ids, self.scalar_values)

    @property
    def n_modes(self) -> int:
        """Number of vectors."""
        return int(self.mode.size)

    def grid_index(self, grid: int) -> int:
        """Column of ``grid`` in ``values``; ``NastranDataError`` when it is not printed.

        Parameters
        ----------
        grid : int
            the grid id.

        Returns
        -------
        int
            its index on the second axis of ``values``.

        Raises
        ------
        NastranDataError
            The grid is not printed.
        """
        hit = np.flatnonzero(self.grid_ids == grid)
        if hit.size == 0:
            raise NastranDataError(f"grid {grid} is not in the eigenvectors of subcase {self.subcase}")
        return int(hit[0])


@dataclass(frozen=True)
class GridPointWeight:
    """GRID POINT WEIGHT GENERATOR or WEIGHT CHECK output (one DOF set).

    Attributes
    ----------
    kind : str
        ``"GRID POINT WEIGHT GENERATOR"`` or ``"WEIGHT CHECK"``.
    reference_point : int
        grid id of the reference point (0: basic origin).
    M0 : ndarray, shape (6, 6)
        rigid-body mass matrix about the reference point, basic frame, with
        WTMASS divided out (deck mass units).
    S : ndarray, shape (3, 3), or None
        transformation to the mass axis system (None for the N, F, A sets of a
        weight check, which print the percent change instead).
    direction_mass : ndarray, shape (3,), or None
        mass in directions X, Y, Z of S (None when not printed).
    direction_cg : ndarray, shape (3, 3), or None
        row k: the X-, Y-, Z-C.G. printed for direction k (or None).
    I_S : ndarray, shape (3, 3), or None
        inertia about the centre of gravity in S (None when not printed).
    I_Q : ndarray, shape (3,), or None
        the principal inertias (None when not printed).
    Q : ndarray, shape (3, 3), or None
        the principal axes (None when not printed).
    superelement, subcase : int
        page-header context.
    line : int
        line of the output's title.
    units : str
        the units of the values.
    dof_set : str or None
        ``DEGREES OF FREEDOM SET = X`` of a weight check (``G``, ``N``, ``F``,
        ``A``, ``V``, ``N+AUTO`` ...), None for the grid point weight generator.
    percent_change : ndarray, shape (6,), or None
        the diagonal of ``CHANGE WITH RESPECT TO G-SET RIGID BODY
        MASS/WEIGHT`` in percent (NaN where the run prints ``.... N/A ....``), or None.
    """

    kind: str
    reference_point: int
    M0: np.ndarray
    S: np.ndarray | None
    direction_mass: np.ndarray | None
    direction_cg: np.ndarray | None
    I_S: np.ndarray | None
    I_Q: np.ndarray | None
    Q: np.ndarray | None
    superelement: int
    subcase: int
    line: int
    units: str = "deck units, WTMASS divided out (multiply by WTMASS for run mass units)"
    dof_set: str | None = None
    percent_change: np.ndarray | None = None

    def __post_init__(self) -> None:
        _frozen(*(a for a in (self.M0, self.S, self.direction_mass, self.direction_cg, self.I_S,
                              self.I_Q, self.Q, self.percent_change) if a is not None))

    @property
    def is_g_set(self) -> bool:
        """True for the grid point weight generator and the G-set weight check (the whole model)."""
        return self.dof_set in (None, "G")

    def to_dict(self) -> dict:
        """JSON-ready dict: set, reference point, M O, and the mass, C.G. and percent change
        where printed.

        Returns
        -------
        dict
            the output, JSON-ready.
        """
        out: dict = {"kind": self.kind, "set": self.dof_set or "G", "superelement": self.superelement,
                     "subcase": self.subcase, "reference_point": self.reference_point,
                     "mass_matrix": [[float(x) for x in r] for r in self.M0], "units": self.units}
        if self.direction_mass is not None:
            out["mass"] = [float(x) for x in self.direction_mass]
            out["center_of_gravity"] = [[float(x) for x in r] for r in self.direction_cg]
        if self.percent_change is not None:
            out["percent_change_matrix"] = [[(float(self.percent_change[i]) if self.percent_change[i] == self.percent_change[i]
                                              else None) if i == j else 0.0
                                             for j in range(6)] for i in range(6)]   # None: printed N/A
        return out

    @property
    def translational_masses(self) -> np.ndarray:
        """(3,) the mass in X, Y and Z (deck mass units): the printed direction masses, else
        the translational diagonal of M0."""
        if self.direction_mass is not None:
            return np.asarray(self.direction_mass, dtype=float).copy()
        return np.diag(self.M0)[:3].copy()

    @property
    def mass_same_in_every_direction(self) -> bool:
        """True when X, Y and Z carry the same mass (to print precision): a model with mass in
        some directions only (scalar masses, a planar model) has no single total mass."""
        m = self.translational_masses
        return bool(np.all(np.abs(m - m.max()) <= 2e-6 * abs(m.max())))

    @property
    def mass(self) -> float:
        """Total mass M0[0, 0], deck mass units (WTMASS divided out).

        Raises ``NastranDataError`` when the directions differ (mass in some directions only):
        then :attr:`translational_masses`, :attr:`direction_mass` and :attr:`direction_cg` say
        what the run prints."""
        if not self.mass_same_in_every_direction:
            m = self.translational_masses
            raise NastranDataError(
                f"the weight output (reference point {self.reference_point}, line {self.line}) has mass in some "
                f"directions only (X {m[0]:.6E}, Y {m[1]:.6E}, Z {m[2]:.6E}): no single total mass; use "
                f"translational_masses / direction_cg")
        return float(self.M0[0, 0])

    @property
    def cg_from_reference(self) -> np.ndarray:
        """Centre of gravity relative to the reference point (3,), from M0, deck length units
        (a model with mass in some directions only: :attr:`direction_cg`, per direction)."""
        m = self.mass
        if m <= 0.0:
            raise NastranDataError("GPWG mass is not positive: no centre of gravity")
        return np.array([self.M0[1, 5], -self.M0[0, 5], self.M0[0, 4]]) / m


@dataclass(frozen=True)
class ModalTable:
    """One MEFFMASS table, all its pages joined.

    Attributes
    ----------
    title : str
        ``MODAL PARTICIPATION FACTORS``, ``MODAL EFFECTIVE MASS``, ``MODAL EFFECTIVE
        WEIGHT`` or ``MODAL EFFECTIVE MASS FRACTION``.
    mode : ndarray, shape (N,)
        mode numbers 1..N.
    frequency_hz : ndarray, shape (N,)
        frequencies, Hz, as printed.
    values : ndarray, shape (N, 6)
        T1 T2 T3 R1 R2 R3 (for the fractions: the FRACTION columns of the
        translational and the rotational table side by side).
    line : int
        line of the (first) title.
    total : ndarray, shape (6,), or None
        the printed ``TOTAL`` row (effective mass and weight), else None.
    sums : ndarray, shape (N, 6), or None
        the printed SUM columns (fractions only), else None.
    """

    title: str
    mode: np.ndarray
    frequency_hz: np.ndarray
    values: np.ndarray
    line: int
    total: np.ndarray | None = None
    sums: np.ndarray | None = None

    def __post_init__(self) -> None:
        _frozen(self.mode, self.frequency_hz, self.values,
                *(a for a in (self.total, self.sums) if a is not None))

    @property
    def n_modes(self) -> int:
        """Number of rows (modes)."""
        return int(self.mode.size)


@dataclass(frozen=True)
class MeffMass:
    """MEFFMASS output of one subcase: every table printed, about its reference point.

    Values are as printed, in the run's units (WTMASS applied: the effective masses are
    ``Gamma^2 m_gen`` with the generalised masses of the eigenvalue table; the effective
    weights are the effective masses divided by WTMASS). ``participation_factors`` is
    Gamma = m_gen^-1 Phi^T M D, so the mass-normalised factors are ``Gamma * sqrt(m_gen)``.
    The A-set rigid body mass matrix is the rigid-body mass of the analysis set: it
    excludes the mass on constrained degrees of freedom.

    Attributes
    ----------
    superelement, subcase : int
        page-header context.
    participation_factors, effective_mass, effective_weight, effective_mass_fraction : ModalTable or None
        the tables, None when not printed.
    total_effective_mass_fraction : ndarray, shape (6,), or None
        the total effective mass fraction, or None.
    effective_mass_matrix, a_set_rigid_body_mass_matrix : ndarray, shape (6, 6), or None
        the two matrices, or None.
    reference_point : int or None
        the MEFFMASS reference point when printed: the grid of ``AT REFERENCE POINT n``, 0 for
        ``REFERENCE POINT AT ORIGIN OF BASIC COORDINATE SYSTEM``; else None (PARAM GRDPNT says).
    line : int
        line of the first MEFFMASS table of the subcase.
    """

    superelement: int
    subcase: int
    participation_factors: ModalTable | None
    effective_mass: ModalTable | None
    effective_mass_fraction: ModalTable | None
    effective_weight: ModalTable | None = None
    total_effective_mass_fraction: np.ndarray | None = None
    effective_mass_matrix: np.ndarray | None = None
    a_set_rigid_body_mass_matrix: np.ndarray | None = None
    reference_point: int | None = None
    line: int = 0

    def __post_init__(self) -> None:
        _frozen(*(a for a in (self.total_effective_mass_fraction, self.effective_mass_matrix,
                              self.a_set_rigid_body_mass_matrix) if a is not None))

    @property
    def tables(self) -> tuple[ModalTable, ...]:
        """The per-mode tables printed, in the order PF, EM, EW, fraction."""
        return tuple(t for t in (self.participation_factors, self.effective_mass,
                                 self.effective_weight, self.effective_mass_fraction) if t is not None)

    @property
    def modes(self) -> np.ndarray:
        """(N,) mode numbers of the tables (empty when only the summary is printed)."""
        t = self.tables
        return t[0].mode if t else np.zeros(0, dtype=int)

    @property
    def n_modes(self) -> int:
        """Number of modes of the tables."""
        return int(self.modes.size)

    @property
    def frequencies_hz(self) -> np.ndarray:
        """(N,) FREQUENCY column, Hz as printed."""
        t = self.tables
        return t[0].frequency_hz if t else np.zeros(0)

    @property
    def weight_per_mass(self) -> float | None:
        """1 / WTMASS as the tables print it (effective weight / effective mass), or None
        when either table is missing or all effective masses are zero."""
        if self.effective_mass is None or self.effective_weight is None:
            return None
        m, w = self.effective_mass.values, self.effective_weight.values
        ok = np.abs(m) > 0
        if not np.any(ok):
            return None
        return float(np.median(w[ok] / m[ok]))

    def to_dict(self) -> dict:
        """JSON-ready dict: n_modes, modes, frequencies_hz and every table printed (lists).

        Returns
        -------
        dict
            the output, JSON-ready.
        """
        def mat(a):
            return None if a is None else [[float(x) for x in r] for r in np.atleast_2d(a)]

        out: dict = {"superelement": self.superelement, "subcase": self.subcase,
                     "n_modes": self.n_modes, "modes": [int(m) for m in self.modes],
                     "frequencies_hz": [float(f) for f in self.frequencies_hz],
                     "reference_point": self.reference_point}
        for key, t in (("participation_factors", self.participation_factors),
                       ("effective_mass", self.effective_mass),
                       ("effective_weight", self.effective_weight),
                       ("effective_mass_fraction", self.effective_mass_fraction)):
            if t is not None:
                out[key] = mat(t.values)
                if t.total is not None:
                    out[key + "_total"] = [float(x) for x in t.total]
        if self.total_effective_mass_fraction is not None:
            out["total_effective_mass_fraction"] = [float(x) for x in self.total_effective_mass_fraction]
        if self.effective_mass_matrix is not None:
            out["effective_mass_matrix"] = mat(self.effective_mass_matrix)
        if self.a_set_rigid_body_mass_matrix is not None:
            out["a_set_rigid_body_mass_matrix"] = mat(self.a_set_rigid_body_mass_matrix)
        out["units"] = ("run units, WTMASS applied (effective weight: mass / WTMASS); rotations about "
                        "the reference point, basic frame")
        return out


@dataclass(frozen=True)
class ComplexEigenvalues:
    """A ``C O M P L E X   E I G E N V A L U E   S U M M A R Y`` table.

    Attributes
    ----------
    superelement, subcase : int
        page-header context.
    root, extraction_order : ndarray, shape (N,)
        root numbers and extraction order, int.
    real, imag : ndarray, shape (N,)
        real and imaginary parts of the eigenvalues, as printed.
    cycles : ndarray, shape (N,)
        frequencies, Hz.
    damping : ndarray, shape (N,)
        damping, as printed.
    line : int
        line of the table title.
    """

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
    path : str
        the file.
    flavour : str
        ``"MSC"``, ``"NX"`` (NX Nastran and Simcenter Nastran) or ``"unknown"``.
    product : str
        the product name as printed (``"Simcenter Nastran"``, ``"MSC/NASTRAN"``...).
    version : str
        version as printed in the banner, else the page-header date stamp.
    eigenvalues : tuple of EigenvalueTable
        the real eigenvalue tables read.
    eigenvectors : tuple of Eigenvectors
        the real eigenvectors read.
    gpwg : tuple of GridPointWeight
        every grid point weight generator and weight check output, one entry per DOF set.
    meffmass : tuple of MeffMass
        the MEFFMASS outputs read.
    complex_eigenvalues : tuple of ComplexEigenvalues
        the complex eigenvalue summaries read.
    bulk_echo : tuple of str
        lines of the SORTED BULK DATA ECHO (card text) of the residual structure
        (the echo printed without ``SUPER = n``), if printed.
    bulk_echoes : tuple of tuple[int, tuple of str]
        ((superelement, lines), ...): every sorted bulk echo, one per superelement
        (0 for the residual structure's), in print order.
    blocks_seen : tuple of str
        names of every titled block met, in order of first appearance.
    blocks_read : tuple of str
        the subset that was parsed.
    blocks_skipped : tuple of tuple[str, int]
        (name, first line) of every block met and not read.
    n_lines : int
        lines read.
    complete : bool
        False when this is the part read before a parse error (``error`` set).
    error : Exception or None
        that parse error.
    end_of_job : bool
        True when the ``END OF JOB`` line was read (a run's last line: without
        it the file may be cut after the last block read).
    case_control : tuple of str
        the case-control echo lines (command text), if printed.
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
    blocks_skipped: tuple[tuple[str, int], ...] = ()
    end_of_job: bool = False
    case_control: tuple[str, ...] = ()
    bulk_echoes: tuple[tuple[int, tuple[str, ...]], ...] = ()

    @property
    def wtmass(self) -> float | None:
        """PARAM WTMASS from the sorted bulk echo: its value, 1.0 (Nastran default) when the echo
        has no PARAM WTMASS, None when no echo was printed (then the deck must say)."""
        if not self.bulk_echo:
            return None
        from .bdf import parse_bdf_lines  # local: results stay importable without the deck reader

        params = [line for line in self.bulk_echo if line[:5].upper() == "PARAM"]
        return parse_bdf_lines(params, f"{self.path} (echo PARAM cards)").wtmass

    @property
    def bulk_echo_params_only(self) -> bool:
        """True when the sorted bulk echo holds PARAM cards only (``ECHO = SORT(PARAM)``):
        WTMASS is known but not the geometry nor the constraints."""
        cards = [line for line in self.bulk_echo if line.strip()]
        return bool(cards) and all(line.lstrip()[:5].upper() == "PARAM" for line in cards)

    def subcase_ids(self) -> list[tuple[int, int]]:
        """(superelement, subcase) pairs with real eigenvalues, in order of appearance.

        Returns
        -------
        list[tuple[int, int]]
            the pairs.
        """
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

        Parameters
        ----------
        subcase : int or None, optional
            the subcase id.
        superelement : int or None, optional
            the superelement id.

        Returns
        -------
        EigenvalueTable
            the table.
        """
        tables = [t for t in self.eigenvalues
                  if (subcase is None or t.subcase == subcase)
                  and (superelement is None or t.superelement == superelement)]
        if superelement is None:
            residual = [t for t in tables if t.superelement == 0]
            tables = residual or tables
        if not tables:
            raise NastranDataError(
                f"{self.path}: no REAL EIGENVALUES table for subcase {subcase}, superelement "
                f"{superelement} (have {self.subcase_ids()})")
        return tables[-1]

    def vectors(self, subcase: int | None = None, superelement: int | None = None) -> Eigenvectors:
        """The real eigenvectors of a subcase (same defaults as :meth:`modes`).

        Parameters
        ----------
        subcase : int or None, optional
            the subcase id.
        superelement : int or None, optional
            the superelement id.

        Returns
        -------
        Eigenvectors
            the vectors.
        """
        vecs = [v for v in self.eigenvectors
                if (subcase is None or v.subcase == subcase)
                and (superelement is None or v.superelement == superelement)]
        if superelement is None:
            residual = [v for v in vecs if v.superelement == 0]
            vecs = residual or vecs
        if not vecs:
            raise NastranDataError(f"{self.path}: no REAL EIGENVECTOR output for subcase {subcase}")
        return vecs[-1]

    def weight(self, superelement: int | None = None) -> GridPointWeight:
        """The last whole-model weight output: grid point weight generator, or the G set of a
        weight check (the N, F, A sets are in :meth:`weight_checks`).

        Parameters
        ----------
        superelement : int or None, optional
            the superelement id.

        Returns
        -------
        GridPointWeight
            the output.
        """
        hits = [w for w in self.gpwg if w.is_g_set and (superelement is None or w.superelement == superelement)]
        if superelement is None:
            hits = [w for w in hits if w.superelement == 0] or hits
        if not hits:
            raise NastranDataError(f"{self.path}: no GRID POINT WEIGHT GENERATOR / WEIGHT CHECK (G set) output")
        return hits[-1]

    def weight_checks(self) -> tuple[GridPointWeight, ...]:
        """Every weight output, one entry per DOF set, in print order.

        Returns
        -------
        tuple of GridPointWeight
            the outputs.
        """
        return self.gpwg

    def meff(self, subcase: int | None = None, superelement: int | None = None) -> MeffMass | None:
        """MEFFMASS output for a subcase (default: the last one, of the residual structure
        when it has any), or None when absent.

        Parameters
        ----------
        subcase : int or None, optional
            the subcase id.
        superelement : int or None, optional
            the superelement id.

        Returns
        -------
        MeffMass or None
            the output.
        """
        hits = [m for m in self.meffmass if (subcase is None or m.subcase == subcase)
                and (superelement is None or m.superelement == superelement)]
        if superelement is None:
            hits = [m for m in hits if m.superelement == 0] or hits
        return hits[-1] if hits else None

    def summary(self) -> dict:
        """A JSON-ready summary (used by the command line): per subcase the eigenvalue table
        and its MEFFMASS output (or null), the weight checks, blocks read and skipped.

        Returns
        -------
        dict
            the summary, JSON-ready.
        """
        last_table = {}
        for k, t in enumerate(self.eigenvalues):
            last_table[(t.superelement, t.subcase)] = k
        meff_of = {}
        for m in self.meffmass:
            meff_of[(m.superelement, m.subcase)] = m
        subcases = []
        for k, t in enumerate(self.eigenvalues):
            n_vec = sum(v.n_modes for v in self.eigenvectors
                        if (v.matched_table == (t.superelement, t.subcase, t.line) if v.matched_table
                            else (v.superelement, v.subcase) == (t.superelement, t.subcase)))
            key = (t.superelement, t.subcase)
            m = meff_of.get(key) if last_table[key] == k else None
            subcases.append({
                "id": t.subcase, "superelement": t.superelement, "augmentation": t.augmentation,
                "subtitle": t.subtitle, "n_modes": t.n_modes, "frequencies_hz": [float(x) for x in t.cycles],
                "n_eigenvectors": n_vec, "meffmass": None if m is None else m.to_dict(),
            })
        for key, m in meff_of.items():
            if key not in last_table:  # MEFFMASS without an eigenvalue table of its subcase
                subcases.append({"id": key[1], "superelement": key[0], "augmentation": "",
                                 "n_modes": m.n_modes, "frequencies_hz": [float(x) for x in m.frequencies_hz],
                                 "n_eigenvectors": 0, "meffmass": m.to_dict()})
        out: dict = {
            "file": self.path, "flavour": self.flavour, "product": self.product,
            "version": self.version, "subcases": subcases, "meffmass": bool(self.meffmass),
            "weight_checks": [w.to_dict() for w in self.gpwg],
            "eigenvectors": [{"subcase": v.subcase, "superelement": v.superelement, "n_modes": v.n_modes,
                              "n_grids": int(v.grid_ids.size), "n_scalar_points": int(v.scalar_ids.size),
                              "grid_groups": v.grid_groups, "matched": v.matched} for v in self.eigenvectors],
            "bulk_echoes": [{"superelement": se, "cards": len(lines)} for se, lines in self.bulk_echoes],
            "complex_roots": sum(int(c.root.size) for c in self.complex_eigenvalues),
            "blocks_seen": list(self.blocks_seen), "blocks_read": list(self.blocks_read),
            "blocks_skipped": [{"name": n, "line": ln} for n, ln in self.blocks_skipped],
            "complete": self.complete, "end_of_job": self.end_of_job,
            "bulk_echo_params_only": self.bulk_echo_params_only,
        }
        try:
            out["wtmass_from_echo"] = self.wtmass
        except NastranError as exc:  # a damaged echo: say so, the rest of the summary stands
            out["wtmass_from_echo"] = f"unreadable: {exc}"
        g = [w for w in self.gpwg if w.is_g_set]
        if g:
            w = self.weight()
            same = w.mass_same_in_every_direction
            out["gpwg"] = {
                "kind": w.kind, "reference_point": w.reference_point,
                "mass": w.mass if same else None,
                "center_of_gravity": [float(x) for x in w.cg_from_reference] if same and w.mass > 0 else None,
                "direction_mass": [float(x) for x in w.translational_masses],
                "direction_cg": None if w.direction_cg is None else [[float(x) for x in r] for r in w.direction_cg],
                "mass_same_in_every_direction": same,
                "units": w.units,
            }
        return out
