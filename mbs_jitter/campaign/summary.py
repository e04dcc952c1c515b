"""Statistics of a campaign: metric distributions, probability of meeting each requirement with
its Wilson interval, the worst samples and a sensitivity ranking (Spearman rank correlation).

:func:`summarise` returns a frozen :class:`CampaignStatistics` made of frozen parts
(:class:`~mbs_jitter.results.PerAxis`, :class:`Distribution`, :class:`Probability`, ...) whose field names are the
keys of its ``to_dict()`` (the ``--json`` output and ``summary.json``). Values in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from mbs_io import fields_to_jsonable
from mbs_jitter.results import AXES, PerAxis, Requirements

__all__ = ["wilson_interval", "wilson_width", "samples_for_width", "bootstrap_spearman", "summarise",
           "spearman_ranking", "ResultPart", "Distribution",
           "Metrics", "Probability", "WorstSample", "Sensitivity", "FailedSample", "CampaignStatistics",
           "LosAxes", "MirrorStatistics", "summarise_mirror", "LOS_AXES"]

#: the axes the mirror corrects (the line of sight)
LOS_AXES = ("x", "y")
PERCENTILES = (5.0, 50.0, 95.0, 99.0, 100.0)


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927, JASA 22:209).

    ``(p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`` with ``p = successes / n``
    and ``z`` the two-sided normal quantile of ``confidence``.

    Parameters
    ----------
    successes : int
        samples that succeed, ``0 <= successes <= n``.
    n : int
        samples, at least 1.
    confidence : float, optional
        the interval's confidence level, in (0, 1).

    Returns
    -------
    low, high : float
        the interval's bounds, clipped to [0, 1].

    Raises
    ------
    ValueError
        ``n < 1``, ``successes`` outside ``0 .. n``, or ``confidence`` outside (0, 1).
    """
    from scipy.stats import norm

    if n < 1 or not (0 <= successes <= n):
        raise ValueError(f"need 0 <= successes <= n and n >= 1, got successes = {successes}, n = {n}")
    if not (0.0 < confidence < 1.0):
        raise ValueError(f"confidence = {confidence} must lie in (0, 1)")
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / n
    den = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, centre - half), min(1.0, centre + half)




def wilson_width(p: float, n: int, confidence: float = 0.95) -> float:
    """Width of the Wilson score interval at proportion ``p`` on ``n`` samples (away from the 0 and 1 clips).

    Parameters
    ----------
    p : float
        the proportion.
    n : int
        samples.
    confidence : float, optional
        the interval's confidence level.

    Returns
    -------
    float
        the width.
    """
    from scipy.stats import norm

    z = float(norm.ppf(0.5 + confidence / 2.0))
    return 2.0 * z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1.0 + z * z / n)


def samples_for_width(p: float, width: float, confidence: float = 0.95, n_max: int = 10**9) -> int:
    """Fewest samples whose Wilson interval at proportion ``p`` is at most ``width`` wide.

    The width decreases with ``n``: found by bisection. ``p`` is the current estimate, so the
    figure is what a campaign of that size would give if the proportion stayed the same.

    Parameters
    ----------
    p : float
        the proportion (the current estimate).
    width : float
        the width asked for, in (0, 1).
    confidence : float, optional
        the interval's confidence level.
    n_max : int, optional
        the largest count searched; returned when even that many are not enough.

    Returns
    -------
    int
        the samples needed.

    Raises
    ------
    ValueError
        ``width`` outside (0, 1).
    """
    if not (0.0 < width < 1.0):
        raise ValueError(f"width = {width} must lie in (0, 1)")
    lo, hi = 1, 1
    while wilson_width(p, hi, confidence) > width:
        hi *= 2
        if hi > n_max:
            return n_max
    while lo < hi:
        mid = (lo + hi) // 2
        if wilson_width(p, mid, confidence) <= width:
            hi = mid
        else:
            lo = mid + 1
    return lo


class ResultPart:
    """``to_dict()`` of a frozen part: its fields by name, nested parts expanded (tuples as lists)."""

    def to_dict(self) -> dict[str, Any]:
        """The fields by name as JSON data.

        Returns
        -------
        dict[str, Any]
            the fields, nested parts expanded.
        """
        return fields_to_jsonable(self)


