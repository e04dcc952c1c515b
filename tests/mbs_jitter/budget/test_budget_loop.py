"""The budget's closed loop by signal name (:mod:`mbs_jitter.budget.loop`) against the builders it replaces,
python-control's ``interconnect``, the sources' response and the rigid-body closed form."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from mbs_jitter import linear
from mbs_jitter import signals as sg
from mbs_jitter.aocs import PDAttitudeControl
from mbs_jitter.budget.closed_loop import BudgetInputError, discretise_structure, settle_time, with_gear_inertia
from mbs_jitter.budget.frequency import _solve, closed_loop_matrices, los_response, torque_to_los_response
from mbs_jitter.budget.loop import (DriveAxes, DriveTrain, close_loop, closed_loop, drive_slope_N_m_s_per_rad,
                                    loop_inputs, loop_outputs)
from mbs_jitter.budget.screen import drive_model, drive_response
from mbs_jitter.config.budget import AocsConfig
from mbs_jitter.config.sadm import SadmConfig
from mbs_jitter.spacecraft import RigidHub, Spacecraft

FREQ_HZ = np.logspace(-2, np.log10(200.0), 60)


def _response(sys, freq_hz) -> np.ndarray:
    """C (sI - A)^-1 B + D at the frequencies, (nf, ny, nu): a dense solve, independent of the budget's block solve."""
    A, B, C, D = (np.asarray(M, float) for M in (sys.A, sys.B, sys.C, sys.D))
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(2j * np.pi * f * eye - A, B) + D for f in freq_hz])


def _rel_error(h, ref) -> float:
    """Largest error at a frequency relative to the largest entry of the reference there."""
    return float(np.max(np.abs(h - ref).reshape(len(ref), -1).max(axis=1)
                        / np.abs(ref).reshape(len(ref), -1).max(axis=1)))


@pytest.fixture(scope="module")
def structure(reference):
    _, sc, sadm, aocs, budget = reference
    st = discretise_structure(with_gear_inertia(sc, sadm.j_gear_kg_m2), budget.structure_dt_s)
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    return st, kp, kv


def _position_built(structure, kp, kv, k_gear, c_drive):
    """The frequency budget's builder before the loop was built by name (rows and columns by position)."""
    G = structure.continuous
    A, B = np.asarray(G.A, float), np.asarray(G.B, float)
    C = np.asarray(G.C, float)[: structure.c_out.shape[0]]
    nw = len(structure.joints)
    F = np.zeros((B.shape[1], C.shape[0]))
    for i in range(3):
        F[i, i] = -kv[i] * kp[i]
        F[i, 3 + i] = -kv[i]
    if k_gear is not None:
        for w in range(nw):
            F[3 + w, 6 + 2 * w] = -k_gear
            F[3 + w, 7 + 2 * w] = -c_drive
    return A + B @ F @ C, B, C


@pytest.mark.parametrize("k_gear", [None, 1000.0])
def test_frequency_budget_loop_is_the_position_built_one_bit_for_bit(structure, k_gear):
    st, kp, kv = structure
    old = _position_built(st, kp, kv, k_gear, 2.5)
    new = closed_loop_matrices(st, kp, kv, k_gear, 2.5)
    for o, n in zip(old, new):
        np.testing.assert_array_equal(n, o)


