"""The case-control echo and the bulk data echoes."""

from __future__ import annotations

from ._text import (_CC_ROW, _ECHO_ROW, _blank, _is_page_header, _squeeze)


class EchoBlocks:
    """Readers of the echoes (mixed into the parser)."""

    TITLE_HANDLERS = {
        "SORTED BULK DATA ECHO": lambda p, line: p.bulk_echo(line),
        "CASE CONTROL ECHO": lambda p, line: p.case_control_echo(line),
    }

    # ---- echoes
    def bulk_echo(self, title_line: int) -> None:
        """The sorted bulk echo: numbered cards 1, 2, ... up to ENDDATA (and TOTAL COUNT), over
        pages; any other line inside it is damage, the file ending before ENDDATA a cut."""
        if self.echo_done:
            return
        while True:
            item = self.line()
            if item is None:
                raise self.error("file ends inside the sorted bulk data echo (no ENDDATA)")
            ln, t = item
            if _is_page_header(t):
                self.consume_header(t)
                continue
            m = _ECHO_ROW.match(t)
            if m:
                n = int(m.group(1))
                if n != self.echo_next:
                    raise self.error(f"bulk echo card {n} where card {self.echo_next} is expected: a card is "
                                     f"missing or repeated", ln)
                self.echo_next += 1
                dash = t.index("-", m.start())
                card = t[dash + 1 + 8:] if len(t) > dash + 9 else t[m.end():].strip()
                if card.strip().upper().startswith("ENDDATA"):
                    self.echo_done = True
                    self._total_count()
                    return
                self.echo.append(card.rstrip())
                continue
            s = t.strip().upper()
            if s == "ENDDATA":
                self.echo_done = True
                self._total_count()
                return
            if _blank(t) or s in ("ENTRY", "CARD") or s.startswith("COUNT") or \
                    _squeeze(t) == "SORTEDBULKDATAECHO":
                continue
            raise self.error(f"damaged line inside the sorted bulk data echo: {t.strip()[:70]!r}", ln)

    def _total_count(self) -> None:
        nxt = self.next_content()
        if nxt is not None and "TOTAL COUNT" in nxt[1].upper():
            try:
                total = int(nxt[1].split("=", 1)[1].split()[0])
            except (ValueError, IndexError):
                raise self.error(f"TOTAL COUNT not understood: {nxt[1].strip()[:60]!r}", nxt[0]) from None
            if total not in (self.echo_next - 1, self.echo_next):
                raise self.error(f"TOTAL COUNT = {total} but {self.echo_next - 1} cards were echoed", nxt[0])
        else:
            self.push(nxt)

    def case_control_echo(self, title_line: int) -> None:
        """The case-control echo: numbered command lines up to BEGIN BULK, over pages."""
        while True:
            item = self.line()
            if item is None:
                raise self.error("file ends inside the case control echo (no BEGIN BULK)")
            ln, t = item
            if _is_page_header(t):
                self.consume_header(t)
                nxt = self.next_content()
                if nxt is not None and _squeeze(nxt[1]) in ("CASECONTROLECHO", "CASECONTROLDECKECHO"):
                    continue
                self.push(nxt)
                return
            s = t.strip().upper()
            if _blank(t) or s in ("COMMAND", "COUNT", "CARD"):
                continue
            m = _CC_ROW.match(t)
            if m and int(m.group(1)) == self.cc_next:
                self.cc_next += 1
                text = (m.group(2) or "").rstrip()
                self.case_control.append(text)
                if text.upper().replace(" ", "").startswith("BEGINBULK"):
                    return
                continue
            if m:
                raise self.error(f"case control echo line {m.group(1)} where line {self.cc_next} is expected", ln)
            raise self.error(f"damaged line inside the case control echo: {t.strip()[:70]!r}", ln)

