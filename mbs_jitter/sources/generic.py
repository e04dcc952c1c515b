"""Generic sources: a harmonic source (a cryocooler) and a broadband PSD source, at a point of the hub."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mbs_jitter.config.sources import BroadbandSourceConfig, HarmonicSourceConfig, SourcesConfig
from mbs_jitter.sources.model import LineSpectrum, SourceInputError, Spectrum, wrench_direction
from mbs_jitter.sources.registry import SourceKind, register

__all__ = ["HarmonicSource", "BroadbandSource"]


@dataclass(frozen=True)
class HarmonicSource:
    """``s(t) = sum_k A_k sin(2 pi h_k f_0 t + phi_k)`` along a fixed direction: a force at a point or a torque.

    Attributes
    ----------
    name : str
        the source's name.
    load : str
        ``"force"`` (N) or ``"torque"`` (N m).
    direction : ndarray, shape (3,)
        unit direction, hub frame.
    position_m : ndarray, shape (3,)
        point of application, hub frame, m.
    fundamental_hz : float
        the drive frequency, Hz.
    harmonics : ndarray
        harmonic numbers.
    amplitudes : ndarray
        amplitudes, N or N m.
    phases_rad : ndarray
        phases, rad.
    description : str
        what the source is, in words (may be empty).
    """

    name: str
    load: str
    direction: np.ndarray
    position_m: np.ndarray
    fundamental_hz: float
    harmonics: np.ndarray
    amplitudes: np.ndarray
    phases_rad: np.ndarray
    description: str = ""

    stationary = True

    @classmethod
    def from_config(cls, name: str, cfg: HarmonicSourceConfig) -> "HarmonicSource":
        """From a ``[sources.harmonic.<name>]`` table.

        Parameters
        ----------
        name : str
            the source's name.
        cfg : HarmonicSourceConfig
            its validated table.

        Returns
        -------
        HarmonicSource
            the source.
        """
        n = len(cfg.harmonics)
        ph = np.zeros(n) if cfg.phases_deg is None else np.deg2rad(np.asarray(cfg.phases_deg, float))
        return cls(name, cfg.kind, cfg.unit_direction(), np.asarray(cfg.position_m, float), cfg.fundamental_hz,
                   np.asarray(cfg.harmonics, float), np.asarray(cfg.amplitudes, float), ph, cfg.description)

    kind = "harmonic"

    @property
    def spectrum(self) -> Spectrum:
        """``"lines"``."""
        return "lines"

    def lines(self, com_m) -> LineSpectrum:
        """The lines ``A_k exp(i phi_k) g`` at ``h_k f_0``, ``g`` the unit wrench at the centre of mass.

        Parameters
        ----------
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        LineSpectrum
            one line per harmonic.
        """
        g = wrench_direction(self.load, self.direction, self.position_m, com_m)
        p = (self.amplitudes * np.exp(1j * self.phases_rad))[:, None] * g[None, :]
        return LineSpectrum(self.harmonics * self.fundamental_hz, p,
                            tuple(f"{self.name} h={h:g}" for h in self.harmonics))

    def wrench_history(self, t_s, com_m) -> np.ndarray:
        """The wrench at the centre of mass at ``t_s``.

        Parameters
        ----------
        t_s : array_like, shape (nt,)
            instants, s.
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        ndarray, shape (nt, 6)
            ``F_x .. T_z``, N and N m.
        """
        t = np.asarray(t_s, float).reshape(-1)
        s = np.zeros(t.size)
        for h, a, ph in zip(self.harmonics, self.amplitudes, self.phases_rad):
            s += a * np.sin(2.0 * math.pi * h * self.fundamental_hz * t + ph)
        return s[:, None] * wrench_direction(self.load, self.direction, self.position_m, com_m)[None, :]

    def assumptions(self) -> tuple[str, ...]:
        """What the source rests on.

        Returns
        -------
        tuple of str
            one statement: the load, its direction, frequencies and amplitudes.
        """
        unit = "N" if self.load == "force" else "N m"
        desc = f" ({self.description})" if self.description else ""
        return (f"{self.name}{desc}: harmonic {self.load} along {np.round(self.direction, 6).tolist()}"
                + (f" at {self.position_m.tolist()} m" if self.load == "force" else "")
                + f", {self.fundamental_hz:g} Hz x {self.harmonics.tolist()}, amplitudes {self.amplitudes.tolist()} {unit}",)


@dataclass(frozen=True)
class BroadbandSource:
    """A stationary random force or torque along a fixed direction with the one-sided PSD of a table.

    The PSD is interpolated log-log between the table's points (linearly where a value is 0)
    and zero outside the table. Time histories are Gaussian-like realisations: the FFT
    frequencies of the record with amplitudes ``sqrt(2 S(f) df)`` and random phases (seeded),
    whose variance is the PSD's integral over the record's frequency grid.

    Attributes
    ----------
    name : str
        the source's name.
    load : str
        ``"force"`` (N) or ``"torque"`` (N m).
    direction : ndarray, shape (3,)
        unit direction, hub frame.
    position_m : ndarray, shape (3,)
        point of application, hub frame, m.
    freq_hz : ndarray
        the PSD table's frequencies, Hz (increasing).
    psd_table : ndarray
        the one-sided PSD at ``freq_hz``, N^2/Hz or (N m)^2/Hz.
    seed : int
        the seed of the time realisations.
    description : str
        what the source is, in words (may be empty).
    """

    name: str
    load: str
    direction: np.ndarray
    position_m: np.ndarray
    freq_hz: np.ndarray
    psd_table: np.ndarray
    seed: int
    description: str = ""

    stationary = True

    @classmethod
    def from_config(cls, name: str, cfg: BroadbandSourceConfig, seed: int) -> "BroadbandSource":
        """From a ``[sources.broadband.<name>]`` table; ``seed`` for its time realisations.

        Parameters
        ----------
        name : str
            the source's name.
        cfg : BroadbandSourceConfig
            its validated table.
        seed : int
            the seed of its time realisations.

        Returns
        -------
        BroadbandSource
            the source.
        """
        return cls(name, cfg.kind, cfg.unit_direction(), np.asarray(cfg.position_m, float),
                   np.asarray(cfg.freq_hz, float), np.asarray(cfg.psd, float), int(seed), cfg.description)

    kind = "broadband"

    @property
    def spectrum(self) -> Spectrum:
        """``"psd"``."""
        return "psd"

    @property
    def band_hz(self) -> tuple[float, float]:
        """``(f_lo, f_hi)``: the PSD table's first and last frequency, Hz (zero outside)."""
        return float(self.freq_hz[0]), float(self.freq_hz[-1])

    def direction_wrench(self, com_m) -> np.ndarray:
        """The unit wrench at the centre of mass.

        Parameters
        ----------
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        ndarray, shape (6,)
            the wrench per N (force) or per N m (torque).
        """
        return wrench_direction(self.load, self.direction, self.position_m, com_m)

    def psd(self, freq_hz) -> np.ndarray:
        """One-sided PSD at ``freq_hz`` (N^2/Hz or (N m)^2/Hz); zero outside the table.

        Parameters
        ----------
        freq_hz : array_like
            frequencies, Hz (any shape).

        Returns
        -------
        ndarray
            the PSD, of the shape of ``freq_hz``.
        """
        f = np.asarray(freq_hz, float)
        ft, st = self.freq_hz, self.psd_table
        out = np.zeros(f.shape)
        inside = (f >= ft[0]) & (f <= ft[-1])
        if np.all(st > 0.0):
            out[inside] = np.exp(np.interp(np.log(f[inside]), np.log(ft), np.log(st)))
        else:
            out[inside] = np.interp(np.log(f[inside]), np.log(ft), st)
        return out

    def lines(self, com_m) -> LineSpectrum:
        """No line: a broadband source has a continuous spectrum (:meth:`psd`).

        Parameters
        ----------
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        LineSpectrum
            an empty spectrum.
        """
        return LineSpectrum.empty()

    def realisation_lines(self, dt_s: float, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The lines of the record of :meth:`realisation`: ``s(t) = Im(sum_l c_l exp(i 2 pi f_l t))``.

        The FFT frequencies ``f_l = l / (n dt)`` (no 0 Hz, no Nyquist line), amplitudes
        ``sqrt(2 S(f_l) df)`` and phases uniform in [0, 2 pi) from the source's seed: the record is
        periodic over ``n dt`` and its variance is ``sum_l S(f_l) df``.

        Parameters
        ----------
        dt_s : float
            the step, s.
        n : int
            the number of samples of the record (at least 2).

        Returns
        -------
        freq_hz : ndarray, shape (nl,)
            the lines' frequencies, Hz.
        c : ndarray of complex, shape (nl,)
            their complex amplitudes, N or N m.
        """
        if not (n >= 2 and dt_s > 0.0):
            raise SourceInputError(f"{self.name}: a realisation needs n >= 2 samples and dt_s > 0 (got {n}, {dt_s})")
        f = np.fft.rfftfreq(n, dt_s)
        df = 1.0 / (n * dt_s)
        amp = np.sqrt(2.0 * self.psd(f) * df)
        amp[0] = 0.0
        if n % 2 == 0:
            amp[-1] = 0.0  # no Nyquist line: the samples are the sum of the lines exactly
        rng = np.random.default_rng([self.seed, 7919])
        ph = rng.uniform(0.0, 2.0 * math.pi, f.size)
        keep = amp > 0.0
        # amp cos(w t + ph) = Im(i amp e^{i ph} e^{i w t})
        return f[keep], 1j * amp[keep] * np.exp(1j * ph[keep])

    def realisation(self, dt_s: float, n: int, t0_s: float = 0.0) -> np.ndarray:
        """The record's samples ``s(t0 + k dt)``, k = 0 .. n - 1 (N or N m), of the lines of :meth:`realisation_lines`.

        Parameters
        ----------
        dt_s : float
            the step, s.
        n : int
            the number of samples.
        t0_s : float, optional
            the first instant, s.

        Returns
        -------
        ndarray, shape (n,)
            the samples, N or N m.
        """
        f, c = self.realisation_lines(dt_s, n)
        spec = np.zeros(n // 2 + 1, complex)
        idx = np.rint(f * n * dt_s).astype(int)
        # Im(c e^{i w t}) = Re(-i c e^{i w t}); irfft gives (1/n) sum 2 Re(X_l e^{2 pi i l k / n}) for 0 < l < n/2
        spec[idx] = -1j * c * np.exp(2j * math.pi * f * t0_s) * (n / 2.0)
        return np.fft.irfft(spec, n)

    def wrench_history_from(self, s: np.ndarray, com_m) -> np.ndarray:
        """The wrench of a scalar record ``s`` (from :meth:`realisation`).

        Parameters
        ----------
        s : ndarray, shape (nt,)
            the record, N or N m.
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        ndarray, shape (nt, 6)
            ``F_x .. T_z``, N and N m.
        """
        return np.asarray(s, float)[:, None] * self.direction_wrench(com_m)[None, :]

    def variance(self, f_lo_hz: float | None = None, f_hi_hz: float | None = None, n: int = 20001) -> float:
        """Variance of ``s`` (integral of the PSD over the table or ``[f_lo, f_hi]``), N^2 or (N m)^2.

        Parameters
        ----------
        f_lo_hz, f_hi_hz : float or None, optional
            the band's ends, Hz (None: the table's, and clipped to it).
        n : int, optional
            the number of log-spaced points of the trapezoidal integral.

        Returns
        -------
        float
            the variance, N^2 or (N m)^2.
        """
        lo = self.freq_hz[0] if f_lo_hz is None else max(f_lo_hz, self.freq_hz[0])
        hi = self.freq_hz[-1] if f_hi_hz is None else min(f_hi_hz, self.freq_hz[-1])
        f = np.geomspace(lo, hi, n)
        return float(np.trapezoid(self.psd(f), f))

    def assumptions(self) -> tuple[str, ...]:
        """What the source rests on.

        Returns
        -------
        tuple of str
            one statement: the load, its direction, the PSD's band and RMS, the seed.
        """
        unit = "N" if self.load == "force" else "N m"
        desc = f" ({self.description})" if self.description else ""
        return (f"{self.name}{desc}: broadband {self.load} along {np.round(self.direction, 6).tolist()}, one-sided PSD "
                f"{self.freq_hz[0]:g} .. {self.freq_hz[-1]:g} Hz (log-log), RMS {math.sqrt(self.variance()):.3g} {unit}; "
                f"time realisations with random phases, seed {self.seed}",)


def _build_harmonic(name: str, cfg: HarmonicSourceConfig, sources: SourcesConfig, index: int) -> HarmonicSource:
    """A source of ``[sources.harmonic]``."""
    return HarmonicSource.from_config(name, cfg)


def _build_broadband(name: str, cfg: BroadbandSourceConfig, sources: SourcesConfig, index: int) -> BroadbandSource:
    """A source of ``[sources.broadband]``: its realisations seeded with ``seed + 1000 + index``."""
    return BroadbandSource.from_config(name, cfg, seed=sources.seed + 1000 + index)


register(SourceKind("harmonic", "harmonic", HarmonicSourceConfig, _build_harmonic))
register(SourceKind("broadband", "broadband", BroadbandSourceConfig, _build_broadband))
