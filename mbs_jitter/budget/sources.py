"""Budgets over every disturbance source: per-source frequency domain, multi-source time domain, speed sweep.

The path from a source to the line of sight is the closed loop of the budget, linear: the
structure (inverse model at the scenario's tilts, ``J_Gear`` on each joint), the PD of Eq. (14)
(continuous: its 0.06 rad/s bandwidth is far below the sources' lines) and each SADM as its
linear drive train (the gearbox spring ``K_Gear`` and the friction slope at the nominal speed
between the joint and the motor, which holds: :mod:`mbs_jitter.budget.frequency`). A source's
wrench enters as the hub wrench at the system's centre of mass (inputs ``F_x .. T_z``).

- Frequency domain (stationary sources): the line-of-sight phasor of each line, the PSD of each
  broadband source through ``|H g|^2``; per-source variances of APE and RPE per axis with the
  exact weights, the RPE's ``1 - sinc^2(x/2)`` (``t`` uniform in the window: RMS figures; no
  frequency weighting gives the maximum over every window, the ``all`` convention). The sources
  are independent (random relative phases), so their variances add up to the total's.
  For lines, the ``all`` maximum is bounded by ``sum_k |a_k| p(x_k)`` with the peak of one
  sinusoid over every window placement ``p(x) = max_delta |1 - sinc(x/2) e^{i delta}|``,
  ``|delta| <= min(x/2, pi)``, ``x = omega Delta t``.
- Time domain: every source's wrench history through the same closed loop (exact modal
  recursion, the wrench held over each step at its mid-step value), added to the SADM case of
  :func:`mbs_jitter.budget.closed_loop.simulate_case` (superposition: the structure and the
  disturbance path are linear; the SADM and the PD saturation do not see the sources' motion).
- Speed sweep: every wheel at each speed, the line-of-sight RPE against the speed and the
  lines' response against speed and frequency (Campbell / waterfall data).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Sequence

import numpy as np
from numba import njit

from mbs_io import read_only
from mbs_jitter import linear
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.budget.closed_loop import (BudgetInputError, CaseResult, CaseSummary, PerAxis, simulate_case,
                                           with_gear_inertia)
from mbs_jitter.budget.frequency import drive_slope_N_m_s_per_rad
from mbs_jitter.config.budget import AocsConfig, BudgetConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.config.limits import RPM_TO_RAD_S
from mbs_jitter.pointing import (FrequencyDomainMetrics, exact_weight, metric_variances_from_lines,
                                 metric_variances_from_psd, pointing_metrics)
from mbs_jitter.sources import BroadbandSource, LineSpectrum, SourceSet, Wheel
from mbs_jitter.spacecraft import Spacecraft

__all__ = ["WrenchResponse", "wrench_response", "rpe_peak_factor", "SourceContribution", "FrequencySourceBudget",
           "frequency_source_budget", "sadm_contribution", "crossing_speeds_rpm", "disturbance_responses", "TimeCheck", "time_domain_check", "SpeedSweep",
           "speed_sweep", "WATCH_FRACTION", "SourcesCase", "simulate_with_sources", "FREQUENCY_WEIGHT_CONVENTION",
           "with_wheel_momentum", "SourcesCaseSummary", "SourcesCaseResult", "simulate_case_with_sources",
           "source_selection", "CaseSources", "case_sources"]

#: a speed is to watch when its bound of the RPE maximum exceeds this fraction of the requirement
WATCH_FRACTION = 0.5
#: convention of the exact frequency weights: the RPE's 1 - sinc^2(x/2) (t uniform in the window)
FREQUENCY_WEIGHT_CONVENTION = "disjoint"
_AXES = ("x", "y", "z")


@dataclass(frozen=True)
class WrenchResponse:
    """The closed loop from the hub wrench at the centre of mass to the hub attitude, in modal form.

    ``H(j w) = C V diag(1 / (j w - lambda)) V^-1 B``, (3, 6) per frequency: rad per N (forces)
    and rad per N m (torques).

    Attributes
    ----------
    eigenvalues : (n,) closed-loop poles, rad/s.
    cv : (3, n) attitude rows in modal coordinates.
    vb : (n, 6) wrench columns in modal coordinates.
    com_m : (3,) the system's centre of mass in the hub frame, m.
    inertia_com_kg_m2 : (3, 3) the system's inertia about it.
    modes_hz, modes_zeta : the lightly damped closed-loop modes (zeta < 0.2, above 0.05 Hz): frequency and damping.
    assumptions : what the response rests on.
    """

    eigenvalues: np.ndarray
    cv: np.ndarray
    vb: np.ndarray
    com_m: np.ndarray
    inertia_com_kg_m2: np.ndarray
    modes_hz: np.ndarray
    modes_zeta: np.ndarray
    assumptions: tuple[str, ...] = field(default=())

    def at(self, freq_hz) -> np.ndarray:
        """``H`` at ``freq_hz``: (nf, 3, 6) complex."""
        s = 2j * np.pi * np.asarray(freq_hz, float).reshape(-1)
        r = 1.0 / (s[:, None] - self.eigenvalues[None, :])
        return np.einsum("an,fn,nm->fam", self.cv, r, self.vb)

    def los(self, lines: LineSpectrum) -> np.ndarray:
        """Attitude phasors of the lines: (n, 3) complex (rad), ``att = Im(a exp(i 2 pi f t))``."""
        if lines.n == 0:
            return np.zeros((0, 3), complex)
        return np.einsum("fam,fm->fa", self.at(lines.freq_hz), lines.phasor)


def wrench_response(sc: Spacecraft, sadm: SadmConfig, aocs: AocsConfig) -> WrenchResponse:
    """The closed-loop hub wrench -> attitude response of the budget's spacecraft.

    Parameters
    ----------
    sc : the spacecraft as built from the scenario (``J_Gear`` is added here, as the budget does).
    sadm, aocs : the scenario's tables (``K_Gear``, the friction slope, ``J_Gear``; the PD).

    Returns
    -------
    WrenchResponse

    Raises
    ------
    BudgetInputError
        When the closed loop is not asymptotically stable.
    """
    scg = with_gear_inertia(sc, sadm.j_gear_kg_m2) if sc.joints else sc
    G = linear.inverse_model(scg)
    ins, outs = list(G.input_labels), list(G.output_labels)
    A, B, C = (np.asarray(M, float) for M in (G.A, G.B, G.C))
    D = np.asarray(G.D, float)
    mp = sc.mass_properties()
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(mp.inertia_com_kg_m2))
    joints = [a.name for a in scg.joints]
    c_drive = drive_slope_N_m_s_per_rad(sadm) if joints else 0.0
    F = np.zeros((B.shape[1], C.shape[0]))
    for i, ax in enumerate(_AXES):
        F[ins.index(f"T_{ax}"), outs.index(f"att_{ax}")] = -kv[i] * kp[i]
        F[ins.index(f"T_{ax}"), outs.index(f"rate_{ax}")] = -kv[i]
    for j in joints:
        F[ins.index(f"Cm_{j}"), outs.index(f"theta_{j}")] = -sadm.k_gear_N_m_per_rad
        F[ins.index(f"Cm_{j}"), outs.index(f"thetad_{j}")] = -c_drive
    used = np.flatnonzero(np.any(F != 0.0, axis=0))
    if np.any(D[used] != 0.0):
        raise BudgetInputError("the attitude, rate and joint rows of the inverse model must have no feedthrough")
    Acl = A + B @ F @ C
    lam, V = np.linalg.eig(Acl)
    if np.max(lam.real) >= 0.0:
        raise BudgetInputError(f"the closed loop of the budget is not stable (pole {lam[np.argmax(lam.real)]:.4g} rad/s)")
    iw = [ins.index(n) for n in ("F_x", "F_y", "F_z", "T_x", "T_y", "T_z")]
    ia = [outs.index(f"att_{a}") for a in _AXES]
    vb = np.linalg.solve(V, B[:, iw].astype(complex))
    cv = C[ia].astype(complex) @ V
    wn = np.abs(lam)
    zeta = -lam.real / np.where(wn > 0, wn, 1.0)
    keep = (lam.imag > 0) & (zeta < 0.2) & (wn / (2 * np.pi) > 0.05)
    order = np.argsort(wn[keep])
    assumptions = (
        "linear closed loop: inverse model at the scenario's tilts, J_Gear on each joint, continuous PD of Eq. (14) "
        f"(kp {kp[0]:.4g} 1/s, kv {np.round(kv, 4).tolist()} N m s), each SADM a linear drive train "
        f"(K_Gear {sadm.k_gear_N_m_per_rad:g} N m/rad, friction slope {c_drive:.4g} N m s/rad)",
        "sources on the hub: their wrench reduced to the system's centre of mass "
        f"{np.round(mp.com_m, 6).tolist()} m",
        "modes above the highest kept appendage mode are missing (the structure is rigid there)",
    )
    return WrenchResponse(read_only(lam, complex), read_only(cv, complex), read_only(vb, complex),
                          read_only(mp.com_m), read_only(mp.inertia_com_kg_m2), read_only(wn[keep][order] / (2 * np.pi)),
                          read_only(zeta[keep][order]), assumptions)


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
    name, kind : the source's name; ``wheel``, ``harmonic`` or ``broadband``.
    metrics : its APE/MPE/RPE variances per axis (exact weights, RPE ``1 - sinc^2(x/2)``).
    rpe_peak_bound_rad : per axis, the bound of the ``all`` maximum of its lines (``sum |a_k| p(x_k)``);
        for a broadband source or the SADMs three times its RPE RMS (Gaussian, 99.73 %).
    line_freq_hz, line_los_rad : its lines at the line of sight: frequencies and (n, 3) attitude amplitudes.
    """

    name: str
    kind: str
    metrics: FrequencyDomainMetrics
    rpe_peak_bound_rad: PerAxis
    line_freq_hz: np.ndarray
    line_los_rad: np.ndarray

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
                "rpe_peak_bound_rad": self.rpe_peak_bound_rad.to_dict(), "n_lines": int(self.line_freq_hz.size)}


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
    return SourceContribution("sadm", "sadm", fb.metrics, bound, np.zeros(0), np.zeros((0, 3)))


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
    bb_sources = [s for s in sources.sources if isinstance(s, BroadbandSource)]
    if bb_sources:
        f_lo = min(s.freq_hz[0] for s in bb_sources)
        f_hi = max(s.freq_hz[-1] for s in bb_sources)
        grid = _psd_grid(resp, f_lo, f_hi, psd_points)
        H = resp.at(grid)
    total_psd = None
    for s in sources.sources:
        kind = "wheel" if isinstance(s, Wheel) else s.source_kind
        if isinstance(s, BroadbandSource):
            g = s.direction_wrench(resp.com_m)
            psd = np.abs(H @ g) ** 2 * s.psd(grid)[:, None]
            m = metric_variances_from_psd(grid, psd, window_s=window_s, convention=FREQUENCY_WEIGHT_CONVENTION,
                                          axes=_AXES)
            total_psd = psd if total_psd is None else total_psd + psd
            bound = PerAxis.of({a: 3.0 * v for a, v in m.rpe.rms_exact().items()})
            contribs.append(SourceContribution(s.name, kind, m, bound, np.zeros(0), np.zeros((0, 3))))
            continue
        lines = s.lines(resp.com_m).merged()
        a = np.abs(resp.los(lines))
        if lines.n == 0:
            m = _line_metrics(np.array([1.0]), np.zeros((1, 3)), window_s)
        else:
            m = _line_metrics(lines.freq_hz, a, window_s)
        pk = rpe_peak_factor(2 * np.pi * lines.freq_hz, window_s)
        bound = PerAxis.of({ax: float(np.sum(a[:, i] * pk)) for i, ax in enumerate(_AXES)})
        contribs.append(SourceContribution(s.name, kind, m, bound, read_only(lines.freq_hz), read_only(a)))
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
    random_kinds = ("broadband", "sadm")
    line_bound = {ax: sum(c.rpe_peak_bound_rad[ax] for c in contribs if c.kind not in random_kinds) for ax in _AXES}
    bb_var = {ax: sum(c.variance_rad2("RPE")[ax] for c in contribs if c.kind in random_kinds) for ax in _AXES}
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


