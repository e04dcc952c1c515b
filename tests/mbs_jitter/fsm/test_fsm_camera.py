"""Tests of the sampled camera: the exact discrete loop at the frame rate, its margins, poles and designs."""

from __future__ import annotations

import control
import numpy as np
import pytest

from mbs_jitter.fsm.design import (
    check_margins_time_domain,
    closed_loop_damping,
    jitter_step_response,
    line_rejection,
    loop_margins,
    synthesize_pi,
    synthesize_pi_per_delay,
)
from mbs_jitter.fsm.loop import CcdParameters, FsmLoop, PiGains, simulate_fsm_loop
from mbs_jitter.fsm.model import FsmParameterError, fsm_transfer_function, identified_parameters
from mbs_jitter.fsm.sampled import (
    discrete_closed_loop_poles,
    discrete_open_loop,
    discrete_plant_response,
    exposure_response,
    line_sensitivity,
)

MIRROR = identified_parameters()


def _loop(delay_s: float, frame_rate_hz: float, exposure_fraction: float = 1.0, gains=PiGains(1500.0, 1.5e5)):
    return FsmLoop(MIRROR, CcdParameters(delay_s, frame_rate_hz, "sampled", exposure_fraction), gains)


@pytest.fixture(scope="module")
def designs_100():
    # a fine-guidance sensor's rate, the paper's delays (section 4.3)
    return synthesize_pi_per_delay(MIRROR, (1e-3, 10e-3, 20e-3), frame_rate_hz=100.0)


@pytest.mark.parametrize("frame_rate_hz, delay_s, exposure_fraction",
                         [(10.0, 20e-3, 1.0), (100.0, 13e-3, 0.6), (1000.0, 20.7e-3, 1.0)])
def test_lifted_plant_is_the_sampled_data_sum_over_aliases(frame_rate_hz, delay_s, exposure_fraction):
    # Independent closed form (sampled-data frequency response, e.g. Franklin, Powell & Workman, Digital
    # Control, ch. 5): G(e^{jwT}) = (1/T) sum_n P(jw_n) Z(jw_n) e^{-jw_n tau} M(jw_n), w_n = w + n 2 pi / T,
    # with the hold Z = (1 - e^{-sT}) / s, the exposure M = (1 - e^{-s T_exp}) / (s T_exp) and
    # P = 2 * 1/2 * F_pz (Eq. 15). The terms fall as 1/n^5: 2e4 aliases are exact to 1e-12.
    loop = _loop(delay_s, frame_rate_hz, exposure_fraction)
    T = 1.0 / frame_rate_hz
    w = np.array([0.1, 0.37, 0.93]) * np.pi / T
    n = np.arange(-20000, 20001)
    wn = w[:, None] + 2 * np.pi / T * n[None, :]
    s = 1j * wn
    p = np.asarray(fsm_transfer_function(MIRROR)(s.ravel())).reshape(s.shape)
    terms = p * (1 - np.exp(-s * T)) / s * np.exp(-s * delay_s) * exposure_response(loop, wn)
    expected = terms.sum(axis=1) / T
    np.testing.assert_allclose(discrete_plant_response(loop, w), expected, rtol=1e-10)


# (1000 frames/s, 7 frames: about 20 s under load, the exact delay margin scans a long delay line)
@pytest.mark.parametrize("frame_rate_hz, frames", [(100.0, 0), (100.0, 2),
                                                   pytest.param(1000.0, 7, marks=pytest.mark.slow)])
