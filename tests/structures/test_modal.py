"""Tests of modal analysis, rigid links and the cantilever hybrid reduction (structures.modal, structures.fem)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from structures.beam import BeamSection
from structures.fem import FEModelBuilder, FEModelError
from structures.hybrid import CantileverHybridModel, rigid_mass_matrix
from structures.modal import EffectiveMassWarning, ModalError, cantilever_hybrid, normalise_modes, solve_modes

TUBE = BeamSection.tube(0.05, 0.002, 70e9, 26e9, 2700.0)


def boom(n_el: int = 10, tip_mass: float = 15.0, lumped: bool = False):
    b = FEModelBuilder()
    x = np.linspace(0.0, 1.5, n_el + 1)
    n = b.add_nodes(np.c_[x, np.zeros_like(x), np.zeros_like(x)], 6)
    b.add_frame(n, np.c_[n[:-1], n[1:]], TUBE, [0, 0, 1], lumped=lumped)
    if tip_mass:
        b.add_point_mass(int(n[-1]), tip_mass, (0, 0, 0), np.diag([1.35, 1.35, 2.7]))
    return b.build("boom")


def test_free_free_beam_has_six_rigid_modes_and_known_elastic_ones():
    # Free-free Euler-Bernoulli beam: beta_1 L = 4.7300 (Blevins, table 8-1); six rigid modes at 0.
    model = boom(20, tip_mass=0.0)
    modes = solve_modes(model, 8)
    np.testing.assert_allclose(modes.omega_rad_s[:6], 0.0, atol=1e-6)
    ref = 4.7300**2 * np.sqrt(TUBE.e_pa * TUBE.iy_m4 / (TUBE.mass_per_length_kg_m * 1.5**4))
    np.testing.assert_allclose(modes.omega_rad_s[6:8], ref, rtol=5e-3)


def test_modes_are_mass_normalised_with_deterministic_sign():
    model = boom()
    modes = solve_modes(model, 6, clamped_nodes=[0])
    gm = modes.phi.T @ (model.M @ modes.phi)
    np.testing.assert_allclose(gm, np.eye(6), atol=1e-9)
    idx = np.argmax(np.abs(modes.phi), axis=0)
    assert np.all(modes.phi[idx, np.arange(6)] > 0)
    # normalising again changes nothing (the convention is a fixed point)
    np.testing.assert_allclose(normalise_modes(modes.phi, model.M), modes.phi, rtol=1e-12, atol=1e-14)
    # clamped DOFs are exactly zero
    np.testing.assert_array_equal(modes.phi[:6], 0.0)


def test_hybrid_mass_properties_and_psd_residual():
    # D_P of the boom plus reflector against the hand calculation (structures.hybrid.rigid_mass_matrix):
    # tube m_b = rho A L with centre at L/2; reflector 15 kg at L with diag(1.35, 1.35, 2.7) kg m^2.
    h = cantilever_hybrid(boom(), 0, "antenna", 0.005, n_modes=10)
    mb = TUBE.mass_per_length_kg_m * 1.5
    Jb = np.diag([TUBE.rho_kg_m3 * TUBE.polar_m4 * 1.5, mb * 1.5**2 / 12, mb * 1.5**2 / 12])
    D_ref = rigid_mass_matrix(mb, [0.75, 0, 0], Jb) + rigid_mass_matrix(15.0, [1.5, 0, 0], np.diag([1.35, 1.35, 2.7]))
    # (the consistent beam mass integrates the rigid motion exactly: rho Ip L about the axis, m L^2 / 12 across)
    np.testing.assert_allclose(h.D_P, D_ref, rtol=1e-10, atol=1e-10)
    assert np.linalg.eigvalsh(h.residual_mass).min() > -1e-9 * np.abs(h.D_P).max()
    np.testing.assert_allclose(h.zeta, 0.005, rtol=0)


@settings(max_examples=15, deadline=None)
@given(masses=st.lists(st.floats(0.5, 20.0), min_size=2, max_size=5),
       ks=st.lists(st.floats(1e3, 1e6), min_size=5, max_size=5))
def test_effective_masses_of_all_modes_sum_to_rigid_mass(masses, ks):
    # Invariant (modal completeness, e.g. Geradin & Rixen, Mechanical Vibrations, sec. 2.8):
    # with all cantilever modes, sum_i l_i l_i^T = D_P - (M_PP - M_Pf M_ff^-1 M_fP); with
    # no mass on P itself (point masses on springs) this is D_P exactly.
    b = FEModelBuilder()
    n = len(masses)
    nodes = b.add_nodes(np.c_[np.arange(n + 1) * 0.3, np.zeros(n + 1), np.zeros(n + 1)], 6)
    for i in range(n):
        b.add_spring(int(nodes[i]), int(nodes[i + 1]), [ks[i % 5]] * 3 + [ks[(i + 1) % 5]] * 3)
        b.add_point_mass(int(nodes[i + 1]), masses[i], (0.05, 0.02, -0.01), np.diag([0.1, 0.2, 0.3]) * masses[i])
    model = b.build("chain")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EffectiveMassWarning)
        h = cantilever_hybrid(model, 0, "chain", 0.0, n_modes=6 * n - 2, with_shapes=False)
    # the two highest modes are missing from eigsh (it needs k < n): complete them with a dense solve
    import scipy.linalg as la

    free = np.arange(6, 6 * (n + 1))
    K, M = model.K.toarray()[np.ix_(free, free)], model.M.toarray()[np.ix_(free, free)]
    w2, V = la.eigh(K, M)
    R = model.rigid_body_modes(model.nodes_m[0])
    L_all = (V.T @ (model.M.toarray()[free] @ R)).T
    np.testing.assert_allclose(L_all @ L_all.T, h.D_P, rtol=1e-7, atol=1e-7 * np.abs(h.D_P).max())
    # the sparse solution agrees with the dense one on the modes it returns
    np.testing.assert_allclose(h.omega_rad_s, np.sqrt(w2[: h.n_modes]), rtol=1e-6)


def test_rigid_link_reproduces_an_offset_point_mass():
    # RBE2 check: a 3-DOF node carrying mass m at offset r, slaved to the tip, is the same as a
    # CONM2 with offset r at the tip (both give rigid_mass_matrix(m, r, 0) at the tip).
    def model(linked: bool):
        b = FEModelBuilder()
        x = np.linspace(0.0, 1.5, 11)
        n = b.add_nodes(np.c_[x, np.zeros(11), np.zeros(11)], 6)
        b.add_frame(n, np.c_[n[:-1], n[1:]], TUBE, [0, 0, 1])
        if linked:
            s = b.add_nodes([[1.5, 0.2, 0.3]], 3)
            b.add_block(s, None, np.eye(3) * 5.0)
            b.add_rigid_link(int(n[-1]), s)
        else:
            b.add_point_mass(int(n[-1]), 5.0, (0.0, 0.2, 0.3))
        return b.build("tip")

    a = solve_modes(model(True), 6, clamped_nodes=[0]).omega_rad_s
    c = solve_modes(model(False), 6, clamped_nodes=[0]).omega_rad_s
    np.testing.assert_allclose(a, c, rtol=1e-9)


def test_effective_mass_warning_and_completion():
    # Two bending modes only: the axial (x) and torsion (rx) directions have no effective mass.
    model = boom()
    with pytest.warns(EffectiveMassWarning, match="x"):
        h = cantilever_hybrid(model, 0, "antenna", 0.005, n_modes=2)
    assert h.effective_mass_fraction()[0] < 0.9
    with warnings.catch_warnings():
        warnings.simplefilter("error", EffectiveMassWarning)
        full = cantilever_hybrid(model, 0, "antenna", 0.005, n_modes=2, min_effective_mass_fraction=0.9)
    assert np.all(full.effective_mass_fraction() >= 0.9)


def test_errors_are_named():
    model = boom()
    with pytest.raises(ModalError, match="n_modes"):
        solve_modes(model, 0)
    b = FEModelBuilder()
    n = b.add_nodes([[0, 0, 0]], 3)
    with pytest.raises(FEModelError, match="6-DOF"):
        b.add_point_mass(int(n[0]), 1.0)
    with pytest.raises(FEModelError, match="ndof"):
        b.add_nodes([[0, 0, 0]], 4)
    assert isinstance(cantilever_hybrid(model, 0, "antenna", 0.005, n_modes=10), CantileverHybridModel)
