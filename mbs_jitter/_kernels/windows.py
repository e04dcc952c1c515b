"""Sliding extremes of the window means: the compiled part of :func:`mbs_jitter.pointing_windows.every_window`.

Plain arrays in, arrays written in place (imports numpy and numba only); the window means, the checks and
the labelled results are in :mod:`mbs_jitter.pointing_windows` and :mod:`mbs_jitter.pointing`.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["sliding_extremes"]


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
