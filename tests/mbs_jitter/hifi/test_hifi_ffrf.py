"""FFRF invariants: the hybrid-model mapping against Exudyn's own formulas on a point-mass body."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from mbs_jitter.hifi.ffrf import invariants_from_hybrid, invariants_from_mesh
from structures.hybrid import CantileverHybridModel, ModeShapes, skew


def _point_body(seed: int, n: int = 7, n_modes: int = 3):
    """Point masses with a random stiffness; cantilever-like modes mass-normalised (a 3-DOF-per-node 'mesh')."""
    rng = np.random.default_rng(seed)
    x = rng.normal(size=(n, 3)) + np.array([0.0, 2.0, 0.0])
    m = rng.uniform(0.5, 2.0, n)
    M = sp.diags(np.repeat(m, 3)).tocsr()
    A = rng.normal(size=(3 * n, 3 * n))
    K = sp.csr_matrix(A @ A.T + 3 * n * np.eye(3 * n))
    # generalised eigenvectors (M-orthonormal) of the full set, keep the first n_modes
    Mi = np.diag(1.0 / np.sqrt(np.repeat(m, 3)))
    w2, V = np.linalg.eigh(Mi @ K.toarray() @ Mi)
    Psi = (Mi @ V)[:, :n_modes]
    return x, m, M, K, Psi, np.sqrt(w2[:n_modes])


def _rigid_modes(x):
    """R_P (3n x 6): translations, then rotations about P (u = theta x x = -skew(x) theta)."""
    return np.vstack([np.hstack([np.eye(3), -skew(xi)]) for xi in x])


def test_mesh_invariants_equal_exudyn_formulas():
    # reference: exudyn.FEM.ObjectFFRFreducedOrderInterface (Zwoelfer and Gerstmayr's invariants)
    from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface

    x, m, M, K, Psi, _ = _point_body(3)
    fem = FEMinterface()
    fem.nodes = {"Position": x}
    fem.massMatrix = M
    fem.stiffnessMatrix = K
    fem.modeBasis = {"matrix": Psi, "type": "NormalModes"}
    fem.postProcessingModes = {}
    ref = ObjectFFRFreducedOrderInterface(fem)
    inv = invariants_from_mesh("body", x, M, K, Psi, zeta=0.01)
    for mine, theirs in [
        (inv.mass_kg, ref.totalMass), (inv.com_m, ref.chiU), (inv.inertia_P_kg_m2, ref.inertiaLocal),
        (inv.m_phit_psi, ref.mPhitTPsi), (inv.m_xref_tilde_psi, ref.mXRefTildePsi),
        (inv.m_psi_tilde_psi, ref.mPsiTildePsi), (inv.m_psi_tilde_psi_tilde, ref.mPsiTildePsiTilde),
        (inv.m_phit_psi_tilde, ref.mPhitTPsiTilde), (inv.m_xref_tilde_psi_tilde, ref.mXRefTildePsiTilde),
        (inv.mode_stiffness, ref.stiffnessMatrixReduced),
    ]:
        np.testing.assert_allclose(mine, theirs, rtol=1e-10, atol=1e-10)


def test_hybrid_invariants_are_the_mesh_invariants_to_first_order():
    # D_P = R^T M R and L_P = (Psi^T M R)^T (structures/hybrid.py convention) must give the mesh's
    # zeroth- and first-order invariants exactly
    x, m, M, K, Psi, w = _point_body(5)
    R = _rigid_modes(x)
    D = R.T @ M @ R
    L = (Psi.T @ (M @ R)).T
    shapes = ModeShapes(x, np.transpose(Psi.reshape(len(x), 3, -1), (2, 0, 1)))
    h = CantileverHybridModel("body", 0.5 * (D + D.T), L, w, np.full(len(w), 0.01), shapes=shapes)
    a = invariants_from_hybrid(h)
    b = invariants_from_mesh("body", x, M, K, Psi, zeta=0.01)
    for f in ("mass_kg", "com_m", "inertia_P_kg_m2", "m_phit_psi", "m_xref_tilde_psi", "mode_stiffness",
              "mode_damping", "mode_basis"):
        np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=1e-9, atol=1e-9, err_msg=f)
    assert not a.second_order_exact and b.second_order_exact
    assert np.all(a.m_psi_tilde_psi_tilde == 0.0)
    assert any("second order" in s for s in a.assumptions)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000), n_modes=st.integers(1, 6))
def test_hybrid_round_trip(seed, n_modes):
    # invariant: D_P and L_P are recovered from the FFRF invariants (property of the mapping)
    from helpers_models import random_hybrid

    rng = np.random.default_rng(seed)
    h = random_hybrid("w", n_modes, rng.uniform(5, 100), rng.normal(size=3), np.diag(rng.uniform(1, 50, 3)), rng)
    inv = invariants_from_hybrid(h)
    np.testing.assert_allclose(inv.rigid_mass_matrix(), h.D_P, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(inv.participation(), h.L_P, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.diag(inv.mode_stiffness), h.omega_rad_s**2, rtol=1e-12)
    np.testing.assert_allclose(np.diag(inv.mode_damping), 2 * h.zeta * h.omega_rad_s, rtol=1e-12)
    assert inv.mode_basis.shape == (3, n_modes)  # no shapes: one output node at P


def test_mesh_basis_not_mass_normalised_refused():
    x, m, M, K, Psi, _ = _point_body(1)
    with pytest.raises(ValueError, match="mass-normalised"):
        invariants_from_mesh("body", x, M, K, 2.0 * Psi, zeta=0.0)
    with pytest.raises(ValueError, match="rows"):
        invariants_from_mesh("body", x, M, K, Psi[:-3], zeta=0.0)
