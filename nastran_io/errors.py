"""The documented error types of :mod:`nastran_io`.

Every reader raises only these (both are ``ValueError`` subclasses):

* :class:`NastranParseError` -- the text of a file cannot be read as Nastran output or
  input; it names the file, the 1-based line number and the block being read, and can
  carry what was read before the error (``partial``).
* :class:`NastranDataError` -- the file was read, but the data asked for is not in it or
  is inconsistent (a subcase that does not exist, a grid without coordinates, ...).
"""

from __future__ import annotations

from typing import Any

__all__ = ["NastranError", "NastranParseError", "NastranDataError", "checked_input"]


class NastranError(ValueError):
    """Base class of the errors raised by :mod:`nastran_io`."""


class NastranParseError(NastranError):
    """A Nastran file could not be parsed.

    Parameters
    ----------
    message : str
        what is wrong.
    file : str
        the file name (or a label for in-memory text).
    line : int
        1-based line number of the offending line (0 when not tied to a line).
    block : str
        the block or card being read (e.g. ``"REAL EIGENVECTOR"``, ``"GRID"``).
    partial : F06Result or None, optional
        optionally, the result read before the error.
    """

    def __init__(self, message: str, *, file: str, line: int, block: str, partial: Any = None) -> None:
        self.message = message
        self.file = str(file)
        self.line = int(line)
        self.block = str(block)
        self.partial = partial
        super().__init__(f"{self.file}, line {self.line}, block {self.block}: {message}")

    def __reduce__(self):  # keep the keyword-only signature picklable
        return (_rebuild_parse_error, (self.message, self.file, self.line, self.block))


def _rebuild_parse_error(message: str, file: str, line: int, block: str) -> NastranParseError:
    return NastranParseError(message, file=file, line=line, block=block)


class NastranDataError(NastranError):
    """Data asked of a parsed Nastran file is missing or inconsistent."""


def checked_input(path, block: str):
    """``path`` checked to be a regular file before it is opened (:func:`mbs_io.check_input_file`:
    no FIFO, device, socket or folder, at most ``mbs_io.MAX_INPUT_BYTES``), else a
    :class:`NastranParseError` naming it (line 0, ``block``).

    Parameters
    ----------
    path : str or path-like
        the file to be read.
    block : str
        what is being read, named in the error.

    Returns
    -------
    Path
        the checked path.

    Raises
    ------
    NastranParseError
        ``path`` is not a regular readable file or is too large.
    """
    from mbs_io import InputFileError, check_input_file

    try:
        return check_input_file(path, what="file")
    except InputFileError as exc:
        raise NastranParseError(exc.reason, file=str(path), line=0, block=block) from None
