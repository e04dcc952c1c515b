"""Pointing error metrics: APE, MPE and RPE, in the time and frequency domains.

Definitions after the ESA pointing error engineering handbook (ESSB-HB-E-003) and
ECSS-E-ST-60-10C. ``e(t)`` is the pointing error per axis in rad and ``Delta t``
the window of the requirement (0.1 s by default):

- APE(t) = e(t);
- MPE(t) = (1 / Delta t) * integral of e over the window that contains t;
- RPE(t) = e(t) - MPE(t), over the same window.

Window conventions (the standard leaves the placement open)
-----------------------------------------------------------
``"all"`` (the default, :data:`DEFAULT_CONVENTION`)
    Every window placement ``[a, a + Delta t]`` with ``a`` at a sample, and every sample
    instant in it: the strict reading of "RPE <= X over Delta t" (it must hold for every
    window and every instant in it). The windows are those inside the record that contain
    a sample at or after the settling time; the instants are the samples at or after it.
    The history is per instant ``t``: ``|RPE(t)|`` is the largest ``|e(t) - mean|`` over the
    windows that contain ``t`` (signed as ``e(t)`` minus that window's mean) and ``MPE(t)``
    the window mean of largest magnitude over them (so ``RPE != APE - MPE`` in general:
    two different windows); ``APE(t) = e(t)``. The maximum of ``|RPE|`` is the maximum over
    every window and every instant in it, the maximum of ``|MPE|`` the largest window mean.
    When ``Delta t`` and the settling time are whole multiples of the step (and
    ``Delta t / 2`` for ``"centred"``), every window of the other conventions is one of these,
    so ``|RPE_all(t)| >= |RPE_conv(t)|`` at every instant (likewise the MPE). O(n): window
    means from the cumulative sum, then the sliding maximum and minimum of the means
    (monotone queues in a numba kernel) over the ``floor(Delta t / dt) + 1`` windows containing each sample.
``"centred"``
    A sliding window centred on every sample: MPE(t) is the mean over
    ``[t - Delta t / 2, t + Delta t / 2]``. Samples whose window leaves the record
    are dropped; the window of a sample just after the settling time may reach
    into the settling phase (the data are there). It cancels a linear trend (its
    RPE weight goes as x^4 at low frequency).
``"trailing"``
    The window ``[t - Delta t, t]`` that ends at each sample (what an on-board
    moving-average filter computes); it may reach into the settling phase.
``"disjoint"``
    Non-overlapping consecutive windows ``[t0 + k Delta t, t0 + (k + 1) Delta t)``
    starting at the end of the settling phase ``t0``; each sample belongs to one
    window; a trailing partial window is dropped. This is the handbook's
    "t uniformly distributed in the window" reading.

The window integral treats the sampled error as piecewise linear between
samples (trapezoidal rule) and is evaluated exactly at fractional window edges,
from one cumulative sum per axis: O(n) work, no per-sample Python loop
(:mod:`mbs_jitter.pointing_windows`). Statistics (maximum of the absolute value,
RMS, percentiles of the absolute value) are taken over the instants of the
history (at or after ``t[0] + settle_s``). :func:`record_metrics` gives those of one convention
and the RPE's under the others in compiled passes without the histories (the budget's cases).
:func:`window_statistics` gives the handbook's windowed statistics on disjoint
windows (per window max |e - mean| and standard deviation, then across windows).

Frequency domain (stationary errors)
------------------------------------
With ``x = omega Delta t`` and ``sinc(u) = sin(u) / u`` the metric variances are
integrals of a weight ``|F(omega)|^2`` times the error PSD. The exact weights
depend on the convention:

=========  ===================================  ==================  ===============================
metric     ``"disjoint"``, ``"all"``             ``"centred"``       ``"trailing"``
=========  ===================================  ==================  ===============================
APE        1                                    1                   1
MPE        sinc^2(x/2)                          sinc^2(x/2)         sinc^2(x/2)
RPE        1 - sinc^2(x/2)                      (1 - sinc(x/2))^2   1 - 2 sinc(x) + sinc^2(x/2)
=========  ===================================  ==================  ===============================

(the centred RPE of a sinusoid is ``(1 - sinc(x/2))`` times the sinusoid, the trailing one
``1 - exp(-j x/2) sinc(x/2)`` times it). Under ``"all"`` the weight is the statistical one,
``1 - sinc^2(x/2)`` (t uniform in the window: the mean square over every window and every
instant in it); no frequency weighting gives the ``"all"`` maximum (a maximum over windows
is not a linear filter), nor the RMS of its per-instant history, which is larger. The
rational filters of the spec (``x = s Delta t``),
``W_MPE = 2 (x + 6) / (x^2 + 6 x + 12)`` and
``W_RPE = x (x + sqrt(12)) / (x^2 + 6 x + 12)``, approximate the disjoint
("t uniform in the window") weights; :func:`rational_weight_filter` returns them
as python-control transfer functions for state-space budgets. Variances come from
a one-sided PSD (:func:`metric_variances_from_psd`), a line spectrum
(:func:`metric_variances_from_lines`) or a linear system driven by white noise
(:func:`metric_variances_from_system`: H2 norm of the filtered system, and the
exact weights by frequency integration), each with both weightings side by side.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import control
import numpy as np

from mbs_io import read_only
from mbs_jitter import pointing_windows as W
from mbs_jitter._kernels.windows import record_checks
from mbs_jitter.config.limits import CONVENTIONS, DEFAULT_CONVENTION, Convention
from mbs_jitter.errors import InputError

__all__ = [
    "PointingInputError",
    "METRICS",
    "CONVENTIONS",
    "DEFAULT_WINDOW_S",
    "DEFAULT_SETTLE_S",
    "DEFAULT_CONVENTION",
    "DEFAULT_PERCENTILES",
    "MetricAssumptions",
    "AxisStatistics",
    "MetricStatistics",
    "MetricHistories",
    "PointingMetrics",
    "FrequencyMetric",
    "FrequencyDomainMetrics",
    "metric_histories",
    "pointing_metrics",
    "rpe_by_convention",
    "record_metrics",
    "WindowStatistics",
    "window_statistics",
    "exact_weight",
    "rational_weight_filter",
    "rational_weight",
    "metric_variances_from_psd",
    "metric_variances_from_lines",
    "metric_variances_from_system",
]

Metric = Literal["APE", "MPE", "RPE"]

METRICS: tuple[str, ...] = ("APE", "MPE", "RPE")
# the window conventions (Convention, CONVENTIONS, DEFAULT_CONVENTION) are mbs_jitter.config.limits',
# shared with the [budget] table's convention field
DEFAULT_WINDOW_S = 0.1
DEFAULT_SETTLE_S = 100.0
DEFAULT_PERCENTILES: tuple[float, ...] = (50.0, 95.0, 99.0, 99.73)

#: relative tolerance on the uniformity of the time step
_DT_RTOL = 1e-6


class PointingInputError(InputError):
    """Invalid input to a pointing metric (names the argument, its value and the allowed range)."""


# ----------------------------------------------------------------------------- checks


def _check_positive(name: str, value: float) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise PointingInputError(f"{name} must be a real number, got {value!r}") from None
    if not np.isfinite(v) or v <= 0.0:
        raise PointingInputError(f"{name} must be finite and > 0, got {value!r}")
    return v


def _check_convention(convention: str) -> Convention:
    if convention not in CONVENTIONS:
        raise PointingInputError(f"convention must be one of {CONVENTIONS}, got {convention!r}")
    return convention  # type: ignore[return-value]


def _check_metric(metric: str) -> Metric:
    if metric not in METRICS:
        raise PointingInputError(f"metric must be one of {METRICS}, got {metric!r}")
    return metric  # type: ignore[return-value]


def _check_history(t_s, error_rad, axes: Sequence[str] | None) -> tuple[np.ndarray, np.ndarray, tuple[str, ...], float]:
    t = np.asarray(t_s, dtype=float)
    e = np.asarray(error_rad, dtype=float)
    if t.ndim != 1:
        raise PointingInputError(f"t_s must be 1-D, got shape {t.shape}")
    if e.ndim == 1:
        e = e[:, None]
    if e.ndim != 2 or e.shape[0] != t.shape[0]:
        raise PointingInputError(
            f"error_rad must have shape (n,) or (n, k) with n = len(t_s) = {t.shape[0]}, got {np.shape(error_rad)}"
        )
    if t.shape[0] < 3:
        raise PointingInputError(f"need at least 3 samples, got {t.shape[0]}")
    # compiled passes, no temporary of the record's size: dt is numpy.diff(t).mean() to the last bit
    finite, dt, spread = record_checks(t, e)
    if not finite:
        raise PointingInputError("t_s and error_rad must be finite (NaN or inf found)")
    if dt <= 0.0 or spread > _DT_RTOL * dt:
        steps = np.diff(t)
        raise PointingInputError(
            f"t_s must be uniformly increasing (step spread {np.ptp(steps):.3g} s around mean {dt:.6g} s, "
            f"allowed {_DT_RTOL:g} relative)"
        )
    k = e.shape[1]
    if axes is None:
        names = ("x", "y", "z")[:k] if k <= 3 else tuple(f"axis{i}" for i in range(k))
    else:
        names = tuple(str(a) for a in axes)
        if len(names) != k or len(set(names)) != k:
            raise PointingInputError(f"axes must be {k} distinct names (one per column of error_rad), got {axes!r}")
    return t, e, names, dt


# ----------------------------------------------------------------------------- results


@dataclass(frozen=True)
class MetricAssumptions:
    """What a set of pointing metrics rests on.

    Attributes
    ----------
    window_s : float
        window length Delta t, s.
    convention : str
        ``"all"`` (every window and instant), ``"centred"``, ``"trailing"`` or ``"disjoint"``.
    settle_s : float
        settling time after the first sample; statistics use ``t >= t[0] + settle_s``, s.
    dt_s : float
        sample step of the history, s.
    t_start_s, t_end_s : float
        first and last sample times entering the statistics, s.
    n_samples : int
        number of samples entering the statistics (per axis).
    integration : str
        how the window integral is evaluated.
    """

    window_s: float
    convention: str
    settle_s: float
    dt_s: float
    t_start_s: float
    t_end_s: float
    n_samples: int
    integration: str = "trapezoidal (error piecewise linear between samples), exact fractional window edges"

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            the fields by name.
        """
        return {
            "window_s": self.window_s,
            "convention": self.convention,
            "settle_s": self.settle_s,
            "dt_s": self.dt_s,
            "t_start_s": self.t_start_s,
            "t_end_s": self.t_end_s,
            "n_samples": self.n_samples,
            "integration": self.integration,
        }


