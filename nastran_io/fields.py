"""Number parsing shared by the readers (Nastran real and integer fields)."""

from __future__ import annotations

import re

__all__ = ["nastran_float", "nastran_int", "is_int_token"]

# Nastran reals: 1.0, .5, -3., 1.0E+3, 1.0D-3, and the exponent without E: 4.622-4, 2.9+7
_REAL = re.compile(
    r"^([+-]?(?:\d+\.\d*|\.\d+|\d+))(?:([EeDd])([+-]?\d+)|([+-]\d+))?$"
)
_INT = re.compile(r"^[+-]?\d+$")


def nastran_float(text: str) -> float:
    """Parse a Nastran real field (``4.622-4``, ``1.0D+01``, ``.5``, ``7.+10``).

    Raises ``ValueError`` (plain) if the text is not a number; callers turn it into a
    :class:`~nastran_io.errors.NastranParseError` with the file and line.

    Parameters
    ----------
    text : str
        a field's text.

    Returns
    -------
    float
        its value.
    """
    s = text.strip()
    m = _REAL.match(s)
    if m is None:
        raise ValueError(f"{text!r} is not a Nastran real number")
    mant, _e, exp1, exp2 = m.groups()
    exp = exp1 if exp1 is not None else exp2
    value = float(mant) if exp is None else float(f"{mant}e{exp}")
    return value


def nastran_int(text: str) -> int:
    """Parse a Nastran integer field; ``ValueError`` if it is not an integer.

    Parameters
    ----------
    text : str
        a field's text.

    Returns
    -------
    int
        its value.
    """
    s = text.strip()
    if not _INT.match(s):
        raise ValueError(f"{text!r} is not an integer")
    return int(s)


def is_int_token(text: str) -> bool:
    """True when ``text`` is an integer literal.

    Parameters
    ----------
    text : str
        a field's text.

    Returns
    -------
    bool
        whether it is an integer literal.
    """
    return bool(_INT.match(text))
