"""Splitting Nastran bulk-data text into cards (small, large and free field).

The formats handled (MSC Nastran Quick Reference Guide, "Bulk Data Entry format"):

* small field: 8-character fields, the name in columns 1-8, eight data fields in
  columns 9-72, the continuation field in columns 73-80;
* large field: a name ending in ``*``, four 16-character data fields per line, the
  continuation line starting with ``*``;
* free field: fields separated by commas, continuation lines starting with ``+``,
  ``*`` or a comma; and the free-field replication forms ``=`` (field as on the
  previous card), ``==`` (all remaining fields as on the previous card), ``*x``
  (previous value plus x), a blank field (blank) and ``=n`` (repeat the last
  replication n times).

Continuation lines are attached to the card above them (the continuation markers in
columns 1 and 73-80 are not matched: decks written by pre-processors keep them in order).
Tabs in small-field lines are expanded to 8-column stops. ``$`` starts a comment.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .errors import NastranParseError
from .fields import is_int_token, nastran_float

__all__ = ["Card", "split_cards"]

_REPEAT = re.compile(r"^=(\d+)$")


@dataclass(frozen=True)
class Card:
    """One bulk-data card.

    Attributes
    ----------
    name : str
        card name, upper case, without the large-field ``*``.
    fields : tuple of str
        the data fields (field 2 onwards of the first line, then 8 per logical
        continuation line), stripped strings, ``""`` for blank.
    file : str
        file it was read from.
    line : int
        1-based line number of the card's first line.
    """

    name: str
    fields: tuple[str, ...]
    file: str
    line: int

    def get(self, index: int) -> str:
        """Data field ``index`` (0 is the field right after the name), ``""`` when absent.

        Parameters
        ----------
        index : int
            the field's position, 0 right after the name.

        Returns
        -------
        str
            the field's text, ``""`` when absent.
        """
        return self.fields[index] if 0 <= index < len(self.fields) else ""


def _physical_fields(text: str) -> tuple[str, list[str], bool]:
    """(first field, data fields, is_free_field) of one physical line."""
    if "," in text:
        tokens = [t.strip() for t in text.split(",")]
        head = tokens[0]
        data = tokens[1:9]
        data += [""] * (8 - len(data))
        rest = tokens[10:] if len(tokens) > 10 else []
        # a free-field line longer than one entry: chunks of 8 data fields, each
        # followed by a continuation field
        while rest:
            chunk = rest[:8]
            data += chunk + [""] * (8 - len(chunk))
            rest = rest[9:]
        return head, data, True
    text = text.expandtabs(8)
    head = text[:8].strip()
    if head.endswith("*") or head.startswith("*"):
        # a large-field line: "GRID*", "GRID   *" (MSC 2019 / Simcenter echoes), or its continuation
        # "*" or "*000000F" (a continuation marker after the "*")
        data = [text[8 + 16 * i: 24 + 16 * i].strip() for i in range(4)]
    else:
        data = [text[8 + 8 * i: 16 + 8 * i].strip() for i in range(8)]
    return head, data, False


def _increment(prev: str, inc: str) -> str:
    inc = inc.strip("()")
    if is_int_token(prev.strip() or "0") and is_int_token(inc):
        return str(int(prev.strip() or "0") + int(inc))
    base = nastran_float(prev) if prev.strip() else 0.0
    return repr(base + nastran_float(inc))


def _replicate(prev: tuple[str, ...], ops: list[str]) -> tuple[str, ...]:
    out: list[str] = []
    for i, op in enumerate(ops):
        if op == "==":
            out.extend(prev[i:])
            return tuple(out)
        old = prev[i] if i < len(prev) else ""
        if op == "=":
            out.append(old)
        elif op.startswith("*"):
            out.append(_increment(old, op[1:]))
        else:
            out.append(op)
    # fields beyond the ones given are blank
    return tuple(out)


def split_cards(lines, file: str, first_line: int = 1):
    """Yield :class:`Card` objects from bulk-data lines.

    Parameters
    ----------
    lines : iterable of tuple[int, str]
        (line_number, text) pairs, text without the line ending.
    file : str
        file name used in cards and errors.
    first_line : int, optional
        not used: the line numbers come with ``lines``.

    Yields
    ------
    Card
        each card, with its file and first line.

    Raises
    ------
    NastranParseError
        On a replication field that is not a number.
    """
    name: str | None = None
    data: list[str] = []
    start = 0
    last: Card | None = None
    last_ops: list[str] | None = None

    def flush():
        nonlocal name, data
        if name is None:
            return None
        while data and data[-1] == "":
            data.pop()
        card = Card(name, tuple(data), file, start)
        name, data = None, []
        return card

    for lineno, raw in lines:
        text = raw
        cut = text.find("$")
        if cut >= 0:
            text = text[:cut]
        if not text.strip():
            continue
        first = text.lstrip()[:1] if "," in text else text[:1]
        is_cont = first in ("+", "*") or (text[:1] == "," and name is not None)
        if not is_cont and "," not in text and text[:8].strip() == "" and name is not None:
            is_cont = True
        if is_cont:
            if name is None:
                # a continuation with nothing above it: Nastran rejects it; we list it
                name, data, start = "<ORPHAN CONTINUATION>", [], lineno
            _head, fields, _free = _physical_fields(text)
            data.extend(fields)
            continue
        card = flush()
        if card is not None:
            last = card
            yield card
        head, fields, free = _physical_fields(text)
        upper = head.upper()
        try:
            if free and upper == "=" and last is not None:
                ops = list(fields)
                while ops and ops[-1] == "":
                    ops.pop()
                last_ops = ops
                last = Card(last.name, _replicate(last.fields, ops), file, lineno)
                yield last
                continue
            m = _REPEAT.match(upper)
            if m and last is not None and last_ops is not None:
                for _ in range(min(int(m.group(1)), 100000)):
                    last = Card(last.name, _replicate(last.fields, last_ops), file, lineno)
                    yield last
                continue
        except ValueError as exc:
            raise NastranParseError(
                f"replication field is not a number: {exc}", file=file, line=lineno, block=last.name
            ) from None
        name = upper.rstrip("*").rstrip()     # a large-field name printed "MAT1   *" (MSC 2019 echo)
        data = list(fields)
        start = lineno
        if free and last is not None and last.name == name and any(t in ("=", "==") for t in data):
            # a named free-field card with '=' / '==' copies fields of the card above it
            try:
                data = list(_replicate(last.fields, [t for t in data]))
            except ValueError as exc:
                raise NastranParseError(f"replication field is not a number: {exc}", file=file, line=lineno,
                                        block=name) from None
    card = flush()
    if card is not None:
        yield card
