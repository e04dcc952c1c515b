"""Amplitude spectra of SADM signals (paper Fig. 8) and their peaks.

Single-sided amplitude spectra of a uniformly sampled signal, taken on a window
that spans a whole number of periods of the stepping (so that the harmonics of
the fundamental are not smeared), and exact single-frequency amplitudes at the
harmonics of the fundamental (a DFT evaluated at ``k f0``, not at a bin).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import find_peaks as _scipy_find_peaks

__all__ = ["Spectrum", "Peak", "amplitude_spectrum", "harmonic_amplitudes", "find_peaks", "periodic_window"]


@dataclass(frozen=True)
class Spectrum:
    """Single-sided amplitude spectrum.

    Attributes
    ----------
    f_hz : ndarray, shape (n,)
        frequencies [Hz].
    amp : ndarray, shape (n,)
        amplitudes in the signal's unit (a sine of amplitude A shows A).
    unit : str
        unit of the amplitudes.
    label : str
        what was analysed.
    """

    f_hz: np.ndarray
    amp: np.ndarray
    unit: str
    label: str = ""


@dataclass(frozen=True)
class Peak:
    """One spectral peak: frequency [Hz] and amplitude (``amp`` in the spectrum's unit).

    Attributes
    ----------
    f_hz : float
        the frequency [Hz].
    amp : float
        the amplitude, in the spectrum's unit.
    """

    f_hz: float
    amp: float


def periodic_window(n_samples: int, fs_hz: float, f0_hz: float, t_skip_s: float = 0.0) -> slice:
    """The last whole number of periods of ``f0_hz`` in a record, after ``t_skip_s``.

    Parameters
    ----------
    n_samples : int
        record length [-].
    fs_hz : float
        sampling rate [Hz].
    f0_hz : float
        fundamental [Hz] (> 0).
    t_skip_s : float, optional
        start-up time excluded at the beginning [s].

    Returns
    -------
    slice
        Sample range covering ``k`` periods (``k`` as large as fits, at least 1).
    """
    if not f0_hz > 0.0:
        raise ValueError(f"f0_hz = {f0_hz} must be > 0")
    avail = (n_samples - int(math.ceil(t_skip_s * fs_hz))) / fs_hz
    k = int(math.floor(avail * f0_hz + 1e-9))
    if k < 1:
        raise ValueError(f"record of {n_samples / fs_hz:.4g} s after skipping {t_skip_s} s holds no whole period of {f0_hz} Hz")
    n = int(round(k / f0_hz * fs_hz))
    return slice(n_samples - n, n_samples)


def amplitude_spectrum(x: np.ndarray, fs_hz: float, f_max_hz: float | None = None, unit: str = "", label: str = "") -> Spectrum:
    """Single-sided amplitude spectrum of ``x`` (rectangular window, mean removed).

    Parameters
    ----------
    x : ndarray, shape (n,)
        samples.
    fs_hz : float
        sampling rate [Hz].
    f_max_hz : float or None, optional
        highest frequency kept [Hz] (default: Nyquist).
    unit : str, optional
        the unit of ``x``, kept in the spectrum.
    label : str, optional
        a label kept in the spectrum.

    Returns
    -------
    Spectrum
        the frequencies and single-sided amplitudes.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ValueError(f"x must be a 1-D record of at least 2 samples, got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError("x holds non-finite samples")
    n = x.size
    spec = np.fft.rfft(x - x.mean())
    amp = 2.0 * np.abs(spec) / n
    f = np.fft.rfftfreq(n, d=1.0 / fs_hz)
    if f_max_hz is not None:
        keep = f <= f_max_hz
        f, amp = f[keep], amp[keep]
    return Spectrum(f_hz=f, amp=amp, unit=unit, label=label)


def harmonic_amplitudes(x: np.ndarray, fs_hz: float, f0_hz: float, n_harmonics: int) -> np.ndarray:
    """Amplitudes (n_harmonics,) of ``x`` at ``k f0``, k = 1..n_harmonics (DFT at those exact frequencies).

    Exact for a record of a whole number of periods of ``f0_hz``.

    Parameters
    ----------
    x : ndarray, shape (n,)
        samples.
    fs_hz : float
        sampling rate [Hz].
    f0_hz : float
        the fundamental [Hz].
    n_harmonics : int
        the number of harmonics.

    Returns
    -------
    ndarray, shape (n_harmonics,)
        the amplitude at ``k f0``, k = 1..n_harmonics, in the unit of ``x``.
    """
    x = np.asarray(x, dtype=float)
    x = x - x.mean()
    t = np.arange(x.size) / fs_hz
    k = np.arange(1, n_harmonics + 1)
    ph = np.exp(-2j * np.pi * np.outer(k * f0_hz, t))
    return 2.0 * np.abs(ph @ x) / x.size


def find_peaks(spec: Spectrum, n: int = 10, f_min_hz: float = 0.0, f_max_hz: float = math.inf, rel_floor: float = 1e-3) -> list[Peak]:
    """The ``n`` largest local maxima of a spectrum in ``[f_min_hz, f_max_hz]``, largest first.

    The maxima are :func:`scipy.signal.find_peaks`'s (strict local maxima; a flat top counts
    once, at its middle); those below ``rel_floor`` times the largest one in the band are
    dropped. Each peak is the spectrum's bin (frequency and amplitude of that bin).

    Parameters
    ----------
    spec : Spectrum
        the spectrum.
    n : int, optional
        the number of peaks kept.
    f_min_hz, f_max_hz : float, optional
        the band searched [Hz].
    rel_floor : float, optional
        peaks below this fraction of the band's largest are dropped.

    Returns
    -------
    list[Peak]
        the peaks, largest first.
    """
    a = np.asarray(spec.amp, dtype=float)
    f = np.asarray(spec.f_hz, dtype=float)
    idx, _ = _scipy_find_peaks(a)
    idx = idx[(f[idx] >= f_min_hz) & (f[idx] <= f_max_hz)]
    if idx.size == 0:
        return []
    idx = idx[np.argsort(-a[idx], kind="stable")]
    top = a[idx[0]]
    return [Peak(float(f[i]), float(a[i])) for i in idx[:n] if a[i] >= rel_floor * top]