def test_discrete_margins_agree_with_python_control(frame_rate_hz, frames):
    # Independent computation: with the exposure over the whole frame and a delay of whole frames, the plant is
    # (1 - z^-1)/T * c2d(P(s)/s, 'zoh') * z^-m (the average of the output is the difference of its integral);
    # python-control's margins of C(z) G(z) with C = kp + ki T / (z - 1). The pole of P(s)/s at z = 1 cancels
    # the zero of (1 - z^-1) (minreal, which also drops the mirror's poles at |z| < 1e-8). python-control
    # looks for phase crossovers strictly inside (0, pi/T); the Nyquist point z = -1, where L is real, is one
    # when L(-1) < 0 (the gain margin there is 1 / |L(-1)|).
    T = 1.0 / frame_rate_hz
    loop = _loop(frames * T, frame_rate_hz, gains=PiGains(1200.0, 9.0e4))
    p = 2.0 * 0.5 * fsm_transfer_function(MIRROR)
    zinv = control.tf([1.0], [1.0, 0.0], T)
    g = control.minreal((1 - zinv) * (1.0 / T) * control.c2d(p * control.tf([1.0], [1.0, 0.0]), T, "zoh"),
                        tol=1e-7, verbose=False)
    for _ in range(frames):
        g = g * zinv
    c = 1200.0 + 9.0e4 * T * control.tf([1.0], [1.0, -1.0], T)
    gms, pms, _, wpcs, wcs, _ = control.stability_margins(c * g, returnall=True)
    l_nyq = complex(control.evalfr(c * g, -1.0))
    # (python-control's numerical phase at w -> 0, on the integrator's pole z = 1, can read -180 deg: a
    # "crossover" at |L| ~ 1e14; the loop's phase there is -90 deg)
    candidates = [(20 * np.log10(x), w) for x, w in zip(gms, wpcs) if w > 1e-3 * np.pi / T]
    if l_nyq.real < 0:
        candidates.append((-20 * np.log10(abs(l_nyq)), np.pi / T))
    gm_db, wpc = min(candidates)
    i = int(np.argmin(pms))
    m = loop_margins(loop)
    assert m.pm_deg == pytest.approx(pms[i], abs=1e-4)
    assert m.crossover_rad_s == pytest.approx(wcs[i], rel=1e-6)
    assert m.gm_db == pytest.approx(gm_db, abs=1e-4)
    assert m.phase_crossover_rad_s == pytest.approx(wpc, rel=1e-6)
    wc = m.crossover_rad_s
    # the whole-frame delay is the exact phase -m w T at the crossover, the gain unchanged
    if frames:
        l0 = discrete_open_loop(loop.with_delay(0.0), np.array([wc]))[0]
        l1 = discrete_open_loop(loop, np.array([wc]))[0]
        assert abs(l1) == pytest.approx(abs(l0), rel=1e-12)
        assert np.angle(l1 / l0) == pytest.approx(np.angle(np.exp(-1j * frames * wc * T)), abs=1e-9)


@pytest.mark.parametrize("gain_factor", [0.5, 0.9, 1.1, 2.0])
def test_closed_loop_is_stable_iff_its_discrete_poles_are_inside_the_unit_circle(designs_100, gain_factor):
    # The design's gain scaled about its gain margin: the spectral radius of the closed-loop matrix says whether
    # the fine time-domain simulation (mirror at 0.1 ms, frames, exposure, delay line) decays; over 30 frames the
    # envelope of the response follows rho^30 (the slowest pole dominates; measured from frame 30 on, before a
    # decaying response reaches the rounding floor of jitter + 2 theta).
    d = designs_100[2]
    k = gain_factor * 10 ** (d.margins.gm_db / 20)
    loop = d.loop.with_gains(PiGains(k * d.gains.kp_V_per_rad, k * d.gains.ki_V_per_rad_s))
    rho = float(np.max(np.abs(discrete_closed_loop_poles(loop))))
    dt, frames = 1e-4, 400
    n_frame = int(round(loop.ccd.frame_period_s / dt))
    los = jitter_step_response(loop, dt, frames * n_frame)
    env = np.abs(los).reshape(frames, n_frame).max(axis=1)
    grows = env[-30:].max() > env[-60:-30].max()
    assert (rho > 1.0) == grows == (gain_factor > 1.0)
    ratio = env[60] / env[30]
    assert ratio ** (1 / 30) == pytest.approx(rho, rel=0.05)


def test_exposure_average_of_a_sinusoid_is_sinc_attenuated():
    # Frame k integrates over [kT - T_exp, kT]: the mean of sin(w t) is sinc(w T_exp / 2) sin(w (kT - T_exp / 2))
    # (closed form), sinc(x) = sin(x) / x = np.sinc(x / pi); with the loop never on, the measured frames arrive
    # tau later. Trapezoidal integration at dt = 1e-4 s: relative error (w dt)^2 / 12 = 1.75e-6.
    f, fr, frac, tau, dt = 7.3, 10.0, 0.5, 20e-3, 1e-4
    loop = _loop(tau, fr, frac)
    t = np.arange(0.0, 3.0 + dt / 2, dt)
    jit = 1e-6 * np.sin(2 * np.pi * f * t)
    res = simulate_fsm_loop(loop, t, jit, switch_on_s=t[-1])
    meas = res.measured_rad[:, 0]
    arrive = np.nonzero(np.isfinite(meas))[0]
    t_frame = t[arrive] - tau
    te = frac / fr
    ok = t_frame >= te - 1e-12  # frames with a whole exposure in the record
    expected = 1e-6 * np.sinc(f * te) * np.sin(2 * np.pi * f * (t_frame[ok] - te / 2))
    trap = (2 * np.pi * f * dt) ** 2 / 12
    np.testing.assert_allclose(meas[arrive][ok], expected, rtol=0, atol=1.05 * trap * 1e-6)
    # one frame every T, arriving tau after its frame instant (whole steps)
    np.testing.assert_allclose(np.diff(t[arrive]), 1.0 / fr, rtol=0, atol=1e-9)
    assert t[arrive][0] == pytest.approx(tau, abs=1e-12)
    # the frequency-domain exposure filter has the same magnitude
    assert abs(exposure_response(loop, np.array([2 * np.pi * f]))[0]) == pytest.approx(np.sinc(f * te), rel=1e-12)
    # before the switch-on (here: never) the mirror is at rest
    np.testing.assert_array_equal(res.voltage_V[:-1, 0], 0.0)


