"""Reader for DMIG matrices in punch files (e.g. ``PARAM,EXTOUT,DMIGPCH`` output KAAX/MAAX).

The DMIG layout (MSC Nastran Quick Reference Guide, DMIG): a header card
``DMIG NAME 0 IFO TIN TOUT POLAR - NCOL`` and, per column, ``DMIG NAME GJ CJ - GI CI AI BI
...``, small or large field, real exponents with ``E`` or ``D``. IFO = 6 is a symmetric
matrix of which one triangle is given. Only real matrices (TIN = 1 or 2) are read.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .cards import split_cards
from .errors import NastranDataError, NastranParseError, checked_input
from .fields import nastran_float, nastran_int

__all__ = ["DmigMatrix", "read_dmig_punch"]


@dataclass(frozen=True)
class DmigMatrix:
    """One DMIG matrix as a dense array.

    Attributes
    ----------
    name : str
        matrix name (``MAAX``, ``KAAX``, ...).
    form : int
        IFO (1 square, 2 or 9 rectangular, 6 symmetric).
    row_dofs, col_dofs : ndarray, shape (n, 2)
        int arrays of (grid or scalar point id, component),
        component 0 for scalar points, sorted.
    values : ndarray, shape (n_rows, n_cols)
        matrix in the run's units (mass matrices include WTMASS).
    file : str
        the file of its header card.
    line : int
        the line of its header card.
    """

    name: str
    form: int
    row_dofs: np.ndarray
    col_dofs: np.ndarray
    values: np.ndarray
    file: str
    line: int

    def index_of(self, grid: int, component: int) -> int:
        """Row index of DOF (grid, component); ``NastranDataError`` if absent.

        Parameters
        ----------
        grid : int
            grid or scalar point id.
        component : int
            component 1..6, 0 for a scalar point.

        Returns
        -------
        int
            the row index.

        Raises
        ------
        NastranDataError
            The DOF is not a row of the matrix.
        """
        hit = np.flatnonzero((self.row_dofs[:, 0] == grid) & (self.row_dofs[:, 1] == component))
        if hit.size == 0:
            raise NastranDataError(f"{self.file}: DMIG {self.name} has no DOF ({grid}, {component})")
        return int(hit[0])


def read_dmig_punch(path) -> dict[str, DmigMatrix]:
    """Read every DMIG matrix of a punch (or bulk-data) file.

    Parameters
    ----------
    path : str or path-like
        the punch file.

    Returns
    -------
    dict[str, DmigMatrix]
        dict name -> :class:`DmigMatrix`. Other cards are ignored.

    Raises
    ------
    NastranParseError
        A DMIG card with a field that is not a number, a complex matrix, an entry of a
        matrix whose header is missing (file, line and matrix named).
    """
    path = Path(path)
    checked_input(path, "DMIG")
    with open(path, "rb") as fh:
        lines = [(k, raw.decode("latin-1").rstrip("\r\n")) for k, raw in enumerate(fh, start=1)]
    headers: dict[str, tuple[int, int, int]] = {}
    entries: dict[str, list[tuple[int, int, int, int, float]]] = {}
    for card in split_cards(iter(lines), str(path)):
        if card.name != "DMIG":
            continue
        name = card.get(0).upper()
        block = f"DMIG {name}"

        def err(msg: str) -> NastranParseError:
            return NastranParseError(msg, file=card.file, line=card.line, block=block)

        def num(s: str, what: str, integer: bool):
            try:
                return nastran_int(s) if integer else nastran_float(s)
            except ValueError:
                raise err(f"{what} = {s!r} is not {'an integer' if integer else 'a number'}") from None

        if card.get(1) == "0":
            ifo = num(card.get(2), "IFO", True)
            tin = num(card.get(3), "TIN", True)
            if tin not in (1, 2):
                raise err(f"TIN = {tin}: only real matrices (TIN 1 or 2) are read")
            headers[name] = (ifo, tin, card.line)
            entries.setdefault(name, [])
            continue
        if name not in headers:
            raise err("column entry before the matrix header card")
        gj = num(card.get(1), "GJ", True)
        cj = num(card.get(2) or "0", "CJ", True)
        rest = card.fields[4:]
        for k in range(0, len(rest), 4):
            group = rest[k:k + 4]
            if not any(group):
                continue
            if len(group) < 3 or not group[0] or not group[2]:
                raise err(f"incomplete entry {list(group)!r} in column ({gj}, {cj})")
            gi = num(group[0], "GI", True)
            ci = num(group[1] or "0", "CI", True)
            a = num(group[2], "A", False)
            entries[name].append((gj, cj, gi, ci, a))
    out: dict[str, DmigMatrix] = {}
    for name, (ifo, _tin, line) in headers.items():
        ent = entries[name]
        cols = sorted({(e[0], e[1]) for e in ent})
        rows = sorted({(e[2], e[3]) for e in ent})
        if ifo == 6 or ifo == 1:
            rows = cols = sorted(set(rows) | set(cols))
        ri = {d: i for i, d in enumerate(rows)}
        ci_ = {d: i for i, d in enumerate(cols)}
        mat = np.zeros((len(rows), len(cols)))
        for gj, cj, gi, ci, a in ent:
            mat[ri[(gi, ci)], ci_[(gj, cj)]] = a
            if ifo == 6:
                mat[ri[(gj, cj)], ci_[(gi, ci)]] = a
        rd = np.array(rows, dtype=int).reshape(-1, 2)
        cd = np.array(cols, dtype=int).reshape(-1, 2)
        for arr in (mat, rd, cd):
            arr.setflags(write=False)
        out[name] = DmigMatrix(name, ifo, rd, cd, mat, str(path), line)
    return out
