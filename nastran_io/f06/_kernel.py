"""Eigenvector grid rows converted by fixed columns, every byte checked, exactly as ``float(token)``."""

from __future__ import annotations

import re

import numpy as np

_POW_MUL = np.ones(201)
_POW_DIV = np.ones(201)
for _q in range(-22, 23):
    if _q >= 0:
        _POW_MUL[_q + 100] = float(10 ** _q)
    else:
        _POW_DIV[_q + 100] = float(10 ** -_q)
del _q
#: 10^0 .. 10^27 in extended precision (exact when the long double has a 64-bit mantissa)
_LD_EXACT = np.finfo(np.longdouble).nmant >= 63
_POW_DIV_LD = np.ones(28, dtype=np.longdouble)
for _k in range(1, 28):
    _POW_DIV_LD[_k] = _POW_DIV_LD[_k - 1] * 10
del _k
_TOKEN = re.compile(rb"\S+")
_MANT_W = np.array([1e6, 0.0, 1e5, 1e4, 1e3, 1e2, 1e1, 1.0])
_ZERO_FIELD = np.frombuffer(b"0.000000E+00", np.uint8)


def _field_template(step: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-column offset and maximum of a value field ``sd.ddddddEsdd`` and its blanks:
    ``(byte - offset) mod 256 <= maximum`` for a valid byte (blank: any byte <= 32, control
    bytes having been refused before; the two signs are checked apart)."""
    off = np.zeros(step, np.uint8)
    mx = np.full(step, 32, np.uint8)
    off[0], mx[0] = 0, 255                      # mantissa sign: blank or '-' (checked apart)
    for c in (1, 3, 4, 5, 6, 7, 8, 11, 12):     # digits
        off[c], mx[c] = 48, 9
    off[2], mx[2] = 46, 0                       # '.'
    off[9], mx[9] = 69, 0                       # 'E'
    off[10], mx[10] = 43, 2                     # exponent sign '+' (0) or '-' (2); ',' (1) checked apart
    return off, mx


def _row_layout(row: bytes):
    """Columns of a grid row ``id G v1 .. v6``: (end of id, G column, digit column of v1,
    field step), or None when the row is not of that form or the fields are not equally spaced."""
    spans = [m.span() for m in _TOKEN.finditer(row)]
    if len(spans) != 8 or row[spans[1][0]:spans[1][1]] != b"G":
        return None
    dc = [s + 1 if row[s:s + 1] == b"-" else s for s, _e in spans[2:]]
    step = dc[1] - dc[0]
    if step < 14 or any(b - a != step for a, b in zip(dc, dc[1:])) or spans[1][0] + 2 > dc[0] - 1:
        return None
    return spans[0][1], spans[1][0], dc[0], step


def _grid_rows_fast(rows: list[bytes]):
    """(ids (k,) int64, values (k, 6)) of printed grid rows in one fixed-column layout, or None.

    Every byte is checked: ids right-aligned digits, ``G``, each value ``sd.ddddddEsdd``
    (s a space or ``-``) or ``0.0`` at the digit column, blanks elsewhere. Values equal
    ``float(token)``: the 7-digit mantissa M is exact, and ``M * 10^q`` or ``M / 10^-q``
    with |q| <= 22 is one correctly rounded operation on exact operands; larger |q| are
    converted by numpy's string parser.
    """
    lay = _row_layout(rows[0])
    if lay is None:
        return None
    id_end, gcol, dc0, step = lay
    k = len(rows)
    a0 = dc0 - 1
    width = max(a0 + 6 * step, max(map(len, rows)))
    buf = np.array(rows, dtype=f"S{width}").view(np.uint8).reshape(k, width)
    F = np.ascontiguousarray(buf[:, a0:a0 + 6 * step]).reshape(k, 6, step)
    zero = (F[:, :, 1] == 48) & (F[:, :, 2] == 46) & (F[:, :, 3] == 48) & (F[:, :, 4] <= 32)
    if zero.any():
        zf = F[zero]
        if not ((zf[:, 0] <= 32).all() and (zf[:, 4:] <= 32).all()):
            return None
        F[zero, 1:13] = _ZERO_FIELD
    off, mx = _field_template(step)
    T = F - off
    s0 = F[:, :, 0]
    if not ((T <= mx).all() and ((s0 == 32) | (s0 == 45)).all() and (T[:, :, 10] != 1).all()):
        return None
    if not ((buf[:, gcol] == 71).all() and (buf[:, id_end:gcol] <= 32).all()
            and (buf[:, gcol + 1:a0] <= 32).all() and (buf[:, a0 + 6 * step:] <= 32).all()):
        return None
    I = buf[:, :id_end] - np.uint8(48)
    isd = I <= 9
    if not (isd[:, -1].all() and (isd | (I == 240)).all() and (~isd[:, :-1] | isd[:, 1:]).all()):
        return None
    ids = np.where(isd, I, 0).astype(np.float64) @ (10.0 ** np.arange(id_end - 1, -1, -1))
    mant = T[:, :, 1:9].astype(np.float64) @ _MANT_W
    ex = T[:, :, 11].astype(np.int16) * 10 + T[:, :, 12]
    q = np.where(T[:, :, 10] == 2, -ex, ex)
    q -= 6
    big = np.abs(q) > 22
    q += 100
    np.clip(q, 0, 200, out=q)
    vals = mant * _POW_MUL[q]
    vals /= _POW_DIV[q]
    np.negative(vals, out=vals, where=s0 == 45)
    vals[zero] = 0.0
    big &= ~zero
    if big.any() and _LD_EXACT:
        # 10^-23 .. 10^-27: one extended-precision division, then to double; exact unless the
        # extended quotient is a midpoint of two doubles (then the string path below)
        ext = big & (q >= 100 - 27) & (q < 100 - 22)
        if ext.any():
            e = mant[ext].astype(np.longdouble) / _POW_DIV_LD[100 - q[ext]]
            d = e.astype(np.float64)
            r = e - d.astype(np.longdouble)
            other = np.nextafter(d, np.where(r > 0, np.inf, -np.inf))
            hazard = (r != 0) & (e == (d.astype(np.longdouble) + other.astype(np.longdouble)) / 2)
            d[s0[ext] == 45] *= -1.0
            vals[ext] = d
            big[ext] = hazard
    if big.any():
        ii, jj = np.nonzero(big)
        start = a0 + step * jj
        vals[ii, jj] = np.array([rows[i][s:s + 13] for i, s in zip(ii.tolist(), start.tolist())]).astype(np.float64)
    return ids.astype(np.int64), vals

