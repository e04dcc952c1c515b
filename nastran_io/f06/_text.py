"""Line tests, title table and number parsing shared by the f06 block readers."""

from __future__ import annotations

import difflib
import math
import re

from ..fields import nastran_float

_PAGE = re.compile(r"PAGE\s+\d+\s*$")
_END_OF_JOB = re.compile(r"^1?\s*\*\s*\*\s*\*\s*END OF JOB\s*\*\s*\*\s*\*\s*$")
_STAMP = re.compile(r"(SIMCENTER NASTRAN|NX NASTRAN|MSC\.NASTRAN|MSC/NASTRAN|MSC NASTRAN|NASTRAN)"
                    r"\s+(\d+/\s*\d+/\s*\d+)\s+PAGE", re.IGNORECASE)
_SE = re.compile(r"SUPERELEMENT\s+(\d+)\s*$")
_SUBCASE = re.compile(r"SUBCASE\s+(\d+)\s*$")
#: the subcase label at its print column (about 109) followed by more text: a LABEL's comment cut
#: at the page width ("SUBCASE 4 $ ADDED FO" in MSC 2005 sbuckl2a); the last such label counts
_SUBCASE_AT_COLUMN = re.compile(r".*\bSUBCASE\s+(\d+)\b")
_BANNER_SIMCENTER = re.compile(r"\*\s*\*\s+Simcenter Nastran\s+(\S+)\s+\*\s*\*")
_BANNER_VERSION = re.compile(r"\*\s*\*\s+Version\s+(\S+(?: \S+)*?)\s+\*\s*\*")
#: NX banners: "VERSION -  8.5 MP1", "VERSION -   10.2", "VERSION - 1859.0018"
_BANNER_VERSION_NX = re.compile(r"\*\s*\*\s+VERSION\s+-\s+(\S+(?: \S+)*?)\s+\*\s*\*")
_BANNER_PRODUCT = re.compile(r"\*\s*\*\s+(M S C[ .]+N a s t r a n|N X   N a s t r a n|Simcenter Nastran)")
_SPACED = re.compile(r"^[0 ]?\s+((?:[A-Z0-9()/.-] ){3,}[A-Z0-9()/.-](?:\s{2,4}(?:[A-Z0-9()/.-] )*[A-Z0-9()/.-])*)"
                     r"(?:\s+\([A-Z][A-Z0-9 /.-]*\))?(?:\s{3,}[A-Z]+\s*=\s*\S+)?\s*$")
#: headings of blocks printed without letter spacing (skipped and listed like the others)
_PLAIN_HEADING = re.compile(r"^[0 ]?\s+(MAXIMUM\s+(?:DISPLACEMENTS|SPCFORCES|APPLIED LOADS|MPCFORCES)|OLOAD\s+RESULTANT|"
                            r"EIGENVALUE ANALYSIS SUMMARY(?:\s+\([A-Z /-]+\))?)\s*$")
_ECHO_ROW = re.compile(r"^\s+(\d+)-\s?")
#: a numbered card of the sorted bulk echo as printed: "   12-        GRID    1 ..." (the card at column 31)
_ECHO_CARD = re.compile(r"^ {5,}\d{1,9}- {6,}\S")
_CC_ROW = re.compile(r"^\s+(\d+)\s{2,}(\S.*)?$")
#: a real eigenvector title: "CYCLES = f  R E A L   E I G E N V E C T O R   N O .  n" (normal modes),
#: without CYCLES in buckling runs (SOL 105, 106: the EIGENVALUE line above is the load factor)
_VEC_TITLE = re.compile(r"^(?:CYCLES=(\S+?))?REALEIGENVECTORNO\.(\d+)$")
_BORDER = re.compile(r"^\s*\*\*\*\s+\*\*\*\s*$")
_ROOTS = re.compile(r"NUMBER OF ROOTS FOUND\s*\.+\s*(\d+)\s*$")
#: a title's superelement suffix, squeezed ("SUPER=5") and as printed ("SUPER    =     5", "SUPER=5")
_SUPER_SUFFIX = re.compile(r"SUPER=(\d+)$")
_SUPER_SUFFIX_TEXT = re.compile(r"\s+SUPER\s*=\s*\d+\s*$")
_REFPT = re.compile(r"AT REFERENCE POINT\s+(-?\d+)")
#: bytes that never occur in a printed run: NUL and the other C0 controls but TAB, LF, FF, CR; DEL
_CTRL = re.compile(r"[\x00-\x08\x0b\x0e-\x1f\x7f]")
_CTRL_B = re.compile(rb"[\x00-\x08\x0b\x0e-\x1f\x7f]")

