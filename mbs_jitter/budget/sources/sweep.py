"""Speed sweep: every wheel at each speed, the line-of-sight RPE against the speed and the lines' response
against speed and frequency (Campbell / waterfall data)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mbs_io import read_only
from mbs_jitter.budget.closed_loop import BudgetInputError
from mbs_jitter.budget.sources.frequency import FREQUENCY_WEIGHT_CONVENTION, frequency_source_budget
from mbs_jitter.budget.sources.response import AXES as _AXES
from mbs_jitter.budget.sources.response import WrenchResponse
from mbs_jitter.config.limits import RPM_TO_RAD_S
from mbs_jitter.pointing import exact_weight
from mbs_jitter.sources import LineSpectrum, SourceSet

__all__ = ["SpeedSweep", "speed_sweep", "crossing_speeds_rpm", "wheel_mode_crossings", "WATCH_FRACTION"]

#: a speed is to watch when its bound of the RPE maximum exceeds this fraction of the requirement
WATCH_FRACTION = 0.5


@dataclass(frozen=True)
class SpeedSweep:
    """Every wheel at each speed of a sweep: line-of-sight RPE and the lines' response (SI units, rpm).

    Attributes
    ----------
    speeds_rpm : ndarray, shape (ns,)
        wheel speeds.
    rpe_rms_rad, ape_rms_rad : ndarray, shape (ns, 3)
        RMS RPE and APE of the wheels per axis (RPE weight ``1 - sinc^2(x/2)``).
    rpe_rms_total_rad : ndarray, shape (ns, 3)
        the same with the scenario's other sources (constant) added.
    rpe_peak_bound_rad : ndarray, shape (ns, 3)
        the bound of the wheels' ``all`` maximum.
    line_freq_hz : ndarray, shape (ns, nl)
        frequencies of the wheels' lines.
    line_los_rpe_rad : ndarray, shape (ns, nl)
        RPE-weighted line-of-sight amplitude of each line (``sqrt(sum_los |a|^2 w)``).
    line_labels : tuple[str, ...]
        (nl,) wheel, series and harmonic of each line.
    modes_hz : ndarray
        the closed loop's lightly damped modes, Hz.
    wheel_modes_hz : dict[str, ndarray]
        the wheels' own modes over the sweep (per wheel model: name -> (ns,) Hz).
    los_axes : tuple[str, ...]
        the line-of-sight axes.
    requirement_rad : float
        the RPE requirement.
    speeds_to_avoid_rpm : ndarray
        speeds whose bound of the ``all`` maximum exceeds the requirement on a line-of-sight axis.
    speeds_to_watch_rpm : ndarray
        speeds whose bound exceeds :data:`WATCH_FRACTION` of the requirement (margin below 2).
    worst : dict
        the speed of the largest line-of-sight RMS RPE, its value and the line that dominates it.
    wheel_mode_crossings : tuple[dict, ...]
        the speeds added where a harmonic meets a wheel's own mode (:func:`wheel_mode_crossings`).
    """

    speeds_rpm: np.ndarray
    rpe_rms_rad: np.ndarray
    ape_rms_rad: np.ndarray
    rpe_rms_total_rad: np.ndarray
    rpe_peak_bound_rad: np.ndarray
    line_freq_hz: np.ndarray
    line_los_rpe_rad: np.ndarray
    line_labels: tuple[str, ...]
    modes_hz: np.ndarray
    wheel_modes_hz: dict
    los_axes: tuple[str, ...]
    requirement_rad: float
    speeds_to_avoid_rpm: np.ndarray
    speeds_to_watch_rpm: np.ndarray
    worst: dict
    wheel_mode_crossings: tuple[dict, ...] = ()

    def los_index(self) -> list[int]:
        """Column indices of the line-of-sight axes.

        Returns
        -------
        list of int
            their indices in ``("x", "y", "z")``.
        """
        return [_AXES.index(a) for a in self.los_axes]

    def largest_bound_rad(self) -> float:
        """The largest bound of the RPE maximum on the line-of-sight axes over the sweep, rad.

        Returns
        -------
        float
            the bound, rad.
        """
        return float(np.max(self.rpe_peak_bound_rad[:, self.los_index()]))

    def to_dict(self) -> dict:
        """JSON data (the line arrays included).

        Returns
        -------
        dict
            the sweep, JSON-ready.
        """
        return {"speeds_rpm": self.speeds_rpm.tolist(),
                "rpe_rms_rad": {a: self.rpe_rms_rad[:, i].tolist() for i, a in enumerate(_AXES)},
                "ape_rms_rad": {a: self.ape_rms_rad[:, i].tolist() for i, a in enumerate(_AXES)},
                "rpe_rms_with_other_sources_rad": {a: self.rpe_rms_total_rad[:, i].tolist() for i, a in enumerate(_AXES)},
                "rpe_peak_bound_rad": {a: self.rpe_peak_bound_rad[:, i].tolist() for i, a in enumerate(_AXES)},
                "los_axes": list(self.los_axes), "rpe_requirement_rad": self.requirement_rad,
                "speeds_to_avoid_rpm": self.speeds_to_avoid_rpm.tolist(),
                "speeds_to_watch_rpm": self.speeds_to_watch_rpm.tolist(), "watch_fraction": WATCH_FRACTION,
                "worst": dict(self.worst),
                "modes_hz": self.modes_hz.tolist(),
                "wheel_modes_hz": {k: np.asarray(v).tolist() for k, v in self.wheel_modes_hz.items()},
                "wheel_mode_crossings": [dict(c) for c in self.wheel_mode_crossings],
                "lines": {"labels": list(self.line_labels), "freq_hz": self.line_freq_hz.tolist(),
                          "los_rpe_amplitude_rad": self.line_los_rpe_rad.tolist()}}


def crossing_speeds_rpm(resp: WrenchResponse, sources: SourceSet, lo_rpm: float, hi_rpm: float) -> np.ndarray:
    """Speeds where a wheel harmonic ``h_i Omega`` meets a lightly damped mode of the loop, rpm.

    Parameters
    ----------
    resp : WrenchResponse
        the closed-loop response (its ``modes_hz``).
    sources : SourceSet
        the sources (every harmonic number of every wheel model).
    lo_rpm, hi_rpm : float
        the range kept, rpm.

    Returns
    -------
    ndarray
        the sorted crossing speeds in ``[lo_rpm, hi_rpm]``, rpm.
    """
    hs = np.unique(np.concatenate([s.h for w in sources.wheels for s in w.model.series]))
    rpm = (60.0 * np.asarray(resp.modes_hz)[:, None] / hs[None, :]).ravel()
    return np.unique(rpm[(rpm >= lo_rpm) & (rpm <= hi_rpm)])


def wheel_mode_crossings(sources: SourceSet, lo_rpm: float, hi_rpm: float) -> tuple[dict, ...]:
    """Speeds where a wheel harmonic ``h_i Omega`` meets one of the wheel's own modes that filters it, rpm.

    The rocking mode filters the radial torque lines, which whirl forward: the undamped forward
    whirl ``w`` is a root of ``I_t w^2 - I_p Omega w - k = 0`` (``k = I_t (2 pi f_0)^2``,
    :func:`mbs_jitter.sources.wheel.whirl_frequencies_hz`), so ``w = h Omega`` where
    ``Omega^2 = k / (h (I_t h - I_p))`` (a crossing only when ``I_t h > I_p``). The radial and
    axial translation modes (``f_0``, fixed) filter the radial and axial force lines: ``Omega =
    2 pi f_0 / h``.

    Parameters
    ----------
    sources : SourceSet
        the sources (every wheel model once).
    lo_rpm, hi_rpm : float
        the range kept, rpm.

    Returns
    -------
    tuple of dict
        ``{"speed_rpm", "frequency_hz", "wheel_model", "mode", "series", "h"}`` per crossing in
        ``[lo_rpm, hi_rpm]``, sorted by speed.
    """
    out: list[dict] = []
    seen = set()
    for w in sources.wheels:
        m = w.model
        if m.name in seen:
            continue
        seen.add(m.name)
        for s in m.series:
            for h in np.asarray(s.h, float):
                omega = None
                if s.kind == "radial_torque" and m.rocking is not None:
                    it = m.rocking.it_kg_m2
                    k = it * (2.0 * np.pi * m.rocking.f0_hz) ** 2
                    if it * h > m.ip_kg_m2:
                        omega, mode = float(np.sqrt(k / (h * (it * h - m.ip_kg_m2)))), "rocking forward whirl"
                elif s.kind == "radial_force" and m.radial_translation is not None:
                    omega, mode = 2.0 * np.pi * m.radial_translation.f0_hz / h, "radial translation"
                elif s.kind == "axial_force" and m.axial_translation is not None:
                    omega, mode = 2.0 * np.pi * m.axial_translation.f0_hz / h, "axial translation"
                if omega is None:
                    continue
                rpm = omega / RPM_TO_RAD_S
                if lo_rpm <= rpm <= hi_rpm:
                    out.append({"speed_rpm": float(rpm), "frequency_hz": float(h * omega / (2.0 * np.pi)),
                                "wheel_model": m.name, "mode": mode, "series": s.kind, "h": float(h)})
    return tuple(sorted(out, key=lambda c: c["speed_rpm"]))


def speed_sweep(resp: WrenchResponse, sources: SourceSet, speeds_rpm, *, window_s: float, requirement_rad: float,
                los_axes: tuple[str, ...] = ("x", "y"), crossings: bool = True) -> SpeedSweep:
    """Every wheel at each of ``speeds_rpm`` (the other sources as they are): RPE against speed, Campbell data.

    With ``crossings`` the speeds where a harmonic meets a lightly damped mode of the loop
    (:func:`crossing_speeds_rpm`) or one of the wheel's own modes that filters it
    (:func:`wheel_mode_crossings`), within the sweep's range, are added: the resonances of modes
    with ``zeta = 0.005`` are 1 % wide, narrower than a sweep's step.

    Parameters
    ----------
    resp : WrenchResponse
        the closed-loop response.
    sources : SourceSet
        the sources (at least one wheel).
    speeds_rpm : array_like
        the sweep's speeds, rpm (> 0).
    window_s : float
        the RPE window, s.
    requirement_rad : float
        the RPE requirement, rad.
    los_axes : tuple[str, ...], optional
        the line-of-sight axes.
    crossings : bool, optional
        add the mode-crossing speeds (the loop's and the wheels' own modes).

    Returns
    -------
    SpeedSweep
        the sweep.

    Raises
    ------
    BudgetInputError
        No wheel, or a speed that is not finite and > 0 rpm.
    """
    sp = np.asarray(speeds_rpm, float).reshape(-1)
    if not sources.wheels:
        raise BudgetInputError("the scenario has no wheel ([sources.wheels]): nothing to sweep")
    if sp.size == 0 or np.any(~np.isfinite(sp)) or np.any(sp <= 0.0):
        raise BudgetInputError(f"wheel speeds must be finite and > 0 rpm (got {sp.tolist()})")
    wheel_crossings: tuple[dict, ...] = ()
    if crossings and sp.size > 1:
        lo, hi = float(sp.min()), float(sp.max())
        wheel_crossings = wheel_mode_crossings(sources, lo, hi)
        sp = np.unique(np.concatenate([sp, crossing_speeds_rpm(resp, sources, lo, hi),
                                       [c["speed_rpm"] for c in wheel_crossings]]))
    wheel_names = [w.name for w in sources.wheels]
    others = [n for n in sources.names if n not in wheel_names]
    other_var = np.zeros(3)
    if others:
        ob = frequency_source_budget(resp, sources.select(others), window_s=window_s)
        other_var = np.array([ob.total_variance_rad2("RPE")[a] for a in _AXES])
    li = [_AXES.index(a) for a in los_axes]
    rpe: Any
    bnd: Any
    rpe, ape, tot, bnd, lf, la = [], [], [], [], [], []
    labels: tuple[str, ...] = ()
    for v in sp:
        ws = sources.select(wheel_names).with_wheel_speeds(float(v))
        lines = LineSpectrum.empty()
        for w in ws.wheels:
            lines = lines + w.lines(resp.com_m)
        labels = lines.labels
        a = resp.los(lines)
        b = frequency_source_budget(resp, ws, window_s=window_s)
        r = np.array([b.total_variance_rad2("RPE")[ax] for ax in _AXES])
        rpe.append(np.sqrt(r))
        ape.append(np.sqrt([b.total_variance_rad2("APE")[ax] for ax in _AXES]))
        tot.append(np.sqrt(r + other_var))
        bnd.append([b.rpe_peak_bound_rad[ax] for ax in _AXES])
        wgt = exact_weight("RPE", 2 * np.pi * lines.freq_hz, window_s, FREQUENCY_WEIGHT_CONVENTION)
        lf.append(lines.freq_hz)
        la.append(np.sqrt(np.sum(np.abs(a[:, li]) ** 2, axis=1) * wgt))
    rpe, bnd = np.array(rpe), np.array(bnd)
    avoid = sp[np.any(bnd[:, li] > requirement_rad, axis=1)]
    watch = sp[np.any(bnd[:, li] > WATCH_FRACTION * requirement_rad, axis=1) & ~np.any(bnd[:, li] > requirement_rad, axis=1)]
    los_rms = np.sqrt(np.sum(rpe[:, li] ** 2, axis=1))
    iw = int(np.argmax(los_rms))
    il = int(np.argmax(la[iw]))
    worst = {"speed_rpm": float(sp[iw]), "rpe_rms_los_rad": float(los_rms[iw]),
             "dominant_line": labels[il], "dominant_line_hz": float(lf[iw][il])}
    wm: dict = {}
    seen = set()
    for w in sources.wheels:
        if w.model.name in seen:
            continue
        seen.add(w.model.name)
        for k, f in w.model.internal_modes_hz(sp * RPM_TO_RAD_S).items():
            wm[f"{w.model.name}: {k}"] = read_only(f)
    return SpeedSweep(read_only(sp), read_only(rpe), read_only(np.array(ape)), read_only(np.array(tot)), read_only(bnd),
                      read_only(np.array(lf)), read_only(np.array(la)), labels, resp.modes_hz, wm, tuple(los_axes),
                      float(requirement_rad), read_only(avoid), read_only(watch), worst, wheel_crossings)
