"""Frequency-domain budget against the time domain on a stationary case; the torque-to-LOS response."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hst

from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.budget.closed_loop import discretise_structure, simulate_case, with_gear_inertia
from mbs_jitter.budget.frequency import (drive_slope_N_m_s_per_rad, frequency_budget, harmonics_hz,
                                         torque_to_los_response)
from mbs_jitter.sadm.simulate import simulate_rigid


@pytest.fixture(scope="module")
def structure(reference):
    _, sc, sadm, aocs, budget = reference
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    return st, kp, kv


def test_torque_response_follows_the_hub_inertia_between_modes(structure, reference):
    scen, sc, _, _, _ = reference
    st, kp, kv = structure
    f = np.array([30.0])
    mag = torque_to_los_response(st, kp, kv, f)["y"][0]
    # away from the modes a torque C on the joint turns the hub by about 2 C / (J_hub,y w^2) (two
    # wings, reaction on the hub); J_hub,y the reference case's (reference.toml), the wings' residual
    # inertia adds a little: within 30 %
    j_hub_y = scen.hub.inertia_kg_m2[1][1]
    w = 2 * np.pi * 30.0
    assert mag == pytest.approx(2.0 / (j_hub_y * w * w), rel=0.3)


def test_harmonics_of_the_micro_step_frequency():
    # reference-case.md: f_mu = mu w_SA N_red / alpha_full = 3.024 Hz at mu = 4, 43.008 Hz at mu = 64, N_red = 160
    np.testing.assert_allclose(harmonics_hz(4, 180.0, 0.0042, 1.0, 10.0), [3.024, 6.048, 9.072], rtol=1e-12)
    np.testing.assert_allclose(harmonics_hz(64, 160.0, 0.0042, 1.0, 50.0), [43.008], rtol=1e-12)


def test_friction_slope_at_the_nominal_speed(reference):
    _, _, sadm, _, _ = reference
    w = np.deg2rad(sadm.omega_sa_deg_s)
    e = sadm.gear_friction_eps_rad_s
    # d/dw of B_st w / sqrt(w^2 + eps^2) = B_st eps^2 / (w^2 + eps^2)^(3/2), plus the viscous B_dyn
    expected = sadm.b_dyn_gear_N_m_s_per_rad + sadm.b_st_gear_N_m * e * e / (w * w + e * e) ** 1.5
    assert drive_slope_N_m_s_per_rad(sadm) == pytest.approx(expected, rel=1e-12)


def test_frequency_budget_against_time_domain_on_a_stationary_case(structure, reference):
    _, sc, sadm, aocs, budget = reference
    st, kp, kv = structure
    mu, T, S = 16, 70.0, 40.0
    cfg = sadm.with_updates(mu=mu, duration_s=T, n_wings=1)
    run = simulate_rigid(cfg)
    keep = run.time_s >= S
    # RMS figures compare on the statistical reading (t uniform in the window): disjoint windows in the
    # time domain, 1 - sinc^2(x/2) in frequency (pointing-metrics.md); the default "all" takes that weight
    assert budget.convention == "all"
    fb = frequency_budget(st, kp, kv, cfg, run.time_s[keep], run.signal("rotor_angle_rad")[keep],
                          window_s=budget.window_s)
    assert fb.assumptions["convention"] == "all" and fb.assumptions["rpe_weight"].startswith("1 - sinc^2(x/2)")
    fd = frequency_budget(st, kp, kv, cfg, run.time_s[keep], run.signal("rotor_angle_rad")[keep],
                          window_s=budget.window_s, convention="disjoint")
    assert fb.metrics.rpe.rms_exact()["y"] == pytest.approx(fd.metrics.rpe.rms_exact()["y"], rel=1e-12)
    case = simulate_case(sc, sadm, aocs, budget.with_updates(settle_s=S), mu=mu, n_red=180.0, duration_s=T)
    rms_f = fb.metrics.rpe.rms_exact()["y"]
    rms_t = case.rpe_by_convention["disjoint"].rms_rad()["y"]
    # at mu = 16 the array slides (SADM README), the linearised drive train holds: the two RMS RPE
    # agree within 30 % (the residual is the friction's nonlinear damping of the 3 Hz mode)
    assert rms_f == pytest.approx(rms_t, rel=0.3)
    # both budgets find y the worst axis
    assert rms_f > 10 * fb.metrics.rpe.rms_exact()["x"]


@given(mu=hst.sampled_from([1, 2, 4, 8, 16, 32, 64]), n_red=hst.floats(100.0, 200.0), f_max=hst.floats(1.0, 300.0))
@settings(max_examples=50, deadline=None)
def test_harmonics_are_the_multiples_below_the_limit(mu, n_red, f_max):
    f = harmonics_hz(mu, n_red, 0.0042, 1.0, f_max)
    f_mu = mu * 0.0042 * n_red  # reference-case.md, motor fundamental frequency
    assert f.size == int(f_max / f_mu)
    if f.size:
        assert f[-1] <= f_max * (1 + 1e-12)
        np.testing.assert_allclose(f / f_mu, np.arange(1, f.size + 1), rtol=1e-12)