def test_drive_inputs_are_the_frequency_budgets_input_columns_bit_for_bit(structure, reference):
    _, _, sadm, _, _ = reference
    st, kp, kv = structure
    kg = sadm.k_gear_N_m_per_rad
    A, B, C = _position_built(st, kp, kv, kg, drive_slope_N_m_s_per_rad(sadm))
    hub_dir = (st.sense[:, None] * st.axis_b).sum(axis=0)
    axes = DriveAxes(st.joints, st.axis_b, st.sense)
    g = close_loop(st.continuous, axes, gains=(kp, kv), drive=DriveTrain.of(sadm, "spring"),
                   inputs=[sg.DRIVE_ANGLE, sg.DRIVE_REACTION, sg.DRIVE_TORQUE], outputs=sg.ATTITUDE)
    np.testing.assert_array_equal(np.asarray(g.A), A)
    np.testing.assert_array_equal(np.asarray(g.B), np.column_stack([kg * (B[:, 3:] @ st.sense), B[:, :3] @ hub_dir,
                                                                    B[:, 3:] @ st.sense]))
    np.testing.assert_array_equal(np.asarray(g.C), C[:3])
    # the drive inputs are the joints' and the hub's inputs combined (linearity): u_drive gives
    # Cm_i = K_Gear s_i u, T_rotor_drive the hub torque along sum_i s_i a_i; the wings' opposite
    # senses make the sum cancel on the off-axes, so rounding of the two solves shows at 1e-9
    per = close_loop(st.continuous, axes, gains=(kp, kv), drive=DriveTrain.of(sadm, "spring"),
                     inputs=loop_inputs(st.joints), outputs=sg.ATTITUDE)
    h, hp = _response(g, FREQ_HZ[::6]), _response(per, FREQ_HZ[::6])
    assert _rel_error(h[:, :, 0], kg * hp[:, :, 3:] @ st.sense) < 1e-7
    assert _rel_error(h[:, :, 1], hp[:, :, :3] @ hub_dir) < 1e-7
    assert _rel_error(h[:, :, 2], hp[:, :, 3:] @ st.sense) < 1e-7


def test_frequency_responses_are_unchanged(structure, reference):
    # torque_to_los_response and los_response on the loop built by name against the block solve of
    # the position-built loop (the frequency budget's code before): the same numbers, bit for bit
    _, _, sadm, _, _ = reference
    st, kp, kv = structure
    s = 2j * np.pi * FREQ_HZ
    A, B, C = _position_built(st, kp, kv, None, 0.0)
    ref = _solve(A, (B[:, 3:] @ st.sense)[:, None], C[:3], s)[:, :, 0]
    mag = torque_to_los_response(st, kp, kv, FREQ_HZ)
    np.testing.assert_array_equal(np.column_stack([mag[a] for a in "xyz"]), np.abs(ref))
    kg = sadm.k_gear_N_m_per_rad
    A, B, C = _position_built(st, kp, kv, kg, drive_slope_N_m_s_per_rad(sadm))
    hub_dir = (st.sense[:, None] * st.axis_b).sum(axis=0)
    Hd = _solve(A, np.column_stack([kg * (B[:, 3:] @ st.sense), B[:, :3] @ hub_dir]), C[:3], s)
    ref = Hd[:, :, 0] + Hd[:, :, 1] * (-sadm.j_rotor_kg_m2 * sadm.n_red * s * s)[:, None]
    np.testing.assert_array_equal(los_response(st, kp, kv, sadm, FREQ_HZ), ref)


def _old_drive_model(sc, sadm):
    """The screen's builder before the loop was built by name: each joint's spring closed in turn."""
    s = with_gear_inertia(sc, sadm.j_gear_kg_m2)
    joints = [a.name for a in s.joints]
    g = linear.inverse_model(s)
    a = np.array(g.A, dtype=float)
    b_all, c_all = np.asarray(g.B, dtype=float), np.asarray(g.C, dtype=float)
    outs, ins = list(g.output_labels), list(g.input_labels)
    axes = np.array([j.frame_rotation() @ j.connection.axis for j in s.joints])
    sense = np.where(axes @ axes[0] >= 0.0, 1.0, -1.0)
    b = np.zeros(a.shape[0])
    k, d = sadm.k_gear_N_m_per_rad, sadm.b_dyn_gear_N_m_s_per_rad
    for name, sgn in zip(joints, sense):
        bc = b_all[:, ins.index(sg.joint_torque(name))]
        a -= np.outer(bc, k * c_all[outs.index(sg.joint_angle(name))] + d * c_all[outs.index(sg.joint_rate(name))])
        b += bc * k * sgn
    return a, b, c_all[[outs.index(n) for n in sg.ATTITUDE]]


def test_screen_drive_model_is_the_old_one(reference):
    _, sc, sadm, _, _ = reference
    a, b, c = _old_drive_model(sc, sadm)
    m = drive_model(sc, sadm)
    # the same matrices up to rounding (the springs are closed at once, A + B K C, not joint by joint)
    np.testing.assert_allclose(m.a, a, rtol=0, atol=1e-12 * np.max(np.abs(a)))
    np.testing.assert_allclose(m.b, b, rtol=0, atol=1e-12 * np.max(np.abs(b)))
    np.testing.assert_array_equal(m.c, c)
    # on the screen's lines (0.1 Hz and up: the free rigid body makes sI - A singular as s -> 0)
    f = np.logspace(-1, np.log10(200.0), 60)
    ref = np.array([c @ np.linalg.solve(2j * np.pi * fi * np.eye(a.shape[0]) - a, b) for fi in f])
    assert _rel_error(drive_response(m, f), ref) < 1e-10


