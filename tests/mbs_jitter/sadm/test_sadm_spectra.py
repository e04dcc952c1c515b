"""Tests of the spectral tools (mbs_jitter.sadm.spectra)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mbs_jitter.sadm.spectra import amplitude_spectrum, find_peaks, harmonic_amplitudes, periodic_window


@settings(max_examples=40, deadline=None)
@given(
    a1=st.floats(0.01, 10.0),
    a3=st.floats(0.0, 10.0),
    phase=st.floats(0.0, 6.28),
    f0=st.floats(0.2, 5.0),
    offset=st.floats(-5.0, 5.0),
)
def test_harmonic_amplitudes_of_a_periodic_record_are_exact(a1, a3, phase, f0, offset):
    # a record of whole periods: the DFT at k f0 returns each sine's amplitude (orthogonality)
    fs = 1000.0
    n = int(round(3 / f0 * fs))  # three periods, to the nearest sample
    f = 3 * fs / n  # the fundamental that fits the record exactly
    t = np.arange(n) / fs
    x = offset + a1 * np.sin(2 * np.pi * f * t + phase) + a3 * np.cos(2 * np.pi * 3 * f * t)
    h = harmonic_amplitudes(x, fs, f, 4)
    np.testing.assert_allclose(h, [a1, 0.0, a3, 0.0], rtol=1e-9, atol=1e-9 * (a1 + a3))


def test_amplitude_spectrum_and_peaks_of_two_lines():
    # single-sided amplitude: a sine of amplitude A on a bin shows A (rfft scaled by 2/N)
    fs, n = 200.0, 4000
    t = np.arange(n) / fs
    x = 0.3 * np.sin(2 * np.pi * 4.5 * t) + 0.1 * np.sin(2 * np.pi * 12.0 * t) + 7.0
    s = amplitude_spectrum(x, fs, 60.0, unit="N m")
    assert s.f_hz[-1] <= 60.0 and s.unit == "N m"
    peaks = find_peaks(s, 5)
    assert [p.f_hz for p in peaks[:2]] == pytest.approx([4.5, 12.0], abs=1e-12)
    assert [p.amp for p in peaks[:2]] == pytest.approx([0.3, 0.1], rel=1e-9)
    assert len(peaks) == 2  # everything else is below the relative floor


def test_periodic_window_spans_whole_periods():
    sl = periodic_window(10_000, 1000.0, 0.756, t_skip_s=2.0)
    n = sl.stop - sl.start
    k = n / 1000.0 * 0.756
    assert abs(k - round(k)) * (1000.0 / 0.756) <= 0.5  # within half a sample of k periods
    assert sl.stop == 10_000 and sl.start >= 2000
    with pytest.raises(ValueError, match="no whole period"):
        periodic_window(1000, 1000.0, 0.756)
    with pytest.raises(ValueError, match="f0_hz"):
        periodic_window(1000, 1000.0, 0.0)


def test_bad_records_are_refused():
    with pytest.raises(ValueError, match="1-D"):
        amplitude_spectrum(np.zeros((3, 3)), 10.0)
    with pytest.raises(ValueError, match="non-finite"):
        amplitude_spectrum(np.array([0.0, np.nan, 1.0]), 10.0)