@dataclass(frozen=True)
class AxisStatistics:
    """Statistics of one metric on one axis (all in rad).

    Attributes
    ----------
    max_abs_rad : float
        maximum of the absolute value.
    rms_rad : float
        root mean square.
    percentiles_rad : tuple[tuple[float, float], ...]
        ``((percent, value), ...)`` percentiles of the absolute value.
    """

    max_abs_rad: float
    rms_rad: float
    percentiles_rad: tuple[tuple[float, float], ...]

    def percentile(self, percent: float) -> float:
        """Percentile of the absolute value at ``percent`` (one of those computed), rad.

        Parameters
        ----------
        percent : float
            the percentile, one of those computed.

        Returns
        -------
        float
            its value, rad.

        Raises
        ------
        PointingInputError
            A percentile that was not computed (the message lists those that were).
        """
        for p, v in self.percentiles_rad:
            if np.isclose(p, percent, rtol=0.0, atol=1e-12):
                return v
        raise PointingInputError(
            f"percentile {percent!r} not computed; available: {[p for p, _ in self.percentiles_rad]}"
        )


@dataclass(frozen=True)
class MetricStatistics:
    """One metric (APE, MPE or RPE) on every axis; ``stats['y']`` gives an axis.

    Attributes
    ----------
    metric : str
        ``"APE"``, ``"MPE"`` or ``"RPE"``.
    axes : tuple[str, ...]
        axis names.
    per_axis : tuple[AxisStatistics, ...]
        the statistics of each axis, in the order of ``axes``.
    units : str
        ``"rad"``.
    """

    metric: str
    axes: tuple[str, ...]
    per_axis: tuple[AxisStatistics, ...]
    units: str = "rad"

    def __getitem__(self, axis: str) -> AxisStatistics:
        try:
            return self.per_axis[self.axes.index(axis)]
        except ValueError:
            raise KeyError(f"axis {axis!r} not in {self.axes}") from None

    def max_rad(self) -> dict[str, float]:
        """Maximum absolute value per axis, rad.

        Returns
        -------
        dict[str, float]
            axis -> maximum, rad.
        """
        return {a: s.max_abs_rad for a, s in zip(self.axes, self.per_axis)}

    def rms_rad(self) -> dict[str, float]:
        """RMS per axis, rad.

        Returns
        -------
        dict[str, float]
            axis -> RMS, rad.
        """
        return {a: s.rms_rad for a, s in zip(self.axes, self.per_axis)}

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            ``metric``, ``units``, ``max_rad``, ``rms_rad`` and ``percentiles_rad`` per axis.
        """
        return {
            "metric": self.metric,
            "units": self.units,
            "max_rad": self.max_rad(),
            "rms_rad": self.rms_rad(),
            "percentiles_rad": {
                a: {f"{p:g}": v for p, v in s.percentiles_rad} for a, s in zip(self.axes, self.per_axis)
            },
        }


@dataclass(frozen=True)
class MetricHistories:
    """APE, MPE and RPE time histories after settling.

    Attributes
    ----------
    t_s : ndarray, shape (m,)
        sample times, s.
    axes : tuple[str, ...]
        axis names, one per column.
    ape_rad, mpe_rad, rpe_rad : ndarray, shape (m, k)
        metric histories, rad (read-only arrays).
    assumptions : MetricAssumptions
        window, convention, settling.
    window_index : ndarray, shape (m,), or None
        index of the disjoint window of each sample (-1 for the other conventions).
    units : str
        ``"rad"``.
    """

    t_s: np.ndarray
    axes: tuple[str, ...]
    ape_rad: np.ndarray
    mpe_rad: np.ndarray
    rpe_rad: np.ndarray
    assumptions: MetricAssumptions
    window_index: np.ndarray | None = None
    units: str = "rad"

    def __post_init__(self) -> None:
        for name in ("t_s", "ape_rad", "mpe_rad", "rpe_rad"):
            object.__setattr__(self, name, read_only(np.ascontiguousarray(getattr(self, name), dtype=float)))
        win = np.full(self.t_s.size, -1, dtype=np.int64) if self.window_index is None else self.window_index
        object.__setattr__(self, "window_index", read_only(np.ascontiguousarray(win, dtype=np.int64), np.int64))

    def history(self, metric: str) -> np.ndarray:
        """The (m, k) history of ``metric`` (``"APE"``, ``"MPE"`` or ``"RPE"``), rad.

        Parameters
        ----------
        metric : {"APE", "MPE", "RPE"}
            the metric.

        Returns
        -------
        ndarray, shape (m, k)
            its history, rad.
        """
        return {"APE": self.ape_rad, "MPE": self.mpe_rad, "RPE": self.rpe_rad}[_check_metric(metric)]


@dataclass(frozen=True)
class PointingMetrics:
    """Time-domain APE, MPE and RPE statistics, with the assumptions they rest on.

    Attributes
    ----------
    ape, mpe, rpe : MetricStatistics
        the statistics of each metric.
    assumptions : MetricAssumptions
        window, convention, settling.
    units : str
        ``"rad"``.
    """

    ape: MetricStatistics
    mpe: MetricStatistics
    rpe: MetricStatistics
    assumptions: MetricAssumptions
    units: str = "rad"

    def __getitem__(self, metric: str) -> MetricStatistics:
        return {"APE": self.ape, "MPE": self.mpe, "RPE": self.rpe}[_check_metric(metric)]

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            ``units``, the three metrics' and the assumptions' views.
        """
        return {
            "units": self.units,
            "ape": self.ape.to_dict(),
            "mpe": self.mpe.to_dict(),
            "rpe": self.rpe.to_dict(),
            "assumptions": self.assumptions.to_dict(),
        }


