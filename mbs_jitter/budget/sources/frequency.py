"""The frequency-domain budget per source: lines and PSDs through the closed loop to the line of sight.

For stationary sources: the line-of-sight phasor of each line, the PSD of each random source
through ``|H g|^2``; per-source variances of APE and RPE per axis with the exact weights, the
RPE's ``1 - sinc^2(x/2)`` (``t`` uniform in the window: RMS figures; no frequency weighting
gives the maximum over every window, the ``all`` convention). The sources are independent
(random relative phases), so their variances add up to the total's. For lines, the ``all``
maximum is bounded by ``sum_k |a_k| p(x_k)`` with the peak of one sinusoid over every window
placement ``p(x) = max_delta |1 - sinc(x/2) e^{i delta}|``, ``|delta| <= min(x/2, pi)``,
``x = omega Delta t``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence, cast

import numpy as np

from mbs_io import read_only
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.budget.closed_loop import BudgetInputError, with_gear_inertia
from mbs_jitter.results import PerAxis
from mbs_jitter.budget.sources.response import AXES as _AXES
from mbs_jitter.budget.sources.response import WrenchResponse
from mbs_jitter.config.budget import AocsConfig, BudgetConfig
from mbs_jitter.config.limits import Convention
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.pointing import FrequencyDomainMetrics, metric_variances_from_lines, metric_variances_from_psd
from mbs_jitter.sources import SourceSet
from mbs_jitter.sources.model import SPECTRA, LineSource, PsdSource
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["rpe_peak_factor", "SourceContribution", "FrequencySourceBudget", "frequency_source_budget",
           "sadm_contribution", "FREQUENCY_WEIGHT_CONVENTION"]

#: convention of the exact frequency weights: the RPE's 1 - sinc^2(x/2) (t uniform in the window)
FREQUENCY_WEIGHT_CONVENTION: Convention = "disjoint"


def rpe_peak_factor(omega_rad_s, window_s: float) -> np.ndarray:
    """Largest ``|RPE| / A`` of a sinusoid ``A sin(omega t)`` over every window placement and instant (``all``).

    The window's mean is ``sinc(x/2) A sin(omega t + delta)`` with ``|delta| <= x/2`` the
    offset of the window's centre, so ``RPE / A = sin(a) - s sin(a + delta)`` peaks at
    ``|1 - s e^{i delta}|``: ``sqrt(1 - 2 s cos(min(x/2, pi)) + s^2)`` for ``s = sinc(x/2) >= 0``,
    ``1 - s`` for ``s < 0`` (``x = omega Delta t``).

    Parameters
    ----------
    omega_rad_s : angular frequencies, rad/s (any shape).
    window_s : the window Delta t, s.

    Returns
    -------
    ndarray, the peak factor (dimensionless), shape of ``omega_rad_s``.
    """
    x = np.asarray(omega_rad_s, float) * float(window_s)
    s = np.sinc(x / (2.0 * np.pi))
    c = np.where(s >= 0.0, np.cos(np.minimum(x / 2.0, np.pi)), 1.0)
    return np.sqrt(np.maximum(1.0 - 2.0 * s * c + s * s, 0.0))


def _line_metrics(freq_hz, amp, window_s) -> FrequencyDomainMetrics:
    return metric_variances_from_lines(freq_hz, amp, window_s=window_s, convention=FREQUENCY_WEIGHT_CONVENTION,
                                       axes=_AXES)


def _psd_grid(resp: WrenchResponse, f_lo: float, f_hi: float, n: int) -> np.ndarray:
    """A log grid on ``[f_lo, f_hi]`` refined around each lightly damped mode (10 points per half-power band)."""
    g = [np.geomspace(f_lo, f_hi, n)]
    for f0, z in zip(resp.modes_hz, resp.modes_zeta):
        if f_lo < f0 < f_hi:
            bw = max(2.0 * z, 1e-4) * f0
            g.append(np.clip(f0 + bw * np.linspace(-8.0, 8.0, 161), f_lo, f_hi))
    return np.unique(np.concatenate(g))


@dataclass(frozen=True)
class SourceContribution:
    """One source's share of the frequency-domain budget (rad^2, rad).

    Attributes
    ----------
    name, kind : the source's name; its kind (``wheel``, ``harmonic``, ``broadband``, a registered one, ``sadm``).
    metrics : its APE/MPE/RPE variances per axis (exact weights, RPE ``1 - sinc^2(x/2)``).
    rpe_peak_bound_rad : per axis, the bound of the ``all`` maximum of its lines (``sum |a_k| p(x_k)``);
        for a random source (a PSD) or the SADMs three times its RPE RMS (Gaussian, 99.73 %).
    line_freq_hz, line_los_rad : its lines at the line of sight: frequencies and (n, 3) attitude amplitudes.
    random : its bound is three times its RMS (a PSD source, the SADMs), not the sum of its lines' peaks.
    line_labels : what each line is (source, series, harmonic).
    line_wrench : (n, 6) amplitudes ``|P_j|`` of each line's wrench at the centre of mass, N and N m.
    """

    name: str
    kind: str
    metrics: FrequencyDomainMetrics
    rpe_peak_bound_rad: PerAxis
    line_freq_hz: np.ndarray
    line_los_rad: np.ndarray
    random: bool = False
    line_labels: tuple[str, ...] = ()
    line_wrench: np.ndarray = field(default_factory=lambda: read_only(np.zeros((0, 6))))

    def variance_rad2(self, metric: str) -> PerAxis:
        """Variance of ``metric`` (``APE``, ``MPE``, ``RPE``) per axis, rad^2."""
        m = self.metrics[metric]
        return PerAxis.of(dict(zip(m.axes, m.variance_exact_rad2)))

    def to_dict(self) -> dict:
        """JSON data (SI units)."""
        return {"name": self.name, "kind": self.kind,
                "ape_variance_rad2": self.variance_rad2("APE").to_dict(),
                "rpe_variance_rad2": self.variance_rad2("RPE").to_dict(),
                "ape_rms_rad": self.metrics.ape.rms_exact(), "rpe_rms_rad": self.metrics.rpe.rms_exact(),
                "rpe_peak_bound_rad": self.rpe_peak_bound_rad.to_dict(), "n_lines": int(self.line_freq_hz.size),
                "lines": {"labels": list(self.line_labels), "freq_hz": self.line_freq_hz.tolist(),
                          "force_amplitude_N": self.line_wrench[:, :3].tolist(),
                          "torque_amplitude_N_m": self.line_wrench[:, 3:].tolist(),
                          "los_amplitude_rad": self.line_los_rad.tolist()}}


@dataclass(frozen=True)
class FrequencySourceBudget:
    """The frequency-domain budget per source and in total (stationary sources).

    ``total`` is computed from every source's lines (lines of different sources at one
    frequency add in power: independent sources) and their PSDs on one grid; its variances
    equal the sum of the contributions' (the weights are linear in the power).
    """

    contributions: tuple[SourceContribution, ...]
    total: FrequencyDomainMetrics
    rpe_peak_bound_rad: PerAxis
    window_s: float
    assumptions: tuple[str, ...]

    def __getitem__(self, name: str) -> SourceContribution:
        for c in self.contributions:
            if c.name == name:
                return c
        raise KeyError(name)

    def total_variance_rad2(self, metric: str) -> PerAxis:
        """The total's variance of ``metric`` per axis, rad^2."""
        m = self.total[metric]
        return PerAxis.of(dict(zip(m.axes, m.variance_exact_rad2)))

    def to_dict(self) -> dict:
        """JSON data: per-source contributions, the total, the weights and assumptions (SI units)."""
        return {"window_s": self.window_s,
                "weights": {"APE": "1", "RPE": "1 - sinc^2(x/2), x = omega window_s (t uniform in the window)"},
                "note": "RMS figures: no frequency weighting gives the maximum over every window ('all'); "
                        "rpe_peak_bound_rad bounds it for the lines (coherent worst case), plus 3 sigma of the broadband and "
                        "SADM parts (treated as random)",
                "line_wrench": "each contribution's lines: amplitudes |F_x|, |F_y|, |F_z| (N) and |T_x|, |T_y|, |T_z| "
                               "(N m) of the line's wrench at the system's centre of mass, hub axes (a force's moment "
                               "about the centre of mass included), and |att_x|, |att_y|, |att_z| (rad) at the line of sight",
                "contributions": [c.to_dict() for c in self.contributions],
                "total": {"ape_variance_rad2": self.total_variance_rad2("APE").to_dict(),
                          "rpe_variance_rad2": self.total_variance_rad2("RPE").to_dict(),
                          "ape_rms_rad": self.total.ape.rms_exact(), "rpe_rms_rad": self.total.rpe.rms_exact(),
                          "rpe_peak_bound_rad": self.rpe_peak_bound_rad.to_dict()},
                "assumptions": list(self.assumptions)}


