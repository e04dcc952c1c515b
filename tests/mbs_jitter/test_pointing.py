"""Tests of mbs_jitter.pointing: closed forms of the spec, time vs frequency domain, invariants."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mbs_jitter.pointing import (
    DEFAULT_CONVENTION,
    DEFAULT_SETTLE_S,
    DEFAULT_WINDOW_S,
    PointingInputError,
    exact_weight,
    metric_histories,
    metric_variances_from_lines,
    metric_variances_from_psd,
    metric_variances_from_system,
    pointing_metrics,
    window_statistics,
    rational_weight,
    rational_weight_filter,
)

W = 0.1  # window of the requirement, s (reference-case.md)


def _sinc_half(f_hz: float, window_s: float = W) -> float:
    """sinc(x/2) with x = omega Delta t (pointing-metrics.md)."""
    x = 2 * np.pi * f_hz * window_s
    return float(np.sin(x / 2) / (x / 2))


def _sine(f_hz: float, amp: float, dt: float, duration: float, phase: float = 0.3):
    t = np.arange(0.0, duration, dt)
    return t, amp * np.sin(2 * np.pi * f_hz * t + phase)


def test_defaults_are_the_stated_ones():
    # pointing-metrics.md / reference-case.md: 100 ms window, 100 s settling; a verification defaults to the
    # strict convention, every window and every instant in it (issue 21).
    assert DEFAULT_WINDOW_S == pytest.approx(0.1, rel=0, abs=0)
    assert DEFAULT_SETTLE_S == pytest.approx(100.0, rel=0, abs=0)
    assert DEFAULT_CONVENTION == "all"


@pytest.mark.parametrize("f_hz", [0.7, 3.3, 7.3, 13.1])
def test_sinusoid_centred_mpe_and_rpe_closed_forms(f_hz):
    # pointing-metrics.md: the MPE of A sin(w t) has amplitude A |sinc(x/2)|; with a centred window
    # the RPE is (1 - sinc(x/2)) times the sinusoid, amplitude A |1 - sinc(x/2)|.
    # Trapezoid error ~ (w dt)^2 / 12 < 1e-7 at dt = 1e-5 s.
    amp = 2.0e-6
    t, e = _sine(f_hz, amp, 1e-5, 4.0)
    m = pointing_metrics(t, e, window_s=W, settle_s=1.0, convention="centred")
    s = _sinc_half(f_hz)
    assert m.mpe["x"].max_abs_rad == pytest.approx(amp * abs(s), rel=1e-6)
    assert m.rpe["x"].max_abs_rad == pytest.approx(amp * abs(1 - s), rel=1e-6)
    assert m.ape["x"].max_abs_rad == pytest.approx(amp, rel=1e-6)


def _peak_over_windows(f_hz: float, window_s: float = W) -> float:
    """Peak of |e(t) - window mean| over every placement and every t in the window, for e = sin(w t).

    Window algebra on e^{jwt} (pointing-metrics.md): with the window centred on c and t = c + tau,
    e(t) - mean = Im(e^{jwc} (e^{jw tau} - s)), s = sinc(x/2); over every c its peak is
    |e^{j theta} - s| = sqrt(1 - 2 s cos(theta) + s^2), theta = w tau in [-x/2, x/2]. Largest at
    theta = min(x/2, pi) when s >= 0, at theta = 0 (1 + |s|) when s < 0.
    """
    x = 2 * np.pi * f_hz * window_s
    s = _sinc_half(f_hz, window_s)
    if s < 0:
        return 1.0 - s
    return float(np.sqrt(1 + s * s - 2 * s * np.cos(min(x / 2, np.pi))))


@pytest.mark.parametrize("f_hz", [0.7, 3.3, 7.3])
def test_sinusoid_trailing_mpe_and_rpe_closed_forms(f_hz):
    # The trailing mean of A sin(w t) over [t - Dt, t] is A sinc(x/2) sin(w t - x/2): the RPE is
    # (1 - e^{-jx/2} sinc(x/2)) times the sinusoid, amplitude A sqrt(1 - 2 sinc(x) + sinc^2(x/2))
    # (sinc(x) = sin(x)/x; direct integration). Trapezoid error ~ (w dt)^2 / 12 < 1e-7 at dt = 1e-5 s.
    amp = 2.0e-6
    t, e = _sine(f_hz, amp, 1e-5, 4.0)
    m = pointing_metrics(t, e, window_s=W, settle_s=1.0, convention="trailing")
    s = _sinc_half(f_hz)
    x = 2 * np.pi * f_hz * W
    assert m.mpe["x"].max_abs_rad == pytest.approx(amp * abs(s), rel=1e-6)
    assert m.rpe["x"].max_abs_rad == pytest.approx(amp * np.sqrt(1 - 2 * np.sin(x) / x + s * s), rel=1e-6)
    h = metric_histories(t, e, window_s=W, settle_s=1.0, convention="trailing")
    np.testing.assert_allclose(h.mpe_rad[:, 0], amp * s * np.sin(2 * np.pi * f_hz * h.t_s + 0.3 - x / 2),
                               rtol=0, atol=1e-6 * amp)
    assert h.t_s[0] == pytest.approx(1.0, abs=1e-9)  # the window of the first instant reaches back


@pytest.mark.parametrize("f_hz", [0.7, 3.3, 7.3, 13.1, 25.0])
def test_sinusoid_every_window_closed_forms(f_hz):
    # "all": the largest window mean is A |sinc(x/2)| (the means form a sinusoid of that amplitude over
    # the placements), the RPE peak the window algebra's (_peak_over_windows); for x <= 2 pi the peak is
    # at the window's edge and equals the trailing RPE amplitude (sinc(x) = sinc(x/2) cos(x/2)).
    # 3 s of placements hold two periods of 0.7 Hz; start grid 1e-5 s: error ~ (w dt)^2 < 1e-6.
    amp = 2.0e-6
    t, e = _sine(f_hz, amp, 1e-5, 4.0)
    m = pointing_metrics(t, e, window_s=W, settle_s=1.0, convention="all")
    s = _sinc_half(f_hz)
    x = 2 * np.pi * f_hz * W
    assert m.mpe["x"].max_abs_rad == pytest.approx(amp * abs(s), rel=1e-6)
    assert m.rpe["x"].max_abs_rad == pytest.approx(amp * _peak_over_windows(f_hz), rel=1e-6)
    assert m.ape["x"].max_abs_rad == pytest.approx(amp, rel=1e-6)
    if x <= 2 * np.pi:
        trailing = np.sqrt(1 - 2 * np.sin(x) / x + s * s)
        assert m.rpe["x"].max_abs_rad == pytest.approx(amp * trailing, rel=1e-6)
    # the history holds every sample after settling (every instant has a window within the record)
    assert m.assumptions.t_start_s == pytest.approx(1.0, abs=1e-9)
    assert m.assumptions.t_end_s == pytest.approx(t[-1], abs=1e-12)


@pytest.mark.parametrize("f_hz", [0.7, 7.3, 13.1])
def test_sinusoid_disjoint_window_means_closed_form(f_hz):
    # Mean of A sin(w t + p) over [a, a + Dt] = A sinc(x/2) sin(w (a + Dt/2) + p) (direct integration).
    amp, phase = 1.0e-6, 0.3
    t, e = _sine(f_hz, amp, 1e-5, 3.0, phase)
    h = metric_histories(t, e, window_s=W, settle_s=0.5, convention="disjoint")
    k = np.floor((h.t_s - 0.5) / W + 1e-9)
    centre = 0.5 + (k + 0.5) * W
    expected = amp * _sinc_half(f_hz) * np.sin(2 * np.pi * f_hz * centre + phase)
    np.testing.assert_allclose(h.mpe_rad[:, 0], expected, rtol=0, atol=1e-6 * amp)
    np.testing.assert_allclose(h.rpe_rad[:, 0], e[np.isin(t, h.t_s)] - expected, rtol=0, atol=1e-6 * amp)


def test_sinusoid_peak_rpe_over_window_placements():
    # With t anywhere in a window placed anywhere, the RPE peak is
    # A * sqrt(1 + s^2 - 2 s cos(min(x/2, pi))), s = sinc(x/2) >= 0 (window algebra on e^{jwt}).
    # Disjoint windows of a frequency incommensurate with the window sample every placement over a long
    # run; the finite run reaches the peak within 1e-3.
    f_hz, amp = 2.9, 1.0e-6
    t, e = _sine(f_hz, amp, 2e-4, 400.0)
    m = pointing_metrics(t, e, window_s=W, settle_s=0.0, convention="disjoint")
    s = _sinc_half(f_hz)
    x = 2 * np.pi * f_hz * W
    peak = amp * np.sqrt(1 + s * s - 2 * s * np.cos(min(x / 2, np.pi)))
    assert m.rpe["x"].max_abs_rad == pytest.approx(peak, rel=1e-3)
    assert m.rpe["x"].max_abs_rad <= peak * (1 + 1e-9)


@pytest.mark.parametrize("f_hz", [0.7, 7.3, 13.1, 31.0])
def test_line_spectrum_closed_forms_exact_weights(f_hz):
    # pointing-metrics.md: var = A^2/2 |F|^2 with |F|^2 = sinc^2, 1 - sinc^2 (disjoint), (1 - sinc)^2 (centred).
    amp = 3.0e-7
    s = _sinc_half(f_hz)
    d = metric_variances_from_lines([f_hz], [amp], window_s=W, convention="disjoint")
    c = metric_variances_from_lines([f_hz], [amp], window_s=W, convention="centred")
    assert d.mpe.variance_exact_rad2[0] == pytest.approx(amp**2 / 2 * s * s, rel=1e-12)
    assert d.rpe.variance_exact_rad2[0] == pytest.approx(amp**2 / 2 * (1 - s * s), rel=1e-12)
    assert c.rpe.variance_exact_rad2[0] == pytest.approx(amp**2 / 2 * (1 - s) ** 2, rel=1e-12)
    assert d.ape.variance_exact_rad2[0] == pytest.approx(amp**2 / 2, rel=1e-12)
    # trailing: |1 - e^{-jx/2} sinc(x/2)|^2 = 1 - 2 sinc(x) + sinc^2(x/2); "all" has the statistical weight
    x = 2 * np.pi * f_hz * W
    tr = metric_variances_from_lines([f_hz], [amp], window_s=W, convention="trailing")
    assert tr.rpe.variance_exact_rad2[0] == pytest.approx(amp**2 / 2 * (1 - 2 * np.sin(x) / x + s * s), rel=1e-12)
    assert tr.mpe.variance_exact_rad2[0] == pytest.approx(amp**2 / 2 * s * s, rel=1e-12)
    al = metric_variances_from_lines([f_hz], [amp], window_s=W, convention="all")
    assert al.rpe.variance_exact_rad2[0] == pytest.approx(d.rpe.variance_exact_rad2[0], rel=1e-12)
    assert al.to_dict()["convention"] == "all"


def test_time_domain_variance_of_sinusoid_matches_exact_weight_within_1e6():
    # A long record of whole periods: the time-domain MPE/RPE variance equals A^2/2 |F|^2 of the
    # centred weights (pointing-metrics.md) to the trapezoid error.
    f_hz, amp, dt = 5.0, 1.0e-6, 1e-5
    t, e = _sine(f_hz, amp, dt, 10.0 + 0.1 + dt / 2, phase=0.0)
    h = metric_histories(t, e, window_s=W, settle_s=0.05, convention="centred")
    # 10 s = 50 periods of samples with centred windows inside the record
    sel = h.t_s < h.t_s[0] + 10.0 - dt / 2
    var_mpe = np.mean(h.mpe_rad[sel, 0] ** 2)
    var_rpe = np.mean(h.rpe_rad[sel, 0] ** 2)
    omega = 2 * np.pi * f_hz
    assert var_mpe == pytest.approx(amp**2 / 2 * exact_weight("MPE", omega, W, "centred"), rel=1e-6)
    assert var_rpe == pytest.approx(amp**2 / 2 * exact_weight("RPE", omega, W, "centred"), rel=1e-6)


def _multi_harmonic(dt: float, duration: float):
    rng = np.random.default_rng(7)
    freqs = np.array([0.37, 1.9, 3.024, 6.1, 11.7, 24.2, 48.384])  # incommensurate lines, Hz
    amps = np.array([5.0, 2.0, 3.0, 1.0, 0.6, 0.3, 0.2]) * 1e-8
    phases = rng.uniform(0, 2 * np.pi, freqs.size)
    t = np.arange(0.0, duration, dt)
    e = (amps[None, :] * np.sin(2 * np.pi * freqs[None, :] * t[:, None] + phases[None, :])).sum(axis=1)
    return t, e, freqs, amps


def test_time_domain_variance_of_sinusoid_trailing_matches_exact_weight():
    # The trailing RPE of a sinusoid is a sinusoid of amplitude A |F|: its mean square over whole
    # periods is A^2/2 (1 - 2 sinc(x) + sinc^2(x/2)) to the trapezoid error.
    f_hz, amp, dt = 5.0, 1.0e-6, 1e-5
    t, e = _sine(f_hz, amp, dt, 10.0 + 0.1 + dt / 2, phase=0.0)
    h = metric_histories(t, e, window_s=W, settle_s=0.1, convention="trailing")
    sel = h.t_s < h.t_s[0] + 10.0 - dt / 2
    omega = 2 * np.pi * f_hz
    assert np.mean(h.rpe_rad[sel, 0] ** 2) == pytest.approx(amp**2 / 2 * exact_weight("RPE", omega, W, "trailing"),
                                                           rel=1e-6)


@pytest.mark.parametrize("convention", ["disjoint", "centred", "trailing"])
def test_stationary_multi_harmonic_time_vs_frequency_rpe(convention):
    # Issue 7: time-domain RMS RPE and frequency-domain RPE agree within 5 %.
    t, e, freqs, amps = _multi_harmonic(1e-3, 400.0)
    m = pointing_metrics(t, e, window_s=W, settle_s=10.0, convention=convention)
    fd = metric_variances_from_lines(freqs, amps, window_s=W, convention=convention)
    assert m.rpe["x"].rms_rad == pytest.approx(fd.rpe.rms_exact()["x"], rel=0.05)
    assert m.mpe["x"].rms_rad == pytest.approx(fd.mpe.rms_exact()["x"], rel=0.05)
    assert m.ape["x"].rms_rad == pytest.approx(fd.ape.rms_exact()["x"], rel=0.05)


def test_every_window_rms_and_maximum_against_the_statistical_weight():
    # Under "all" the frequency domain gives the statistical RMS (t uniform in the window, that of
    # disjoint windows in the time domain); no weighting gives the maximum over every window, and the
    # per-instant worst deviation is larger than the statistical RMS.
    t, e, freqs, amps = _multi_harmonic(1e-3, 400.0)
    fd = metric_variances_from_lines(freqs, amps, window_s=W, convention="all")
    d = pointing_metrics(t, e, window_s=W, settle_s=10.0, convention="disjoint")
    a = pointing_metrics(t, e, window_s=W, settle_s=10.0, convention="all")
    assert d.rpe["x"].rms_rad == pytest.approx(fd.rpe.rms_exact()["x"], rel=0.05)
    assert a.rpe["x"].rms_rad > 1.05 * fd.rpe.rms_exact()["x"]
    assert a.rpe["x"].max_abs_rad >= d.rpe["x"].max_abs_rad


def test_psd_integration_matches_white_noise_band_closed_form():
    # Band-limited white PSD S0 on [0, fmax]: APE variance = S0 fmax; MPE variance =
    # S0 * integral sinc^2(pi f Dt) df, evaluated here on a 20x finer grid as reference.
    s0, fmax = 1e-12, 200.0
    f = np.linspace(0.0, fmax, 20001)
    res = metric_variances_from_psd(f, np.full_like(f, s0), window_s=W)
    assert res.ape.variance_exact_rad2[0] == pytest.approx(s0 * fmax, rel=1e-12)
    ff = np.linspace(0.0, fmax, 400001)
    ref = s0 * np.trapezoid(np.sinc(ff * W) ** 2, ff)
    assert res.mpe.variance_exact_rad2[0] == pytest.approx(ref, rel=1e-6)
    # MPE + RPE (disjoint) = APE exactly (1 - sinc^2 + sinc^2 = 1)
    assert res.mpe.variance_exact_rad2[0] + res.rpe.variance_exact_rad2[0] == pytest.approx(s0 * fmax, rel=1e-12)


def test_rational_filters_against_exact_weights():
    # pointing-metrics.md: RPE filter ~ x^2/12 at low frequency (as the exact 1 - sinc^2(x/2));
    # MPE filter |W|^2 ~ 1 - x^2/18 against the exact 1 - x^2/12; |W_MPE|^2 + |W_RPE|^2 != 1.
    x = np.array([1e-2, 3e-2])
    omega = x / W
    np.testing.assert_allclose(rational_weight("RPE", omega, W), x**2 / 12, rtol=1e-3)
    np.testing.assert_allclose(exact_weight("RPE", omega, W), x**2 / 12, rtol=1e-3)
    np.testing.assert_allclose(1 - rational_weight("MPE", omega, W), x**2 / 18, rtol=1e-3)
    np.testing.assert_allclose(1 - exact_weight("MPE", omega, W), x**2 / 12, rtol=1e-3)
    xs = np.array([1.0, 3.0, 10.0])
    total = rational_weight("MPE", xs / W, W) + rational_weight("RPE", xs / W, W)
    assert np.all(np.abs(total - 1.0) > 1e-3)
    # high frequency: |W_RPE| -> 1 as the exact RPE weight does (sinc -> 0)
    assert rational_weight("RPE", 1e4 / W, W) == pytest.approx(1.0, rel=1e-3)
    tf = rational_weight_filter("RPE", W)
    assert tf.input_labels == ["e"] and tf.output_labels == ["rpe"]


def test_rational_vs_exact_variance_reported_side_by_side():
    # The two weightings differ where the line sits near x ~ 2 pi (here 10 Hz at 0.1 s): the exact
    # MPE weight is 0 there (sinc(pi) = 0) while the rational filter is not.
    fd = metric_variances_from_lines([10.0], [1e-6], window_s=W)
    assert fd.mpe.variance_exact_rad2[0] == pytest.approx(0.0, abs=1e-30)
    assert fd.mpe.variance_rational_rad2[0] > 1e-15
    assert fd.to_dict()["convention"] == "disjoint"


def test_results_frozen_and_carry_assumptions():
    t, e = _sine(3.0, 1e-6, 1e-3, 5.0)
    m = pointing_metrics(t, np.column_stack([e, 2 * e]), window_s=W, settle_s=1.0, axes=("x", "y"))
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.rpe = None  # type: ignore[misc]
    assert m.assumptions.window_s == pytest.approx(W, rel=0, abs=0)
    assert m.assumptions.settle_s == pytest.approx(1.0, rel=0, abs=0)
    assert m.assumptions.t_start_s >= 1.0 - 1e-12
    assert m.units == "rad"
    assert m.rpe["y"].max_abs_rad == pytest.approx(2 * m.rpe["x"].max_abs_rad, rel=1e-12)
    h = metric_histories(t, e, window_s=W, settle_s=1.0)
    with pytest.raises(ValueError):
        h.rpe_rad[0, 0] = 1.0
    d = m.to_dict()
    assert set(d) == {"units", "ape", "mpe", "rpe", "assumptions"}
    assert d["rpe"]["percentiles_rad"]["x"]["99.73"] == pytest.approx(m.rpe["x"].percentile(99.73), rel=0, abs=0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"window_s": 0.0}, "window_s"),
        ({"window_s": 100.0}, "window_s"),
        ({"settle_s": -1.0}, "settle_s"),
        ({"settle_s": 9.99, "convention": "centred"}, "settle_s"),
        ({"settle_s": 10.5, "convention": "all"}, "settle_s"),
        ({"settle_s": 10.5, "convention": "trailing"}, "settle_s"),
        ({"settle_s": 9.95, "convention": "disjoint"}, "settle_s"),
        ({"convention": "sliding"}, "convention"),
        ({"percentiles": (101.0,)}, "percentiles"),
        ({"axes": ("x", "x")}, "axes"),
    ],
)
def test_bad_input_is_refused_with_the_field_named(kwargs, match):
    t, e = _sine(3.0, 1e-6, 1e-3, 10.0)
    if "axes" in kwargs:
        e = np.column_stack([e, e])
    with pytest.raises(PointingInputError, match=match):
        pointing_metrics(t, e, **{"settle_s": 1.0, **kwargs})


def test_non_uniform_time_is_refused():
    t = np.array([0.0, 0.1, 0.2, 0.35, 0.4])
    with pytest.raises(PointingInputError, match="uniformly"):
        pointing_metrics(t, np.zeros(5), window_s=0.1, settle_s=0.0)
    with pytest.raises(PointingInputError, match="finite"):
        pointing_metrics(np.arange(5.0), [0, 1, np.nan, 2, 3], window_s=1.0, settle_s=0.0)


# ----------------------------------------------------------------------------- invariants

_conv = st.sampled_from(["all", "centred", "trailing", "disjoint"])
_signal = st.lists(st.floats(-1e-5, 1e-5, allow_nan=False), min_size=60, max_size=200)


@settings(max_examples=40, deadline=None)
@given(c=st.floats(-1e-3, 1e-3, allow_nan=False), slope=st.floats(-1e-4, 1e-4, allow_nan=False), conv=_conv)
def test_rpe_of_constant_is_zero_and_of_ramp_centred_is_zero(c, slope, conv):
    # A constant equals its window mean; with a centred window a ramp equals its mean too (trapezoid is
    # exact on linear functions).
    t = np.arange(0.0, 2.0, 0.01)
    m = pointing_metrics(t, np.full_like(t, c), window_s=0.1, settle_s=0.2, convention=conv)
    assert m.rpe["x"].max_abs_rad == pytest.approx(0.0, abs=1e-12 * max(abs(c), 1e-30))
    assert m.mpe["x"].max_abs_rad == pytest.approx(abs(c), rel=1e-12, abs=1e-300)
    r = pointing_metrics(t, c + slope * t, window_s=0.1, settle_s=0.2, convention="centred")
    assert r.rpe["x"].max_abs_rad == pytest.approx(0.0, abs=1e-9 * (abs(c) + abs(slope)) + 1e-300)


@settings(max_examples=40, deadline=None)
@given(c=st.floats(-1e-3, 1e-3, allow_nan=False), slope=st.floats(-1e-4, 1e-4, allow_nan=False), conv=_conv,
       w=st.integers(2, 12))
def test_rpe_of_ramp_closed_form_per_convention(c, slope, conv, w):
    # e = c + s t over a window Dt: the mean is the value at the window's centre (trapezoid exact on a
    # line), so |e - mean| peaks at the window's edges at |s| Dt / 2 ("all", "trailing", "disjoint"), and
    # is 0 at the centre ("centred"). Dt a whole number w of samples, so the edges are samples.
    dt = 0.01
    window = w * dt
    t = np.arange(0.0, 2.0, dt)
    r = pointing_metrics(t, c + slope * t, window_s=window, settle_s=0.2, convention=conv)
    expected = 0.0 if conv == "centred" else abs(slope) * window / 2
    assert r.rpe["x"].max_abs_rad == pytest.approx(expected, rel=1e-9, abs=1e-9 * (abs(c) + abs(slope)) + 1e-300)


def _brute_force_every_window(t, e, window, settle):
    """O(n w) reference of "all": every window [t_i, t_i + Dt] inside the record that holds a sample at or
    after the settling time, every such sample in it; the window mean by the trapezoid of the
    piecewise-linear error with its exact fractional end (pointing module docstring).

    Returns the per-instant largest |e - mean| and largest |mean| over the windows holding the instant.
    """
    dt = t[1] - t[0]
    n = t.size
    wp = window / dt
    i0 = int(np.ceil(settle / dt - 1e-9))
    rpe = np.full(n, -np.inf)
    mpe = np.full(n, -np.inf)
    for i in range(n):
        end = i + wp
        if end > n - 1 + 1e-9:
            break
        j1 = int(np.floor(end + 1e-9))
        if j1 < i0:
            continue
        f = end - j1
        seg = e[i: j1 + 1]
        integral = dt * (0.5 * seg[0] + seg[1:-1].sum() + 0.5 * seg[-1]) if seg.size > 1 else 0.0
        if f > 1e-12:
            e_end = e[j1] + f * (e[j1 + 1] - e[j1])
            integral += 0.5 * f * dt * (e[j1] + e_end)
        mean = integral / window
        for j in range(max(i, i0), j1 + 1):
            rpe[j] = max(rpe[j], abs(e[j] - mean))
            mpe[j] = max(mpe[j], abs(mean))
    keep = np.isfinite(rpe)
    return t[keep], rpe[keep], mpe[keep]


@settings(max_examples=60, deadline=None)
@given(values=_signal, ratio=st.floats(1.0, 15.0), settle_steps=st.integers(0, 30))
def test_every_window_agrees_with_brute_force(values, ratio, settle_steps):
    # The O(n) sliding maximum/minimum of the window means against the O(n w) double loop, on windows of a
    # whole or fractional number of samples: the same instants, the same per-instant values.
    e = np.asarray(values)
    dt = 0.01
    t = np.arange(e.size) * dt
    window = ratio * dt
    settle = settle_steps * dt
    h = metric_histories(t, e, window_s=window, settle_s=settle, convention="all")
    tb, rpe_b, mpe_b = _brute_force_every_window(t, e, window, settle)
    np.testing.assert_allclose(h.t_s, tb, rtol=0, atol=1e-12)
    scale = np.max(np.abs(e)) + 1e-300
    np.testing.assert_allclose(np.abs(h.rpe_rad[:, 0]), rpe_b, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(np.abs(h.mpe_rad[:, 0]), mpe_b, rtol=0, atol=1e-12 * scale)


@settings(max_examples=60, deadline=None)
@given(values=_signal, half=st.integers(1, 8), settle_steps=st.integers(0, 40))
def test_every_window_bounds_every_other_convention(values, half, settle_steps):
    # pointing-metrics.md: "all" bounds the others from above. With Dt = 2 h samples and the settling time
    # a whole number of samples, every centred, trailing and disjoint window is one of the placements of
    # "all": at every common instant |RPE_all| >= |RPE_conv| and |MPE_all| >= |MPE_conv|, so the maxima too.
    e = np.asarray(values)
    dt = 0.01
    t = np.arange(e.size) * dt
    kw = {"window_s": 2 * half * dt, "settle_s": settle_steps * dt}
    try:
        a = metric_histories(t, e, convention="all", **kw)
    except PointingInputError:
        return  # no window after the settling time (the other conventions have none either)
    tol = 1e-12 * (np.max(np.abs(e)) + 1e-300)
    for conv in ("centred", "trailing", "disjoint"):
        try:
            h = metric_histories(t, e, convention=conv, **kw)
        except PointingInputError:
            continue
        pos = np.searchsorted(a.t_s, h.t_s - 1e-9)
        assert np.allclose(a.t_s[pos], h.t_s, rtol=0, atol=1e-9), conv  # every instant of conv is one of "all"
        assert np.all(np.abs(a.rpe_rad[pos, 0]) >= np.abs(h.rpe_rad[:, 0]) - tol), conv
        assert np.all(np.abs(a.mpe_rad[pos, 0]) >= np.abs(h.mpe_rad[:, 0]) - tol), conv


@settings(max_examples=40, deadline=None)
@given(values=_signal, scale=st.floats(-50.0, 50.0, allow_nan=False), conv=_conv)
def test_linearity_in_scale_and_bounds(values, scale, conv):
    # Metrics are linear maps of e: |metric(a e)| = |a| |metric(e)|; |MPE| <= max|e| (mean of e),
    # |RPE| <= |e| + |MPE| <= 2 max|e| over the record (triangle inequality).
    e = np.asarray(values)
    t = np.arange(e.size) * 0.01
    kw = {"window_s": 0.1, "settle_s": 0.1, "convention": conv}
    m = pointing_metrics(t, e, **kw)
    ms = pointing_metrics(t, scale * e, **kw)
    for metric in ("APE", "MPE", "RPE"):
        assert ms[metric]["x"].max_abs_rad == pytest.approx(abs(scale) * m[metric]["x"].max_abs_rad, rel=1e-9, abs=1e-300)
        assert ms[metric]["x"].rms_rad == pytest.approx(abs(scale) * m[metric]["x"].rms_rad, rel=1e-9, abs=1e-300)
    # windows may reach samples outside the statistics (settling phase, window edges): bound by the record
    emax = np.max(np.abs(e))
    assert m.mpe["x"].max_abs_rad <= emax * (1 + 1e-12) + 1e-300
    assert m.rpe["x"].max_abs_rad <= 2 * emax * (1 + 1e-12) + 1e-300
    assert m.ape["x"].max_abs_rad <= emax


@settings(max_examples=30, deadline=None)
@given(values=_signal, offset=st.floats(-1e-4, 1e-4, allow_nan=False), conv=_conv)
def test_rpe_invariant_to_constant_offset(values, offset, conv):
    # RPE(e + c) = RPE(e): the constant cancels in e - mean(e).
    e = np.asarray(values)
    t = np.arange(e.size) * 0.01
    kw = {"window_s": 0.1, "settle_s": 0.1, "convention": conv}
    a = metric_histories(t, e, **kw).rpe_rad
    b = metric_histories(t, e + offset, **kw).rpe_rad
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12 * (abs(offset) + 1e-5))


@settings(max_examples=20, deadline=None)
@given(values=_signal, conv=_conv)
def test_percentiles_ordered_and_bounded_by_max(values, conv):
    e = np.asarray(values)
    t = np.arange(e.size) * 0.01
    m = pointing_metrics(t, e, window_s=0.1, settle_s=0.1, convention=conv)
    p = [v for _, v in m.rpe["x"].percentiles_rad]
    assert all(b >= a - 1e-18 for a, b in zip(p, p[1:]))
    assert p[-1] <= m.rpe["x"].max_abs_rad + 1e-18


def test_system_driven_by_white_noise_ou_closed_forms():
    # G = 1/(s + a) with unit white noise is an Ornstein-Uhlenbeck error: var = 1/(2a); the variance of
    # its mean over T is 2 var (aT - 1 + e^{-aT}) / (aT)^2 (Papoulis, windowed mean of R(tau) = var e^{-a|tau|});
    # with t uniform in the window, var(RPE) = var(APE) - var(MPE).
    import control

    a, T = 5.0, 0.1
    res = metric_variances_from_system(control.tf([1.0], [1.0, a]), window_s=T)
    var = 1 / (2 * a)
    var_mpe = 2 * var * (a * T - 1 + np.exp(-a * T)) / (a * T) ** 2
    assert res.ape.variance_exact_rad2[0] == pytest.approx(var, rel=1e-5)
    assert res.ape.variance_rational_rad2[0] == pytest.approx(var, rel=1e-12)
    assert res.mpe.variance_exact_rad2[0] == pytest.approx(var_mpe, rel=1e-5)
    assert res.rpe.variance_exact_rad2[0] == pytest.approx(var - var_mpe, rel=1e-4)


def test_system_rational_h2_matches_frequency_integral_of_the_filters():
    # The Lyapunov (H2) variance of W * G equals (1/pi) integral |G|^2 |W|^2 dw (Parseval), computed here
    # by adaptive quadrature; second-order error G = 2/(s^2 + 3 s + 100), var(APE) = K^2/(4 zeta wn^3).
    import control
    from scipy.integrate import quad

    g = control.tf([2.0], [1.0, 3.0, 100.0])
    res = metric_variances_from_system(g, window_s=W)
    assert res.ape.variance_exact_rad2[0] == pytest.approx(4.0 / (4 * 0.15 * 1000.0), rel=1e-5)
    for metric in ("MPE", "RPE"):

        def integrand(w, metric=metric):
            return abs(complex(g(1j * w))) ** 2 * float(rational_weight(metric, w, W)) / np.pi

        ref = quad(integrand, 0.0, np.inf, limit=500, epsabs=0, epsrel=1e-10)[0]
        assert res[metric].variance_rational_rad2[0] == pytest.approx(ref, rel=1e-7)


def test_system_input_checked():
    import control

    with pytest.raises(PointingInputError, match="stable"):
        metric_variances_from_system(control.tf([1.0], [1.0, -1.0]), window_s=W)
    with pytest.raises(PointingInputError, match="strictly proper"):
        metric_variances_from_system(control.tf([1.0, 0.0], [1.0, 1.0]), window_s=W)
    with pytest.raises(PointingInputError, match="continuous-time"):
        metric_variances_from_system(control.tf([1.0], [1.0, 0.5], 0.1), window_s=W)


def test_window_statistics_of_a_ramp():
    # e = c t: in every window [a, a + T) the mean is c (a + T/2), max |e - mean| = c T / 2 (first sample),
    # and the windowed standard deviation tends to c T / sqrt(12) (uniform deviation on [-T/2, T/2]).
    c, dt = 3e-6, 1e-4
    t = np.arange(0.0, 5.0 + dt / 2, dt)
    ws = window_statistics(t, c * t, window_s=W, settle_s=1.0)
    assert ws.window_start_s.size == 40
    np.testing.assert_allclose(ws.window_start_s[:3], [1.0, 1.1, 1.2], rtol=0, atol=1e-12)
    np.testing.assert_allclose(ws.max_deviation_rad[:, 0], c * W / 2, rtol=1e-9)
    np.testing.assert_allclose(ws.std_rad[:, 0], c * W / np.sqrt(12), rtol=2e-3)
    assert ws.max_deviation.max_rad()["x"] == pytest.approx(c * W / 2, rel=1e-9)
    assert ws.assumptions.convention == "disjoint"
    # consistent with the sample-wise RPE maximum of the disjoint convention
    m = pointing_metrics(t, c * t, window_s=W, settle_s=1.0, convention="disjoint")
    assert m.rpe["x"].max_abs_rad == pytest.approx(ws.max_deviation.max_rad()["x"], rel=1e-12)
