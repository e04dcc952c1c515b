"""Disturbance sources as wrenches on the hub: line spectra, PSDs and time histories.

Every source gives the wrench it puts on the hub, reduced to the system's centre of mass in
the hub axes (``F_x, F_y, F_z`` in N, ``T_x, T_y, T_z`` in N m: the inputs of the inverse
model, :func:`mbs_jitter.linear.inverse_model`). A force ``F`` at the point ``p`` (hub frame,
from the origin B) gives the torque ``(p - c) x F`` about the centre of mass ``c``.

Phasor convention: a line of frequency ``f`` and complex amplitude ``P`` (6-vector) is the
wrench ``Im(P exp(i 2 pi f t))``: ``|P_j|`` is the amplitude of component ``j``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mbs_io import read_only
from mbs_jitter.errors import InputError

__all__ = ["SourceInputError", "LineSpectrum", "wrench_direction", "WRENCH_NAMES"]

WRENCH_NAMES = ("F_x", "F_y", "F_z", "T_x", "T_y", "T_z")


class SourceInputError(InputError):
    """Invalid input of a disturbance source (names the source, the field and the value)."""


def wrench_direction(kind: str, direction, position_m, com_m) -> np.ndarray:
    """The wrench at the centre of mass ``com_m`` of a unit force (at ``position_m``) or torque along ``direction``.

    Parameters
    ----------
    kind : ``"force"`` or ``"torque"``.
    direction : (3,) unit vector, hub frame.
    position_m : (3,) point of application of a force, hub frame, m.
    com_m : (3,) the system's centre of mass, hub frame, m.

    Returns
    -------
    (6,) ndarray: ``[d, (p - c) x d]`` (per N) for a force, ``[0, d]`` for a torque.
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
    freq_hz : (n,) line frequencies, Hz (> 0).
    phasor : (n, 6) complex amplitudes of ``F_x .. T_z`` (N, N m).
    labels : (n,) what each line is (source, series, harmonic).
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
        """No line."""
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
        """Lines at the same frequency (within ``rtol``) summed coherently into one, sorted by frequency."""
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
        """The wrench ``Im(sum_k P_k exp(i 2 pi f_k t))`` at the instants ``t_s``: (nt, 6), N and N m."""
        t = np.asarray(t_s, float).reshape(-1)
        out = np.zeros((t.size, 6))
        for k in range(self.n):
            e = np.exp(2j * np.pi * self.freq_hz[k] * t)
            out += np.imag(e[:, None] * self.phasor[k][None, :])
        return out
