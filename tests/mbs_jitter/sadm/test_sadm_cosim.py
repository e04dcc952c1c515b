"""Tests of the SADM co-simulation stepper (mbs_jitter.sadm.cosim)."""

import math

import numpy as np
import pytest

from mbs_jitter.sadm.cosim import SadmStepper, couple_rigid_inertia
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.sadm.simulate import simulate_rigid
from mbs_jitter.sadm.spectra import amplitude_spectrum, periodic_window
from mbs_jitter.sadm.study import electrical_hz


def _spectrum_gap(cfg, cosim, t_skip_s):
    """max |A_cosim - A_mono| over 0-60 Hz, relative to the largest line of the monolithic spectrum."""
    mono = simulate_rigid(cfg)
    fs = cfg.output_rate_hz
    x1 = mono.signal("torque_output_N_m")
    assert cosim.torque_mean_N_m.shape[0] == x1.size
    sl = periodic_window(x1.size, fs, electrical_hz(cfg), t_skip_s)
    s1 = amplitude_spectrum(x1[sl], fs, 60.0)
    s2 = amplitude_spectrum(cosim.torque_mean_N_m[sl, 0], fs, 60.0)
    return float(np.max(np.abs(s1.amp - s2.amp)) / np.max(s1.amp))


def test_local_scheme_with_the_whole_inertia_is_the_monolithic_run():
    # a rigid structure whose whole inertia is the local one: the stepper's joint motion is the
    # monolithic rigid load's, macro step after macro step (same fine-step arithmetic)
    cfg = SadmConfig(mu=4, n_wings=2, duration_s=5.0, output_rate_hz=1e3)
    mono = simulate_rigid(cfg)
    co = couple_rigid_inertia(cfg, 1e-3, scheme="local")
    np.testing.assert_allclose(co.torque_mean_N_m, mono.means[:, :, 8], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(co.joint_angle_rad[:, 0], mono.signal("output_angle_rad"), rtol=1e-12, atol=1e-18)


def test_local_scheme_at_1ms_reproduces_the_monolithic_spectrum():
    # issue 5: coupling to an external rigid inertia reproduces the monolithic rigid-load run, output
    # torque spectrum within 2 % up to 60 Hz; here with a local inertia 20 % off the structure's and
    # the rest torque lagging one macro step, at H = 1e-3 s, mu = 4 (the array comes close to sticking)
    cfg = SadmConfig(mu=4, n_wings=1, duration_s=60.0, output_rate_hz=1e3)
    co = couple_rigid_inertia(cfg, 1e-3, scheme="local", local_inertia_kg_m2=0.8 * cfg.j_load_kg_m2)
    assert _spectrum_gap(cfg, co, 40.0) < 0.02


def test_prescribed_scheme_at_0p1ms_reproduces_the_monolithic_spectrum():
    # the explicit scheme (joint motion extrapolated from the structure's start values, friction
    # slope implicit on the structure side) at H = 1e-4 s, full step
    cfg = SadmConfig(mu=1, n_wings=1, duration_s=30.0, output_rate_hz=1e4)
    co = couple_rigid_inertia(cfg, 1e-4)
    assert _spectrum_gap(cfg, co, 10.0) < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("mu", [4, 64])
def test_prescribed_scheme_at_0p1ms_for_micro_steps(mu):
    cfg = SadmConfig(mu=mu, n_wings=1, duration_s=60.0, output_rate_hz=1e4)
    co = couple_rigid_inertia(cfg, 1e-4)
    assert _spectrum_gap(cfg, co, 40.0) < 0.02


def test_signs_and_hub_reaction():
    # a positive speed command turns the array positively about the joint axis; the SADM torque on
    # the array is positive while it accelerates it, the hub receives -C_m - J d(omega_rotor)/dt
    cfg = SadmConfig(mu=16, n_wings=2, omega_sa_deg_s=0.05, duration_s=1.0)
    st = SadmStepper(cfg, 1e-3, "local", cfg.j_load_kg_m2)
    th, w = np.zeros(2), np.zeros(2)
    w_rot_prev = np.zeros(2)
    torques, hubs = [], []
    for _ in range(400):
        out = st.advance(th, w)
        th, w = out.joint_angle_end_rad, out.joint_rate_end_rad_s
        expected_hub = -out.torque_mean_N_m - cfg.j_rotor_kg_m2 * (out.rotor_rate_rad_s - w_rot_prev) / 1e-3
        np.testing.assert_allclose(out.hub_torque_mean_N_m, expected_hub, rtol=1e-9, atol=1e-12)
        w_rot_prev = out.rotor_rate_rad_s
        torques.append(out.torque_mean_N_m[0])
        hubs.append(out.hub_torque_mean_N_m[0])
    assert th[0] > 0.0 and th[0] == th[1]
    assert math.isclose(out.t_end_s, 0.4, rel_tol=1e-12)
    # the mean torque on the array over the start-up has the sign of the acceleration it caused
    assert np.mean(torques) * 400e-3 * 1e0 == pytest.approx(cfg.j_load_kg_m2 * w[0], rel=1e-6)
    np.testing.assert_allclose(out.dtorque_dangle_N_m_per_rad, -cfg.k_gear_N_m_per_rad, rtol=0)
    assert np.all(out.dtorque_drate_N_m_s_per_rad <= -cfg.b_dyn_gear_N_m_s_per_rad)
    assert out.currents_A.shape == (2, 2)
    # energy: the spring's work on the joint minus the gearbox friction is the joint's kinetic energy
    e = st.energies_J()
    np.testing.assert_allclose(e["output_work_J"] - e["gear_friction_J"], 0.5 * cfg.j_load_kg_m2 * w**2, rtol=1e-2)


def test_snapshot_restore_repeats_a_macro_step_exactly():
    cfg = SadmConfig(mu=4, n_wings=1)
    st = SadmStepper(cfg, 1e-3)
    for k in range(50):
        st.advance(0.0, 0.0)
    snap = st.snapshot()
    a = st.advance(1e-6, 2e-5, 1.2e-6, 2.1e-5)
    st.restore(snap)
    b = st.advance(1e-6, 2e-5, 1.2e-6, 2.1e-5)
    assert a.t_end_s == b.t_end_s
    np.testing.assert_array_equal(a.torque_mean_N_m, b.torque_mean_N_m)
    np.testing.assert_array_equal(a.rotor_angle_rad, b.rotor_angle_rad)
    # the Hermite joint motion ends on the given end values
    np.testing.assert_allclose(b.joint_angle_end_rad, 1.2e-6, rtol=1e-9)
    np.testing.assert_allclose(b.joint_rate_end_rad_s, 2.1e-5, rtol=1e-9)
    with pytest.raises(ValueError):
        snap.state[0, 0] = 1.0


def test_bad_stepper_input():
    cfg = SadmConfig(n_wings=2)
    with pytest.raises(ValueError, match="macro_dt_s"):
        SadmStepper(cfg, 1.5e-5)
    with pytest.raises(ValueError, match="macro_dt_s"):
        SadmStepper(cfg, -1e-3)
    with pytest.raises(ValueError, match="scheme"):
        SadmStepper(cfg, 1e-3, "implicit")
    with pytest.raises(ValueError, match="joint_inertia_kg_m2"):
        SadmStepper(cfg, 1e-3, "local")
    with pytest.raises(ValueError, match="joint_inertia_kg_m2"):
        SadmStepper(cfg, 1e-3, "local", -1.0)
    st = SadmStepper(cfg, 1e-3)
    with pytest.raises(ValueError, match="not finite"):
        st.advance([0.0, float("nan")], 0.0)
    with pytest.raises(ValueError, match="both"):
        st.advance(0.0, 0.0, theta_j_end_rad=1e-6)
    with pytest.raises(ValueError, match="rest_torque_N_m"):
        st.advance(0.0, 0.0, rest_torque_N_m=1.0)
    loc = SadmStepper(cfg, 1e-3, "local", 13.55)
    with pytest.raises(ValueError, match="finite"):
        loc.advance(0.0, 0.0, rest_torque_N_m=float("inf"))
    with pytest.raises(ValueError, match="end values"):
        loc.advance(0.0, 0.0, 1e-6, 0.0)


def test_compiled_structure_loop_calls_the_macro_step_directly():
    # a rigid inertia integrated in a numba loop that calls kernel.cosim_macro itself gives the same
    # torques as the stepper driven from Python (same scheme, same arithmetic)
    from numba import njit

    from mbs_jitter._kernels import sadm as K

    @njit
    def loop(a_fp, a_ip, st, sw, sth, traj, state, bridge, energy, step0, nsub, om, os_, oe, on, fail, joint, res, n, j, h):
        out = np.zeros(n)
        th = 0.0
        w = 0.0
        for k in range(n):
            joint[0, 0] = th
            joint[0, 1] = w
            status = K.cosim_macro(a_fp, a_ip, st, sw, sth, traj, state, bridge, energy, step0 + k * nsub, nsub, om, os_, oe, on, fail, joint, False, res)
            if status != 0:
                return out
            w1 = w + h * res[0, K.C_MEAN] / j
            th += 0.5 * h * (w + w1)
            w = w1
            out[k] = res[0, K.C_MEAN]
        return out

    cfg = SadmConfig(mu=4, n_wings=1)
    n, H = 3000, 1e-3
    j = cfg.j_load_kg_m2
    a = SadmStepper(cfg, H).kernel_args()
    compiled = loop(a.fp, a.ip, a.sched_t, a.sched_w, a.sched_th, a.traj, a.state, a.bridge, a.energy, a.step0, a.nsub,
                    a.out_mean, a.out_state, a.out_energy, a.out_nmicro, a.fail, a.joint, a.res, n, j, H)  # fmt: skip
    st = SadmStepper(cfg, H)
    th = w = 0.0
    ref = np.zeros(n)
    for k in range(n):
        out = st.advance(th, w)
        w1 = w + H * out.torque_mean_N_m[0] / j
        th += 0.5 * H * (w + w1)
        w = w1
        ref[k] = out.torque_mean_N_m[0]
    np.testing.assert_allclose(compiled, ref, rtol=1e-12, atol=1e-15)
    assert np.max(np.abs(ref)) > 0.01  # the start-up did move the array