@dataclass(frozen=True)
class Distribution(ResultPart):
    """Percentiles 5, 50, 95, 99, 100 and the mean of a metric over the ``ok`` samples.

    Attributes
    ----------
    p5, p50, p95, p99, p100 : float
        the percentiles.
    mean : float
        the mean.
    """

    p5: float
    p50: float
    p95: float
    p99: float
    p100: float
    mean: float


@dataclass(frozen=True)
class Metrics(ResultPart):
    """The distributions of the two figures of merit per axis (rad).

    Attributes
    ----------
    ape_rad, rpe_rad : PerAxis
        the :class:`Distribution` of the APE and of the RPE on each axis [rad].
    """

    ape_rad: PerAxis
    rpe_rad: PerAxis


@dataclass(frozen=True)
class Probability(ResultPart):
    """Probability that a sample meets a requirement: ``met`` of ``of``, with its interval.

    ``target_width``: the interval width asked for; ``samples_needed``: the samples whose Wilson
    interval would be that narrow at this estimate (:func:`samples_for_width`).

    Attributes
    ----------
    estimate : float
        ``met / of``.
    met : int
        samples that meet the requirement.
    of : int
        samples counted.
    interval : tuple[float, float]
        the interval's bounds.
    method : str
        the interval's method and confidence level.
    target_width : float
        the interval width asked for.
    samples_needed : int or None
        the samples whose Wilson interval would be that narrow at this estimate.
    """

    estimate: float
    met: int
    of: int
    interval: tuple[float, float]
    method: str
    target_width: float = 0.05
    samples_needed: int | None = None


@dataclass(frozen=True)
class WorstSample(ResultPart):
    """One of the samples of largest worst-axis RPE: its parameters and figures of merit (rad).

    Attributes
    ----------
    index : int
        the sample.
    parameters : Mapping[str, float]
        its parameter values.
    rpe_rad, ape_rad : PerAxis
        its figures of merit [rad].
    """

    index: int
    parameters: Mapping[str, float]
    rpe_rad: PerAxis
    ape_rad: PerAxis


@dataclass(frozen=True)
class Sensitivity(ResultPart):
    """Spearman rank correlation of one parameter with the worst-axis RPE (None: constant or too few),
    with its bootstrap percentile interval (``interval``, at the campaign's confidence, ``n_bootstrap``
    resamples of the samples, seeded: reproducible).

    Attributes
    ----------
    parameter : str
        the parameter.
    spearman_rho : float or None
        the rank correlation (None: constant or too few).
    p_value : float or None
        its p-value.
    interval : tuple[float, float] or None
        the bootstrap percentile interval of rho.
    n_bootstrap : int
        number of resamples (0: no interval).
    """

    parameter: str
    spearman_rho: float | None
    p_value: float | None
    interval: tuple[float, float] | None = None
    n_bootstrap: int = 0


@dataclass(frozen=True)
class FailedSample(ResultPart):
    """A sample recorded as failed, with its error.

    Attributes
    ----------
    index : int
        the sample.
    error : str or None
        its error.
    """

    index: int
    error: str | None


@dataclass(frozen=True)
class LosAxes(ResultPart):
    """One value per line-of-sight axis the mirror corrects (``x``, ``y``; rad for pointing errors).

    Attributes
    ----------
    x, y : Distribution
        the value of each axis (:func:`summarise_mirror`: the distribution of a corrected maximum).
    """

    x: Any
    y: Any


@dataclass(frozen=True)
class MirrorStatistics(ResultPart):
    """The samples with the mirror on their line of sight (the campaign's mirror stage).

    ``n``: the ``ok`` samples with a mirror record; ``ape_rad`` / ``rpe_rad``: the distributions of
    the corrected maxima per line-of-sight axis (rad); ``prob_ape_ok`` / ``prob_rpe_ok``: the
    probability that the corrected line of sight meets each requirement on both axes, with its
    Wilson interval and ``samples_needed``, as the campaign's own; ``rpe_gain``: the median over
    the samples of the uncorrected / corrected worst-axis RPE (over the same record);
    ``sensitivity``: Spearman of each parameter with the corrected worst-axis RPE, with its
    bootstrap interval.

    Attributes
    ----------
    n : int
        the ``ok`` samples with a mirror record.
    ape_rad, rpe_rad : LosAxes
        the distributions of the corrected maxima per line-of-sight axis (rad).
    prob_ape_ok, prob_rpe_ok : Probability
        the probability that the corrected line of sight meets each requirement on both axes.
    rpe_gain : float or None
        the median uncorrected / corrected worst-axis RPE.
    sensitivity : tuple[Sensitivity, ...]
        Spearman of each parameter with the corrected worst-axis RPE.
    """

    n: int
    ape_rad: LosAxes
    rpe_rad: LosAxes
    prob_ape_ok: Probability
    prob_rpe_ok: Probability
    rpe_gain: float | None
    sensitivity: tuple[Sensitivity, ...]


