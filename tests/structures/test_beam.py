"""Tests of the 3D frame beam element (structures.beam)."""

import numpy as np
import pytest
import scipy.linalg as la
from hypothesis import given, settings
from hypothesis import strategies as st

from structures.beam import BeamError, BeamSection, assemble_frame, element_matrices, point_mass_matrix, spring_matrix
from structures.hybrid import skew

SECTION = BeamSection(area_m2=1e-3, iy_m4=2e-7, iz_m4=5e-7, j_m4=3e-7, e_pa=70e9, g_pa=26e9, rho_kg_m3=2700.0)
vec3 = st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3).map(np.array)


def rigid_modes(nodes: np.ndarray) -> np.ndarray:
    """(6n, 6) rigid-body motions about the origin: u = t + theta x r, rotation = theta."""
    R = np.zeros((6 * len(nodes), 6))
    for i, x in enumerate(nodes):
        R[6 * i : 6 * i + 3, :3] = np.eye(3)
        R[6 * i : 6 * i + 3, 3:] = -skew(x)
        R[6 * i + 3 : 6 * i + 6, 3:] = np.eye(3)
    return R


SHEAR = BeamSection(1e-3, 2e-7, 5e-7, 3e-7, 70e9, 26e9, 2700.0, shear_area_y_m2=8e-4, shear_area_z_m2=6e-4)


@settings(max_examples=40, deadline=None)
@given(xa=vec3, d=vec3, v=vec3, shear=st.booleans())
def test_rigid_motion_is_strain_free_and_mass_exact(xa, d, v, shear):
    # Invariant: a rigid-body motion produces no elastic force, and the consistent mass
    # reproduces the element's exact rigid-body mass matrix (mass m = rho A L at the midpoint).
    L = np.linalg.norm(d)
    ex = d / max(L, 1e-12)
    if L < 0.1 or np.linalg.norm(np.cross(ex, v)) < 0.1:
        return
    xb = xa + d
    K, M = element_matrices(xa, xb, v, SHEAR if shear else SECTION)
    R = rigid_modes(np.vstack([xa, xb]))
    scale = np.abs(K).max()
    np.testing.assert_allclose(K @ R, 0.0, atol=1e-9 * scale)
    m = SECTION.rho_kg_m3 * SECTION.area_m2 * L
    D = R.T @ M @ R
    np.testing.assert_allclose(D[:3, :3], m * np.eye(3), rtol=1e-12, atol=1e-12 * m)
    # centre of mass at the midpoint: D[3:, :3] = m skew(c) (structures.hybrid convention)
    np.testing.assert_allclose(D[3:, :3], m * skew((xa + xb) / 2), rtol=1e-10, atol=1e-10 * m * 10)
    np.testing.assert_allclose(K, K.T, rtol=0, atol=1e-9 * scale)


def cantilever_frequencies(n_el: int, axis: np.ndarray, v: np.ndarray, lumped: bool = False) -> np.ndarray:
    length = 2.0
    nodes = np.outer(np.linspace(0.0, length, n_el + 1), axis)
    elems = np.c_[np.arange(n_el), np.arange(1, n_el + 1)]
    fm = assemble_frame(nodes, elems, SECTION, v, lumped=lumped)
    free = np.arange(6, 6 * (n_el + 1))
    K = fm.K.toarray()[np.ix_(free, free)]
    M = fm.M.toarray()[np.ix_(free, free)]
    # K is positive definite once clamped; solve M x = (1/omega^2) K x so a singular lumped M is fine
    lam = la.eigh(M, K, eigvals_only=True)
    return np.sort(1.0 / np.sqrt(lam[lam > 1e-14 * lam.max()]))


@pytest.mark.parametrize("axis", [np.array([1.0, 0, 0]), np.array([0, 1.0, 1.0]) / np.sqrt(2)])
def test_cantilever_euler_bernoulli(axis):
    # Reference: cantilever Euler-Bernoulli beam, omega_n = (beta_n L)^2 sqrt(EI / (rho A L^4)),
    # beta_n L = 1.8751, 4.6941, 7.8548 (Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1).
    v = np.cross(axis, [0.3, 0.2, 1.0])
    w = cantilever_frequencies(10, axis, v)
    L = 2.0
    mA = SECTION.rho_kg_m3 * SECTION.area_m2
    betas = np.array([1.8751, 4.6941, 7.8548])
    for inertia in (SECTION.iy_m4, SECTION.iz_m4):
        ref = betas**2 * np.sqrt(SECTION.e_pa * inertia / (mA * L**4))
        got = np.array([w[np.argmin(np.abs(w - r))] for r in ref])
        np.testing.assert_allclose(got, ref, rtol=5e-3)
    # torsion: omega_1 = pi/2 sqrt(G J / (rho Ip L^2)) (Blevins, Formulas for Natural Frequency and Mode Shape: torsion of a fixed-free uniform shaft)
    ref_t = np.pi / 2 * np.sqrt(SECTION.g_pa * SECTION.j_m4 / (SECTION.rho_kg_m3 * SECTION.polar_m4 * L**2))
    np.testing.assert_allclose(w[np.argmin(np.abs(w - ref_t))], ref_t, rtol=5e-3)
    # axial: omega_1 = pi/2 sqrt(E / rho) / L
    ref_a = np.pi / 2 * np.sqrt(SECTION.e_pa / SECTION.rho_kg_m3) / L
    np.testing.assert_allclose(w[np.argmin(np.abs(w - ref_a))], ref_a, rtol=5e-3)


