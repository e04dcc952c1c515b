"""Tests of the SADM kernel and its driver (mbs_jitter._kernels.sadm, mbs_jitter.sadm.simulate)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from mbs_jitter._kernels import sadm as K
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.errors import SimulationError
from mbs_jitter.sadm.simulate import (
    KernelArrays,
    SadmDivergenceError,
    pack_parameters,
    simulate_rigid,
    speed_schedule_arrays,
)


def _kernel_call(fn, cfg, n_steps):
    fp, ip = pack_parameters(cfg, K.LOAD_RIGID)
    st, sw, sth = speed_schedule_arrays(cfg)
    a = KernelArrays.initial(cfg.n_wings)
    no = n_steps // cfg.steps_per_output
    outs = (
        np.zeros((no, cfg.n_wings, K.N_M)),
        np.zeros((no, cfg.n_wings, K.N_S)),
        np.zeros((no, cfg.n_wings, K.N_E)),
        np.zeros(no, dtype=np.int64),
    )
    status = fn(fp, ip, st, sw, sth, np.zeros((cfg.n_wings, 4)), a.state, a.bridge, a.energy, 0, n_steps, *outs, np.zeros(2, dtype=np.int64))
    return status, a, outs


@pytest.mark.parametrize("fidelity", ["switched", "averaged", "ideal"])
def test_compiled_kernel_matches_the_interpreted_step(fidelity):
    # the same source interpreted by Python (py_func) and compiled by numba must agree;
    # a fast output speed makes several micro-steps happen within the 0.02 s compared
    cfg = SadmConfig(mu=4, fidelity=fidelity, omega_sa_deg_s=0.5, n_wings=2, duration_s=0.02)
    s1, a1, o1 = _kernel_call(K.advance, cfg, 2000)
    s2, a2, o2 = _kernel_call(K.advance.py_func, cfg, 2000)
    assert s1 == s2 == K.ST_OK
    np.testing.assert_allclose(a1.state, a2.state, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(a1.bridge, a2.bridge)
    np.testing.assert_allclose(o1[0], o2[0], rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(o1[3], o2[3])
    assert o1[3][-1] > 3  # several micro-steps were taken


def test_full_step_references_are_wave_drive():
    # paper section 2: full step, each phase current in {0, +Ipeak, -Ipeak}, 90 electrical deg a step,
    # the sequence (A, B) = (+I, 0), (0, +I), (-I, 0), (0, -I) for a positive speed
    cfg = SadmConfig(mu=1, fidelity="ideal", omega_sa_deg_s=0.05, n_wings=1, duration_s=1.0)
    r = simulate_rigid(cfg)
    ia = r.signal("current_a_end_A")
    ib = r.signal("current_b_end_A")
    ipk = cfg.i_peak_A
    for x in (ia, ib):
        assert np.all(np.min(np.abs(x[:, None] - np.array([0.0, ipk, -ipk])[None, :]), axis=1) < 1e-12)
    n = r.n_micro
    expected_a = ipk * np.cos(n * math.pi / 2)
    expected_b = ipk * np.sin(n * math.pi / 2)
    np.testing.assert_allclose(ia, expected_a, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ib, expected_b, rtol=0, atol=1e-12)
    assert set(np.unique(n % 4)) == {0, 1, 2, 3}


def test_micro_step_references_lie_on_the_circle():
    # Eq. (11): IA, IB = Ipeak (cos, sin) of an angle advancing by 90/mu electrical deg a micro-step
    cfg = SadmConfig(mu=4, fidelity="ideal", omega_sa_deg_s=0.05, n_wings=1, duration_s=1.0)
    r = simulate_rigid(cfg)
    ia, ib = r.signal("current_a_end_A"), r.signal("current_b_end_A")
    np.testing.assert_allclose(np.hypot(ia, ib), cfg.i_peak_A, rtol=1e-12)
    ang = np.degrees(np.arctan2(ib, ia)) % 360.0
    np.testing.assert_allclose(np.minimum(ang % 22.5, 22.5 - ang % 22.5), 0.0, atol=1e-9)
    assert len(np.unique(np.round(ang, 6) % 360.0)) == 16  # every micro-step position of an electrical turn


@pytest.mark.parametrize("fidelity", ["switched", "averaged"])
def test_saturated_start_up_follows_the_exact_rl_response(fidelity):
    # at t = 0 the phase A reference jumps to Ipeak with the rotor aligned (no torque, no EMF);
    # the PI output saturates at V_bus, so i(t) = V_bus/R (1 - exp(-t R/L)) exactly
    # (first-order R-L circuit; the kernel's electrical update is the exact step solution)
    cfg = SadmConfig(mu=4, fidelity=fidelity, n_wings=1, duration_s=1e-3, output_rate_hz=1e4)
    r = simulate_rigid(cfg)
    t = r.time_s[:5]  # 0.1 .. 0.5 ms, still saturated: Kp (Ipeak - i) > V_bus
    expected = cfg.v_bus_V / cfg.r_ohm * (1.0 - np.exp(-t * cfg.r_ohm / cfg.l_H))
    np.testing.assert_allclose(r.signal("current_a_end_A")[:5], expected, rtol=1e-9)
    if fidelity == "averaged":
        np.testing.assert_allclose(r.signal("current_b_end_A"), 0.0, atol=1e-12)
        np.testing.assert_allclose(r.signal("rotor_angle_rad"), 0.0, atol=1e-15)
    else:
        # phase B (reference 0) switches at 50 % duty: its ripple is bounded by the bipolar
        # PWM ripple V_bus / (4 L f_pwm) (triangle of slope V_bus/L over half a period)
        ripple = cfg.v_bus_V / (4.0 * cfg.l_H * cfg.f_pwm_hz)
        assert np.max(np.abs(r.signal("current_b_end_A"))) < ripple


def test_divergence_stops_with_time_and_state():
    # a current bound of 1 A is crossed during the saturated start-up at
    # t = -(L/R) ln(1 - 1 A R / V_bus) = 0.558 ms (same exact R-L response as above)
    cfg = SadmConfig(current_bound_A=1.0, n_wings=1, duration_s=0.1)
    with pytest.raises(SadmDivergenceError) as err:
        simulate_rigid(cfg)
    t_cross = -(cfg.l_H / cfg.r_ohm) * math.log(1.0 - 1.0 * cfg.r_ohm / cfg.v_bus_V)
    # the error is raised at the end of the step during which the bound is crossed
    assert err.value.time_s - cfg.dt_s <= t_cross <= err.value.time_s
    assert err.value.state["current_a_end_A"] > 1.0
    assert f"t = {err.value.time_s:.6f} s" in str(err.value) and "current_bound_A" in str(err.value)
    # a failed run, not bad input: the command line says the run failed (mbs_jitter.errors)
    assert isinstance(err.value, SimulationError) and not isinstance(err.value, ValueError)
    cfg2 = SadmConfig(speed_bound_rad_s=1e-6, mu=1, omega_sa_deg_s=0.5, n_wings=1, duration_s=1.0)
    with pytest.raises(SadmDivergenceError, match="speed_bound_rad_s") as err2:
        simulate_rigid(cfg2)
    assert abs(err2.value.state["rotor_rate_end_rad_s"]) > 1e-6


def test_nan_parameters_are_refused_before_the_kernel():
    with pytest.raises(ValueError, match="k_gear_N_m_per_rad"):
        SadmConfig(k_gear_N_m_per_rad=float("nan"))


def test_chunking_and_wing_count_do_not_change_the_result():
    # the kernel state carries over exactly between calls; one driver feeds identical wings
    cfg = SadmConfig(mu=2, n_wings=2, duration_s=3.0)
    a = simulate_rigid(cfg)
    b = simulate_rigid(cfg, chunk_steps=12_345)
    np.testing.assert_array_equal(a.means, b.means)
    np.testing.assert_array_equal(a.states, b.states)
    np.testing.assert_array_equal(a.means[:, 0], a.means[:, 1])
    one = simulate_rigid(cfg.with_updates(n_wings=1))
    np.testing.assert_array_equal(one.means[:, 0], a.means[:, 0])


def test_result_is_read_only_and_labelled():
    r = simulate_rigid(SadmConfig(n_wings=1, duration_s=0.01))
    with pytest.raises(ValueError):
        r.means[0, 0, 0] = 1.0
    assert r.unit("torque_output_N_m") == "N m" and r.unit("electrical_in_J") == "J"
    assert r.assumptions["k_gear_N_m_per_rad"] == 1e4
    with pytest.raises(ValueError, match="unknown signal"):
        r.signal("torque")
    with pytest.raises(ValueError, match="wing"):
        r.signal("torque_output_N_m", wing=1)


@settings(max_examples=12, deadline=None)
@given(mu=st.integers(1, 256), omega_deg_s=st.floats(-0.05, 0.05).filter(lambda w: abs(w) > 1e-4))
def test_micro_step_count_is_the_commanded_angle_over_the_micro_step(mu, omega_deg_s):
    # Eq. (11): the index at time t is floor(N_red omega t / (alpha_full / mu)), for any mu and sign
    cfg = SadmConfig(mu=mu, omega_sa_deg_s=omega_deg_s, fidelity="ideal", n_wings=1, duration_s=0.2, output_rate_hz=100.0)
    r = simulate_rigid(cfg)
    # the index is read at the last fine step of each interval (global step k nper - 1), with the
    # commanded angle (N_red omega) t evaluated in the same floating-point order as the kernel
    nper = cfg.steps_per_output
    t_last = (np.arange(1, r.time_s.size + 1) * nper - 1) * cfg.dt_s
    w_rot = np.radians(np.array([omega_deg_s]))[0] * cfg.n_red
    expected = np.floor((0.0 + w_rot * (t_last - 0.0)) / (cfg.alpha_full_rad / mu))
    np.testing.assert_array_equal(r.n_micro, expected.astype(np.int64))


def test_dataset_export_carries_units_and_assumptions():
    r = simulate_rigid(SadmConfig(n_wings=2, duration_s=0.05))
    ds = r.to_dataset()
    assert ds["torque_output_N_m"].attrs["units"] == "N m" and ds["time"].attrs["units"] == "s"
    assert ds.sizes == {"time": 50, "wing": 2}
    np.testing.assert_array_equal(ds["rotor_angle_rad"].values, r.states[:, :, 6])
    assert '"k_gear_N_m_per_rad": 10000.0' in ds.attrs["assumptions_json"]