@dataclass(frozen=True)
class CampaignStatistics(ResultPart):
    """What the stored samples say (see :func:`summarise`).

    ``metrics``, ``prob_ape_ok`` and ``prob_rpe_ok`` are None when no sample is ``ok``
    (``metrics`` is then ``{}`` in :meth:`to_dict`).

    Attributes
    ----------
    n_samples : int
        the campaign's samples.
    n_done : int
        samples stored (ok or failed).
    n_ok, n_failed : int
        samples stored ok, and failed.
    failed : tuple[FailedSample, ...]
        each failed sample with its error.
    requirements : Requirements
        the APE and RPE requirements [rad].
    confidence : float
        the confidence level of the intervals.
    metrics : Metrics or None
        the distributions of the figures of merit.
    prob_ape_ok, prob_rpe_ok : Probability or None
        the probability that a sample meets each requirement.
    worst : tuple[WorstSample, ...]
        the samples of largest worst-axis RPE, worst first.
    sensitivity : tuple[Sensitivity, ...]
        the parameters by decreasing absolute Spearman rho with the worst-axis RPE.
    mirror : MirrorStatistics or None
        the mirror stage's statistics (None without it).
    """

    n_samples: int
    n_done: int
    n_ok: int
    n_failed: int
    failed: tuple[FailedSample, ...]
    requirements: Requirements
    confidence: float
    metrics: Metrics | None
    prob_ape_ok: Probability | None
    prob_rpe_ok: Probability | None
    worst: tuple[WorstSample, ...]
    sensitivity: tuple[Sensitivity, ...]
    mirror: MirrorStatistics | None = None

    def to_dict(self) -> dict[str, Any]:
        """The fields by name as JSON data (``metrics`` ``{}`` when no sample is ok).

        Returns
        -------
        dict[str, Any]
            the fields (``mirror`` left out when None).
        """
        out = fields_to_jsonable(self)
        if self.metrics is None:
            out["metrics"] = {}
        if self.mirror is None:
            del out["mirror"]
        return out

def spearman_ranking(params: np.ndarray, names: Sequence[str], y: np.ndarray) -> list[dict]:
    """Parameters by decreasing |Spearman rho| with ``y``; a constant column has rho None.

    Parameters
    ----------
    params : ndarray, shape (n, d)
        the samples' parameter values, one column per name.
    names : sequence of str
        the columns' names.
    y : ndarray, shape (n,)
        the figure correlated with (rho None for all when fewer than 3 samples).

    Returns
    -------
    list of dict
        ``parameter``, ``spearman_rho`` and ``p_value`` of each parameter.
    """
    from scipy.stats import spearmanr

    out = []
    for j, n in enumerate(names):
        x = params[:, j]
        if y.size < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
            out.append({"parameter": n, "spearman_rho": None, "p_value": None})
            continue
        r = spearmanr(x, y)
        out.append({"parameter": n, "spearman_rho": float(r.statistic), "p_value": float(r.pvalue)})
    return sorted(out, key=lambda d: -abs(d["spearman_rho"]) if d["spearman_rho"] is not None else 1.0)


