"""MEFFMASS output: participation factors, effective mass and weight, fractions, the summary."""

from __future__ import annotations

import math
import re

import numpy as np

from ..results import MeffMass, ModalTable
from ._text import (_REFPT, _RTOL_PAIR, _RTOL_SUM, _float, _squeeze)

_MEFF_KEYS = {"MODAL PARTICIPATION FACTORS": "pf", "MODAL EFFECTIVE MASS": "em", "MODAL EFFECTIVE WEIGHT": "ew"}



class MeffmassBlocks:
    """Readers of the MEFFMASS tables and their cross-checks (mixed into the parser)."""

    TITLE_HANDLERS = {
        **{name: (lambda n: lambda p, line: p.meff_modal(line, n))(name) for name in _MEFF_KEYS},
        "MODAL EFFECTIVE MASS FRACTION": lambda p, line: p.meff_fraction(line),
        "TOTAL EFFECTIVE MASS FRACTION": lambda p, line: p.meff_total_fraction(line),
        "EFFECTIVE MASS MATRIX": lambda p, line: p.meff_matrix(line, "EFFECTIVE MASS MATRIX"),
        "A-SET RIGID BODY MASS MATRIX": lambda p, line: p.meff_matrix(line, "A-SET RIGID BODY MASS MATRIX"),
    }

    # ---- MEFFMASS
    def _meff_record(self, part: str, line: int, key=None) -> dict:
        key = (self.se, self.subcase) if key is None else key
        rec = self.meff[-1] if self.meff and self.meff[-1]["key"] == key else None
        if rec is None or part in rec:
            rec = {"key": key, "line": line}
            self.meff.append(rec)
        return rec

    @staticmethod
    def _meff_row(t):
        return (int(t[0]),) + tuple(_float(x) for x in t[1:])

    def meff_modal(self, title_line: int, name: str) -> None:
        """A per-mode MEFFMASS table (participation factors, effective mass or weight): the
        ``MODE FREQUENCY T1 .. R3`` header, one row per mode, over pages.

        Parameters
        ----------
        title_line : int
            the line number of the table's title, named in an error.
        name : str
            the table's title (a key of the parser's MEFFMASS table names).
        """
        def header_ok(text: str) -> bool:
            k = text.replace(" ", "").upper()
            return k.startswith("MODEFREQUENCYT1T2T3R1R2R3")

        def after_header() -> None:
            nxt = self.next_content()
            if nxt is not None and nxt[1].split() != ["NO."]:
                self.src.push(nxt)

        item = self.next_content()
        if item is None or not header_ok(item[1]):
            raise self.error("expected the column header MODE FREQUENCY T1 T2 T3 R1 R2 R3",
                             None if item is None else item[0])
        after_header()

        def cont(item) -> bool:
            head = item
            if _squeeze(item[1]) == _squeeze(name):
                head = self.next_content()
                if head is None:
                    return False
            if header_ok(head[1]):
                after_header()
                return True
            if head is not item:
                self.src.push(head)
            return False

        part = _MEFF_KEYS[name]
        key = (self.se, self.subcase)
        rows, lines, tot = self._table_rows(8, self._meff_row, cont, name, total=True)
        if not rows:
            raise self.error(f"{name} table without rows", title_line)
        if part in ("em", "ew") and tot is None:
            raise self.error(f"{name} table without its TOTAL row (a row is missing or damaged)", lines[-1])
        self._contiguous([r[0] for r in rows], lines, name)
        rec = self._meff_record(part, title_line, key)
        rec[part] = {"rows": rows, "lines": lines, "total": tot, "line": title_line}

    def meff_fraction(self, title_line: int) -> None:
        """``MODAL EFFECTIVE MASS FRACTION``: an optional translational or rotational subtitle,
        the header, one row per mode.

        Parameters
        ----------
        title_line : int
            the line number of the table's title, named in an error.
        """
        item = self.next_content()
        if item is None:
            raise self.error("file ends after the title")
        sub = ""
        up = item[1].upper()
        if up.strip().startswith("(FOR"):
            sub = "T" if "TRANSLATIONAL" in up else ("R" if "ROTATIONAL" in up else "?")
            if sub == "?":
                raise self.error(f"subtitle not understood: {item[1].strip()[:60]!r}", item[0])
            item = self.next_content()
            if item is None:
                raise self.error("file ends after the subtitle")

        def kind_of(text: str) -> str | None:
            k = text.replace(" ", "").upper()
            if k == "MODEFREQUENCYT1T2T3":
                return "T"
            if k == "MODEFREQUENCYR1R2R3":
                return "R"
            return None

        kind = kind_of(item[1])
        if kind is None:
            raise self.error(f"expected the column header MODE FREQUENCY T1 T2 T3 (or R1 R2 R3), found "
                             f"{item[1].strip()[:60]!r}", item[0])
        if sub and sub != kind:
            raise self.error(f"subtitle says {'translational' if sub == 'T' else 'rotational'} degrees of freedom, "
                             f"the column header {kind}1 {kind}2 {kind}3", item[0])
        self._expect(("NO.", "FRACTION", "SUM"), "the column header line NO. FRACTION SUM ...")

        def cont(item) -> bool:
            if _squeeze(item[1]) == "MODALEFFECTIVEMASSFRACTION":
                return False
            if kind_of(item[1]) == kind:
                self._expect(("NO.", "FRACTION", "SUM"), "the column header line NO. FRACTION SUM ...")
                return True
            return False

        part = "ft" if kind == "T" else "fr"
        key = (self.se, self.subcase)
        rows, lines, _ = self._table_rows(8, self._meff_row, cont, "MODAL EFFECTIVE MASS FRACTION")
        if not rows:
            raise self.error("MODAL EFFECTIVE MASS FRACTION table without rows", title_line)
        self._contiguous([r[0] for r in rows], lines, "MODAL EFFECTIVE MASS FRACTION")
        rec = self._meff_record(part, title_line, key)
        rec[part] = {"rows": rows, "lines": lines, "line": title_line}

    def meff_total_fraction(self, title_line: int) -> None:
        """``TOTAL EFFECTIVE MASS FRACTION``: text lines (the reference point, as ``AT REFERENCE
        POINT n`` or ``REFERENCE POINT AT ORIGIN OF BASIC COORDINATE SYSTEM``, or a subtitle a
        version adds), the ``T1 .. R3`` header, one row of six values.

        Parameters
        ----------
        title_line : int
            the line number of the table's title, named in an error.
        """
        ref = None
        for _ in range(5):
            item = self.next_content()
            if item is None:
                raise self.error("file ends after the title")
            if item[1].split() == ["T1", "T2", "T3", "R1", "R2", "R3"]:
                break
            up = " ".join(item[1].upper().split())
            if up[:1] in "0123456789-+." or "E+" in up or "E-" in up:
                raise self.error(f"expected the column header T1 T2 T3 R1 R2 R3, found {item[1].strip()[:60]!r}",
                                 item[0])
            if "REFERENCE POINT" in up:
                mr = _REFPT.search(up) or re.search(r"REFERENCE POINT\s*=\s*(-?\d+)", up)
                if mr:
                    ref = int(mr.group(1))
                elif "ORIGIN OF BASIC" in up:
                    ref = 0
                else:
                    raise self.error(f"reference point not understood: {item[1].strip()[:60]!r}", item[0])
                continue
            self.header_line_skipped(item)
        else:
            raise self.error("expected the column header T1 T2 T3 R1 R2 R3 within five lines of the title",
                             item[0])
        val = self.next_content()
        if val is None:
            raise self.error("file ends before the total effective mass fractions")
        toks = val[1].split()
        try:
            vals = [_float(x) for x in toks]
        except ValueError:
            raise self.error(f"malformed total effective mass fraction row: {val[1].strip()[:80]!r}", val[0]) from None
        if len(vals) != 6:
            raise self.error(f"total effective mass fraction row with {len(vals)} values, expected 6", val[0])
        rec = self._meff_record("tf", title_line)
        rec["tf"] = {"values": np.array(vals), "line": title_line, "vline": val[0]}
        if ref is not None:
            rec["ref"] = ref

    def meff_matrix(self, title_line: int, name: str) -> None:
        """A 6 x 6 MEFFMASS matrix between ``***`` borders, refused when not symmetric.

        Parameters
        ----------
        title_line : int
            the line number of the matrix's title, named in an error.
        name : str
            ``"EFFECTIVE MASS MATRIX"`` or ``"A-SET RIGID BODY MASS MATRIX"``.
        """
        item = self.next_content()
        if item is None or not item[1].strip().startswith("***"):
            raise self.error("expected the *** border of the matrix", None if item is None else item[0])
        M = self._matrix_rows(6, 6, name)
        nxt = self.next_content()
        if nxt is not None and not nxt[1].strip().startswith("***"):
            self.src.push(nxt)
        scale = float(np.abs(M).max())
        if np.abs(M - M.T).max() > 2e-6 * scale:
            raise self.error(f"{name} is not symmetric: a value is damaged")
        part = "emm" if name == "EFFECTIVE MASS MATRIX" else "aset"
        rec = self._meff_record(part, title_line)
        rec[part] = {"values": M, "line": title_line}


    def _check_meff(self, rec: dict) -> None:
        """Cross-checks of one subcase's MEFFMASS tables (see the module docstring)."""
        names = {"pf": "MODAL PARTICIPATION FACTORS", "em": "MODAL EFFECTIVE MASS", "ew": "MODAL EFFECTIVE WEIGHT",
                 "ft": "MODAL EFFECTIVE MASS FRACTION", "fr": "MODAL EFFECTIVE MASS FRACTION"}
        if ("ft" in rec) != ("fr" in rec):
            self.block = "MODAL EFFECTIVE MASS FRACTION"
            half = "rotational" if "ft" in rec else "translational"
            raise self.error(f"the {half} MODAL EFFECTIVE MASS FRACTION table of subcase {rec['key'][1]} is missing "
                             "(both are printed)", rec["ft" if "ft" in rec else "fr"]["line"])
        arrays = {}
        ref_modes = ref_freq = None
        for part in ("pf", "em", "ew", "ft", "fr"):
            if part not in rec:
                continue
            self.block = names[part]
            a = np.array(rec[part]["rows"], dtype=float).reshape(-1, 8)
            arrays[part] = a
            if ref_modes is None:
                ref_modes, ref_freq, ref_part = a[:, 0], a[:, 1], part
            elif a.shape[0] != ref_modes.size or np.any(np.abs(a[:, 1] - ref_freq) > 1e-6 * np.abs(ref_freq)):
                n = min(a.shape[0], ref_modes.size)
                bad = np.flatnonzero(np.abs(a[:n, 1] - ref_freq[:n]) > 1e-6 * np.abs(ref_freq[:n]))
                k = int(bad[0]) if bad.size else n - 1
                raise self.error(f"{a.shape[0]} modes where {names[ref_part]} has {ref_modes.size} (or the "
                                 f"frequencies differ): a row is missing or damaged", rec[part]["lines"][k])
        # against the eigenvalue table of the subcase
        gm = None
        if ref_modes is not None:
            tables = [t for t in self.eig_tables if t["key"][:2] == rec["key"]]
            if not tables and self.eig_tables:
                self.block = names[ref_part]
                raise self.error(f"MEFFMASS of subcase {rec['key'][1]}, superelement {rec['key'][0]}, without a REAL "
                                 f"EIGENVALUES table of that subcase and superelement (a page header damaged?)",
                                 rec[ref_part]["line"])
            if tables:
                match = None
                for t in reversed(tables):
                    ev = np.array(t["rows"], dtype=float).reshape(-1, 7)
                    if ev.shape[0] == ref_modes.size and np.all(np.abs(ev[:, 4] - ref_freq) <= 1e-6 * np.abs(ev[:, 4])):
                        match = ev
                        break
                if match is None:
                    self.block = names[ref_part]
                    raise self.error(f"the MEFFMASS tables ({ref_modes.size} modes) do not match the REAL EIGENVALUES "
                                     f"table of subcase {rec['key'][1]} (modes or CYCLES differ)",
                                     rec[ref_part]["lines"][-1])
                gm = match[:, 5]

        def fail(part, k, what):
            self.block = names[part]
            raise self.error(f"mode {k + 1}: {what} does not hold", rec[part]["lines"][k])

        def close(a, b, rtol, atol):
            return np.abs(a - b) <= rtol * np.maximum(np.abs(a), np.abs(b)) + atol

        for part in ("ft", "fr"):
            if part in arrays:
                a = arrays[part]
                frac, sums = a[:, 2::2], a[:, 3::2]
                tol = _RTOL_SUM * (np.cumsum(np.abs(frac), axis=0) + np.abs(sums)) + 1e-300
                bad = np.abs(np.cumsum(frac, axis=0) - sums) > tol
                if bad.any():
                    fail(part, int(np.flatnonzero(bad.any(axis=1))[0]), "SUM = running total of FRACTION")
        for part in ("em", "ew"):
            tot = rec.get(part, {}).get("total")
            if tot is not None:
                a = arrays[part][:, 2:]
                t = np.array(tot[0])
                if np.any(np.abs(a.sum(axis=0) - t) > _RTOL_SUM * (np.abs(a).sum(axis=0) + np.abs(t)) + 1e-300):
                    self.block = names[part]
                    raise self.error("TOTAL row differs from the column sums: a row is missing or damaged", tot[1])
        if "pf" in arrays and "em" in arrays and gm is not None:
            pred = arrays["pf"][:, 2:] ** 2 * gm[:, None]
            ok = close(pred, arrays["em"][:, 2:], 2 * _RTOL_PAIR, 1e-300)
            if not ok.all():
                fail("em", int(np.flatnonzero(~ok.all(axis=1))[0]),
                     "EFFECTIVE MASS = PARTICIPATION FACTOR^2 x GENERALIZED MASS")
        if "em" in arrays and "ew" in arrays:
            m, w = arrays["em"][:, 2:], arrays["ew"][:, 2:]
            nz = (m != 0) | (w != 0)
            if nz.any():
                r = float(np.median(w[nz] / np.where(m[nz] != 0, m[nz], np.inf)))
                ok = close(w, r * m, 2 * _RTOL_PAIR, 1e-300)
                if not ok.all():
                    fail("ew", int(np.flatnonzero(~ok.all(axis=1))[0]),
                         "EFFECTIVE WEIGHT = EFFECTIVE MASS / WTMASS (one ratio for every entry)")
        aset = rec.get("aset", {}).get("values")
        emm = rec.get("emm", {}).get("values")
        if aset is not None and "em" in arrays:
            d = np.diag(aset)
            for part, cols in (("ft", slice(0, 3)), ("fr", slice(3, 6))):
                if part in arrays:
                    with np.errstate(divide="ignore", invalid="ignore"):
                        pred = np.where(d[cols] != 0, arrays["em"][:, 2:][:, cols] / d[cols], 0.0)
                    ok = close(arrays[part][:, 2::2], pred, 2 * _RTOL_PAIR, 1e-300)
                    if not ok.all():
                        fail(part, int(np.flatnonzero(~ok.all(axis=1))[0]),
                             "FRACTION = EFFECTIVE MASS / A-SET RIGID BODY MASS diagonal")
        if "tf" in rec:
            tf = rec["tf"]["values"]
            self.block = "TOTAL EFFECTIVE MASS FRACTION"
            last = []
            if "ft" in arrays:
                last.append((slice(0, 3), arrays["ft"][-1, 3::2]))
            if "fr" in arrays:
                last.append((slice(3, 6), arrays["fr"][-1, 3::2]))
            for cols, s in last:
                if not close(tf[cols], s, 2 * _RTOL_PAIR, 1e-12).all():
                    raise self.error("TOTAL EFFECTIVE MASS FRACTION differs from the last SUM of the fraction tables",
                                     rec["tf"]["vline"])
            if emm is not None and aset is not None:
                d = np.diag(aset)
                with np.errstate(divide="ignore", invalid="ignore"):
                    pred = np.where(d != 0, np.diag(emm) / d, tf)
                if not close(tf, pred, 2 * _RTOL_PAIR, 1e-12).all():
                    raise self.error("TOTAL EFFECTIVE MASS FRACTION differs from the EFFECTIVE MASS MATRIX diagonal over "
                                     "the A-SET RIGID BODY MASS MATRIX diagonal", rec["tf"]["vline"])
        if emm is not None:
            self.block = "EFFECTIVE MASS MATRIX"
            scale = np.sqrt(np.outer(np.abs(np.diag(emm)), np.abs(np.diag(emm))))
            if "em" in arrays:
                col = arrays["em"][:, 2:]
                if not close(np.diag(emm), col.sum(axis=0), 2 * _RTOL_SUM, 1e-300).all() and \
                        np.any(np.abs(np.diag(emm) - col.sum(axis=0)) > _RTOL_SUM * (np.abs(col).sum(axis=0) + np.abs(np.diag(emm))) + 1e-300):
                    raise self.error("EFFECTIVE MASS MATRIX diagonal differs from the sums of MODAL EFFECTIVE MASS",
                                     rec["emm"]["line"])
            if "pf" in arrays and gm is not None:
                G = arrays["pf"][:, 2:]
                pred = (G * gm[:, None]).T @ G
                n = G.shape[0]
                if np.any(np.abs(pred - emm) > 4e-6 * scale * max(1.0, math.sqrt(n)) + 1e-12 * scale.max() + 1e-300):
                    raise self.error("EFFECTIVE MASS MATRIX differs from sum over modes of m_gen Gamma Gamma^T",
                                     rec["emm"]["line"])
        self.block = "(between blocks)"

    def _meff_objects(self):
        names = {"pf": "MODAL PARTICIPATION FACTORS", "em": "MODAL EFFECTIVE MASS", "ew": "MODAL EFFECTIVE WEIGHT"}
        for rec in self.meff:
            se, sc = rec["key"]
            tabs = {}
            for part, title in names.items():
                if part in rec:
                    a = np.array(rec[part]["rows"], dtype=float).reshape(-1, 8)
                    tot = rec[part].get("total")
                    tabs[part] = ModalTable(title, a[:, 0].astype(int), a[:, 1].copy(), a[:, 2:].copy(),
                                            rec[part]["line"], None if tot is None else np.array(tot[0]))
            frac = None
            if "ft" in rec or "fr" in rec:
                parts = [np.array(rec[p]["rows"], dtype=float).reshape(-1, 8) if p in rec else None for p in ("ft", "fr")]
                n = max(p.shape[0] for p in parts if p is not None)
                base = next(p for p in parts if p is not None)
                vals = np.full((n, 6), np.nan)
                sums = np.full((n, 6), np.nan)
                for j, p in enumerate(parts):
                    if p is not None and p.shape[0] == n:
                        vals[:, 3 * j:3 * j + 3] = p[:, 2::2]
                        sums[:, 3 * j:3 * j + 3] = p[:, 3::2]
                line = min(rec[p]["line"] for p in ("ft", "fr") if p in rec)
                frac = ModalTable("MODAL EFFECTIVE MASS FRACTION", base[:, 0].astype(int), base[:, 1].copy(),
                                  vals, line, None, sums)
            yield MeffMass(se, sc, tabs.get("pf"), tabs.get("em"), frac, tabs.get("ew"),
                           rec["tf"]["values"].copy() if "tf" in rec else None,
                           rec["emm"]["values"].copy() if "emm" in rec else None,
                           rec["aset"]["values"].copy() if "aset" in rec else None,
                           rec.get("ref"), rec["line"])