def sadm_contribution(sc: Spacecraft, sadm: SadmConfig, aocs: AocsConfig, budget: BudgetConfig, *, mu: int,
                      n_red: float, settle_s: float = 60.0, record_s: float = 60.0) -> SourceContribution:
    """The SADMs' share of the frequency-domain budget (:func:`mbs_jitter.budget.frequency.frequency_budget`).

    A rigid-load SADM run (one wing, ``settle_s`` then ``record_s``) gives the motor-side angle, a
    displacement source through the linear drive train; valid when the array slides (fine
    micro-steps), an approximation at full step.

    Parameters
    ----------
    sc : the spacecraft (as the sources' loop has it).
    sadm, aocs, budget : the scenario's tables.
    mu, n_red : the SADM case.
    settle_s, record_s : start-up discarded and record kept of the SADM run, s.

    Returns
    -------
    SourceContribution
        Named ``sadm``, kind ``sadm``; its bound of the RPE maximum is three times its RMS.
    """
    from mbs_jitter.budget.closed_loop import discretise_structure
    from mbs_jitter.budget.frequency import frequency_budget
    from mbs_jitter.sadm.simulate import simulate_rigid

    if not sc.joints:
        raise BudgetInputError(f"spacecraft {sc.name!r} has no revolute joint: no SADM to budget")
    try:
        cfg = sadm.with_updates(mu=int(mu), n_red=float(n_red), duration_s=settle_s + record_s, n_wings=1)
    except ValueError as exc:
        raise BudgetInputError(f"SADM case mu = {mu!r}, n_red = {n_red!r}: {exc}") from None
    run = simulate_rigid(cfg)
    keep = run.time_s >= settle_s
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    fb = frequency_budget(st, kp, kv, cfg, run.time_s[keep], run.signal("rotor_angle_rad")[keep],
                          window_s=budget.window_s, convention=FREQUENCY_WEIGHT_CONVENTION)
    bound = PerAxis.of({a: 3.0 * v for a, v in fb.metrics.rpe.rms_exact().items()})
    return SourceContribution("sadm", "sadm", fb.metrics, bound, np.zeros(0), np.zeros((0, 3)), random=True)


