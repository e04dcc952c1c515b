"""The case-control echo and the bulk data echoes."""

from __future__ import annotations

from ._text import (_SUPER_SUFFIX, _CC_ROW, _ECHO_ROW, _blank, _is_page_header, _squeeze)


class EchoBlocks:
    """Readers of the echoes (mixed into the parser)."""

    TITLE_HANDLERS = {
        "SORTED BULK DATA ECHO": lambda p, line: p.bulk_echo(line),
        "CASE CONTROL ECHO": lambda p, line: p.case_control_echo(line),
    }

    # ---- echoes
    def bulk_echo(self, title_line: int) -> None:
        """A sorted bulk echo (one per superelement: ``... E C H O   SUPER = n``): numbered cards
        1, 2, ... up to ENDDATA and its TOTAL COUNT (a superelement's echo may end at TOTAL COUNT
        without ENDDATA), over pages that repeat its title; any other line inside it is damage,
        the file ending inside it a cut. A second echo of the same superelement is refused.

        Parameters
        ----------
        title_line : int
            the line number of the echo's title, named in an error.
        """
        se = 0 if self.title_se is None else self.title_se
        if se in self.echo_done or se in self.echoes:
            raise self.error(f"a second sorted bulk data echo of superelement {se} (the first at line "
                             f"{self.echo_lines.get(se, '?')})", title_line)
        cards: list[str] = []
        self.echoes[se] = cards
        self.echo_lines[se] = title_line
        nxt_card = 1
        while True:
            item = self.line()
            if item is None:
                raise self.error("file ends inside the sorted bulk data echo (no ENDDATA)")
            ln, t = item
            if _is_page_header(t):
                self.consume_header(t)
                nxt = self.next_content()
                if nxt is not None and _squeeze(nxt[1]).startswith("SORTEDBULKDATAECHO"):
                    m = _SUPER_SUFFIX.search(_squeeze(nxt[1]))
                    if (int(m.group(1)) if m else 0) != se:
                        raise self.error(f"the sorted bulk data echo of superelement {se} continues under the "
                                         f"title of another: {nxt[1].strip()[:70]!r}", nxt[0])
                    continue
                self.push(nxt)
                continue
            m = _ECHO_ROW.match(t)
            if m:
                n = int(m.group(1))
                if n != nxt_card:
                    raise self.error(f"bulk echo card {n} where card {nxt_card} is expected: a card is "
                                     f"missing or repeated", ln)
                nxt_card += 1
                dash = t.index("-", m.start())
                card = t[dash + 1 + 8:] if len(t) > dash + 9 else t[m.end():].strip()
                if card.strip().upper().startswith("ENDDATA"):
                    self._echo_end(se, nxt_card)
                    return
                cards.append(card.rstrip())
                continue
            s = t.strip().upper()
            if s == "ENDDATA":
                self._echo_end(se, nxt_card)
                return
            if "TOTAL COUNT" in s:
                self.push(item)
                self._echo_end(se, nxt_card, enddata=False)
                return
            if _blank(t) or s in ("ENTRY", "CARD") or s.startswith("COUNT"):
                continue
            key = _squeeze(t)
            if key.startswith("SORTEDBULKDATAECHO"):
                m = _SUPER_SUFFIX.search(key)
                if (int(m.group(1)) if m else 0) == se:
                    continue        # the title repeated (a page whose header line is missing)
            raise self.error(f"damaged line inside the sorted bulk data echo: {t.strip()[:70]!r}", ln)

    def _echo_end(self, se: int, nxt_card: int, enddata: bool = True) -> None:
        """After ENDDATA (or at TOTAL COUNT): the count must be the cards echoed (ENDDATA counted
        or not, as versions differ)."""
        self.echo_done.add(se)
        nxt = self.next_content()
        if nxt is not None and "TOTAL COUNT" in nxt[1].upper():
            try:
                total = int(nxt[1].split("=", 1)[1].split()[0])
            except (ValueError, IndexError):
                raise self.error(f"TOTAL COUNT not understood: {nxt[1].strip()[:60]!r}", nxt[0]) from None
            if total not in (nxt_card - 1, nxt_card):
                raise self.error(f"TOTAL COUNT = {total} but {nxt_card - 1} cards were echoed", nxt[0])
        else:
            if not enddata:
                raise self.error("the sorted bulk data echo ends without ENDDATA nor TOTAL COUNT")
            self.push(nxt)

    def case_control_echo(self, title_line: int) -> None:
        """The case-control echo: numbered command lines up to BEGIN BULK, over pages.

        Parameters
        ----------
        title_line : int
            the line number of the echo's title, named in an error.
        """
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

