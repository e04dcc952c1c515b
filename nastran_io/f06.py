"""Streaming reader for Nastran f06 (printed output) files, MSC and NX/Simcenter.

Blocks read: ``R E A L   E I G E N V A L U E S`` (every subcase and superelement, with
the before/after residual-vector augmentation subtitle), ``R E A L   E I G E N V E C T O R``
(grid and scalar points), ``O U T P U T   F R O M   G R I D   P O I N T   W E I G H T
G E N E R A T O R`` and ``... W E I G H T   C H E C K``, the MEFFMASS tables ``MODAL
PARTICIPATION FACTORS``, ``MODAL EFFECTIVE MASS`` and ``MODAL EFFECTIVE MASS FRACTION``,
``C O M P L E X   E I G E N V A L U E   S U M M A R Y`` and the ``S O R T E D   B U L K
D A T A   E C H O``. Every other titled block is skipped and listed in ``blocks_seen``.

The file is read line by line (memory bounded by the result); bytes are decoded as
Latin-1 (every byte is a character: cp1252 and other non-UTF-8 bytes never fail), CR LF
and LF endings are accepted. Tables continued over page breaks (page header and the title
repeated) are joined. A malformed row of a table being read raises
:class:`~nastran_io.errors.NastranParseError` naming the file, line and block.
"""

from __future__ import annotations

import re
from array import array
from pathlib import Path

import numpy as np

from .errors import NastranParseError
from .fields import nastran_float
from .results import (ComplexEigenvalues, EigenvalueTable, Eigenvectors, F06Result,
                      GridPointWeight, MeffMass, ModalTable)

__all__ = ["read_f06", "parse_f06_text"]

_PAGE = re.compile(r"PAGE\s+\d+\s*$")
_STAMP = re.compile(r"(SIMCENTER NASTRAN|NX NASTRAN|MSC\.NASTRAN|MSC/NASTRAN|MSC NASTRAN|NASTRAN)"
                    r"\s+(\d+/\s*\d+/\s*\d+)\s+PAGE", re.IGNORECASE)
_SE = re.compile(r"SUPERELEMENT\s+(\d+)\s*$")
_SUBCASE = re.compile(r"SUBCASE\s+(\d+)\s*$")
_BANNER_SIMCENTER = re.compile(r"\*\s*\*\s+Simcenter Nastran\s+(\S+)\s+\*\s*\*")
_BANNER_VERSION = re.compile(r"\*\s*\*\s+Version\s+(\S+)\s+\*\s*\*")
_BANNER_VERSION_NX = re.compile(r"\*\s*\*\s+VERSION\s+-\s+(\S+)\s+\*\s*\*")
_BANNER_PRODUCT = re.compile(r"\*\s*\*\s+(M S C[ .]+N a s t r a n|N X   N a s t r a n|Simcenter Nastran)")
_SPACED = re.compile(r"^[0 ]?\s+((?:[A-Z0-9()/.-] ){3,}[A-Z0-9()/.-](?:\s{2,4}(?:[A-Z0-9()/.-] )*[A-Z0-9()/.-])*)\s*$")
_ECHO_ROW = re.compile(r"^\s+\d+-\s?")

_TITLES = {
    "REALEIGENVALUES": "REAL EIGENVALUES",
    "OUTPUTFROMGRIDPOINTWEIGHTGENERATOR": "GRID POINT WEIGHT GENERATOR",
    "OUTPUTFROMWEIGHTCHECK": "WEIGHT CHECK",
    "COMPLEXEIGENVALUESUMMARY": "COMPLEX EIGENVALUE SUMMARY",
    "MODALPARTICIPATIONFACTORS": "MODAL PARTICIPATION FACTORS",
    "MODALEFFECTIVEMASS": "MODAL EFFECTIVE MASS",
    "MODALEFFECTIVEMASSFRACTION": "MODAL EFFECTIVE MASS FRACTION",
    "MODALEFFECTIVEMASSSUMMARY": "MODAL EFFECTIVE MASS SUMMARY",
    "SORTEDBULKDATAECHO": "SORTED BULK DATA ECHO",
}


