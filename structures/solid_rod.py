"""Solid substitutes of the frame-beam tubes, for bodies that take 3 DOF a node (Exudyn's FFRF).

Exudyn's floating-frame bodies take translational DOF only, so the yoke tube of a wing (a
frame beam with rotations in :mod:`structures.reference`) is replaced here by an **equivalent
solid rod** meshed in quadratic tetrahedra, and the wing becomes a pure 3-DOF-a-node mesh:
rod + the very panel solid of :func:`structures.reference.wing_solid_mesh`.

**The equivalent rod.** A square section of side ``a`` with an equivalent material
``(E_eq, nu_eq, rho_eq)`` reproduces every stiffness and inertia per length of the
Euler-Bernoulli tube (Saint-Venant torsion, no warping restraint):

- ``a^2 / 12 = (r_o^2 + r_i^2) / 4`` (the same radius of gyration ``I / A``);
- ``E_eq a^2 = E A_tube`` then gives ``E_eq I_sq = E I_tube`` (bending) as well (axial);
- ``rho_eq a^2 = rho A_tube`` (mass per length; rotary inertia per length then equal too);
- ``G_eq beta a^4 = G J_tube`` with ``beta = 0.1406`` (square, Timoshenko and Goodier), i.e.
  ``nu_eq = E_eq / (2 G_eq) - 1`` (0.125 for the reference CFRP tube).

What differs: the rod's shear deformation (an Euler-Bernoulli beam has none; the solid has
that of a square section, the tube's would be twice larger) and the local deformation at the
root and at the link, both of the order of ``(a / L)^2``.

**The link to the panels.** The reference model links the yoke's tip node rigidly (RBE2) to
every node of the first panel's root face. Here the rod's tip face and the panel's root face
are separate (non-conforming) meshes in the same plane; the link is a penalty on the
difference between each panel root node's displacement and the rigid motion of the rod's tip
face (its least-squares rigid fit about the face centroid): ``K += k C^T C`` with
``C u = u_slave - R(x_slave) W u_tip``. It leaves every node and the mass matrix as they are
(the body's inertia invariants stay exact), vanishes for rigid motions (``W`` reproduces them),
and is stiff (``k`` = :data:`LINK_STIFFNESS_FACTOR` times the largest diagonal stiffness).

numpy/scipy only; the meshes come from :mod:`structures.solid` (the NGSolve adapter) through
:mod:`structures.reference`'s cache.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from mbs_io import read_only
from structures.beam import BeamError, BeamSection
from structures.solid import SolidError, SolidMaterial, SolidMesh

__all__ = ["TORSION_BETA_SQUARE", "LINK_STIFFNESS_FACTOR", "ROD_ELEMENTS_ACROSS", "EquivalentRod", "equivalent_square_rod",
           "rigid_fit_matrix", "penalty_rigid_link", "WingRodMesh", "wing_rod_mesh", "rod_mesh"]

#: Saint-Venant torsion constant of a square section, J = beta a^4 (Timoshenko and Goodier,
#: Theory of Elasticity, 3rd ed., section 109, b/a = 1: 0.1406)
TORSION_BETA_SQUARE = 0.1406
#: penalty stiffness of the rigid link, relative to the largest diagonal entry of K
LINK_STIFFNESS_FACTOR = 1e3
#: default mesh size of the rod: its side over this (reference wing: 4 gives the spacecraft's first ten
#: frequencies within 0.31 % of the beam-yoke model, 3 within 0.51 %, 5 within 0.20 %)
ROD_ELEMENTS_ACROSS = 4.0


@dataclass(frozen=True)
class EquivalentRod:
    """A square solid rod with the stiffness and inertia per length of a beam section.

    Attributes
    ----------
    side_m : float
        side of the square section, m.
    material : SolidMaterial
        the equivalent isotropic material.
    ea_N, ei_N_m2, gj_N_m2, mass_per_length_kg_m : float
        what it reproduces (of the beam section).
    description : str
        one line saying what it is.
    """

    side_m: float
    material: SolidMaterial
    ea_N: float
    ei_N_m2: float
    gj_N_m2: float
    mass_per_length_kg_m: float
    description: str


def equivalent_square_rod(section: BeamSection) -> EquivalentRod:
    """The square solid rod equivalent to a beam section of equal bending stiffnesses.

    Parameters
    ----------
    section : BeamSection
        a section with ``iy_m4 == iz_m4`` (a tube, a square, ...), no non-structural mass.

    Returns
    -------
    EquivalentRod
        the equivalent rod.

    Raises
    ------
    structures.beam.BeamError
        Unequal bending stiffnesses, a non-structural mass, or a torsion stiffness that no
        Poisson's ratio in [0, 0.5) reproduces (the ratio is named).
    """
    if not np.isclose(section.iy_m4, section.iz_m4, rtol=1e-12):
        raise BeamError(f"equivalent rod: iy_m4 = {section.iy_m4:g} and iz_m4 = {section.iz_m4:g} m^4 must be equal")
    if section.nsm_kg_m != 0.0:
        raise BeamError(f"equivalent rod: nsm_kg_m = {section.nsm_kg_m:g} kg/m must be 0")
    r_g2 = section.iy_m4 / section.area_m2
    side = float(np.sqrt(12.0 * r_g2))
    area = side**2
    e_eq = section.e_pa * section.area_m2 / area
    rho_eq = section.rho_kg_m3 * section.area_m2 / area
    gj = section.g_pa * section.j_m4
    g_eq = gj / (TORSION_BETA_SQUARE * side**4)
    nu = e_eq / (2.0 * g_eq) - 1.0
    if not 0.0 <= nu < 0.5:
        raise BeamError(f"equivalent rod: the torsion stiffness G J = {gj:g} N m^2 needs a Poisson's ratio "
                        f"{nu:.3g}, outside [0, 0.5)")
    desc = (f"equivalent square solid rod {side * 1e3:.1f} mm (E {e_eq / 1e9:.3g} GPa, nu {nu:.3f}, "
            f"rho {rho_eq:.4g} kg/m^3): EA, EI, GJ and mass per length of the beam section")
    return EquivalentRod(side, SolidMaterial(float(e_eq), float(nu), float(rho_eq)), float(section.e_pa * section.area_m2),
                         float(section.e_pa * section.iy_m4), float(gj), float(section.mass_per_length_kg_m), desc)


def rigid_fit_matrix(points_m: np.ndarray, center_m) -> np.ndarray:
    """(6, 3n) least-squares rigid motion ``(u_c, theta)`` about ``center_m`` of n points' displacements.

    ``W @ u`` minimises ``sum |u_i - u_c - theta x (x_i - c)|^2``; exact for rigid motions.

    Parameters
    ----------
    points_m : ndarray, shape (n, 3)
        the points, m.
    center_m : array_like, shape (3,)
        the centre c of the rigid motion, m.

    Returns
    -------
    ndarray, shape (6, 3n)
        the matrix ``W``.
    """
    x = np.asarray(points_m, float) - np.asarray(center_m, float)
    n = x.shape[0]
    R = np.zeros((3 * n, 6))
    for i, r in enumerate(x):
        R[3 * i:3 * i + 3, 0:3] = np.eye(3)
        R[3 * i:3 * i + 3, 3:6] = -_skew(r)
    return np.linalg.solve(R.T @ R, R.T)


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def penalty_rigid_link(nodes_m: np.ndarray, master: np.ndarray, slaves: np.ndarray, stiffness_N_m: float
                       ) -> sp.csr_matrix:
    """(3n, 3n) penalty stiffness tying ``slaves`` rigidly to the rigid motion of the ``master`` nodes.

    Parameters
    ----------
    nodes_m : ndarray, shape (n, 3)
        all node positions, m.
    master : ndarray
        node indices whose least-squares rigid motion (about their centroid) drives the link.
    slaves : ndarray
        node indices that follow that rigid motion.
    stiffness_N_m : float
        penalty stiffness per slave DOF, N/m.

    Returns
    -------
    scipy.sparse.csr_matrix
        scipy.sparse csr ``k C^T C`` (symmetric, positive semi-definite, zero on rigid motions).
    """
    x = np.asarray(nodes_m, float)
    master = np.asarray(master, int)
    slaves = np.asarray(slaves, int)
    if np.intersect1d(master, slaves).size:
        raise SolidError("penalty rigid link: master and slave nodes must differ")
    c = x[master].mean(axis=0)
    W = rigid_fit_matrix(x[master], c)
    ns, nm = slaves.size, master.size
    Rs = np.zeros((3 * ns, 6))
    for i, s in enumerate(slaves):
        Rs[3 * i:3 * i + 3, 0:3] = np.eye(3)
        Rs[3 * i:3 * i + 3, 3:6] = -_skew(x[s] - c)
    dof_s = (3 * slaves[:, None] + np.arange(3)).reshape(-1)
    dof_m = (3 * master[:, None] + np.arange(3)).reshape(-1)
    Cl = np.hstack([np.eye(3 * ns), -Rs @ W])  # (3ns, 3ns + 3nm)
    Kl = float(stiffness_N_m) * (Cl.T @ Cl)
    dofs = np.concatenate([dof_s, dof_m])
    rows = np.repeat(dofs, dofs.size)
    cols = np.tile(dofs, dofs.size)
    n3 = 3 * x.shape[0]
    return sp.csr_matrix((Kl.reshape(-1), (rows, cols)), shape=(n3, n3))


def rod_mesh(rod: EquivalentRod, length_m: float, maxh_m: float, use_cache: bool = True) -> SolidMesh:
    """The rod meshed in quadratic tetrahedra, from y = 0 to ``length_m`` (axis y, section centred on it).

    Parameters
    ----------
    rod : EquivalentRod
        the rod's section.
    length_m : float
        its length, m.
    maxh_m : float
        the mesh size, m.
    use_cache : bool, optional
        read and write the mesh in the disk cache.

    Returns
    -------
    SolidMesh
        the rod's mesh.
    """
    from structures.reference import _solid
    from structures.solid import BoxRegion

    h = rod.side_m / 2.0
    return _solid([BoxRegion("yoke_rod", (-h, 0.0, -h), (h, float(length_m), h), rod.material)], float(maxh_m),
                  use_cache)


@dataclass(frozen=True)
class WingRodMesh:
    """A wing as one 3-DOF-a-node mesh: the equivalent yoke rod, the panels, the penalty link.

    Attributes
    ----------
    nodes_m : ndarray, shape (n, 3)
        node positions in Ra (origin P at the centre of the rod's root face), m.
    K, M : scipy.sparse.csr_matrix
        (3n, 3n) csr stiffness (with the link) and consistent mass, node-major.
    triangles : ndarray, shape (t, 3)
        surface triangles (rod, then panels).
    root_nodes : ndarray
        indices of the rod's root-face nodes (the interface at P).
    n_rod_nodes : int
        the first nodes are the rod's.
    rod : EquivalentRod
        the equivalent rod.
    description : str
        what mesh this is.
    assumptions : tuple of str
        statements the mesh rests on.
    """

    nodes_m: np.ndarray
    K: sp.csr_matrix
    M: sp.csr_matrix
    triangles: np.ndarray
    root_nodes: np.ndarray
    n_rod_nodes: int
    rod: EquivalentRod
    description: str
    assumptions: tuple[str, ...]

    @property
    def n_dof(self) -> int:
        """Number of DOFs, 3 a node."""
        return int(self.nodes_m.shape[0] * 3)


def wing_rod_mesh(p, rod_maxh_m: float | None = None, use_cache: bool = True) -> WingRodMesh:
    """The wing of ``p`` as a 3-DOF-a-node mesh (equivalent yoke rod + panel solid + penalty link).

    Parameters
    ----------
    p : WingStructure
        the wing (solid panels, rigid hinges).
    rod_maxh_m : float or None, optional
        mesh size of the rod, m (None: its side / :data:`ROD_ELEMENTS_ACROSS`).
    use_cache : bool, optional
        read and write the meshes in the disk cache.

    Returns
    -------
    WingRodMesh
        the rod and panel meshes and their link.
    """
    from structures.reference import wing_solid_mesh

    if p.model != "solid" or p.hinge_stiffness_Nm_rad is not None:
        raise SolidError("wing rod mesh: only the solid-panel wing with rigid hinges (model = 'solid', "
                         "no hinge_stiffness_Nm_rad)")
    rod = equivalent_square_rod(BeamSection.tube(p.yoke_outer_diameter_m, p.yoke_wall_m, p.yoke_e_pa, p.yoke_g_pa,
                                                 p.yoke_rho_kg_m3))
    h_rod = rod.side_m / ROD_ELEMENTS_ACROSS if rod_maxh_m is None else float(rod_maxh_m)
    if not (np.isfinite(h_rod) and h_rod > 0.0):
        raise SolidError(f"wing rod mesh: rod_maxh_m = {rod_maxh_m!r} must be > 0")
    rm = rod_mesh(rod, p.yoke_length_m, h_rod, use_cache)
    pm = wing_solid_mesh(p, use_cache)
    nr = rm.n_nodes
    nodes = np.vstack([rm.nodes_m, pm.nodes_m])
    M = sp.block_diag([rm.M, pm.M], format="csr")
    K0 = sp.block_diag([rm.K, pm.K], format="csr")
    tip = rm.nodes_on_plane(1, p.yoke_length_m, 1e-9)
    slaves = nr + pm.nodes_on_plane(1, p.yoke_length_m, 1e-9)
    k_link = LINK_STIFFNESS_FACTOR * float(K0.diagonal().max())
    K = (K0 + penalty_rigid_link(nodes, tip, slaves, k_link)).tocsr()
    K = 0.5 * (K + K.T)
    root = rm.nodes_on_plane(1, 0.0, 1e-9)
    tri = np.vstack([np.asarray(rm.triangles, int), nr + np.asarray(pm.triangles, int)])
    desc = (f"wing as 3-DOF solids: yoke {rod.description}, netgen maxh {h_rod:g} m ({rm.n_elements} tetrahedra); "
            f"panels {pm.n_elements} tetrahedra, maxh {p.mesh_size_m:g} m; {nodes.shape[0]} nodes, {3 * nodes.shape[0]} DOFs")
    assumptions = (
        f"yoke tube replaced by an {rod.description}",
        f"yoke tip face linked rigidly to the first panel's root face by a penalty ({LINK_STIFFNESS_FACTOR:g} x the "
        "largest diagonal stiffness) on the tip face's least-squares rigid motion (RBE2-like)",
        "interface P: the rod's root face (rigid, RBE2-like), at its centre",
    )
    return WingRodMesh(read_only(nodes), K.tocsr(), M, tri, root, nr, rod, desc, assumptions)

