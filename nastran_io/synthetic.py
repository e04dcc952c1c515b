"""Writers of f06 text in the real MSC / NX layouts, from a model whose every value is known.

The real runs this reader must read carry licences that do not allow copying them; the
tests use text written here instead, in exactly their layouts (the data README's section
"MEFFMASS and WEIGHTCHECK output as real MSC and NX runs print it", and the eigenvalue,
eigenvector, weight-generator and weight-check layouts of the real runs in
``tests/data/nastran``):

* :class:`ChainModel` -- a cantilever chain of grids joined by Euler-Bernoulli frame
  elements, with lumped masses and rotary inertias; its modes, participation factors,
  effective masses, A-set and G/N/F/A-set rigid-body masses are computed exactly
  (numpy, no rounding but the printing);
* :class:`F06Writer` -- page headers, banner, case-control and sorted bulk echoes, the
  eigenvalue analysis summary, ``R E A L   E I G E N V A L U E S`` (50 rows a page, the
  title repeated), eigenvectors (one page per vector or split), the grid point weight
  generator, NX weight checks per DOF set and every MEFFMASS table (50 modes a page, the
  continuation pages without title), MSC or NX flavour;
* :func:`write_run_f06` -- a whole normal-modes run of a :class:`ChainModel`;
  :func:`write_modes_f06` -- a run from given eigen-data; :func:`write_large_f06` and
  :func:`benchmark_large_f06` -- the 100 MB eigenvector benchmark.

Numbers are printed as Nastran does, ``%13.6E`` (7 significant digits) with exact zeros
as ``0.0`` at the digit column in eigenvalue and eigenvector tables.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import TextIO

import numpy as np

__all__ = ["ChainModel", "chain_model", "F06Writer", "write_run_f06", "write_superelement_f06", "run_text",
           "write_modes_f06", "write_large_f06", "benchmark_large_f06", "FLAVOURS"]

#: page-header stamps and banner lines of the flavours (as the real runs print them)
FLAVOURS = {
    "MSC": {"stamp": "MSC Nastran  4/25/18", "banner": ("M S C   N a s t r a n", "Version 2018.0")},
    "MSC2013": {"stamp": "MSC Nastran  7/ 1/13", "banner": ("M S C   N a s t r a n", "Version 2013.1.0")},
    "NX": {"stamp": "NX NASTRAN  9/ 8/15", "banner": ("N X   N a s t r a n", "VERSION - 10.2")},
    "SIMCENTER": {"stamp": "SIMCENTER NASTRAN  3/ 8/19", "banner": ("Simcenter Nastran 2019.1", None)},
}


def _e(x: float) -> str:
    """A 13-character value: ``%13.6E``, or ``0.0`` at the digit column for an exact zero."""
    return " 0.0         " if x == 0.0 else f"{x:13.6E}"


def _frame_element(xa, xb, EA, EIy, EIz, GJ) -> np.ndarray:
    """12x12 stiffness of a 3D Euler-Bernoulli frame element in the basic frame."""
    d = np.asarray(xb, float) - np.asarray(xa, float)
    L = float(np.linalg.norm(d))
    ex = d / L
    ref = np.array([0.0, 0.0, 1.0]) if abs(ex[2]) < 0.9 else np.array([0.0, 1.0, 0.0])
    ey = np.cross(ref, ex)
    ey /= np.linalg.norm(ey)
    ez = np.cross(ex, ey)
    R = np.vstack([ex, ey, ez])
    k = np.zeros((12, 12))
    a = EA / L
    k[np.ix_([0, 6], [0, 6])] = a * np.array([[1, -1], [-1, 1]])
    t = GJ / L
    k[np.ix_([3, 9], [3, 9])] = t * np.array([[1, -1], [-1, 1]])
    for EI, (v, th, sgn) in ((EIz, (1, 5, 1.0)), (EIy, (2, 4, -1.0))):
        c = EI / L ** 3
        idx = [v, th, v + 6, th + 6]
        kb = c * np.array([[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L],
                           [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]])
        s = np.diag([1.0, sgn, 1.0, sgn])
        k[np.ix_(idx, idx)] = s @ kb @ s
    T = np.kron(np.eye(4), R)
    return T.T @ k @ T


@dataclass
class ChainModel:
    """A cantilever chain of ``n_grids`` grids clamped at grid 1, every value known exactly.

    Grids ``grid_ids`` at ``xyz`` (a gently curved line, so that every participation factor
    is non-zero), consecutive grids joined by frame elements of stiffness ``EA``, ``EI`` and
    ``GJ`` (run units), lumped ``mass`` and ``rotary`` inertia at every grid, in deck units
    (the run's mass is deck mass x ``wtmass``). Grid 1 is clamped (SPC 123456).

    Attributes computed (run units, WTMASS applied unless said):
    omega2 (N,), phi (N, n, 6) eigenvectors (normalisation ``norm``: ``MASS`` or ``MAX``),
    generalized_mass (N,), and by :meth:`meffmass` the participation factors and the rest.

    Parameters
    ----------
    n_grids : int, optional
        the number of grids.
    length : float, optional
        the chain's length.
    mass : float, optional
        the lumped mass at every grid, deck units.
    rotary : float, optional
        the lumped rotary inertia at every grid, deck units.
    EA, EI, GJ : float, optional
        the frame elements' stiffnesses, run units.
    wtmass : float, optional
        PARAM WTMASS.
    norm : str, optional
        the eigenvectors' normalisation, ``MASS`` or ``MAX``.

    Attributes
    ----------
    grid_ids : ndarray, shape (n,)
        the grid ids (computed).
    xyz : ndarray, shape (n, 3)
        their positions (computed).
    K, M : ndarray
        the stiffness and mass matrices on every DOF (computed).
    """

    n_grids: int = 12
    length: float = 10.0
    mass: float = 2.0e-3
    rotary: float = 1.0e-4
    EA: float = 3.0e7
    EI: float = 2.0e5
    GJ: float = 1.5e5
    wtmass: float = 1.0
    norm: str = "MASS"
    grid_ids: np.ndarray = field(init=False)
    xyz: np.ndarray = field(init=False)
    K: np.ndarray = field(init=False)
    M: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        n = self.n_grids
        s = np.linspace(0.0, 1.0, n)
        self.grid_ids = np.arange(1, n + 1)
        self.xyz = np.column_stack([self.length * s, 0.08 * self.length * s ** 2, 0.05 * self.length * s ** 3])
        K = np.zeros((6 * n, 6 * n))
        for i in range(n - 1):
            # stiffness varying along the chain: no two bending planes exactly alike
            f = 1.0 + 0.3 * i / n
            ke = _frame_element(self.xyz[i], self.xyz[i + 1], self.EA * f, self.EI * f, 1.37 * self.EI * f, self.GJ * f)
            idx = np.r_[6 * i:6 * i + 12]
            K[np.ix_(idx, idx)] += ke
        m = self.mass * (1.0 + 0.5 * s)          # deck units
        Md = np.zeros(6 * n)
        for i in range(n):
            Md[6 * i:6 * i + 3] = m[i]
            Md[6 * i + 3:6 * i + 6] = self.rotary * (1.0 + s[i]) * np.array([1.0, 1.3, 0.7])
        self.K = K
        self.M = np.diag(Md)                     # deck units (WTMASS divided out)
        free = np.r_[6:6 * n]
        Kf, Mf = K[np.ix_(free, free)], self.wtmass * self.M[np.ix_(free, free)]
        Linv = 1.0 / np.sqrt(np.diag(Mf))
        w2, y = np.linalg.eigh(Linv[:, None] * Kf * Linv[None, :])
        phi_f = Linv[:, None] * y                # mass-normalised, (dof, N)
        N = w2.size
        phi = np.zeros((N, n, 6))
        phi[:, 1:, :] = phi_f.T.reshape(N, n - 1, 6)
        # a fixed sign: the largest component of each mode positive
        big = np.abs(phi.reshape(N, -1)).argmax(axis=1)
        phi *= np.sign(phi.reshape(N, -1)[np.arange(N), big])[:, None, None]
        if self.norm == "MAX":
            scale = np.abs(phi.reshape(N, -1)).max(axis=1)
            phi /= scale[:, None, None]
            gm = 1.0 / scale ** 2
        else:
            gm = np.ones(N)
        self.omega2 = w2
        self.phi = phi
        self.generalized_mass = gm

    @property
    def n_modes(self) -> int:
        """Number of modes (6 x (grids - 1))."""
        return int(self.omega2.size)

    def rigid(self, reference) -> np.ndarray:
        """(6n, 6) rigid-body motions of every grid about ``reference`` (basic frame).

        Parameters
        ----------
        reference : array_like, shape (3,)
            the reference point, basic frame.

        Returns
        -------
        ndarray, shape (6n, 6)
            the rigid-body motions.
        """
        out = np.zeros((6 * self.n_grids, 6))
        for i, p in enumerate(self.xyz):
            T = np.eye(6)
            r = p - np.asarray(reference, float)
            T[:3, 3:] = -np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
            out[6 * i:6 * i + 6] = T
        return out

    def rigid_mass(self, reference, dofs=None) -> np.ndarray:
        """Rigid-body mass (6, 6) of the DOFs ``dofs`` (default all) about ``reference``, deck units.

        Parameters
        ----------
        reference : array_like, shape (3,)
            the reference point, basic frame.
        dofs : array_like of int or None, optional
            the DOFs (None: all).

        Returns
        -------
        ndarray, shape (6, 6)
            the rigid-body mass, deck units.
        """
        R = self.rigid(reference)
        dofs = np.arange(6 * self.n_grids) if dofs is None else np.asarray(dofs)
        return R[dofs].T @ self.M[np.ix_(dofs, dofs)] @ R[dofs]

    def meffmass(self, reference, n_modes: int | None = None) -> dict:
        """MEFFMASS quantities of the first ``n_modes`` modes about ``reference`` (run units).

        Parameters
        ----------
        reference : array_like, shape (3,)
            the reference point, basic frame.
        n_modes : int or None, optional
            the modes (None: all).

        Returns
        -------
        dict
            dict with ``pf`` (N, 6) participation factors Gamma = m_gen^-1 phi^T M R, ``em`` =
            Gamma^2 m_gen, ``ew`` = em / WTMASS, ``aset`` (6, 6) A-set rigid-body mass (grid 1
            excluded), ``fraction`` = em / diag(aset), ``emm`` = sum m_gen Gamma Gamma^T and
            ``total_fraction`` = diag(emm) / diag(aset).
        """
        N = self.n_modes if n_modes is None else int(n_modes)
        R = self.rigid(reference)
        Mr = self.wtmass * self.M
        phi = self.phi[:N].reshape(N, -1)
        gm = self.generalized_mass[:N]
        pf = (phi @ Mr @ R) / gm[:, None]
        em = pf ** 2 * gm[:, None]
        aset = self.wtmass * self.rigid_mass(reference, np.r_[6:6 * self.n_grids])
        emm = (pf * gm[:, None]).T @ pf
        d = np.diag(aset)
        return {"pf": pf, "em": em, "ew": em / self.wtmass, "aset": aset, "emm": emm,
                "fraction": em / d, "total_fraction": np.diag(emm) / d}

    def weight_sets(self, reference) -> dict[str, np.ndarray]:
        """M O of the G, N, F and A sets about ``reference`` (deck units): G = N (no MPC),
        F = A = G without the clamped grid 1 (no ASET / OMIT).

        Parameters
        ----------
        reference : array_like, shape (3,)
            the reference point, basic frame.

        Returns
        -------
        dict[str, ndarray]
            set name -> its (6, 6) M O, deck units.
        """
        g = self.rigid_mass(reference)
        f = self.rigid_mass(reference, np.r_[6:6 * self.n_grids])
        return {"G": g, "N": g.copy(), "F": f, "A": f.copy()}


class F06Writer:
    """Accumulates f06 pages on a text stream, in the layout of one flavour.

    Parameters
    ----------
    out : TextIO
        the text stream.
    flavour : str, optional
        a key of :data:`FLAVOURS` (``MSC``, ``MSC2013``, ``NX``, ``SIMCENTER``).
    title : str, optional
        the TITLE of the page headers.
    subcase : int or None, optional
        the SUBCASE of the page headers (None: none printed).
    superelement : int or None, optional
        printed as ``SUPERELEMENT n`` on the second header line (None: residual).
    lines_per_page : int, optional
        page length for the blocks that break by lines.
    stamp : str or None, optional
        the date stamp of the page headers (None: the flavour's).
    """

    def __init__(self, out: TextIO, flavour: str = "MSC", title: str = "SYNTHETIC RUN", subcase: int | None = 1,
                 superelement: int | None = None, lines_per_page: int = 55, stamp: str | None = None) -> None:
        self.out = out
        self.flavour = flavour
        f = FLAVOURS[flavour]
        self.stamp = stamp or f["stamp"]
        self.banner_lines = f["banner"]
        self.title = title
        self.subcase = subcase
        self.superelement = superelement
        self.page = 0
        self.lines_per_page = lines_per_page

    @property
    def msc(self) -> bool:
        """True for the MSC flavours (fraction subtitles, reference-point line)."""
        return self.flavour.startswith("MSC")

    def header(self) -> None:
        """A page header: title, date stamp and page number; subtitle (with SUPERELEMENT n); SUBCASE."""
        self.page += 1
        w = self.out.write
        w(f"1    {self.title:<64s}  SEPTEMBER  13, 2016  {self.stamp}   PAGE {self.page:5d}\n")
        se = f"SUPERELEMENT {self.superelement}" if self.superelement is not None else ""
        w(f"     DEFAULT{se:>107s}\n")
        sc = f"SUBCASE {self.subcase}" if self.subcase is not None else ""
        w(f"0{sc:>115s}\n")

    def banner(self) -> None:
        """The banner lines that carry the product and version."""
        w = self.out.write
        product, version = self.banner_lines
        w("1\n \n")
        w(f"                                              * *      {product}      * *\n")
        if version:
            w(f"                                              * *        {version}         * *\n")

    def case_control(self, lines) -> None:
        """The case-control echo (numbered command lines).

        Parameters
        ----------
        lines : sequence of str
            the command lines.
        """
        self.header()
        w = self.out.write
        w("0                                        C A S E    C O N T R O L    E C H O\n")
        w("                 COMMAND\n                 COUNT\n")
        for k, text in enumerate(lines, start=1):
            w(f"                {k:3d}      {text}\n")

    def bulk_echo(self, cards) -> None:
        """The sorted bulk data echo (small-field cards, numbered), ENDDATA and TOTAL COUNT.

        Parameters
        ----------
        cards : sequence of str
            the card lines.
        """
        self.header()
        w = self.out.write
        w("0                                                 S O R T E D   B U L K   D A T A   E C H O\n")
        w("                 ENTRY\n                 COUNT        .   1  ..   2  ..   3  ..   4  ..   5  ..   6  ..   7  ..   8  ..   9  ..  10  .\n")
        for k, card in enumerate(cards, start=1):
            w(f"               {k:5d}-        {card}\n")
        w("                              ENDDATA\n")
        w(f"0                       TOTAL COUNT= {len(cards) + 1:8d}\n")

    def eigenvalue_summary(self, n_roots: int) -> None:
        """The Lanczos ``EIGENVALUE ANALYSIS SUMMARY`` with NUMBER OF ROOTS FOUND.

        Parameters
        ----------
        n_roots : int
            the number of roots found.
        """
        self.header()
        w = self.out.write
        w("0\n\n\n                          E I G E N V A L U E  A N A L Y S I S   S U M M A R Y   (READ MODULE)\n\n\n\n")
        w("                                     BLOCK SIZE USED ......................    7\n\n")
        w(f"                                     NUMBER OF ROOTS FOUND ................ {n_roots:4d}\n\n")

    def eigenvalues(self, omega2, generalized_mass, order=None, augmentation: str = "",
                    rows_per_page: int = 50) -> None:
        """REAL EIGENVALUES over pages of ``rows_per_page`` rows, title (and subtitle) repeated.

        Parameters
        ----------
        omega2 : array_like, shape (N,)
            the eigenvalues, (rad/s)^2.
        generalized_mass : array_like, shape (N,)
            the generalised masses.
        order : array_like of int or None, optional
            the extraction order (None: the mode numbers).
        augmentation : str, optional
            ``"before"``, ``"after"`` or ``""``: the subtitle printed.
        rows_per_page : int, optional
            rows per page.
        """
        omega2 = np.asarray(omega2, float)
        gm = np.asarray(generalized_mass, float)
        order = np.arange(1, omega2.size + 1) if order is None else np.asarray(order)
        w = self.out.write
        for start in range(0, max(omega2.size, 1), rows_per_page):
            self.header()
            w(" \n                                              R E A L   E I G E N V A L U E S\n")
            if augmentation:
                w(f"                                         ({augmentation.upper()} AUGMENTATION OF RESIDUAL VECTORS)\n")
            w("   MODE    EXTRACTION      EIGENVALUE            RADIANS             CYCLES            GENERALIZED         GENERALIZED\n")
            w("    NO.       ORDER                                                                       MASS              STIFFNESS\n")
            for i in range(start, min(start + rows_per_page, omega2.size)):
                lam = float(omega2[i])
                rad = float(np.sqrt(abs(lam)))
                row = f"{i + 1:9d}{int(order[i]):10d}" + "".join(
                    "       " + _e(x) for x in (lam, rad, rad / (2 * np.pi), gm[i], lam * gm[i]))
                w(row.rstrip() + "\n")

    def eigenvector(self, mode: int, omega2: float, grid_ids, values, rows_per_page: int | None = None) -> None:
        """One REAL EIGENVECTOR block, values (n, 6), split over pages of ``rows_per_page`` rows.

        Parameters
        ----------
        mode : int
            the mode number.
        omega2 : float
            its eigenvalue, (rad/s)^2.
        grid_ids : array_like, shape (n,)
            the grid ids.
        values : array_like, shape (n, 6)
            T1 T2 T3 R1 R2 R3 of each grid.
        rows_per_page : int or None, optional
            rows per page (None: as many as a page of the writer holds).
        """
        values = np.asarray(values, float)
        rows = rows_per_page or (self.lines_per_page - 9)
        w = self.out.write
        cyc = np.sqrt(abs(omega2)) / (2 * np.pi)
        fast = not np.any(values == 0.0)
        fmt = "%14d      G     " + "  ".join(["%13.6E"] * 6) + "\n"
        ids = [int(g) for g in grid_ids]
        for start in range(0, len(ids), rows):
            self.header()
            w(f"      EIGENVALUE = {_e(omega2)}\n")
            w(f"          CYCLES = {_e(cyc)}         R E A L   E I G E N V E C T O R   N O . {mode:10d}\n")
            w(" \n      POINT ID.   TYPE          T1             T2             T3             R1             R2             R3\n")
            block = values[start:start + rows]
            if fast:
                w("".join(fmt % ((g,) + tuple(v)) for g, v in zip(ids[start:start + rows], block.tolist())))
            else:
                w("".join((f"{g:14d}      G     " + "  ".join(_e(x) for x in v)).rstrip() + "\n"
                          for g, v in zip(ids[start:start + rows], block.tolist())))

    def _matrix(self, M, indent: int = 22) -> None:
        for r in np.atleast_2d(M):
            self.out.write(" " * indent + "* " + " ".join(f"{x:13.6E}" for x in r) + " *\n")

    def gpwg(self, M0, reference_point: int = 0, kind: str = "GRID POINT WEIGHT GENERATOR",
             dof_set: str | None = None) -> None:
        """GRID POINT WEIGHT GENERATOR (or the G set of a WEIGHT CHECK) for a given M0 (S = identity).

        Parameters
        ----------
        M0 : array_like, shape (6, 6)
            the rigid-body mass about the reference point, deck units.
        reference_point : int, optional
            the reference grid (0: basic origin).
        kind : str, optional
            ``"GRID POINT WEIGHT GENERATOR"`` or ``"WEIGHT CHECK"``.
        dof_set : str or None, optional
            the DOF set of a weight check.
        """
        M0 = np.asarray(M0, float)
        m = M0[0, 0]
        cg = np.array([M0[1, 5], -M0[0, 5], M0[0, 4]]) / m
        w = self.out.write
        self.header()
        if kind == "WEIGHT CHECK":
            w("                                           O U T P U T   F R O M   W E I G H T   C H E C K\n")
        else:
            w("                           O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R\n")
        if dof_set is not None:
            w(f"0                                                     DEGREES OF FREEDOM SET = {dof_set}       \n")
        w(f"0                                                     REFERENCE POINT = {reference_point:8d}\n")
        w("                                                                M O\n")
        self._matrix(M0)
        w("                                                                 S\n")
        self._matrix(np.eye(3), 43)
        w("                               DIRECTION\n")
        w("                          MASS AXIS SYSTEM (S)     MASS              X-C.G.        Y-C.G.        Z-C.G.\n")
        for k, lab in enumerate("XYZ"):
            c = cg.copy()
            c[k] = 0.0
            w(f"                                  {lab}            {m:13.6E}     " + " ".join(f"{x:13.6E}" for x in c) + "\n")
        S = np.array([[0, -cg[2], cg[1]], [cg[2], 0, -cg[0]], [-cg[1], cg[0], 0]])
        J = M0[3:, 3:] + m * S @ S
        w("                                                                I(S)\n")
        self._matrix(J, 43)
        ev, Q = np.linalg.eigh(J)
        w("                                                                I(Q)\n")
        for k in range(3):
            w("                                           * " + " " * (14 * k) + f"{ev[k]:13.6E}" + " " * (14 * (2 - k)) + " *\n")
        w("                                                                 Q\n")
        self._matrix(Q, 43)
        w("\n")

    def weight_check_set(self, M0, M0_g, dof_set: str, reference_point: int = 0) -> None:
        """An N, F or A set of ``WEIGHTCHECK(PRINT,SET=(ALL))``: M O and the percent change
        on the diagonal with respect to the G set ``M0_g``.

        Parameters
        ----------
        M0 : array_like, shape (6, 6)
            the set's rigid-body mass, deck units.
        M0_g : array_like, shape (6, 6)
            the G set's.
        dof_set : str
            ``"N"``, ``"F"`` or ``"A"``.
        reference_point : int, optional
            the reference grid (0: basic origin).
        """
        M0 = np.asarray(M0, float)
        base = np.diag(np.asarray(M0_g, float))
        pc = np.where(base != 0, np.rint(100.0 * (np.diag(M0) / np.where(base != 0, base, 1.0) - 1.0)), 0.0)
        w = self.out.write
        self.header()
        w("                                           O U T P U T   F R O M   W E I G H T   C H E C K\n")
        w(f"0                                                     DEGREES OF FREEDOM SET = {dof_set}       \n")
        w(f"0                                                     REFERENCE POINT = {reference_point:8d}\n")
        w("                                                                M O\n")
        self._matrix(M0)
        w("\n0                                    CHANGE WITH RESPECT TO G-SET RIGID BODY MASS/WEIGHT\n")
        for i in range(6):
            cell = f"{int(pc[i]):>4d} %"
            w("                      *   " + " " * (14 * i) + cell + " " * (14 * (5 - i) + 8) + " *\n")

    # ---- MEFFMASS
    def meff_summary(self, total_fraction, emm, aset, reference_point: int | None = 0) -> None:
        """The MODAL EFFECTIVE MASS SUMMARY: total fraction, effective mass matrix, A-set matrix.

        Parameters
        ----------
        total_fraction : array_like, shape (6,)
            the total effective mass fraction.
        emm : array_like, shape (6, 6)
            the effective mass matrix.
        aset : array_like, shape (6, 6)
            the A-set rigid body mass matrix.
        reference_point : int or None, optional
            the reference point printed (None: none printed).
        """
        w = self.out.write
        self.header()
        w("                    M O D A L   E F F E C T I V E   M A S S   S U M M A R Y\n\n\n\n")
        w("                                 TOTAL EFFECTIVE MASS FRACTION\n")
        if reference_point is not None:
            w(f"                   AT REFERENCE POINT {reference_point:10d}   IN BASIC COORDINATE SYSTEM\n")
        w("\n\n     T1                T2                T3                R1                R2                R3\n")
        tf = np.asarray(total_fraction, float)
        w(f"{tf[0]:12.6E}" + "".join(f"{x:18.6E}" for x in tf[1:]) + "\n\n\n")
        for title, M in (("EFFECTIVE MASS MATRIX", emm), ("A-SET RIGID BODY MASS MATRIX", aset)):
            w((" " * 33 if title.startswith("E") else " " * 30) + title + "\n")
            w("***" + " " * 82 + "***\n")
            for r in np.asarray(M, float):
                w(f"*{r[0]:15.6E}" + "".join(f"{x:14.6E}" for x in r[1:]) + " *\n")
            w("***" + " " * 82 + "***\n\n")

    def meff_fraction(self, freq_hz, fraction, rows_per_page: int = 50) -> None:
        """Both MODAL EFFECTIVE MASS FRACTION tables (translational, rotational), FRACTION and
        running SUM, 50 modes a page; continuation pages repeat the column header, no title.
        ``fraction`` is (N, 6) T1..R3.

        Parameters
        ----------
        freq_hz : array_like, shape (N,)
            the frequencies, Hz.
        fraction : array_like, shape (N, 6)
            the fractions, T1..R3.
        rows_per_page : int, optional
            modes per page.
        """
        fraction = np.asarray(fraction, float)
        sums = np.cumsum(fraction, axis=0)
        w = self.out.write
        for half, (labels, sub) in enumerate(((("T1", "T2", "T3"), "TRANSLATIONAL"), (("R1", "R2", "R3"), "ROTATIONAL"))):
            cols = slice(3 * half, 3 * half + 3)
            for start in range(0, fraction.shape[0], rows_per_page):
                self.header()
                if start == 0:
                    w("                                                MODAL EFFECTIVE MASS FRACTION\n")
                    if self.msc:
                        w(f"                                            (FOR {sub} DEGREES OF FREEDOM)\n")
                    w("\n")
                w(f"MODE    FREQUENCY                      {labels[0]}                                  {labels[1]}"
                  f"                                  {labels[2]}\n")
                w(" NO.                        FRACTION            SUM             FRACTION            SUM"
                  "             FRACTION            SUM\n\n")
                for i in range(start, min(start + rows_per_page, fraction.shape[0])):
                    vals = []
                    for f, s in zip(fraction[i, cols], sums[i, cols]):
                        vals += [f, s]
                    w(f"{i + 1:4d}{freq_hz[i]:16.6E}" + "".join(f"{x:18.6E}" for x in vals) + "\n")

    def meff_table(self, title: str, freq_hz, values, total=None, rows_per_page: int = 50) -> None:
        """MODAL PARTICIPATION FACTORS / MODAL EFFECTIVE MASS / MODAL EFFECTIVE WEIGHT, 50 modes a
        page (continuation pages: the column header only), and the TOTAL row when given.

        Parameters
        ----------
        title : str
            the table's title.
        freq_hz : array_like, shape (N,)
            the frequencies, Hz.
        values : array_like, shape (N, 6)
            the values, T1..R3.
        total : array_like, shape (6,), or None, optional
            the TOTAL row.
        rows_per_page : int, optional
            modes per page.
        """
        values = np.asarray(values, float)
        w = self.out.write
        for start in range(0, values.shape[0], rows_per_page):
            self.header()
            if start == 0:
                w(" " * (62 - len(title) // 2) + title + "\n\n")
            w("MODE     FREQUENCY               T1                T2                T3                R1                R2"
              "                R3\n")
            w(" NO.\n\n")
            for i in range(start, min(start + rows_per_page, values.shape[0])):
                w(f"{i + 1:4d}{freq_hz[i]:16.6E}" + "".join(f"{x:18.6E}" for x in values[i]) + "\n")
        if total is not None:
            w(f"{'TOTAL':>19s}{total[0]:19.6E}" + "".join(f"{x:18.6E}" for x in total[1:]) + "\n")

    def meffmass(self, freq_hz, q: dict, reference_point: int | None = 0,
                 parts=("summary", "fraction", "pf", "em", "ew")) -> None:
        """Every MEFFMASS table of ``q`` (:meth:`ChainModel.meffmass`), in the order MSC and NX print them.

        Parameters
        ----------
        freq_hz : array_like, shape (N,)
            the frequencies, Hz.
        q : dict
            the quantities of :meth:`ChainModel.meffmass`.
        reference_point : int or None, optional
            the reference point printed (None: none printed).
        parts : sequence of str, optional
            the tables printed (``summary``, ``fraction``, ``pf``, ``em``, ``ew``).
        """
        if "summary" in parts:
            self.meff_summary(q["total_fraction"], q["emm"], q["aset"], reference_point)
        if "fraction" in parts:
            self.meff_fraction(freq_hz, q["fraction"])
        if "pf" in parts:
            self.meff_table("MODAL PARTICIPATION FACTORS", freq_hz, q["pf"])
        if "em" in parts:
            self.meff_table("MODAL EFFECTIVE MASS", freq_hz, q["em"], q["em"].sum(axis=0))
        if "ew" in parts:
            self.meff_table("MODAL EFFECTIVE WEIGHT", freq_hz, q["ew"], q["ew"].sum(axis=0))

    def end(self) -> None:
        """The END OF JOB line."""
        self.out.write("1                                        * * * END OF JOB * * *\n")


def _deck_cards(model: ChainModel, grdpnt: int | None, spc: bool = True) -> list[str]:
    cards = [f"GRID    {int(g):<8d}        {x:<8.5f}{y:<8.5f}{z:<8.5f}" for g, (x, y, z) in zip(model.grid_ids, model.xyz)]
    if grdpnt is not None:
        cards.append(f"PARAM   GRDPNT  {grdpnt:<8d}")
    if model.wtmass != 1.0:
        cards.append(f"PARAM   WTMASS  {model.wtmass:<8.6g}")
    if spc:
        cards.append("SPC1    1       123456  1")
    return sorted(cards)


def write_run_f06(out: TextIO, model: ChainModel, *, flavour: str = "MSC", n_modes: int | None = None,
                  reference_point: int = 0, meffmass=("summary", "fraction", "pf", "em", "ew"),
                  weight_check: bool = False, gpwg: bool = True, vectors: int = 0, echo: str = "full",
                  subcase: int = 1) -> None:
    """A whole normal-modes run of ``model`` (SOL 103, grid 1 clamped), MSC or NX layout.

    Parameters
    ----------
    out : TextIO
        the text stream.
    model : ChainModel
        the model whose values are printed.
    flavour : str, optional
        a key of :data:`FLAVOURS`.
    n_modes : int or None, optional
        modes printed (default all).
    reference_point : int, optional
        PARAM GRDPNT (0: basic origin), the reference of GPWG and MEFFMASS.
    meffmass : sequence of str, optional
        MEFFMASS parts printed (``summary``, ``fraction``, ``pf``, ``em``, ``ew``), () for none.
    weight_check : bool, optional
        NX ``WEIGHTCHECK(PRINT,SET=(ALL))`` (G, N, F, A sets) instead of the GPWG.
    gpwg : bool, optional
        print the grid point weight generator (when ``weight_check`` is False).
    vectors : int, optional
        number of eigenvectors printed (the leading modes).
    echo : str, optional
        ``full`` (GRID, SPC1, PARAM cards), ``params`` (PARAM cards only) or ``none``.
    subcase : int, optional
        the subcase id.
    """
    N = model.n_modes if n_modes is None else int(n_modes)
    ref_xyz = np.zeros(3) if reference_point == 0 else model.xyz[list(model.grid_ids).index(reference_point)]
    wr = F06Writer(out, flavour=flavour, subcase=subcase)
    wr.banner()
    cc = ["TITLE = SYNTHETIC RUN", "ECHO = SORT", "SPC = 1", "METHOD = 1", "DISPLACEMENT(PRINT) = ALL"]
    if meffmass:
        cc.append("MEFFMASS(PRINT,ALL) = YES")
    if weight_check:
        cc.append("WEIGHTCHECK(PRINT,SET=(ALL)) = YES")
    wr.case_control(cc + ["BEGIN BULK"])
    if echo != "none":
        cards = _deck_cards(model, reference_point if reference_point else None)
        if echo == "params":
            cards = [c for c in cards if c.startswith("PARAM")] or ["PARAM   POST    -1"]
        wr.bulk_echo(cards)
    sets = model.weight_sets(ref_xyz)
    if weight_check:
        wr.gpwg(sets["G"], reference_point, kind="WEIGHT CHECK", dof_set="G")
        for s in ("N", "F", "A"):
            wr.weight_check_set(sets[s], sets["G"], s, reference_point)
    elif gpwg:
        wr.gpwg(sets["G"], reference_point)
    wr.eigenvalue_summary(N)
    wr.eigenvalues(model.omega2[:N], model.generalized_mass[:N])
    for i in range(min(vectors, N)):
        wr.eigenvector(i + 1, float(model.omega2[i]), model.grid_ids, model.phi[i])
    if meffmass:
        freq = np.sqrt(np.abs(model.omega2[:N])) / (2 * np.pi)
        q = model.meffmass(ref_xyz, N)
        wr.meffmass(freq, q, reference_point, parts=meffmass)
    wr.end()


@functools.lru_cache(maxsize=16)
def chain_model(n_grids: int = 12, norm: str = "MASS", wtmass: float = 1.0) -> ChainModel:
    """A :class:`ChainModel` of the default properties, cached (its arrays must not be changed).

    Parameters
    ----------
    n_grids, norm, wtmass : as in :class:`ChainModel`.

    Returns
    -------
    ChainModel
        the cached model.
    """
    return ChainModel(n_grids=n_grids, norm=norm, wtmass=wtmass)


def run_text(model: ChainModel, **kw) -> str:
    """:func:`write_run_f06` into a string.

    Parameters
    ----------
    model : ChainModel
        the model printed.
    **kw : object
        the keywords of :func:`write_run_f06`.

    Returns
    -------
    str
        the f06 text.
    """
    import io

    buf = io.StringIO()
    write_run_f06(buf, model, **kw)
    return buf.getvalue()


def write_superelement_f06(out: TextIO, component: ChainModel, system: ChainModel, *, flavour: str = "NX",
                           n_before: int = 10, n_residual: int = 4, n_system: int = 20) -> None:
    """A superelement run: component modes of superelement 100 (subcase 1) before augmentation
    (``n_before`` modes), the residual-vector table (``n_residual``), after augmentation
    (``n_before + n_residual``) with its MEFFMASS tables, then the residual structure's
    system modes (superelement 0, subcase 2) with theirs; NX or MSC layout.

    The residual vectors are the component's next modes (their values known like the others).

    Parameters
    ----------
    out : TextIO
        the text stream.
    component, system : ChainModel
        the models of superelement 100 and of the residual structure.
    flavour : str, optional
        a key of :data:`FLAVOURS`.
    n_before, n_residual, n_system : int, optional
        modes before augmentation, residual vectors, system modes.
    """
    wr = F06Writer(out, flavour=flavour, title="SUPERELEMENT RUN", subcase=1, superelement=100)
    wr.banner()
    n_after = n_before + n_residual
    wr.eigenvalue_summary(n_before)
    wr.eigenvalues(component.omega2[:n_before], component.generalized_mass[:n_before], augmentation="before")
    wr.eigenvalues(component.omega2[n_before:n_after] * 0.5, np.ones(n_residual))
    wr.eigenvalues(component.omega2[:n_after], component.generalized_mass[:n_after], augmentation="after")
    freq = np.sqrt(np.abs(component.omega2[:n_after])) / (2 * np.pi)
    wr.meffmass(freq, component.meffmass(np.zeros(3), n_after), 0)
    wr.superelement, wr.subcase = None, 2
    wr.eigenvalue_summary(n_system)
    wr.eigenvalues(system.omega2[:n_system], system.generalized_mass[:n_system])
    freq = np.sqrt(np.abs(system.omega2[:n_system])) / (2 * np.pi)
    wr.meffmass(freq, system.meffmass(np.zeros(3), n_system), 0)
    wr.end()


def write_modes_f06(out: TextIO, omega2, generalized_mass, grid_ids, vectors, M0=None,
                    participation=None, effective_mass=None, reference_point: int = 0,
                    rows_per_page: int | None = None, flavour: str = "MSC") -> None:
    """A whole normal-modes f06 from given eigen-data: banner, GPWG (if M0), eigenvalues,
    eigenvectors (N, n, 6) and the MEFFMASS tables (participation (N, 6) and effective
    mass (N, 6), with its TOTAL row), END OF JOB.

    Parameters
    ----------
    out : TextIO
        the text stream.
    omega2, generalized_mass : array_like, shape (N,)
        eigenvalues (rad/s)^2 and generalised masses.
    grid_ids : array_like, shape (n,)
        grid ids.
    vectors : array_like, shape (N, n, 6)
        eigenvectors.
    M0 : array_like, shape (6, 6), optional
        GPWG rigid-body mass (deck units), optional.
    participation, effective_mass : array_like, shape (N, 6), optional
        MEFFMASS tables.
    reference_point : int, optional
        GPWG reference point.
    rows_per_page : int or None, optional
        eigenvector rows per page.
    flavour : str, optional
        a key of :data:`FLAVOURS`.
    """
    wr = F06Writer(out, flavour=flavour)
    wr.banner()
    if M0 is not None:
        wr.gpwg(M0, reference_point)
    wr.eigenvalues(omega2, generalized_mass)
    for i, vec in enumerate(np.asarray(vectors, float)):
        wr.eigenvector(i + 1, float(np.asarray(omega2)[i]), grid_ids, vec, rows_per_page)
    freq = np.sqrt(np.abs(np.asarray(omega2, float))) / (2 * np.pi)
    if participation is not None:
        wr.meff_table("MODAL PARTICIPATION FACTORS", freq, participation)
    if effective_mass is not None:
        em = np.asarray(effective_mass, float)
        wr.meff_table("MODAL EFFECTIVE MASS", freq, em, em.sum(axis=0))
    wr.end()


def write_large_f06(path, target_mb: float = 100.0, n_grids: int = 2000, seed: int = 0) -> dict:
    """Write a normal-modes f06 of about ``target_mb`` megabytes, mostly eigenvectors (many
    modes of ``n_grids`` grids, each vector over pages of 46 rows as Nastran prints it).

    Parameters
    ----------
    path : str or path-like
        the file (written atomically with :func:`mbs_io.atomic_path`).
    target_mb : float, optional
        approximate size, MB.
    n_grids : int, optional
        grids per vector.
    seed : int, optional
        random seed of the values.

    Returns
    -------
    dict
        dict with ``n_modes``, ``n_grids``, ``size_MB``.
    """
    from pathlib import Path

    from mbs_io import atomic_path

    path = Path(path)
    rng = np.random.default_rng(seed)
    ids = np.arange(1, n_grids + 1)
    row_bytes = 112
    n_modes = max(1, int(target_mb * 1e6 / (row_bytes * n_grids * 1.07)))
    omega2 = np.sort(rng.uniform(1e2, 1e8, n_modes))
    with atomic_path(path) as tmp:
        with open(tmp, "w", encoding="latin-1", newline="\n") as fh:
            wr = F06Writer(fh, flavour="SIMCENTER")
            wr.banner()
            wr.eigenvalue_summary(n_modes)
            wr.eigenvalues(omega2, np.ones(n_modes))
            base = rng.normal(size=(n_grids, 6))
            base[base == 0.0] = 1.0
            for i in range(n_modes):
                wr.eigenvector(i + 1, float(omega2[i]), ids, base * (1.0 + 1e-3 * i))
            wr.end()
    return {"n_modes": n_modes, "n_grids": n_grids, "size_MB": path.stat().st_size / 1e6}


def benchmark_large_f06(target_mb: float = 100.0, path=None) -> dict:
    """Parse time and peak memory of a ``target_mb`` MB eigenvector f06 (figures with units).

    Parameters
    ----------
    target_mb : float, optional
        size of the file written (ignored when ``path`` exists).
    path : str or path-like or None, optional
        an f06 to reuse (written there when missing); default a temporary file.

    Returns
    -------
    dict
        file size, modes, grids, parse time (s, wall clock and CPU), parse rate (MB/s), the
        time to read the file's lines once (s), result array size (MB), peak memory above the
        start of the parse (MB, tracemalloc: every numpy and Python allocation).
    """
    import tempfile
    import time
    import tracemalloc
    from pathlib import Path

    from .f06 import read_f06

    with tempfile.TemporaryDirectory() as tmp:
        p = Path(path) if path is not None else Path(tmp) / "large.f06"
        if not p.is_file():
            write_large_f06(p, target_mb)
        size = p.stat().st_size / 1e6
        t0 = time.perf_counter()
        with open(p, "rb") as fh:
            n_lines = sum(1 for _ in fh)
        t_lines = time.perf_counter() - t0
        t0, c0 = time.perf_counter(), time.process_time()
        result = read_f06(p)
        dt, cpu = time.perf_counter() - t0, time.process_time() - c0
        del result
        tracemalloc.start()
        base = tracemalloc.get_traced_memory()[0]
        result = read_f06(p)
        peak = tracemalloc.get_traced_memory()[1] - base
        tracemalloc.stop()
        v = result.vectors()
        return {
            "f06_size_MB": size, "n_lines": n_lines, "n_modes": v.n_modes, "n_grids": int(v.grid_ids.size),
            "parse_time_s": dt, "parse_cpu_s": cpu, "parse_rate_MB_per_s": size / dt, "read_lines_once_s": t_lines,
            "result_array_MB": v.values.nbytes / 1e6, "peak_memory_MB": peak / 1e6,
        }