def _squeeze(text: str) -> str:
    s = text.replace(" ", "").upper()
    return s[1:] if s.startswith("0") else s


def _spaced_name(text: str) -> str:
    s = re.sub(r"(?<=\S) (?=\S)", "", text.strip().lstrip("0").strip())
    return " ".join(s.split())


def _float(tok: str) -> float:
    try:
        return float(tok)
    except ValueError:
        return nastran_float(tok)


class _Source:
    """Line source with push-back; lines are (number, text without line ending)."""

    def __init__(self, fh) -> None:
        self._it = iter(fh)
        self._back: list[tuple[int, str]] = []
        self.lineno = 0
        self.last = ""

    def next(self) -> tuple[int, str] | None:
        if self._back:
            item = self._back.pop()
            self.lineno, self.last = item
            return item
        try:
            raw = next(self._it)
        except StopIteration:
            return None
        if isinstance(raw, bytes):
            raw = raw.decode("latin-1")
        self.lineno += 1
        self.last = raw.rstrip("\r\n")
        return self.lineno, self.last

    def push(self, item: tuple[int, str]) -> None:
        self._back.append(item)


class _Parser:
    def __init__(self, source: _Source, name: str) -> None:
        self.src = source
        self.file = name
        self.se = 0
        self.subcase = 1
        self.block = "(between blocks)"
        self.flavour = "unknown"
        self.product = ""
        self.version = ""
        self.stamp = ""
        self.seen: list[str] = []
        self.read: list[str] = []
        self.eig_frags: list[dict] = []
        self.vec_frags: list[dict] = []
        self.gpwg: list[GridPointWeight] = []
        self.meff_frags: list[dict] = []
        self.cplx_frags: list[dict] = []
        self.echo: list[str] = []
        self.echo_done = False
        self.last_eigenvalue = float("nan")

    # ---- helpers
    def error(self, msg: str, line: int | None = None) -> NastranParseError:
        return NastranParseError(msg, file=self.file, line=self.src.lineno if line is None else line,
                                 block=self.block)

    def mark(self, name: str, parsed: bool) -> None:
        if name not in self.seen:
            self.seen.append(name)
        if parsed and name not in self.read:
            self.read.append(name)

    def page_header(self, text: str) -> bool:
        return text[:1] == "1" and _PAGE.search(text) is not None

    def consume_header(self, text: str) -> None:
        """Read the two lines after a page header and update the subcase/superelement context."""
        m = _STAMP.search(text)
        if m:
            self.stamp = m.group(2).replace(" ", "")
            prod = m.group(1).upper()
            if not self.product:
                self.product = m.group(1)
            if self.flavour == "unknown":
                self.flavour = "NX" if ("NX" in prod or "SIMCENTER" in prod) else ("MSC" if "MSC" in prod else "unknown")
        # a superelement's pages all say "SUPERELEMENT n"; a page without it is the residual (0)
        self.se = 0
        for _ in range(2):
            item = self.src.next()
            if item is None:
                return
            _n, t = item
            if self.page_header(t):
                self.src.push(item)
                return
            ms = _SE.search(t)
            if ms:
                self.se = int(ms.group(1))
            mc = _SUBCASE.search(t)
            if mc:
                self.subcase = int(mc.group(1))

    def next_content(self) -> tuple[int, str] | None:
        """Next line that is neither blank nor a bare carriage-control character."""
        while True:
            item = self.src.next()
            if item is None or item[1].strip() not in ("", "0"):
                return item

    # ---- main loop
    def run(self) -> None:
        src = self.src
        while True:
            item = src.next()
            if item is None:
                return
            lineno, text = item
            if text[:1] == "1" and self.page_header(text):
                self.consume_header(text)
                continue
            if "* *" in text:
                self.banner(text)
            if "CYCLES" in text and "EIGENVECTOR" in text.replace(" ", "") and "REAL" in text.replace(" ", ""):
                self.block = "REAL EIGENVECTOR"
                self.mark("REAL EIGENVECTOR", True)
                self.eigenvector(lineno, text)
                self.block = "(between blocks)"
                continue
            if "EIGENVALUE =" in text and "COMPLEX" not in text:
                try:
                    self.last_eigenvalue = _float(text.split("=", 1)[1].split()[0])
                except (ValueError, IndexError):
                    self.last_eigenvalue = float("nan")
                continue
            key = _squeeze(text)
            name = _TITLES.get(key)
            if name is None and "COMPLEXEIGENVECTORNO." in key:
                self.mark("COMPLEX EIGENVECTOR", False)
                continue
            if name is None:
                m = _SPACED.match(text)
                if m and len(key) >= 6:
                    self.mark(_spaced_name(m.group(1)), False)
                continue
            self.block = name
            if name == "REAL EIGENVALUES":
                self.mark(name, True)
                self.eigenvalues(lineno)
            elif name in ("GRID POINT WEIGHT GENERATOR", "WEIGHT CHECK"):
                self.mark(name, True)
                self.weight(lineno, name)
            elif name == "COMPLEX EIGENVALUE SUMMARY":
                self.mark(name, True)
                self.complex_summary(lineno)
            elif name in ("MODAL PARTICIPATION FACTORS", "MODAL EFFECTIVE MASS",
                          "MODAL EFFECTIVE MASS FRACTION"):
                self.mark(name, True)
                self.modal_table(lineno, name)
            elif name == "MODAL EFFECTIVE MASS SUMMARY":
                self.mark(name, False)
            elif name == "SORTED BULK DATA ECHO":
                self.mark(name, True)
                self.bulk_echo()
            self.block = "(between blocks)"

    def banner(self, text: str) -> None:
        m = _BANNER_SIMCENTER.search(text)
        if m:
            self.product, self.version, self.flavour = "Simcenter Nastran", m.group(1), "NX"
            return
        m = _BANNER_PRODUCT.search(text)
        if m:
            p = m.group(1).replace(" ", "").replace(".", ".")
            if p.upper().startswith("MSC"):
                self.product, self.flavour = "MSC Nastran", "MSC"
            elif p.upper().startswith("NX"):
                self.product, self.flavour = "NX Nastran", "NX"
            return
        if not self.version:
            m = _BANNER_VERSION.search(text) or _BANNER_VERSION_NX.search(text)
            if m:
                self.version = m.group(1)

    # ---- tables
    def _rows(self, ntok: int, parse_row, title_line: int):
        """Read rows until a non-row line; returns list of parsed rows.

        A line whose first token is an integer must be a complete row, else it is an error
        (a cut or damaged row). The terminating line is pushed back.
        """
        rows = []
        while True:
            item = self.src.next()
            if item is None:
                return rows
            lineno, text = item
            toks = text.split()
            if not toks or toks == ["0"]:
                if rows:
                    return rows
                continue
            if text[:1] == "1":  # page eject: a page header or the end-of-job line, never a row
                self.src.push(item)
                return rows
            if not toks[0].lstrip("-").isdigit():
                self.src.push(item)
                return rows
            try:
                row = parse_row(toks)
            except (ValueError, IndexError):
                raise self.error(f"malformed table row: {text.strip()[:80]!r}", lineno) from None
            if row is None:
                raise self.error(f"table row with {len(toks)} fields, expected {ntok}: {text.strip()[:80]!r}", lineno)
            rows.append(row)

    def _skip_to(self, words: tuple[str, ...], limit: int = 8) -> None:
        """Skip lines up to and including the one containing every word (column headers)."""
        for _ in range(limit):
            item = self.next_content()
            if item is None:
                raise self.error(f"file ends before the column header {' '.join(words)!r}")
            up = item[1].upper()
            if all(w in up for w in words):
                return
            if self.page_header(item[1]):
                raise self.error(f"page break before the column header {' '.join(words)!r}", item[0])
        raise self.error(f"column header {' '.join(words)!r} not found")

    def eigenvalues(self, title_line: int) -> None:
        aug = ""
        item = self.next_content()
        if item is None:
            raise self.error("file ends after the title")
        up = item[1].upper()
        if "AUGMENTATION" in up:
            aug = "before" if "BEFORE" in up else ("after" if "AFTER" in up else "")
        else:
            self.src.push(item)
        self._skip_to(("MODE", "EXTRACTION"))
        self._skip_to(("NO.",))

        def row(t):
            if len(t) != 7:
                return None
            return (int(t[0]), int(t[1]), _float(t[2]), _float(t[3]), _float(t[4]), _float(t[5]), _float(t[6]))

        rows = self._rows(7, row, title_line)
        self.eig_frags.append({"key": (self.se, self.subcase, aug), "rows": rows, "line": title_line})

    def eigenvector(self, lineno: int, text: str) -> None:
        try:
            cycles = _float(text.split("=", 1)[1].split()[0])
            mode = int(text.split()[-1])
        except (ValueError, IndexError):
            raise self.error(f"eigenvector title not understood: {text.strip()[:80]!r}", lineno) from None
        self._skip_to(("POINT", "TYPE"))
        key = (self.se, self.subcase, mode)
        src = self.src
        complete = False
        if self.vec_frags and self.vec_frags[-1]["key"] == key:
            # the next page of the same vector: extend its buffers
            frag = self.vec_frags[-1]
            frag["eof"] = True
        else:
            frag = {"key": key, "cycles": cycles, "eigenvalue": self.last_eigenvalue,
                    "gids": array("q"), "gvals": array("d"), "sids": array("q"), "svals": array("d"),
                    "line": lineno, "eof": True}
            # stored first, so that what was read is kept when a row below is malformed
            self.vec_frags.append(frag)
        gids, gvals, sids, svals = frag["gids"], frag["gvals"], frag["sids"], frag["svals"]
        self.last_eigenvalue = float("nan")
        while True:
            item = src.next()
            if item is None:
                break
            ln, t = item
            toks = t.split()
            if not toks or toks == ["0"]:
                if len(gids) or len(sids):
                    complete = True
                    break
                continue
            if t[:1] == "1":  # page eject: a page header or the end-of-job line, never a row
                src.push(item)
                complete = True
                break
            if len(toks) == 8 and toks[1] == "G":
                try:
                    row = (_float(toks[2]), _float(toks[3]), _float(toks[4]),
                           _float(toks[5]), _float(toks[6]), _float(toks[7]))
                    gid = int(toks[0])
                    gids.append(gid)
                    gvals.extend(row)
                except (ValueError, OverflowError):
                    raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln) from None
                continue
            if not toks[0].isdigit():
                src.push(item)
                complete = True
                break
            if len(toks) >= 3 and toks[1] in ("S", "E", "H") and len(toks) <= 8:
                try:
                    first = int(toks[0])
                    vals = [_float(x) for x in toks[2:]]
                except ValueError:
                    raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln) from None
                try:
                    for k, v in enumerate(vals):
                        sids.append(first + k)
                        svals.append(v)
                except OverflowError:
                    raise self.error(f"point id out of range: {t.strip()[:80]!r}", ln) from None
                continue
            raise self.error(f"malformed eigenvector row: {t.strip()[:80]!r}", ln)
        frag["eof"] = not complete

    def _matrix_rows(self, n_rows: int, n_cols: int, what: str) -> np.ndarray:
        out = np.zeros((n_rows, n_cols))
        for r in range(n_rows):
            item = self.next_content()
            if item is None:
                raise self.error(f"file ends inside the {what} matrix")
            ln, t = item
            toks = t.replace("*", " ").split()
            try:
                vals = [_float(x) for x in toks]
            except ValueError:
                raise self.error(f"malformed {what} matrix row: {t.strip()[:80]!r}", ln) from None
            if n_cols == 1 and len(vals) == 1:
                out[r, 0] = vals[0]
            elif len(vals) != n_cols:
                raise self.error(f"{what} matrix row has {len(vals)} values, expected {n_cols}", ln)
            else:
                out[r] = vals
        return out

    def _expect(self, words: tuple[str, ...], what: str) -> tuple[int, str]:
        item = self.next_content()
        if item is None:
            raise self.error(f"file ends before {what}")
        if not all(w in item[1].upper() for w in words):
            raise self.error(f"expected {what}, found {item[1].strip()[:60]!r}", item[0])
        return item

    def weight(self, title_line: int, kind: str) -> None:
        ref = None
        for _ in range(4):
            item = self.next_content()
            if item is None:
                raise self.error("file ends before REFERENCE POINT")
            if "REFERENCE POINT" in item[1].upper():
                try:
                    ref = int(item[1].split("=", 1)[1].split()[0])
                except (ValueError, IndexError):
                    raise self.error(f"reference point not understood: {item[1].strip()[:60]!r}", item[0]) from None
                break
        if ref is None:
            raise self.error("REFERENCE POINT line not found")
        self._expect(("M O",), "the M O title")
        M0 = self._matrix_rows(6, 6, "M O")
        self._expect(("S",), "the S title")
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
            try:
                vals = [_float(x) for x in toks[1:5]]
            except ValueError:
                raise self.error(f"malformed mass/C.G. row {item[1].strip()[:60]!r}", item[0]) from None
            if len(toks) != 5 or toks[0] not in ("X", "Y", "Z"):
                raise self.error(f"malformed mass/C.G. row {item[1].strip()[:60]!r}", item[0])
            dmass[r] = vals[0]
            dcg[r] = vals[1:4]
        self._expect(("I(S)",), "I(S)")
        I_S = self._matrix_rows(3, 3, "I(S)")
        self._expect(("I(Q)",), "I(Q)")
        I_Q = self._matrix_rows(3, 1, "I(Q)").reshape(3)
        self._expect(("Q",), "Q")
        Q = self._matrix_rows(3, 3, "Q")
        self.gpwg.append(GridPointWeight(kind, ref, M0, S, dmass, dcg, I_S, I_Q, Q,
                                         self.se, self.subcase, title_line))

    def complex_summary(self, title_line: int) -> None:
        self._skip_to(("NO.", "ORDER"))

        def row(t):
            if len(t) != 6:
                return None
            return (int(t[0]), int(t[1]), _float(t[2]), _float(t[3]), _float(t[4]), _float(t[5]))

        rows = self._rows(6, row, title_line)
        self.cplx_frags.append({"key": (self.se, self.subcase), "rows": rows, "line": title_line})

    def modal_table(self, title_line: int, name: str) -> None:
        self._skip_to(("MODE", "T1", "R3"))
        item = self.next_content()
        if item is not None and item[1].split()[:1] != ["NO."]:
            self.src.push(item)

        def row(t):
            if len(t) != 8:
                return None
            return (int(t[0]),) + tuple(_float(x) for x in t[1:])

        rows = self._rows(8, row, title_line)
        self.meff_frags.append({"key": (self.se, self.subcase, name), "rows": rows, "line": title_line})

    def bulk_echo(self) -> None:
        if self.echo_done:
            return
        while True:
            item = self.src.next()
            if item is None:
                return
            _ln, t = item
            if self.page_header(t):
                self.consume_header(t)
                continue
            m = _ECHO_ROW.match(t)
            if m:
                card = t[m.end():]
                # the echo prints the card from a fixed column: 8 characters after "n-"
                dash = t.index("-", m.start())
                card = t[dash + 1 + 8:] if len(t) > dash + 9 else card.strip()
                if card.strip().upper().startswith("ENDDATA"):
                    self.echo_done = True
                    return
                self.echo.append(card.rstrip())
                continue
            up = t.upper()
            if "BULK" in up.replace(" ", "") and "ECHO" in up.replace(" ", ""):
                continue
            if t.strip() in ("", "0") or "CARD" in up or "COUNT" in up or "ENTRY" in up:
                continue
            self.src.push(item)
            return

    # ---- assembly of fragments into results
    def result(self, complete: bool, error: Exception | None) -> F06Result:
        return F06Result(
            path=self.file, flavour=self.flavour, product=self.product or "unknown",
            version=self.version or (f"stamp {self.stamp}" if self.stamp else "unknown"),
            eigenvalues=tuple(self._eig_tables()), eigenvectors=tuple(self._vectors()),
            gpwg=tuple(self.gpwg), meffmass=tuple(self._meff()),
            complex_eigenvalues=tuple(self._complex()), bulk_echo=tuple(self.echo),
            blocks_seen=tuple(self.seen), blocks_read=tuple(self.read),
            n_lines=self.src.lineno, complete=complete, error=error)

    @staticmethod
    def _merge(frags: list[dict], first_of) -> list[dict]:
        """Join consecutive fragments of one key whose numbering continues (page breaks)."""
        merged: list[dict] = []
        for f in frags:
            if not f["rows"]:
                continue
            if merged and merged[-1]["key"] == f["key"] and first_of(f["rows"][0]) == first_of(merged[-1]["rows"][-1]) + 1:
                merged[-1]["rows"].extend(f["rows"])
            else:
                merged.append({"key": f["key"], "rows": list(f["rows"]), "line": f["line"]})
        return merged

    def _eig_tables(self):
        for f in self._merge(self.eig_frags, lambda r: r[0]):
            a = np.array(f["rows"], dtype=float).reshape(-1, 7)
            se, sc, aug = f["key"]
            yield EigenvalueTable(se, sc, aug, a[:, 0].astype(int), a[:, 1].astype(int), a[:, 2].copy(),
                                  a[:, 3].copy(), a[:, 4].copy(), a[:, 5].copy(), a[:, 6].copy(), f["line"])

    def _complex(self):
        for f in self._merge(self.cplx_frags, lambda r: r[0]):
            a = np.array(f["rows"], dtype=float).reshape(-1, 6)
            se, sc = f["key"]
            yield ComplexEigenvalues(se, sc, a[:, 0].astype(int), a[:, 1].astype(int), a[:, 2].copy(),
                                     a[:, 3].copy(), a[:, 4].copy(), a[:, 5].copy(), f["line"])

    def _meff(self):
        tables: dict[tuple[int, int], dict[str, ModalTable]] = {}
        for f in self._merge(self.meff_frags, lambda r: r[0]):
            se, sc, name = f["key"]
            a = np.array(f["rows"], dtype=float).reshape(-1, 8)
            tables.setdefault((se, sc), {})[name] = ModalTable(
                name, a[:, 0].astype(int), a[:, 1].copy(), a[:, 2:].copy(), f["line"])
        for (se, sc), t in tables.items():
            yield MeffMass(se, sc, t.get("MODAL PARTICIPATION FACTORS"), t.get("MODAL EFFECTIVE MASS"),
                           t.get("MODAL EFFECTIVE MASS FRACTION"))

    def _vectors(self):
        # join the pages of one vector, then group vectors by (superelement, subcase)
        per_vec = self.vec_frags  # pages of one vector were joined while reading
        groups: dict[tuple[int, int], list[dict]] = {}
        for v in per_vec:
            se, sc, _mode = v["key"]
            groups.setdefault((se, sc), []).append(v)
        for (se, sc), vecs in groups.items():
            gids = np.frombuffer(vecs[0]["gids"], dtype=np.int64) if len(vecs[0]["gids"]) else np.zeros(0, int)
            uniq, first = np.unique(gids, return_index=True)
            order_ids = gids[np.sort(first)]
            sids0 = np.frombuffer(vecs[0]["sids"], dtype=np.int64) if len(vecs[0]["sids"]) else np.zeros(0, int)
            _u, sfirst = np.unique(sids0, return_index=True)
            order_sids = sids0[np.sort(sfirst)]
            n, s, N = order_ids.size, order_sids.size, len(vecs)
            values = np.full((N, n, 6), np.nan)
            svalues = np.full((N, s), np.nan)
            pos = {int(g): k for k, g in enumerate(order_ids)}
            spos = {int(g): k for k, g in enumerate(order_sids)}
            for i, v in enumerate(vecs):
                g = np.frombuffer(v["gids"], dtype=np.int64) if len(v["gids"]) else np.zeros(0, np.int64)
                vals = np.frombuffer(v["gvals"], dtype=np.float64).reshape(-1, 6) if len(v["gvals"]) else np.zeros((0, 6))
                if g.size and np.array_equal(g, order_ids):
                    values[i] = vals
                else:
                    for k in range(g.size):
                        j = pos.get(int(g[k]))
                        if j is not None and np.isnan(values[i, j, 0]):
                            values[i, j] = vals[k]
                sg = np.frombuffer(v["sids"], dtype=np.int64) if len(v["sids"]) else np.zeros(0, np.int64)
                sv = np.frombuffer(v["svals"], dtype=np.float64) if len(v["svals"]) else np.zeros(0)
                for k in range(sg.size):
                    j = spos.get(int(sg[k]))
                    if j is not None:
                        svalues[i, j] = sv[k]
                del g, vals, sg, sv
                if i > 0:  # the first vector's buffers give the grid order; free the others once copied
                    v["gids"], v["gvals"], v["sids"], v["svals"] = array("q"), array("d"), array("q"), array("d")
            yield Eigenvectors(
                se, sc, np.array([v["key"][2] for v in vecs], dtype=int),
                np.array([v["eigenvalue"] for v in vecs], dtype=float),
                np.array([v["cycles"] for v in vecs], dtype=float),
                order_ids.astype(int), values, order_sids.astype(int), svalues, vecs[0]["line"])

    def check_end(self) -> None:
        """At end of file: a vector cut short by the end of the file is an error."""
        if not self.vec_frags:
            return
        last = self.vec_frags[-1]
        if not last["eof"]:
            return
        key = last["key"][:2]
        same = [f for f in self.vec_frags[:-1] if f["key"][:2] == key and f["key"] != last["key"]]
        mine = sum(len(f["gids"]) + len(f["sids"]) for f in self.vec_frags if f["key"] == last["key"])
        if same:
            ref = {}
            for f in same:
                ref[f["key"]] = ref.get(f["key"], 0) + len(f["gids"]) + len(f["sids"])
            if mine < max(ref.values()):
                self.block = "REAL EIGENVECTOR"
                raise self.error(f"file ends inside eigenvector {last['key'][2]} "
                                 f"({mine} points of {max(ref.values())})")