def test_builder_reproduces_the_sources_wrench_response(reference):
    from mbs_jitter.budget.sources import wrench_response

    _, sc, sadm, aocs, _ = reference
    ref = wrench_response(sc, sadm, aocs).at(FREQ_HZ)          # (nf, 3, 6), by eigen-decomposition
    g = closed_loop(sc, sadm, aocs, drive="spring", inputs=sg.WRENCH, outputs=sg.ATTITUDE)
    assert list(g.input_labels) == list(sg.WRENCH) and list(g.output_labels) == list(sg.ATTITUDE)
    assert _rel_error(_response(g, FREQ_HZ), ref) < 1e-10


def test_sources_loop_is_the_former_name_built_one_bit_for_bit(reference):
    # the sources' wrench response built its loop itself, by f-string names on the inverse model
    # (A + B F C with F the PD and the drive-train spring with the friction slope); the one builder
    # it uses now gives the same matrices, so its poles and modal form are unchanged
    from mbs_jitter.budget.sources import wrench_response

    _, sc, sadm, aocs, _ = reference
    G = linear.inverse_model(with_gear_inertia(sc, sadm.j_gear_kg_m2))
    ins, outs = list(G.input_labels), list(G.output_labels)
    A, B, C = (np.asarray(M, float) for M in (G.A, G.B, G.C))
    kp, kv = PDAttitudeControl.from_config(aocs).gains(np.diag(sc.mass_properties().inertia_com_kg_m2))
    F = np.zeros((B.shape[1], C.shape[0]))
    for i, ax in enumerate("xyz"):
        F[ins.index(f"T_{ax}"), outs.index(f"att_{ax}")] = -kv[i] * kp[i]
        F[ins.index(f"T_{ax}"), outs.index(f"rate_{ax}")] = -kv[i]
    for j in (a.name for a in sc.joints):
        F[ins.index(f"Cm_{j}"), outs.index(f"theta_{j}")] = -sadm.k_gear_N_m_per_rad
        F[ins.index(f"Cm_{j}"), outs.index(f"thetad_{j}")] = -drive_slope_N_m_s_per_rad(sadm)
    g = closed_loop(sc, sadm, aocs, drive="spring", inputs=sg.WRENCH, outputs=sg.ATTITUDE)
    np.testing.assert_array_equal(np.asarray(g.A, float), A + B @ F @ C)
    np.testing.assert_array_equal(np.asarray(g.B, float), B[:, [ins.index(n) for n in sg.WRENCH]])
    np.testing.assert_array_equal(np.asarray(g.C, float), C[[outs.index(n) for n in sg.ATTITUDE]])
    lam = wrench_response(sc, sadm, aocs).eigenvalues
    np.testing.assert_array_equal(lam, np.linalg.eig(A + B @ F @ C)[0])


def test_builder_agrees_with_python_control_interconnect(reference):
    # an independent wiring: python-control's interconnect joins the inverse model, the PD law of
    # mbs_jitter.aocs (its own named system) and a named gearbox block by their signal names
    _, sc, sadm, aocs, _ = reference
    s = with_gear_inertia(sc, sadm.j_gear_kg_m2)
    plant = linear.inverse_model(s)
    pd = PDAttitudeControl.from_config(aocs).controller(sc)
    joints = [a.name for a in s.joints]
    k, c = sadm.k_gear_N_m_per_rad, drive_slope_N_m_s_per_rad(sadm)
    D = np.zeros((len(joints), 2 * len(joints)))
    for i in range(len(joints)):
        D[i, 2 * i], D[i, 2 * i + 1] = -k, -c
    gear = ct.ss(np.zeros((0, 0)), np.zeros((0, 2 * len(joints))), np.zeros((len(joints), 0)), D,
                 inputs=list(sg.joint_outputs(joints)), outputs=[sg.joint_torque(j) for j in joints], name="gear")
    ref_sys = ct.interconnect([plant, pd, gear], inplist=list(sg.WRENCH[:3]), outlist=list(sg.ATTITUDE),
                              inputs=list(sg.WRENCH[:3]), outputs=list(sg.ATTITUDE), check_unused=False)
    g = closed_loop(sc, sadm, aocs, drive="spring", inputs=sg.WRENCH[:3], outputs=sg.ATTITUDE)
    f = FREQ_HZ[::4]
    assert _rel_error(_response(g, f), _response(ref_sys, f)) < 1e-8


