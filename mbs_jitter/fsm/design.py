"""PI synthesis of the mirror loop per camera delay, with exact margins, for both camera models.

``"paper-lowpass"`` (continuous): margins are computed on ``L(j omega)`` with the exact delay
``e^{-j omega tau}``, up to 20 times the mirror resonance; the closed-loop poles are the roots
of ``1 + L(s) = 0`` with the exact delay, found by Newton's method from the roots of a Pade(8)
model.

``"sampled"`` (discrete at the frame rate, :mod:`mbs_jitter.fsm.sampled`): margins on the unit
circle, ``L(e^{j omega T})`` for ``0 < omega <= pi / T`` (the whole-frame delay ``z^{-m}`` as
the exact phase ``-m omega T``, the fraction of a frame and the exposure inside the lifted
plant), the Nyquist point ``z = -1`` included as a phase crossover when ``L(-1) < 0``; the
closed-loop poles are the eigenvalues of the closed loop's state matrix, their damping that of
``s = ln(z) / T`` (principal branch).

Both: gain crossovers are refined by root finding on ``|L| = 1``, phase crossovers on
``arg L = -180 deg (mod 360)``; the gain margin is the smallest over every phase crossover.
The closed-loop damping is that of the least-damped closed-loop pole with natural frequency
below five times the gain crossover.

Synthesis: with the PI zero ``omega_z = ki / kp`` on a logarithmic grid, the largest
``kp`` meeting every requirement (phase margin, gain margin, damping) is found by
bisection; the design of highest closed-loop bandwidth (-3 dB of ``L / (1 + L)``)
is kept and its zero refined by a bounded scalar search.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq, minimize_scalar

from mbs_io import read_only
from mbs_jitter._kernels.fsm import fsm_loop_kernel, sampled_loop_kernel
from mbs_jitter.fsm.loop import (DEFAULT_CAMERA_MODEL, DEFAULT_FRAME_RATE_HZ, CcdParameters, FsmLoop, PiGains,
                                 mirror_matrices, open_loop_response, plant_matrices, rational_part, zoh_discretise)
from mbs_jitter.fsm.model import FsmParameterError, FsmParameters
from mbs_jitter.fsm.sampled import (discrete_closed_loop_poles, discrete_controller, discrete_open_loop,
                                    discrete_plant_response, discrete_rational_part, lifted_plant, line_sensitivity)

__all__ = [
    "DesignRequirements",
    "LoopMargins",
    "PiDesign",
    "OpenLoopFrequencyResponse",
    "TimeDomainMarginCheck",
    "frequency_grid",
    "frequency_response",
    "line_rejection",
    "loop_margins",
    "closed_loop_poles",
    "closed_loop_damping",
    "closed_loop_bandwidth",
    "synthesize_pi",
    "synthesize_pi_per_delay",
    "open_loop_frequency_response",
    "check_margins_time_domain",
    "jitter_step_response",
]

_PADE_ORDER = 8


@dataclass(frozen=True)
class DesignRequirements:
    """What a PI design must meet (paper, section 4.3; reference-case.md).

    Attributes
    ----------
    pm_min_deg : float
        least phase margin, deg, in (0, 90).
    gm_min_db : float
        least gain margin, dB, in (0, 40).
    damping_min : float
        least closed-loop damping ratio, in (0, 1).
    """

    pm_min_deg: float = 45.0
    gm_min_db: float = 6.0
    damping_min: float = 0.7

    def __post_init__(self) -> None:
        if not (0.0 < self.pm_min_deg < 90.0):
            raise FsmParameterError(f"pm_min_deg must lie in (0, 90) deg, got {self.pm_min_deg!r}")
        if not (0.0 < self.gm_min_db < 40.0):
            raise FsmParameterError(f"gm_min_db must lie in (0, 40) dB, got {self.gm_min_db!r}")
        if not (0.0 < self.damping_min < 1.0):
            raise FsmParameterError(f"damping_min must lie in (0, 1), got {self.damping_min!r}")


@dataclass(frozen=True)
class LoopMargins:
    """Stability margins of a loop with the exact delay.

    Attributes
    ----------
    pm_deg : float
        phase margin (smallest over gain crossovers), deg.
    gm_db : float
        gain margin (smallest over phase crossovers), dB.
    crossover_rad_s : float
        gain crossover of the smallest phase margin, rad/s.
    phase_crossover_rad_s : float
        phase crossover of the smallest gain margin, rad/s.
    delay_margin_s : float
        extra delay the loop tolerates, s: pm / crossover (paper-lowpass); for the
        sampled camera the exact one, the smallest extra processing delay that puts a discrete
        closed-loop pole on the unit circle (the extra delay also turns the aliases' phases).
    """

    pm_deg: float
    gm_db: float
    crossover_rad_s: float
    phase_crossover_rad_s: float
    delay_margin_s: float


def _linear_delay_s(loop: FsmLoop) -> float:
    """The delay whose phase is taken out of the rational part, s: tau (continuous) or m T (sampled)."""
    if loop.ccd.sampled:
        return lifted_plant(loop).delay_frames * loop.ccd.frame_period_s
    return loop.ccd.delay_s


def _nyquist_rad_s(loop: FsmLoop) -> float:
    return np.pi / loop.ccd.frame_period_s


def frequency_grid(loop: FsmLoop, n_log: int = 3000) -> np.ndarray:
    """Frequencies for the exact analysis, rad/s: a log grid to 20 w_pz (continuous) or to the
    Nyquist frequency (sampled), dense enough in linear steps that the delay turns the phase by
    under 0.2 rad a step.

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    n_log : int, optional
        points of the log grid.

    Returns
    -------
    ndarray
        the frequencies, rad/s, increasing.
    """
    if loop.ccd.sampled:
        w_max = _nyquist_rad_s(loop) * (1.0 - 1e-9)
        grid = np.logspace(np.log10(w_max) - 5.0, np.log10(w_max), n_log)
    else:
        w_max = 20.0 * loop.mirror.omega_pz_rad_s
        grid = np.logspace(-3, np.log10(w_max), n_log)
    delay = _linear_delay_s(loop)
    if delay > 0:
        step = 0.2 / delay
        grid = np.union1d(grid, np.arange(step, w_max, step))
    return grid


def _rat(loop: FsmLoop, omega) -> np.ndarray:
    """The open loop without its linear-phase delay at real frequencies ``omega`` (rad/s)."""
    w = np.asarray(omega, dtype=float)
    if loop.ccd.sampled:
        return discrete_rational_part(loop, w)
    return rational_part(loop, 1j * w)


def frequency_response(loop: FsmLoop, omega_rad_s) -> np.ndarray:
    """The open loop's frequency response at real ``omega_rad_s``: ``L(j w)`` (paper-lowpass) or
    ``L(e^{j w T})`` (sampled).

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    omega_rad_s : array_like
        the frequencies, rad/s.

    Returns
    -------
    ndarray
        complex, the shape of ``omega_rad_s``.
    """
    w = np.asarray(omega_rad_s, dtype=float)
    if loop.ccd.sampled:
        return discrete_open_loop(loop, w)
    return open_loop_response(loop, 1j * w)


def _phase_unwrapped(loop: FsmLoop, omega: np.ndarray) -> np.ndarray:
    rat = _rat(loop, omega)
    return np.unwrap(np.angle(rat)) - omega * _linear_delay_s(loop)


def _nyquist_gain_margin_db(loop: FsmLoop) -> float:
    """Sampled loop: -20 log10 |L(-1)| when L(-1) is negative real (a phase crossover at pi / T); else inf."""
    if not loop.ccd.sampled:
        return float("inf")
    ln = complex(frequency_response(loop, np.array([_nyquist_rad_s(loop)]))[0])
    if ln.real < 0 and abs(ln.imag) <= 1e-9 * abs(ln):
        return float(-20.0 * np.log10(abs(ln)))
    return float("inf")


def loop_margins(loop: FsmLoop, omega: np.ndarray | None = None) -> LoopMargins:
    """Exact-delay phase and gain margins of ``loop`` (see the module docstring).

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    omega : ndarray or None, optional
        the frequency grid of the crossings' search, rad/s (default :func:`frequency_grid`).

    Returns
    -------
    LoopMargins
        the margins.
    """
    w = frequency_grid(loop) if omega is None else np.asarray(omega, dtype=float)
    delay = _linear_delay_s(loop)
    mag = np.abs(_rat(loop, w))
    ph = _phase_unwrapped(loop, w)
    ph_rat = ph + w * delay  # unwrapped phase of the rational part

    def phase_at(x: float) -> float:
        # exact phase of the rational part, on the branch of the unwrapped grid phase, minus the delay
        base = float(np.angle(_rat(loop, np.array([x]))[0]))
        approx = float(np.interp(x, w, ph_rat))
        return base + 2 * np.pi * np.round((approx - base) / (2 * np.pi)) - x * delay

    def logmag(x: float) -> float:
        return float(np.log(np.abs(_rat(loop, np.array([x]))[0])))

    lm = np.log(mag)
    # no gain crossover: |L| < 1 everywhere (infinite phase margin) or > 1 everywhere (none)
    pm, wc = (np.inf if lm[-1] < 0 else -np.inf), np.nan
    for i in np.nonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))[0]:
        x = brentq(logmag, w[i], w[i + 1], xtol=1e-12 * w[i])
        p = np.degrees(phase_at(x)) + 180.0
        p = (p + 180.0) % 360.0 - 180.0
        if p < pm:
            pm, wc = p, x
    gm, wpc = np.inf, np.nan
    k = np.floor((ph + np.pi) / (2 * np.pi))
    for i in np.nonzero(k[:-1] != k[1:])[0]:
        target = -np.pi + 2 * np.pi * max(k[i], k[i + 1])
        x = brentq(lambda z: phase_at(z) - target, w[i], w[i + 1], xtol=1e-12 * w[i])
        g = -20.0 * logmag(x) / np.log(10.0)
        if g < gm:
            gm, wpc = g, x
    g_nyq = _nyquist_gain_margin_db(loop)
    if g_nyq < gm:
        gm, wpc = g_nyq, _nyquist_rad_s(loop)
    dm = np.radians(pm) / wc if np.isfinite(pm) and pm > 0 else 0.0
    if loop.ccd.sampled and dm > 0:
        dm = _sampled_delay_margin_s(loop, dm)
    return LoopMargins(pm_deg=float(pm), gm_db=float(gm), crossover_rad_s=float(wc), phase_crossover_rad_s=float(wpc), delay_margin_s=float(dm))


def _spectral_radius(loop: FsmLoop) -> float:
    return float(np.max(np.abs(discrete_closed_loop_poles(loop))))


def _sampled_delay_margin_s(loop: FsmLoop, estimate_s: float) -> float:
    """Smallest extra delay making the sampled loop unstable (scan in steps of a tenth of a frame or
    of ``estimate_s`` / 4, the larger, up to three times ``estimate_s`` (pm / crossover) plus two
    frames, then bisection to 1e-6 of a frame)."""
    T = loop.ccd.frame_period_s
    tau = loop.ccd.delay_s
    if _spectral_radius(loop) >= 1.0:
        return 0.0
    step = max(0.1 * T, estimate_s / 4.0)
    lo, hi = 0.0, None
    for k in range(1, int(np.ceil((3.0 * estimate_s + 2.0 * T) / step)) + 1):
        if _spectral_radius(loop.with_delay(tau + k * step)) >= 1.0:
            hi = k * step
            break
        lo = k * step
    if hi is None:
        return float(estimate_s)  # no instability found in the scan: keep pm / crossover
    while hi - lo > 1e-6 * T:
        mid = 0.5 * (lo + hi)
        if _spectral_radius(loop.with_delay(tau + mid)) >= 1.0:
            hi = mid
        else:
            lo = mid
    return float(0.5 * (lo + hi))


def _char_poly(loop: FsmLoop, scale: float) -> np.ndarray:
    """Characteristic polynomial of the Pade model in sigma = s / scale (highest power first)."""
    m = loop.mirror
    w = m.omega_pz_rad_s
    k = loop.command_gain * loop.optical_gain * m.g_pz_rad_per_V * w * w
    den = np.polymul(np.polymul([m.tau_amp_s, 1.0], [1.0, 2 * m.zeta_pz * w, w * w]), [loop.ccd.time_constant_s, 1.0])
    den = np.polymul(den, [1.0, 0.0])
    num = k * np.array([loop.gains.kp_V_per_rad, loop.gains.ki_V_per_rad_s])
    if loop.ccd.delay_s > 0:
        pn, pd = control.pade(loop.ccd.delay_s, _PADE_ORDER)
        den = np.polymul(den, pd)
        num = np.polymul(num, pn)
    poly = np.polyadd(den, num)
    deg = poly.size - 1
    scaled = poly * scale ** np.arange(deg, -1, -1)
    return scaled / np.max(np.abs(scaled))


def closed_loop_poles(loop: FsmLoop, max_natural_rad_s: float) -> np.ndarray:
    """Closed-loop poles (roots of ``1 + L(s)`` with the exact delay) of natural frequency
    below ``max_natural_rad_s``, rad/s. For the sampled loop: ``s = ln(z) / T`` (principal branch)
    of the discrete poles ``z`` (:func:`mbs_jitter.fsm.sampled.discrete_closed_loop_poles`), poles
    at ``z = 0`` left out.

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    max_natural_rad_s : float
        the largest natural frequency kept, rad/s.

    Returns
    -------
    ndarray
        the poles, complex, rad/s.
    """
    if loop.ccd.sampled:
        z = discrete_closed_loop_poles(loop)
        z = z[np.abs(z) > 0.0]
        s_eq = np.log(z.astype(complex)) / loop.ccd.frame_period_s
        return s_eq[np.abs(s_eq) <= max_natural_rad_s]
    scale = max(max_natural_rad_s, 1.0)
    roots = np.roots(_char_poly(loop, scale)) * scale
    roots = roots[np.abs(roots) <= 2.0 * max_natural_rad_s]
    out = []
    for r in roots:
        s = complex(r)
        for _ in range(50):
            f = 1.0 + open_loop_response(loop, s)
            h = 1e-7 * max(abs(s), 1.0)
            df = (open_loop_response(loop, s + h) - open_loop_response(loop, s - h)) / (2 * h)
            if df == 0:
                break
            step = f / df
            s -= step
            if abs(step) < 1e-12 * max(abs(s), 1.0):
                break
        if abs(1.0 + open_loop_response(loop, s)) < 1e-6 and abs(s) <= max_natural_rad_s:
            if not any(abs(s - q) < 1e-6 * max(abs(s), 1.0) for q in out):
                out.append(s)
    return np.array(out, dtype=complex)


def closed_loop_damping(loop: FsmLoop, crossover_rad_s: float) -> float:
    """Smallest damping ratio of the closed-loop poles with natural frequency below five
    times the crossover (1 for real poles; negative for an unstable pole).

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    crossover_rad_s : float
        the gain crossover, rad/s.

    Returns
    -------
    float
        the damping ratio.
    """
    poles = closed_loop_poles(loop, 5.0 * crossover_rad_s)
    if poles.size == 0:
        return 1.0
    return float(np.min(-poles.real / np.abs(poles)))


def closed_loop_bandwidth(loop: FsmLoop, omega: np.ndarray, response: np.ndarray | None = None) -> float:
    """-3 dB bandwidth of the complementary sensitivity ``L / (1 + L)``, rad/s (first crossing);
    ``response``: ``L`` at ``omega`` when already computed.

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    omega : ndarray
        the frequencies searched, rad/s.
    response : ndarray or None, optional
        ``L`` at ``omega`` when already computed.

    Returns
    -------
    float
        the bandwidth, rad/s.
    """
    lw = frequency_response(loop, omega) if response is None else response
    t = np.abs(lw / (1.0 + lw))
    below = np.nonzero(t < 1.0 / np.sqrt(2.0))[0]
    if below.size == 0:
        return float(omega[-1])
    i = below[0]
    if i == 0:
        return float(omega[0])
    # log-linear interpolation of the crossing
    a, b = t[i - 1], t[i]
    frac = (a - 1.0 / np.sqrt(2.0)) / (a - b)
    return float(np.exp(np.log(omega[i - 1]) + frac * (np.log(omega[i]) - np.log(omega[i - 1]))))


@dataclass(frozen=True)
class PiDesign:
    """A PI design of one mirror axis for one camera delay.

    Attributes
    ----------
    loop : FsmLoop
        the loop with the designed gains.
    margins : LoopMargins
        exact-delay margins.
    damping : float
        smallest closed-loop damping ratio (see :func:`closed_loop_damping`).
    bandwidth_rad_s : float
        closed-loop -3 dB bandwidth, rad/s.
    requirements : DesignRequirements
        what the design had to meet.
    """

    loop: FsmLoop
    margins: LoopMargins
    damping: float
    bandwidth_rad_s: float
    requirements: DesignRequirements

    @property
    def delay_s(self) -> float:
        """Camera delay, s."""
        return self.loop.ccd.delay_s

    @property
    def gains(self) -> PiGains:
        """Designed gains."""
        return self.loop.gains

    def meets_requirements(self) -> bool:
        """True when every requirement is met (to 1e-6 relative).

        Returns
        -------
        bool
            whether the margins and the damping meet :attr:`requirements`.
        """
        r = self.requirements
        return (
            self.margins.pm_deg >= r.pm_min_deg * (1 - 1e-6)
            and self.margins.gm_db >= r.gm_min_db * (1 - 1e-6)
            and self.damping >= r.damping_min * (1 - 1e-6)
        )

    def camera_limits(self) -> dict:
        """What the camera allows (JSON-ready): model, frame rate, exposure; for the sampled camera
        the Nyquist frequency and the crossover as a fraction of it.

        Returns
        -------
        dict
            the camera's values (:meth:`CcdParameters.to_dict`, its delay aside) and, sampled,
            ``crossover_over_nyquist``.
        """
        ccd = self.loop.ccd
        out = {k: v for k, v in ccd.to_dict().items() if k != "ccd_delay_s"}
        if ccd.sampled:
            out["crossover_over_nyquist"] = self.margins.crossover_rad_s / (2 * np.pi) / ccd.nyquist_hz
        return out

    def to_dict(self) -> dict:
        """The design summary printed by the command line (JSON-ready).

        Returns
        -------
        dict
            delay, camera, gains, margins, bandwidth, damping, requirements and ``met``.
        """
        return {
            "delay_ms": 1e3 * self.delay_s,
            **self.camera_limits(),
            "margins_domain": ("discrete, unit circle at the frame rate" if self.loop.ccd.sampled
                               else "continuous, exact delay"),
            "kp": self.gains.kp_V_per_rad,
            "ki": self.gains.ki_V_per_rad_s,
            "kp_units": "V/rad",
            "ki_units": "V/(rad s)",
            "pm_deg": self.margins.pm_deg,
            "gm_db": self.margins.gm_db,
            "crossover_hz": self.margins.crossover_rad_s / (2 * np.pi),
            "phase_crossover_hz": self.margins.phase_crossover_rad_s / (2 * np.pi),
            "bandwidth_hz": self.bandwidth_rad_s / (2 * np.pi),
            "damping": self.damping,
            "delay_margin_ms": 1e3 * self.margins.delay_margin_s,
            "requirements": {
                "pm_min_deg": self.requirements.pm_min_deg,
                "gm_min_db": self.requirements.gm_min_db,
                "damping_min": self.requirements.damping_min,
            },
            "met": self.meets_requirements(),
        }


def _grid_margins(mag1: np.ndarray, ph: np.ndarray, w: np.ndarray, kp: float,
                  gm_nyquist_db: float = np.inf) -> tuple[float, float, float]:
    """Fast grid margins for gain ``kp`` times a unit-kp response (interpolated crossings);
    ``gm_nyquist_db``: the unit-kp gain margin at the Nyquist point of a sampled loop."""
    lm = np.log(kp * mag1)
    gm_nyq = gm_nyquist_db - 20.0 * np.log10(kp)
    idx = np.nonzero((lm[:-1] > 0) & (lm[1:] <= 0) | (lm[:-1] <= 0) & (lm[1:] > 0))[0]
    # no gain crossover: |L| < 1 everywhere (infinite phase margin) or > 1 everywhere (none)
    pm, wc = (np.inf if lm[-1] < 0 else -np.inf), np.nan
    for i in idx:
        f = lm[i] / (lm[i] - lm[i + 1])
        p = np.degrees(ph[i] + f * (ph[i + 1] - ph[i])) + 180.0
        p = (p + 180.0) % 360.0 - 180.0
        if p < pm:
            pm, wc = p, w[i] + f * (w[i + 1] - w[i])
    k = np.floor((ph + np.pi) / (2 * np.pi))
    jdx = np.nonzero(k[:-1] != k[1:])[0]
    gm = float(gm_nyq)
    if jdx.size:
        gm = min(gm, float(np.min(-20.0 * lm[jdx] / np.log(10.0))))
    return float(pm), float(gm), float(wc)


def _plant_rat(loop: FsmLoop, omega: np.ndarray) -> np.ndarray:
    """The open loop without controller and without its linear-phase delay, at real ``omega``."""
    if loop.ccd.sampled:
        return discrete_plant_response(loop, omega, with_delay=False)
    return rational_part(loop, 1j * omega, with_controller=False)


def _controller(loop: FsmLoop, omega: np.ndarray) -> np.ndarray:
    if loop.ccd.sampled:
        return discrete_controller(loop, omega)
    return loop.gains.kp_V_per_rad + loop.gains.ki_V_per_rad_s / (1j * omega)


def _best_kp(base: FsmLoop, omega_z: float, w: np.ndarray, req: DesignRequirements, g_loop: float,
             plant_w: np.ndarray) -> tuple[float, float]:
    """Largest kp meeting the requirements for the PI zero omega_z; returns (kp, bandwidth) or (nan, -inf).
    ``plant_w``: :func:`_plant_rat` of ``base`` on ``w``."""
    unit = base.with_gains(PiGains(1.0, omega_z))
    rat1 = plant_w * _controller(unit, w)
    mag1 = np.abs(rat1)
    ph = np.unwrap(np.angle(rat1)) - w * _linear_delay_s(unit)
    gm_nyq = _nyquist_gain_margin_db(unit)

    def feasible(kp: float) -> bool:
        pm, gm, wc = _grid_margins(mag1, ph, w, kp, gm_nyq)
        if not (pm >= req.pm_min_deg and gm >= req.gm_min_db):
            return False
        if not np.isfinite(wc):  # no crossover on the grid: look at the lowest frequencies
            wc = w[0]
        return closed_loop_damping(base.with_gains(PiGains(kp, kp * omega_z)), wc) >= req.damping_min

    lo, hi = np.log(1e-4 / g_loop), np.log(1e3 / g_loop)
    if not feasible(np.exp(lo)):
        return float("nan"), -np.inf
    if feasible(np.exp(hi)):
        lo = hi
    else:
        # 30 halvings of log(kp) (paper-lowpass, as before); the sampled loop stops at 1e-5 relative in kp
        for _ in range(30):
            if base.ccd.sampled and hi - lo < 1e-5:
                break
            mid = 0.5 * (lo + hi)
            if feasible(np.exp(mid)):
                lo = mid
            else:
                hi = mid
    kp = float(np.exp(lo))
    resp = kp * rat1 * np.exp(-1j * w * _linear_delay_s(unit))
    return kp, closed_loop_bandwidth(base.with_gains(PiGains(kp, kp * omega_z)), w, resp)


def synthesize_pi(
    mirror: FsmParameters,
    ccd: CcdParameters,
    *,
    requirements: DesignRequirements | None = None,
    omega_z_rad_s: Sequence[float] | None = None,
) -> PiDesign:
    """Highest-bandwidth PI design meeting the requirements for one camera delay.

    Parameters
    ----------
    mirror : FsmParameters
        mirror parameters (e.g. :func:`~mbs_jitter.fsm.model.identified_parameters`).
    ccd : CcdParameters
        the camera (model, frame rate, exposure, delay).
    requirements : DesignRequirements or None, optional
        phase margin, gain margin, damping (default 45 deg, 6 dB, 0.7).
    omega_z_rad_s : sequence of float or None, optional
        grid of PI zeros ki / kp to search, rad/s (default: 41 points, 0.1 to 1000, for
        ``"paper-lowpass"``; 25 points, 1e-4 to 1 times the Nyquist frequency pi / T, for ``"sampled"``);
        the best zero is refined between its neighbours.

    Returns
    -------
    PiDesign
        the design of the highest bandwidth.

    Raises
    ------
    FsmParameterError
        If no gain on the grid meets the requirements.
    """
    req = requirements or DesignRequirements()
    if omega_z_rad_s is not None:
        zeros = np.asarray(omega_z_rad_s, dtype=float)
    elif ccd.sampled:
        wn = np.pi * ccd.frame_rate_hz
        zeros = np.logspace(np.log10(wn) - 4.0, np.log10(wn), 25)
    else:
        zeros = np.logspace(-1, 3, 41)
    if zeros.ndim != 1 or zeros.size < 1 or np.any(zeros <= 0):
        raise FsmParameterError(f"omega_z_rad_s must be a non-empty list of positive zeros, got {omega_z_rad_s!r}")
    base = FsmLoop(mirror, ccd, PiGains(1.0, 1.0))
    w = frequency_grid(base, n_log=2000)
    g_loop = base.command_gain * base.optical_gain * mirror.g_pz_rad_per_V
    plant_w = _plant_rat(base, w)
    results = [_best_kp(base, z, w, req, g_loop, plant_w) for z in zeros]
    bws = np.array([r[1] for r in results])
    if not np.any(np.isfinite(bws)):
        raise FsmParameterError(
            f"no PI gain meets PM >= {req.pm_min_deg} deg, GM >= {req.gm_min_db} dB and damping >= "
            f"{req.damping_min} for the CCD delay {ccd.delay_s!r} s ({ccd.model} camera, {ccd.frame_rate_hz:g} "
            "frames/s) on the zero grid"
        )
    i = int(np.argmax(bws))
    best_z, (best_kp, best_bw) = zeros[i], results[i]
    if zeros.size > 2:
        lo, hi = np.log(zeros[max(i - 1, 0)]), np.log(zeros[min(i + 1, zeros.size - 1)])
        res = minimize_scalar(
            lambda lz: -_best_kp(base, float(np.exp(lz)), w, req, g_loop, plant_w)[1],
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-3, "maxiter": 25},
        )
        z = float(np.exp(res.x))
        kp, bw = _best_kp(base, z, w, req, g_loop, plant_w)
        if bw > best_bw:
            best_z, best_kp, best_bw = z, kp, bw
    loop = base.with_gains(PiGains(best_kp, best_kp * best_z))
    margins = loop_margins(loop)
    damping = closed_loop_damping(loop, margins.crossover_rad_s)
    return PiDesign(
        loop=loop,
        margins=margins,
        damping=damping,
        bandwidth_rad_s=closed_loop_bandwidth(loop, frequency_grid(loop)),
        requirements=req,
    )


def synthesize_pi_per_delay(
    mirror: FsmParameters,
    delays_s: Sequence[float],
    *,
    frame_rate_hz: float = DEFAULT_FRAME_RATE_HZ,
    camera_model: str = DEFAULT_CAMERA_MODEL,
    exposure_fraction: float = 1.0,
    requirements: DesignRequirements | None = None,
) -> tuple[PiDesign, ...]:
    """One :func:`synthesize_pi` design per camera delay (paper: 1, 10, 20 ms).

    Parameters
    ----------
    mirror : FsmParameters
        mirror parameters.
    delays_s : sequence of float
        CCD delays, s.
    frame_rate_hz : float, optional
        frames per second (paper: 10; for ``"paper-lowpass"`` the low-pass corner, Hz).
    camera_model : {"sampled", "paper-lowpass"}, optional
        ``"sampled"`` (default) or ``"paper-lowpass"``.
    exposure_fraction : float, optional
        exposure over frame period, in (0, 1] (sampled camera).
    requirements : DesignRequirements or None, optional
        default 45 deg, 6 dB, 0.7.

    Returns
    -------
    tuple of PiDesign
        one per delay, in the order of ``delays_s``.
    """
    return tuple(
        synthesize_pi(mirror, CcdParameters(d, frame_rate_hz, camera_model, exposure_fraction),
                      requirements=requirements)
        for d in delays_s
    )


@dataclass(frozen=True)
class OpenLoopFrequencyResponse:
    """Open-loop frequency response with the exact delay, for Bode and Nichols plots.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (nf,)
        frequencies, rad/s.
    magnitude_db : ndarray, shape (nf,)
        |L|, dB.
    phase_deg : ndarray, shape (nf,)
        unwrapped phase of L, deg.
    margins : LoopMargins
        the loop's margins.
    label : str
        legend label.
    """

    omega_rad_s: np.ndarray
    magnitude_db: np.ndarray
    phase_deg: np.ndarray
    margins: LoopMargins
    label: str


def open_loop_frequency_response(design: PiDesign, omega_rad_s: np.ndarray | None = None) -> OpenLoopFrequencyResponse:
    """Frequency response of a design's open loop, 2000 points (default: 0.1 rad/s to 2 w_pz for
    ``"paper-lowpass"``; 1e-4 to 1 times the Nyquist frequency for ``"sampled"``, the discrete
    response ``L(e^{j w T})``).

    Parameters
    ----------
    design : PiDesign
        the design.
    omega_rad_s : ndarray or None, optional
        the frequencies, rad/s.

    Returns
    -------
    OpenLoopFrequencyResponse
        the magnitude, the unwrapped phase and the margins, labelled by the delay.
    """
    loop = design.loop
    if omega_rad_s is not None:
        w = np.asarray(omega_rad_s, float)
    elif loop.ccd.sampled:
        wn = _nyquist_rad_s(loop) * (1.0 - 1e-9)
        w = np.logspace(np.log10(wn) - 4.0, np.log10(wn), 2000)
    else:
        w = np.logspace(-1, np.log10(2.0 * loop.mirror.omega_pz_rad_s), 2000)
    dense = np.union1d(w, frequency_grid(loop))
    ph = np.interp(w, dense, _phase_unwrapped(loop, dense))
    mag = 20.0 * np.log10(np.abs(_rat(loop, w)))
    return OpenLoopFrequencyResponse(
        omega_rad_s=read_only(w),
        magnitude_db=read_only(mag),
        phase_deg=read_only(np.degrees(ph)),
        margins=design.margins,
        label=f"CCD delay {1e3 * design.delay_s:g} ms"
              + (f", {loop.ccd.frame_rate_hz:g} frames/s" if loop.ccd.sampled else ", paper low-pass"),
    )


@dataclass(frozen=True)
class TimeDomainMarginCheck:
    """Fine time-domain check of the margins: the loop with the gain (or the delay) just
    below and just above its margin must decay and grow.

    Attributes
    ----------
    growth_gain_below, growth_gain_above : float
        envelope ratio late/early with the gain scaled
        by the gain margin times (1 - factor) and (1 + factor).
    growth_delay_below, growth_delay_above : float
        same with the delay increased by the delay
        margin times (1 - factor) and (1 + factor).
    factor : float
        relative distance to the margin.
    dt_s : float
        simulation step, s.
    """

    growth_gain_below: float
    growth_gain_above: float
    growth_delay_below: float
    growth_delay_above: float
    factor: float
    dt_s: float

    def consistent(self) -> bool:
        """True when every 'below' case decays and every 'above' case grows.

        Returns
        -------
        bool
            whether the time domain agrees with the margins.
        """
        return (
            self.growth_gain_below < 1.0
            and self.growth_gain_above > 1.0
            and self.growth_delay_below < 1.0
            and self.growth_delay_above > 1.0
        )


def _steps(what: str, value_s: float, dt: float) -> int:
    n = value_s / dt
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        raise FsmParameterError(f"time-domain check: the {what} {value_s!r} s is not a whole number of steps of {dt!r} s")
    return int(round(n))


def jitter_step_response(loop: FsmLoop, dt_s: float, n_steps: int) -> np.ndarray:
    """Line of sight of the loop after a 1 urad step of jitter at t = 0, on the fine step ``dt_s``
    (the simulation kernels of :func:`mbs_jitter.fsm.loop.simulate_fsm_loop`).

    Parameters
    ----------
    loop : FsmLoop
        the loop.
    dt_s : float
        the step, s.
    n_steps : int
        the steps simulated.

    Returns
    -------
    ndarray, shape (n_steps,)
        the line of sight, rad.
    """
    jitter = np.full(int(n_steps), 1e-6)
    d = int(round(loop.ccd.delay_s / dt_s))
    if loop.ccd.sampled:
        a, b, c_theta = mirror_matrices(loop)
        ad, bd = zoh_discretise(a, b[:, None], dt_s)
        los, _, _, _ = sampled_loop_kernel(
            ad, np.ascontiguousarray(bd[:, 0] / loop.command_gain), c_theta, jitter, loop.gains.kp_V_per_rad,
            loop.gains.ki_V_per_rad_s, dt_s, _steps("frame period", loop.ccd.frame_period_s, dt_s),
            _steps("exposure", loop.ccd.exposure_s, dt_s), d, 0, loop.optical_gain, loop.command_gain)
        return los
    a, b, c_theta, c_ccd, _ = plant_matrices(loop)
    ad, bd = zoh_discretise(a, b, dt_s)
    los, _, _ = fsm_loop_kernel(
        ad, np.ascontiguousarray(bd[:, 0]), np.ascontiguousarray(bd[:, 1]), c_theta, c_ccd, jitter,
        loop.gains.kp_V_per_rad, loop.gains.ki_V_per_rad_s, dt_s, d, 0, loop.optical_gain, loop.command_gain,
    )
    return los


def _growth(loop: FsmLoop, dt: float, omega_osc: float, n_periods: float) -> float:
    n = int(np.ceil(n_periods * 2 * np.pi / omega_osc / dt))
    los = jitter_step_response(loop, dt, n)
    q = n // 4
    early = np.max(np.abs(los[q : 2 * q]))
    late = np.max(np.abs(los[3 * q :]))
    return float(late / early) if early > 0 else float("inf")


def check_margins_time_domain(
    design: PiDesign, *, dt_s: float = 1e-4, factor: float = 0.1, n_periods: float = 40.0
) -> TimeDomainMarginCheck:
    """Check the exact-delay margins of a design by fine time-domain simulation.

    The loop (delay line of whole steps of ``dt_s``) responds to a step of jitter; the
    envelope ratio of the last quarter to the second quarter of the run says whether it
    decays (< 1) or grows (> 1). Runs last ``n_periods`` periods of the oscillation
    expected at the margin (phase crossover for the gain, gain crossover for the delay).

    Parameters
    ----------
    design : PiDesign
        the design.
    dt_s : float, optional
        the simulation step, s.
    factor : float, optional
        relative distance to the margin, in (0, 1).
    n_periods : float, optional
        length of each run, in periods of the oscillation at the margin.

    Returns
    -------
    TimeDomainMarginCheck
        the four envelope ratios.
    """
    if not (0.0 < factor < 1.0):
        raise FsmParameterError(f"factor must lie in (0, 1), got {factor!r}")
    loop, m = design.loop, design.margins
    g = 10.0 ** (m.gm_db / 20.0)

    def scaled(k: float) -> FsmLoop:
        return loop.with_gains(PiGains(loop.gains.kp_V_per_rad * k, loop.gains.ki_V_per_rad_s * k))

    def delayed(extra: float) -> FsmLoop:
        return loop.with_delay(dt_s * round((loop.ccd.delay_s + extra) / dt_s))

    return TimeDomainMarginCheck(
        growth_gain_below=_growth(scaled(g * (1 - factor)), dt_s, m.phase_crossover_rad_s, n_periods),
        growth_gain_above=_growth(scaled(g * (1 + factor)), dt_s, m.phase_crossover_rad_s, n_periods),
        growth_delay_below=_growth(delayed(m.delay_margin_s * (1 - factor)), dt_s, m.crossover_rad_s, n_periods),
        growth_delay_above=_growth(delayed(m.delay_margin_s * (1 + factor)), dt_s, m.crossover_rad_s, n_periods),
        factor=factor,
        dt_s=dt_s,
    )


def line_rejection(design: PiDesign, freqs_hz: Sequence[float]) -> list[dict]:
    """What the loop leaves of a jitter line at each frequency (JSON-ready rows).

    ``"paper-lowpass"``: the sensitivity ``|1 / (1 + L(j w))|``. ``"sampled"``: the sampled-data
    response at the same frequency (:func:`mbs_jitter.fsm.sampled.line_sensitivity`); the row
    also gives the frequency the frames see the line at (its alias below the Nyquist frequency),
    where the loop's correction also puts energy.

    Parameters
    ----------
    design : PiDesign
        the design.
    freqs_hz : sequence of float
        the lines' frequencies, Hz, finite and > 0.

    Returns
    -------
    list of dict
        ``{"frequency_hz", "residual_ratio", "residual_db", "rejected"}`` (``rejected``: the
        ratio is below 1) and, sampled, ``"alias_hz"`` and ``"above_nyquist"``.
    """
    f = np.asarray(freqs_hz, dtype=float).ravel()
    if f.size and (np.any(~np.isfinite(f)) or np.any(f <= 0)):
        raise FsmParameterError(f"line_rejection: frequencies must be finite and > 0 Hz, got {list(f)}")
    if f.size == 0:
        return []
    w = 2 * np.pi * f
    loop = design.loop
    if loop.ccd.sampled:
        ratio = np.abs(line_sensitivity(loop, w))
    else:
        ratio = np.abs(1.0 / (1.0 + open_loop_response(loop, 1j * w)))
    rows = []
    for fi, r in zip(f, ratio):
        row = {"frequency_hz": float(fi), "residual_ratio": float(r), "residual_db": float(20 * np.log10(r)),
               "rejected": bool(r < 1.0)}
        if loop.ccd.sampled:
            fs = loop.ccd.frame_rate_hz
            row["alias_hz"] = float(abs(fi - fs * np.round(fi / fs)))
            row["above_nyquist"] = bool(fi > loop.ccd.nyquist_hz)
        rows.append(row)
    return rows