def _parse(fh, name: str, partial: bool) -> F06Result:
    parser = _Parser(_Source(fh), name)
    try:
        parser.run()
        parser.check_end()
    except NastranParseError as exc:
        result = parser.result(False, exc)
        if partial:
            return result
        exc.partial = result
        raise
    except (ValueError, IndexError, KeyError, OverflowError, TypeError) as exc:
        # defensive: any other failure on damaged text is reported as a parse error
        err = parser.error(f"unreadable text ({type(exc).__name__}: {exc})")
        result = parser.result(False, err)
        if partial:
            return result
        err.partial = result
        raise err from None
    return parser.result(True, None)


def read_f06(path, *, partial: bool = False) -> F06Result:
    """Read an f06 file.

    Parameters
    ----------
    path : the f06 file (MSC or NX/Simcenter; ``.out`` files of the same layout too).
    partial : when True, a parse error does not raise: the result read up to the error
        is returned with ``complete=False`` and ``error`` set.

    Returns
    -------
    F06Result

    Raises
    ------
    NastranParseError
        The file is missing, truncated inside a table, or a table row is malformed;
        names the file, the line and the block (``exc.partial`` holds what was read).
    """
    path = Path(path)
    try:
        fh = open(path, "rb")
    except OSError as exc:
        raise NastranParseError(f"cannot open: {exc.strerror}", file=str(path), line=0, block="file") from None
    with fh:
        return _parse(fh, str(path), partial)


def parse_f06_text(text: str, name: str = "<text>", *, partial: bool = False) -> F06Result:
    """Parse f06 content held in a string (same rules as :func:`read_f06`)."""
    # split on LF only, as a file is read (CR is stripped with the line ending)
    return _parse(iter(text.split("\n")), name, partial)
