"""Disturbance sources as wrenches on the hub: line spectra, PSDs and time histories.

Every source gives the wrench it puts on the hub, reduced to the system's centre of mass in
the hub axes (``F_x, F_y, F_z`` in N, ``T_x, T_y, T_z`` in N m: the inputs of the inverse
model, :func:`mbs_jitter.linear.inverse_model`). A force ``F`` at the point ``p`` (hub frame,
from the origin B) gives the torque ``(p - c) x F`` about the centre of mass ``c``.

Phasor convention: a line of frequency ``f`` and complex amplitude ``P`` (6-vector) is the
wrench ``Im(P exp(i 2 pi f t))``: ``|P_j|`` is the amplitude of component ``j``.

Every source model implements :class:`Source`; its ``spectrum`` says which of
:class:`LineSource` (discrete lines, a deterministic time history) or :class:`PsdSource` (a
one-sided PSD along a fixed wrench, time histories as seeded realisations) it also is. The
budget (:mod:`mbs_jitter.budget.sources`) reads a source through these members only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from mbs_io import read_only
from mbs_jitter.errors import InputError

__all__ = ["SourceInputError", "LineSpectrum", "wrench_direction", "WRENCH_NAMES", "Spectrum", "SPECTRA", "Source",
           "LineSource", "PsdSource"]

WRENCH_NAMES = ("F_x", "F_y", "F_z", "T_x", "T_y", "T_z")

#: what a source's spectrum is: discrete lines, or a one-sided power spectral density
Spectrum = Literal["lines", "psd"]
SPECTRA: tuple[str, ...] = ("lines", "psd")


class SourceInputError(InputError):
    """Invalid input of a disturbance source (names the source, the field and the value)."""


def wrench_direction(kind: str, direction, position_m, com_m) -> np.ndarray:
    """The wrench at the centre of mass ``com_m`` of a unit force (at ``position_m``) or torque along ``direction``.

    Parameters
    ----------
    kind : str
        ``"force"`` or ``"torque"``.
    direction : array_like, shape (3,)
        unit vector, hub frame.
    position_m : array_like, shape (3,)
        point of application of a force, hub frame, m.
    com_m : array_like, shape (3,)
        the system's centre of mass, hub frame, m.

    Returns
    -------
    ndarray, shape (6,)
        ``[d, (p - c) x d]`` (per N) for a force, ``[0, d]`` for a torque.
    """
    d = np.asarray(direction, float)
    if kind == "force":
        return np.concatenate([d, np.cross(np.asarray(position_m, float) - np.asarray(com_m, float), d)])
    if kind == "torque":
        return np.concatenate([np.zeros(3), d])
    raise SourceInputError(f"kind = {kind!r}: must be 'force' or 'torque'")


@dataclass(frozen=True)
class LineSpectrum:
    """Lines of a wrench at the centre of mass: ``w(t) = Im(sum_k P_k exp(i 2 pi f_k t))``.

    Attributes
    ----------
    freq_hz : ndarray, shape (n,)
        line frequencies, Hz (> 0).
    phasor : ndarray, shape (n, 6)
        complex amplitudes of ``F_x .. T_z`` (N, N m).
    labels : tuple[str, ...]
        (n,) what each line is (source, series, harmonic).
    """

    freq_hz: np.ndarray
    phasor: np.ndarray
    labels: tuple[str, ...]

    def __post_init__(self) -> None:
        f = np.asarray(self.freq_hz, float).reshape(-1)
        p = np.asarray(self.phasor, complex).reshape(f.size, 6)
        if len(self.labels) != f.size:
            raise SourceInputError(f"{len(self.labels)} labels for {f.size} lines")
        if np.any(~np.isfinite(f)) or np.any(f <= 0.0):
            raise SourceInputError("line frequencies must be finite and > 0 Hz")
        object.__setattr__(self, "freq_hz", read_only(f))
        object.__setattr__(self, "phasor", read_only(p, complex))
        object.__setattr__(self, "labels", tuple(self.labels))

    @classmethod
    def empty(cls) -> "LineSpectrum":
        """No line.

        Returns
        -------
        LineSpectrum
            a spectrum of zero lines.
        """
        return cls(np.zeros(0), np.zeros((0, 6), complex), ())

    @property
    def n(self) -> int:
        """Number of lines."""
        return int(self.freq_hz.size)

    def __add__(self, other: "LineSpectrum") -> "LineSpectrum":
        """Both sets of lines (coherent lines of one source; see :meth:`merged`)."""
        return LineSpectrum(np.concatenate([self.freq_hz, other.freq_hz]),
                            np.concatenate([self.phasor, other.phasor]), self.labels + other.labels)

    def merged(self, rtol: float = 1e-12) -> "LineSpectrum":
        """Lines at the same frequency (within ``rtol``) summed coherently into one, sorted by frequency.

        Parameters
        ----------
        rtol : float, optional
            the relative tolerance on the frequency of two lines taken as one.

        Returns
        -------
        LineSpectrum
            the merged lines, their labels joined with ``" + "``.
        """
        if self.n == 0:
            return self
        order = np.argsort(self.freq_hz, kind="stable")
        f = self.freq_hz[order]
        p = self.phasor[order]
        lab = [self.labels[i] for i in order]
        out_f, out_p, out_l = [f[0]], [p[0].copy()], [lab[0]]
        for k in range(1, f.size):
            if abs(f[k] - out_f[-1]) <= rtol * f[k]:
                out_p[-1] = out_p[-1] + p[k]
                out_l[-1] = out_l[-1] + " + " + lab[k]
            else:
                out_f.append(f[k])
                out_p.append(p[k].copy())
                out_l.append(lab[k])
        return LineSpectrum(np.array(out_f), np.array(out_p), tuple(out_l))

    def history(self, t_s) -> np.ndarray:
        """The wrench ``Im(sum_k P_k exp(i 2 pi f_k t))`` at the instants ``t_s``.

        Parameters
        ----------
        t_s : array_like, shape (nt,)
            instants, s.

        Returns
        -------
        ndarray, shape (nt, 6)
            ``F_x .. T_z``, N and N m.
        """
        t = np.asarray(t_s, float).reshape(-1)
        out = np.zeros((t.size, 6))
        for k in range(self.n):
            e = np.exp(2j * np.pi * self.freq_hz[k] * t)
            out += np.imag(e[:, None] * self.phasor[k][None, :])
        return out


class Source(Protocol):
    """A disturbance source on the hub, as the budget reads it.

    Its members are read-only: a frozen dataclass's fields, class attributes or properties
    all implement them.
    """

    @property
    def name(self) -> str:
        """The source's name in the scenario (a safe name, unique across the ``[sources]`` tables)."""
        ...

    @property
    def kind(self) -> str:
        """Its kind, a key of :data:`mbs_jitter.sources.registry.KINDS` (``"wheel"``, ``"harmonic"``, ...)."""
        ...

    @property
    def spectrum(self) -> Spectrum:
        """``"lines"``: the source is a :class:`LineSource`; ``"psd"``: a :class:`PsdSource`."""
        ...

    @property
    def stationary(self) -> bool:
        """True when its statistics do not change over time (the frequency-domain budget takes these only)."""
        ...

    def assumptions(self) -> tuple[str, ...]:
        """What the source's model rests on, in words (one item per statement).

        Returns
        -------
        tuple of str
            the statements.
        """
        ...