# ----------------------------------------------------------------------------- time domain


@njit(cache=True)
def _modal_response(a, vb, cv, w, z, y):  # pragma: no cover - compiled
    """``y[k] = Re(cv z_k)``, ``z_{k+1} = a z_k + vb w_k`` per mode (one of each conjugate pair); returns ``z``."""
    n_t = w.shape[0]
    n = a.shape[0]
    n_in = w.shape[1]
    n_out = cv.shape[0]
    for k in range(n_t):
        for i in range(n_out):
            acc = 0.0
            for j in range(n):
                acc += (cv[i, j] * z[j]).real
            y[k, i] = acc
        for j in range(n):
            q = 0.0 + 0.0j
            for m in range(n_in):
                q += vb[j, m] * w[k, m]
            z[j] = a[j] * z[j] + q
    return z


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
    for s in sources.sources:
        y = np.zeros((n_steps + 1, 3))
        broadband = isinstance(s, BroadbandSource)
        z = np.zeros(lam_k.size, complex)
        bb = g = None
        if broadband:
            g = s.direction_wrench(resp.com_m)
            bb = s.realisation(dt_s, n_steps, 0.5 * dt_s)  # the mid-step values
            if steady_start:
                f, c = s.realisation_lines(dt_s, n_steps)
                vg = vb @ g
                z = _steady_state(a, f, vg[:, None] * c[None, :], vg[:, None] * np.conj(c)[None, :], dt_s)
        elif steady_start and s.stationary:
            lines = s.lines(resp.com_m)
            z = _steady_state(a, lines.freq_hz, vb @ lines.phasor.T, vb @ np.conj(lines.phasor).T, dt_s)
        for k0 in range(0, n_steps, chunk):
            k1 = min(n_steps, k0 + chunk)
            if bb is not None:
                w = bb[k0:k1, None] * g[None, :]
            else:
                w = s.wrench_history(t[k0:k1] + 0.5 * dt_s, resp.com_m)
            z = _modal_response(a, vb, cv, np.ascontiguousarray(w), z, y[k0:k1])
        y[n_steps] = np.real(cv @ z)
        out[s.name] = y
    return out