_TITLES = {
    "REALEIGENVALUES": "REAL EIGENVALUES",
    "OUTPUTFROMGRIDPOINTWEIGHTGENERATOR": "GRID POINT WEIGHT GENERATOR",
    "OUTPUTFROMWEIGHTCHECK": "WEIGHT CHECK",
    "COMPLEXEIGENVALUESUMMARY": "COMPLEX EIGENVALUE SUMMARY",
    "MODALPARTICIPATIONFACTORS": "MODAL PARTICIPATION FACTORS",
    "MODALEFFECTIVEMASS": "MODAL EFFECTIVE MASS",
    "MODALEFFECTIVEWEIGHT": "MODAL EFFECTIVE WEIGHT",
    "MODALEFFECTIVEMASSFRACTION": "MODAL EFFECTIVE MASS FRACTION",
    "MODALEFFECTIVEMASSSUMMARY": "MODAL EFFECTIVE MASS SUMMARY",
    "TOTALEFFECTIVEMASSFRACTION": "TOTAL EFFECTIVE MASS FRACTION",
    "EFFECTIVEMASSMATRIX": "EFFECTIVE MASS MATRIX",
    "A-SETRIGIDBODYMASSMATRIX": "A-SET RIGID BODY MASS MATRIX",
    "SORTEDBULKDATAECHO": "SORTED BULK DATA ECHO",
    "CASECONTROLECHO": "CASE CONTROL ECHO",
    "CASECONTROLDECKECHO": "CASE CONTROL ECHO",
}
_TITLE_ENDS = {k[:5] for k in _TITLES} | {k[-5:] for k in _TITLES}


def _near_title(key: str) -> str | None:
    """The title of a block read that ``key`` (a squeezed line) is a damaged copy of, or None."""
    if len(key) < 10 or (key[:5] not in _TITLE_ENDS and key[-5:] not in _TITLE_ENDS):
        return None
    for title, name in _TITLES.items():
        if (title[:5] == key[:5] or title[-5:] == key[-5:]) and \
                difflib.SequenceMatcher(None, key, title).ratio() >= 0.85:
            return name
    return None


#: relative tolerances of the cross-checks: every value is printed with 7 significant digits
#: (relative rounding 5e-7); a relation of k printed values holds to about k times that
_RTOL_PAIR = 2.5e-6
_RTOL_SUM = 1.2e-6


_NUMBER_START = frozenset("0123456789-+.")


def _squeeze(text: str) -> str:
    s = text.replace(" ", "").upper()
    return s[1:] if s.startswith("0") else s


def _letter_spaced(text: str) -> str | None:
    """The name of a letter-spaced heading that :data:`_SPACED` does not take (words five
    spaces apart, ``G L U E     S L I D E     D I S T A N C E``; a parenthesised part,
    ``G R O U N D   C H E C K   F O R C E S  ( N + A UT O - S E T )``): most of its tokens single
    characters, letters among them; None for another line."""
    toks = text[1:].split()
    if len(toks) < 6 or toks[:2] == ["*", "*"]:
        return None     # the banner's lines ("* *   N X   N a s t r a n   * *") are the banner's
    singles = sum(1 for t in toks if len(t) == 1)
    letters = sum(1 for t in toks if len(t) == 1 and t.isalpha())
    if singles < 0.75 * len(toks) or letters < 4:
        return None
    return " ".join("".join(w.split()) for w in re.split(r"\s{2,}", text[1:].strip()))[:80]


def _spaced_name(text: str) -> str:
    s = re.sub(r"(?<=\S) (?=\S)", "", text.strip().lstrip("0").strip())
    return " ".join(s.split())


def _float(tok: str) -> float:
    try:
        v = float(tok)
    except ValueError:
        return nastran_float(tok)
    if not math.isfinite(v) or tok[:1].isalpha() or tok[-1:].isalpha():
        # "nan", "inf", "infinity" are not Nastran numbers
        raise ValueError(f"{tok!r} is not a printed number")
    return v


def _same_printed(a: float, b: float) -> bool:
    """Two printed 7-digit values that are the same number at print precision: they differ by at
    most one unit in the last digit (relative 1e-6 of the larger, with a margin for the binary
    conversion), as a title's CYCLES and its table row may (NX 5.1 rounds them separately)."""
    return a == b or abs(a - b) <= 1.0000001e-6 * max(abs(a), abs(b))


def _same_value(a: float, b: float) -> bool:
    """:func:`_same_printed`, or both not printed (NaN)."""
    return (a != a and b != b) or _same_printed(a, b)


def _is_int(tok: str) -> bool:
    return tok.isdigit() or (tok[:1] == "-" and tok[1:].isdigit())


def _is_page_header(text: str) -> bool:
    return text[:1] == "1" and "PAGE" in text and _PAGE.search(text) is not None


def _heading(text: str) -> bool:
    """A letter-spaced or plain block heading (cheap tests first)."""
    s = text.lstrip("0 ")
    return bool((s[1:2] == " " and _SPACED.match(text)) or
                (s[:4] in ("MAXI", "EIGE", "OLOA") and _PLAIN_HEADING.match(text)))


def _blank(text: str) -> bool:
    s = text.strip()
    return not s or s == "0"

