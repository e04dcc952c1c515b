"""Physics checks of the linear spacecraft model, each citing its source."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mbs_jitter import hybrid_assembly, linear, sdt
from mbs_jitter.scenario import build_spacecraft, load_scenario
from mbs_jitter.spacecraft import Appendage, RevoluteJoint, RigidHub, Spacecraft
from structures.hybrid import CantileverHybridModel, rigid_mass_matrix, skew

from helpers_models import EXAMPLE, asymmetric_spacecraft, random_hybrid


def _no_modes(sc: Spacecraft) -> Spacecraft:
    from dataclasses import replace

    apps = tuple(replace(a, modal=a.modal.truncated(0)) for a in sc.appendages)
    return replace(sc, appendages=apps)


def test_rigid_limit_mass_properties_exact():
    """No modes kept: total mass, centre of mass and inertia (Huygens-Steiner) are exact."""
    sc = _no_modes(asymmetric_spacecraft(tilt_rad=0.61))
    m_tot = sc.hub.mass_kg
    first = sc.hub.mass_kg * sc.hub.com_m
    parts = [(sc.hub.mass_kg, sc.hub.com_m, sc.hub.inertia_kg_m2)]
    for a in sc.appendages:
        T = a.frame_rotation()
        m = a.modal.mass_kg
        S = a.modal.D_P[3:, :3] / m  # skew(c) in Ra
        c_a = np.array([S[2, 1], S[0, 2], S[1, 0]])
        J_P = a.modal.D_P[3:, 3:]
        J_G = J_P + m * skew(c_a) @ skew(c_a)
        c_b = a.attachment_m + T @ c_a
        parts.append((m, c_b, T @ J_G @ T.T))
        m_tot += m
        first = first + m * c_b
    com = first / m_tot
    J = np.zeros((3, 3))
    for m, c, Jg in parts:
        d = c - com
        J += Jg + m * (d @ d * np.eye(3) - np.outer(d, d))  # parallel-axis theorem
    mp = sc.mass_properties()
    assert mp.mass_kg == pytest.approx(m_tot, rel=1e-14)
    np.testing.assert_allclose(mp.com_m, com, rtol=0, atol=1e-13)
    np.testing.assert_allclose(mp.inertia_com_kg_m2, J, rtol=1e-12, atol=1e-9)
    # and the inverse model is the inverse rigid mass at the centre of mass (Newton-Euler)
    inv = linear.inverse_model(sc, positions=False)
    assert inv.nstates == 0
    D = np.asarray(inv.D)[:6, :6]
    Minv = np.zeros((6, 6))
    Minv[:3, :3] = np.eye(3) / m_tot
    Minv[3:, 3:] = np.linalg.inv(J)
    # with free joints the joint inertias relieve the hub: compare the locked spacecraft
    inv_locked = linear.inverse_model(sc.locked(), positions=False)
    np.testing.assert_allclose(np.asarray(inv_locked.D), Minv, rtol=1e-10, atol=1e-14)
    assert D.shape == (6, 6)


def test_reference_case_symmetry():
    """Two identical wings mounted opposite: the centre of mass has no y component (symmetry)."""
    sc = build_spacecraft(load_scenario(), tilt_deg=23.0)
    assert abs(sc.mass_properties().com_m[1]) < 1e-12


def test_heavy_hub_gives_cantilever_frequencies():
    """A hub much heavier than its appendages clamps them: the locked frequencies tend to the
    cantilever frequencies (Sanfedino et al. 2017, Eq. 3 with a_P = w_dot = 0)."""
    base = asymmetric_spacecraft()
    heavy = Spacecraft(RigidHub(1e12, np.diag([1e13, 1.1e13, 0.9e13])), base.appendages, name="heavy")
    f_locked = hybrid_assembly.flexible_frequencies_hz(heavy, locked=True)
    f_cant = np.sort(np.concatenate([a.modal.omega_rad_s for a in base.appendages])) / (2 * np.pi)
    np.testing.assert_allclose(f_locked, f_cant, rtol=1e-8)
    assert np.all(hybrid_assembly.flexible_frequencies_hz(base, locked=True)[:3] > f_cant[:3] * (1 - 1e-12))


def test_joint_torque_to_angle_zeros_are_cantilever_frequencies():
    """With a heavy hub, C_m -> theta_ddot has the cantilever frequencies of that wing as zeros
    (the zeros of a collocated torque/angle channel are the frequencies with the joint held)."""
    base = asymmetric_spacecraft()
    heavy = Spacecraft(RigidHub(1e12, np.diag([1e13, 1.1e13, 0.9e13])), base.appendages, name="heavy")
    inv = linear.inverse_model(heavy, positions=False)
    ch = inv[["thetadd_north"], ["Cm_north"]]
    z = ch.zeros()
    w_z = np.sort(np.abs(z[np.imag(z) > 0]))
    w_c = np.sort(heavy.appendage("north").modal.omega_rad_s)
    # each cantilever frequency of the driven wing is a zero of the channel ...
    for w in w_c:
        assert np.min(np.abs(w_z - w)) < 1e-6 * w
    # ... and every other zero cancels a pole: the modes of the other appendages, which the
    # heavy hub decouples from the driven wing (south pinned on its free joint, antenna clamped)
    others = sum(a.modal.n_modes for a in heavy.appendages if a.name != "north")
    rest = [w for w in w_z if np.min(np.abs(w_c - w)) > 1e-6 * w]
    assert len(rest) == others
    w_p = np.abs(inv.poles())
    for w in rest:
        assert np.min(np.abs(w_p - w)) < 1e-6 * w


def test_two_dof_closed_form():
    """Hub + one appendage with one mode, translation only, by hand:
    (m_t) a + l eta_dd = F, eta_dd + 2 z w eta_d + w^2 eta = -l a  =>
    a/F = (s^2 + 2 z w s + w^2) / ((m_t - l^2) s^2 + m_t (2 z w s + w^2)),
    and the free-floating frequency w sqrt(m_t / (m_t - l^2))."""
    m_b, m_a, l, w, z = 100.0, 20.0, 3.0, 2 * np.pi * 1.7, 0.02
    D = rigid_mass_matrix(m_a, [0.0, 0.0, 0.0], np.diag([1.0, 1.0, 1.0]))
    L = np.array([[l, 0, 0, 0, 0, 0]]).T
    app = Appendage(CantileverHybridModel("a", D, L, [w], [z]), [0.0, 0.0, 0.0])
    sc = Spacecraft(RigidHub(m_b, np.diag([10.0, 10.0, 10.0])), (app,))
    inv = linear.inverse_model(sc, positions=False)
    s = 1j * np.logspace(-1, 2, 50)
    m_t = m_a + m_b
    ref = (s**2 + 2 * z * w * s + w**2) / ((m_t - l**2) * s**2 + m_t * (2 * z * w * s + w**2))
    g = linear.frequency_response(inv, np.imag(s), ["F_x"], ["a_x"])[:, 0, 0]
    np.testing.assert_allclose(g, ref, rtol=1e-12)
    f = hybrid_assembly.flexible_frequencies_hz(sc, locked=True)
    np.testing.assert_allclose(f, [w * np.sqrt(m_t / (m_t - l**2)) / (2 * np.pi)], rtol=1e-12)


def test_direct_model_limits():
    """M_P(0) = D_P and M_P(inf) = D_P - L_P L_P^T (Sanfedino et al. 2017, after Eq. 3)."""
    m = random_hybrid("x", 4, 50.0, [0.1, 3.0, 0.0], np.diag([100.0, 10.0, 110.0]), np.random.default_rng(3))
    M = sdt.direct_model(m)
    np.testing.assert_allclose(linear.frequency_response(M, [0.0])[0].real, m.D_P, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(np.asarray(M.D), m.residual_mass, rtol=1e-12, atol=1e-12)


def test_revolute_model_transmits_the_motor_torque():
    """The 7x7 model's joint constraint r^T T_P = C_m holds for every input and state (Eq. 4)."""
    m = random_hybrid("x", 4, 50.0, [0.1, 3.0, 0.0], np.diag([100.0, 10.0, 110.0]), np.random.default_rng(4))
    r = np.array([0.0, 0.6, 0.8])
    P = sdt.revolute_model(m, r)
    C, D = np.asarray(P.C), np.asarray(P.D)
    R = np.concatenate([np.zeros(3), r])
    np.testing.assert_allclose(R @ C[:6], 0.0, atol=1e-10)
    np.testing.assert_allclose(R @ D[:6], [0, 0, 0, 0, 0, 0, 1.0], atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(1, 8), fill=st.floats(0.05, 0.999))