# ----------------------------------------------------------------------------- time domain


def _check_inputs(t_s, error_rad, window_s, settle_s, axes):
    """The checked history, window and settling time: ``t, e, names, dt, window, settle``."""
    t, e, names, dt = _check_history(t_s, error_rad, axes)
    window = _check_positive("window_s", window_s)
    try:
        settle = float(settle_s)
    except (TypeError, ValueError):
        raise PointingInputError(f"settle_s must be a real number >= 0, got {settle_s!r}") from None
    if not np.isfinite(settle) or settle < 0.0:
        raise PointingInputError(f"settle_s must be finite and >= 0, got {settle_s!r}")
    duration = t[-1] - t[0]
    if window > duration:
        raise PointingInputError(f"window_s = {window!r} s exceeds the record length {duration:.6g} s")
    return t, e, names, dt, window, settle


def _window_histories(e: np.ndarray, dt: float, window: float, settle: float, conv: str, c: np.ndarray):
    """``idx, mpe, rpe, window_index`` of one convention (``rpe`` None when it is ``ape - mpe``)."""
    duration = (e.shape[0] - 1) * dt
    i0 = int(np.ceil(W.snap(settle / dt)))
    win = None
    rpe = None
    if conv == "disjoint":
        got = W.disjoint(c, e, dt, window, settle)
        if got is None:
            raise PointingInputError(
                f"no full disjoint window of {window!r} s fits after settle_s = {settle!r} s "
                f"(record length {duration:.6g} s)"
            )
        idx, mpe, win = got
    elif conv == "all":
        got = W.every_window(c, e, dt, window, i0)
        if got is None:
            raise PointingInputError(
                f"no window of {window!r} s within the record contains a sample after settle_s = {settle!r} s"
            )
        idx, mpe, rpe = got
    else:
        got = (W.centred if conv == "centred" else W.trailing)(c, e, dt, window, i0)
        if got is None:
            raise PointingInputError(
                f"no sample after settle_s = {settle!r} s has a {conv} window of {window!r} s within the record"
            )
        idx, mpe = got
    return idx, mpe, rpe, win


