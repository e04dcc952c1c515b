"""Streaming reader for Nastran f06 (printed output) files, MSC and NX/Simcenter.

Blocks read (:data:`BLOCKS_READ`): ``R E A L   E I G E N V A L U E S`` (every subcase
and superelement, with the before/after residual-vector augmentation subtitle),
``R E A L   E I G E N V E C T O R`` (grid and scalar points), ``O U T P U T   F R O M
G R I D   P O I N T   W E I G H T   G E N E R A T O R`` and ``... W E I G H T   C H E C K``
(every DOF set), the MEFFMASS output (``MODAL PARTICIPATION FACTORS``, ``MODAL EFFECTIVE
MASS``, ``MODAL EFFECTIVE WEIGHT``, both ``MODAL EFFECTIVE MASS FRACTION`` tables and the
``M O D A L   E F F E C T I V E   M A S S   S U M M A R Y``), ``C O M P L E X
E I G E N V A L U E   S U M M A R Y``, the case-control echo and the ``S O R T E D   B U L K
D A T A   E C H O``. Every other titled block is skipped and listed in ``blocks_skipped``.

Nothing is lost silently: a table continues over page breaks (page header, then its title
and column header again, or the column header alone as MEFFMASS prints it, or nothing
when a page header is repeated), and is checked when it ends -- mode numbers contiguous
from 1, the eigenvalue columns consistent with each other, the MEFFMASS tables with each
other and with the eigenvalue table, every eigenvector with a row for every grid of the
first one, weight-check percent changes against the G set, bulk-echo numbering. A row or
column header that is damaged, a title that is damaged (its column header then stands
alone), a control byte (NUL ...) in the text, or the file ending inside a table raises
:class:`~nastran_io.errors.NastranParseError` naming the file, the line and the block.

The file is read once, line by line, as bytes (decoded as Latin-1: every byte is a
character). Eigenvector rows are taken as raw lines and converted per vector by a
fixed-column numpy kernel that checks every character and reproduces ``float(token)``
exactly (a row it cannot vouch for goes through the per-token path), so memory stays at
the result arrays.
"""

from __future__ import annotations

import io
from pathlib import Path

from ..errors import NastranParseError, checked_input
from ..results import F06Result
from ._core import ParserCore
from ._source import _Source
from .echoes import EchoBlocks
from .eigenvalues import EigenvalueBlocks
from .eigenvectors import EigenvectorBlocks
from .meffmass import MeffmassBlocks
from .weight import WeightBlocks

__all__ = ["read_f06", "parse_f06_text", "BLOCKS_READ"]

#: names of the blocks the reader parses (every other titled block is skipped)
BLOCKS_READ = ("REAL EIGENVALUES", "REAL EIGENVECTOR", "GRID POINT WEIGHT GENERATOR", "WEIGHT CHECK",
               "MODAL PARTICIPATION FACTORS", "MODAL EFFECTIVE MASS", "MODAL EFFECTIVE WEIGHT",
               "MODAL EFFECTIVE MASS FRACTION", "MODAL EFFECTIVE MASS SUMMARY",
               "TOTAL EFFECTIVE MASS FRACTION", "EFFECTIVE MASS MATRIX", "A-SET RIGID BODY MASS MATRIX",
               "COMPLEX EIGENVALUE SUMMARY", "CASE CONTROL ECHO", "SORTED BULK DATA ECHO")


class _Parser(ParserCore, EigenvalueBlocks, EigenvectorBlocks, WeightBlocks, MeffmassBlocks, EchoBlocks):
    """One read of one file: the core's page and table machinery with every block family's readers."""

    HANDLERS = {**EigenvalueBlocks.TITLE_HANDLERS, **WeightBlocks.TITLE_HANDLERS,
                **MeffmassBlocks.TITLE_HANDLERS, **EchoBlocks.TITLE_HANDLERS}


def _parse(fh, name: str, partial: bool) -> F06Result:
    parser = _Parser(_Source(fh), name)
    try:
        parser.run()
        parser.finish()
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
    path : str or path-like
        the f06 file (MSC or NX/Simcenter; ``.out`` files of the same layout too).
    partial : bool, optional
        when True, a parse error does not raise: the result read up to the error
        is returned with ``complete=False`` and ``error`` set.

    Returns
    -------
    F06Result
        everything read from the file.

    Raises
    ------
    NastranParseError
        The file is missing or is not a Nastran run, a block read is damaged (a row,
        header or title malformed, a row missing or repeated, tables inconsistent), or the
        file ends inside a table; names the file, the line and the block (``exc.partial``
        holds what was read).
    """
    path = Path(path)
    checked_input(path, "file")
    try:
        fh = open(path, "rb")
    except OSError as exc:
        raise NastranParseError(f"cannot open: {exc.strerror}", file=str(path), line=0, block="file") from None
    with fh:
        return _parse(fh, str(path), partial)


def parse_f06_text(text: str, name: str = "<text>", *, partial: bool = False) -> F06Result:
    """Parse f06 content held in a string (same rules as :func:`read_f06`).

    Parameters
    ----------
    text : str
        the content (characters outside Latin-1 are read as ``?``).
    name : str, optional
        the label used in error messages.
    partial : bool, optional
        as in :func:`read_f06`.

    Returns
    -------
    F06Result
        everything read from the file.
    """
    data = text.encode("latin-1", errors="replace")
    return _parse(io.BytesIO(data), name, partial)