def test_lumped_mass_converges_to_first_frequency():
    # Reference: beta_1 L = 1.8751 (Blevins table 8-1); lumped mass converges from above/below at O(h^2).
    axis = np.array([1.0, 0, 0])
    w = cantilever_frequencies(40, axis, [0, 1.0, 0], lumped=True)
    ref = 1.8751**2 * np.sqrt(SECTION.e_pa * SECTION.iy_m4 / (SECTION.rho_kg_m3 * SECTION.area_m2 * 2.0**4))
    np.testing.assert_allclose(w[0], ref, rtol=5e-3)


def test_orientation_vector_selects_plane():
    # Iz (Nastran I1) acts in the plane of x_e and v: with v along y, bending along y uses Iz.
    nodes = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    fm = assemble_frame(nodes, [[0, 1]], SECTION, [0.0, 1.0, 0.0])
    K = fm.K.toarray()
    # tip transverse stiffness of a guided-free element: 12 EI / L^3 (Przemieniecki Eq. 5.116)
    np.testing.assert_allclose(K[7, 7], 12 * SECTION.e_pa * SECTION.iz_m4, rtol=1e-12)
    np.testing.assert_allclose(K[8, 8], 12 * SECTION.e_pa * SECTION.iy_m4, rtol=1e-12)


def test_tube_section_formulas():
    # Circular tube: A = pi/4 (D^2 - d^2), I = pi/64 (D^4 - d^4), J = 2 I (exact formulas for a circular tube)
    s = BeamSection.tube(0.08, 0.002, 120e9, 45e9, 1600.0)
    np.testing.assert_allclose(s.area_m2, np.pi / 4 * (0.08**2 - 0.076**2), rtol=1e-12)
    np.testing.assert_allclose(s.iy_m4, np.pi / 64 * (0.08**4 - 0.076**4), rtol=1e-12)
    np.testing.assert_allclose(s.j_m4, 2 * s.iz_m4, rtol=1e-12)


def test_point_mass_and_spring():
    # CONM2-like: rigid-body mass about the node, compared with the parallel-axis theorem.
    J = np.diag([1.0, 2.0, 3.0])
    c = np.array([0.5, 0.0, 0.0])
    D = point_mass_matrix(4.0, c, J)
    np.testing.assert_allclose(D[4, 4], 2.0 + 4.0 * 0.25, rtol=1e-12)  # J_yy + m x^2
    np.testing.assert_allclose(D[3, 3], 1.0, rtol=1e-12)
    k = spring_matrix([1, 2, 3, 4, 5, 6])
    np.testing.assert_allclose(k @ np.r_[np.ones(6), np.ones(6)], 0.0, atol=1e-12)
    np.testing.assert_allclose(np.diag(k)[:6], [1, 2, 3, 4, 5, 6], rtol=1e-12)


def test_bad_input_is_named():
    with pytest.raises(BeamError, match="parallel"):
        element_matrices([0, 0, 0], [1, 0, 0], [2, 0, 0], SECTION)
    with pytest.raises(BeamError, match="e_pa"):
        BeamSection(1e-3, 1e-7, 1e-7, 1e-7, -1.0, 1e9, 1.0)
    with pytest.raises(BeamError, match="wall_m"):
        BeamSection.tube(0.05, 0.03, 1e9, 1e9, 1.0)
    with pytest.raises(BeamError, match="outside"):
        assemble_frame(np.zeros((2, 3)), [[0, 2]], SECTION, [0, 1, 0])


def test_shear_deformable_tip_deflection():
    # Timoshenko cantilever under a tip load P: delta = P L^3 / (3 E I) + P L / (G A_s)
    # (Timoshenko & Gere, Mechanics of Materials, sec. 9.11); one element is exact for it.
    s = BeamSection(1e-3, 2e-7, 5e-7, 3e-7, 70e9, 26e9, 2700.0, shear_area_y_m2=8e-4, shear_area_z_m2=6e-4)
    L, P = 0.3, 100.0
    for dof, inertia, a_s in ((7, s.iz_m4, 8e-4), (8, s.iy_m4, 6e-4)):
        K = assemble_frame(np.array([[0.0, 0, 0], [L, 0, 0]]), [[0, 1]], s, [0, 1.0, 0]).K.toarray()[6:, 6:]
        f = np.zeros(6)
        f[dof - 6] = P
        u = np.linalg.solve(K, f)
        ref = P * L**3 / (3 * s.e_pa * inertia) + P * L / (s.g_pa * a_s)
        np.testing.assert_allclose(u[dof - 6], ref, rtol=1e-10)
    # without shear areas the Euler-Bernoulli value P L^3 / (3 E I)
    K = assemble_frame(np.array([[0.0, 0, 0], [L, 0, 0]]), [[0, 1]], SECTION, [0, 1.0, 0]).K.toarray()[6:, 6:]
    f = np.zeros(6)
    f[1] = P
    np.testing.assert_allclose(np.linalg.solve(K, f)[1], P * L**3 / (3 * SECTION.e_pa * SECTION.iz_m4), rtol=1e-10)