def metric_histories(
    t_s,
    error_rad,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    settle_s: float = DEFAULT_SETTLE_S,
    convention: Convention = DEFAULT_CONVENTION,
    axes: Sequence[str] | None = None,
) -> MetricHistories:
    """APE, MPE and RPE time histories of a uniformly sampled pointing error.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        uniformly increasing sample times, s.
    error_rad : array_like, shape (n,) or (n, k)
        pointing error (commanded minus actual) per axis, rad.
    window_s : float, optional
        window length Delta t, s (default 0.1 s).
    settle_s : float, optional
        settling time counted from ``t_s[0]``; later samples only, s (default 100 s).
    convention : {"all", "centred", "trailing", "disjoint"}, optional
        ``"all"`` (default), ``"centred"``, ``"trailing"`` or ``"disjoint"``; see the
        module docstring.
    axes : sequence of str or None, optional
        axis names (default ``x, y, z`` for up to three columns).

    Returns
    -------
    MetricHistories
        Histories on the samples at or after the settling time for which the
        window lies within the record.

    Raises
    ------
    PointingInputError
        For non-uniform or non-finite input, a non-positive window, a negative
        settling time, or a record too short for one window after settling.
    """
    t, e, names, dt, window, settle = _check_inputs(t_s, error_rad, window_s, settle_s, axes)
    conv = _check_convention(convention)
    idx, mpe, rpe, win = _window_histories(e, dt, window, settle, conv, W.cumulative(e, dt))
    if win is None:
        win = np.full(idx.size, -1, dtype=np.int64)
    ape = e[idx]
    assumptions = MetricAssumptions(
        window_s=window,
        convention=conv,
        settle_s=settle,
        dt_s=dt,
        t_start_s=float(t[idx[0]]),
        t_end_s=float(t[idx[-1]]),
        n_samples=int(idx.size),
    )
    return MetricHistories(
        t_s=t[idx], axes=names, ape_rad=ape, mpe_rad=mpe, rpe_rad=ape - mpe if rpe is None else rpe,
        assumptions=assumptions,
        window_index=win,
    )


def _statistics(metric: str, axes: tuple[str, ...], x: np.ndarray, percentiles: tuple[float, ...]) -> MetricStatistics:
    a = np.abs(x)
    mx = a.max(axis=0)
    # scaled by the maximum so that tiny errors do not underflow when squared
    safe = np.where(mx > 0, mx, 1.0)
    y = x / safe
    rms = mx * np.sqrt(np.einsum("ij,ij->j", y, y) / x.shape[0])
    pct = np.percentile(a, percentiles, axis=0) if percentiles else np.zeros((0, a.shape[1]))
    per_axis = tuple(
        AxisStatistics(
            max_abs_rad=float(mx[j]),
            rms_rad=float(rms[j]),
            percentiles_rad=tuple((float(p), float(pct[i, j])) for i, p in enumerate(percentiles)),
        )
        for j in range(a.shape[1])
    )
    return MetricStatistics(metric=metric, axes=axes, per_axis=per_axis)


def pointing_metrics(
    t_s,
    error_rad,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    settle_s: float = DEFAULT_SETTLE_S,
    convention: Convention = DEFAULT_CONVENTION,
    percentiles: Sequence[float] = DEFAULT_PERCENTILES,
    axes: Sequence[str] | None = None,
) -> PointingMetrics:
    """APE, MPE and RPE statistics (max, RMS, percentiles of the absolute value) per axis.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        uniformly increasing sample times, s.
    error_rad : array_like, shape (n,) or (n, k)
        pointing error (commanded minus actual) per axis, rad.
    window_s : float, optional
        window length Delta t, s (default 0.1 s).
    settle_s : float, optional
        settling time counted from ``t_s[0]``; later samples only, s (default 100 s).
    convention : {"all", "centred", "trailing", "disjoint"}, optional
        as :func:`metric_histories`.
    percentiles : sequence of float, optional
        values in [0, 100], default 50, 95, 99, 99.73.
    axes : sequence of str or None, optional
        axis names (default ``x, y, z`` for up to three columns).

    Returns
    -------
    PointingMetrics
        Frozen result with the statistics of each metric and the assumptions.
    """
    pct = tuple(float(p) for p in percentiles)
    for p in pct:
        if not (0.0 <= p <= 100.0):
            raise PointingInputError(f"percentiles must lie in [0, 100], got {p!r}")
    hist = metric_histories(t_s, error_rad, window_s=window_s, settle_s=settle_s, convention=convention, axes=axes)
    return PointingMetrics(
        ape=_statistics("APE", hist.axes, hist.ape_rad, pct),
        mpe=_statistics("MPE", hist.axes, hist.mpe_rad, pct),
        rpe=_statistics("RPE", hist.axes, hist.rpe_rad, pct),
        assumptions=hist.assumptions,
    )


def rpe_by_convention(
    t_s,
    error_rad,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    settle_s: float = DEFAULT_SETTLE_S,
    conventions: Sequence[str] = CONVENTIONS,
    axes: Sequence[str] | None = None,
) -> dict[str, MetricStatistics]:
    """RPE maximum and RMS per axis under several window conventions, from one pass of checks and sums.

    The same figures as ``pointing_metrics(..., convention=c, percentiles=()).rpe`` for each ``c``,
    without the APE and MPE statistics: the cheap way to compare the conventions on long records
    (the cumulative integral is shared).

    Parameters
    ----------
    t_s : array_like, shape (n,)
        as :func:`metric_histories`.
    error_rad : array_like, shape (n,) or (n, k)
        as :func:`metric_histories`.
    window_s, settle_s : float, optional
        as :func:`metric_histories`.
    conventions : sequence of str, optional
        the conventions (default all four of :data:`CONVENTIONS`).
    axes : sequence of str or None, optional
        as :func:`metric_histories`.

    Returns
    -------
    dict
        convention -> :class:`MetricStatistics` of the RPE (no percentiles), rad.
    """
    t, e, names, dt, window, settle = _check_inputs(t_s, error_rad, window_s, settle_s, axes)
    convs = tuple(_check_convention(c) for c in conventions)
    c = W.cumulative(e, dt)
    out = {}
    for conv in convs:
        idx, mpe, rpe, _ = _window_histories(e, dt, window, settle, conv, c)
        if rpe is None:
            rpe = e[idx] - mpe
        out[conv] = _statistics("RPE", names, rpe, ())
    return out


#: below this maximum [rad] a running sum of squares could lose digits to underflow: the two-pass RMS is used
_RUNNING_RMS_MIN_RAD = 1e-140


