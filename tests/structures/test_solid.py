"""Tests of the NGSolve quadratic-tetrahedron adapter (structures.solid) through modal analysis."""

import numpy as np
import pytest

from structures.fem import FEModelBuilder
from structures.modal import solve_modes
from structures.solid import BoxRegion, SolidError, SolidMaterial, mesh_boxes

ALU = SolidMaterial(e_pa=70e9, nu=0.3, rho_kg_m3=2700.0)


def solid_model(sm):
    b = FEModelBuilder()
    n = b.add_nodes(sm.nodes_m, 3)
    b.add_block(n, sm.K, sm.M)
    return b.build(sm.description)


def test_mass_and_rigid_modes_of_free_box():
    # A free solid has six zero-frequency modes and K annihilates rigid motions; the consistent
    # mass integrates rho over the box exactly (mass = rho * volume, reference: geometry).
    box = BoxRegion("bar", (0.0, 0.0, 0.0), (0.4, 0.1, 0.05), ALU)
    sm = mesh_boxes([box], 0.05)
    model = solid_model(sm)
    R = model.rigid_body_modes([0.1, 0.2, 0.3])
    np.testing.assert_allclose(sm.K @ R, 0.0, atol=1e-7 * abs(sm.K).max())
    D = R.T @ (sm.M @ R)
    m = ALU.rho_kg_m3 * box.volume_m3
    np.testing.assert_allclose(D[0, 0], m, rtol=1e-12)
    # inertia about the centre of mass of a box: m (b^2 + c^2) / 12 (parallel-axis back from the point)
    c = np.array([0.2, 0.05, 0.025])
    r = c - np.array([0.1, 0.2, 0.3])
    Jxx_p = m * (0.1**2 + 0.05**2) / 12.0 + m * (r[1] ** 2 + r[2] ** 2)
    np.testing.assert_allclose(D[3, 3], Jxx_p, rtol=1e-10)
    modes = solve_modes(model, 8)
    assert np.all(modes.frequencies_hz[:6] < 1e-3 * modes.frequencies_hz[6])


def test_nodal_basis_interpolates_midpoints():
    # The edge-midpoint nodes carry nodal displacements: a linear field u = A x sampled at the
    # nodes has zero strain energy only if it is rigid; a uniform stretch u_x = e x gives
    # energy E_stretch = 1/2 (lambda + 2 mu) e^2 V (uniaxial strain, Timoshenko & Goodier).
    box = BoxRegion("cube", (0.0, 0.0, 0.0), (0.2, 0.2, 0.2), ALU)
    sm = mesh_boxes([box], 0.1)
    e = 1e-4
    u = np.zeros(3 * sm.n_nodes)
    u[0::3] = e * sm.nodes_m[:, 0]
    energy = 0.5 * u @ (sm.K @ u)
    lam = ALU.e_pa * ALU.nu / ((1 + ALU.nu) * (1 - 2 * ALU.nu))
    mu = ALU.e_pa / (2 * (1 + ALU.nu))
    np.testing.assert_allclose(energy, 0.5 * (lam + 2 * mu) * e**2 * box.volume_m3, rtol=1e-9)


def test_slender_bar_cantilever_against_euler_bernoulli():
    # Reference: cantilever Euler-Bernoulli beam, beta_n L = 1.8751, 4.6941, 7.8548
    # (Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1); solid within 2 %.
    L, a = 1.0, 0.025
    sm = mesh_boxes([BoxRegion("bar", (0.0, -a / 2, -a / 2), (L, a / 2, a / 2), ALU)], 0.025)
    model = solid_model(sm)
    modes = solve_modes(model, 8, clamped_nodes=sm.nodes_on_plane(0, 0.0))
    w = modes.omega_rad_s
    inertia = a**4 / 12.0
    ref = np.array([1.8751, 4.6941, 7.8548]) ** 2 * np.sqrt(ALU.e_pa * inertia / (ALU.rho_kg_m3 * a * a * L**4))
    # square section: each bending frequency appears twice (y and z)
    got = np.array([w[0:2].mean(), w[2:4].mean()])
    np.testing.assert_allclose(w[0:2], ref[0], rtol=0.02)
    np.testing.assert_allclose(w[2:4], ref[1], rtol=0.02)
    third = w[np.argmin(np.abs(w - ref[2]))]
    np.testing.assert_allclose(third, ref[2], rtol=0.02)
    assert got[1] > got[0]