def test_command_is_held_between_frames_and_changes_at_arrival():
    # a jitter step: the voltage is constant between arrivals (zero-order hold at the frame rate) and first
    # changes at the first frame instant after the step plus the delay
    dt, fr, tau = 1e-4, 100.0, 13e-3
    loop = _loop(tau, fr)
    t = np.arange(0.0, 0.2, dt)
    jit = np.where(t >= 0.0421, 1e-6, 0.0)
    res = simulate_fsm_loop(loop, t, jit, switch_on_s=0.0)
    v = res.voltage_V[:, 0]
    changes = np.nonzero(np.diff(v) != 0.0)[0] + 1
    arrivals = np.nonzero(np.isfinite(res.measured_rad[:, 0]))[0]
    assert set(changes) <= set(arrivals)
    # the frame at 0.05 s sees part of the step (exposure [0.04, 0.05]); it arrives at 0.063 s
    assert t[changes[0]] == pytest.approx(0.05 + tau, abs=1e-9)


@pytest.mark.parametrize("f_hz", [7.0, 63.0])
def test_line_sensitivity_is_the_simulated_response_at_the_line(designs_100, f_hz):
    # The corrected line of sight's component at the jitter frequency (least-squares sine/cosine fit over whole
    # periods after the transient) is line_sensitivity(w) times the jitter, below and above the Nyquist frequency
    # (50 Hz at 100 frames/s); the fit is blind to the aliases the loop adds at other frequencies.
    d = designs_100[0]
    dt = 1e-4
    t = np.arange(0.0, 6.0, dt)
    w = 2 * np.pi * f_hz
    res = simulate_fsm_loop(d.loop, t, 1e-6 * np.sin(w * t), switch_on_s=0.0)
    sel = t >= 2.0
    basis = np.column_stack([np.sin(w * t[sel]), np.cos(w * t[sel])])
    (a, b), *_ = np.linalg.lstsq(basis, res.los_rad[sel, 0], rcond=None)
    simulated = (a + 1j * b) / 1e-6  # sin component -> real part, cos -> imaginary (e^{jwt} convention)
    expected = line_sensitivity(d.loop, np.array([w]))[0]
    assert abs(simulated - expected) < 2e-3 * max(1.0, abs(expected))
    row = line_rejection(d, [f_hz])[0]
    assert row["residual_ratio"] == pytest.approx(abs(expected), rel=1e-12)
    assert row["above_nyquist"] == (f_hz > 50.0)


def test_sampled_designs_meet_the_requirements_below_the_nyquist_frequency(designs_100):
    # paper section 4.3: PM >= 45 deg, GM >= 6 dB, damping about 0.7; a sampled loop crosses over below
    # the Nyquist frequency (50 Hz at 100 frames/s); a longer delay leaves less bandwidth
    for d in designs_100:
        assert d.meets_requirements()
        assert d.margins.pm_deg >= 45.0 - 1e-6 and d.margins.gm_db >= 6.0 - 1e-6
        assert d.damping == pytest.approx(0.7, abs=5e-3)
        assert d.margins.crossover_rad_s / (2 * np.pi) < 50.0
        row = d.to_dict()
        assert row["camera_model"] == "sampled" and row["nyquist_hz"] == 50.0
        assert row["crossover_over_nyquist"] == pytest.approx(row["crossover_hz"] / 50.0, rel=1e-12)
    wc = [d.margins.crossover_rad_s for d in designs_100]
    assert wc[0] > wc[1] > wc[2]


