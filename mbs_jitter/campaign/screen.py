"""The fast metric's check: its worst and borderline samples run again in the time domain.

The ``fast`` metric (3 x RMS of the frequency-domain budget, linearised friction) is a screen:
it overestimates the time domain about 25 times under stick-slip (mu = 4) and by 12 % to 87 %
on stationary cases (budget README). A campaign on it therefore re-runs some of its own samples
in the time domain and states the screen's measured error on them: the ``worst`` samples (largest
worst-axis RPE relative to its requirement) and the ``borderline`` ones, whose APE or RPE lies
within a factor :data:`BORDER_FACTOR` of its requirement (where a wrong figure flips a verdict).
Without that check no probability of meeting a requirement is reported from the fast metric.

:func:`check_indices` picks the samples (a pure function of the stored records);
:func:`screen_check` compares the two figures on them and returns a frozen :class:`ScreenCheck`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from mbs_jitter.campaign.summary import ResultPart
from mbs_jitter.results import AXES, PerAxis, Requirements

__all__ = ["BORDER_FACTOR", "check_indices", "screen_check", "ScreenCheck", "CheckedSample", "Ratio"]

#: a sample is borderline when a figure lies within this factor of its requirement (either side)
BORDER_FACTOR = 3.0


def _worst(record: Mapping, metric: str) -> float:
    return max(float(record[metric][a]) for a in AXES)


def check_indices(records: Sequence[Mapping], requirements: Requirements, k: int) -> tuple[int, ...]:
    """The samples the time domain checks: about half the ``k`` the worst, the rest borderline.

    Worst: largest worst-axis RPE over its requirement. Borderline: APE or RPE within a factor
    :data:`BORDER_FACTOR` of its requirement, taken evenly over their RPE ranks (so that the
    check covers the band). When there are fewer borderline samples, more worst ones are taken.
    Deterministic (ties by index).

    Parameters
    ----------
    records : sequence of mapping
        the stored records of the fast campaign; only those of status ``ok`` are candidates.
    requirements : Requirements
        the APE and RPE requirements [rad].
    k : int
        number of samples to check (fewer when fewer are ``ok``).

    Returns
    -------
    tuple[int, ...]
        the chosen samples' indices, ascending.
    """
    ok = sorted((r for r in records if r.get("status") == "ok"), key=lambda r: int(r["index"]))
    if k < 1 or not ok:
        return ()
    rpe = np.array([_worst(r, "rpe_rad") / requirements.rpe_rad for r in ok])
    ape = np.array([_worst(r, "ape_rad") / requirements.ape_rad for r in ok])
    order = np.argsort(-rpe, kind="stable")
    n_worst = min(len(ok), max(1, k - k // 2))
    chosen = list(order[:n_worst])
    border = [int(i) for i in order[n_worst:]
              if 1.0 / BORDER_FACTOR <= rpe[i] <= BORDER_FACTOR or 1.0 / BORDER_FACTOR <= ape[i] <= BORDER_FACTOR]
    room = k - len(chosen)
    if border and room > 0:
        if len(border) <= room:
            chosen += border
        else:
            picks = np.unique(np.round(np.linspace(0, len(border) - 1, room)).astype(int))
            chosen += [border[p] for p in picks]
    rest = [int(i) for i in order if int(i) not in set(chosen)]
    chosen += rest[:max(0, k - len(chosen))]
    return tuple(sorted(int(ok[i]["index"]) for i in chosen))


@dataclass(frozen=True)
class CheckedSample(ResultPart):
    """One checked sample: the fast figures and the time-domain maxima (rad per axis).

    Attributes
    ----------
    index : int
        the sample.
    borderline : bool
        its fast APE or RPE lies within :data:`BORDER_FACTOR` of its requirement.
    fast_ape_rad, fast_rpe_rad : PerAxis
        the fast metric's APE and RPE [rad].
    time_ape_max_rad, time_rpe_max_rad : PerAxis
        the time domain's APE and RPE maxima [rad].
    fast_rpe_ok, time_rpe_ok : bool
        whether each meets the RPE requirement (worst axis).
    """

    index: int
    borderline: bool
    fast_ape_rad: PerAxis
    fast_rpe_rad: PerAxis
    time_ape_max_rad: PerAxis
    time_rpe_max_rad: PerAxis
    fast_rpe_ok: bool
    time_rpe_ok: bool


@dataclass(frozen=True)
class Ratio(ResultPart):
    """Fast figure over time-domain figure (worst axis) on the checked samples: min, median, max [-].

    Attributes
    ----------
    min, median, max : float
        the smallest, the median and the largest ratio [-].
    """

    min: float
    median: float
    max: float


@dataclass(frozen=True)
class ScreenCheck(ResultPart):
    """The fast metric's measured error on the campaign's worst and borderline samples.

    Attributes
    ----------
    indices : tuple[int, ...]
        the samples chosen.
    n_checked : int
        samples run in the time domain (ok).
    n_failed : int
        checked samples whose time-domain run failed.
    rpe_ratio, ape_ratio : Ratio or None
        fast / time on the worst axis (:class:`Ratio`; None when nothing checked).
    verdicts_agree : int
        checked samples where both figures give the same RPE verdict.
    fast_optimistic : tuple[int, ...]
        samples the fast metric passes and the time domain fails (RPE).
    fast_pessimistic : tuple[int, ...]
        samples the fast metric fails and the time domain passes (RPE).
    duration_s, settle_s : float
        the time-domain runs' [s].
    samples : tuple[CheckedSample, ...]
        every checked sample.
    """

    indices: tuple[int, ...]
    n_checked: int
    n_failed: int
    rpe_ratio: Ratio | None
    ape_ratio: Ratio | None
    verdicts_agree: int
    fast_optimistic: tuple[int, ...]
    fast_pessimistic: tuple[int, ...]
    duration_s: float
    settle_s: float
    samples: tuple[CheckedSample, ...]


def _ratio(values: list[float]) -> Ratio | None:
    if not values:
        return None
    v = np.asarray(values, float)
    return Ratio(float(v.min()), float(np.median(v)), float(v.max()))


def screen_check(fast_records: Sequence[Mapping], time_records: Sequence[Mapping], indices: Sequence[int],
                 requirements: Requirements, *, duration_s: float, settle_s: float) -> ScreenCheck:
    """Compare the fast figures of ``indices`` with their time-domain records (same sample indices).

    Parameters
    ----------
    fast_records : sequence of mapping
        the fast campaign's stored records.
    time_records : sequence of mapping
        the time-domain records of the checked samples.
    indices : sequence of int
        the samples chosen (:func:`check_indices`).
    requirements : Requirements
        the APE and RPE requirements [rad].
    duration_s, settle_s : float
        the time-domain runs' duration and settling time [s].

    Returns
    -------
    ScreenCheck
        the fast metric's measured error on the checked samples.
    """
    fast = {int(r["index"]): r for r in fast_records if r.get("status") == "ok"}
    timed = {int(r["index"]): r for r in time_records}
    samples, rpe_r, ape_r = [], [], []
    n_failed = 0
    for i in sorted(int(i) for i in indices):
        t = timed.get(i)
        if t is None or t.get("status") != "ok" or i not in fast:
            n_failed += int(t is not None)
            continue
        f = fast[i]
        border = any(1.0 / BORDER_FACTOR <= _worst(f, m) / getattr(requirements, m) <= BORDER_FACTOR
                     for m in ("ape_rad", "rpe_rad"))
        fr, tr = _worst(f, "rpe_rad"), _worst(t, "rpe_rad")
        fa, ta = _worst(f, "ape_rad"), _worst(t, "ape_rad")
        if tr > 0:
            rpe_r.append(fr / tr)
        if ta > 0:
            ape_r.append(fa / ta)
        samples.append(CheckedSample(i, border, PerAxis.of(f["ape_rad"]), PerAxis.of(f["rpe_rad"]),
                                     PerAxis.of(t["ape_rad"]), PerAxis.of(t["rpe_rad"]),
                                     fr <= requirements.rpe_rad, tr <= requirements.rpe_rad))
    agree = sum(1 for s in samples if s.fast_rpe_ok == s.time_rpe_ok)
    optimistic = tuple(s.index for s in samples if s.fast_rpe_ok and not s.time_rpe_ok)
    pessimistic = tuple(s.index for s in samples if s.time_rpe_ok and not s.fast_rpe_ok)
    return ScreenCheck(tuple(sorted(int(i) for i in indices)), len(samples), n_failed, _ratio(rpe_r), _ratio(ape_r),
                       agree, optimistic, pessimistic, float(duration_s), float(settle_s), tuple(samples))