@dataclass(frozen=True)
class TimeCheck:
    """The frequency-domain budget against the time domain on a stationary case (RMS, rad).

    Attributes
    ----------
    record_s, settle_s, dt_s : the record after the settling time, the settling time, the step, s.
    ape_rms_time_rad, ape_rms_frequency_rad, rpe_rms_time_rad, rpe_rms_frequency_rad : per axis.
    ratio_rpe, ratio_ape : frequency / time per axis.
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
        """Frequency-domain / time-domain RMS RPE per axis."""
        return PerAxis.of({a: self.rpe_rms_frequency_rad[a] / self.rpe_rms_time_rad[a] for a in _AXES})

    @property
    def ratio_ape(self) -> PerAxis:
        """Frequency-domain / time-domain RMS APE per axis."""
        return PerAxis.of({a: self.ape_rms_frequency_rad[a] / self.ape_rms_time_rad[a] for a in _AXES})

    def to_dict(self) -> dict:
        """JSON data."""
        return {"record_s": self.record_s, "settle_s": self.settle_s, "dt_s": self.dt_s,
                "ape_rms_time_rad": self.ape_rms_time_rad.to_dict(),
                "ape_rms_frequency_rad": self.ape_rms_frequency_rad.to_dict(),
                "rpe_rms_time_rad": self.rpe_rms_time_rad.to_dict(),
                "rpe_rms_frequency_rad": self.rpe_rms_frequency_rad.to_dict(),
                "ratio_rpe_frequency_to_time": self.ratio_rpe.to_dict(),
                "ratio_ape_frequency_to_time": self.ratio_ape.to_dict(),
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


# ----------------------------------------------------------------------------- speed sweep


@dataclass(frozen=True)
class SpeedSweep:
    """Every wheel at each speed of a sweep: line-of-sight RPE and the lines' response (SI units, rpm).

    Attributes
    ----------
    speeds_rpm : (ns,) wheel speeds.
    rpe_rms_rad, ape_rms_rad : (ns, 3) RMS RPE and APE of the wheels per axis (RPE weight ``1 - sinc^2(x/2)``).
    rpe_rms_total_rad : (ns, 3) the same with the scenario's other sources (constant) added.
    rpe_peak_bound_rad : (ns, 3) the bound of the wheels' ``all`` maximum.
    line_freq_hz : (ns, nl) frequencies of the wheels' lines.
    line_los_rpe_rad : (ns, nl) RPE-weighted line-of-sight amplitude of each line (``sqrt(sum_los |a|^2 w)``).
    line_labels : (nl,) wheel, series and harmonic of each line.
    modes_hz : the closed loop's lightly damped modes, Hz.
    wheel_modes_hz : the wheels' own modes over the sweep (per wheel model: name -> (ns,) Hz).
    los_axes : the line-of-sight axes.
    requirement_rad : the RPE requirement.
    speeds_to_avoid_rpm : speeds whose bound of the ``all`` maximum exceeds the requirement on a line-of-sight axis.
    speeds_to_watch_rpm : speeds whose bound exceeds :data:`WATCH_FRACTION` of the requirement (margin below 2).
    worst : the speed of the largest line-of-sight RMS RPE, its value and the line that dominates it.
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

    def los_index(self) -> list[int]:
        """Column indices of the line-of-sight axes."""
        return [_AXES.index(a) for a in self.los_axes]

    def largest_bound_rad(self) -> float:
        """The largest bound of the RPE maximum on the line-of-sight axes over the sweep, rad."""
        return float(np.max(self.rpe_peak_bound_rad[:, self.los_index()]))

    def to_dict(self) -> dict:
        """JSON data (the line arrays included)."""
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
                "lines": {"labels": list(self.line_labels), "freq_hz": self.line_freq_hz.tolist(),
                          "los_rpe_amplitude_rad": self.line_los_rpe_rad.tolist()}}