def test_sampled_design_is_the_highest_gain_meeting_them(designs_100):
    d = designs_100[1]
    loop = d.loop.with_gains(PiGains(1.05 * d.gains.kp_V_per_rad, 1.05 * d.gains.ki_V_per_rad_s))
    m = loop_margins(loop)
    assert closed_loop_damping(loop, m.crossover_rad_s) < 0.7 or m.pm_deg < 45.0 or m.gm_db < 6.0


@pytest.mark.parametrize("i", [0, 2])
def test_sampled_margins_checked_by_fine_time_domain_simulation(designs_100, i):
    chk = check_margins_time_domain(designs_100[i], dt_s=1e-4, factor=0.05)
    assert chk.growth_gain_below < 1.0 < chk.growth_gain_above
    assert chk.growth_delay_below < 1.0 < chk.growth_delay_above


def test_the_papers_camera_cannot_support_the_lowpass_crossover():
    # 10 frames/s: the Nyquist frequency is 5 Hz; the sampled design crosses over below it, the paper-lowpass
    # reading at 53.9 Hz (README, former designs)
    sampled = synthesize_pi(MIRROR, CcdParameters(1e-3, 10.0))
    lowpass = synthesize_pi(MIRROR, CcdParameters(1e-3, 10.0, "paper-lowpass"))
    assert sampled.margins.crossover_rad_s / (2 * np.pi) < 5.0
    assert lowpass.margins.crossover_rad_s / (2 * np.pi) == pytest.approx(53.9, abs=0.05)
    assert sampled.meets_requirements()


def test_bad_camera_parameters_are_refused():
    with pytest.raises(FsmParameterError, match="frame_rate_hz"):
        CcdParameters(1e-3, 0.0)
    with pytest.raises(FsmParameterError, match=r"frame_rate_hz must be in \(0, 1000\]"):
        CcdParameters(1e-3, 2000.0)
    with pytest.raises(FsmParameterError, match="exposure_fraction"):
        CcdParameters(1e-3, 100.0, exposure_fraction=1.5)
    with pytest.raises(FsmParameterError, match="model must be one of sampled, paper-lowpass"):
        CcdParameters(1e-3, 100.0, "ideal")
    t = np.arange(0.0, 1.0, 3e-4)
    with pytest.raises(FsmParameterError, match="frame period"):
        simulate_fsm_loop(_loop(0.0, 1000.0), t, np.zeros_like(t), switch_on_s=0.0)


@pytest.mark.parametrize("frame_rate_hz, delay_s, exposure_fraction",
                         [(100.0, 13e-3, 0.6), pytest.param(1000.0, 2.5e-3, 1.0, marks=pytest.mark.slow)])
def test_margins_with_a_fraction_of_a_frame_agree_with_python_control_on_the_state_space(
        frame_rate_hz, delay_s, exposure_fraction):
    # The lifted plant as a python-control discrete state space (delay line as states) with the PI as a
    # discrete transfer function: python-control's frequency response and margins of C G agree with the
    # unit-circle evaluation (delay of whole frames and a fraction, partial exposure).
    from mbs_jitter.fsm.sampled import discrete_controller_tf, discrete_plant_ss

    loop = _loop(delay_s, frame_rate_hz, exposure_fraction, gains=PiGains(1200.0, 9.0e4))
    g = discrete_plant_ss(loop)
    assert g.dt == pytest.approx(1.0 / frame_rate_hz) and g.input_labels == ["u"] and g.output_labels == ["y_meas"]
    w = np.array([0.05, 0.3, 0.8]) * np.pi * frame_rate_hz
    resp = np.asarray(g(np.exp(1j * w / frame_rate_hz))).ravel()
    np.testing.assert_allclose(resp, discrete_plant_response(loop, w), rtol=1e-9)
    ell = discrete_controller_tf(loop) * control.ss2tf(g)
    gms, pms, _, wpcs, wcs, _ = control.stability_margins(ell, returnall=True)
    m = loop_margins(loop)
    i = int(np.argmin(pms))
    assert m.pm_deg == pytest.approx(pms[i], abs=1e-3)
    assert m.crossover_rad_s == pytest.approx(wcs[i], rel=1e-5)
    T = 1.0 / frame_rate_hz
    cands = [(20 * np.log10(x), wp) for x, wp in zip(gms, wpcs) if wp > 1e-3 * np.pi / T]
    l_nyq = complex(control.evalfr(ell, -1.0))
    if l_nyq.real < 0:
        cands.append((-20 * np.log10(abs(l_nyq)), np.pi / T))
    assert m.gm_db == pytest.approx(min(cands)[0], abs=1e-3)
