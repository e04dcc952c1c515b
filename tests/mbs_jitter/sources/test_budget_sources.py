"""Budgets over the sources: closed-form rigid responses, variances that add up, frequency vs time domain."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from mbs_jitter.budget.sources import (disturbance_responses, frequency_source_budget, rpe_peak_factor, speed_sweep,
                                       time_domain_check, wrench_response)
from mbs_jitter.config import AocsConfig, SadmConfig
from mbs_jitter.config.sources import SourcesConfig
from mbs_jitter.pointing import exact_weight
from mbs_jitter.scenario import build_spacecraft, load_scenario
from mbs_jitter.sources import source_set
from mbs_jitter.spacecraft import RigidHub, Spacecraft

EXAMPLE = Path(__file__).resolve().parents[3] / "examples" / "direct_entry.toml"
J = np.diag([4500.0, 4000.0, 3000.0])


def _rigid():
    return Spacecraft(RigidHub(2500.0, J, np.zeros(3)), (), name="rigid")


def _sources(extra: dict | None = None, rpm=(1200.0, 1370.0)) -> SourcesConfig:
    model = {"polar_inertia_kg_m2": 0.06,
             "radial_force": {"harmonics": [1.0, 2.0, 2.9], "coefficients": [1.0e-5, 8e-7, 5e-7], "unit": "kg m"},
             "radial_torque": {"harmonics": [1.0, 5.3], "coefficients": [2.0e-6, 5e-8], "unit": "kg m^2"},
             "axial_force": {"harmonics": [1.0, 3.9], "coefficients": [2.0e-6, 4e-7], "unit": "kg m"},
             "rocking": {"frequency_hz": 90.0, "zeta": 0.02, "transverse_inertia_kg_m2": 0.04}}
    wheels = {f"rw{i + 1}": {"model": "m", "position_m": [0.4 * (-1) ** i, 0.4, -0.6],
                             "axis": [0.57735 * (-1) ** i, 0.57735, 0.57735],
                             "speed": {"profile": "constant", "rpm": r}} for i, r in enumerate(rpm)}
    data = {"seed": 2, "wheel_models": {"m": model}, "wheels": wheels,
            "harmonic": {"cryo": {"kind": "force", "position_m": [0.0, 0.0, 1.2], "direction": [1.0, 0.0, 0.0],
                                  "fundamental_hz": 50.0, "harmonics": [1.0, 2.0], "amplitudes": [0.2, 0.05]}},
            "broadband": {"mech": {"kind": "torque", "direction": [0.0, 1.0, 0.0], "freq_hz": [5.0, 200.0],
                                   "psd": [1e-7, 1e-7]}}}
    data.update(extra or {})
    return SourcesConfig.model_validate(data)


@pytest.fixture(scope="module")
def flexible():
    sc = build_spacecraft(load_scenario(EXAMPLE))
    return wrench_response(sc, SadmConfig(), AocsConfig())


def test_rigid_response_closed_form():
    # J theta'' = T - kv (kp theta + theta'): att/T = 1 / (-J w^2 + i w kv + kv kp) per axis (Eq. 14's PD)
    aocs = AocsConfig()
    resp = wrench_response(_rigid(), SadmConfig(), aocs)
    f = np.array([0.003, 0.1, 2.0, 35.0])
    H = resp.at(f)
    w = 2 * np.pi * f
    kp = aocs.w_des_rad_s / (2 * aocs.zeta)
    for i in range(3):
        kv = 2 * aocs.zeta * aocs.w_des_rad_s * J[i, i]
        ref = 1.0 / (-J[i, i] * w * w + 1j * w * kv + kv * kp)
        np.testing.assert_allclose(H[:, i, 3 + i], ref, rtol=1e-9)
        np.testing.assert_allclose(np.abs(H[:, i, :3]), 0.0, atol=1e-12 * np.abs(ref).max())


def test_variances_add_up_to_the_total(flexible):
    cfg = _sources()
    # a second harmonic source on the first one's frequency: independent sources add in power there too
    cfg = _sources({"harmonic": {**{k: v.model_dump() for k, v in cfg.harmonic.items()},
                                 "cryo2": {"kind": "torque", "direction": [0.0, 0.0, 1.0], "fundamental_hz": 50.0,
                                           "harmonics": [1.0], "amplitudes": [0.01]}}})
    fb = frequency_source_budget(flexible, source_set(cfg), window_s=0.1)
    for metric in ("APE", "RPE"):
        tot = fb.total_variance_rad2(metric)
        for a in "xyz":
            s = sum(c.variance_rad2(metric)[a] for c in fb.contributions)
            assert s == pytest.approx(tot[a], rel=1e-12)
            assert tot[a] > 0.0
    # every contribution is its own lines' sum A^2/2 |F|^2: recompute one from the LOS phasors
    c = fb["rw1"]
    w = exact_weight("RPE", 2 * np.pi * c.line_freq_hz, 0.1, "disjoint")
    np.testing.assert_allclose([c.variance_rad2("RPE")[a] for a in "xyz"],
                               np.sum(0.5 * c.line_los_rad ** 2 * w[:, None], axis=0), rtol=1e-12)


def test_frequency_matches_time_domain(flexible):
    # stationary case: distinct speeds, no line of one source on another's; the time domain is the sources'
    # histories through the same loop (modal recursion), its RMS over disjoint windows after settling
    ss = source_set(_sources())
    fb = frequency_source_budget(flexible, ss, window_s=0.1)
    tc = time_domain_check(flexible, ss, fb, window_s=0.1, settle_s=5.0, record_s=40.0, dt_s=2e-4)
    for a in "xyz":
        assert tc.ratio_rpe[a] == pytest.approx(1.0, abs=0.05)
        assert tc.ratio_ape[a] == pytest.approx(1.0, abs=0.05)


def test_steady_start_equals_the_lines(flexible):
    # a line source started in its periodic steady state: the attitude is Im(sum a_k e^{i w_k t}) from t = 0
    ss = source_set(_sources()).select(["cryo"])
    n, dt = 5000, 2e-4
    y = disturbance_responses(flexible, ss, dt, n)["cryo"]
    lines = ss["cryo"].lines(flexible.com_m)
    a = flexible.los(lines)
    t = dt * np.arange(n + 1)
    ref = np.imag(np.exp(2j * np.pi * lines.freq_hz[None, :] * t[:, None]) @ a)
    # the held mid-step input differs from the continuous one by O((w dt)^2 / 24)
    np.testing.assert_allclose(y, ref, atol=2e-3 * np.abs(ref).max())


def test_rpe_peak_factor_against_brute_force():
    # max over window placements and instants of |sin(w t) - mean over the window| (the 'all' convention)
    win = 0.1
    for f in (0.7, 3.0, 9.0, 14.0, 47.0):
        w = 2 * np.pi * f
        tt = np.linspace(0.0, 1.0 / f, 721)
        offs = np.linspace(0.0, win, 721)  # window [t - u, t - u + win] containing t
        t, u = np.meshgrid(tt, offs)
        a, b = t - u, t - u + win
        mean = (np.cos(w * a) - np.cos(w * b)) / (w * win)
        brute = np.max(np.abs(np.sin(w * t) - mean))
        assert rpe_peak_factor(np.array([w]), win)[0] == pytest.approx(brute, rel=2e-4)


def test_speed_sweep_rigid_imbalance_plateau():
    # rigid hub, one wheel with a static imbalance U along z at height d: torque d U Omega^2 about x and y,
    # attitude d U / J at high speed (PD negligible): RMS RPE = d U / (J sqrt 2) sqrt(1 - sinc^2(x/2))
    U, d = 1.0e-5, 0.6
    cfg = SourcesConfig.model_validate({
        "wheel_models": {"m": {"polar_inertia_kg_m2": 0.06,
                               "radial_force": {"harmonics": [1.0], "coefficients": [U], "unit": "kg m"}}},
        "wheels": {"rw": {"model": "m", "position_m": [0.0, 0.0, d], "axis": [0.0, 0.0, 1.0],
                          "speed": {"profile": "constant", "rpm": 1000.0}}}})
    resp = wrench_response(_rigid(), SadmConfig(), AocsConfig())
    sp = np.array([1000.0, 2000.0, 4000.0])
    sw = speed_sweep(resp, source_set(cfg), sp, window_s=0.1, requirement_rad=1e-12)
    w = sp * 2 * np.pi / 60
    wgt = 1.0 - np.sinc(w * 0.1 / (2 * np.pi)) ** 2
    for i in range(2):
        ref = d * U / (J[i, i] * math.sqrt(2.0)) * np.sqrt(wgt)
        np.testing.assert_allclose(sw.rpe_rms_rad[:, i], ref, rtol=2e-3)
    np.testing.assert_allclose(sw.rpe_rms_rad[:, 2], 0.0, atol=1e-20)
    assert sw.speeds_to_avoid_rpm.tolist() == sp.tolist()  # every speed above a 1e-12 rad requirement


def test_non_stationary_refused(flexible):
    cfg = _sources()
    data = cfg.model_dump()
    data["wheels"]["rw1"]["speed"] = {"profile": "ramp", "rpm_start": 100.0, "rpm_end": 200.0, "start_s": 0.0,
                                      "end_s": 10.0}
    with pytest.raises(ValueError, match="rw1 change speed"):
        frequency_source_budget(flexible, source_set(SourcesConfig.model_validate(data)), window_s=0.1)


def test_speed_sweep_watch_and_avoid():
    # rigid hub, static imbalance only: the bound of the RPE maximum is d U / J p(x) per axis (one line)
    U, d = 1.0e-5, 0.6
    cfg = SourcesConfig.model_validate({
        "wheel_models": {"m": {"polar_inertia_kg_m2": 0.06,
                               "radial_force": {"harmonics": [1.0], "coefficients": [U], "unit": "kg m"}}},
        "wheels": {"rw": {"model": "m", "position_m": [0.0, 0.0, d], "axis": [0.0, 0.0, 1.0],
                          "speed": {"profile": "constant", "rpm": 1000.0}}}})
    resp = wrench_response(_rigid(), SadmConfig(), AocsConfig())
    sp = np.array([60.0, 150.0, 300.0, 1200.0])
    bound_y = d * U / J[1, 1] * rpe_peak_factor(sp * 2 * np.pi / 60, 0.1)
    req = 0.9 * bound_y.max()
    sw = speed_sweep(resp, source_set(cfg), sp, window_s=0.1, requirement_rad=req, crossings=False)
    np.testing.assert_allclose(sw.rpe_peak_bound_rad[:, 1], bound_y, rtol=2e-3)
    assert sw.speeds_to_avoid_rpm.tolist() == sp[bound_y > req].tolist()
    assert sw.speeds_to_watch_rpm.tolist() == sp[(bound_y > 0.5 * req) & (bound_y <= req)].tolist()


def test_ramp_settles_on_the_constant_speed_budget(flexible):
    # a wheel ramped from 300 to 1200 rpm over 5 s (from rest), then constant: once the ramp's transient has
    # decayed its RPE is the frequency-domain one of the wheel at 1200 rpm (phases kept through the ramp)
    cfg = _sources(rpm=(1200.0,))
    data = cfg.model_dump()
    data["harmonic"], data["broadband"] = {}, {}
    ramp = dict(data)
    ramp["wheels"] = {"rw1": {**data["wheels"]["rw1"], "speed": {"profile": "ramp", "rpm_start": 300.0,
                                                                 "rpm_end": 1200.0, "start_s": 0.0, "end_s": 5.0}}}
    ss_ramp = source_set(SourcesConfig.model_validate(ramp))
    ss_const = source_set(SourcesConfig.model_validate(data))
    fb = frequency_source_budget(flexible, ss_const, window_s=0.1)
    dt = 2e-4
    n = int(45.0 / dt)
    y = disturbance_responses(flexible, ss_ramp, dt, n)["rw1"]
    from mbs_jitter.pointing import pointing_metrics

    m = pointing_metrics(dt * np.arange(n + 1), y, window_s=0.1, settle_s=15.0, convention="disjoint")
    for a in "xyz":
        assert m.rpe.rms_rad()[a] == pytest.approx(fb.total.rpe.rms_exact()[a], rel=0.05)


@pytest.mark.parametrize("f_hz", [3.0, 9.0, 14.0, 47.0])
def test_rpe_peak_factor_is_the_all_convention_maximum(f_hz):
    # the project's time-domain 'all' convention (every window placement, every instant in it) on a sampled sinusoid
    from mbs_jitter.pointing import pointing_metrics

    dt = 1e-4
    t = dt * np.arange(int(6.0 / dt) + 1)
    e = 2e-9 * np.sin(2 * np.pi * f_hz * t + 0.3)
    m = pointing_metrics(t, np.column_stack([e, e, e]), window_s=0.1, settle_s=1.0, convention="all")
    ref = 2e-9 * rpe_peak_factor(np.array([2 * np.pi * f_hz]), 0.1)[0]
    assert m.rpe.max_rad()["x"] == pytest.approx(ref, rel=5e-3)


def test_broadband_frequency_matches_time_domain(flexible):
    # the PSD through |H g|^2 on the refined grid against a periodic record started in its steady state
    ss = source_set(_sources()).select(["mech"])
    fb = frequency_source_budget(flexible, ss, window_s=0.1)
    tc = time_domain_check(flexible, ss, fb, window_s=0.1, settle_s=0.0, record_s=20.0, dt_s=2e-4)
    assert tc.ratio_rpe["y"] == pytest.approx(1.0, abs=0.05)
    assert tc.ratio_ape["y"] == pytest.approx(1.0, abs=0.05)