def test_rigid_hub_limit_is_the_pd_loop_around_the_inertia():
    # a rigid hub alone: J att'' = T - kv (kp att + att'), kp = w / (2 zeta), kv = 2 zeta w J
    # (Eq. 14), so att / T = 1 / (J (s^2 + 2 zeta w s + w^2)) per axis, and no coupling (diagonal J)
    J = np.diag([4000.0, 3500.0, 2500.0])
    sc = Spacecraft(RigidHub(2000.0, J), name="hub")
    aocs = AocsConfig()
    g = closed_loop(sc, SadmConfig(), aocs, drive="free", inputs=sg.WRENCH[3:], outputs=sg.ATTITUDE)
    w, z = aocs.w_des_rad_s, aocs.zeta
    f = np.array([1e-3, 0.01, 0.05, 0.3, 3.0])
    s = 2j * np.pi * f
    ref = np.zeros((f.size, 3, 3), complex)
    for i in range(3):
        ref[:, i, i] = 1.0 / (J[i, i] * (s * s + 2 * z * w * s + w * w))
    assert _rel_error(_response(g, f), ref) < 1e-10


def test_bad_names_and_drives_are_refused_naming_what_is_allowed(reference):
    _, sc, sadm, aocs, _ = reference
    with pytest.raises(BudgetInputError, match=r"drive = 'stiff' is not a drive train; allowed: spring, "
                                               r"spring_b_dyn, free"):
        closed_loop(sc, sadm, aocs, drive="stiff")
    with pytest.raises(BudgetInputError, match=r"the plant has no input 'T_wheel_x'; its inputs: F_x"):
        closed_loop(sc, sadm, aocs, inputs=["T_wheel_x"])
    with pytest.raises(BudgetInputError, match=r"the plant has no output 'los_x'"):
        closed_loop(sc, sadm, aocs, outputs=["los_x"])
    with pytest.raises(BudgetInputError, match=r"'u_drive' is the drives' commanded angle: it needs a drive train"):
        closed_loop(sc, sadm, aocs, drive="free", inputs=[sg.DRIVE_ANGLE])
    with pytest.raises(BudgetInputError, match=r"input 'Cm_drive' drives the joints, and the plant has no driven joint"):
        closed_loop(Spacecraft(RigidHub(100.0, np.eye(3))), sadm, aocs, inputs=[sg.DRIVE_TORQUE])
    with pytest.raises(BudgetInputError, match=r"k_N_m_per_rad = -1.0 must be finite and >= 0"):
        DriveTrain(-1.0, 0.0)


def test_loop_signal_names_come_from_the_signal_module():
    assert loop_inputs(("north", "south")) == ["T_x", "T_y", "T_z", "Cm_north", "Cm_south"]
    assert loop_outputs(("north",)) == ["att_x", "att_y", "att_z", "rate_x", "rate_y", "rate_z", "theta_north",
                                        "thetad_north"]
    # the co-simulation's record: wheel torque, rotor reaction, joint torques (the input columns of _kernels/closed_loop.py)
    assert sg.cosim_inputs(("north", "south")) == ("T_wheel_x", "T_wheel_y", "T_wheel_z", "T_rotor_x", "T_rotor_y",
                                                   "T_rotor_z", "Cm_north", "Cm_south")


def test_settle_time_leaves_one_window(reference):
    _, _, _, _, budget = reference
    b = budget.with_updates(settle_s=20.0, window_s=0.1)
    assert settle_time(b, 100.0) == 20.0           # a full record: the table's settling
    assert settle_time(b, 15.0) == pytest.approx(14.9, abs=1e-12)   # stopped early: one window left after it
    assert settle_time(b, 0.05) == 0.0             # shorter than a window: nothing skipped