def record_metrics(
    t_s,
    error_rad,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    settle_s: float = DEFAULT_SETTLE_S,
    convention: Convention = DEFAULT_CONVENTION,
    percentiles: Sequence[float] = DEFAULT_PERCENTILES,
    conventions: Sequence[str] = CONVENTIONS,
    axes: Sequence[str] | None = None,
) -> tuple[PointingMetrics, dict[str, MetricStatistics]]:
    """:func:`pointing_metrics` under ``convention`` and :func:`rpe_by_convention` under ``conventions``, in one
    compiled pass per convention over the record (:func:`mbs_jitter.pointing_windows.convention_statistics`).

    The metric histories are not formed as (n, k) arrays: per column, each instant's MPE and RPE are
    computed with the arithmetic of the array functions into work arrays reused for every convention,
    then enter the maxima, the sums of squares and (``convention``'s) percentiles. The maxima and
    percentiles equal those of :func:`pointing_metrics` to the last bit. The RMS is ``sqrt(sum x^2 / n)``
    from compensated running sums (Neumaier's), where :func:`pointing_metrics` scales by the maximum and
    sums with ``numpy.einsum``: the one-pass RMS is the correctly rounded one (equal to ``math.fsum`` of
    the squares on every metric and axis, conventions all and disjoint, of the reference case's records of
    1e5 and 5e6 samples), the two-pass value carries its sum's rounding (up to 6e-13 relative on 1e5 samples and
    1.6e-12 on 5e6). The tests hold 1e-12 against the two-pass value on 1e5 samples and 2.3e-16 against
    the exact sum. Below a maximum of 1e-140 rad the two-pass RMS is used (a running square would
    underflow).

    Parameters
    ----------
    t_s : array_like, shape (n,)
        uniformly increasing sample times, s.
    error_rad : array_like, shape (n,) or (n, k)
        pointing error per axis, rad.
    window_s : float, optional
        window length Delta t, s (default 0.1 s).
    settle_s : float, optional
        settling time counted from ``t_s[0]``, s (default 100 s).
    convention : {"all", "centred", "trailing", "disjoint"}, optional
        the convention of ``metrics`` (APE, MPE and RPE with percentiles).
    percentiles : sequence of float, optional
        values in [0, 100], default 50, 95, 99, 99.73.
    conventions : sequence of str, optional
        the conventions of the RPE statistics returned (default all four of :data:`CONVENTIONS`).
    axes : sequence of str or None, optional
        axis names (default ``x, y, z`` for up to three columns).

    Returns
    -------
    metrics : PointingMetrics
        as ``pointing_metrics(t_s, error_rad, ..., convention=convention, percentiles=percentiles)``.
    rpe : dict
        convention -> :class:`MetricStatistics` of the RPE (no percentiles), as :func:`rpe_by_convention`;
        ``rpe[convention]`` is ``metrics.rpe`` when ``convention`` is among ``conventions``.

    Raises
    ------
    PointingInputError
        As :func:`pointing_metrics` and :func:`rpe_by_convention`.
    """
    pct = tuple(float(p) for p in percentiles)
    for p in pct:
        if not (0.0 <= p <= 100.0):
            raise PointingInputError(f"percentiles must lie in [0, 100], got {p!r}")
    t, e, names, dt, window, settle = _check_inputs(t_s, error_rad, window_s, settle_s, axes)
    conv = _check_convention(convention)
    convs = tuple(_check_convention(c) for c in conventions)
    every = (conv,) + tuple(c for c in convs if c != conv)
    got = W.convention_statistics(e, dt, window, settle, every, keep=conv, percentiles=pct, rpe_only=every[1:])
    missing = [c for c in every if got[c] is None]
    small = any(np.any((g.max_abs > 0.0) & (g.max_abs < _RUNNING_RMS_MIN_RAD)) for g in got.values() if g is not None)
    # (the APE and MPE maxima of the other conventions are NaN, not formed: only their RPE is returned)
    if missing or small:  # the array path: its errors, or its two-pass RMS
        metrics = pointing_metrics(t, e, window_s=window, settle_s=settle, convention=conv, percentiles=pct,
                                   axes=names)
        others = rpe_by_convention(t, e, window_s=window, settle_s=settle,
                                   conventions=[c for c in convs if c != conv], axes=names)
        return metrics, {c: metrics.rpe if c == conv else others[c] for c in convs}

    def stats(g: W.ConventionPass, r: int, metric: str, with_pct: bool) -> MetricStatistics:
        rms = np.sqrt(g.sum_sq[r] / g.n)
        per_axis = tuple(
            AxisStatistics(max_abs_rad=float(g.max_abs[r, j]), rms_rad=float(rms[j]),
                           percentiles_rad=tuple((p, float(g.percentiles[r, i, j])) for i, p in enumerate(pct))
                           if with_pct and g.percentiles is not None else ())
            for j in range(e.shape[1]))
        return MetricStatistics(metric=metric, axes=names, per_axis=per_axis)

    g = got[conv]
    assert g is not None
    assumptions = MetricAssumptions(window_s=window, convention=conv, settle_s=settle, dt_s=dt,
                                    t_start_s=float(t[g.first]), t_end_s=float(t[g.last]), n_samples=int(g.n))
    metrics = PointingMetrics(ape=stats(g, 0, "APE", True), mpe=stats(g, 1, "MPE", True), rpe=stats(g, 2, "RPE", True),
                              assumptions=assumptions)
    rpe = {}
    for c in convs:
        gc = got[c]
        assert gc is not None
        rpe[c] = metrics.rpe if c == conv else stats(gc, 2, "RPE", False)
    return metrics, rpe


@dataclass(frozen=True)
class WindowStatistics:
    """Per-window statistics over disjoint windows (ESSB-HB-E-003 windowed statistics).

    Attributes
    ----------
    window_start_s : ndarray, shape (K,)
        start time of each window, s.
    axes : tuple[str, ...]
        axis names.
    max_deviation_rad : ndarray, shape (K, k)
        per window, max |e - window mean|, rad.
    std_rad : ndarray, shape (K, k)
        per window, RMS of e - window mean (windowed standard deviation), rad.
    max_deviation, std : MetricStatistics
        statistics across windows of ``max_deviation_rad`` and of ``std_rad`` (maximum, RMS and
        percentiles of the per-window values).
    assumptions : MetricAssumptions
        window, settling, convention (``"disjoint"``).
    units : str
        ``"rad"``.
    """

    window_start_s: np.ndarray
    axes: tuple[str, ...]
    max_deviation_rad: np.ndarray
    std_rad: np.ndarray
    max_deviation: MetricStatistics
    std: MetricStatistics
    assumptions: MetricAssumptions
    units: str = "rad"

    def __post_init__(self) -> None:
        for name in ("window_start_s", "max_deviation_rad", "std_rad"):
            object.__setattr__(self, name, read_only(np.ascontiguousarray(getattr(self, name), dtype=float)))