def crossing_speeds_rpm(resp: WrenchResponse, sources: SourceSet, lo_rpm: float, hi_rpm: float) -> np.ndarray:
    """Speeds where a wheel harmonic ``h_i Omega`` meets a lightly damped mode of the loop, rpm.

    Parameters
    ----------
    resp : the closed-loop response (its ``modes_hz``).
    sources : the sources (every harmonic number of every wheel model).
    lo_rpm, hi_rpm : the range kept, rpm.

    Returns
    -------
    ndarray, the sorted crossing speeds in ``[lo_rpm, hi_rpm]``, rpm.
    """
    hs = np.unique(np.concatenate([s.h for w in sources.wheels for s in w.model.series]))
    rpm = (60.0 * np.asarray(resp.modes_hz)[:, None] / hs[None, :]).ravel()
    return np.unique(rpm[(rpm >= lo_rpm) & (rpm <= hi_rpm)])


def speed_sweep(resp: WrenchResponse, sources: SourceSet, speeds_rpm, *, window_s: float, requirement_rad: float,
                los_axes: tuple[str, ...] = ("x", "y"), crossings: bool = True) -> SpeedSweep:
    """Every wheel at each of ``speeds_rpm`` (the other sources as they are): RPE against speed, Campbell data.

    With ``crossings`` the speeds where a harmonic meets a lightly damped mode of the loop
    (:func:`crossing_speeds_rpm`, within the sweep's range) are added: the resonances of modes
    with ``zeta = 0.005`` are 1 % wide, narrower than a sweep's step.

    Parameters
    ----------
    resp : the closed-loop response.
    sources : the sources (at least one wheel).
    speeds_rpm : the sweep's speeds, rpm (> 0).
    window_s : the RPE window, s.
    requirement_rad : the RPE requirement, rad.
    los_axes : the line-of-sight axes.
    crossings : add the mode-crossing speeds.

    Returns
    -------
    SpeedSweep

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
    if crossings and sp.size > 1:
        sp = np.unique(np.concatenate([sp, crossing_speeds_rpm(resp, sources, float(sp.min()), float(sp.max()))]))
    wheel_names = [w.name for w in sources.wheels]
    others = [n for n in sources.names if n not in wheel_names]
    other_var = np.zeros(3)
    if others:
        ob = frequency_source_budget(resp, sources.select(others), window_s=window_s)
        other_var = np.array([ob.total_variance_rad2("RPE")[a] for a in _AXES])
    li = [_AXES.index(a) for a in los_axes]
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
                      float(requirement_rad), read_only(avoid), read_only(watch), worst)


# ----------------------------------------------------------------------------- with the SADM


@dataclass(frozen=True)
class SourcesCase:
    """A time-domain case with the SADM and the other sources (superposition), per-source figures.

    Attributes
    ----------
    t_s : (n + 1,) instants, s.
    att_rad : (n + 1, 3) total hub attitude, rad.
    contributions : source name (``sadm`` for the drives) -> ``{"ape_max_rad", "ape_rms_rad", "rpe_max_rad",
        "rpe_rms_rad"}``
        per axis, each source alone.
    total : the same for the total.
    convention : the window convention of the RPE.
    assumptions : what the case rests on.
    """

    t_s: np.ndarray
    att_rad: np.ndarray
    contributions: dict
    total: dict
    convention: str
    assumptions: tuple[str, ...]

    def to_dict(self) -> dict:
        """JSON data (without the histories)."""
        return {"contributions": self.contributions, "total": self.total, "convention": self.convention,
                "note": "time domain: maxima of the sources alone do not add up to the total's; RMS variances "
                        "add when the sources are independent",
                "assumptions": list(self.assumptions)}


def _figures(t, att, budget: BudgetConfig, settle_s: float) -> dict:
    m = pointing_metrics(t, att, window_s=budget.window_s, settle_s=settle_s, convention=budget.convention,
                         axes=_AXES)
    return {"ape_max_rad": m.ape.max_rad(), "ape_rms_rad": m.ape.rms_rad(), "rpe_max_rad": m.rpe.max_rad(),
            "rpe_rms_rad": m.rpe.rms_rad()}


def simulate_with_sources(sc: Spacecraft, sadm: SadmConfig, aocs: AocsConfig, budget: BudgetConfig,
                          sources: SourceSet, *, mu: int, n_red: float, include_sadm: bool = True,
                          duration_s: float | None = None, resp: WrenchResponse | None = None,
                          progress=None, stop=None) -> SourcesCase:
    """One time-domain case of the budget with the SADM (optional) and every source of ``sources``.

    The SADM case is :func:`mbs_jitter.budget.closed_loop.simulate_case` as the budget runs it;
    each source's attitude history (:func:`disturbance_responses`, at the budget's structure
    step) is added to it.

    Parameters
    ----------
    sc : the spacecraft as built from the scenario.
    sadm, aocs, budget : the scenario's tables.
    sources : the sources (speed ramps allowed: they start at rest).
    mu, n_red : the SADM case.
    include_sadm : run the SADM case (else the sources alone, on the same instants).
    duration_s : overrides the budget table's duration, s.
    resp : the closed-loop response, when computed before.
    progress, stop : passed to the SADM case.

    Returns
    -------
    SourcesCase
    """
    duration = float(budget.duration_s if duration_s is None else duration_s)
    dt = float(budget.structure_dt_s)
    assumptions = []
    if include_sadm:
        case = simulate_case(sc, sadm, aocs, budget, mu=mu, n_red=n_red, duration_s=duration, progress=progress,
                             stop=stop)
        t = np.asarray(case.t_s)
        att_sadm = np.asarray(case.att_rad)
        assumptions.append(f"SADM: closed-loop case mu = {mu}, N_red = {n_red:g} of the budget "
                           "(mbs_jitter.budget.closed_loop.simulate_case)")
    else:
        n = int(math.floor(duration / dt + 1e-9))
        t = dt * np.arange(n + 1)
        att_sadm = None
    settle = min(budget.settle_s, max(0.0, t[-1] - budget.window_s))
    contributions = {}
    total = np.zeros((t.size, 3)) if att_sadm is None else att_sadm.copy()
    if att_sadm is not None:
        contributions["sadm"] = _figures(t, att_sadm, budget, settle)
    if len(sources):
        resp = resp if resp is not None else wrench_response(sc, sadm, aocs)
        ys = disturbance_responses(resp, sources, dt, t.size - 1)
        for name, y in ys.items():
            contributions[name] = _figures(t, y, budget, settle)
            total += y
        assumptions += list(resp.assumptions) + list(sources.assumptions())
        assumptions.append("superposition: the sources' motion does not feed back on the SADM co-simulation or "
                           "the PD's saturation")
    return SourcesCase(read_only(t), read_only(total), contributions, _figures(t, total, budget, settle),
                       budget.convention, tuple(assumptions))


# ----------------------------------------------------------------------------- the budget's cases with the sources


def with_wheel_momentum(scenario, sc: Spacecraft, sources: SourceSet) -> tuple[Spacecraft, np.ndarray, str]:
    """The spacecraft with the wheels' angular momentum on the hub, unless the scenario's ``[hub]`` gives one.

    Parameters
    ----------
    scenario : the validated scenario (its ``[hub] angular_momentum_N_m_s``, None when absent).
    sc : its spacecraft.
    sources : its sources (the wheels at their speeds at t = 0).

    Returns
    -------
    (spacecraft, h, note) : the spacecraft used, its hub momentum (3,) N m s, and where that comes from.
    """
    from dataclasses import replace

    given = getattr(scenario.hub, "angular_momentum_N_m_s", None)
    h_wheels = sources.angular_momentum_N_m_s()
    if given is not None:
        h = np.asarray(given, float)
        note = ("[hub] angular_momentum_N_m_s of the scenario" +
                ("" if np.allclose(h, h_wheels, rtol=1e-6, atol=1e-9) else
                 f" (the wheels at their speeds hold {np.round(h_wheels, 6).tolist()} N m s)"))
        return sc, h, note
    if not sources.wheels:
        return sc, np.asarray(sc.hub.angular_momentum_N_m_s, float), "no wheel: the hub's own momentum"
    note = "the wheels at their speeds of the file: sum of I_p Omega a"
    # the scenario's "no embedded angular momentum" no longer holds: say where the hub's comes from
    kept = tuple(a for a in sc.assumptions if not a.startswith("no embedded angular momentum in the hub"))
    stated = kept + (f"hub angular momentum {[round(float(v), 6) for v in h_wheels]} N m s: {note}",)
    return (replace(sc, hub=replace(sc.hub, angular_momentum_N_m_s=h_wheels), assumptions=stated), h_wheels, note)


@dataclass(frozen=True)
class SourcesCaseSummary(CaseSummary):
    """A budget row with the per-source figures of its case (``contributions``, each source alone)."""

    contributions: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The row of :class:`~mbs_jitter.budget.closed_loop.CaseSummary` plus ``contributions`` per source."""
        return {**super().to_dict(), "contributions": self.contributions}


