"""The wheel disturbance model: lines C_i Omega^2 at h_i Omega (Masterson, Miller and Grogan 2002, Eq. 1),
speed profiles, the rocking mode's gyroscopic splitting, torque arms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mbs_jitter.config.limits import RPM_TO_RAD_S
from mbs_jitter.config.sources import SourcesConfig, SpeedProfileConfig
from mbs_jitter.sources import Rocking, SpeedProfile, radial_basis, source_set, whirl_frequencies_hz

RF = {"harmonics": [1.0, 2.0, 5.3], "coefficients": [1.0e-5, 1.0e-6, 4.0e-7], "unit": "kg m"}
RT = {"harmonics": [1.0, 2.9], "coefficients": [2.0e-6, 1.0e-7], "unit": "kg m^2"}
AF = {"harmonics": [1.0, 3.9], "coefficients": [3.0e-6, 5.0e-7], "unit": "kg m"}


def _set(rpm=600.0, axis=(0.3, -0.5, 0.8), position=(0.4, 0.2, -0.6), rocking=None, speed=None, extra=None):
    model = {"polar_inertia_kg_m2": 0.06, "radial_force": RF, "radial_torque": RT, "axial_force": AF}
    if rocking is not None:
        model["rocking"] = rocking
    model.update(extra or {})
    return source_set(SourcesConfig.model_validate({
        "wheel_models": {"m": model},
        "wheels": {"rw": {"model": "m", "position_m": list(position), "axis": list(axis),
                          "speed": speed or {"profile": "constant", "rpm": rpm}}}}))


def _series_lines(lines, name):
    idx = [i for i, lab in enumerate(lines.labels) if f" {name} " in lab]
    return lines.freq_hz[idx], lines.phasor[idx]


def test_lines_are_c_omega_squared_at_h_omega():
    # Masterson et al. (2002) Eq. 1: m(t) = sum C_i Omega^2 sin(h_i Omega t + phi_i); radial lines rotate,
    # so each radial direction r1, r2 carries amplitude C_i Omega^2 and the axis none
    rpm = 1800.0
    w = _set(rpm).wheels[0]
    om = rpm * 2 * math.pi / 60
    lines = w.lines(np.zeros(3))
    r1, r2 = radial_basis(w.axis)
    for name, spec, torque in (("radial_force", RF, False), ("radial_torque", RT, True), ("axial_force", AF, False)):
        f, p = _series_lines(lines, name)
        np.testing.assert_allclose(f, np.array(spec["harmonics"]) * om / (2 * math.pi), rtol=1e-14)
        vec = p[:, 3:] if torque else p[:, :3]
        amp = np.array(spec["coefficients"]) * om * om
        if name == "axial_force":
            np.testing.assert_allclose(np.abs(vec @ w.axis), amp, rtol=1e-12)
            np.testing.assert_allclose(np.abs(vec @ r1), 0.0, atol=1e-15 * amp.max())
        else:
            np.testing.assert_allclose(np.abs(vec @ r1), amp, rtol=1e-12)
            np.testing.assert_allclose(np.abs(vec @ r2), amp, rtol=1e-12)
            np.testing.assert_allclose(np.abs(vec @ w.axis), 0.0, atol=1e-15 * amp.max())
            # r2 lags r1 by a quarter turn: cos on r1, sin on r2 (rotation in the positive sense about the axis)
            np.testing.assert_allclose((vec @ r1) / (vec @ r2), 1j, rtol=1e-12)


def test_history_spectrum_has_the_lines():
    # independent of the phasors: FFT of the generated history on a record of whole periods
    rpm = 600.0  # 10 Hz: lines at 10 h Hz, integer Hz for h multiples of 0.1
    w = _set(rpm).wheels[0]
    om = rpm * RPM_TO_RAD_S
    fs, n = 1000.0, 2000
    t = np.arange(n) / fs
    y = w.wrench_history(t, np.zeros(3))
    r1, _ = radial_basis(w.axis)
    X = np.fft.rfft(y[:, :3] @ r1) * 2 / n
    f = np.fft.rfftfreq(n, 1 / fs)
    for h, c in zip(RF["harmonics"], RF["coefficients"]):
        k = int(np.argmin(np.abs(f - 10.0 * h)))
        assert abs(abs(X[k]) - c * om * om) <= 1e-9 * c * om * om
    Xa = np.fft.rfft(y[:, :3] @ w.axis) * 2 / n
    for h, c in zip(AF["harmonics"], AF["coefficients"]):
        k = int(np.argmin(np.abs(f - 10.0 * h)))
        assert abs(abs(Xa[k]) - c * om * om) <= 1e-9 * c * om * om


@pytest.mark.parametrize("rpm", [1500.0, -1500.0])
def test_line_spectrum_is_the_history(rpm):
    # the lines Im(P e^{i w t}) and the time history are the same signal, either spin sense, with the rocking mode
    w = _set(rpm, rocking={"frequency_hz": 60.0, "zeta": 0.03, "transverse_inertia_kg_m2": 0.04}).wheels[0]
    com = np.array([0.01, -0.02, 0.005])
    t = np.linspace(0.0, 0.37, 4001)
    ref = w.wrench_history(t, com)
    np.testing.assert_allclose(w.lines(com).history(t), ref, atol=1e-12 * np.abs(ref).max())


def test_force_gives_the_torque_of_its_arm():
    com = np.array([0.05, 0.0, 0.01])
    w = _set().wheels[0]
    lines = w.lines(com)
    f, p = _series_lines(lines, "radial_force")
    np.testing.assert_allclose(p[:, 3:], np.cross(w.position_m - com, p[:, :3]), atol=1e-18)


def test_n_per_rpm2_unit():
    # c [N/rpm^2] * rpm^2 = amplitude [N]
    rf = {"harmonics": [1.0], "coefficients": [1.0e-7], "unit": "N/rpm^2"}
    w = _set(3000.0, extra={"radial_force": rf}).wheels[0]
    f, p = _series_lines(w.lines(np.zeros(3)), "radial_force")
    r1, _ = radial_basis(w.axis)
    assert abs(p[0, :3] @ r1) == pytest.approx(1.0e-7 * 3000.0 ** 2, rel=1e-12)


def test_ramp_angle_and_envelope():
    # psi(t) = integral of Omega; a single rotating line has the constant-magnitude envelope C Omega(t)^2
    prof = SpeedProfile.from_config(SpeedProfileConfig(profile="zero_crossing", rpm_start=-300.0, rpm_end=600.0,
                                                       start_s=1.0, end_s=4.0))
    t = np.linspace(0.0, 6.0, 600001)
    om = prof.omega_rad_s(t)
    psi_num = np.concatenate([[0.0], np.cumsum(0.5 * (om[1:] + om[:-1]) * np.diff(t))])
    np.testing.assert_allclose(prof.angle_rad(t), psi_num, atol=1e-8)
    rf = {"harmonics": [1.0], "coefficients": [1.0e-5], "unit": "kg m"}
    ss = source_set(SourcesConfig.model_validate({
        "wheel_models": {"m": {"polar_inertia_kg_m2": 0.06, "radial_force": rf}},
        "wheels": {"rw": {"model": "m", "position_m": [0, 0, 0], "axis": [0, 0, 1],
                          "speed": {"profile": "zero_crossing", "rpm_start": -300.0, "rpm_end": 600.0,
                                    "start_s": 1.0, "end_s": 4.0}}}}))
    w = ss.wheels[0]
    tt = np.linspace(0.0, 6.0, 2001)
    y = w.wrench_history(tt, np.zeros(3))
    np.testing.assert_allclose(np.linalg.norm(y[:, :3], axis=1), 1.0e-5 * prof.omega_rad_s(tt) ** 2, rtol=1e-12,
                               atol=1e-18)
    with pytest.raises(Exception, match="no stationary line spectrum"):
        w.lines(np.zeros(3))


def test_rocking_whirl_splitting():
    # roots of I_t w^2 -+ I_p Omega w - k = 0: product k / I_t = w0^2, difference I_p Omega / I_t
    rock = Rocking(90.0, 0.02, 0.04)
    ip = 0.06
    om = np.array([0.0, 100.0, 300.0])
    fw, bw = whirl_frequencies_hz(rock, ip, om)
    w0 = 2 * math.pi * 90.0
    np.testing.assert_allclose(fw[0], 90.0, rtol=1e-14)
    np.testing.assert_allclose(bw[0], 90.0, rtol=1e-14)
    np.testing.assert_allclose((2 * math.pi) ** 2 * fw * bw, w0 * w0, rtol=1e-12)
    np.testing.assert_allclose(2 * math.pi * (fw - bw), ip * om / 0.04, rtol=1e-12)
    # the transmissibility of a forward-whirling moment peaks at the forward whirl
    w = np.linspace(0.5 * w0, 3.0 * w0, 200001)
    g = np.abs(rock.transmissibility(w, 300.0, ip))
    assert w[np.argmax(g)] / (2 * math.pi) == pytest.approx(fw[2], rel=2e-3)


def test_speed_profile_table_errors():
    with pytest.raises(ValueError, match="opposite signs"):
        SpeedProfileConfig(profile="zero_crossing", rpm_start=100.0, rpm_end=600.0, start_s=0.0, end_s=1.0)
    with pytest.raises(ValueError, match="needs rpm"):
        SpeedProfileConfig(profile="constant")
    with pytest.raises(ValueError, match="end_s"):
        SpeedProfileConfig(profile="ramp", rpm_start=100.0, rpm_end=600.0, start_s=2.0, end_s=1.0)


def test_angular_momentum():
    ss = _set(1500.0, axis=(0.0, 0.0, 2.0))
    np.testing.assert_allclose(ss.angular_momentum_N_m_s(), [0.0, 0.0, 0.06 * 1500.0 * RPM_TO_RAD_S], rtol=1e-14)