def window_statistics(
    t_s,
    error_rad,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    settle_s: float = DEFAULT_SETTLE_S,
    percentiles: Sequence[float] = DEFAULT_PERCENTILES,
    axes: Sequence[str] | None = None,
) -> WindowStatistics:
    """Windowed statistics on disjoint windows: per window max |e - mean| and the windowed
    standard deviation, then their maximum and percentiles across windows.

    Parameters
    ----------
    t_s : array_like, shape (n,)
        uniformly increasing sample times, s.
    error_rad : array_like, shape (n,) or (n, k)
        pointing error (commanded minus actual) per axis, rad.
    window_s : float, optional
        window length Delta t, s (default 0.1 s).
    settle_s : float, optional
        settling time counted from ``t_s[0]``; later samples only, s (default 100 s).
    percentiles : sequence of float, optional
        values in [0, 100], default 50, 95, 99, 99.73.
    axes : sequence of str or None, optional
        axis names (default ``x, y, z`` for up to three columns).

    Returns
    -------
    WindowStatistics
        the per-window values and their statistics across windows (the convention is
        ``"disjoint"``).
    """
    pct = tuple(float(p) for p in percentiles)
    for p in pct:
        if not (0.0 <= p <= 100.0):
            raise PointingInputError(f"percentiles must lie in [0, 100], got {p!r}")
    h = metric_histories(t_s, error_rad, window_s=window_s, settle_s=settle_s, convention="disjoint", axes=axes)
    win = h.window_index
    starts = np.concatenate([[0], np.nonzero(np.diff(win))[0] + 1])
    dev = np.maximum.reduceat(np.abs(h.rpe_rad), starts, axis=0)
    counts = np.diff(np.concatenate([starts, [win.size]]))[:, None]
    scale = np.where(dev > 0, dev, 1.0)
    std = dev * np.sqrt(np.add.reduceat((h.rpe_rad / scale[np.repeat(np.arange(starts.size), counts[:, 0])]) ** 2,
                                        starts, axis=0) / counts)
    t0 = float(np.asarray(t_s, dtype=float)[0])
    return WindowStatistics(
        window_start_s=t0 + h.assumptions.settle_s + window_s * win[starts],
        axes=h.axes,
        max_deviation_rad=dev,
        std_rad=std,
        max_deviation=_statistics("RPE window max |e - mean|", h.axes, dev, pct),
        std=_statistics("RPE window standard deviation", h.axes, std, pct),
        assumptions=h.assumptions,
    )


# ----------------------------------------------------------------------------- frequency domain


def exact_weight(metric: Metric, omega_rad_s, window_s: float, convention: Convention = "disjoint") -> np.ndarray:
    """Exact spectral weight ``|F(omega)|^2`` of a metric (see the table in the module docstring).

    Parameters
    ----------
    metric : {"APE", "MPE", "RPE"}
        ``"APE"``, ``"MPE"`` or ``"RPE"``.
    omega_rad_s : array_like
        angular frequencies, rad/s (any shape).
    window_s : float
        window Delta t, s.
    convention : {"disjoint", "all", "centred", "trailing"}, optional
        ``"disjoint"`` (t uniform in the window, the spec's weights; default here),
        ``"all"`` (the same statistical weight: no weighting gives the "all" maximum),
        ``"centred"`` or ``"trailing"``.

    Returns
    -------
    ndarray
        The weight, dimensionless, same shape as ``omega_rad_s``.
    """
    m = _check_metric(metric)
    conv = _check_convention(convention)
    window = _check_positive("window_s", window_s)
    w = np.asarray(omega_rad_s, dtype=float)
    s = np.sinc(w * window / (2.0 * np.pi))  # numpy sinc(u) = sin(pi u)/(pi u): this is sinc(x/2)
    if m == "APE":
        return np.ones_like(w)
    if m == "MPE":
        return s * s
    if conv in ("disjoint", "all"):
        return 1.0 - s * s
    if conv == "trailing":
        return 1.0 - 2.0 * np.sinc(w * window / np.pi) + s * s
    return (1.0 - s) ** 2


def rational_weight_filter(metric: Metric, window_s: float) -> control.TransferFunction:
    """Rational weighting filter of the spec as a python-control transfer function.

    ``W_MPE(s) = 2 (x + 6) / (x^2 + 6 x + 12)``, ``W_RPE(s) = x (x + sqrt 12) / (x^2 + 6 x + 12)``
    with ``x = s Delta t``; ``W_APE = 1``. They approximate the disjoint-window
    (t uniform) weights.

    Parameters
    ----------
    metric : {"APE", "MPE", "RPE"}
        the metric.
    window_s : float
        window Delta t, s.

    Returns
    -------
    control.TransferFunction
        Input ``"e"`` (pointing error, rad), output ``"<metric>"`` (rad).
    """
    m = _check_metric(metric)
    dt = _check_positive("window_s", window_s)
    den = [dt * dt, 6.0 * dt, 12.0]
    if m == "APE":
        num, den = [1.0], [1.0]
    elif m == "MPE":
        num = [2.0 * dt, 12.0]
    else:
        num = [dt * dt, np.sqrt(12.0) * dt, 0.0]
    return control.tf(num, den, inputs="e", outputs=m.lower(), name=f"W_{m}")


