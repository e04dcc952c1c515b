"""Reader for the subset of Nastran bulk data that appendage models use.

Read: GRID (and GRDSET defaults), CORD2R (nested), CQUAD4, CTRIA3, CBAR, CBEAM, CROD,
CHEXA/CPENTA/CTETRA (connectivity only), CONM2, MAT1, PSHELL, PBAR, PBARL (ROD, TUBE,
BAR), PBEAM and PBEAML (end A only; ROD, TUBE, BAR), PROD, SPC, SPC1, RBE2, SUPORT,
SPOINT, PARAM (every name, values kept as text; WTMASS and GRDPNT have accessors),
INCLUDE (relative to the including file). Every other card is counted in
``BdfModel.unsupported`` and otherwise skipped. Values are in the deck's own units.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from .cards import Card, split_cards
from .errors import NastranDataError, NastranParseError, checked_input
from .fields import is_int_token, nastran_float, nastran_int

__all__ = [
    "Grid", "CoordSystem", "Element", "ConcentratedMass", "Material", "Property",
    "Constraint", "Rbe2", "BdfModel", "read_bdf", "parse_bdf_lines", "PBARL_SHEAR_FACTORS",
]

ELEMENT_NODES = {"CBAR": 2, "CBEAM": 2, "CROD": 2, "CQUAD4": 4, "CTRIA3": 3,
                 "CHEXA": 8, "CPENTA": 6, "CTETRA": 4}
_SUPPORTED = set(ELEMENT_NODES) | {
    "GRID", "GRDSET", "CORD2R", "CONM2", "MAT1", "PSHELL", "PBAR", "PBARL", "PBEAM",
    "PBEAML", "PROD", "SPC", "SPC1", "RBE2", "SUPORT", "SPOINT", "PARAM"}
_MAX_INCLUDE_DEPTH = 16

#: shear stiffness factors K1 = K2 that MSC / NX Nastran give PBARL and PBEAML sections.
#: ROD 0.9 is printed by the run itself: USER INFORMATION MESSAGE 4379 of beam_modes.f06
#: (tests/data/nastran) lists the equivalent PBAR / PBEAM of its PBARL / PBEAML ROD with
#: K1 = K2 = 9.0000E-01. The QRG (PBARL remark: "the cross-sectional properties, shear
#: flexibility factors and stress data recovery points are computed using the TYPE and
#: DIMi") gives no table; TUBE 0.5 and BAR 5/6 are the thin-tube and rectangle factors
#: of the same beam library, not checked against a run in the test data.
PBARL_SHEAR_FACTORS = {"ROD": 0.9, "TUBE": 0.5, "BAR": 5.0 / 6.0}


@dataclass(frozen=True)
class Grid:
    """GRID: id, definition frame ``cp``, position ``xyz`` in cp, displacement frame ``cd``,
    permanent single-point constraints ``ps`` (digits string).

    Attributes
    ----------
    id : int
        the grid id.
    cp : int
        its definition frame.
    xyz : tuple[float, float, float]
        its position in ``cp``.
    cd : int
        its displacement frame.
    ps : str
        its permanent single-point constraints (digits).
    """

    id: int
    cp: int
    xyz: tuple[float, float, float]
    cd: int
    ps: str


@dataclass(frozen=True)
class CoordSystem:
    """A rectangular frame: ``origin`` in basic, ``axes`` (3x3, columns = unit axes in basic).

    Attributes
    ----------
    id : int
        the coordinate system id.
    origin : ndarray, shape (3,)
        the origin in basic.
    axes : ndarray, shape (3, 3)
        columns = unit axes in basic.
    """

    id: int
    origin: np.ndarray
    axes: np.ndarray


@dataclass(frozen=True)
class Element:
    """An element: id, type (card name), property id, node ids, and for bars and beams the
    orientation vector (``orientation``, in the frame of end A's cd) or node ``g0``; for
    CQUAD4 / CTRIA3 the corner thicknesses ``thickness`` as given (``None`` where blank:
    the PSHELL T) and ``tflag`` (1: the corner values are multiples of the PSHELL T).

    Attributes
    ----------
    id : int
        the element id.
    type : str
        the card name.
    pid : int
        the property id.
    nodes : tuple of int
        the node ids.
    orientation : tuple[float, float, float] or None
        the orientation vector of a bar or beam, in the frame of end A's cd.
    g0 : int or None
        the orientation node of a bar or beam.
    thickness : tuple or None
        the corner thicknesses of a CQUAD4 / CTRIA3, floats or None where blank.
    tflag : int
        1: the corner values are multiples of the PSHELL T.
    """

    id: int
    type: str
    pid: int
    nodes: tuple[int, ...]
    orientation: tuple[float, float, float] | None = None
    g0: int | None = None
    thickness: tuple[float | None, ...] | None = None
    tflag: int = 0


@dataclass(frozen=True)
class ConcentratedMass:
    """CONM2: mass at a grid, offset of its centre ``offset`` and inertia about its centre
    ``inertia`` (3x3, with the CONM2 sign convention applied), in frame ``cid``
    (``cid = -1``: offset holds the basic coordinates of the centre of mass).

    Attributes
    ----------
    id : int
        the CONM2 id.
    grid : int
        the grid it is at.
    cid : int
        the frame of ``offset`` and ``inertia``.
    mass : float
        the mass, deck units.
    offset : tuple[float, float, float]
        the centre of mass's offset from the grid.
    inertia : ndarray, shape (3, 3)
        the inertia about the centre of mass.
    """

    id: int
    grid: int
    cid: int
    mass: float
    offset: tuple[float, float, float]
    inertia: np.ndarray


@dataclass(frozen=True)
class Material:
    """MAT1: Young's modulus, shear modulus, Poisson ratio, density (deck units).

    Attributes
    ----------
    id : int
        the material id.
    E, G : float
        Young's and shear moduli.
    nu : float
        Poisson ratio.
    rho : float
        density.
    """

    id: int
    E: float
    G: float
    nu: float
    rho: float


@dataclass(frozen=True)
class Property:
    """A property: card type, material, and section values.

    ``A, I1, I2, I12, J`` for bars/beams/rods (section area and moments), ``t`` for
    shells, ``nsm`` non-structural mass (per length or per area); ``section`` the
    PBARL/PBEAML type (``ROD``, ``TUBE``, ``BAR``) and its ``dims``.

    ``k1, k2``: the shear stiffness factors of bars and beams (transverse shear stiffness
    ``K1 A G`` in plane 1, ``K2 A G`` in plane 2; MSC Nastran Quick Reference Guide, PBAR
    remark 4 and PBEAM); ``None`` means no transverse shear flexibility (PBAR K1/K2 blank
    or 0.0: "infinite"). PBEAM blank fields take the PBEAM default 1.0; PBARL/PBEAML take
    :data:`PBARL_SHEAR_FACTORS` of their section type. ``mid2`` and ``bending_ratio``
    (12 I / T^3) are the PSHELL bending material and ratio (``mid2 = 0``: no bending).

    Attributes
    ----------
    id : int
        the property id.
    type : str
        the card name.
    mid : int
        the material id.
    A, I1, I2, I12, J : float
        section area and moments (bars, beams, rods).
    t : float
        shell thickness.
    nsm : float
        non-structural mass (per length or per area).
    section : str
        the PBARL/PBEAML section type.
    dims : tuple of float
        its dimensions.
    k1, k2 : float or None
        the shear stiffness factors (None: no transverse shear flexibility).
    mid2 : int
        the PSHELL bending material (0: no bending).
    bending_ratio : float
        the PSHELL 12 I / T^3.
    """

    id: int
    type: str
    mid: int
    A: float = 0.0
    I1: float = 0.0
    I2: float = 0.0
    I12: float = 0.0
    J: float = 0.0
    t: float = 0.0
    nsm: float = 0.0
    section: str = ""
    dims: tuple[float, ...] = ()
    k1: float | None = None
    k2: float | None = None
    mid2: int = 0
    bending_ratio: float = 1.0


@dataclass(frozen=True)
class Constraint:
    """SPC / SPC1 / SUPORT entry: set id (0 for SUPORT), grid, components (digits).

    Attributes
    ----------
    type : str
        the card name.
    sid : int
        the set id (0 for SUPORT).
    grid : int
        the grid.
    components : str
        the constrained components (digits).
    """

    type: str
    sid: int
    grid: int
    components: str


@dataclass(frozen=True)
class Rbe2:
    """RBE2: independent grid, dependent components, dependent grids.

    Attributes
    ----------
    id : int
        the element id.
    independent : int
        the independent grid.
    components : str
        the dependent components (digits).
    dependent : tuple of int
        the dependent grids.
    """

    id: int
    independent: int
    components: str
    dependent: tuple[int, ...]


@dataclass(frozen=True)
class BdfModel:
    """A bulk-data deck, in the deck's units (see ``wtmass`` for the mass scale).

    Attributes
    ----------
    path : str
        the deck file (or a label).
    grids : mapping[int, Grid]
        GRID cards by id.
    coords : mapping[int, CoordSystem]
        coordinate systems by id.
    elements : mapping[int, Element]
        elements by id.
    masses : mapping[int, ConcentratedMass]
        CONM2 cards by id.
    materials : mapping[int, Material]
        MAT1 cards by id.
    properties : mapping[int, Property]
        properties by id.
    constraints : tuple of Constraint
        SPC, SPC1 and SUPORT entries.
    rbe2 : mapping[int, Rbe2]
        RBE2 elements by id.
    spoints : tuple of int
        scalar point ids.
    params : mapping[str, tuple of str]
        PARAM name -> value fields (text).
    unsupported : mapping[str, int]
        card name -> count of the cards that were skipped (``PBARL T``: a section
        type not read).
    unread_properties : mapping[int, str]
        property id -> what it is, for properties read but not understood
        (a PBARL / PBEAML section other than ROD, TUBE, BAR); :meth:`property_of` names them.
    card_counts : mapping[str, int]
        card name -> count of every card read.
    includes : tuple of str
        files read through INCLUDE.
    case_control : tuple of str
        the case-control lines (between CEND and BEGIN BULK).
    """

    path: str
    grids: Mapping[int, Grid]
    coords: Mapping[int, CoordSystem]
    elements: Mapping[int, Element]
    masses: Mapping[int, ConcentratedMass]
    materials: Mapping[int, Material]
    properties: Mapping[int, Property]
    constraints: tuple[Constraint, ...]
    rbe2: Mapping[int, Rbe2]
    spoints: tuple[int, ...]
    params: Mapping[str, tuple[str, ...]]
    unsupported: Mapping[str, int]
    card_counts: Mapping[str, int]
    includes: tuple[str, ...] = ()
    case_control: tuple[str, ...] = ()
    unread_properties: Mapping[int, str] = field(default_factory=dict)

    def property_of(self, eid: int, pid: int) -> Property:
        """The property ``pid`` of element ``eid``; ``NastranDataError`` naming why when it is
        not there (undefined, or a section type the reader does not read).

        Parameters
        ----------
        eid : int
            the element id, named in the error.
        pid : int
            the property id.

        Returns
        -------
        Property
            the property.

        Raises
        ------
        NastranDataError
            The property is undefined or of a section type the reader does not read.
        """
        prop = self.properties.get(pid)
        if prop is None:
            why = self.unread_properties.get(pid)
            raise NastranDataError(f"{self.path}: element {eid} uses property {pid}, "
                                   + (f"a {why}: its section is not read" if why else "which is not defined"))
        return prop

    # ---- parameters
    @property
    def wtmass(self) -> float:
        """PARAM WTMASS (Nastran default 1.0 when absent): deck mass x WTMASS = analysis mass."""
        values = self.params.get("WTMASS")
        if not values or not values[0]:
            return 1.0
        try:
            return nastran_float(values[0])
        except ValueError:
            raise NastranDataError(f"{self.path}: PARAM WTMASS value {values[0]!r} is not a number") from None

    @property
    def has_wtmass(self) -> bool:
        """True when the deck sets PARAM WTMASS."""
        return bool(self.params.get("WTMASS"))

    @property
    def grdpnt(self) -> int:
        """PARAM GRDPNT, the weight generator's reference point (-1 when absent)."""
        values = self.params.get("GRDPNT")
        if not values or not values[0]:
            return -1
        try:
            return nastran_int(values[0])
        except ValueError:
            raise NastranDataError(f"{self.path}: PARAM GRDPNT value {values[0]!r} is not an integer") from None

    def count(self, card: str) -> int:
        """Number of cards of the given name read (supported or not).

        Parameters
        ----------
        card : str
            the card name.

        Returns
        -------
        int
            the count.
        """
        return int(self.card_counts.get(card.upper(), 0))

    # ---- geometry
    def coord(self, cid: int) -> CoordSystem:
        """The frame ``cid`` (0 is basic).

        Parameters
        ----------
        cid : int
            the coordinate system id.

        Returns
        -------
        CoordSystem
            the frame.
        """
        if cid == 0:
            return CoordSystem(0, np.zeros(3), np.eye(3))
        try:
            return self.coords[cid]
        except KeyError:
            raise NastranDataError(
                f"{self.path}: coordinate system {cid} is not defined (only CORD2R frames are read)"
            ) from None

    def grid_basic(self, gid: int) -> np.ndarray:
        """Position of grid ``gid`` in the basic frame (3,).

        Parameters
        ----------
        gid : int
            the grid id.

        Returns
        -------
        ndarray, shape (3,)
            the position in basic.
        """
        try:
            g = self.grids[gid]
        except KeyError:
            raise NastranDataError(f"{self.path}: grid {gid} is not defined") from None
        c = self.coord(g.cp)
        return c.origin + c.axes @ np.asarray(g.xyz, float)

    def grids_basic(self, ids=None) -> tuple[np.ndarray, np.ndarray]:
        """(ids (n,), positions in basic (n, 3)) of the given grids (default: all, sorted).

        Parameters
        ----------
        ids : sequence of int or None, optional
            the grids (None: all, sorted).

        Returns
        -------
        ids : ndarray, shape (n,)
            the grid ids.
        positions : ndarray, shape (n, 3)
            their positions in basic.
        """
        ids = np.array(sorted(self.grids) if ids is None else list(ids), dtype=int)
        xyz = np.array([self.grid_basic(int(i)) for i in ids]).reshape(-1, 3)
        return ids, xyz

    def displacement_axes(self, gid: int) -> np.ndarray:
        """Axes (3x3, columns in basic) of grid ``gid``'s displacement frame cd.

        Parameters
        ----------
        gid : int
            the grid id.

        Returns
        -------
        ndarray, shape (3, 3)
            the axes, columns in basic.
        """
        try:
            g = self.grids[gid]
        except KeyError:
            raise NastranDataError(f"{self.path}: grid {gid} is not defined") from None
        return self.coord(g.cd).axes


class _Builder:
    def __init__(self, path: str) -> None:
        self.path = path
        self.grids: dict[int, Grid] = {}
        self.raw_coords: dict[int, tuple] = {}
        self.elements: dict[int, Element] = {}
        self.masses: dict[int, ConcentratedMass] = {}
        self.materials: dict[int, Material] = {}
        self.properties: dict[int, Property] = {}
        self.constraints: list[Constraint] = []
        self.rbe2: dict[int, Rbe2] = {}
        self.spoints: list[int] = []
        self.params: dict[str, tuple[str, ...]] = {}
        self.unsupported: dict[str, int] = {}
        self.unread_properties: dict[int, str] = {}
        self.counts: dict[str, int] = {}
        self.grdset = ("", "", "")
        self.includes: list[str] = []
        self.case_control: list[str] = []
        self.pending_grids: list[Card] = []

    # field helpers raising parse errors that name the card
    def _err(self, card: Card, msg: str) -> NastranParseError:
        return NastranParseError(msg, file=card.file, line=card.line, block=card.name)

    def i(self, card: Card, k: int, default: int | None = None, name: str = "") -> int:
        s = card.get(k)
        if s == "":
            if default is None:
                raise self._err(card, f"field {k + 2}{' (' + name + ')' if name else ''} is blank, an integer is required")
            return default
        try:
            return nastran_int(s)
        except ValueError:
            raise self._err(card, f"field {k + 2}{' (' + name + ')' if name else ''} = {s!r} is not an integer") from None

    def f(self, card: Card, k: int, default: float | None = None, name: str = "") -> float:
        s = card.get(k)
        if s == "":
            if default is None:
                raise self._err(card, f"field {k + 2}{' (' + name + ')' if name else ''} is blank, a real is required")
            return default
        try:
            return nastran_float(s)
        except ValueError:
            raise self._err(card, f"field {k + 2}{' (' + name + ')' if name else ''} = {s!r} is not a real number") from None

    def ids_list(self, card: Card, start: int) -> list[int]:
        """Integers from field ``start`` on, with ``THRU`` ranges."""
        out: list[int] = []
        toks = [t for t in card.fields[start:] if t != ""]
        k = 0
        while k < len(toks):
            t = toks[k].upper()
            if t == "THRU":
                if not out or k + 1 >= len(toks):
                    raise self._err(card, "THRU without both ends")
                try:
                    hi = nastran_int(toks[k + 1])
                except ValueError:
                    raise self._err(card, f"THRU end {toks[k + 1]!r} is not an integer") from None
                lo = out[-1]
                if hi < lo or hi - lo > 1_000_000:
                    raise self._err(card, f"THRU range {lo} THRU {hi} is invalid")
                out.extend(range(lo + 1, hi + 1))
                k += 2
                continue
            try:
                out.append(nastran_int(t))
            except ValueError:
                raise self._err(card, f"field {t!r} is not an integer") from None
            k += 1
        return out

    def add(self, card: Card) -> None:
        n = card.name
        self.counts[n] = self.counts.get(n, 0) + 1
        if n not in _SUPPORTED:
            self.unsupported[n] = self.unsupported.get(n, 0) + 1
            return
        getattr(self, "c_" + n.lower())(card)

    def c_grdset(self, c: Card) -> None:
        self.grdset = (c.get(1), c.get(5), c.get(6))

    def c_grid(self, c: Card) -> None:
        gid = self.i(c, 0, name="ID")
        cp_s = c.get(1) or self.grdset[0]
        cd_s = c.get(5) or self.grdset[1]
        ps = c.get(6) or self.grdset[2]
        cp = nastran_int(cp_s) if cp_s and is_int_token(cp_s.strip()) else (0 if not cp_s else None)
        cd = nastran_int(cd_s) if cd_s and is_int_token(cd_s.strip()) else (0 if not cd_s else None)
        if cp is None or cd is None:
            raise self._err(c, f"grid {gid}: CP {cp_s!r} or CD {cd_s!r} is not an integer")
        xyz = (self.f(c, 2, 0.0), self.f(c, 3, 0.0), self.f(c, 4, 0.0))
        self.grids[gid] = Grid(gid, cp, xyz, cd, ps)

    def c_cord2r(self, c: Card) -> None:
        cid = self.i(c, 0, name="CID")
        rid = self.i(c, 1, 0, name="RID")
        vals = [self.f(c, k, 0.0) for k in range(2, 11)]
        self.raw_coords[cid] = (rid, np.array(vals[0:3]), np.array(vals[3:6]), np.array(vals[6:9]), c)

    def _element(self, c: Card, nn: int, has_orientation: bool) -> None:
        eid = self.i(c, 0, name="EID")
        pid = self.i(c, 1, eid, name="PID")
        nodes = tuple(self.i(c, 2 + k, name=f"G{k + 1}") for k in range(nn))
        orient, g0 = None, None
        if has_orientation:
            x1 = c.get(4)
            if x1 and "." not in x1 and "E" not in x1.upper() and c.get(5) == "" and c.get(6) == "":
                g0 = self.i(c, 4, name="G0")
            elif x1:
                orient = (self.f(c, 4), self.f(c, 5, 0.0), self.f(c, 6, 0.0))
        self.elements[eid] = Element(eid, c.name, pid, nodes, orient, g0)

    def c_cbar(self, c: Card) -> None:
        self._element(c, 2, True)

    def c_cbeam(self, c: Card) -> None:
        self._element(c, 2, True)

    def c_crod(self, c: Card) -> None:
        self._element(c, 2, False)

    def _shell(self, c: Card, nn: int) -> None:
        self._element(c, nn, False)
        # continuation: field 8 blank, 9 TFLAG, 10.. T1..Tn (CQUAD4 and CTRIA3 alike)
        ts = tuple(self.f(c, 10 + k, name=f"T{k + 1}") if c.get(10 + k) else None for k in range(nn))
        tflag = self.i(c, 9, 0, name="TFLAG")
        if tflag not in (0, 1):
            raise self._err(c, f"TFLAG = {tflag} must be 0 or 1")
        e = self.elements[self.i(c, 0, name="EID")]
        if any(t is not None for t in ts) or tflag:
            self.elements[e.id] = Element(e.id, e.type, e.pid, e.nodes, thickness=ts, tflag=tflag)

    def c_cquad4(self, c: Card) -> None:
        self._shell(c, 4)

    def c_ctria3(self, c: Card) -> None:
        self._shell(c, 3)

    def c_chexa(self, c: Card) -> None:
        self._element(c, 8, False)

    def c_cpenta(self, c: Card) -> None:
        self._element(c, 6, False)

    def c_ctetra(self, c: Card) -> None:
        self._element(c, 4, False)

    def c_conm2(self, c: Card) -> None:
        eid = self.i(c, 0, name="EID")
        g = self.i(c, 1, name="G")
        cid = self.i(c, 2, 0, name="CID")
        m = self.f(c, 3, 0.0, name="M")
        off = (self.f(c, 4, 0.0), self.f(c, 5, 0.0), self.f(c, 6, 0.0))
        i11, i21, i22, i31, i32, i33 = (self.f(c, k, 0.0) for k in range(8, 14))
        inertia = np.array([[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]])
        inertia.setflags(write=False)
        self.masses[eid] = ConcentratedMass(eid, g, cid, m, off, inertia)

    def c_mat1(self, c: Card) -> None:
        mid = self.i(c, 0, name="MID")
        E = self.f(c, 1, 0.0, name="E")
        G = self.f(c, 2, 0.0, name="G")
        nu = self.f(c, 3, 0.0, name="NU")
        # MAT1 rules: two of E, G, nu given -> the third from E = 2 (1 + nu) G
        if c.get(1) and c.get(2) and not c.get(3):
            nu = E / (2.0 * G) - 1.0
        elif c.get(1) and not c.get(2) and c.get(3):
            G = E / (2.0 * (1.0 + nu))
        elif not c.get(1) and c.get(2) and c.get(3):
            E = 2.0 * (1.0 + nu) * G
        rho = self.f(c, 4, 0.0, name="RHO")
        self.materials[mid] = Material(mid, E, G, nu, rho)

    def c_pshell(self, c: Card) -> None:
        pid = self.i(c, 0, name="PID")
        mid = self.i(c, 1, 0, name="MID1")
        t = self.f(c, 2, 0.0, name="T")
        nsm = self.f(c, 7, 0.0, name="NSM")
        mid2 = self.i(c, 3, 0, name="MID2")
        ratio = self.f(c, 4, 1.0, name="12I/T**3")
        self.properties[pid] = Property(pid, "PSHELL", mid, t=t, nsm=nsm, mid2=mid2, bending_ratio=ratio)

    def c_pbar(self, c: Card) -> None:
        pid = self.i(c, 0, name="PID")
        mid = self.i(c, 1, name="MID")
        self.properties[pid] = Property(
            pid, "PBAR", mid, A=self.f(c, 2, 0.0), I1=self.f(c, 3, 0.0), I2=self.f(c, 4, 0.0),
            J=self.f(c, 5, 0.0), nsm=self.f(c, 6, 0.0), I12=self.f(c, 18, 0.0),
            # PBAR remark 4: blank or 0.0 K1/K2 mean infinite shear stiffness
            k1=self.f(c, 16, 0.0, name="K1") or None, k2=self.f(c, 17, 0.0, name="K2") or None)

    def c_prod(self, c: Card) -> None:
        pid = self.i(c, 0, name="PID")
        mid = self.i(c, 1, name="MID")
        self.properties[pid] = Property(pid, "PROD", mid, A=self.f(c, 2, 0.0), J=self.f(c, 3, 0.0),
                                        nsm=self.f(c, 5, 0.0))

    def c_pbeam(self, c: Card) -> None:
        pid = self.i(c, 0, name="PID")
        mid = self.i(c, 1, name="MID")
        self.properties[pid] = Property(
            pid, "PBEAM", mid, A=self.f(c, 2, 0.0), I1=self.f(c, 3, 0.0), I2=self.f(c, 4, 0.0),
            I12=self.f(c, 5, 0.0), J=self.f(c, 6, 0.0), nsm=self.f(c, 7, 0.0),
            **self._pbeam_shear(c))

    def _pbeam_shear(self, c: Card) -> dict:
        """K1, K2 of a PBEAM: the 8-field group after end A's stress line and the stations.

        Layout (MSC QRG PBEAM): fields 0-7 end A; then an optional C1..F2 line of end A;
        then for each station (intermediate or end B) a line starting with SO (YES, YESA,
        NO), followed by its own C1..F2 line when SO is YES; then K1, K2, S1, S2, ...
        Blank K1/K2 take the PBEAM default 1.0; 0.0 means infinite shear stiffness.
        """
        groups = [c.fields[k:k + 8] for k in range(8, len(c.fields), 8)]

        def so(g):
            return bool(g) and g[0].upper() in ("YES", "YESA", "NO")

        # a first group that is not a station is end A's stress-recovery line
        k = 1 if groups and not so(groups[0]) else 0
        while k < len(groups) and so(groups[k]):
            k += 2 if groups[k][0].upper() == "YES" else 1
        out = {"k1": 1.0, "k2": 1.0}
        if k < len(groups):
            for j, key in enumerate(("k1", "k2")):
                text = groups[k][j] if j < len(groups[k]) else ""
                if text:
                    try:
                        v = nastran_float(text)
                    except ValueError:
                        raise self._err(c, f"{key.upper()} = {text!r} is not a real number") from None
                    out[key] = v if v != 0.0 else None
        return out

    def _pbarl(self, c: Card) -> None:
        pid = self.i(c, 0, name="PID")
        mid = self.i(c, 1, name="MID")
        sec = c.get(3).upper()
        ndim = {"ROD": 1, "TUBE": 2, "BAR": 2}.get(sec)
        if ndim is None:
            # counted, not fatal: the geometry and the other properties stand; what needs this
            # property's section (mass, stiffness) says it is not read
            key = f"{c.name} {sec}"
            self.unsupported[key] = self.unsupported.get(key, 0) + 1
            self.unread_properties[pid] = f"{c.name} {pid} of section type {sec!r} (ROD, TUBE, BAR are read)"
            return
        dims = tuple(self.f(c, 8 + k, name=f"DIM{k + 1}") for k in range(ndim))
        nsm = self.f(c, 8 + ndim, 0.0, name="NSM")
        A, I1, I2, J = section_properties(sec, dims)
        k = PBARL_SHEAR_FACTORS[sec]
        self.properties[pid] = Property(pid, c.name, mid, A=A, I1=I1, I2=I2, J=J, nsm=nsm,
                                        section=sec, dims=dims, k1=k, k2=k)

    def c_pbarl(self, c: Card) -> None:
        self._pbarl(c)

    def c_pbeaml(self, c: Card) -> None:
        self._pbarl(c)

    def _components(self, c: Card, s: str) -> str:
        if s and not all(ch in "0123456" for ch in s):
            raise self._err(c, f"component field {s!r} is not made of digits 1-6")
        return s

    def c_spc(self, c: Card) -> None:
        sid = self.i(c, 0, name="SID")
        for k in (1, 4):
            if c.get(k):
                g = self.i(c, k, name="G")
                self.constraints.append(Constraint("SPC", sid, g, self._components(c, c.get(k + 1))))

    def c_spc1(self, c: Card) -> None:
        sid = self.i(c, 0, name="SID")
        comp = self._components(c, c.get(1))
        for g in self.ids_list(c, 2):
            self.constraints.append(Constraint("SPC1", sid, g, comp))

    def c_suport(self, c: Card) -> None:
        for k in range(0, 8, 2):
            if c.get(k):
                g = self.i(c, k, name="ID")
                self.constraints.append(Constraint("SUPORT", 0, g, self._components(c, c.get(k + 1))))

    def c_rbe2(self, c: Card) -> None:
        eid = self.i(c, 0, name="EID")
        gn = self.i(c, 1, name="GN")
        cm = self._components(c, c.get(2))
        dep = []
        for k in range(3, len(c.fields)):
            s = c.get(k)
            if s == "":
                continue
            try:
                dep.append(nastran_int(s))
            except ValueError:
                break  # ALPHA (thermal expansion) ends the list
        self.rbe2[eid] = Rbe2(eid, gn, cm, tuple(dep))

    def c_spoint(self, c: Card) -> None:
        self.spoints.extend(self.ids_list(c, 0))

    def c_param(self, c: Card) -> None:
        name = c.get(0).upper()
        if not name:
            raise self._err(c, "PARAM without a name")
        self.params[name] = tuple(v for v in c.fields[1:])

    def resolve_coords(self) -> dict[int, CoordSystem]:
        done: dict[int, CoordSystem] = {}

        def build(cid: int, depth: int) -> CoordSystem:
            if cid == 0:
                return CoordSystem(0, np.zeros(3), np.eye(3))
            if cid in done:
                return done[cid]
            if cid not in self.raw_coords or depth > 50:
                raise NastranDataError(f"{self.path}: coordinate system {cid} is undefined or circular")
            rid, a, b, cpt, card = self.raw_coords[cid]
            ref = build(rid, depth + 1)
            ez = b - a
            xz = cpt - a
            ey = np.cross(ez, xz)
            if np.linalg.norm(ez) == 0.0 or np.linalg.norm(ey) == 0.0:
                raise NastranParseError(f"CORD2R {cid}: points A, B, C are degenerate",
                                        file=card.file, line=card.line, block="CORD2R")
            ez = ez / np.linalg.norm(ez)
            ey = ey / np.linalg.norm(ey)
            ex = np.cross(ey, ez)
            axes = ref.axes @ np.column_stack([ex, ey, ez])
            origin = ref.origin + ref.axes @ a
            axes.setflags(write=False)
            origin.setflags(write=False)
            cs = CoordSystem(cid, origin, axes)
            done[cid] = cs
            return cs

        for cid in self.raw_coords:
            build(cid, 0)
        return done

    def model(self) -> BdfModel:
        ro = MappingProxyType  # read-only views: the model is immutable
        return BdfModel(
            self.path, ro(self.grids), ro(self.resolve_coords()), ro(self.elements), ro(self.masses),
            ro(self.materials), ro(self.properties), tuple(self.constraints), ro(self.rbe2),
            tuple(self.spoints), ro(self.params), ro(self.unsupported), ro(self.counts),
            tuple(self.includes), tuple(self.case_control), ro(self.unread_properties))


def section_properties(section: str, dims: tuple[float, ...]) -> tuple[float, float, float, float]:
    """Area, I1, I2, J of a PBARL/PBEAML section (MSC QRG PBARL figures), deck units.

    ROD: radius r. TUBE: outer radius, inner radius. BAR: width (along the element y
    axis), height (along z); I1 = w h^3 / 12 (bending in plane 1), J from the
    rectangular-section torsion series (Roark, Table 10.7, case 4).

    Parameters
    ----------
    section : str
        ``"ROD"``, ``"TUBE"`` or ``"BAR"``.
    dims : tuple of float
        its dimensions, deck units.

    Returns
    -------
    tuple[float, float, float, float]
        (A, I1, I2, J), deck units.
    """
    if section == "ROD":
        (r,) = dims
        A = math.pi * r * r
        I = math.pi * r ** 4 / 4.0
        return A, I, I, 2.0 * I
    if section == "TUBE":
        ro, ri = dims
        A = math.pi * (ro * ro - ri * ri)
        I = math.pi * (ro ** 4 - ri ** 4) / 4.0
        return A, I, I, 2.0 * I
    if section == "BAR":
        w, h = dims
        A = w * h
        I1 = w * h ** 3 / 12.0
        I2 = h * w ** 3 / 12.0
        a, b = max(w, h) / 2.0, min(w, h) / 2.0
        J = a * b ** 3 * (16.0 / 3.0 - 3.36 * (b / a) * (1.0 - b ** 4 / (12.0 * a ** 4))) if a > 0 else 0.0
        return A, I1, I2, J
    raise ValueError(f"section {section!r} is not supported")


def _read_lines(path: Path):
    checked_input(path, "file")
    with open(path, "rb") as fh:
        for k, raw in enumerate(fh, start=1):
            yield k, raw.decode("latin-1").rstrip("\r\n")


def _bulk_lines(builder: _Builder, path: Path, lines, depth: int, whole_file_is_bulk: bool):
    """Yield (lineno, text, file) of bulk data, following INCLUDE statements."""
    in_bulk = whole_file_is_bulk
    in_case = False
    pending_include: list[str] | None = None
    include_line = 0
    for lineno, text in lines:
        upper = text.strip().upper()
        if not in_bulk:
            if upper.startswith("BEGIN") and "BULK" in upper.replace(" ", ""):
                in_bulk = True
                in_case = False
            elif upper.startswith("CEND"):
                in_case = True
            elif in_case:
                builder.case_control.append(text)
            continue
        if pending_include is not None:
            pending_include.append(text)
            joined = " ".join(pending_include)
            if joined.count("'") >= 2:
                yield from _include(builder, path, joined, include_line, depth)
                pending_include = None
            continue
        if upper.startswith("ENDDATA"):
            return
        if upper.startswith("INCLUDE"):
            include_line = lineno
            if text.count("'") >= 2:
                yield from _include(builder, path, text, lineno, depth)
            else:
                pending_include = [text]
            continue
        if upper.startswith("BEGIN") and ("SUPER" in upper or "BULK" in upper):
            continue  # part superelement bulk sections are read into the same model
        yield lineno, text, str(path)
    if pending_include is not None:
        raise NastranParseError("INCLUDE statement without a closing quote", file=str(path),
                                line=include_line, block="INCLUDE")


def _include(builder: _Builder, path: Path, text: str, lineno: int, depth: int):
    first = text.find("'")
    last = text.find("'", first + 1)
    name = "".join(text[first + 1:last].split())
    target = Path(name) if os.path.isabs(name) else path.parent / name
    if depth >= _MAX_INCLUDE_DEPTH:
        raise NastranParseError(f"INCLUDE nesting deeper than {_MAX_INCLUDE_DEPTH} (recursive include?)",
                                file=str(path), line=lineno, block="INCLUDE")
    if not target.is_file():
        raise NastranParseError(f"included file {name!r} not found (looked for {target})",
                                file=str(path), line=lineno, block="INCLUDE")
    builder.includes.append(str(target))
    yield from _bulk_lines(builder, target, _read_lines(target), depth + 1, True)


def _has_sections(path: Path) -> bool:
    checked_input(path, "file")
    with open(path, "rb") as fh:
        for raw in fh:
            u = raw.decode("latin-1").strip().upper()
            if u.startswith("CEND") or (u.startswith("BEGIN") and "BULK" in u.replace(" ", "")):
                return True
    return False


def read_bdf(path) -> BdfModel:
    """Read a Nastran input deck (or an included bulk-data file).

    Executive and case control are skipped up to ``BEGIN BULK`` (the case-control lines
    are kept); a file with neither ``CEND`` nor ``BEGIN BULK`` is read as bulk data.

    Parameters
    ----------
    path : str or path-like
        the deck.

    Returns
    -------
    BdfModel
        the deck.

    Raises
    ------
    NastranParseError
        Malformed supported card, missing include file (file, line, card named).
    """
    path = Path(path)
    if not path.is_file():
        raise NastranParseError("file not found", file=str(path), line=0, block="deck")
    builder = _Builder(str(path))
    lines = _bulk_lines(builder, path, _read_lines(path), 0, not _has_sections(path))
    _feed(builder, lines)
    return builder.model()


def parse_bdf_lines(lines, label: str = "<text>") -> BdfModel:
    """Parse bulk-data lines (strings, no executive/case control), e.g. a sorted echo.

    Parameters
    ----------
    lines : iterable of str
        the bulk-data lines.
    label : str, optional
        the deck's label, named in errors.

    Returns
    -------
    BdfModel
        the deck.
    """
    builder = _Builder(label)
    _feed(builder, ((k, t, label) for k, t in enumerate(lines, start=1)))
    return builder.model()


def _feed(builder: _Builder, lines) -> None:
    # split per file so that card line numbers refer to the right file
    current_file = None
    chunk: list[tuple[int, str]] = []

    def flush():
        if chunk:
            for card in split_cards(iter(chunk), current_file):
                builder.add(card)

    for lineno, text, fname in lines:
        if fname != current_file:
            flush()
            chunk = []
            current_file = fname
        chunk.append((lineno, text))
    flush()