@dataclass(frozen=True)
class SourcesCaseResult(CaseResult):
    """A budget case with the sources' attitude added to the SADM's (superposition), and each source's figures."""

    contributions: dict = field(default_factory=dict)

    def summary(self, los_axes: tuple[str, ...] = ("x", "y")) -> SourcesCaseSummary:
        """The case's row of the budget, with ``contributions``."""
        base = CaseResult.summary(self, los_axes)
        return SourcesCaseSummary(**{f.name: getattr(base, f.name) for f in fields(CaseSummary)},
                                  contributions=self.contributions)


@dataclass(frozen=True)
class CaseSources:
    """The disturbance sources of a budget's cases, resolved once from the scenario and the selection.

    Built by :func:`case_sources` in the process that starts a sweep and sent whole with its task
    (:class:`mbs_jitter.budget.study.SweepTables`): the workers do not read ``[sources]`` again.

    Attributes
    ----------
    sadm : the SADM drives are simulated (``"sadm"`` selected).
    selected : the other sources selected (``"wheels"`` expanded to every wheel), in the file's order.
    every : every source of the scenario: the wheels spin, their momentum on the hub, whether or not
        their disturbance is selected.
    """

    sadm: bool
    selected: SourceSet
    every: SourceSet

    @property
    def names(self) -> tuple[str, ...]:
        """The sources the cases add up: ``"sadm"`` when selected, then the others' names."""
        return ("sadm",) * self.sadm + self.selected.names

    def disturbances(self) -> str:
        """What disturbs the line of sight, in words (``"disturbances"`` of the cases' assumptions)."""
        return "selected sources: " + ", ".join(self.names)