def frequency_source_budget(resp: WrenchResponse, sources: SourceSet, *, window_s: float,
                            psd_points: int = 4000, extra: Sequence[SourceContribution] = ()) -> FrequencySourceBudget:
    """Per-source and total APE/RPE variances per axis of stationary sources.

    Parameters
    ----------
    resp : the closed-loop response (:func:`wrench_response`).
    sources : the sources (every wheel at a constant speed).
    window_s : the RPE window, s.
    psd_points : points of the log grid of each broadband source (refined at the modes).
    extra : contributions computed elsewhere, added as independent sources (the SADMs':
        :func:`sadm_contribution`).

    Returns
    -------
    FrequencySourceBudget

    Raises
    ------
    BudgetInputError
        A source that is not stationary (a speed ramp), or no source.
    """
    if len(sources) == 0 and not extra:
        raise BudgetInputError("no disturbance source to budget: the scenario has no [sources] table or it is empty")
    moving = [s.name for s in sources.sources if not s.stationary]
    if moving:
        raise BudgetInputError(f"the frequency-domain budget needs stationary sources; {', '.join(moving)} "
                               "change speed (use the time-domain budget)")
    contribs = []
    all_f, all_p = [], []
    unknown = [f"{s.name} ({s.spectrum!r})" for s in sources.sources if s.spectrum not in SPECTRA]
    if unknown:
        raise BudgetInputError(f"sources {', '.join(unknown)}: a source's spectrum is one of {', '.join(SPECTRA)}")
    psd_sources = [cast(PsdSource, s) for s in sources.sources if s.spectrum == "psd"]
    if psd_sources:
        f_lo = min(s.band_hz[0] for s in psd_sources)
        f_hi = max(s.band_hz[1] for s in psd_sources)
        grid = _psd_grid(resp, f_lo, f_hi, psd_points)
        H = resp.at(grid)
    total_psd = None
    for src in sources.sources:
        kind = src.kind
        if src.spectrum == "psd":
            s = cast(PsdSource, src)
            g = s.direction_wrench(resp.com_m)
            psd = np.abs(H @ g) ** 2 * s.psd(grid)[:, None]
            m = metric_variances_from_psd(grid, psd, window_s=window_s, convention=FREQUENCY_WEIGHT_CONVENTION,
                                          axes=_AXES)
            total_psd = psd if total_psd is None else total_psd + psd
            bound = PerAxis.of({a: 3.0 * v for a, v in m.rpe.rms_exact().items()})
            contribs.append(SourceContribution(s.name, kind, m, bound, np.zeros(0), np.zeros((0, 3)), random=True))
            continue
        ls = cast(LineSource, src)
        lines = ls.lines(resp.com_m).merged()
        a = np.abs(resp.los(lines))
        if lines.n == 0:
            m = _line_metrics(np.array([1.0]), np.zeros((1, 3)), window_s)
        else:
            m = _line_metrics(lines.freq_hz, a, window_s)
        pk = rpe_peak_factor(2 * np.pi * lines.freq_hz, window_s)
        bound = PerAxis.of({ax: float(np.sum(a[:, i] * pk)) for i, ax in enumerate(_AXES)})
        contribs.append(SourceContribution(ls.name, kind, m, bound, read_only(lines.freq_hz), read_only(a),
                                           line_labels=lines.labels, line_wrench=read_only(np.abs(lines.phasor))))
        all_f.append(lines.freq_hz)
        all_p.append(a * a)
    parts = []
    if all_f:
        f = np.concatenate(all_f)
        p = np.concatenate(all_p)
        if f.size:
            order = np.argsort(f, kind="stable")
            f, p = f[order], p[order]
            # lines of different sources at one frequency: powers add (independent phases)
            uf, idx = np.unique(f, return_inverse=True)
            up = np.zeros((uf.size, 3))
            np.add.at(up, idx, p)
            parts.append(_line_metrics(uf, np.sqrt(up), window_s))
    if total_psd is not None:
        parts.append(metric_variances_from_psd(grid, total_psd, window_s=window_s,
                                               convention=FREQUENCY_WEIGHT_CONVENTION, axes=_AXES))
    contribs += list(extra)
    parts += [c.metrics for c in extra]
    total = _sum_metrics(parts, window_s)
    line_bound = {ax: sum(c.rpe_peak_bound_rad[ax] for c in contribs if not c.random) for ax in _AXES}
    bb_var = {ax: sum(c.variance_rad2("RPE")[ax] for c in contribs if c.random) for ax in _AXES}
    bound = PerAxis.of({ax: line_bound[ax] + 3.0 * math.sqrt(bb_var[ax]) for ax in _AXES})
    assumptions = tuple(resp.assumptions) + tuple(sources.assumptions()) + (
        "sources independent: their variances add (random relative phases); the lines of one wheel are coherent",
        f"exact weights: APE 1, RPE 1 - sinc^2(x/2), window {window_s:g} s",
    )
    return FrequencySourceBudget(tuple(contribs), total, bound, float(window_s), assumptions)


def _sum_metrics(parts: Sequence[FrequencyDomainMetrics], window_s: float) -> FrequencyDomainMetrics:
    """The sum of the variances of independent parts (same axes and window)."""
    from mbs_jitter.pointing import FrequencyMetric

    if len(parts) == 1:
        return parts[0]
    out = {}
    for m in ("ape", "mpe", "rpe"):
        ms = [getattr(p, m) for p in parts]
        out[m] = FrequencyMetric(ms[0].metric, ms[0].axes,
                                 tuple(float(sum(x.variance_exact_rad2[i] for x in ms)) for i in range(len(ms[0].axes))),
                                 tuple(float(sum(x.variance_rational_rad2[i] for x in ms)) for i in range(len(ms[0].axes))))
    return FrequencyDomainMetrics(ape=out["ape"], mpe=out["mpe"], rpe=out["rpe"], window_s=float(window_s),
                                  convention=FREQUENCY_WEIGHT_CONVENTION, spectrum="lines and one-sided PSD")

