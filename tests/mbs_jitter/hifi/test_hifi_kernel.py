"""The compiled pre-step reads against Exudyn's own outputs, on a moving asymmetric spacecraft."""

from __future__ import annotations

import numpy as np
from helpers_models import asymmetric_spacecraft

import exudyn as exu

from mbs_jitter._kernels.hifi import read_state
from mbs_jitter.hifi.exudyn_adapter import build_model
from mbs_jitter.hifi.simulate import torque_response


def test_read_state_equals_exudyn_outputs():
    # reference: Exudyn's node and joint outputs (OutputVariableType Rotation, AngularVelocityLocal,
    # AngularAcceleration) after 0.3 s of constant drive torques that move hub, joints and modes
    sc = asymmetric_spacecraft()
    model = build_model(sc)
    torque_response(model, [2.0, -1.5], 0.3, 1e-3)
    mbs = model._mbs
    O = exu.OutputVariableType
    sd = mbs.systemData
    q, qd, qdd = (np.asarray(f()) for f in (sd.GetODE2Coordinates, sd.GetODE2Coordinates_t, sd.GetODE2Coordinates_tt))
    qref = np.asarray(sd.GetODE2Coordinates(exu.ConfigurationType.Reference))
    joints = model.joint_items
    i_w = np.array([model.ode2_index(j.node_rigid) + 3 for j in joints])
    R0s = np.array([j.frame_hub for j in joints])
    Rjs = np.array([j.frame_body for j in joints])
    att, rate = np.zeros(3), np.zeros(3)
    th, thd, thdd = np.zeros(2), np.zeros(2), np.zeros(2)
    read_state(q, qd, qdd, qref, model.ode2_index(model.hub_node) + 3, i_w, R0s, Rjs, att, rate, th, thd, thdd)
    hub = model.hub_node
    att_ref = np.asarray(mbs.GetNodeOutput(hub, O.Rotation))
    assert np.abs(att_ref).max() > 1e-7  # the hub did move
    np.testing.assert_allclose(att, att_ref, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(rate, mbs.GetNodeOutput(hub, O.AngularVelocityLocal), rtol=1e-9, atol=1e-15)
    ah = np.asarray(mbs.GetNodeOutput(hub, O.AngularAcceleration))
    for k, j in enumerate(joints):
        np.testing.assert_allclose(th[k], mbs.GetObjectOutput(j.joint, O.Rotation)[2], rtol=1e-8, atol=1e-14)
        np.testing.assert_allclose(thd[k], mbs.GetObjectOutput(j.joint, O.AngularVelocityLocal)[2], rtol=1e-6,
                                   atol=1e-12)
        aw = np.asarray(mbs.GetNodeOutput(j.node_rigid, O.AngularAcceleration))
        a = j.frame_hub[:, 2]
        np.testing.assert_allclose(thdd[k], a @ (aw - ah), rtol=1e-6, atol=1e-12)
        assert abs(th[k]) > 1e-4  # the joints did turn


def test_exchange_is_the_coupling_of_the_docstring():
    # reference: the coupling equations of mbs_jitter.hifi.simulate (PD of Eq. 14 saturated and held, rest
    # torque T_k = J_loc alpha_k - Cbar_{k-1} held at 1.5 T_k - 0.5 T_{k-1}, drive sense, the SADM macro
    # step, the loads C a_A on the arrays and PD + sum C_hub a_B on the hub), written out here in Python
    # on a second stepper, against the compiled exchange, over two steps with nonzero joint motion
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter._kernels import exchange as X
    from mbs_jitter._kernels import sadm as K
    from mbs_jitter.sadm.cosim import SadmStepper

    sc = asymmetric_spacecraft()
    model = build_model(sc)
    torque_response(model, [2.0, -1.5], 0.3, 1e-3)
    sd = model._mbs.systemData
    q, qd, qdd = (np.asarray(f()) for f in (sd.GetODE2Coordinates, sd.GetODE2Coordinates_t, sd.GetODE2Coordinates_tt))
    qref = model.reference_coordinates()
    joints = model.joint_items
    nj = len(joints)
    i_w = np.array([model.ode2_index(j.node_rigid) + 3 for j in joints])
    i_h = model.ode2_index(model.hub_node) + 3
    R0s = np.array([j.frame_hub for j in joints])
    Rjs = np.array([j.frame_body for j in joints])
    axes_b = np.array([j.axis_b for j in joints])
    axes_a = np.array([sc.appendage(j.name).connection.axis for j in joints], float)
    sense = np.array([1.0, -1.0])
    jloc = np.array([0.3, 0.4])
    kp, kv, tmax = np.array([0.1, 0.2, 0.3]), np.array([50.0, 60.0, 70.0]), 1e-3
    pdp = np.zeros(X.N_PD)
    pdp[X.PD_KP:X.PD_KP + 3], pdp[X.PD_KV:X.PD_KV + 3], pdp[X.PD_TMAX], pdp[X.PD_EVERY] = kp, kv, tmax, 2
    cfg = SadmConfig(n_wings=nj, omega_sa_deg_s=1.0)
    st_c, st_p = (SadmStepper(cfg, 1e-3, scheme="local", joint_inertia_kg_m2=jloc) for _ in range(2))
    a, b = st_c.kernel_args(), st_p.kernel_args()
    n = 3
    i_modes = [model.ode2_index(it.node_modal) + i for it in model.items for i in range(it.invariants.n_modes)]
    xb = X.ExchangeBuffers(nj, len(i_modes), n)
    xb.pdp[:], xb.jloc[:], xb.sense[:], xb.axes_a[:], xb.axes_b[:] = pdp, jloc, sense, axes_a, axes_b
    xb.set_indices(i_h, i_w, i_modes)
    loads, tp = xb.loads, xb.tp
    c_prev, r_prev, tp_ref = np.zeros(nj), np.zeros(nj), np.zeros(3)
    att, rate, th, thd, thdd_ref = np.zeros(3), np.zeros(3), np.zeros(nj), np.zeros(nj), np.zeros(nj)
    for k in range(n):
        qk, qdk = q * (1.0 + 0.1 * k), qd * (1.0 - 0.2 * k)  # a different state at every step
        status = X.exchange(qk, qdk, qdd, qref, xb.idx, R0s, Rjs, xb.par, xb.wk, xb.rec, k,
                            a.fp, a.ip, a.sched_t, a.sched_w, a.sched_th, a.traj, a.state, a.bridge, a.energy,
                            k * a.nsub, a.nsub, a.out_mean, a.out_state, a.out_energy, a.out_nmicro, a.fail, a.joint,
                            a.res)
        assert status == K.ST_OK
        read_state(qk, qdk, qdd, qref, i_h, i_w, R0s, Rjs, att, rate, th, thd, thdd_ref)
        if k % 2 == 0:
            tp_ref = np.clip(-kv * (kp * att + rate), -tmax, tmax)
        tr = jloc * thdd_ref - c_prev
        b.joint[:, 0], b.joint[:, 1] = sense * th, sense * thd
        b.joint[:, 2] = sense * ((1.5 * tr - 0.5 * r_prev) if k > 0 else tr)
        r_prev = tr
        assert K.cosim_macro(b.fp, b.ip, b.sched_t, b.sched_w, b.sched_th, b.traj, b.state, b.bridge, b.energy,
                             k * b.nsub, b.nsub, b.out_mean, b.out_state, b.out_energy, b.out_nmicro, b.fail, b.joint,
                             False, b.res) == K.ST_OK
        c = sense * b.res[:, K.C_MEAN]
        ch = sense * b.res[:, K.C_HUB]
        c_prev = c
        np.testing.assert_allclose(xb.att[k], att, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(xb.rate[k], rate, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(xb.theta[k], th, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(xb.thetad[k], thd, rtol=1e-14, atol=1e-18)
        np.testing.assert_array_equal(xb.eta[k], qk[i_modes])
        np.testing.assert_allclose(xb.tpd[k], tp_ref, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(xb.cmhub[k], ch, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(tp, tp_ref, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(a.joint[:, :3], b.joint[:, :3], rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(loads[:nj], c[:, None] * axes_a, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(loads[nj], tp_ref + ch @ axes_b, rtol=1e-14, atol=1e-18)
        np.testing.assert_allclose(xb.cm[k], c, rtol=1e-14, atol=1e-18)
    assert np.abs(loads[:nj]).max() > 0.0 and np.abs(tp).max() > 0.0  # the drive and the PD did act


def test_exchange_torque_lead():
    # reference: the definition of HifiRunConfig.torque_lead, loads set = (1 + lead) L_k - lead L_{k-1} of the
    # step's loads L (those of lead 0), on two steppers fed the same states
    from mbs_jitter.config.sadm import SadmConfig
    from mbs_jitter._kernels import exchange as X
    from mbs_jitter.sadm.cosim import SadmStepper

    sc = asymmetric_spacecraft()
    model = build_model(sc)
    torque_response(model, [2.0, -1.5], 0.3, 1e-3)
    sd = model._mbs.systemData
    q, qd, qdd = (np.asarray(f()) for f in (sd.GetODE2Coordinates, sd.GetODE2Coordinates_t, sd.GetODE2Coordinates_tt))
    joints = model.joint_items
    nj = len(joints)
    args = (model.reference_coordinates(), model.ode2_index(model.hub_node) + 3,
            np.array([model.ode2_index(j.node_rigid) + 3 for j in joints]), np.array([j.frame_hub for j in joints]),
            np.array([j.frame_body for j in joints]))
    pdp = np.array([0.1, 0.2, 0.3, 50.0, 60.0, 70.0, 1e-3, 1.0])
    jloc, sense = np.array([0.3, 0.4]), np.array([1.0, -1.0])
    axes_b = np.array([j.axis_b for j in joints])
    axes_a = np.array([sc.appendage(j.name).connection.axis for j in joints], float)
    cfg = SadmConfig(n_wings=nj, omega_sa_deg_s=1.0)
    out = {}
    for lead in (0.0, 0.5):
        a = SadmStepper(cfg, 1e-3, scheme="local", joint_inertia_kg_m2=jloc).kernel_args()
        xb = X.ExchangeBuffers(nj, 0, 3)
        xb.pdp[:], xb.jloc[:], xb.sense[:], xb.axes_a[:], xb.axes_b[:] = pdp, jloc, sense, axes_a, axes_b
        xb.set_indices(args[1], args[2], [])
        xb.set_lead(lead)
        hist = []
        for k in range(3):
            X.exchange(q * (1.0 + 0.1 * k), qd, qdd, args[0], xb.idx, args[3], args[4], xb.par, xb.wk, xb.rec, k,
                       a.fp, a.ip, a.sched_t, a.sched_w, a.sched_th, a.traj, a.state, a.bridge, a.energy,
                       k * a.nsub, a.nsub, a.out_mean, a.out_state, a.out_energy, a.out_nmicro, a.fail, a.joint, a.res)
            hist.append(xb.loads.copy())
        out[lead] = np.array(hist)
    L = out[0.0]
    assert np.abs(L[2] - L[1]).max() > 0.0  # the loads changed between the steps
    np.testing.assert_allclose(out[0.5][0], 1.5 * L[0], rtol=1e-14, atol=1e-18)
    np.testing.assert_allclose(out[0.5][1:], 1.5 * L[1:] - 0.5 * L[:-1], rtol=1e-14, atol=1e-18)