class LineSource(Source, Protocol):
    """A source of discrete lines (``spectrum == "lines"``): its lines and its deterministic time history."""

    def lines(self, com_m) -> LineSpectrum:
        """The wrench's lines at the centre of mass, while the source is stationary.

        Parameters
        ----------
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        LineSpectrum
            Frequencies (Hz) and wrench phasors (N, N m) at the centre of mass.
        """
        ...

    def wrench_history(self, t_s, com_m) -> np.ndarray:
        """The wrench at the centre of mass at the instants ``t_s``.

        Parameters
        ----------
        t_s : array_like, shape (nt,)
            instants, s.
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        ndarray
            (nt, 6): ``F_x .. T_z`` in N and N m.
        """
        ...


class PsdSource(Source, Protocol):
    """A random source (``spectrum == "psd"``): a scalar one-sided PSD along a fixed unit wrench."""

    @property
    def band_hz(self) -> tuple[float, float]:
        """``(f_lo, f_hi)``: the band outside which the PSD is zero, Hz."""
        ...

    def psd(self, freq_hz) -> np.ndarray:
        """The one-sided PSD of the scalar amplitude at ``freq_hz``.

        Parameters
        ----------
        freq_hz : array_like
            frequencies, Hz (any shape).

        Returns
        -------
        ndarray
            N^2/Hz or (N m)^2/Hz, the shape of ``freq_hz``; zero outside :attr:`band_hz`.
        """
        ...

    def direction_wrench(self, com_m) -> np.ndarray:
        """The unit wrench at the centre of mass along which the scalar amplitude acts.

        Parameters
        ----------
        com_m : array_like, shape (3,)
            the system's centre of mass in the hub frame, m.

        Returns
        -------
        ndarray
            (6,) per N (a force) or per N m (a torque).
        """
        ...

    def realisation_lines(self, dt_s: float, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The lines of a seeded realisation periodic over ``n dt_s``: ``s(t) = Im(sum_l c_l exp(i 2 pi f_l t))``.

        Parameters
        ----------
        dt_s : float
            the step, s.
        n : int
            the number of samples of the record.

        Returns
        -------
        freq_hz : ndarray, shape (nl,)
            the lines' frequencies, Hz.
        c : ndarray of complex, shape (nl,)
            their complex amplitudes, N or N m.
        """
        ...

    def realisation(self, dt_s: float, n: int, t0_s: float = 0.0) -> np.ndarray:
        """The samples ``s(t0 + k dt)``, k = 0 .. n - 1, of the lines of :meth:`realisation_lines`.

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
        ndarray
            (n,) N or N m.
        """
        ...
