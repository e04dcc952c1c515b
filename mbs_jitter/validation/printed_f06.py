"""The eigenvectors, weight outputs and MEFFMASS tables of an f06 file as printed, read without the reader.

The reference side of the validation's Nastran area: regular expressions over the lines of the
file, independent of :mod:`nastran_io`. Each block's title line is found and the lines that
follow it are taken, matched by a row pattern, until a line that is neither a row, a blank line
nor a page header (``1 ... PAGE n`` and its two context lines, where ``SUPERELEMENT n`` and
``SUBCASE n`` are read). A MEFFMASS table continued on the next page (its column header printed
again) is joined. A block whose layout does not match what the patterns expect raises
``ValueError`` naming the file and line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["F06Lines", "VectorSet", "WeightBlock", "ModalRows", "MeffBlock", "read_lines", "eigenvector_sets",
           "weight_blocks", "meff_blocks"]

_NUM = r"[-+]?(?:\d+\.\d*|\.\d+)(?:[EeDd][-+]?\d+)?"  # a printed real: always with its point
_PAGE = re.compile(r"^1.*\bPAGE\s+\d+\s*$")
_CTX_SE = re.compile(r"\bSUPERELEMENT\s+(\d+)\s*$")
_CTX_SUBCASE = re.compile(r"\bSUBCASE\s+(\d+)\s*$")


def _f(token: str) -> float:
    return float(token.replace("D", "E").replace("d", "e"))


def _floats(text: str) -> list[float]:
    return [_f(t) for t in re.findall(_NUM, text)]


def _check(ok: bool, path: Path, line: int, what: str) -> None:
    if not ok:
        raise ValueError(f"{path.name}:{line}: {what}")


@dataclass
class F06Lines:
    """The lines of a file with, per line, the superelement and subcase of its page header.

    Attributes
    ----------
    path : Path
        the file.
    lines : list of str
        its lines (``lines[k - 1]`` is line k).
    se, subcase : list of int or None
        per line, the superelement and subcase its page header prints (None: none printed).
    header : list of bool
        per line, whether it belongs to a page header.
    """

    path: Path
    lines: list[str]
    se: list[int | None] = field(default_factory=list)
    subcase: list[int | None] = field(default_factory=list)
    header: list[bool] = field(default_factory=list)

    def __post_init__(self) -> None:
        n = len(self.lines)
        self.se, self.subcase, self.header = [None] * n, [None] * n, [False] * n
        se = sub = None
        for k, text in enumerate(self.lines):
            if _PAGE.match(text):  # a page line and its two context lines
                context = self.lines[k + 1:k + 3]
                se = next((int(m.group(1)) for c in context if (m := _CTX_SE.search(c))), None)
                sub = next((int(m.group(1)) for c in context if (m := _CTX_SUBCASE.search(c))), None)
                for i in range(k, min(k + 3, n)):
                    self.header[i] = True
            self.se[k], self.subcase[k] = se, sub

    def ctx(self, k: int) -> tuple[int | None, int | None]:
        """The superelement and subcase printed on the page of a line.

        Parameters
        ----------
        k : int
            the 0-based line.

        Returns
        -------
        tuple
            (superelement, subcase), None where the page header prints none.
        """
        return self.se[k], self.subcase[k]

    def only_headers(self, start: int, stop: int) -> bool:
        """Whether lines ``start:stop`` (0-based) are all page headers or blank.

        Parameters
        ----------
        start, stop : int
            the 0-based range of lines.

        Returns
        -------
        bool
            True when every line of the range is a page header or blank.
        """
        return all(self.header[k] or not self.lines[k].strip() for k in range(start, stop))


def read_lines(path: Path) -> F06Lines:
    """The file's lines, every byte a character (latin-1), split on line feeds only.

    Parameters
    ----------
    path : Path
        the f06 file.

    Returns
    -------
    F06Lines
        its lines and page contexts.
    """
    raw = Path(path).read_bytes().decode("latin-1")
    lines = [line.rstrip("\r") for line in raw.split("\n")]  # not splitlines(): 0x85 is no line end here
    if lines and lines[-1] == "":
        lines.pop()
    return F06Lines(Path(path), lines)


# ---------------------------------------------------------------------------------------------
# R E A L   E I G E N V E C T O R   N O .  k
# ---------------------------------------------------------------------------------------------
_VEC_TITLE = re.compile(rf"^\s*CYCLES\s*=\s*({_NUM})\s+R E A L   E I G E N V E C T O R   N O \.\s+(\d+)\s*$")
_VEC_EIGVAL = re.compile(rf"^\s*EIGENVALUE\s*=\s*({_NUM})\s*$")
_VEC_HEAD = re.compile(r"^\s*POINT ID\.\s+TYPE\s+T1\s+T2\s+T3\s+R1\s+R2\s+R3\s*$")
_VEC_GRID = re.compile(rf"^\s+(\d+)\s+G\s+((?:{_NUM}\s+){{5}}{_NUM})\s*$")
_VEC_SCALAR = re.compile(rf"^\s+(\d+)\s+[SE]\s+((?:{_NUM}\s+){{0,5}}{_NUM})\s*$")


@dataclass
class VectorSet:
    """The eigenvectors printed under one page context, each mode's blocks joined.

    Attributes
    ----------
    se, subcase : int or None
        the page context.
    modes : dict
        mode -> ``{"eigenvalue", "cycles", "grids": {grid: [T1..R3]}, "scalars": {point: value}}``.
    n_blocks : int
        the vector blocks printed (a mode's vector may take several: grid groups, page breaks).
    line : int
        1-based line of the first vector title.
    groups : int
        passes over the modes (a pass restarts at a lower mode number).
    last_mode : int
        the mode of the last block read.
    """

    se: int | None
    subcase: int | None
    modes: dict = field(default_factory=dict)
    n_blocks: int = 0
    line: int = 0
    groups: int = 0
    last_mode: int = 0


def eigenvector_sets(f: F06Lines) -> tuple[VectorSet, ...]:
    """Every R E A L   E I G E N V E C T O R block, grouped by page context, in print order.

    Parameters
    ----------
    f : F06Lines
        the file.

    Returns
    -------
    tuple of VectorSet
        one per (superelement, subcase) printing vectors.
    """
    lines, n = f.lines, len(f.lines)
    sets: dict[tuple, VectorSet] = {}
    for k, text in enumerate(lines):
        m = _VEC_TITLE.match(text)
        if not m:
            continue
        cycles, mode = _f(m.group(1)), int(m.group(2))
        ev = _VEC_EIGVAL.match(lines[k - 1])
        _check(ev is not None, f.path, k, "no EIGENVALUE = line above the eigenvector title")
        assert ev is not None
        j = k + 1
        while j < n and not lines[j].strip():
            j += 1
        _check(j < n and bool(_VEC_HEAD.match(lines[j])), f.path, j + 1, "eigenvector column header expected")
        j += 1
        key = f.ctx(k)
        vs = sets.setdefault(key, VectorSet(*key, line=k + 1))
        vs.n_blocks += 1
        vs.groups += mode < vs.last_mode or vs.groups == 0
        vs.last_mode = mode
        vec = vs.modes.setdefault(mode, {"eigenvalue": _f(ev.group(1)), "cycles": cycles,
                                         "grids": {}, "scalars": {}})
        _check((vec["eigenvalue"], vec["cycles"]) == (_f(ev.group(1)), cycles), f.path, k + 1,
               f"a block of vector {mode} with another EIGENVALUE / CYCLES")
        got = 0
        while j < n:
            g = _VEC_GRID.match(lines[j])
            s = _VEC_SCALAR.match(lines[j]) if not g else None
            if g:
                grid = int(g.group(1))
                _check(grid not in vec["grids"], f.path, j + 1, f"grid {grid} twice in vector {mode}")
                vec["grids"][grid] = _floats(g.group(2))
            elif s:
                first = int(s.group(1))
                for i, v in enumerate(_floats(s.group(2))):  # the values of a line: consecutive ids
                    _check(first + i not in vec["scalars"], f.path, j + 1, f"scalar {first + i} twice")
                    vec["scalars"][first + i] = v
            elif lines[j].strip():
                break
            got += bool(g or s)
            j += 1
        _check(got > 0, f.path, k + 1, f"eigenvector {mode} block without rows")
        # a block cut by a page break goes on under a repeated title: rows straight after the
        # page header would be a continuation this extraction does not join
        while j < n and (f.header[j] or not lines[j].strip()):
            j += 1
        _check(j == n or not _VEC_GRID.match(lines[j]), f.path, j + 1, "grid rows without a vector title")
    return tuple(sets.values())


# ---------------------------------------------------------------------------------------------
# O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R / W E I G H T   C H E C K
# ---------------------------------------------------------------------------------------------
_W_TITLE = re.compile(r"^\s*O U T P U T   F R O M   (G R I D   P O I N T   W E I G H T   G E N E R A T O R|"
                      r"W E I G H T   C H E C K)\s*$")
_W_SET = re.compile(r"^0?\s*DEGREES OF FREEDOM SET\s*=\s*(\S+)\s*$")
_W_REF = re.compile(r"^0?\s*REFERENCE POINT\s*=\s*(\d+)\s*$")
_W_STAR = re.compile(r"^\s*\*(.*)\*\s*$")
_W_DIR = re.compile(rf"^\s*([XYZ])\s+({_NUM})\s+({_NUM})\s+({_NUM})\s+({_NUM})\s*$")
_W_SECTIONS = {"M O": "M0", "S": "S", "I(S)": "I_S", "I(Q)": "I_Q", "Q": "Q"}


@dataclass
class WeightBlock:
    """One GPWG or WEIGHT CHECK output as printed.

    Attributes
    ----------
    line : int
        1-based line of its title.
    kind : str
        ``"GRID POINT WEIGHT GENERATOR"`` or ``"WEIGHT CHECK"``.
    se, subcase : int or None
        the page context.
    dof_set : str or None
        the DEGREES OF FREEDOM SET printed (None: not printed).
    reference_point : int or None
        the REFERENCE POINT printed.
    parts : dict
        ``M0``, ``S``, ``I_S``, ``I_Q``, ``Q``: row lists; ``percent``: six values (N/A: NaN).
    direction : list
        rows (axis, mass, x-cg, y-cg, z-cg).
    """

    line: int
    kind: str = ""
    se: int | None = None
    subcase: int | None = None
    dof_set: str | None = None
    reference_point: int | None = None
    parts: dict = field(default_factory=dict)
    direction: list = field(default_factory=list)

    def arrays(self) -> dict[str, np.ndarray | None]:
        """The printed values under the names of the reader's attributes (None: not printed).

        Returns
        -------
        dict
            ``M0``, ``S``, ``direction_mass``, ``direction_cg``, ``I_S``, ``I_Q``, ``Q``, ``percent_change``.
        """
        p = self.parts
        d = np.array([row[1:] for row in self.direction]) if self.direction else None
        return {"M0": np.array(p["M0"]), "S": np.array(p["S"]) if "S" in p else None,
                "direction_mass": None if d is None else d[:, 0], "direction_cg": None if d is None else d[:, 1:],
                "I_S": np.array(p["I_S"]) if "I_S" in p else None,
                "I_Q": np.array(p["I_Q"]).ravel() if "I_Q" in p else None,
                "Q": np.array(p["Q"]) if "Q" in p else None,
                "percent_change": np.array(p["percent"]) if "percent" in p else None}


def weight_blocks(f: F06Lines) -> tuple[WeightBlock, ...]:
    """Every GPWG / WEIGHT CHECK output of the file, in print order.

    Parameters
    ----------
    f : F06Lines
        the file.

    Returns
    -------
    tuple of WeightBlock
        the printed outputs.
    """
    lines, n = f.lines, len(f.lines)
    out = []
    for k, text in enumerate(lines):
        title = _W_TITLE.match(text)
        if not title:
            continue
        w = WeightBlock(k + 1, title.group(1).replace("   ", "_").replace(" ", "").replace("_", " "), *f.ctx(k))
        section = None
        j = k + 1
        while j < n and not f.header[j]:
            s = lines[j][1:].strip() if lines[j][:1] == "0" else lines[j].strip()  # carriage control "0"
            star = _W_STAR.match(lines[j])
            if (ms := _W_SET.match(lines[j])):
                w.dof_set = ms.group(1)
            elif (mr := _W_REF.match(lines[j])):
                w.reference_point = int(mr.group(1))
            elif s in _W_SECTIONS:
                section = _W_SECTIONS[s]
                w.parts[section] = []
            elif s.startswith("CHANGE WITH RESPECT TO G-SET RIGID BODY MASS/WEIGHT"):
                section = "percent"
                w.parts[section] = []
            elif s == "DIRECTION" or s.startswith("MASS AXIS SYSTEM (S)"):
                section = "direction"
            elif section == "direction" and (md := _W_DIR.match(lines[j])):
                w.direction.append((md.group(1), *(_f(x) for x in md.groups()[1:])))
            elif star and section == "percent":
                cell = star.group(1)
                mp = re.search(r"(-?\d+)\s*%", cell)
                _check(bool(mp) or "N/A" in cell, f.path, j + 1, f"percent row {cell!r}")
                w.parts["percent"].append(float(mp.group(1)) if mp else np.nan)
            elif star and section in ("M0", "S", "I_S", "I_Q", "Q"):
                w.parts[section].append(_floats(star.group(1)))
            elif s:
                break
            j += 1
        _check(w.reference_point is not None, f.path, k + 1, "no REFERENCE POINT")
        _check("M0" in w.parts and np.array(w.parts["M0"]).shape == (6, 6), f.path, k + 1, "no 6 x 6 M O matrix")
        for part in ("S", "I_S", "Q"):
            _check(part not in w.parts or np.array(w.parts[part]).shape == (3, 3), f.path, k + 1,
                   f"{part} not 3 x 3")
        _check("I_Q" not in w.parts or [len(r) for r in w.parts["I_Q"]] == [1, 1, 1], f.path, k + 1,
               "I(Q) not a diagonal")
        _check(not w.direction or [d[0] for d in w.direction] == ["X", "Y", "Z"], f.path, k + 1,
               "direction rows not X, Y, Z")
        _check("percent" not in w.parts or len(w.parts["percent"]) == 6, f.path, k + 1,
               "percent change not 6 rows")
        out.append(w)
    return tuple(out)


# ---------------------------------------------------------------------------------------------
# MEFFMASS
# ---------------------------------------------------------------------------------------------
_MEFF_MODAL = re.compile(r"^\s*(MODAL PARTICIPATION FACTORS|MODAL EFFECTIVE MASS|MODAL EFFECTIVE WEIGHT|"
                         r"MODAL EFFECTIVE MASS FRACTION)\s*$")
_MEFF_ROW = re.compile(rf"^\s+(\d+)\s+((?:{_NUM}\s+){{6}}{_NUM})\s*$")
_MEFF_TOTAL = re.compile(rf"^\s*TOTAL\s+((?:{_NUM}\s+){{5}}{_NUM})\s*$")
_MEFF_MATRIX = re.compile(r"^\s*(EFFECTIVE MASS MATRIX|A-SET RIGID BODY MASS MATRIX)\s*$")
_MEFF_TOTAL_FRACTION = re.compile(r"^\s*TOTAL EFFECTIVE MASS FRACTION\s*$")
_MEFF_DOF_HEAD = re.compile(r"^\s*T1\s+T2\s+T3\s+R1\s+R2\s+R3\s*$")
_MEFF_BORDER = re.compile(r"^\s*\*\*\*\s+\*\*\*\s*$")


@dataclass
class ModalRows:
    """One MEFFMASS table of modes: frequencies and six columns per mode, its TOTAL row if printed.

    Attributes
    ----------
    line : int
        1-based line of the title.
    title : str
        the printed title.
    dofs : str
        ``"T1 T2 T3 R1 R2 R3"``, or ``"T1 T2 T3"`` / ``"R1 R2 R3"`` for a fraction table.
    modes : list
        the MODE column.
    freq : list
        the FREQUENCY column.
    values : list
        the (N, 6) values as printed (fractions: FRACTION, SUM pairs).
    total : list or None
        the TOTAL row, where printed.
    pages : int
        the pages the table takes (a continuation page prints the column header again).
    """

    line: int
    title: str
    dofs: str
    modes: list = field(default_factory=list)
    freq: list = field(default_factory=list)
    values: list = field(default_factory=list)
    total: list | None = None
    pages: int = 1


@dataclass
class MeffBlock:
    """The MEFFMASS output of one page context.

    Attributes
    ----------
    se, subcase : int or None
        the page context.
    tables : dict
        ``PF``, ``EM``, ``EW``, ``FT``, ``FR`` -> :class:`ModalRows`.
    total_fraction : list or None
        the TOTAL EFFECTIVE MASS FRACTION line.
    reference : str or None
        the reference-point line printed under TOTAL EFFECTIVE MASS FRACTION.
    matrices : dict
        ``"EFFECTIVE MASS MATRIX"``, ``"A-SET RIGID BODY MASS MATRIX"`` -> 6 x 6 rows.
    """

    se: int | None
    subcase: int | None
    tables: dict = field(default_factory=dict)
    total_fraction: list | None = None
    reference: str | None = None
    matrices: dict = field(default_factory=dict)


def _modal_table(f: F06Lines, k: int, title: str) -> ModalRows:
    lines, n = f.lines, len(f.lines)
    j = k + 1
    heads: list[str] = []
    while len(heads) < 2:  # the two column-header lines (blank lines and a "(FOR ...)" subtitle before)
        _check(j < n, f.path, k + 1, f"{title} without its column header")
        s = lines[j].strip()
        if s.startswith(("MODE", "NO.")):
            heads.append(s)
        else:
            _check(not s or (s.startswith("(") and not heads), f.path, j + 1, f"{title} header {s!r}")
        j += 1
    dofs = " ".join(d for d in heads[0].split() if re.fullmatch(r"[TR][123]", d))
    t = ModalRows(k + 1, title, dofs)
    modes = t.modes
    while j < n:
        s = lines[j].strip()
        row = _MEFF_ROW.match(lines[j])
        tot = _MEFF_TOTAL.match(lines[j])
        if row:
            vals = _floats(row.group(2))
            modes.append(int(row.group(1)))
            t.freq.append(vals[0])
            t.values.append(vals[1:])
        elif tot:
            _check(t.total is None, f.path, j + 1, "second TOTAL row")
            t.total = _floats(tot.group(1))
        elif s in heads:  # a continuation page prints the column header again, without title
            t.pages += heads.index(s) == 0
        elif s and not f.header[j]:
            break
        j += 1
    _check(modes == list(range(1, len(modes) + 1)) and bool(modes), f.path, k + 1, f"{title} modes not 1..N")
    return t


def meff_blocks(f: F06Lines) -> tuple[MeffBlock, ...]:
    """Every MEFFMASS output of the file, one per page context, in print order.

    Parameters
    ----------
    f : F06Lines
        the file.

    Returns
    -------
    tuple of MeffBlock
        the printed outputs.
    """
    lines, n = f.lines, len(f.lines)
    out: dict[tuple, MeffBlock] = {}
    for k, text in enumerate(lines):
        m = _MEFF_MODAL.match(text)
        mm = _MEFF_MATRIX.match(text)
        if not (m or mm or _MEFF_TOTAL_FRACTION.match(text)):
            continue
        block = out.setdefault(f.ctx(k), MeffBlock(*f.ctx(k)))
        if m:
            t = _modal_table(f, k, m.group(1))
            key = {"MODAL PARTICIPATION FACTORS": "PF", "MODAL EFFECTIVE MASS": "EM",
                   "MODAL EFFECTIVE WEIGHT": "EW"}.get(t.title) or {"T1 T2 T3": "FT", "R1 R2 R3": "FR"}.get(t.dofs)
            _check(key is not None, f.path, k + 1, f"{t.title} columns {t.dofs}")
            _check(key not in block.tables, f.path, k + 1, f"{t.title} twice in one subcase")
            block.tables[key] = t
        elif mm:
            _check(k + 8 < n and bool(_MEFF_BORDER.match(lines[k + 1])) and bool(_MEFF_BORDER.match(lines[k + 8])),
                   f.path, k + 1, f"{mm.group(1)} not 6 rows between borders")
            rows = []
            for i in range(6):
                star = _W_STAR.match(lines[k + 2 + i])
                _check(star is not None, f.path, k + 3 + i, f"{mm.group(1)} row")
                assert star is not None
                rows.append(_floats(star.group(1)))
            _check(np.array(rows).shape == (6, 6), f.path, k + 1, f"{mm.group(1)} not 6 x 6")
            block.matrices[mm.group(1)] = rows
        else:
            j = k + 1
            while j < min(k + 8, n) and not _MEFF_DOF_HEAD.match(lines[j]):  # the reference line, blanks
                if "REFERENCE POINT" in lines[j]:
                    block.reference = lines[j].strip()
                j += 1
            _check(j + 1 < n and bool(_MEFF_DOF_HEAD.match(lines[j])), f.path, k + 1,
                   "TOTAL EFFECTIVE MASS FRACTION without T1 .. R3 header")
            vals = _floats(lines[j + 1])
            _check(len(vals) == 6, f.path, j + 2, "TOTAL EFFECTIVE MASS FRACTION not six values")
            block.total_fraction = vals
    return tuple(out.values())