def case_sources(scenario, select: Sequence[str]) -> CaseSources:
    """The sources named in ``select``, resolved against the scenario's ``[sources]``.

    Parameters
    ----------
    scenario : the validated scenario.
    select : source names, ``"sadm"`` for the drives and ``"wheels"`` for every wheel (e.g. the
        names of :func:`source_selection`).

    Returns
    -------
    CaseSources

    Raises
    ------
    BudgetInputError
        An unknown source name.
    """
    from mbs_jitter.sources import source_set

    every = source_set(getattr(scenario, "sources", None))
    try:
        selected = every.select([n for n in select if n != "sadm"])
    except ValueError as exc:
        raise BudgetInputError(f"{exc} or 'sadm'") from None
    return CaseSources(sadm="sadm" in select, selected=selected, every=every)


def simulate_case_with_sources(scenario, sadm: SadmConfig, aocs: AocsConfig, budget: BudgetConfig, *, mu: int,
                               n_red: float, select: Sequence[str] | CaseSources, structure_dt_s: float | None = None,
                               progress=None, stop=None) -> SourcesCaseResult:
    """One case of the budget with the selected sources: the SADM case and every other source added.

    Parameters
    ----------
    scenario : the validated scenario (its spacecraft and ``[sources]``).
    sadm, aocs, budget : the tables of the case (``budget`` with the case's duration and settling).
    mu, n_red : the SADM case.
    select : the sources resolved (:func:`case_sources`), or their names: ``"sadm"`` for the drives
        and ``"wheels"`` for every wheel.
    structure_dt_s : overrides the budget table's structure step, s.
    progress, stop : passed to the SADM case.

    Returns
    -------
    SourcesCaseResult
        Histories, metrics (the budget's convention and the RPE under each convention) of the total;
        ``contributions``: each source alone (``sadm`` included), APE/RPE maxima and RMS per axis.
        Without ``"sadm"`` the drives are not simulated: the joints' and rates' records are zero.

    Raises
    ------
    BudgetInputError
        An unknown source name.
    """
    import time as _time

    from mbs_jitter import signals as sg
    from mbs_jitter.budget.closed_loop import case_metrics
    from mbs_jitter.scenario import build_spacecraft

    t0 = _time.perf_counter()
    sources = select if isinstance(select, CaseSources) else case_sources(scenario, select)
    chosen = sources.selected
    # the wheels spin whether or not their disturbance is selected: the momentum of every wheel
    sc, h, h_note = with_wheel_momentum(scenario, build_spacecraft(scenario), sources.every)
    step = float(budget.structure_dt_s if structure_dt_s is None else structure_dt_s)
    budget = budget.with_updates(structure_dt_s=step)
    assumptions: dict = {}
    if sources.sadm:
        case = simulate_case(sc, sadm, aocs, budget, mu=mu, n_red=n_red, progress=progress, stop=stop)
        t, att_sadm = np.asarray(case.t_s), np.asarray(case.att_rad)
        outputs, input_means = np.array(case.outputs), np.asarray(case.input_means)
        out_names, in_names, joints = case.output_names, case.input_names, case.joints
        assumptions.update(case.assumptions)
        complete = case.complete
    else:
        n = int(math.floor(budget.duration_s / step + 1e-9))
        t = step * np.arange(n + 1)
        att_sadm = np.zeros((n + 1, 3))
        joints = tuple(a.name for a in sc.joints)
        out_names = tuple(sg.ATTITUDE + sg.RATE) + tuple(x for j in joints for x in (sg.joint_angle(j),
                                                                                     sg.joint_rate(j)))
        in_names = ("T_wheel_x", "T_wheel_y", "T_wheel_z", "T_rotor_x", "T_rotor_y", "T_rotor_z") + tuple(
            sg.joint_torque(j) for j in joints)
        n_store = int(round(budget.store_dt_s / step))
        ns = n // n_store
        outputs, input_means = np.zeros((ns + 1, len(out_names))), np.zeros((ns, len(in_names)))
        assumptions["sadm"] = "not simulated (--sources without sadm): joint, rate and torque records are zero"
        complete = True
    settle = min(budget.settle_s, max(0.0, t[-1] - budget.window_s))
    contributions = {}
    if sources.sadm:
        contributions["sadm"] = _figures(t, att_sadm, budget, settle)
    total = att_sadm.copy()
    if len(chosen):
        resp = wrench_response(sc, sadm, aocs)
        for name, y in disturbance_responses(resp, chosen, step, t.size - 1).items():
            contributions[name] = _figures(t, y, budget, settle)
            total += y
        assumptions["sources"] = list(resp.assumptions) + list(chosen.assumptions()) + [
            "superposition: the sources' motion does not feed back on the SADM co-simulation or the PD's saturation"]
    assumptions["hub_angular_momentum_N_m_s"] = f"{np.round(h, 6).tolist()}: {h_note}"
    assumptions["disturbances"] = sources.disturbances()
    # the stored attitude columns follow the total (point values at the storage instants)
    n_store = int(round(budget.store_dt_s / step))
    rows = np.arange(outputs.shape[0]) * n_store
    for i in range(3):
        outputs[:, i] = total[rows, i]
    metrics, rpe_by = case_metrics(t, total, budget)
    return SourcesCaseResult(
        mu=int(mu), n_red=float(n_red), t_s=t, att_rad=total, t_store_s=budget.store_dt_s * np.arange(outputs.shape[0]),
        outputs=outputs, input_means=input_means, output_names=out_names, input_names=in_names, joints=joints,
        metrics=metrics, requirements={"ape_rad": budget.ape_requirement_rad, "rpe_rad": budget.rpe_requirement_rad},
        wall_s=_time.perf_counter() - t0, complete=complete, assumptions=assumptions, rpe_by_convention=rpe_by,
        contributions=contributions)


def source_selection(scenario, requested: Sequence[str] | None) -> tuple[str, ...] | None:
    """The sources a budget runs with: ``--sources`` checked against the scenario, or every source.

    Parameters
    ----------
    scenario : the validated scenario.
    requested : names given (``"sadm"``, ``"wheels"``, a source of ``[sources]``), or None.

    Returns
    -------
    tuple or None
        None when nothing is asked and the scenario has no source beside the SADM (the budget
        as before); else the names, ``("sadm", <every source>)`` when nothing is asked.

    Raises
    ------
    BudgetInputError
        An empty selection or an unknown name (the message names ``--sources`` and the known names).
    """
    from mbs_jitter.sources import source_set

    everything = source_set(getattr(scenario, "sources", None))
    if requested is None:
        return None if len(everything) == 0 else ("sadm",) + everything.names
    names = tuple(str(n).strip() for n in requested)
    known = ("sadm", "wheels") + everything.names
    bad = [n for n in names if n not in known]
    if not names or bad:
        raise BudgetInputError(f"--sources = {','.join(names)!r}: " + (f"no source named {', '.join(map(repr, bad))}; "
                               if bad else "empty; ") + f"known: {', '.join(known)}")
    return tuple(dict.fromkeys(names))
