"""Buffered line source over an f06 file: lines as (number, text), runs of row lines as bytes."""

from __future__ import annotations

import re

from ._text import _CTRL_B

_CHUNK = 1 << 20
#: a line end followed by a line that is not a row (a space or more, then a digit)
_NL_NOT_ROW = re.compile(rb"\n(?![ ]+[0-9])")
_ROW_START = re.compile(rb"[ ]+[0-9]")
#: a page header and the title lines of an eigenvector continued on that page
_VPAGE = re.compile(rb"1[^\n]*PAGE +\d+ *\r?\n([^\n]*)\n(0[^\n]*|[ \r]*)\n"
                    rb" *EIGENVALUE = *(\S+) *\r?\n"
                    rb" *CYCLES = *(\S+) +R E A L   E I G E N V E C T O R   N O \. +(\d+) *\r?\n"
                    rb"[ 0]*\r?\n *POINT ID\. +TYPE +T1 +T2 +T3 +R1 +R2 +R3 *\r?\n")
_SE_B = re.compile(rb"SUPERELEMENT\s+(\d+)\s*$")
_SUBCASE_B = re.compile(rb"SUBCASE\s+(\d+)\s*$")


class _Source:
    """Buffered line source over a binary stream, with push-back; items are (line number, text).

    Text lines are decoded as Latin-1 with the line ending removed. :meth:`take_rows` hands
    over a run of row lines as raw bytes, found by one regular-expression search per buffer.
    """

    def __init__(self, fh) -> None:
        self._fh = fh
        self._buf = b""
        self._pos = 0
        self._eof = False
        self._back: list[tuple[int, str]] = []
        self.lineno = 0

    def _fill(self) -> bool:
        """Read the next chunk (keeping the unread part); False at the end of the stream."""
        if self._eof:
            return False
        chunk = self._fh.read(_CHUNK)
        if not chunk:
            self._eof = True
            return False
        self._buf = self._buf[self._pos:] + chunk
        self._pos = 0
        return True

    def _raw(self) -> bytes | None:
        """The next raw line without its LF (None at the end)."""
        while True:
            i = self._buf.find(b"\n", self._pos)
            if i >= 0:
                line = self._buf[self._pos:i]
                self._pos = i + 1
                return line
            if not self._fill():
                if self._pos >= len(self._buf):
                    return None
                line = self._buf[self._pos:]
                self._pos = len(self._buf)
                return line

    def next(self) -> tuple[int, str] | None:
        if self._back:
            item = self._back.pop()
            self.lineno = item[0]
            return item
        raw = self._raw()
        if raw is None:
            return None
        self.lineno += 1
        return self.lineno, raw.decode("latin-1").rstrip("\r")

    def push(self, item: tuple[int, str]) -> None:
        self._back.append(item)

    def vector_page(self, mode: int, se: int, subcase: int, cycles: float, eigenvalue: float) -> bool:
        """Skip the next page header and title lines if they continue eigenvector ``mode`` of the
        same superelement and subcase on a new page (one regular-expression match on the buffer);
        False (nothing consumed) when they do not, or look otherwise."""
        if self._back:
            return False
        if len(self._buf) - self._pos < 4096 and not self._eof:
            self._fill()
        buf, pos = self._buf, self._pos
        m = _VPAGE.match(buf, pos)
        if m is None or _CTRL_B.search(buf, pos, m.end()):
            return False
        ms = _SE_B.search(m.group(1))
        mc = _SUBCASE_B.search(m.group(2))
        if mc is None and b"SUBCASE" in m.group(2):
            return False        # a label the fixed pattern does not take: the line-by-line path decides
        try:
            ok = ((int(ms.group(1)) if ms else 0) == se and (int(mc.group(1)) if mc else subcase) == subcase
                  and int(m.group(5)) == mode and float(m.group(4)) == cycles
                  and (eigenvalue != eigenvalue or float(m.group(3)) == eigenvalue))
        except ValueError:
            return False
        if not ok:
            return False
        self._pos = m.end()
        self.lineno += 7
        return True

    def take_rows(self, out: list, peek: bool = False):
        """Append raw lines that can be table rows (spaces, then a digit) to ``out``; return the
        first other line (None at the end of the file). With ``peek``, that line is left unread
        and ``True`` returned instead."""
        while self._back:
            item = self._back.pop()
            self.lineno = item[0]
            t = item[1]
            if t[:1] == " " and t.lstrip()[:1].isdigit():
                out.append(t.encode("latin-1"))
            else:
                if peek:
                    self._back.append(item)
                    return True
                return item
        while True:
            while self._buf.find(b"\n", self._pos) < 0 and self._fill():
                pass                                 # a whole line at the position (or the end)
            buf, pos = self._buf, self._pos
            if pos >= len(buf):
                return None
            if not _ROW_START.match(buf, pos):
                return True if peek else self.next()
            m = _NL_NOT_ROW.search(buf, pos)
            if m is not None and (self._eof or buf.find(b"\n", m.start() + 1) >= 0):
                # the rows end at a whole line that is not a row
                lines = buf[pos:m.start()].split(b"\n")
                out.extend(lines)
                self.lineno += len(lines)
                self._pos = m.start() + 1
                return True if peek else self.next()
            # rows up to the end of the buffer (the line after may be cut): take the whole lines
            last = m.start() if m is not None else buf.rfind(b"\n")
            if last >= pos:
                lines = buf[pos:last].split(b"\n")
                out.extend(lines)
                self.lineno += len(lines)
                self._pos = last + 1
            if not self._fill():
                if self._pos >= len(self._buf):
                    return None
                if not _ROW_START.match(self._buf, self._pos):   # a last line without LF, not a row
                    return True if peek else self.next()
                line = self._buf[self._pos:]                      # a last row without LF
                self._pos = len(self._buf)
                self.lineno += 1
                out.append(line)
                return None