def bootstrap_spearman(x: np.ndarray, y: np.ndarray, *, n_boot: int = 1000, confidence: float = 0.95,
                       seed: int = 0) -> tuple[float, float] | None:
    """Percentile bootstrap interval of Spearman's rho of ``x`` and ``y`` (Efron and Tibshirani 1993, ch. 13).

    ``n_boot`` resamples of the pairs with replacement (``numpy.random.default_rng(seed)``), rho of
    each from average ranks (ties), resamples where either side is constant dropped. None when
    fewer than 3 pairs or fewer than half the resamples give a rho.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        the pairs.
    n_boot : int, optional
        number of resamples.
    confidence : float, optional
        the interval's confidence level.
    seed : int, optional
        seed of the resampling.

    Returns
    -------
    tuple[float, float] or None
        the interval's bounds.
    """
    from scipy.stats import rankdata

    x = np.asarray(x, float)
    y = np.asarray(y, float)
    n = x.size
    if n < 3:
        return None
    idx = np.random.default_rng(seed).integers(0, n, size=(n_boot, n))
    rx = rankdata(x[idx], axis=1)
    ry = rankdata(y[idx], axis=1)
    rx -= rx.mean(axis=1, keepdims=True)
    ry -= ry.mean(axis=1, keepdims=True)
    den = np.sqrt((rx * rx).sum(axis=1) * (ry * ry).sum(axis=1))
    good = den > 0
    if good.sum() < n_boot / 2:
        return None
    rho = (rx * ry).sum(axis=1)[good] / den[good]
    a = 100.0 * (1.0 - confidence) / 2.0
    return float(np.percentile(rho, a)), float(np.percentile(rho, 100.0 - a))


def summarise(records: Sequence[Mapping], names: Sequence[str],
              requirements: Requirements | Mapping[str, float], *, n_samples: int, n_worst: int = 5,
              confidence: float = 0.95, interval_width: float = 0.05, n_bootstrap: int = 1000) -> CampaignStatistics:
    """The campaign's statistics from its stored records.

    Each ``ok`` record holds ``parameters`` (name -> value) and ``ape_rad`` / ``rpe_rad`` (axis ->
    value, the sample's pointing figure of merit); ``requirements`` holds ``ape_rad`` and
    ``rpe_rad``. A requirement is met by a sample when every axis is at or below it. Worst =
    largest RPE over the axes. Sensitivity on the worst-axis RPE, each rho with its bootstrap
    interval (:func:`bootstrap_spearman`, ``n_bootstrap`` resamples); each probability with the
    samples its Wilson interval needs to be ``interval_width`` wide (:func:`samples_for_width`).

    Parameters
    ----------
    records : sequence of mapping
        the stored records (``ok`` and ``failed``).
    names : sequence of str
        the campaign's parameters.
    requirements : Requirements or Mapping[str, float]
        the APE and RPE requirements [rad].
    n_samples : int
        the campaign's samples.
    n_worst : int, optional
        number of worst samples listed.
    confidence : float, optional
        the confidence level of the intervals.
    interval_width : float, optional
        the interval width ``samples_needed`` aims at.
    n_bootstrap : int, optional
        resamples of each bootstrap interval.

    Returns
    -------
    CampaignStatistics
        the statistics.
    """
    if not isinstance(requirements, Requirements):
        requirements = Requirements(float(requirements["ape_rad"]), float(requirements["rpe_rad"]))
    ok = [r for r in records if r.get("status") == "ok"]
    failed = tuple(FailedSample(int(r["index"]), r.get("error")) for r in records if r.get("status") == "failed")
    common = dict(n_samples=int(n_samples), n_done=len(records), n_ok=len(ok), n_failed=len(failed), failed=failed,
                  requirements=requirements, confidence=confidence)
    if not ok:
        return CampaignStatistics(**common, metrics=None, prob_ape_ok=None, prob_rpe_ok=None, worst=(), sensitivity=())
    dists = {}
    for m in ("ape_rad", "rpe_rad"):
        per_axis = []
        for a in AXES:
            v = np.array([r[m][a] for r in ok], float)
            per_axis.append(Distribution(*(float(np.percentile(v, p)) for p in PERCENTILES), mean=float(v.mean())))
        dists[m] = PerAxis(*per_axis)
    probs = {m: _probability([max(r[m][a] for a in AXES) for r in ok], getattr(requirements, m), confidence,
                             interval_width) for m in ("ape_rad", "rpe_rad")}
    worst_rpe = np.array([max(r["rpe_rad"][a] for a in AXES) for r in ok])
    order = np.argsort(-worst_rpe, kind="stable")[:n_worst]
    worst = tuple(WorstSample(int(ok[i]["index"]), dict(ok[i]["parameters"]), PerAxis.of(ok[i]["rpe_rad"]),
                              PerAxis.of(ok[i]["ape_rad"])) for i in order)
    sens = _sensitivity(ok, names, worst_rpe, confidence, n_bootstrap)
    return CampaignStatistics(**common, metrics=Metrics(**dists), prob_ape_ok=probs["ape_rad"],
                              prob_rpe_ok=probs["rpe_rad"], worst=worst, sensitivity=sens,
                              mirror=summarise_mirror(ok, names, requirements, confidence=confidence,
                                                      interval_width=interval_width, n_bootstrap=n_bootstrap))