def test_residual_mass_positive_semidefinite(seed, n, fill):
    """Consistent participation factors leave a positive semi-definite residual mass (paper, Eq. 3)."""
    m = random_hybrid("h", n, 30.0, [0.0, 2.0, 0.1], np.diag([40.0, 5.0, 42.0]), np.random.default_rng(seed), fill=fill)
    assert np.linalg.eigvalsh(m.residual_mass)[0] >= -1e-9 * np.max(np.abs(m.D_P))
    assert np.all(m.effective_mass_fraction() <= 1.0 + 1e-12)


def test_reference_case_residual_mass():
    sc = build_spacecraft(load_scenario())
    for a in sc.appendages:
        ev = np.linalg.eigvalsh(a.modal.residual_mass)
        assert ev[0] > 0, a.name


def test_locked_frequencies_do_not_depend_on_joint_freedom_for_rigid_antenna_only():
    """With no revolute joint, locked and free frequencies coincide (nothing to lock)."""
    sc = asymmetric_spacecraft().locked()
    np.testing.assert_allclose(hybrid_assembly.flexible_frequencies_hz(sc, locked=True),
                               hybrid_assembly.flexible_frequencies_hz(sc, locked=False), rtol=1e-12)


def test_tilt_changes_inertia_as_rotation():
    """Rigid wings: the inertia at tilt theta is the hub's plus each wing's inertia rotated by R_y(theta)
    (rigid-body kinematics); checked against the parallel-axis result at 0 and 90 deg."""
    sc0 = _no_modes(build_spacecraft(load_scenario(EXAMPLE), tilt_deg=0.0))
    sc90 = _no_modes(build_spacecraft(load_scenario(EXAMPLE), tilt_deg=90.0))
    J0 = sc0.mass_properties().inertia_com_kg_m2
    J90 = sc90.mass_properties().inertia_com_kg_m2
    # a 90 deg turn of the wings about y exchanges their x and z inertias; the yy term is unchanged
    assert J90[1, 1] == pytest.approx(J0[1, 1], rel=1e-12)
    wing = sc0.appendage("north_wing").modal
    S = wing.D_P[3:, :3] / wing.mass_kg
    c = np.array([S[2, 1], S[0, 2], S[1, 0]])
    Jg = wing.D_P[3:, 3:] + wing.mass_kg * skew(c) @ skew(c)
    dxx = 2 * (Jg[2, 2] - Jg[0, 0])  # two wings
    # the system centre of mass also moves a little with the antenna; allow for it via a loose check
    assert (J90[0, 0] - J0[0, 0]) == pytest.approx(dxx, rel=1e-3)


def test_revolute_joint_free_vs_locked_differs():
    """Freeing the drives removes the torsional stiffness of the joint: the wing torsion cantilever
    mode (locked) is replaced by a higher free-free torsion mode (no longer at the cantilever value).
    The direct-entry example's 4th wing mode is its first torsion mode (pure r_y participation)."""
    sc = build_spacecraft(load_scenario(EXAMPLE))
    assert np.flatnonzero(sc.appendage("north_wing").modal.L_P[:, 3]).tolist() == [4]
    f_tor = sc.appendage("north_wing").modal.omega_rad_s[3] / (2 * np.pi)  # the first torsion mode
    fl = hybrid_assembly.flexible_frequencies_hz(sc, locked=True)
    ff = hybrid_assembly.flexible_frequencies_hz(sc, locked=False)
    assert np.min(np.abs(fl - f_tor)) < 1e-6 * f_tor
    assert np.min(np.abs(ff - f_tor)) > 0.1 * f_tor
