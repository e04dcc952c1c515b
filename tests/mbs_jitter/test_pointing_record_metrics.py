"""record_metrics: every convention's statistics in one compiled pass, against the metric histories.

References: the array path (:func:`mbs_jitter.pointing.pointing_metrics` and :func:`rpe_by_convention`,
which form the histories and take their statistics), and for the RMS the correctly rounded sum of the
histories' squares (``math.fsum``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from mbs_jitter.pointing import (CONVENTIONS, PointingInputError, metric_histories, pointing_metrics,
                                 record_metrics, rpe_by_convention)


def _record(n: int, dt: float, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """A pointing error with a drift, two lines and noise, three axes of different scales [rad]."""
    rng = np.random.default_rng(seed)
    t = dt * np.arange(n)
    e = np.empty((n, 3))
    e[:, 0] = 1e-6 + 2e-9 * t + 3e-8 * np.sin(2 * np.pi * 7.3 * t) + 1e-9 * rng.normal(size=n)
    e[:, 1] = 4e-8 * np.sin(2 * np.pi * 31.0 * t + 0.4) + 5e-9 * rng.normal(size=n)
    e[:, 2] = 1e-13 * np.cos(2 * np.pi * 0.7 * t) + 1e-14 * rng.normal(size=n)
    return t, e


CASES = [
    (0.1, 5.0, "all"), (0.1, 5.0, "centred"), (0.1, 5.0, "trailing"), (0.1, 5.0, "disjoint"),
    # window and settling time not whole multiples of the step (fractional window edges)
    (0.0517, 3.33, "all"), (0.0517, 3.33, "centred"), (0.1003, 7.00007, "trailing"), (0.0517, 3.33, "disjoint"),
]


@pytest.fixture(scope="module")
def record():
    return _record(100_001, 2e-4)


@pytest.mark.parametrize("window, settle, convention", CASES)
def test_one_pass_equals_the_histories_statistics(record, window, settle, convention):
    t, e = record
    m, rpe = record_metrics(t, e, window_s=window, settle_s=settle, convention=convention)
    ref = pointing_metrics(t, e, window_s=window, settle_s=settle, convention=convention)
    others = rpe_by_convention(t, e, window_s=window, settle_s=settle,
                               conventions=[c for c in CONVENTIONS if c != convention])
    assert m.assumptions == ref.assumptions
    for name in ("ape", "mpe", "rpe"):
        got, exp = getattr(m, name), getattr(ref, name)
        # the same arithmetic per instant: maxima and percentiles to the last bit
        assert got.max_rad() == exp.max_rad()
        for ax in "xyz":
            assert got[ax].percentiles_rad == exp[ax].percentiles_rad
            assert got[ax].rms_rad == pytest.approx(exp[ax].rms_rad, rel=1e-12, abs=0.0)
    assert list(rpe) == list(CONVENTIONS)
    assert rpe[convention] is m.rpe
    for c in CONVENTIONS:
        exp = ref.rpe if c == convention else others[c]
        assert rpe[c].max_rad() == exp.max_rad()
        for ax in "xyz":
            assert rpe[c][ax].rms_rad == pytest.approx(exp[ax].rms_rad, rel=1e-12, abs=0.0)
            if c != convention:
                assert rpe[c][ax].percentiles_rad == ()


@pytest.mark.parametrize("convention", ["all", "disjoint"])
def test_one_pass_rms_is_the_correctly_rounded_one(record, convention):
    # compensated running sums: the RMS of the exact sum of the squares, where the two-pass RMS (scaled,
    # summed by numpy.einsum) carries the rounding of its sum (up to 1.6e-12 relative on 5e6 samples)
    t, e = record
    m, _ = record_metrics(t, e, window_s=0.0517, settle_s=3.33, convention=convention)
    h = metric_histories(t, e, window_s=0.0517, settle_s=3.33, convention=convention)
    for name in ("APE", "MPE", "RPE"):
        x = h.history(name)
        for j, ax in enumerate("xyz"):
            exact = math.sqrt(math.fsum(v * v for v in x[:, j].tolist()) / x.shape[0])
            assert m[name][ax].rms_rad == pytest.approx(exact, rel=2.3e-16, abs=0.0)


def test_a_sinusoid_has_its_rms():
    # e = A sin(w t) over whole periods: RMS(APE) = A / sqrt(2); the disjoint windows of one period each
    # have zero mean, so MPE = 0 to rounding and RPE = APE
    dt, f, a = 1e-3, 5.0, 2e-7
    t = dt * np.arange(int(round(4.0 / dt)) + 1)
    e = a * np.sin(2 * np.pi * f * t)
    m, rpe = record_metrics(t, e, window_s=0.2, settle_s=1.0, convention="disjoint", axes=("y",))
    assert m.ape["y"].rms_rad == pytest.approx(a / np.sqrt(2), rel=1e-3)
    assert m.mpe["y"].max_abs_rad < 1e-12 * a
    assert rpe["disjoint"]["y"].rms_rad == pytest.approx(a / np.sqrt(2), rel=1e-3)
    assert m.ape["y"].max_abs_rad == pytest.approx(a, rel=1e-6)


def test_bad_records_are_refused_as_by_the_array_path():
    t, e = _record(1001, 1e-3)
    with pytest.raises(PointingInputError, match="exceeds the record length"):
        record_metrics(t, e, window_s=2.0, settle_s=0.0)
    with pytest.raises(PointingInputError, match="disjoint window"):
        record_metrics(t, e, window_s=0.1, settle_s=0.95, convention="disjoint")
    with pytest.raises(PointingInputError, match="convention"):
        record_metrics(t, e, window_s=0.1, settle_s=0.1, conventions=["every"])
    with pytest.raises(PointingInputError, match="percentiles"):
        record_metrics(t, e, window_s=0.1, settle_s=0.1, percentiles=(101.0,))
    bad = e.copy()
    bad[10, 1] = np.nan
    with pytest.raises(PointingInputError, match="finite"):
        record_metrics(t, bad, window_s=0.1, settle_s=0.1)


def test_tiny_errors_take_the_two_pass_rms():
    # squares below the double range would underflow in a running sum: the scaled two-pass RMS is used
    t, e = _record(20_001, 1e-3)
    e = e * 1e-160
    m, rpe = record_metrics(t, e, window_s=0.1, settle_s=1.0)
    ref = pointing_metrics(t, e, window_s=0.1, settle_s=1.0)
    assert m.rpe.rms_rad() == ref.rpe.rms_rad() and m.ape.rms_rad() == ref.ape.rms_rad()
    assert all(v > 0.0 for v in m.rpe.rms_rad().values())


@pytest.mark.parametrize("span, n, i0", [(1, 50, 0), (4, 200, 17), (9, 1000, 3), (10, 1000, 40), (49, 997, 100)])
def test_block_extremes_are_the_queues(span, n, i0):
    # the van Herk / Gil-Werman blocks against the monotone queues of every_window, the extremes with ties
    # (means rounded to few values) and runs cut at both ends of the record
    from mbs_jitter._kernels.windows import sliding_extremes, sliding_extremes_blocks

    rng = np.random.default_rng(span)
    e = rng.normal(size=n)
    means = np.round(rng.normal(size=n), 1)
    s_first = max(0, i0 - span)
    s_last = n - 1 - span
    j_last = min(n - 1, s_last + span)
    m = s_last - s_first + 1
    e_j = e[i0:j_last + 1]
    q_mpe, q_rpe = np.empty(e_j.size), np.empty(e_j.size)
    b_mpe, b_rpe = np.empty(e_j.size), np.empty(e_j.size)
    sliding_extremes(e_j, means[:m], s_first, s_last, i0, span, q_mpe, q_rpe)
    sliding_extremes_blocks(e_j, means[:m], s_first, s_last, i0, span, b_mpe, b_rpe, np.empty((4, m)))
    np.testing.assert_array_equal(b_mpe, q_mpe)
    np.testing.assert_array_equal(b_rpe, q_rpe)
    # and the definition: the extremes of the means of the windows that contain each instant
    for r in range(0, e_j.size, 7):
        j = i0 + r
        run = means[max(s_first, j - span) - s_first: min(j, s_last) - s_first + 1]
        up, down = e_j[r] - run.min(), run.max() - e_j[r]
        assert b_rpe[r] == (up if up >= down else -down)


@pytest.mark.parametrize("n, dt, window, settle", [
    (30_001, 1e-3, 0.001, 0.5),     # span 1: blocks of two means, thousands of chunks
    (30_001, 1e-3, 0.0093, 2.217),  # span 9, fractional window and settling edges
    (20_000, 1e-3, 0.2501, 1.0),    # span 250, a fractional edge, a record of even length
    (9_000, 1e-3, 4.4, 0.3),        # one window spans more than a block of instants
])
def test_blocked_passes_give_every_instant_as_the_histories(n, dt, window, settle):
    # the passes run in blocks of instants and chunks of window means (pointing_windows._BLOCK): every
    # instant's MPE and RPE must be the histories' (maxima to the last bit, and the sums of squares the
    # correctly rounded sums of the histories' squares, so no instant is lost or counted twice), and an
    # RPE-only pass the RPE of the full pass to the last bit
    from mbs_jitter import pointing_windows as W

    t, e = _record(n, dt, seed=n)
    got = W.convention_statistics(e, dt, window, settle, CONVENTIONS)
    rpe_only = W.convention_statistics(e, dt, window, settle, CONVENTIONS, rpe_only=CONVENTIONS)
    for conv in CONVENTIONS:
        h = metric_histories(t, e, window_s=window, settle_s=settle, convention=conv)
        g = got[conv]
        assert (g.first, g.last, g.n) == (int(np.argmax(t >= h.t_s[0])), int(np.argmax(t >= h.t_s[-1])), h.t_s.size)
        for r, name in enumerate(("APE", "MPE", "RPE")):
            x = h.history(name)
            np.testing.assert_array_equal(g.max_abs[r], np.abs(x).max(axis=0))
            for j in range(3):
                exact = math.fsum(v * v for v in x[:, j].tolist())
                assert g.sum_sq[r, j] == pytest.approx(exact, rel=4.5e-16, abs=0.0)
        np.testing.assert_array_equal(rpe_only[conv].max_abs[2], g.max_abs[2])
        np.testing.assert_array_equal(rpe_only[conv].sum_sq[2], g.sum_sq[2])
        assert np.isnan(rpe_only[conv].max_abs[:2]).all() and np.isnan(rpe_only[conv].sum_sq[:2]).all()


@pytest.mark.parametrize("n", [1, 2, 3, 10, 1001, 100_000])
def test_percentiles_are_numpys_to_the_last_bit(n):
    # percentiles_of: the order statistics by numpy.partition and numpy.percentile's "linear" interpolation,
    # on values with ties, zeros and a wide range, at percentiles on and between the ranks
    from mbs_jitter.pointing_windows import percentiles_of

    rng = np.random.default_rng(n)
    pct = (0.0, 1e-3, 12.5, 33.3, 50.0, 95.0, 99.0, 99.73, 99.9999, 100.0)
    for x in (np.abs(rng.normal(size=n)) * 10.0 ** rng.integers(-9, 3, size=n), np.round(rng.random(n), 1),
              np.zeros(n)):
        exp = np.percentile(x, pct)
        got = percentiles_of(x.copy(), pct, float(x.max()))
        np.testing.assert_array_equal(got, exp)


def test_record_checks_in_one_pass_refuse_as_before():
    # the finiteness and step-spread checks (one compiled pass): a step off by 2e-6 of dt is refused, one
    # off by 5e-7 accepted (pointing._DT_RTOL = 1e-6); an inf in t or in a column is refused
    t, e = _record(5001, 1e-3)
    for bump, ok in ((2e-6, False), (5e-7, True)):
        tb = t.copy()
        tb[2000:] += bump * 1e-3
        if ok:
            record_metrics(tb, e, window_s=0.1, settle_s=1.0)
        else:
            with pytest.raises(PointingInputError, match="uniformly"):
                record_metrics(tb, e, window_s=0.1, settle_s=1.0)
    tb = t.copy()
    tb[-1] = np.inf
    with pytest.raises(PointingInputError, match="finite"):
        record_metrics(tb, e, window_s=0.1, settle_s=1.0)
    eb = e.copy()
    eb[-1, 2] = -np.inf
    with pytest.raises(PointingInputError, match="finite"):
        record_metrics(t, eb, window_s=0.1, settle_s=1.0)


@pytest.mark.parametrize("n", [3, 8, 9, 16, 127, 128, 129, 130, 257, 1000, 8193, 100_001, 5_000_001])
def test_mean_step_is_numpys_to_the_last_bit(n):
    # record_checks: the mean step by numpy's pairwise summation of the steps, without the array of steps,
    # equal to numpy.diff(t).mean() (the dt every window position and integral is formed with)
    from mbs_jitter._kernels.windows import record_checks

    rng = np.random.default_rng(n)
    for t in (2e-4 * np.arange(n), 1e3 + np.cumsum(rng.random(n)), (0.37 * np.arange(2 * n))[::2]):
        finite, dt, spread = record_checks(t, np.zeros((t.size, 1)))
        steps = np.diff(t)
        assert finite and dt == steps.mean() and spread == np.max(np.abs(steps - steps.mean()))
