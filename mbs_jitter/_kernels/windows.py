"""Compiled window passes: the sliding extremes of :func:`mbs_jitter.pointing_windows.every_window`, and
the statistics of every convention's metrics of :func:`mbs_jitter.pointing_windows.convention_statistics`.

Plain arrays in, arrays written in place (imports numpy and numba only); the window plans, the checks and
the labelled results are in :mod:`mbs_jitter.pointing_windows` and :mod:`mbs_jitter.pointing`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["sliding_extremes", "cumulative_into", "lagged_statistics", "disjoint_statistics",
           "every_window_statistics", "accumulate",
           "sliding_extremes_blocks"]


@njit(cache=True)
def sliding_extremes(e_j: np.ndarray, means: np.ndarray, s_first: int, s_last: int, i0: int, span: int,
                     out_mpe: np.ndarray, out_rpe: np.ndarray) -> None:
    """Per instant j = i0 .. i0 + len(e_j) - 1: the largest and smallest mean of the windows starting at
    ``max(s_first, j - span) .. min(j, s_last)`` (monotone queues: O(n) whatever the window), then the
    signed RPE and MPE of :func:`mbs_jitter.pointing_windows.every_window`. ``means[i - s_first]`` is the mean
    of the window starting at i."""
    m = means.shape[0]
    qmax = np.empty(m, np.int64)
    qmin = np.empty(m, np.int64)
    hmax = tmax = hmin = tmin = 0
    nxt = s_first
    for r in range(e_j.shape[0]):
        j = i0 + r
        top = j if j < s_last else s_last
        while nxt <= top:  # the windows starting at nxt enter
            v = means[nxt - s_first]
            while tmax > hmax and means[qmax[tmax - 1]] <= v:
                tmax -= 1
            qmax[tmax] = nxt - s_first
            tmax += 1
            while tmin > hmin and means[qmin[tmin - 1]] >= v:
                tmin -= 1
            qmin[tmin] = nxt - s_first
            tmin += 1
            nxt += 1
        lo = j - span - s_first  # the windows starting before j - span have ended
        while qmax[hmax] < lo:
            hmax += 1
        while qmin[hmin] < lo:
            hmin += 1
        m_hi = means[qmax[hmax]]
        m_lo = means[qmin[hmin]]
        up = e_j[r] - m_lo
        down = m_hi - e_j[r]
        out_rpe[r] = up if up >= down else -down
        out_mpe[r] = m_hi if abs(m_hi) >= abs(m_lo) else m_lo


# ----------------------------------------------------------------------------- statistics in one pass per convention
#
# The kernels below give the maxima and sums of squares of a convention's metrics over one column of the
# record, the MPE and RPE of its instants held in work arrays reused for every convention and column (no
# history of the record's length per metric and axis): each instant's window mean, MPE and RPE are computed
# with the same
# floating-point operations, in the same order, as the array functions of mbs_jitter.pointing_windows
# (cumulative, cum_slice, cum_at, the "all" window means and sliding_extremes), so the maxima are those
# of the arrays to the last bit. The sums of squares are compensated running sums (see
# mbs_jitter.pointing.record_metrics for their difference from the two-pass RMS). ``stats`` rows: [max |APE|,
# max |MPE|, max |RPE|, sum APE^2, sum MPE^2, sum RPE^2, and the three sums' compensations]; ``keep``
# (3, m) receives |APE|, |MPE|, |RPE| at the m instants when its second dimension is m (for the
# percentiles of the convention that decides), else nothing is written.


@njit(cache=True)
def cumulative_into(e: np.ndarray, half_dt: float, c: np.ndarray) -> None:
    """``c`` = the trapezoidal cumulative integral of ``e``, as :func:`mbs_jitter.pointing_windows.cumulative`
    (``half_dt = 0.5 * dt``; a sequential sum from ``c[1]``)."""
    n = e.shape[0]
    c[0] = 0.0
    if n > 1:
        c[1] = half_dt * (e[1] + e[0])
    for k in range(2, n):
        c[k] = c[k - 1] + half_dt * (e[k] + e[k - 1])


@njit(cache=True)
def _at(c: np.ndarray, e: np.ndarray, dt: float, j: int, f: float) -> float:
    """The integral at position ``j + f`` as :func:`mbs_jitter.pointing_windows.cum_slice` forms it."""
    if f == 0.0:
        return c[j]
    return c[j] + dt * (f * e[j] + 0.5 * f * f * (e[j + 1] - e[j]))


@njit(cache=True)
def accumulate(e: np.ndarray, first: int, mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray,
               keep: np.ndarray) -> None:
    """Add the instants ``first .. first + m - 1`` (APE ``e[first + r]``, ``mpe[r]``, ``rpe[r]``, m = len(mpe))
    to ``stats`` and write their absolute values to ``keep`` when it has m columns. The sums of squares are
    Neumaier's compensated sums (the rounding error of each addition carried beside the sum), held in
    registers over the pass."""
    m = mpe.shape[0]
    mx_a = stats[0]
    mx_m = stats[1]
    mx_r = stats[2]
    s_a = stats[3]
    s_m = stats[4]
    s_r = stats[5]
    c_a = stats[6]
    c_m = stats[7]
    c_r = stats[8]
    store = keep.shape[1] == m
    for r in range(m):
        ape = e[first + r]
        a = abs(ape)
        b = abs(mpe[r])
        d = abs(rpe[r])
        if a > mx_a:
            mx_a = a
        if b > mx_m:
            mx_m = b
        if d > mx_r:
            mx_r = d
        v = ape * ape
        t = s_a + v
        c_a += ((s_a - t) + v) if abs(s_a) >= abs(v) else ((v - t) + s_a)
        s_a = t
        v = mpe[r] * mpe[r]
        t = s_m + v
        c_m += ((s_m - t) + v) if abs(s_m) >= abs(v) else ((v - t) + s_m)
        s_m = t
        v = rpe[r] * rpe[r]
        t = s_r + v
        c_r += ((s_r - t) + v) if abs(s_r) >= abs(v) else ((v - t) + s_r)
        s_r = t
        if store:
            keep[0, r] = a
            keep[1, r] = b
            keep[2, r] = d
    stats[0] = mx_a
    stats[1] = mx_m
    stats[2] = mx_r
    stats[3] = s_a
    stats[4] = s_m
    stats[5] = s_r
    stats[6] = c_a
    stats[7] = c_m
    stats[8] = c_r


@njit(cache=True)
def lagged_statistics(c: np.ndarray, e: np.ndarray, dt: float, window: float, first: int, m: int, j_up: int,
                      f_up: float, j_lo: int, f_lo: float, mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray,
                      keep: np.ndarray) -> None:
    """Centred or trailing windows (:func:`mbs_jitter.pointing_windows._lagged_mean`): at instant
    ``first + i`` the mean ``(I(j_up + i + f_up) - I(j_lo + i + f_lo)) / window``, the RPE ``e - mean``
    (``mpe``, ``rpe``: work arrays of at least m values)."""
    if f_up == 0.0 and f_lo == 0.0:
        for i in range(m):
            mpe[i] = (c[j_up + i] - c[j_lo + i]) / window
    else:
        for i in range(m):
            mpe[i] = (_at(c, e, dt, j_up + i, f_up) - _at(c, e, dt, j_lo + i, f_lo)) / window
    for i in range(m):
        rpe[i] = e[first + i] - mpe[i]
    accumulate(e, first, mpe[:m], rpe[:m], stats, keep)


@njit(cache=True)
def disjoint_statistics(c: np.ndarray, e: np.ndarray, dt: float, window: float, edges: np.ndarray,
                        settle_pos: float, w_pos: float, first: int, last: int, means: np.ndarray,
                        mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray, keep: np.ndarray) -> None:
    """Disjoint windows (:func:`mbs_jitter.pointing_windows.disjoint`): the window means from the integral at
    the ``edges`` (as ``cum_at``), each instant ``first .. last`` in its window ``floor((i - settle_pos) / w_pos
    + 1e-9)`` (clipped to the windows)."""
    n = e.shape[0]
    n_win = edges.shape[0] - 1
    prev = 0.0
    for k in range(n_win + 1):
        pos = edges[k]
        j = int(np.floor(pos))
        if j < 0:
            j = 0
        elif j > n - 1:
            j = n - 1
        f = pos - j
        j1 = j + 1 if j + 1 < n - 1 else n - 1
        v = c[j] + dt * (f * e[j] + 0.5 * f * f * (e[j1] - e[j]))
        if k > 0:
            means[k - 1] = (v - prev) / window
        prev = v
    for i in range(first, last + 1):
        w = int(np.floor((i - settle_pos) / w_pos + 1e-9))
        if w < 0:
            w = 0
        elif w > n_win - 1:
            w = n_win - 1
        mpe[i - first] = means[w]
        rpe[i - first] = e[i] - means[w]
    accumulate(e, first, mpe[:last - first + 1], rpe[:last - first + 1], stats, keep)


@njit(cache=True)
def sliding_extremes_blocks(e_j: np.ndarray, means: np.ndarray, s_first: int, s_last: int, i0: int, span: int,
                            out_mpe: np.ndarray, out_rpe: np.ndarray, work: np.ndarray) -> None:
    """As :func:`sliding_extremes`, the window extremes by van Herk and Gil-Werman's blocks instead of queues.

    The windows containing instant ``j`` start at ``max(s_first, j - span) .. min(j, s_last)``: a run of at
    most ``L = span + 1`` consecutive means. With the means cut into blocks of L, the maximum of a full run
    ``[lo, lo + span]`` is ``max(suffix[lo], prefix[lo + span])`` (the block maxima from ``lo`` to its block's
    end and from the next block's start to ``lo + span``); a run cut by the first mean lies in the first
    block, one cut by the last mean in the last two. The extremes are the same values as the queues' (no
    arithmetic), so the MPE and RPE are those of :func:`sliding_extremes` to the last bit. ``work``:
    (4, len(means)) scratch."""
    m = s_last - s_first + 1
    big = span + 1
    g_hi = work[0]
    h_hi = work[1]
    g_lo = work[2]
    h_lo = work[3]
    for q0 in range(0, m, big):  # per block (the last may be short): extremes from its start, to its end
        q1 = min(q0 + big, m)
        hi = means[q0]
        lo = hi
        for q in range(q0, q1):
            v = means[q]
            hi = v if v > hi else hi
            lo = v if v < lo else lo
            g_hi[q] = hi
            g_lo[q] = lo
        hi = means[q1 - 1]
        lo = hi
        for q in range(q1 - 1, q0 - 1, -1):
            v = means[q]
            hi = v if v > hi else hi
            lo = v if v < lo else lo
            h_hi[q] = hi
            h_lo[q] = lo
    for r in range(e_j.shape[0]):
        q_hi = i0 + r - s_first
        q_lo = q_hi - span
        if q_hi > m - 1:
            q_hi = m - 1
        if q_lo <= 0:  # the run [0, q_hi] lies in the first block
            m_hi = g_hi[q_hi]
            m_lo = g_lo[q_hi]
        elif q_hi == m - 1 and q_hi - q_lo < span:
            m_hi = h_hi[q_lo] if (m - 1) // big == q_lo // big else max(h_hi[q_lo], g_hi[q_hi])
            m_lo = h_lo[q_lo] if (m - 1) // big == q_lo // big else min(h_lo[q_lo], g_lo[q_hi])
        else:
            a = h_hi[q_lo]
            b = g_hi[q_hi]
            m_hi = a if a >= b else b
            a = h_lo[q_lo]
            b = g_lo[q_hi]
            m_lo = a if a <= b else b
        up = e_j[r] - m_lo
        down = m_hi - e_j[r]
        out_rpe[r] = up if up >= down else -down
        out_mpe[r] = m_hi if abs(m_hi) >= abs(m_lo) else m_lo


@njit(cache=True)
def every_window_statistics(c: np.ndarray, e: np.ndarray, dt: float, window: float, s_first: int, s_last: int,
                            i0: int, j_last: int, span: int, frac: float, means: np.ndarray, out_mpe: np.ndarray,
                            out_rpe: np.ndarray, work: np.ndarray, stats: np.ndarray, keep: np.ndarray) -> None:
    """Every window (:func:`mbs_jitter.pointing_windows.every_window`): the means of the windows starting at
    ``s_first .. s_last``, their sliding extremes (:func:`sliding_extremes_blocks`, ``work`` (4, >= the number
    of windows)), then the statistics of the instants ``i0 .. j_last``."""
    m_starts = s_last - s_first + 1
    for s in range(m_starts):
        end = _at(c, e, dt, s_first + span + s, frac) if frac > 0.0 else c[s_first + span + s]
        means[s] = (end - c[s_first + s]) / window
    m = j_last - i0 + 1
    sliding_extremes_blocks(e[i0: j_last + 1], means[:m_starts], s_first, s_last, i0, span, out_mpe[:m],
                            out_rpe[:m], work)
    accumulate(e, i0, out_mpe[:m], out_rpe[:m], stats, keep)
