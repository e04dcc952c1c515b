"""Time domain: every source's wrench history through the budget's closed loop, and the check of the frequency domain.

Exact modal recursion (:func:`mbs_jitter._kernels.modal.modal_response`), the wrench held over
each step at its mid-step value; a stationary source starts in the periodic steady state of the
stepped loop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np

from mbs_jitter._kernels.modal import modal_response as _modal_response
from mbs_jitter.budget.closed_loop import BudgetInputError
from mbs_jitter.results import PerAxis
from mbs_jitter.budget.sources.frequency import FrequencySourceBudget
from mbs_jitter.budget.sources.response import AXES as _AXES
from mbs_jitter.budget.sources.response import WrenchResponse
from mbs_jitter.pointing import pointing_metrics
from mbs_jitter.sources import SourceSet
from mbs_jitter.sources.model import LineSource, PsdSource

__all__ = ["disturbance_responses", "TimeCheck", "time_domain_check"]


def _steady_state(a: np.ndarray, freq_hz: np.ndarray, bp: np.ndarray, bq: np.ndarray, dt_s: float) -> np.ndarray:
    """Modal state at t = 0 of the periodic steady state of the stepped loop driven by lines.

    The input ``Im(P e^{i w t})``, held over each step at its mid-step value, is
    ``(P e^{i w t} - conj(P) e^{-i w t}) / 2i`` sampled at ``t_k + dt / 2``; for
    ``z_{k+1} = a z_k + vb u_k`` the periodic solution at ``t_0 = 0`` is
    ``(vb.P e^{i w dt / 2} / (e^{i w dt} - a) - vb.conj(P) e^{-i w dt / 2} / (e^{-i w dt} - a)) / 2i``
    summed over the lines (exact for the discrete system: no start-up transient).

    Parameters
    ----------
    a : (n,) modal step factors ``e^{lambda dt}``.
    freq_hz : (nl,) line frequencies, Hz.
    bp, bq : (n, nl) the lines on the modes, ``vb P`` and ``vb conj(P)``.
    dt_s : the step, s.
    """
    z = np.zeros(a.size, complex)
    if freq_hz.size == 0:
        return z
    wdt = 2.0 * np.pi * freq_hz * dt_s
    e, h = np.exp(1j * wdt), np.exp(0.5j * wdt)
    for j in range(a.size):  # one mode at a time: the lines of a long broadband record are many
        z[j] = np.sum(bp[j] * h / (e - a[j]) - bq[j] * np.conj(h) / (np.conj(e) - a[j])) / 2j
    return z


def disturbance_responses(resp: WrenchResponse, sources: SourceSet, dt_s: float, n_steps: int, *,
                          steady_start: bool = True, chunk: int = 16384) -> dict[str, np.ndarray]:
    """Attitude histories (n_steps + 1, 3) [rad] of each source alone, at ``t_k = k dt_s``.

    Exact discretisation of the closed loop in modal form (``z_{k+1} = e^{lambda dt} z_k +
    (e^{lambda dt} - 1) / lambda V^-1 B w_k``), the wrench ``w_k`` held over each step at its
    value at ``t_k + dt / 2``; only one pole of each complex pair is stepped (the system is real).

    Parameters
    ----------
    resp : the closed-loop response.
    sources : the sources.
    dt_s : the step, s.
    n_steps : number of steps.
    steady_start : a stationary source (a wheel at constant speed, a harmonic source, a broadband
        source's record, periodic over ``n_steps dt_s``) starts in the periodic steady state of
        the stepped loop (it has been running before t = 0); a speed ramp starts at rest.
    chunk : steps per block of work (memory).

    Returns
    -------
    dict
        Source name -> (n_steps + 1, 3) attitude about x_b, y_b, z_b, rad.
    """
    if not (dt_s > 0.0 and n_steps >= 1):
        raise BudgetInputError(f"dt_s = {dt_s!r} s and n_steps = {n_steps!r} must be > 0")
    lam = resp.eigenvalues
    keep = lam.imag >= 0.0
    weight = np.where(lam.imag[keep] > 0.0, 2.0, 1.0)
    lam_k = lam[keep]
    a = np.exp(lam_k * dt_s)
    beta = (a - 1.0) / lam_k
    vb = np.ascontiguousarray(resp.vb[keep] * beta[:, None])
    cv = np.ascontiguousarray(resp.cv[:, keep] * weight[None, :])
    t = dt_s * np.arange(n_steps + 1)
    out = {}
    for src in sources.sources:
        y = np.zeros((n_steps + 1, 3))
        z = np.zeros(lam_k.size, complex)
        bb = g = None
        ls = cast(LineSource, src)
        if src.spectrum == "psd":
            s = cast(PsdSource, src)
            g = s.direction_wrench(resp.com_m)
            bb = s.realisation(dt_s, n_steps, 0.5 * dt_s)  # the mid-step values
            if steady_start:
                f, c = s.realisation_lines(dt_s, n_steps)
                vg = vb @ g
                z = _steady_state(a, f, vg[:, None] * c[None, :], vg[:, None] * np.conj(c)[None, :], dt_s)
        elif steady_start and ls.stationary:
            lines = ls.lines(resp.com_m)
            z = _steady_state(a, lines.freq_hz, vb @ lines.phasor.T, vb @ np.conj(lines.phasor).T, dt_s)
        for k0 in range(0, n_steps, chunk):
            k1 = min(n_steps, k0 + chunk)
            if bb is not None and g is not None:
                w = bb[k0:k1, None] * g[None, :]
            else:
                w = ls.wrench_history(t[k0:k1] + 0.5 * dt_s, resp.com_m)
            z = _modal_response(a, vb, cv, np.ascontiguousarray(w), z, y[k0:k1])
        y[n_steps] = np.real(cv @ z)
        out[src.name] = y
    return out


def _ratio(a: float, b: float) -> float:
    return a / b if b != 0.0 else math.nan


def _finite(p: PerAxis) -> dict:
    return {a: (v if math.isfinite(v) else None) for a, v in p.to_dict().items()}


@dataclass(frozen=True)
class TimeCheck:
    """The frequency-domain budget against the time domain on a stationary case (RMS, rad).

    Attributes
    ----------
    record_s, settle_s, dt_s : the record after the settling time, the settling time, the step, s.
    ape_rms_time_rad, ape_rms_frequency_rad, rpe_rms_time_rad, rpe_rms_frequency_rad : per axis.
    ratio_rpe, ratio_ape : frequency / time per axis (NaN on an axis the sources do not move, ``null`` in JSON).
    wall_s : time taken, s.
    """

    record_s: float
    settle_s: float
    dt_s: float
    ape_rms_time_rad: PerAxis
    ape_rms_frequency_rad: PerAxis
    rpe_rms_time_rad: PerAxis
    rpe_rms_frequency_rad: PerAxis
    wall_s: float

    @property
    def ratio_rpe(self) -> PerAxis:
        """Frequency-domain / time-domain RMS RPE per axis (NaN where the time domain's is 0)."""
        return PerAxis.of({a: _ratio(self.rpe_rms_frequency_rad[a], self.rpe_rms_time_rad[a]) for a in _AXES})

    @property
    def ratio_ape(self) -> PerAxis:
        """Frequency-domain / time-domain RMS APE per axis (NaN where the time domain's is 0)."""
        return PerAxis.of({a: _ratio(self.ape_rms_frequency_rad[a], self.ape_rms_time_rad[a]) for a in _AXES})

    def to_dict(self) -> dict:
        """JSON data."""
        return {"record_s": self.record_s, "settle_s": self.settle_s, "dt_s": self.dt_s,
                "ape_rms_time_rad": self.ape_rms_time_rad.to_dict(),
                "ape_rms_frequency_rad": self.ape_rms_frequency_rad.to_dict(),
                "rpe_rms_time_rad": self.rpe_rms_time_rad.to_dict(),
                "rpe_rms_frequency_rad": self.rpe_rms_frequency_rad.to_dict(),
                "ratio_rpe_frequency_to_time": _finite(self.ratio_rpe),
                "ratio_ape_frequency_to_time": _finite(self.ratio_ape),
                "time_domain_convention": "disjoint windows (t uniform in the window: the 1 - sinc^2 weight's)",
                "wall_s": self.wall_s}


def time_domain_check(resp: WrenchResponse, sources: SourceSet, budget: FrequencySourceBudget, *, window_s: float,
                      settle_s: float, record_s: float, dt_s: float) -> TimeCheck:
    """Simulate the stationary sources together and compare their RMS APE and RPE with ``budget``'s.

    The frequency-domain figures are the sum of the variances of the contributions of ``sources``
    (an ``extra`` contribution of the budget, the SADMs', is left out).

    Parameters
    ----------
    resp : the closed-loop response.
    sources : the stationary sources of ``budget``.
    budget : their frequency-domain budget.
    window_s : the RPE window, s.
    settle_s, record_s : the time discarded and the record kept, s.
    dt_s : the step, s.

    Returns
    -------
    TimeCheck
        RMS over disjoint windows (``t`` uniform in the window: the weight ``1 - sinc^2``'s).
    """
    import time

    t0 = time.perf_counter()
    n = int(round((settle_s + record_s) / dt_s))
    ys = disturbance_responses(resp, sources, dt_s, n)
    y = sum(ys.values())
    t = dt_s * np.arange(n + 1)
    m = pointing_metrics(t, y, window_s=window_s, settle_s=settle_s, convention="disjoint", axes=_AXES)
    mine = [c for c in budget.contributions if c.name in sources.names]  # not the SADMs' (no time history here)

    def rms(metric: str) -> PerAxis:
        return PerAxis.of({a: math.sqrt(sum(c.variance_rad2(metric)[a] for c in mine)) for a in _AXES})

    return TimeCheck(float(record_s), float(settle_s), float(dt_s), PerAxis.of(m.ape.rms_rad()), rms("APE"),
                     PerAxis.of(m.rpe.rms_rad()), rms("RPE"), time.perf_counter() - t0)
