"""``R E A L   E I G E N V A L U E S`` and ``C O M P L E X   E I G E N V A L U E   S U M M A R Y``."""

from __future__ import annotations

import numpy as np

from ..results import ComplexEigenvalues, EigenvalueTable
from ._text import (_RTOL_PAIR, _float, _squeeze)


class EigenvalueBlocks:
    """Readers of the eigenvalue tables (mixed into the parser)."""

    TITLE_HANDLERS = {
        "REAL EIGENVALUES": lambda p, line: p.eigenvalues(line),
        "COMPLEX EIGENVALUE SUMMARY": lambda p, line: p.complex_summary(line),
    }

    # ---- REAL EIGENVALUES
    @staticmethod
    def _eig_row(t):
        return (int(t[0]), int(t[1]), _float(t[2]), _float(t[3]), _float(t[4]), _float(t[5]), _float(t[6]))

    @staticmethod
    def _subtitle(text: str) -> str | None:
        """A parenthesised subtitle under the title (``(BEFORE AUGMENTATION OF RESIDUAL VECTORS)``,
        ``(ACTUAL MODES USED IN THE DYNAMIC ANALYSIS)``), its words; None for another line."""
        s = text[1:].strip()        # column 1 is carriage control
        if len(s) > 2 and s[0] == "(" and s[-1] == ")":
            return " ".join(s[1:-1].split()).upper()
        return None

    @staticmethod
    def _augmentation(subtitle: str) -> str:
        if "AUGMENTATION" not in subtitle:
            return ""
        return "before" if "BEFORE" in subtitle else ("after" if "AFTER" in subtitle else "")

    def _eig_header(self, continued: bool = False) -> str:
        """After the title: a subtitle (optional), text lines a version adds (listed as skipped),
        the two header lines. Returns the subtitle ("" without one)."""
        subtitle = ""
        for k in range(4):
            item = self.next_content()
            if item is None:
                raise self.error("file ends after the title")
            up = item[1].upper()
            if "MODE" in up and "EXTRACTION" in up:
                break
            sub = self._subtitle(item[1])
            if sub is not None and not subtitle:
                subtitle = sub
                continue
            if up.split()[:1] and (up.split()[0][:1] in "0123456789-+." or k == 3):
                raise self.error(f"expected the column header MODE EXTRACTION ..., found {item[1].strip()[:60]!r}"
                                 + (" on the continued page" if continued else ""), item[0])
            self.header_line_skipped(item)
        item = self.next_content()
        if item is None or "NO." not in item[1].upper():
            raise self.error("expected the column header line NO. ORDER ...", None if item is None else item[0])
        return subtitle

    def eigenvalues(self, title_line: int) -> None:
        """The real eigenvalue table: its subtitle (before or after augmentation), the header,
        one row per mode, over pages that repeat its title.

        Parameters
        ----------
        title_line : int
            the line number of the table's title, named in an error.
        """
        subtitle = self._eig_header()
        aug = self._augmentation(subtitle)

        def cont(item) -> bool:
            if _squeeze(item[1]) != "REALEIGENVALUES":
                return False
            sub = self.next_content()
            if sub is None:
                raise self.error("file ends after the title")
            page_sub = self._subtitle(sub[1]) or ""
            self.src.push(sub)
            if page_sub != subtitle:
                return False
            self._eig_header(continued=True)
            return True

        key = (self.se, self.subcase, aug, subtitle)
        rows, lines, _ = self._table_rows(7, self._eig_row, cont, "REAL EIGENVALUES")
        if not rows:
            raise self.error("REAL EIGENVALUES table without rows", title_line)
        prev = self.eig_tables[-1] if self.eig_tables else None
        if prev is not None and prev["key"] == key and rows[0][0] == prev["rows"][-1][0] + 1:
            # a page whose header was damaged: the table continues under its repeated title
            prev["rows"].extend(rows)
            prev["lines"].extend(lines)
            self._check_eigen(prev)
            return
        table = {"key": key, "rows": rows, "lines": lines, "line": title_line}
        self._check_eigen(table)
        if self.pending_roots is not None and aug in ("", "before") and "ACTUAL MODES" not in subtitle:
            n, ln = self.pending_roots
            if n != len(rows):
                raise self.error(f"the table has {len(rows)} modes, line {ln} says NUMBER OF ROOTS FOUND {n}",
                                 lines[-1])
        self.pending_roots = None
        self.eig_tables.append(table)

    def _check_eigen(self, table: dict) -> None:
        rows, lines = table["rows"], table["lines"]
        self._contiguous([r[0] for r in rows], lines, "REAL EIGENVALUES")
        a = np.array(rows, dtype=float).reshape(-1, 7)
        lam, rad, cyc, gm, gk = a[:, 2], a[:, 3], a[:, 4], a[:, 5], a[:, 6]
        checks = (
            (np.abs(rad * rad - np.abs(lam)) <= 2 * _RTOL_PAIR * np.maximum(np.abs(lam), rad * rad), "RADIANS^2 = |EIGENVALUE|"),
            (np.abs(cyc - rad / (2 * np.pi)) <= _RTOL_PAIR * np.maximum(cyc, rad / (2 * np.pi)), "CYCLES = RADIANS / 2 pi"),
            (np.abs(gk - lam * gm) <= 2 * _RTOL_PAIR * np.maximum(np.abs(gk), np.abs(lam * gm)),
             "GENERALIZED STIFFNESS = EIGENVALUE x GENERALIZED MASS"),
        )
        for ok, what in checks:
            if not ok.all():
                k = int(np.flatnonzero(~ok)[0])
                raise self.error(f"mode {int(a[k, 0])}: {what} does not hold: the row is damaged", lines[k])


    # ---- complex eigenvalue summary
    def complex_summary(self, title_line: int) -> None:
        """The complex eigenvalue summary: the ``ROOT EXTRACTION`` and ``NO. ORDER`` headers,
        one row per root, over pages.

        Parameters
        ----------
        title_line : int
            the line number of the table's title, named in an error.
        """
        item = self.next_content()
        if item is None or not ("ROOT" in item[1].upper() and "EXTRACTION" in item[1].upper()):
            raise self.error("expected the column header ROOT EXTRACTION ...", None if item is None else item[0])
        self._expect(("NO.", "ORDER"), "the column header line NO. ORDER ...")

        def row(t):
            return (int(t[0]), int(t[1]), _float(t[2]), _float(t[3]), _float(t[4]), _float(t[5]))

        def cont(item) -> bool:
            head = item
            if _squeeze(item[1]) == "COMPLEXEIGENVALUESUMMARY":
                head = self.next_content()
                if head is None:
                    return False
            if "ROOT" in head[1].upper() and "EXTRACTION" in head[1].upper():
                self._expect(("NO.", "ORDER"), "the column header line NO. ORDER ...")
                return True
            if head is not item:
                self.src.push(head)
            return False

        key = (self.se, self.subcase)
        rows, lines, _ = self._table_rows(6, row, cont, "COMPLEX EIGENVALUE SUMMARY")
        if not rows:
            raise self.error("COMPLEX EIGENVALUE SUMMARY without rows", title_line)
        self._contiguous([r[0] for r in rows], lines, "COMPLEX EIGENVALUE SUMMARY")
        self.cplx.append({"key": key, "rows": rows, "line": title_line})


    def _eig_objects(self):
        for f in self.eig_tables:
            a = np.array(f["rows"], dtype=float).reshape(-1, 7)
            se, sc, aug, subtitle = f["key"]
            yield EigenvalueTable(se, sc, aug, a[:, 0].astype(int), a[:, 1].astype(int), a[:, 2].copy(),
                                  a[:, 3].copy(), a[:, 4].copy(), a[:, 5].copy(), a[:, 6].copy(), f["line"], subtitle=subtitle)

    def _complex(self):
        for f in self.cplx:
            a = np.array(f["rows"], dtype=float).reshape(-1, 6)
            se, sc = f["key"]
            yield ComplexEigenvalues(se, sc, a[:, 0].astype(int), a[:, 1].astype(int), a[:, 2].copy(),
                                     a[:, 3].copy(), a[:, 4].copy(), a[:, 5].copy(), f["line"])