def _probability(worst_axis: Sequence[float], limit: float, confidence: float, interval_width: float) -> Probability:
    k = sum(1 for v in worst_axis if v <= limit)
    n = len(worst_axis)
    lo, hi = wilson_interval(k, n, confidence)
    return Probability(k / n, k, n, (lo, hi), f"Wilson score interval, {confidence:.0%}", float(interval_width),
                       samples_for_width(k / n, interval_width, confidence))


def _sensitivity(ok: Sequence[Mapping], names: Sequence[str], y: np.ndarray, confidence: float,
                 n_bootstrap: int) -> tuple[Sensitivity, ...]:
    P = np.array([[r["parameters"][n] for n in names] for r in ok], float).reshape(len(ok), len(names))
    col = {n: j for j, n in enumerate(names)}
    return tuple(Sensitivity(**d, **({"interval": bootstrap_spearman(P[:, col[d["parameter"]]], y,
                                                                     n_boot=n_bootstrap, confidence=confidence),
                                      "n_bootstrap": n_bootstrap} if d["spearman_rho"] is not None else {}))
                 for d in spearman_ranking(P, names, y))


def summarise_mirror(ok: Sequence[Mapping], names: Sequence[str], requirements: Requirements, *,
                     confidence: float = 0.95, interval_width: float = 0.05,
                     n_bootstrap: int = 1000) -> MirrorStatistics | None:
    """The mirror statistics of the ``ok`` records that hold an ``fsm`` part (None when none does).

    A requirement is met with the mirror when both line-of-sight axes (x, y) of the corrected
    line of sight are at or below it; the probabilities follow the same rules as the campaign's
    (Wilson score interval, ``samples_needed``).

    Parameters
    ----------
    ok : sequence of mapping
        the ``ok`` records.
    names : sequence of str
        the campaign's parameters.
    requirements : Requirements
        the APE and RPE requirements [rad].
    confidence : float, optional
        the confidence level of the intervals.
    interval_width : float, optional
        the interval width ``samples_needed`` aims at.
    n_bootstrap : int, optional
        resamples of each bootstrap interval.

    Returns
    -------
    MirrorStatistics or None
        the statistics.
    """
    rows = [r for r in ok if r.get("fsm")]
    if not rows:
        return None
    fsm = [r["fsm"] for r in rows]
    dists = {}
    for m in ("ape_max_rad", "rpe_max_rad"):
        per_axis = []
        for a in LOS_AXES:
            v = np.array([f[m][a] for f in fsm], float)
            per_axis.append(Distribution(*(float(np.percentile(v, p)) for p in PERCENTILES), mean=float(v.mean())))
        dists[m] = LosAxes(*per_axis)
    worst = {m: [max(f[m][a] for a in LOS_AXES) for f in fsm] for m in ("ape_max_rad", "rpe_max_rad")}
    open_rpe = np.array([max(f["rpe_open_max_rad"][a] for a in LOS_AXES) for f in fsm], float)
    corrected = np.array(worst["rpe_max_rad"], float)
    gains = open_rpe[corrected > 0] / corrected[corrected > 0]
    return MirrorStatistics(
        n=len(rows), ape_rad=dists["ape_max_rad"], rpe_rad=dists["rpe_max_rad"],
        prob_ape_ok=_probability(worst["ape_max_rad"], requirements.ape_rad, confidence, interval_width),
        prob_rpe_ok=_probability(worst["rpe_max_rad"], requirements.rpe_rad, confidence, interval_width),
        rpe_gain=float(np.median(gains)) if gains.size else None,
        sensitivity=_sensitivity(rows, names, corrected, confidence, n_bootstrap))
