"""Window algorithms of the pointing metrics (the array tier of :mod:`mbs_jitter.pointing`).

Plain arrays in, arrays out; the checks and the labelled results are in
:mod:`mbs_jitter.pointing`. ``e`` is the (n, k) sampled error, ``dt`` its step [s], ``c`` its
trapezoidal cumulative integral at the samples (:func:`cumulative`). The window integral treats
the error as piecewise linear between samples and is exact at fractional window edges; every
algorithm is O(n) per column (cumulative sums, and for ``"all"`` the sliding maximum and minimum
of the window means by monotone queues in a numba kernel, :mod:`mbs_jitter._kernels.windows`), with no
per-sample Python loop.

Each function returns the sample indices ``idx`` of the instants that enter the statistics and
the MPE (and, for ``"all"``, the RPE) at those instants; ``i0`` is the first sample at or after
the settling time. :func:`convention_statistics` gives the statistics of every convention with the
same arithmetic per instant in compiled passes, without the (n, k) histories.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np

from mbs_jitter._kernels.windows import (column_cumulative, disjoint_statistics, every_window_statistics,
                                        disjoint_means, lagged_from_means, lagged_statistics, sliding_extremes,
                                        window_means)

__all__ = ["cumulative", "cum_at", "cum_slice", "snap", "centred", "trailing", "disjoint", "every_window",
           "ConventionPass", "convention_statistics", "percentiles_of"]


def cumulative(e: np.ndarray, dt: float) -> np.ndarray:
    """Trapezoidal cumulative integral of ``e`` (n, k) at the samples, (n, k) [rad s].

    Parameters
    ----------
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.

    Returns
    -------
    ndarray, shape (n, k)
        the integral from t[0] at each sample, rad s.
    """
    c = np.zeros_like(e)
    np.cumsum(0.5 * dt * (e[1:] + e[:-1]), axis=0, out=c[1:])
    return c


def cum_at(c: np.ndarray, e: np.ndarray, dt: float, pos: np.ndarray) -> np.ndarray:
    """Exact integral of the piecewise-linear error from t[0] to t[0] + pos * dt.

    ``pos`` (m,) are fractional sample positions in [0, n - 1].

    Parameters
    ----------
    c : ndarray, shape (n, k)
        the cumulative integral of ``e`` (:func:`cumulative`), rad s.
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    pos : ndarray, shape (m,)
        fractional sample positions in [0, n - 1].

    Returns
    -------
    ndarray, shape (m, k)
        the integral at each position, rad s.
    """
    n = e.shape[0]
    j = np.floor(pos).astype(np.int64)
    j = np.clip(j, 0, n - 1)
    f = (pos - j)[:, None]
    j1 = np.minimum(j + 1, n - 1)
    return c[j] + dt * (f * e[j] + 0.5 * f * f * (e[j1] - e[j]))


def cum_slice(c: np.ndarray, e: np.ndarray, dt: float, j0: int, m: int, frac: float) -> np.ndarray:
    """As :func:`cum_at` at positions ``j0 + i + frac`` for i in range(m) (contiguous, 0 <= frac < 1).

    Parameters
    ----------
    c : ndarray, shape (n, k)
        the cumulative integral of ``e`` (:func:`cumulative`), rad s.
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    j0 : int
        the first whole position.
    m : int
        the number of positions.
    frac : float
        the fractional part of every position, in [0, 1[.

    Returns
    -------
    ndarray, shape (m, k)
        the integral at each position, rad s.
    """
    base = c[j0 : j0 + m]
    if frac == 0.0:
        return base
    ej = e[j0 : j0 + m]
    return base + dt * (frac * ej + 0.5 * frac * frac * (e[j0 + 1 : j0 + m + 1] - ej))


def snap(x: float) -> float:
    """Round to the nearest integer when within floating-point noise of it.

    Parameters
    ----------
    x : float
        the value.

    Returns
    -------
    float
        the nearest integer when ``x`` is within noise of it, else ``x``.
    """
    r = round(x)
    return float(r) if abs(x - r) < 1e-9 * max(1.0, abs(x)) else x


def _lagged_mean(c: np.ndarray, e: np.ndarray, dt: float, window: float, first: int, m: int,
                 lead: float) -> np.ndarray:
    """Means over ``[t_j - (window - lead), t_j + lead]`` for j = first .. first + m - 1 (positions in samples)."""
    w_pos = window / dt
    hi_off = int(np.floor(lead))
    lo = snap(w_pos - lead)
    lo_off = int(np.ceil(lo))
    upper = cum_slice(c, e, dt, first + hi_off, m, lead - hi_off)
    lower = cum_slice(c, e, dt, first - lo_off, m, lo_off - lo)
    return (upper - lower) / window


def centred(c: np.ndarray, e: np.ndarray, dt: float, window: float, i0: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Window ``[t - Delta t / 2, t + Delta t / 2]`` of each sample ``t``; None when no window fits.

    Parameters
    ----------
    c : ndarray, shape (n, k)
        the cumulative integral of ``e`` (:func:`cumulative`), rad s.
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    window : float
        the window Delta t, s.
    i0 : int
        the first sample at or after the settling time.

    Returns
    -------
    tuple[ndarray, ndarray] or None
        ``idx`` (m,) and the MPE (m, k) at those instants, rad; None when no window fits.
    """
    n = e.shape[0]
    h = snap(0.5 * window / dt)
    lo_off, hi_off = int(np.ceil(h)), int(np.floor(h))
    first = max(i0, lo_off)
    last = n - 1 - hi_off - (1 if h != hi_off else 0)
    if last < first:
        return None
    idx = np.arange(first, last + 1)
    return idx, _lagged_mean(c, e, dt, window, first, idx.size, h)


def trailing(c: np.ndarray, e: np.ndarray, dt: float, window: float, i0: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Window ``[t - Delta t, t]`` ending at each sample ``t`` (an on-board moving average); None when none fits.

    Parameters
    ----------
    c : ndarray, shape (n, k)
        the cumulative integral of ``e`` (:func:`cumulative`), rad s.
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    window : float
        the window Delta t, s.
    i0 : int
        the first sample at or after the settling time.

    Returns
    -------
    tuple[ndarray, ndarray] or None
        ``idx`` (m,) and the MPE (m, k) at those instants, rad; None when no window fits.
    """
    n = e.shape[0]
    first = max(i0, int(np.ceil(snap(window / dt))))
    if n - 1 < first:
        return None
    idx = np.arange(first, n)
    return idx, _lagged_mean(c, e, dt, window, first, idx.size, 0.0)


def disjoint(c: np.ndarray, e: np.ndarray, dt: float, window: float, settle: float
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Consecutive windows from the settling time ``settle`` [s after t[0]]; returns ``idx, mpe, window_index``.

    Parameters
    ----------
    c : ndarray, shape (n, k)
        the cumulative integral of ``e`` (:func:`cumulative`), rad s.
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    window : float
        the window Delta t, s.
    settle : float
        the settling time, s after t[0].

    Returns
    -------
    tuple[ndarray, ndarray, ndarray] or None
        ``idx`` (m,), the MPE (m, k) (the mean of each instant's window, rad) and the window
        index (m,) of each instant; None when no whole window fits.
    """
    n = e.shape[0]
    duration = (n - 1) * dt
    w_pos = window / dt
    n_win = int(np.floor(snap((duration - settle) / window)))
    if n_win < 1:
        return None
    edges = settle / dt + w_pos * np.arange(n_win + 1)
    edges[-1] = min(edges[-1], n - 1.0)
    means = np.diff(cum_at(c, e, dt, edges), axis=0) / window
    first = int(np.ceil(snap(settle / dt)))
    last = int(np.ceil(snap(edges[-1]))) - 1
    idx = np.arange(first, last + 1)
    win = np.floor((idx - settle / dt) / w_pos + 1e-9).astype(np.int64)
    win = np.clip(win, 0, n_win - 1)
    return idx, means[win], win


def every_window(c: np.ndarray, e: np.ndarray, dt: float, window: float, i0: int
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Every window ``[t_i, t_i + Delta t]`` starting at a sample, every sample instant in it.

    The windows are those inside the record that contain a sample at or after ``i0``; the
    instants are the samples at or after ``i0``. For an instant ``t_j`` the windows that contain
    it start at samples ``j - L + 1 .. j`` (``L = floor(Delta t / dt) + 1``), so

    - ``|RPE(t_j)| = max over those windows of |e_j - mean| = max(e_j - min mean, max mean - e_j)``,
      signed as ``e_j`` minus the deciding mean;
    - ``MPE(t_j)`` = the mean of largest magnitude over those windows (signed).

    ``max_j |RPE(t_j)|`` is then the maximum over every window and every sample in it of
    ``|e - window mean|`` (the two maxima commute). The sliding maximum and minimum of the
    window means (monotone queues, compiled) make it O(n) per column.

    Parameters
    ----------
    c : ndarray, shape (n, k)
        the cumulative integral of ``e`` (:func:`cumulative`), rad s.
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    window : float
        the window Delta t, s.
    i0 : int
        the first sample at or after the settling time.

    Returns
    -------
    tuple[ndarray, ndarray, ndarray] or None
        ``idx, mpe, rpe`` or None when no window fits.
    """
    n = e.shape[0]
    w_pos = snap(window / dt)
    s_last = int(np.floor(snap(n - 1 - w_pos)))  # last start whose window ends inside the record
    s_first = max(0, int(np.ceil(snap(i0 - w_pos))))  # first start whose window reaches i0
    span = int(np.floor(w_pos))
    j_last = min(n - 1, s_last + span)
    if s_last < 0 or j_last < i0 or s_first > s_last:
        return None
    m_starts = s_last - s_first + 1
    frac = w_pos - span
    ends = cum_slice(c, e, dt, s_first + span, m_starts, frac) if frac > 0.0 else c[s_first + span: s_last + span + 1]
    # per column on contiguous rows (the (n, k) arrays are C-ordered: a column is strided)
    means = np.ascontiguousarray(((ends - c[s_first: s_last + 1]) / window).T)
    e_t = np.ascontiguousarray(e[i0: j_last + 1].T)
    k = e.shape[1]
    out_mpe = np.empty((k, j_last - i0 + 1))
    out_rpe = np.empty((k, j_last - i0 + 1))
    for col in range(k):
        sliding_extremes(e_t[col], means[col], s_first, s_last, i0, span, out_mpe[col], out_rpe[col])
    return np.arange(i0, j_last + 1), out_mpe.T, out_rpe.T


# ----------------------------------------------------------------------------- every convention, one pass each


@dataclass(frozen=True)
class ConventionPass:
    """The statistics of one convention's metrics over a record, from :func:`convention_statistics`.

    Attributes
    ----------
    first, last : int
        the first and last sample index of the instants that enter the statistics.
    max_abs : ndarray, shape (3, k)
        max |APE|, |MPE|, |RPE| per column, rad (the APE and MPE rows NaN when only the RPE was asked).
    sum_sq : ndarray, shape (3, k)
        sums of APE^2, MPE^2, RPE^2 per column over the instants (compensated running sums), rad^2 (the
        APE and MPE rows NaN when only the RPE was asked).
    percentiles : ndarray, shape (3, p, k), or None
        the percentiles of |APE|, |MPE|, |RPE| per column (those asked, ``numpy.percentile``'s values by
        :func:`percentiles_of`), or None.
    """

    first: int
    last: int
    max_abs: np.ndarray
    sum_sq: np.ndarray
    percentiles: np.ndarray | None

    @property
    def n(self) -> int:
        """The number of instants."""
        return self.last - self.first + 1


_WORK = threading.local()


def _work(name: str, shape: tuple[int, ...]) -> np.ndarray:
    """A float64 work array of ``shape`` (contents undefined) from the thread's arrays of the previous calls.

    The arrays of the record's length (the integral, the column, the kept |MPE| and |RPE|) are kept per
    thread between calls of :func:`convention_statistics`, each grown to the longest record seen, so that
    case after case (a campaign's worker, a budget's sweep) reuses memory already mapped: a fresh array is
    mapped and zeroed by the system at its first touch (on the 5e6-sample budget record, 150 MB, up to
    0.5 s). They are held until the thread ends: about 32 bytes per sample of the longest record.
    """
    arrays = getattr(_WORK, "arrays", None)
    if arrays is None:
        arrays = _WORK.arrays = {}
    size = int(np.prod(shape))
    a = arrays.get(name)
    if a is None or a.size < size:
        arrays[name] = a = np.empty(size)
    return a[:size].reshape(shape)


#: instants per block of the compiled passes of :func:`convention_statistics` (their work arrays stay in cache)
_BLOCK = 4096


def convention_statistics(e: np.ndarray, dt: float, window: float, settle: float, conventions: tuple[str, ...],
                          keep: str | None = None, percentiles: tuple[float, ...] = (),
                          rpe_only: tuple[str, ...] = ()) -> dict[str, ConventionPass | None]:
    """Maxima and sums of squares of APE, MPE and RPE under each convention, without their histories as arrays.

    Per column one cumulative integral (with the column's copy, one pass), then one compiled pass per
    convention over the instants (:mod:`mbs_jitter._kernels.windows`), in blocks of ``_BLOCK`` instants
    whose work arrays stay in cache: the window mean, MPE and RPE of every instant are formed with the
    arithmetic of :func:`centred`, :func:`trailing`, :func:`disjoint` and :func:`every_window`, so the maxima
    equal those of the histories to the last bit, and they enter the sums in the instants' order.

    Parameters
    ----------
    e : ndarray, shape (n, k)
        the sampled error, rad.
    dt : float
        the step, s.
    window : float
        the window Delta t, s.
    settle : float
        the settling time, s after t[0].
    conventions : tuple of str
        the conventions (of ``all``, ``centred``, ``trailing``, ``disjoint``).
    keep : str or None, optional
        the convention whose |APE|, |MPE|, |RPE| percentiles are computed (its instants' |MPE| and |RPE|
        held per column only while their percentiles are taken, |APE| from the column).
    percentiles : tuple of float, optional
        the percentiles [0, 100] of ``keep``.
    rpe_only : tuple of str, optional
        conventions (not ``keep``) of which only the RPE's statistics are formed: their APE and MPE rows
        of ``max_abs`` and ``sum_sq`` are NaN.

    Returns
    -------
    dict
        convention -> :class:`ConventionPass`, or None when no window fits (as the array functions).
    """
    n, k = e.shape
    if keep is not None and keep in rpe_only:
        raise ValueError(f"the convention {keep!r} of the percentiles needs its APE and MPE statistics")
    i0 = int(np.ceil(snap(settle / dt)))
    plans: dict[str, tuple | None] = {}
    for conv in conventions:
        if conv == "centred":
            h = snap(0.5 * window / dt)
            lo_off, hi_off = int(np.ceil(h)), int(np.floor(h))
            first = max(i0, lo_off)
            last = n - 1 - hi_off - (1 if h != hi_off else 0)
            plans[conv] = None if last < first else ("lagged", first, last, *_lag_plan(window / dt, first, h))
        elif conv == "trailing":
            first = max(i0, int(np.ceil(snap(window / dt))))
            plans[conv] = None if n - 1 < first else ("lagged", first, n - 1, *_lag_plan(window / dt, first, 0.0))
        elif conv == "disjoint":
            duration = (n - 1) * dt
            w_pos = window / dt
            n_win = int(np.floor(snap((duration - settle) / window)))
            if n_win < 1:
                plans[conv] = None
                continue
            edges = settle / dt + w_pos * np.arange(n_win + 1)
            edges[-1] = min(edges[-1], n - 1.0)
            first = int(np.ceil(snap(settle / dt)))
            last = int(np.ceil(snap(edges[-1]))) - 1
            plans[conv] = ("disjoint", first, last, np.ascontiguousarray(edges), settle / dt, w_pos)
        elif conv == "all":
            w_pos = snap(window / dt)
            s_last = int(np.floor(snap(n - 1 - w_pos)))
            s_first = max(0, int(np.ceil(snap(i0 - w_pos))))
            span = int(np.floor(w_pos))
            j_last = min(n - 1, s_last + span)
            if s_last < 0 or j_last < i0 or s_first > s_last:
                plans[conv] = None
            else:
                plans[conv] = ("all", i0, j_last, s_first, s_last, span, w_pos - span)
        else:
            raise ValueError(f"unknown convention {conv!r}")
    out: dict[str, ConventionPass | None] = {}
    stats = {c: np.zeros((k, 9)) for c, p in plans.items() if p is not None}
    kept = None
    pct = None
    if keep is not None and plans.get(keep) is not None and percentiles:
        pk = plans[keep]
        kept = _work("kept", (2, pk[2] - pk[1] + 1))  # |MPE|, |RPE| (every value written by the pass); |APE|
        # from the column, in c once it is free
        pct = np.zeros((3, len(percentiles), k))
    c = _work("c", (n,))
    col = _work("col", (n,))
    # work arrays of one block of instants (in cache), not of the record: the passes run in blocks
    plan_all = plans.get("all")
    big = plan_all[5] + 1 if plan_all is not None else 1
    size = max(_BLOCK, (max(1, _BLOCK // big) + 1) * big)
    out_mpe = np.empty(size)
    out_rpe = np.empty(size)
    means = np.empty(size)
    plan_dis = plans.get("disjoint")
    win_means = np.empty(plan_dis[3].shape[0] - 1 if plan_dis is not None else 0)
    none = np.zeros((3, 0))
    work = np.empty((4, size)) if plan_all is not None else np.empty((4, 0))
    # a window of whole steps with whole ends: the centred, trailing and every-window means are the same
    # numbers (c[s + span] - c[s]) / window, formed once per column (window_means) and read by each pass
    span_w = int(round(window / dt))
    whole = {conv: abs(window / dt - span_w) < 1e-9 * max(1.0, span_w) and 0 < span_w < n and
             (plan[0] == "lagged" and plan[4] == 0.0 and plan[6] == 0.0 and plan[3] - plan[5] == span_w
              or plan[0] == "all" and plan[6] == 0.0 and plan[5] == span_w)
             for conv, plan in plans.items() if plan is not None and plan[0] != "disjoint"}
    # (in place: c then holds the means, the disjoint windows' means taken from it before)
    in_place = any(whole.values()) and all(whole.values())
    shared = c if in_place else np.empty(n) if any(whole.values()) else np.empty(0)
    empty = np.empty(0)
    for j in range(k):
        column_cumulative(e, j, 0.5 * dt, col, c)
        if plan_dis is not None:
            disjoint_means(c, col, dt, window, plan_dis[3], win_means)
        if shared.shape[0]:
            if shared is not c:
                shared[:] = c
            window_means(shared, span_w, window)
        for conv, plan in plans.items():
            if plan is None:
                continue
            st = stats[conv][j]
            kp = kept if (kept is not None and conv == keep) else none
            full = conv not in rpe_only
            if plan[0] == "lagged" and whole[conv]:
                _, first, last, j_up, f_up, j_lo, f_lo = plan
                lagged_from_means(shared, col, first, last - first + 1, j_lo, out_mpe[:_BLOCK], out_rpe[:_BLOCK],
                                  st, kp, full)
            elif plan[0] == "lagged":
                _, first, last, j_up, f_up, j_lo, f_lo = plan
                lagged_statistics(c, col, dt, window, first, last - first + 1, j_up, f_up, j_lo, f_lo,
                                  out_mpe[:_BLOCK], out_rpe[:_BLOCK], st, kp, full)
            elif plan[0] == "disjoint":
                _, first, last, edges, settle_pos, w_pos = plan
                disjoint_statistics(empty, col, dt, window, edges, settle_pos, w_pos, first, last, win_means,
                                    out_mpe[:_BLOCK], out_rpe[:_BLOCK], st, kp, full)
            else:
                _, first, last, s_first, s_last, span, frac = plan
                every_window_statistics(c, col, dt, window, s_first, s_last, first, last, span, frac, means,
                                        out_mpe, out_rpe, work, st, kp, full, shared if whole[conv] else none[0])
            if kp is kept and pct is not None:
                for r in (1, 2):
                    pct[r, :, j] = percentiles_of(kept[r - 1], percentiles, float(st[r]))
        if pct is not None:  # the passes of the column done: c is free for |APE| at the kept instants
            pk = plans[keep]
            ape = c[: pk[2] - pk[1] + 1]
            np.abs(col[pk[1]: pk[2] + 1], out=ape)
            pct[0, :, j] = percentiles_of(ape, percentiles, float(stats[keep][j][0]))
    for conv, plan in plans.items():
        if plan is None:
            out[conv] = None
            continue
        st = stats[conv]
        if conv in rpe_only:
            st[:, [0, 1, 3, 4]] = np.nan
        out[conv] = ConventionPass(first=plan[1], last=plan[2], max_abs=np.ascontiguousarray(st[:, :3].T),
                                   sum_sq=np.ascontiguousarray((st[:, 3:6] + st[:, 6:9]).T),
                                   percentiles=pct if conv == keep else None)
    return out


def percentiles_of(x: np.ndarray, percentiles: tuple[float, ...], largest: float) -> np.ndarray:
    """``numpy.percentile(x, percentiles)`` (its default "linear" method, to the last bit) of finite values
    ``x`` whose largest is ``largest``; ``x`` (1-D) is reordered in place.

    The same order statistics (``numpy.partition`` at the ranks either side of each virtual index
    ``(n - 1) q``, without numpy's extra ranks 0 and n - 1, which serve its NaN test: ``x`` is finite and
    its largest value known) and numpy's interpolation (``a + (b - a) g``, or ``b - (b - a)(1 - g)`` for
    ``g >= 0.5``).

    Parameters
    ----------
    x : ndarray, shape (n,)
        finite values (reordered).
    percentiles : tuple of float
        in [0, 100].
    largest : float
        ``x.max()``.

    Returns
    -------
    ndarray, shape (len(percentiles),)
        the percentiles.
    """
    n = x.shape[0]
    virtual = (n - 1) * (np.asarray(percentiles, dtype=float) / 100)
    prev = np.floor(virtual)
    nxt = prev + 1
    top = virtual >= n - 1  # numpy takes the largest value (index -1) on both sides
    prev[top] = -1
    nxt[top] = -1
    prev_i = prev.astype(np.intp)
    nxt_i = nxt.astype(np.intp)
    inside = np.unique(np.concatenate((prev_i[~top], nxt_i[~top])))
    if inside.size:
        x.partition(inside)
    a = np.where(top, largest, x[np.where(top, 0, prev_i)])
    b = np.where(top, largest, x[np.where(top, 0, nxt_i)])
    gamma = virtual - prev_i
    diff = b - a
    out = a + diff * gamma
    np.subtract(b, diff * (1 - gamma), out=out, where=gamma >= 0.5)
    return out


def _lag_plan(w_pos: float, first: int, lead: float) -> tuple[int, float, int, float]:
    """The integral positions of :func:`_lagged_mean`'s window ends: ``j_up, f_up, j_lo, f_lo``."""
    hi_off = int(np.floor(lead))
    lo = snap(w_pos - lead)
    lo_off = int(np.ceil(lo))
    return first + hi_off, lead - hi_off, first - lo_off, lo_off - lo