PANEL = SolidMaterial(e_pa=10.4e9, nu=0.3, rho_kg_m3=222.0)
LEISSA = np.array([3.492, 8.525, 21.43])  # Leissa, Vibration of Plates (NASA SP-160, 1969), ch. 4, C-F-F-F square plate, nu = 0.3


def plate_lambdas(maxh: float, a: float = 1.0, h: float = 0.025) -> np.ndarray:
    sm = mesh_boxes([BoxRegion("plate", (0.0, 0.0, -h / 2), (a, a, h / 2), PANEL)], maxh)
    modes = solve_modes(solid_model(sm), 3, clamped_nodes=sm.nodes_on_plane(1, 0.0))
    D = PANEL.e_pa * h**3 / (12 * (1 - PANEL.nu**2))
    return modes.omega_rad_s * a**2 * np.sqrt(PANEL.rho_kg_m3 * h / D)


def test_cantilever_square_plate_leissa():
    # Reference: Leissa (1969), cantilever square plate, omega a^2 sqrt(rho h / D) = 3.492, 8.525, 21.43.
    # Mesh of the reference wing panels' thickness (25 mm) at the reference-case size class: within 3 %.
    np.testing.assert_allclose(plate_lambdas(0.1), LEISSA, rtol=0.03)


def test_thin_plate_does_not_lock():
    # Locking check: with quadratic tetrahedra the error must fall as the in-plane size shrinks at
    # a fixed single-layer thickness (element aspect ratio 10 -> 4), and stay bounded (< 15 %) even
    # at aspect ratio 10 (a locking element would be several times too stiff). Reference: Leissa.
    coarse = np.abs(plate_lambdas(0.25) / LEISSA - 1.0)
    fine = np.abs(plate_lambdas(0.1) / LEISSA - 1.0)
    assert np.all(coarse < 0.15)
    assert np.all(fine < coarse)


def test_regions_and_bad_input():
    soft = SolidMaterial(1e9, 0.3, 1000.0)
    sm = mesh_boxes([BoxRegion("a", (0, 0, 0), (0.1, 0.1, 0.1), ALU), BoxRegion("b", (0.1, 0, 0), (0.2, 0.1, 0.1), soft)], 0.05)
    assert set(sm.regions) == {"a", "b"}
    # per-region density: mass = sum rho_i V_i (reference: geometry)
    np.testing.assert_allclose(sm.M.sum() / 3.0, (2700.0 + 1000.0) * 1e-3, rtol=1e-12)
    with pytest.raises(SolidError, match="nu"):
        SolidMaterial(1e9, 0.5, 1.0)
    with pytest.raises(SolidError, match="max_m"):
        BoxRegion("c", (0, 0, 0), (0.1, -0.1, 0.1), ALU)
    with pytest.raises(SolidError, match="maxh_m"):
        mesh_boxes([BoxRegion("c", (0, 0, 0), (0.1, 0.1, 0.1), ALU)], 0.0)


def test_the_sparse_cholesky_gives_the_same_bits_in_every_call():
    # NGSolve's sparse Cholesky on its default threads changes the last digits of the solution
    # from one factorisation to the next (seen on this 27 000-DOF 3D Laplacian and on a wing),
    # which made two builds of the reduced models differ by about 2e-8 in their frequencies;
    # on one thread (cholesky_solver) every call gives the same bits, and the solution solves
    # the system (checked against SuperLU), and NGSolve's thread setting is left as it was
    import hashlib

    import ngsolve as ngs
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from structures.solid import cholesky_solver

    n1 = 30
    eye = sp.identity(n1)
    d = sp.diags([-1.0, 2.0001, -1.0], [-1, 0, 1], shape=(n1, n1))
    a = (sp.kron(sp.kron(d, eye), eye) + sp.kron(sp.kron(eye, d), eye) + sp.kron(sp.kron(eye, eye), d)).tocsc()
    b = np.random.default_rng(1).standard_normal(a.shape[0])
    before = ngs.ngsglobals.numthreads
    xs = [cholesky_solver(a)(b) for _ in range(3)]
    assert len({hashlib.sha1(x.tobytes()).hexdigest() for x in xs}) == 1
    assert ngs.ngsglobals.numthreads == before
    ref = spla.splu(a).solve(b)
    assert np.abs(xs[0] - ref).max() <= 1e-10 * np.abs(ref).max()
