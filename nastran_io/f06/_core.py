"""The reader's core: page headers, tables across pages, the title -> handler dispatch."""

from __future__ import annotations

import difflib
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..errors import NastranParseError
from ..results import F06Result
if TYPE_CHECKING:
    from ..results import GridPointWeight
    from ._source import _Source
    from .eigenvectors import _VectorGroup
from ._text import (_ECHO_CARD, _letter_spaced, _SUBCASE_AT_COLUMN, _SUPER_SUFFIX, _SUPER_SUFFIX_TEXT, _BANNER_PRODUCT, _BANNER_SIMCENTER, _BANNER_VERSION, _BANNER_VERSION_NX, _BORDER, _CTRL, _END_OF_JOB, _NUMBER_START, _PLAIN_HEADING, _ROOTS, _SE, _SPACED, _STAMP, _SUBCASE, _TITLES, _blank, _float, _heading, _is_int, _is_page_header, _near_title, _spaced_name, _squeeze)

class ParserCore:
    """State of one read, the page and table machinery and the dispatch of titles to handlers.

    ``HANDLERS`` maps a block's name (the values of ``_TITLES``) to ``handler(parser, title_line)``;
    each block family's module contributes its own (``TITLE_HANDLERS``), joined by the parser class.
    """

    HANDLERS: dict[str, Callable] = {}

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
        self.skipped: dict[str, int] = {}
        self.eig_tables: list[dict] = []
        self.groups: dict[tuple[int, int], _VectorGroup] = {}
        self.group_order: list[tuple[int, int]] = []
        self.last_group: _VectorGroup | None = None
        self.gpwg: list[GridPointWeight] = []
        self.meff: list[dict] = []
        self.cplx: list[dict] = []
        self.echoes: dict[int, list[str]] = {}      # sorted bulk echo lines per superelement (SUPER = n)
        self.echo_done: set[int] = set()
        self.echo_lines: dict[int, int] = {}
        self.title_se: int | None = None            # the SUPER = n of the title being read
        self.in_skipped: str | None = None          # a block not read, open until the next page or block
        self.case_control: list[str] = []
        self.cc_next = 1
        self.last_eigenvalue = (float("nan"), 0)
        self.pending_roots: tuple[int, int] | None = None
        self.n_pages = 0
        self.after_eigenvalue = False
        self.banner_seen = False
        self.end_of_job = False

    # ---- helpers
    def error(self, msg: str, line: int | None = None, block: str | None = None) -> NastranParseError:
        return NastranParseError(msg, file=self.file, line=self.src.lineno if line is None else line,
                                 block=self.block if block is None else block)

    def line(self) -> tuple[int, str] | None:
        item = self.src.next()
        if item is not None:
            m = _CTRL.search(item[1])
            if m:
                raise self.error(f"control byte 0x{ord(m.group()):02X} at column {m.start() + 1}: "
                                 "the file is damaged here", item[0])
        return item

    def push(self, item) -> None:
        if item is not None:
            self.src.push(item)

    def mark(self, name: str, parsed: bool, line: int) -> None:
        if name not in self.seen:
            self.seen.append(name)
        if parsed:
            if name not in self.read:
                self.read.append(name)
        else:
            self.in_skipped = name
            if name not in self.skipped:
                self.skipped[name] = line

    def header_line_skipped(self, item: tuple[int, str]) -> None:
        """A text line inside a known table's header that the reader has no use for (a subtitle a
        version adds): listed in ``blocks_skipped`` with its words and line, never refused."""
        name = " ".join(item[1][1:].split())[:70]
        if name not in self.skipped:
            self.skipped[name] = item[0]

    def consume_header(self, text: str, row_test=None) -> None:
        """Take the page header's two context lines; update subcase / superelement.

        A context line that is a page header, a known title or (inside a table) a row of
        the table is not taken: a repeated page-header line is thus harmless.
        """
        self.n_pages += 1
        self.in_skipped = None
        m = _STAMP.search(text) if not self.stamp or self.flavour == "unknown" else None
        if m:
            self.stamp = m.group(2).replace(" ", "")
            prod = m.group(1).upper()
            if not self.product:
                self.product = m.group(1)
            if self.flavour == "unknown":
                self.flavour = "NX" if ("NX" in prod or "SIMCENTER" in prod) else ("MSC" if "MSC" in prod else "unknown")
        self.se = 0
        for k in range(2):
            item = self.line()
            if item is None:
                return
            t = item[1]
            if (_is_page_header(t) or _squeeze(t) in _TITLES or "E I G E N V E C T O R" in t or _heading(t)
                    or "EIGENVALUE =" in t or (row_test is not None and row_test(t))
                    or (k == 1 and not (t[:1] == "0" or not t.strip() or "SUBCASE" in t))):
                self.src.push(item)
                return
            ms = _SE.search(t)
            if ms:
                self.se = int(ms.group(1))
            mc = _SUBCASE.search(t)
            if mc is None and "SUBCASE" in t:
                mc = _SUBCASE_AT_COLUMN.match(t)
                if mc is not None and mc.start(1) < 90:
                    mc = None
            if mc:
                self.subcase = int(mc.group(1))

    def next_content(self) -> tuple[int, str] | None:
        """Next line that is neither blank nor a bare carriage-control character."""
        while True:
            item = self.line()
            if item is None or not _blank(item[1]):
                return item

    def content_across_pages(self, row_test=None) -> tuple[int, str] | None:
        """Next content line, page headers (with their context lines) consumed."""
        while True:
            item = self.next_content()
            if item is None or not _is_page_header(item[1]):
                return item
            self.consume_header(item[1], row_test)

    # ---- main loop
    def run(self) -> None:
        while True:
            item = self.line()
            if item is None:
                return
            lineno, text = item
            if text[:1] == "1":
                if _is_page_header(text):
                    self.consume_header(text)
                    continue
                if _END_OF_JOB.match(text):
                    self.end_of_job = True
                    continue
            stripped = text.strip()
            if not stripped or stripped == "0":
                continue
            if stripped.lstrip("0 ")[:1] in _NUMBER_START and not self.after_eigenvalue:
                if stripped[:1].isdigit() and _ECHO_CARD.match(text):
                    # a numbered bulk-echo card outside the sorted echo: its title is damaged
                    self.block = "SORTED BULK DATA ECHO"
                    raise self.error(f"a sorted bulk data echo card without the echo's title (title damaged): "
                                     f"{stripped[:60]!r}", lineno)
                continue  # a data row of a block not read (titles and headers start with a letter)
            if "* *" in text:
                self.banner(text)
            if "E I G E N V E C T O R" in text:
                key = text.replace(" ", "").upper()
                if "COMPLEXEIGENVECTOR" in key:
                    self.mark("COMPLEX EIGENVECTOR", False, lineno)
                    continue
                self.after_eigenvalue = False
                self.block = "REAL EIGENVECTOR"
                self.mark("REAL EIGENVECTOR", True, lineno)
                self.eigenvector(lineno, text)
                self.block = "(between blocks)"
                continue
            if self.after_eigenvalue:
                self.after_eigenvalue = False
                toks = text[1:].split()
                if stripped.startswith("POINT ID.") or (len(toks) >= 3 and toks[0].isdigit()
                                                       and toks[1] in ("G", "S", "E", "H")):
                    self.block = "REAL EIGENVECTOR"
                    raise self.error(f"a vector column header or row after an EIGENVALUE = line, without the "
                                     f"vector's title: {stripped[:60]!r}", lineno)
            if stripped.startswith("EIGENVALUE =") or stripped.startswith("COMPLEX EIGENVALUE ="):
                self.after_eigenvalue = True
                if stripped[0] == "E":
                    try:
                        self.last_eigenvalue = (_float(stripped.split("=", 1)[1].split()[0]), lineno)
                    except (ValueError, IndexError):
                        self.block = "REAL EIGENVECTOR"
                        raise self.error(f"EIGENVALUE line not understood: {stripped[:60]!r}", lineno) from None
                continue
            if stripped.startswith("CYCLES") and "=" in stripped[:12]:
                self.cycles_line(lineno, stripped)
                continue
            key = _squeeze(text)
            self.title_se = None
            ms = _SUPER_SUFFIX.search(key) if "SUPER" in key else None
            if ms:
                # a title printed per superelement ("...  SUPER = 5"): the title, then its superelement
                key, self.title_se = key[:ms.start()], int(ms.group(1))
                text = text[:_SUPER_SUFFIX_TEXT.search(text).start()]
            name = _TITLES.get(key)
            if name is None:
                near = _near_title(key)
                if near is not None and self._header_follows():
                    raise self.error(f"a damaged title of {near}: {stripped[:70]!r}", lineno, block=near)
                self.orphan_check(lineno, text, key)
                if "ROOTS FOUND" in text:
                    mr = _ROOTS.search(text)
                    if mr:
                        self.pending_roots = (int(mr.group(1)), lineno)
                        continue
                head = text.lstrip("0 ")
                if head[1:2] == " ":
                    m = _SPACED.match(text)
                    if m and len(key) >= 6:
                        self.mark(_spaced_name(m.group(1)), False, lineno)
                        continue
                    loose = _letter_spaced(text)
                    if loose is not None:
                        self.mark(loose, False, lineno)
                        continue
                if head[:4] in ("MAXI", "EIGE", "OLOA"):
                    m = _PLAIN_HEADING.match(text)
                    if m:
                        self.mark(" ".join(m.group(1).split()), False, lineno)
                continue
            self.block = name
            self.mark(name, True, lineno)
            self.in_skipped = None
            handler = self.HANDLERS.get(name)
            if handler is not None:
                handler(self, lineno)
            # a title without handler (MODAL EFFECTIVE MASS SUMMARY) is a heading; its parts are titles of their own
            self.block = "(between blocks)"

    def cycles_line(self, lineno: int, stripped: str) -> None:
        """A ``CYCLES = f`` line that is not a real eigenvector title: the heading of another
        modal block (kinetic energy, stresses ...), unless it is a damaged eigenvector title."""
        rest = stripped.split("=", 1)[1].split(None, 1)
        tail = rest[1].replace(" ", "").upper().rstrip("0123456789") if len(rest) > 1 else ""
        if difflib.SequenceMatcher(None, tail, "REALEIGENVECTORNO.").ratio() > 0.75 or \
                difflib.SequenceMatcher(None, stripped.split("=", 1)[0].replace(" ", ""), "CYCLES").ratio() < 1.0:
            self.block = "REAL EIGENVECTOR"
            raise self.error(f"eigenvector title not understood: {stripped[:80]!r}", lineno)
        if len(rest) > 1:
            # the modal block titled on this line (G R I D   P O I N T   K I N E T I C   E N E R G Y ...)
            self.mark(_spaced_name(" " + rest[1]), False, lineno)

    def _header_follows(self) -> bool:
        """Whether one of the next three content lines is the column header of a block read: a
        line close to a known title is a damaged title only then; another block whose title
        resembles one (a new version's table) is skipped like any block not read."""
        taken = []
        found = False
        for _ in range(3):
            item = self.line()
            if item is None:
                break
            taken.append(item)
            if _blank(item[1]):
                continue
            if _is_page_header(item[1]):
                break
            if self._header_kind(item[1], _squeeze(item[1])) is not None:
                found = True
                break
        for item in reversed(taken):
            self.src.push(item)
        return found

    @staticmethod
    def _header_kind(text: str, key: str) -> str | None:
        """The block read whose column header ``text`` is (``key``: squeezed), or None."""
        up = text.upper()
        if "MODE" in up and "EXTRACTION" in up and "RADIANS" in up:
            return "REAL EIGENVALUES"
        if key.startswith("MODEFREQUENCY") or key.startswith("MODENO.FREQUENCY"):
            return "MEFFMASS"
        if "ROOT" in up and "EXTRACTION" in up and "EIGENVALUE" in up:
            return "COMPLEX EIGENVALUE SUMMARY"
        if key in ("MO",) or key.startswith("DEGREESOFFREEDOMSET="):
            return "WEIGHT CHECK"
        if key.startswith("COUNT.1..2..3.."):
            return "SORTED BULK DATA ECHO"
        if key.startswith("POINTID.TYPET1T2T3"):
            # the eigenvector's (other blocks printing it, displacements, SPC forces, complex
            # vectors, have titles of their own: the header then belongs to a skipped block)
            return "REAL EIGENVECTOR"
        if "***" in text and _BORDER.match(text):
            return "MODAL EFFECTIVE MASS SUMMARY"
        if key == "T1T2T3R1R2R3" or key.startswith("ATREFERENCEPOINT"):
            return "TOTAL EFFECTIVE MASS FRACTION"
        if key in ("COMMAND", "CARD", "ENTRY", "COUNT"):
            return "CASE CONTROL ECHO" if key in ("COMMAND", "COUNT") else "CASE CONTROL ECHO or SORTED BULK DATA ECHO"
        return None

    def orphan_check(self, lineno: int, text: str, key: str) -> None:
        """A column header of a block read, met outside that block: its title is damaged or
        missing, or a table continues on a page the reader did not join. Never skipped, except
        inside a block not read (after its title, on the same page): there a header of the same
        words belongs to that block (``MAXIMUM  DISPLACEMENTS`` prints ``T1 T2 T3 R1 R2 R3``, the
        unsorted ``INPUT BULK DATA ECHO`` prints ``ENTRY`` / ``COUNT``)."""
        if self.in_skipped is not None:
            return
        what = self._header_kind(text, key)
        if what is not None:
            hint = "" if (self.n_pages or self.banner_seen) else \
                " -- no Nastran banner nor page header before it: is this a Nastran f06 at all?"
            raise self.error(f"a {what} column header without its title (title damaged, or a page of the "
                             f"table not joined): {text.strip()[:70]!r}{hint}", lineno, block=what)

    def banner(self, text: str) -> None:
        m = _BANNER_SIMCENTER.search(text)
        if m:
            self.product, self.version, self.flavour = "Simcenter Nastran", m.group(1), "NX"
            self.banner_seen = True
            return
        m = _BANNER_PRODUCT.search(text)
        if m:
            p = m.group(1).replace(" ", "")
            self.banner_seen = True
            if p.upper().startswith("MSC"):
                self.product, self.flavour = "MSC Nastran", "MSC"
            elif p.upper().startswith("NX"):
                self.product, self.flavour = "NX Nastran", "NX"
            return
        if not self.version:
            m = _BANNER_VERSION.search(text) or _BANNER_VERSION_NX.search(text)
            if m:
                self.version = m.group(1)
                self.banner_seen = True

    # ---- generic table rows
    def _table_rows(self, ntok: int, parse_row, cont, what: str, total: bool = False):
        """Rows of a table until it ends, across page breaks.

        ``parse_row(tokens)`` converts a row (ValueError/IndexError when malformed);
        ``cont(item)`` says whether the first content line of a new page continues the
        table (it consumes the repeated title and column header). A line whose first token
        is an integer must be a row; a line shaped like a row (``ntok`` tokens, numbers but
        one or two) is a damaged row. Returns (rows, row line numbers, total row or None).
        """
        rows: list[tuple] = []
        lines: list[int] = []
        tot = None
        ctx = (self.se, self.subcase)

        def is_row(t: str) -> bool:
            toks = t.split()
            return t[:1] == " " and bool(toks) and _is_int(toks[0])

        def damaged_like(t: str) -> bool:
            """Shaped like a row (``ntok`` tokens give or take one, numbers but two at most)."""
            toks = t.split()
            if not toks or abs(len(toks) - ntok) > 1:
                return False
            n_num = 0
            for x in toks:
                try:
                    _float(x)
                    n_num += 1
                except ValueError:
                    pass
            return n_num >= ntok - 2

        while True:
            item = self.line()
            if item is None:
                raise self.error(f"file ends inside the {what} table" + (f" (after mode {rows[-1][0]})" if rows else ""))
            ln, t = item
            if _blank(t):
                nxt = self.next_content()
                if nxt is None:
                    raise self.error(f"file ends inside the {what} table")
                self.src.push(nxt)
                if rows and not _is_page_header(nxt[1]) and not is_row(nxt[1]):
                    if total and tot is None and nxt[1].split()[:1] == ["TOTAL"]:
                        continue            # the TOTAL row, printed after a blank line
                    if damaged_like(nxt[1]):
                        raise self.error(f"damaged row: {nxt[1].strip()[:80]!r}", nxt[0])
                    break
                continue
            if _is_page_header(t):
                self.consume_header(t, row_test=is_row)
                nxt = self.next_content()
                if nxt is None:
                    raise self.error(f"file ends after a page break inside the {what} table")
                if (self.se, self.subcase) == ctx and is_row(nxt[1]):
                    self.src.push(nxt)      # a repeated page-header line: the rows go on
                    continue
                if (self.se, self.subcase) == ctx and cont(nxt):
                    continue
                self.src.push(nxt)
                break
            if t[:1] == "1" and _END_OF_JOB.match(t):
                self.src.push(item)
                break
            toks = t.split()
            if total and toks[0] == "TOTAL":
                try:
                    vals = tuple(_float(x) for x in toks[1:])
                except ValueError:
                    raise self.error(f"malformed TOTAL row: {t.strip()[:80]!r}", ln) from None
                if len(vals) != 6:
                    raise self.error(f"TOTAL row with {len(vals)} values, expected 6", ln)
                tot = (vals, ln)
                continue
            if not is_row(t):
                if damaged_like(t) or is_row(" " + t[1:]):
                    raise self.error(f"damaged row: {t.strip()[:80]!r}", ln)
                self.src.push(item)
                break
            if tot is not None:
                raise self.error(f"row after the TOTAL row: {t.strip()[:80]!r}", ln)
            if len(toks) != ntok:
                raise self.error(f"table row with {len(toks)} fields, expected {ntok}: {t.strip()[:80]!r}", ln)
            try:
                row = parse_row(toks)
            except (ValueError, IndexError, OverflowError):
                raise self.error(f"malformed table row: {t.strip()[:80]!r}", ln) from None
            rows.append(row)
            lines.append(ln)
        return rows, lines, tot

    def _contiguous(self, modes, lines, what: str, first: int = 1) -> None:
        expect = first
        for m, ln in zip(modes, lines):
            if m != expect:
                raise self.error(f"mode {m} where mode {expect} is expected: a row is missing, repeated or "
                                 f"damaged", ln)
            expect += 1


    def _matrix_rows(self, n_rows: int, n_cols: int, what: str) -> np.ndarray:
        out = np.zeros((n_rows, n_cols))
        for r in range(n_rows):
            item = self.next_content()
            if item is None:
                raise self.error(f"file ends inside the {what} matrix")
            ln, t = item
            s = t.strip()
            if not (s.startswith("*") and s.endswith("*")):
                raise self.error(f"malformed {what} matrix row (no * markers): {s[:80]!r}", ln)
            toks = s[1:-1].split()
            try:
                vals = [_float(x) for x in toks]
            except ValueError:
                raise self.error(f"malformed {what} matrix row: {s[:80]!r}", ln) from None
            if n_cols == 1 and len(vals) == 1:
                out[r, 0] = vals[0]
            elif len(vals) != n_cols:
                raise self.error(f"{what} matrix row has {len(vals)} values, expected {n_cols}", ln)
            else:
                out[r] = vals
        nxt = self.next_content()
        if nxt is not None:
            s = nxt[1].strip()
            if s.startswith("*") and s.endswith("*") and not s.startswith("***") and len(s) > 2:
                raise self.error(f"the {what} matrix has more than {n_rows} rows: a row is repeated or damaged", nxt[0])
            self.src.push(nxt)
        return out

    def _expect(self, words: tuple[str, ...], what: str, exact: str | None = None) -> tuple[int, str]:
        item = self.next_content()
        if item is None:
            raise self.error(f"file ends before {what}")
        ok = item[1].strip() == exact if exact is not None else all(w in item[1].upper() for w in words)
        if not ok:
            raise self.error(f"expected {what}, found {item[1].strip()[:60]!r}", item[0])
        return item


    # ---- assembly into results
    def result(self, complete: bool, error: Exception | None) -> F06Result:
        return F06Result(
            path=self.file, flavour=self.flavour, product=self.product or "unknown",
            version=self.version or (f"stamp {self.stamp}" if self.stamp else "unknown"),
            eigenvalues=tuple(self._eig_objects()), eigenvectors=tuple(self._vectors(complete)),
            gpwg=tuple(self.gpwg), meffmass=tuple(self._meff_objects()),
            complex_eigenvalues=tuple(self._complex()), bulk_echo=tuple(self.echoes.get(0, ())),
            bulk_echoes=tuple((se, tuple(lines)) for se, lines in self.echoes.items()),
            blocks_seen=tuple(self.seen), blocks_read=tuple(self.read),
            n_lines=self.src.lineno, complete=complete, error=error,
            blocks_skipped=tuple(self.skipped.items()), end_of_job=self.end_of_job,
            case_control=tuple(self.case_control))


    def finish(self) -> None:
        """End-of-file checks: the open vectors complete, vectors and MEFFMASS against the
        eigenvalue tables, a Nastran run at all."""
        for key in self.group_order:
            g = self.groups[key]
            self.block = "REAL EIGENVECTOR"
            for p in g.passes:
                self._close_vector(p, self.src.lineno)
            self._check_vectors_against_tables(g)
        self.block = "(between blocks)"
        for rec in self.meff:
            self._check_meff(rec)
        if not (self.n_pages or self.banner_seen or self.read or self.seen):
            raise NastranParseError("not a Nastran f06: no banner, page header or known block in the file",
                                    file=self.file, line=0, block="file")