def rational_weight(metric: Metric, omega_rad_s, window_s: float) -> np.ndarray:
    """``|W(j omega)|^2`` of the rational filter of ``metric`` (dimensionless).

    Parameters
    ----------
    metric : {"APE", "MPE", "RPE"}
        the metric.
    omega_rad_s : array_like
        angular frequencies, rad/s (any shape).
    window_s : float
        window Delta t, s.

    Returns
    -------
    ndarray
        the weight, same shape as ``omega_rad_s``.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    resp = rational_weight_filter(metric, window_s)(1j * w.ravel())
    return (np.abs(np.asarray(resp).reshape(w.shape)) ** 2).astype(float)


@dataclass(frozen=True)
class FrequencyMetric:
    """Variance of one metric per axis from a spectrum, with exact and rational weights (rad^2).

    Attributes
    ----------
    metric : str
        ``"APE"``, ``"MPE"`` or ``"RPE"``.
    axes : tuple[str, ...]
        axis names.
    variance_exact_rad2 : tuple[float, ...]
        variance with the exact weight per axis, rad^2.
    variance_rational_rad2 : tuple[float, ...]
        variance with the rational filter per axis, rad^2.
    """

    metric: str
    axes: tuple[str, ...]
    variance_exact_rad2: tuple[float, ...]
    variance_rational_rad2: tuple[float, ...]

    def rms_exact(self) -> dict[str, float]:
        """RMS with the exact weight per axis, rad.

        Returns
        -------
        dict[str, float]
            axis -> RMS, rad.
        """
        return {a: float(np.sqrt(v)) for a, v in zip(self.axes, self.variance_exact_rad2)}

    def rms_rational(self) -> dict[str, float]:
        """RMS with the rational filter per axis, rad.

        Returns
        -------
        dict[str, float]
            axis -> RMS, rad.
        """
        return {a: float(np.sqrt(v)) for a, v in zip(self.axes, self.variance_rational_rad2)}

    def rational_to_exact(self) -> dict[str, float]:
        """RMS ratio rational / exact per axis (nan where the exact variance is 0).

        Returns
        -------
        dict[str, float]
            axis -> ratio.
        """
        out = {}
        for a, ve, vr in zip(self.axes, self.variance_exact_rad2, self.variance_rational_rad2):
            out[a] = float(np.sqrt(vr / ve)) if ve > 0 else float("nan")
        return out


@dataclass(frozen=True)
class FrequencyDomainMetrics:
    """APE, MPE and RPE variances of a stationary error from its spectrum.

    Attributes
    ----------
    ape, mpe, rpe : FrequencyMetric
        per-metric variances (exact and rational weights).
    window_s : float
        window Delta t, s.
    convention : str
        convention of the exact weights (the rational filters are always
        those of the spec, which approximate the disjoint weights).
    spectrum : str
        ``"one-sided PSD, rad^2/Hz, trapezoidal integral"`` or ``"lines"``.
    units : str
        ``"rad^2"``.
    """

    ape: FrequencyMetric
    mpe: FrequencyMetric
    rpe: FrequencyMetric
    window_s: float
    convention: str
    spectrum: str
    units: str = "rad^2"

    def __getitem__(self, metric: str) -> FrequencyMetric:
        return {"APE": self.ape, "MPE": self.mpe, "RPE": self.rpe}[_check_metric(metric)]

    def to_dict(self) -> dict:
        """Plain-dict view (JSON-ready).

        Returns
        -------
        dict
            ``window_s``, ``convention``, ``spectrum`` and the exact and rational RMS per metric and
            axis, rad.
        """
        return {
            "window_s": self.window_s,
            "convention": self.convention,
            "spectrum": self.spectrum,
            "rms_exact_rad": {m: self[m].rms_exact() for m in METRICS},
            "rms_rational_rad": {m: self[m].rms_rational() for m in METRICS},
        }


def _spectral_input(freq_hz, values, axes: Sequence[str] | None, what: str):
    f = np.asarray(freq_hz, dtype=float)
    v = np.asarray(values, dtype=float)
    if f.ndim != 1 or f.size < 1:
        raise PointingInputError(f"freq_hz must be a non-empty 1-D array, got shape {f.shape}")
    if v.ndim == 1:
        v = v[:, None]
    if v.ndim != 2 or v.shape[0] != f.size:
        raise PointingInputError(f"{what} must have shape (nf,) or (nf, k) with nf = {f.size}, got {np.shape(values)}")
    if not (np.all(np.isfinite(f)) and np.all(np.isfinite(v))):
        raise PointingInputError(f"freq_hz and {what} must be finite")
    if np.any(f < 0.0):
        raise PointingInputError(f"freq_hz must be >= 0, got minimum {f.min()!r}")
    k = v.shape[1]
    names = ("x", "y", "z")[:k] if axes is None and k <= 3 else tuple(axes or (f"axis{i}" for i in range(k)))
    if len(names) != k:
        raise PointingInputError(f"axes must be {k} names, got {axes!r}")
    return f, v, tuple(names)


def _frequency_metrics(f, weigh, window, conv, axes, spectrum) -> FrequencyDomainMetrics:
    omega = 2.0 * np.pi * f
    out = {}
    for m in METRICS:
        ve = weigh(exact_weight(m, omega, window, conv))
        vr = weigh(rational_weight(m, omega, window))
        out[m] = FrequencyMetric(
            metric=m,
            axes=axes,
            variance_exact_rad2=tuple(float(x) for x in ve),
            variance_rational_rad2=tuple(float(x) for x in vr),
        )
    return FrequencyDomainMetrics(
        ape=out["APE"], mpe=out["MPE"], rpe=out["RPE"], window_s=window, convention=conv, spectrum=spectrum
    )


def metric_variances_from_psd(
    freq_hz,
    psd_rad2_per_hz,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    convention: Convention = "disjoint",
    axes: Sequence[str] | None = None,
) -> FrequencyDomainMetrics:
    """Metric variances ``integral |F|^2 S_e df`` from a one-sided PSD.

    Parameters
    ----------
    freq_hz : array_like, shape (nf,)
        increasing frequencies >= 0, Hz.
    psd_rad2_per_hz : array_like, shape (nf,) or (nf, k)
        one-sided PSD of the error (variance = integral over f >= 0), rad^2/Hz.
    window_s : float, optional
        window Delta t, s.
    convention : {"all", "centred", "trailing", "disjoint"}, optional
        convention of the exact weights (default ``"disjoint"``, the spec's).
    axes : sequence of str or None, optional
        axis names.

    Returns
    -------
    FrequencyDomainMetrics
        Exact-weight and rational-filter variances (trapezoidal integral on the grid).
    """
    f, s, names = _spectral_input(freq_hz, psd_rad2_per_hz, axes, "psd_rad2_per_hz")
    if f.size < 2 or np.any(np.diff(f) <= 0.0):
        raise PointingInputError("freq_hz must have at least 2 strictly increasing values for a PSD")
    if np.any(s < 0.0):
        raise PointingInputError("psd_rad2_per_hz must be >= 0")
    window = _check_positive("window_s", window_s)
    conv = _check_convention(convention)
    return _frequency_metrics(
        f,
        lambda wgt: np.trapezoid(wgt[:, None] * s, f, axis=0),
        window,
        conv,
        names,
        "one-sided PSD, rad^2/Hz, trapezoidal integral",
    )


def metric_variances_from_lines(
    freq_hz,
    amplitude_rad,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    convention: Convention = "disjoint",
    axes: Sequence[str] | None = None,
) -> FrequencyDomainMetrics:
    """Metric variances of a sum of sinusoids ``sum_k A_k sin(2 pi f_k t + phi_k)``.

    The line spectrum gives ``var = sum_k A_k^2 / 2 |F(2 pi f_k)|^2`` (a line at
    0 Hz is a constant of value ``A_0``, variance contribution ``A_0^2 |F(0)|^2``).

    Parameters
    ----------
    freq_hz : array_like, shape (nf,)
        line frequencies, Hz (distinct).
    amplitude_rad : array_like, shape (nf,) or (nf, k)
        amplitudes per axis, rad.
    window_s : float, optional
        window Delta t, s.
    convention : {"all", "centred", "trailing", "disjoint"}, optional
        convention of the exact weights (default ``"disjoint"``).
    axes : sequence of str or None, optional
        axis names.

    Returns
    -------
    FrequencyDomainMetrics
        Exact-weight and rational-filter variances of the lines.
    """
    f, a, names = _spectral_input(freq_hz, amplitude_rad, axes, "amplitude_rad")
    if np.unique(f).size != f.size:
        raise PointingInputError("freq_hz of a line spectrum must be distinct")
    window = _check_positive("window_s", window_s)
    conv = _check_convention(convention)
    power = np.where(f[:, None] == 0.0, a * a, 0.5 * a * a)
    return _frequency_metrics(f, lambda wgt: np.sum(wgt[:, None] * power, axis=0), window, conv, names, "lines")


def _h2_variances(sys: control.StateSpace) -> np.ndarray:
    """Output variances of a stable, strictly proper system driven by unit-intensity white noise."""
    from scipy.linalg import solve_continuous_lyapunov

    a, b, c = np.asarray(sys.A), np.asarray(sys.B), np.asarray(sys.C)
    if a.size == 0:
        return np.zeros(c.shape[0])
    p = solve_continuous_lyapunov(a, -b @ b.T)
    return np.einsum("ij,jk,ik->i", c, p, c)


def metric_variances_from_system(
    sys,
    *,
    window_s: float = DEFAULT_WINDOW_S,
    convention: Convention = "disjoint",
    axes: Sequence[str] | None = None,
    n_grid: int = 20000,
) -> FrequencyDomainMetrics:
    """Metric variances of the outputs of a linear system driven by white noise.

    The inputs of ``sys`` are independent white noises of unit intensity
    (``E[w(t) w(t')] = delta(t - t')``, two-sided PSD 1); its outputs are the pointing
    errors, rad. The rational-filter variances are H2 norms of ``W * sys`` (Lyapunov
    equation, exact); the exact-weight variances are
    ``(1/pi) integral_0^inf |G(j w)|^2 |F(w)|^2 dw`` on a logarithmic grid spanning
    six decades either side of the system's poles and of ``1 / window_s``.

    Parameters
    ----------
    sys : control.StateSpace or control.TransferFunction
        stable, strictly proper python-control system (continuous time).
    window_s : float, optional
        window Delta t, s.
    convention : {"all", "centred", "trailing", "disjoint"}, optional
        convention of the exact weights (default ``"disjoint"``).
    axes : sequence of str or None, optional
        names of the outputs (default the system's output labels).
    n_grid : int, optional
        points of the frequency grid.

    Returns
    -------
    FrequencyDomainMetrics
        Exact-weight and rational-filter variances of the outputs.

    Raises
    ------
    PointingInputError
        If the system is not continuous-time, not stable or not strictly proper.
    """
    window = _check_positive("window_s", window_s)
    conv = _check_convention(convention)
    try:
        ss = control.ss(sys)
    except (TypeError, ValueError) as exc:
        raise PointingInputError(f"sys must be a python-control LTI system: {exc}") from None
    if not ss.isctime(strict=True):
        raise PointingInputError("sys must be a continuous-time system (dt = 0)")
    if np.any(np.asarray(ss.D) != 0.0):
        raise PointingInputError("sys must be strictly proper (D = 0): white noise through D has infinite variance")
    poles = ss.poles()
    if poles.size and np.max(poles.real) >= 0.0:
        raise PointingInputError(f"sys must be stable; its rightmost pole is {poles[np.argmax(poles.real)]!r}")
    names = tuple(axes) if axes is not None else tuple(ss.output_labels)
    if len(names) != ss.noutputs:
        raise PointingInputError(f"axes must be {ss.noutputs} names (one per output), got {axes!r}")
    mags = np.abs(poles[np.abs(poles) > 0]) if poles.size else np.array([1.0 / window])
    lo = min(mags.min(), 1.0 / window) * 1e-6
    hi = max(mags.max(), 1.0 / window) * 1e6
    w = np.logspace(np.log10(lo), np.log10(hi), int(n_grid))
    resp = np.asarray(ss(1j * w, squeeze=False))  # (nout, nin, nf)
    gain2 = np.sum(np.abs(resp) ** 2, axis=1)  # (nout, nf)
    out = {}
    for m in METRICS:
        wgt = exact_weight(m, w, window, conv)
        integrand = gain2 * wgt[None, :] * w[None, :]
        exact = (np.trapezoid(integrand, np.log(w), axis=1) + gain2[:, 0] * wgt[0] * w[0]) / np.pi
        filt = rational_weight_filter(m, window)
        weighted = control.ss(filt) * ss if m != "APE" else ss
        if m != "APE" and ss.noutputs > 1:
            weighted = control.append(*[control.ss(filt) for _ in range(ss.noutputs)]) * ss
        rational = _h2_variances(control.ss(weighted))
        out[m] = FrequencyMetric(
            metric=m,
            axes=names,
            variance_exact_rad2=tuple(float(x) for x in exact),
            variance_rational_rad2=tuple(float(x) for x in rational),
        )
    return FrequencyDomainMetrics(
        ape=out["APE"], mpe=out["MPE"], rpe=out["RPE"], window_s=window, convention=conv,
        spectrum="linear system driven by unit-intensity white noise",
    )
