"""Floating-frame (FFRF) invariants of a reduced-order flexible body, from the project's models.

Exudyn's ``ObjectFFRFreducedOrder`` (Zwoelfer and Gerstmayr, Acta Mechanica 2021, the
nodal-based FFRF with modal reduction) describes a flexible body by its mass ``m``, centre
of mass ``chi``, inertia ``Theta`` about the frame origin, modal mass and stiffness, and the
inertia invariants coupling frame and modes. With fixed-interface (cantilever) modes and the
frame origin at the interface point P, the invariants of zeroth and first order in the modal
coordinates are exactly the cantilever hybrid model's data:

    m, chi, Theta       <- D_P = [[m I, -m skew(chi)], [m skew(chi), Theta]]
    mPhitTPsi  (3 x N)  =  Phi_t^T M Psi          =  L_P[0:3]   (translational participation)
    mXRefTildePsi (3xN) =  xRefTilde^T M Psi      = -L_P[3:6]   (rotational participation)
    massMatrixReduced   =  I (mass-normalised),   stiffness diag(omega^2), damping diag(2 zeta omega)

so a body built from any :class:`~structures.hybrid.CantileverHybridModel` (solid meshes, frame
beams with rotational DOF, lumped reflectors, a Nastran run) has the very modes the linear model
uses. The second-order invariants (``mPsiTildePsi``, ``mPsiTildePsiTilde``, ``mPhitTPsiTilde``,
``mXRefTildePsiTilde``: the change of the inertia with the deformation and the gyroscopic modal
terms) need the mass distribution; from a hybrid model they are taken as zero (assumption
stated in every result), from a 3-DOF-per-node mesh they are computed exactly
(:func:`invariants_from_mesh`). They vanish in the linearisation at rest and are of the order
of ``omega q`` (rad/s times modal amplitude) in the nonlinear run.

This module is plain numpy (no engine import): the adapter in :mod:`mbs_jitter.hifi.exudyn_adapter`
hands the arrays to Exudyn.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from mbs_io import read_only
from structures.hybrid import CantileverHybridModel, skew

__all__ = ["FfrfInvariants", "invariants_from_hybrid", "invariants_from_mesh", "ZERO_SECOND_ORDER"]

#: the assumption carried by bodies built from a hybrid model
ZERO_SECOND_ORDER = ("FFRF body from the cantilever hybrid model: inertia invariants of second order in the "
                     "modal coordinates (deformation-dependent inertia, gyroscopic modal terms) taken as zero")


@dataclass(frozen=True)
class FfrfInvariants:
    """The data of one Exudyn reduced-order FFRF body, in the appendage frame Ra (origin P).

    Attributes
    ----------
    name : str
        appendage name.
    mass_kg : float
        total mass, kg.
    com_m : ndarray, shape (3,)
        centre of mass relative to P, m.
    inertia_P_kg_m2 : ndarray, shape (3, 3)
        inertia about P, kg m^2.
    mode_mass : ndarray, shape (N, N)
        reduced mass matrix (identity for mass-normalised modes), kg.
    mode_stiffness : ndarray, shape (N, N)
        reduced stiffness, N/m (diag omega^2).
    mode_damping : ndarray, shape (N, N)
        reduced damping, N s/m (diag 2 zeta omega).
    m_phit_psi : ndarray, shape (3, N)
        translational invariant ``Phi_t^T M Psi``.
    m_xref_tilde_psi : ndarray, shape (3, N)
        rotational invariant ``xRefTilde^T M Psi``.
    m_psi_tilde_psi : ndarray, shape (3N, N)
        second-order invariant.
    m_psi_tilde_psi_tilde : ndarray, shape (3N, 3N)
        second-order invariant.
    m_phit_psi_tilde : ndarray, shape (3, 3N)
        second-order invariant.
    m_xref_tilde_psi_tilde : ndarray, shape (3, 3N)
        second-order invariant.
    nodes_m : ndarray, shape (n, 3)
        output node positions in Ra, m.
    mode_basis : ndarray, shape (3n, N)
        translational mode shapes at the output nodes (node-major).
    triangles : ndarray, shape (t, 3)
        surface triangles of the output nodes (may be empty).
    second_order_exact : bool
        True when the second-order invariants come from a mass matrix.
    assumptions : tuple of str
        statements the body rests on.
    """

    name: str
    mass_kg: float
    com_m: np.ndarray
    inertia_P_kg_m2: np.ndarray
    mode_mass: np.ndarray
    mode_stiffness: np.ndarray
    mode_damping: np.ndarray
    m_phit_psi: np.ndarray
    m_xref_tilde_psi: np.ndarray
    m_psi_tilde_psi: np.ndarray
    m_psi_tilde_psi_tilde: np.ndarray
    m_phit_psi_tilde: np.ndarray
    m_xref_tilde_psi_tilde: np.ndarray
    nodes_m: np.ndarray
    mode_basis: np.ndarray
    triangles: np.ndarray
    second_order_exact: bool
    assumptions: tuple[str, ...] = ()

    @property
    def n_modes(self) -> int:
        """Number of modal coordinates N."""
        return int(self.mode_mass.shape[0])

    def rigid_mass_matrix(self) -> np.ndarray:
        """(6, 6) ``D_P`` rebuilt from mass, centre of mass and inertia about P.

        Returns
        -------
        ndarray, shape (6, 6)
            the rigid mass matrix ``D_P``.
        """
        S = skew(self.com_m)
        m = self.mass_kg
        return np.block([[m * np.eye(3), -m * S], [m * S, self.inertia_P_kg_m2]])

    def participation(self) -> np.ndarray:
        """(6, N) ``L_P`` rebuilt from the first-order invariants.

        Returns
        -------
        ndarray, shape (6, N)
            the participation factors ``L_P``.
        """
        return np.vstack([self.m_phit_psi, -self.m_xref_tilde_psi])


def invariants_from_hybrid(model: CantileverHybridModel) -> FfrfInvariants:
    """FFRF invariants of a cantilever hybrid model (second-order invariants zero).

    Parameters
    ----------
    model : CantileverHybridModel
        the cantilever hybrid model at P in Ra.

    Returns
    -------
    FfrfInvariants
        FfrfInvariants (mode shapes of ``model.shapes`` as output nodes, or one node at P).
    """
    D = np.asarray(model.D_P, float)
    m = float(D[0, 0])
    S = D[3:, 0:3] / m
    com = np.array([S[2, 1], S[0, 2], S[1, 0]])
    theta = np.array(D[3:, 3:])
    assumptions = list(model.assumptions) + [ZERO_SECOND_ORDER]
    N = model.n_modes
    w = np.asarray(model.omega_rad_s, float)
    z = np.asarray(model.zeta, float)
    L = np.asarray(model.L_P, float)
    if model.shapes is not None:
        nodes = np.asarray(model.shapes.nodes_m, float)
        basis = np.transpose(np.asarray(model.shapes.phi, float), (1, 2, 0)).reshape(-1, N)
        tri = np.asarray(model.shapes.triangles, int)
    else:
        nodes = np.zeros((1, 3))
        basis = np.zeros((3, N))
        tri = np.zeros((0, 3), int)
    n3 = 3 * N
    return FfrfInvariants(
        name=model.name, mass_kg=m, com_m=read_only(com), inertia_P_kg_m2=read_only(theta),
        mode_mass=read_only(np.eye(N)), mode_stiffness=read_only(np.diag(w**2)), mode_damping=read_only(np.diag(2 * z * w)),
        m_phit_psi=read_only(L[0:3]), m_xref_tilde_psi=read_only(-L[3:6]),
        m_psi_tilde_psi=read_only(np.zeros((n3, N))), m_psi_tilde_psi_tilde=read_only(np.zeros((n3, n3))),
        m_phit_psi_tilde=read_only(np.zeros((3, n3))), m_xref_tilde_psi_tilde=read_only(np.zeros((3, n3))),
        nodes_m=read_only(nodes), mode_basis=read_only(basis), triangles=tri, second_order_exact=False,
        assumptions=tuple(assumptions),
    )


def _stacked_skew(vectors: np.ndarray) -> np.ndarray:
    """(3n, 3) stack of skew(v_i) for v (n, 3)."""
    n = vectors.shape[0]
    out = np.zeros((n, 3, 3))
    x, y, zz = vectors[:, 0], vectors[:, 1], vectors[:, 2]
    out[:, 0, 1], out[:, 0, 2] = -zz, y
    out[:, 1, 0], out[:, 1, 2] = zz, -x
    out[:, 2, 0], out[:, 2, 1] = -y, x
    return out.reshape(3 * n, 3)


def invariants_from_mesh(name: str, nodes_m, M, K, mode_basis, zeta, triangles=None,
                         assumptions: tuple[str, ...] = ()) -> FfrfInvariants:
    """FFRF invariants of a 3-DOF-per-node mesh and a mass-normalised mode basis (all orders exact).

    Parameters
    ----------
    name : str
        body name.
    nodes_m : array_like, shape (n, 3)
        node positions in Ra (origin P), m.
    M, K : array_like, shape (3n, 3n)
        mass and stiffness matrices (node-major ux0, uy0, uz0, ux1, ...), kg and N/m.
    mode_basis : array_like, shape (3n, N)
        fixed-interface modes, mass-normalised (``Psi^T M Psi = I``).
    zeta : array_like, shape (N,)
        modal damping ratios.
    triangles : array_like, shape (t, 3), or None, optional
        surface triangles.
    assumptions : tuple of str, optional
        statements the body rests on.

    Returns
    -------
    FfrfInvariants
        FfrfInvariants with the second-order invariants of the mesh (the formulas of
        ``exudyn.FEM.ObjectFFRFreducedOrderInterface``).
    """
    x = np.asarray(nodes_m, float)
    n = x.shape[0]
    Psi = np.asarray(mode_basis, float)
    if Psi.shape[0] != 3 * n:
        raise ValueError(f"body {name!r}: mode_basis has {Psi.shape[0]} rows, expected 3 n = {3 * n}")
    M = sp.csr_matrix(M)
    K = sp.csr_matrix(K)
    N = Psi.shape[1]
    Phit = np.tile(np.eye(3), (n, 1))
    Xt = _stacked_skew(x)
    MPsi = M @ Psi
    mm = Psi.T @ MPsi
    kk = Psi.T @ (K @ Psi)
    if not np.allclose(mm, np.eye(N), atol=1e-8):
        raise ValueError(f"body {name!r}: mode_basis is not mass-normalised (max |Psi^T M Psi - I| = "
                         f"{np.abs(mm - np.eye(N)).max():.3g})")
    w = np.sqrt(np.clip(np.diag(kk), 0.0, None))
    z = np.broadcast_to(np.asarray(zeta, float), (N,))
    PsiT = np.hstack([_stacked_skew(Psi[:, j].reshape(n, 3)) for j in range(N)])  # (3n, 3N)
    MPsiT = M @ PsiT
    mass = float((Phit.T @ (M @ Phit))[0, 0])
    com = (Phit.T @ (M @ x.reshape(-1))) / mass
    theta = Xt.T @ (M @ Xt)
    return FfrfInvariants(
        name=name, mass_kg=mass, com_m=read_only(com), inertia_P_kg_m2=read_only(theta),
        mode_mass=read_only(np.eye(N)), mode_stiffness=read_only(np.diag(np.diag(kk))),
        mode_damping=read_only(np.diag(2 * z * w)),
        m_phit_psi=read_only(Phit.T @ MPsi), m_xref_tilde_psi=read_only(Xt.T @ MPsi),
        m_psi_tilde_psi=read_only(PsiT.T @ MPsi), m_psi_tilde_psi_tilde=read_only(PsiT.T @ MPsiT),
        m_phit_psi_tilde=read_only(Phit.T @ MPsiT), m_xref_tilde_psi_tilde=read_only(Xt.T @ MPsiT),
        nodes_m=read_only(x), mode_basis=read_only(Psi),
        triangles=np.zeros((0, 3), int) if triangles is None else np.asarray(triangles, int),
        second_order_exact=True, assumptions=tuple(assumptions),
    )
