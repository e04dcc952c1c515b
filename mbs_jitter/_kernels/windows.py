"""Compiled window passes: the sliding extremes of :func:`mbs_jitter.pointing_windows.every_window`, and
the statistics of every convention's metrics of :func:`mbs_jitter.pointing_windows.convention_statistics`.

Plain arrays in, arrays written in place (imports numpy and numba only); the window plans, the checks and
the labelled results are in :mod:`mbs_jitter.pointing_windows` and :mod:`mbs_jitter.pointing`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["sliding_extremes", "column_cumulative", "lagged_statistics", "disjoint_statistics",
           "every_window_statistics", "accumulate", "accumulate_rpe", "window_means", "lagged_from_means", "disjoint_means", "record_checks",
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
# record, the MPE and RPE of its instants formed in blocks in work arrays of a few thousand values reused
# for every block, convention and column (no history of the record's length per metric and axis; the
# block stays in cache): each instant's window mean, MPE and RPE are computed with the same
# floating-point operations, in the same order, as the array functions of mbs_jitter.pointing_windows
# (cumulative, cum_slice, cum_at, the "all" window means and sliding_extremes), so the maxima are those
# of the arrays to the last bit. The sums of squares are compensated running sums (see
# mbs_jitter.pointing.record_metrics for their difference from the two-pass RMS). ``stats`` rows: [max |APE|,
# max |MPE|, max |RPE|, sum APE^2, sum MPE^2, sum RPE^2, and the three sums' compensations]; ``keep``
# (2, m) receives |MPE|, |RPE| at the m instants when its second dimension is m (for the
# percentiles of the convention that decides; those of |APE| are taken from the record), else nothing is
# written.
# ``full`` False: the RPE's rows of ``stats`` only (accumulate_rpe), for a convention whose APE and MPE
# statistics are not asked.


@njit(cache=True)
def column_cumulative(e: np.ndarray, j: int, half_dt: float, col: np.ndarray, c: np.ndarray) -> None:
    """``col`` = column ``j`` of ``e`` (n, k) and ``c`` its trapezoidal cumulative integral, in one pass, as
    :func:`mbs_jitter.pointing_windows.cumulative` (``half_dt = 0.5 * dt``; a sequential sum from ``c[1]``)."""
    n = e.shape[0]
    c[0] = 0.0
    if n == 0:
        return
    prev = e[0, j]
    col[0] = prev
    if n < 2:
        return
    cur = e[1, j]
    col[1] = cur
    acc = half_dt * (cur + prev)
    c[1] = acc
    prev = cur
    for k in range(2, n):
        cur = e[k, j]
        col[k] = cur
        acc = acc + half_dt * (cur + prev)
        c[k] = acc
        prev = cur


@njit(cache=True)
def _at(c: np.ndarray, e: np.ndarray, dt: float, j: int, f: float) -> float:
    """The integral at position ``j + f`` as :func:`mbs_jitter.pointing_windows.cum_slice` forms it."""
    if f == 0.0:
        return c[j]
    return c[j] + dt * (f * e[j] + 0.5 * f * f * (e[j + 1] - e[j]))


@njit(cache=True, inline="always")
def _stat_add(x: float, mx: float, s: float, c: float) -> tuple[float, float, float]:
    """One value into a statistic's running maximum of ``|x|`` and Neumaier's compensated sum of
    ``x^2`` (sum ``s``, carried rounding error ``c``; both terms >= 0, so the larger is ``s`` when
    ``s >= x^2``): the new ``(mx, s, c)``."""
    d = abs(x)
    if d > mx:
        mx = d
    v = x * x
    t = s + v
    c += ((s - t) + v) if s >= v else ((v - t) + s)
    return mx, t, c


@njit(cache=True)
def accumulate(e: np.ndarray, first: int, mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray,
               keep: np.ndarray) -> None:
    """Add the instants ``first .. first + m - 1`` (APE ``e[first + r]``, ``mpe[r]``, ``rpe[r]``, m = len(mpe))
    to ``stats`` and write |MPE|, |RPE| to ``keep`` (2, .) when it has m columns. The sums of squares are
    Neumaier's compensated sums (the rounding error of each addition carried beside the sum), held in
    registers over the pass (the sum and the square are >= 0: the test of Neumaier's larger term is
    ``s >= v``)."""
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
        mx_a, s_a, c_a = _stat_add(e[first + r], mx_a, s_a, c_a)
        mx_m, s_m, c_m = _stat_add(mpe[r], mx_m, s_m, c_m)
        mx_r, s_r, c_r = _stat_add(rpe[r], mx_r, s_r, c_r)
        if store:
            keep[0, r] = abs(mpe[r])
            keep[1, r] = abs(rpe[r])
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
def accumulate_rpe(rpe: np.ndarray, stats: np.ndarray) -> None:
    """The RPE's rows of ``stats`` only (max |RPE|, sum RPE^2 and its compensation: rows 2, 5, 8), as
    :func:`accumulate` forms them (a convention whose APE and MPE statistics are not asked)."""
    mx = stats[2]
    s = stats[5]
    cm = stats[8]
    for r in range(rpe.shape[0]):
        mx, s, cm = _stat_add(rpe[r], mx, s, cm)
    stats[2] = mx
    stats[5] = s
    stats[8] = cm


@njit(cache=True)
def _add(e: np.ndarray, first: int, mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray, keep: np.ndarray,
         full: bool) -> None:
    """:func:`accumulate` when ``full``, else :func:`accumulate_rpe`."""
    if full:
        accumulate(e, first, mpe, rpe, stats, keep)
    else:
        accumulate_rpe(rpe, stats)


@njit(cache=True)
def window_means(c: np.ndarray, span: int, window: float) -> None:
    """``c[s] = (c[s + span] - c[s]) / window`` for s = 0 .. len(c) - 1 - span, in place (``c[s + span]`` is
    read before it is overwritten): the mean of the window of ``span`` steps starting at each sample
    (``window = span * dt``), the operation by which the centred, trailing and every-window means of a
    window of whole steps are formed (shared by the three); the last ``span`` values are left as they were."""
    for s in range(c.shape[0] - span):
        c[s] = (c[s + span] - c[s]) / window


@njit(cache=True)
def _step_leaf(t: np.ndarray, s: int, n: int) -> float:
    """The sum of the steps ``t[i + 1] - t[i]``, i = s .. s + n - 1 (n <= 128), as numpy's pairwise
    summation sums a block: below 8 terms in sequence, else 8 interleaved sums then the rest in sequence."""
    if n < 8:
        res = 0.0
        for i in range(s, s + n):
            res += t[i + 1] - t[i]
        return res
    r0 = t[s + 1] - t[s]
    r1 = t[s + 2] - t[s + 1]
    r2 = t[s + 3] - t[s + 2]
    r3 = t[s + 4] - t[s + 3]
    r4 = t[s + 5] - t[s + 4]
    r5 = t[s + 6] - t[s + 5]
    r6 = t[s + 7] - t[s + 6]
    r7 = t[s + 8] - t[s + 7]
    i = 8
    while i < n - n % 8:
        k = s + i
        r0 += t[k + 1] - t[k]
        r1 += t[k + 2] - t[k + 1]
        r2 += t[k + 3] - t[k + 2]
        r3 += t[k + 4] - t[k + 3]
        r4 += t[k + 5] - t[k + 4]
        r5 += t[k + 6] - t[k + 5]
        r6 += t[k + 7] - t[k + 6]
        r7 += t[k + 8] - t[k + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += t[s + i + 1] - t[s + i]
        i += 1
    return res


@njit(cache=True)
def _step_sum(t: np.ndarray, n: int) -> float:
    """The sum of the n steps ``t[i + 1] - t[i]`` by numpy's pairwise summation (that of ``numpy.add.reduce``
    on a contiguous double array): a block of at most 128 terms by :func:`_step_leaf`, a longer run as the
    sum of its two halves, the first a multiple of 8. The tree walked with an explicit stack (a cached
    compiled function must not call itself), each node's sum formed as the halves' in the same order."""
    st_s = np.empty(128, np.int64)
    st_n = np.empty(128, np.int64)
    st_p = np.empty(128, np.int64)
    vals = np.empty(128)
    sp = 0
    vp = 0
    st_s[0] = 0
    st_n[0] = n
    st_p[0] = 0
    sp = 1
    while sp > 0:
        s = st_s[sp - 1]
        m = st_n[sp - 1]
        if m <= 128:
            sp -= 1
            vals[vp] = _step_leaf(t, s, m)
            vp += 1
            continue
        half = m // 2
        half -= half % 8
        ph = st_p[sp - 1]
        if ph == 0:  # the first half
            st_p[sp - 1] = 1
            st_s[sp] = s
            st_n[sp] = half
            st_p[sp] = 0
            sp += 1
        elif ph == 1:  # the second half
            st_p[sp - 1] = 2
            st_s[sp] = s + half
            st_n[sp] = m - half
            st_p[sp] = 0
            sp += 1
        else:  # both done: their sum
            sp -= 1
            vals[vp - 2] = vals[vp - 2] + vals[vp - 1]
            vp -= 1
    return vals[0]


@njit(cache=True)
def record_checks(t: np.ndarray, e: np.ndarray) -> tuple[bool, float, float]:
    """Whether every value of ``t`` (n,) and ``e`` (n, k) is finite, the mean step ``dt`` (the value of
    ``numpy.diff(t).mean()`` to the last bit, without the array of steps: :func:`_step_sum`) and the largest
    ``|t[i + 1] - t[i] - dt|``; no temporary arrays."""
    finite = True
    for i in range(t.shape[0]):
        if not np.isfinite(t[i]):
            finite = False
        for j in range(e.shape[1]):
            if not np.isfinite(e[i, j]):
                finite = False
    n = t.shape[0] - 1
    dt = _step_sum(t, n) / n
    dev = 0.0
    for i in range(n):
        d = abs((t[i + 1] - t[i]) - dt)
        if d > dev:
            dev = d
    return finite, dt, dev


@njit(cache=True)
def lagged_from_means(means: np.ndarray, e: np.ndarray, first: int, m: int, j_lo: int, mpe: np.ndarray,
                      rpe: np.ndarray, stats: np.ndarray, keep: np.ndarray, full: bool) -> None:
    """:func:`lagged_statistics` for a window of whole steps with whole ends: the mean at instant
    ``first + i`` is ``means[j_lo + i]`` (:func:`window_means`, the same value); the RPE-only sums
    without work arrays."""
    if not full:
        mx = stats[2]
        s = stats[5]
        cm = stats[8]
        for i in range(m):
            mx, s, cm = _stat_add(e[first + i] - means[j_lo + i], mx, s, cm)
        stats[2] = mx
        stats[5] = s
        stats[8] = cm
        return
    store = keep.shape[1] == m
    b = mpe.shape[0]
    for o in range(0, m, b):
        mb = min(b, m - o)
        for i in range(mb):
            mpe[i] = means[j_lo + o + i]
            rpe[i] = e[first + o + i] - mpe[i]
        accumulate(e, first + o, mpe[:mb], rpe[:mb], stats, keep[:, o:o + mb] if store else keep[:, 0:0])


@njit(cache=True)
def lagged_statistics(c: np.ndarray, e: np.ndarray, dt: float, window: float, first: int, m: int, j_up: int,
                      f_up: float, j_lo: int, f_lo: float, mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray,
                      keep: np.ndarray, full: bool) -> None:
    """Centred or trailing windows (:func:`mbs_jitter.pointing_windows._lagged_mean`): at instant
    ``first + i`` the mean ``(I(j_up + i + f_up) - I(j_lo + i + f_lo)) / window``, the RPE ``e - mean``.

    The instants in blocks of ``len(mpe)`` (``mpe``, ``rpe``: work arrays of one block, reused: the block
    stays in cache), each block's MPE and RPE formed then added to ``stats`` in the instants' order (the
    same values and sums as in one block of m)."""
    store = keep.shape[1] == m
    b = mpe.shape[0]
    whole = f_up == 0.0 and f_lo == 0.0
    for o in range(0, m, b):
        mb = min(b, m - o)
        if whole:
            for i in range(mb):
                mpe[i] = (c[j_up + o + i] - c[j_lo + o + i]) / window
        else:
            for i in range(mb):
                mpe[i] = (_at(c, e, dt, j_up + o + i, f_up) - _at(c, e, dt, j_lo + o + i, f_lo)) / window
        for i in range(mb):
            rpe[i] = e[first + o + i] - mpe[i]
        _add(e, first + o, mpe[:mb], rpe[:mb], stats, keep[:, o:o + mb] if store else keep[:, 0:0], full)


@njit(cache=True)
def _window_of(i: int, settle_pos: float, w_pos: float, n_win: int) -> int:
    """The disjoint window of instant ``i`` (clipped to the windows), as :func:`mbs_jitter.pointing_windows.disjoint`."""
    w = int(np.floor((i - settle_pos) / w_pos + 1e-9))
    if w < 0:
        return 0
    if w > n_win - 1:
        return n_win - 1
    return w


@njit(cache=True)
def disjoint_means(c: np.ndarray, e: np.ndarray, dt: float, window: float, edges: np.ndarray,
                   means: np.ndarray) -> None:
    """The disjoint windows' means from the integral at the ``edges`` (as ``cum_at``) into ``means``
    (the number of windows)."""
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


@njit(cache=True)
def disjoint_statistics(c: np.ndarray, e: np.ndarray, dt: float, window: float, edges: np.ndarray,
                        settle_pos: float, w_pos: float, first: int, last: int, means: np.ndarray,
                        mpe: np.ndarray, rpe: np.ndarray, stats: np.ndarray, keep: np.ndarray, full: bool) -> None:
    """Disjoint windows (:func:`mbs_jitter.pointing_windows.disjoint`): the window means from the integral at
    the ``edges`` (as ``cum_at``), each instant ``first .. last`` in its window ``floor((i - settle_pos) / w_pos
    + 1e-9)`` (clipped to the windows).

    That window index does not decrease with ``i`` (each operation is monotone), so the instants fall in
    runs of one window: each run's end is found by evaluating the same expression about its predicted
    position, and the run's MPE and RPE are formed without a division per instant. The instants are
    added to ``stats`` in blocks of ``len(mpe)`` in their order (``means``: at least the number of
    windows), formed by :func:`disjoint_means` unless ``c`` is empty (then ``means`` holds them)."""
    n_win = edges.shape[0] - 1
    if c.shape[0] > 0:
        disjoint_means(c, e, dt, window, edges, means)
    m = last - first + 1
    store = keep.shape[1] == m
    b = mpe.shape[0]
    fill = 0  # instants held in the block
    done = first  # first instant of the block
    i = first
    while i <= last:
        w = _window_of(i, settle_pos, w_pos, n_win)
        if w == n_win - 1:
            p = last + 1
        else:  # p: the first instant of a later window
            p = int(np.ceil(settle_pos + (w + 1) * w_pos))
            if p < i + 1:
                p = i + 1
            elif p > last + 1:
                p = last + 1
            while p > i + 1 and _window_of(p - 1, settle_pos, w_pos, n_win) > w:
                p -= 1
            while p <= last and _window_of(p, settle_pos, w_pos, n_win) <= w:
                p += 1
        mean = means[w]
        while i < p:  # the run i .. p - 1, in blocks
            q = min(p, i + b - fill)
            for r in range(i, q):
                mpe[fill + r - i] = mean
                rpe[fill + r - i] = e[r] - mean
            fill += q - i
            i = q
            if fill == b or i > last:
                o = done - first
                _add(e, done, mpe[:fill], rpe[:fill], stats, keep[:, o:o + fill] if store else keep[:, 0:0], full)
                done += fill
                fill = 0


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
def _extremes_at(x: float, m_hi: float, m_lo: float, out_mpe: np.ndarray, out_rpe: np.ndarray, r: int) -> None:
    """The signed RPE and MPE of an instant of value ``x`` from the largest and smallest window means."""
    up = x - m_lo
    down = m_hi - x
    out_rpe[r] = up if up >= down else -down
    out_mpe[r] = m_hi if abs(m_hi) >= abs(m_lo) else m_lo


@njit(cache=True)
def _whole_runs(x: np.ndarray, h_hi: np.ndarray, g_hi: np.ndarray, h_lo: np.ndarray, g_lo: np.ndarray,
                out_mpe: np.ndarray, out_rpe: np.ndarray) -> None:
    """Instants whose windows are a whole run: the extremes ``max(h_hi[k], g_hi[k])``, ``min(h_lo[k], g_lo[k])``
    (suffix of a block, prefix of the next, aligned by the caller), then the signed RPE and MPE."""
    for k in range(x.shape[0]):
        a = h_hi[k]
        b = g_hi[k]
        m_hi = a if a >= b else b
        a = h_lo[k]
        b = g_lo[k]
        m_lo = a if a <= b else b
        up = x[k] - m_lo
        down = m_hi - x[k]
        out_rpe[k] = up if up >= down else -down
        out_mpe[k] = m_hi if abs(m_hi) >= abs(m_lo) else m_lo


@njit(cache=True)
def every_window_statistics(c: np.ndarray, e: np.ndarray, dt: float, window: float, s_first: int, s_last: int,
                            i0: int, j_last: int, span: int, frac: float, means: np.ndarray, out_mpe: np.ndarray,
                            out_rpe: np.ndarray, work: np.ndarray, stats: np.ndarray, keep: np.ndarray,
                            full: bool, pre: np.ndarray) -> None:
    """Every window (:func:`mbs_jitter.pointing_windows.every_window`): the means of the windows starting at
    ``s_first .. s_last``, their sliding extremes (van Herk and Gil-Werman's blocks of ``L = span + 1``
    means, as :func:`sliding_extremes_blocks`), then the statistics of the instants ``i0 .. j_last``.

    In chunks of ``B = len(means) // L - 1`` blocks: the means, block prefix and suffix extremes of blocks
    ``b0 .. b0 + B`` (one block ahead, recomputed by the next chunk with the same operations), then the
    instants whose first window lies in blocks ``b0 .. b0 + B - 1``; every instant's extremes are those of
    :func:`sliding_extremes_blocks` on the whole record, to the last bit, and the instants enter ``stats``
    in their order. ``means``, ``out_mpe``, ``out_rpe`` and the rows of ``work`` (4, .): at least ``2 L``
    values, the same length. ``pre``: the means of :func:`window_means` when ``frac`` is 0 (read, not
    formed again), else empty."""
    m = s_last - s_first + 1
    big = span + 1
    n_blocks = (m + big - 1) // big
    cap = means.shape[0] // big - 1
    n_inst = j_last - i0 + 1
    store = keep.shape[1] == n_inst
    g_hi = work[0]
    h_hi = work[1]
    g_lo = work[2]
    h_lo = work[3]
    off = i0 - s_first - span  # the first window of instant i0 + r: r + off
    r0 = 0
    b0 = 0
    while r0 < n_inst:
        b1 = min(b0 + cap, n_blocks)
        base = b0 * big
        top = min((b1 + 1) * big, m)  # the means held: base .. top - 1
        if pre.shape[0] > 0:
            for q in range(base, top):
                means[q - base] = pre[s_first + q]
        else:
            for q in range(base, top):
                end = _at(c, e, dt, s_first + span + q, frac) if frac > 0.0 else c[s_first + span + q]
                means[q - base] = (end - c[s_first + q]) / window
        for q0 in range(base, top, big):
            q1 = min(q0 + big, m)
            hi = means[q0 - base]
            lo = hi
            for q in range(q0 - base, q1 - base):
                v = means[q]
                hi = v if v > hi else hi
                lo = v if v < lo else lo
                g_hi[q] = hi
                g_lo[q] = lo
            hi = means[q1 - 1 - base]
            lo = hi
            for q in range(q1 - 1 - base, q0 - 1 - base, -1):
                v = means[q]
                hi = v if v > hi else hi
                lo = v if v < lo else lo
                h_hi[q] = hi
                h_lo[q] = lo
        r1 = n_inst if b1 == n_blocks else min(n_inst, b1 * big - off)
        # the instants of the chunk in three runs: the first window in the first block (q_lo <= 0), a
        # whole run of windows (block suffix and next block prefix), the runs cut by the last window
        ra = min(r1, max(r0, 1 - off))
        rb = min(r1, max(ra, m - span - off))
        for r in range(r0, ra):
            q_hi = min(i0 + r - s_first, m - 1)
            _extremes_at(e[i0 + r], g_hi[q_hi - base], g_lo[q_hi - base], out_mpe, out_rpe, r - r0)
        if rb > ra:  # contiguous views: the loop index alone, no wrap-around of negative indices
            k0 = ra + off - base
            _whole_runs(e[i0 + ra: i0 + rb], h_hi[k0:], g_hi[k0 + span:], h_lo[k0:], g_lo[k0 + span:],
                        out_mpe[ra - r0: rb - r0], out_rpe[ra - r0: rb - r0])
        for r in range(rb, r1):
            q_hi = i0 + r - s_first
            q_lo = q_hi - span
            if q_hi > m - 1:
                q_hi = m - 1
            m_hi = h_hi[q_lo - base] if (m - 1) // big == q_lo // big else max(h_hi[q_lo - base], g_hi[q_hi - base])
            m_lo = h_lo[q_lo - base] if (m - 1) // big == q_lo // big else min(h_lo[q_lo - base], g_lo[q_hi - base])
            _extremes_at(e[i0 + r], m_hi, m_lo, out_mpe, out_rpe, r - r0)
        cnt = r1 - r0
        _add(e, i0 + r0, out_mpe[:cnt], out_rpe[:cnt], stats, keep[:, r0:r1] if store else keep[:, 0:0], full)
        r0 = r1
        b0 = b1
