"""``O U T P U T   F R O M   G R I D   P O I N T   W E I G H T   G E N E R A T O R`` and ``... W E I G H T   C H E C K``."""

from __future__ import annotations

import re

import numpy as np

from ..results import GridPointWeight
from ._text import (_float, _squeeze)


class WeightBlocks:
    """Reader of the weight outputs (mixed into the parser)."""

    TITLE_HANDLERS = {
        "GRID POINT WEIGHT GENERATOR": lambda p, line: p.weight(line, "GRID POINT WEIGHT GENERATOR"),
        "WEIGHT CHECK": lambda p, line: p.weight(line, "WEIGHT CHECK"),
    }

    def weight(self, title_line: int, kind: str) -> None:
        """A grid point weight generator output or a weight check: its reference point and
        DOF set, then its matrices.

        Parameters
        ----------
        title_line : int
            the line number of the output's title, named in an error.
        kind : str
            ``"GRID POINT WEIGHT GENERATOR"`` or ``"WEIGHT CHECK"``.
        """
        ref = None
        dof_set = None
        for _ in range(3):
            item = self.next_content()
            if item is None:
                raise self.error("file ends before REFERENCE POINT")
            up = item[1].upper()
            if "DEGREES OF FREEDOM SET" in up:
                dof_set = "".join(up.split("=", 1)[1].split()) if "=" in up else ""
                if not re.fullmatch(r"[A-Z]{1,2}(?:\+AUTO)?", dof_set):
                    raise self.error(f"DOF set not understood: {item[1].strip()[:60]!r}", item[0])
                continue
            if "REFERENCE POINT" in up:
                try:
                    tail = item[1].split("=", 1)[1].split()
                    if len(tail) != 1:
                        raise ValueError
                    ref = int(tail[0])
                except (ValueError, IndexError):
                    raise self.error(f"reference point not understood: {item[1].strip()[:60]!r}", item[0]) from None
                break
            raise self.error(f"expected REFERENCE POINT, found {item[1].strip()[:60]!r}", item[0])
        if ref is None:
            raise self.error("REFERENCE POINT line not found")
        self._expect((), "the M O title", exact="M O")
        M0 = self._matrix_rows(6, 6, "M O")
        scale = float(np.abs(M0).max())
        if np.abs(M0 - M0.T).max() > 2e-6 * scale:
            i, j = np.unravel_index(int(np.argmax(np.abs(M0 - M0.T))), M0.shape)
            raise self.error(f"M O is not symmetric (row {i + 1}, column {j + 1}): a value is damaged")
        item = self.next_content()
        if item is None:
            raise self.error("file ends after M O")
        s = item[1].strip()
        if _squeeze(item[1]).startswith("CHANGEWITHRESPECTTOG-SET"):
            pc = np.zeros(6)
            for r in range(6):
                it = self.next_content()
                if it is None:
                    raise self.error("file ends inside the percent-change matrix")
                body = it[1].strip()
                toks = body[1:-1].split() if body.startswith("*") and body.endswith("*") else []
                if toks == ["....", "N/A", "...."]:
                    pc[r] = np.nan          # not applicable (printed when the G set is not at hand)
                    continue
                if len(toks) != 2 or toks[1] != "%":
                    raise self.error(f"malformed percent-change row: {body[:80]!r}", it[0])
                try:
                    pc[r] = _float(toks[0])
                except ValueError:
                    raise self.error(f"malformed percent-change row: {body[:80]!r}", it[0]) from None
            nxt = self.next_content()
            if nxt is not None:
                body = nxt[1].strip()
                if body.startswith("*") and body.endswith("*") and "%" in body:
                    raise self.error("the percent-change matrix has more than 6 rows", nxt[0])
                self.src.push(nxt)
            self._check_percent(M0, pc, dof_set, item[0])
            self.gpwg.append(GridPointWeight(kind, ref, M0, None, None, None, None, None, None,
                                             self.se, self.subcase, title_line, dof_set=dof_set, percent_change=pc))
            return
        if s != "S":
            raise self.error(f"expected S or CHANGE WITH RESPECT TO G-SET ..., found {s[:60]!r}", item[0])
        S = self._matrix_rows(3, 3, "S")
        self._expect(("DIRECTION",), "DIRECTION")
        self._expect(("MASS", "C.G."), "the MASS AXIS SYSTEM header")
        dmass = np.zeros(3)
        dcg = np.zeros((3, 3))
        for r in range(3):
            item = self.next_content()
            if item is None:
                raise self.error("file ends inside the mass/C.G. table")
            toks = item[1].split()
            if len(toks) != 5 or toks[0] != "XYZ"[r]:
                raise self.error(f"malformed mass/C.G. row {item[1].strip()[:60]!r}", item[0])
            try:
                vals = [_float(x) for x in toks[1:5]]
            except ValueError:
                raise self.error(f"malformed mass/C.G. row {item[1].strip()[:60]!r}", item[0]) from None
            dmass[r] = vals[0]
            dcg[r] = vals[1:4]
        self._expect((), "I(S)", exact="I(S)")
        I_S = self._matrix_rows(3, 3, "I(S)")
        self._expect((), "I(Q)", exact="I(Q)")
        I_Q = self._matrix_rows(3, 1, "I(Q)").reshape(3)
        self._expect((), "Q", exact="Q")
        Q = self._matrix_rows(3, 3, "Q")
        self.gpwg.append(GridPointWeight(kind, ref, M0, S, dmass, dcg, I_S, I_Q, Q,
                                         self.se, self.subcase, title_line, dof_set=dof_set))

    def _check_percent(self, M0, pc, dof_set, line: int) -> None:
        g = [w for w in self.gpwg if w.dof_set == "G" and w.superelement == self.se and w.subcase == self.subcase]
        if not g:
            return
        base = np.diag(g[-1].M0)
        mine = np.diag(M0)
        ok = base != 0.0
        expect = np.where(ok, 100.0 * (mine / np.where(ok, base, 1.0) - 1.0), pc)
        known = ~np.isnan(pc)
        if np.any(known & (np.abs(expect - pc) > 0.5 + 1e-3 * np.abs(expect))):
            k = int(np.nanargmax(np.where(known, np.abs(expect - pc), np.nan)))
            raise self.error(f"set {dof_set}: CHANGE WITH RESPECT TO G-SET prints {pc[k]:g} % on row {k + 1}, the M O "
                             f"diagonals give {expect[k]:.2f} %", line)

