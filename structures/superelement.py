"""Two-port super-elements (Craig-Bampton with a parent port P and a child port C).

The TITOP idea of the reference paper (Sanfedino et al. 2017, sec. 1; Alazard et
al.'s Two-Input Two-Output Port models): a flexible body of a kinematic chain is
reduced with *both* its ports kept as physical interfaces, so bodies can be
chained port to port (rigidly or through joint springs) and the chain stays
exact in its rigid-body kinematics. Here the reduction is Craig-Bampton
(Craig & Bampton, AIAA J. 6(7), 1968): the 12 port DOFs (two 6-DOF nodes) plus
the body's fixed-interface modes (both ports clamped)::

    u = [u_b ; u_i] = [[I, 0], [Psi, Phi]] [u_b ; eta],   Psi = -K_ii^-1 K_ib.

:func:`assemble_chain` joins a chain of super-elements (child port of body k to
parent port of body k+1) through six-component springs, clamps the first
parent port, and returns the assembled matrices; :func:`chain_modes` gives its
frequencies and :func:`chain_hybrid` its cantilever hybrid model at P. :func:`wing_chain` builds the reference wing as yoke -> panel ->
panel -> panel with the hinge springs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as la

from structures.beam import spring_matrix
from structures.errors import StructuresInputError
from structures.fem import FEModel, FEModelBuilder
from structures.hybrid import CantileverHybridModel, skew
from structures.modal import _factorise, normalise_modes, solve_modes

__all__ = ["SuperElementError", "TwoPortSuperElement", "craig_bampton", "assemble_chain", "chain_modes",
           "chain_hybrid", "wing_chain"]


class SuperElementError(StructuresInputError):
    """Invalid super-element data or chain (names the body and value)."""


@dataclass(frozen=True)
class TwoPortSuperElement:
    """A Craig-Bampton super-element with two 6-DOF ports.

    Attributes
    ----------
    name : str
        body name.
    parent_m : ndarray, shape (3,)
        coordinates of the port P, m.
    child_m : ndarray, shape (3,), or None
        coordinates of the port C, m (None: a one-port end body of a chain).
    K, M : ndarray
        (6 n_ports + N) square reduced stiffness and mass on ``[u_P (6), u_C (6), eta (N)]``.
    omega_rad_s : ndarray, shape (N,)
        pulsations of the fixed-interface modes (both ports clamped), rad/s.
    description : str
        what was reduced.
    """

    name: str
    parent_m: np.ndarray
    child_m: np.ndarray | None
    K: np.ndarray
    M: np.ndarray
    omega_rad_s: np.ndarray
    description: str = ""

    def __post_init__(self) -> None:
        n = 6 * self.n_ports + len(self.omega_rad_s)
        for f in ("K", "M"):
            if np.shape(getattr(self, f)) != (n, n):
                raise SuperElementError(f"super-element {self.name!r}: {f} has shape {np.shape(getattr(self, f))}, "
                                        f"expected ({n}, {n})")

    @property
    def n_ports(self) -> int:
        return 1 if self.child_m is None else 2

    @property
    def n_modes(self) -> int:
        return int(len(self.omega_rad_s))


def craig_bampton(model: FEModel, parent_node: int, child_node: int | None, n_modes: int,
                  name: str) -> TwoPortSuperElement:
    """Reduce ``model`` to a two-port Craig-Bampton super-element.

    Parameters
    ----------
    model : FEModel
        the body's FE model (its rigid links are eliminated).
    parent_node, child_node : 6-DOF port nodes (rigid-link masters or beam nodes); ``child_node``
        None for the free end body of a chain (one port).
    n_modes : int
        number of fixed-interface modes kept (>= 1).
    name : str
        body name.

    Returns
    -------
    TwoPortSuperElement
        the super-element.
    """
    ports = (parent_node,) if child_node is None else (parent_node, child_node)
    nb = 6 * len(ports)
    for role, node in zip(("parent", "child"), ports):
        if model.node_ndof[node] != 6:
            raise SuperElementError(f"super-element {name!r}: {role} port node {node} must have 6 DOFs")
    T, independent = model.constraint_map()
    K = (T.T @ model.K @ T).tocsc()
    M = (T.T @ model.M @ T).tocsc()
    pos = {int(d): i for i, d in enumerate(independent)}
    try:
        b = np.array([pos[int(d)] for node in ports for d in model.node_dofs(node)])
    except KeyError:
        raise SuperElementError(f"super-element {name!r}: a port node is a rigid-link slave") from None
    i = np.setdiff1d(np.arange(K.shape[0]), b)
    Kii = K[i][:, i].tocsc()
    solve = _factorise(0.5 * (Kii + Kii.T).tocsc())
    Kib = K[i][:, b].toarray()
    psi = -np.column_stack([solve(Kib[:, j]) for j in range(nb)])
    modes = solve_modes(model, n_modes, clamped_nodes=ports)
    phi_i = modes.phi[independent][i]
    # T_cb maps [u_b (12), eta (N)] to the independent DOFs in the order (b, i)
    n = nb + modes.omega_rad_s.size
    order = np.r_[b, i]
    Tcb = np.zeros((order.size, n))
    Tcb[:nb, :nb] = np.eye(nb)
    Tcb[nb:, :nb] = psi
    Tcb[nb:, nb:] = phi_i
    Kp = K[order][:, order]
    Mp = M[order][:, order]
    Kcb = Tcb.T @ (Kp @ Tcb)
    Mcb = Tcb.T @ (Mp @ Tcb)
    return TwoPortSuperElement(
        name, model.nodes_m[parent_node].copy(), None if child_node is None else model.nodes_m[child_node].copy(),
        0.5 * (Kcb + Kcb.T), 0.5 * (Mcb + Mcb.T), modes.omega_rad_s,
        f"Craig-Bampton of {model.description}: {len(ports)} ports, {modes.omega_rad_s.size} fixed-interface modes",
    )


def _assemble(bodies, joints):
    """Unclamped chain matrices, the DOF map of every body and the port DOFs with their points."""
    bodies = list(bodies)
    joints = list(joints)
    if len(joints) != len(bodies) - 1:
        raise SuperElementError(f"chain: {len(joints)} joints for {len(bodies)} bodies (need {len(bodies) - 1})")
    for a, c in zip(bodies[:-1], bodies[1:]):
        if a.child_m is None:
            raise SuperElementError(f"chain: body {a.name!r} has no child port but is not the last body")
        if not np.allclose(a.child_m, c.parent_m, atol=1e-9):
            raise SuperElementError(f"chain: child port of {a.name!r} {a.child_m.tolist()} is not at the parent "
                                    f"port of {c.name!r} {c.parent_m.tolist()}")
    # global DOF map per body: [parent 6, child 6, modes]; a rigid junction shares the port DOFs
    maps, ports = [], []
    n = 0
    prev_child = None
    for k, body in enumerate(bodies):
        if k > 0 and joints[k - 1] is None:
            p = prev_child
        else:
            p = np.arange(n, n + 6)
            n += 6
            ports.append((p, body.parent_m))
        nc = 6 * (body.n_ports - 1)
        child = np.arange(n, n + nc)
        if nc:
            ports.append((child, body.child_m))
        eta = np.arange(n + nc, n + nc + body.n_modes)
        n += nc + body.n_modes
        maps.append(np.r_[p, child, eta])
        prev_child = child
    K = np.zeros((n, n))
    M = np.zeros((n, n))
    for body, dofs in zip(bodies, maps):
        K[np.ix_(dofs, dofs)] += body.K
        M[np.ix_(dofs, dofs)] += body.M
    for k, kj in enumerate(joints):
        if kj is None:
            continue
        dofs = np.r_[maps[k][6:12], maps[k + 1][:6]]
        K[np.ix_(dofs, dofs)] += spring_matrix(kj)
    return K, M, maps, ports


def assemble_chain(bodies, joints) -> tuple[np.ndarray, np.ndarray]:
    """Assemble a chain of super-elements, clamped at the first body's parent port.

    Parameters
    ----------
    bodies : sequence of TwoPortSuperElement
        child port of body k facing the parent port of body k+1 (coincident points).
    joints : sequence of array_like or None
        one per junction (len(bodies) - 1): a (6,) spring stiffness (N/m, N m/rad, global
        axes) or ``None`` for a rigid junction.

    Returns
    -------
    K : ndarray
        assembled stiffness on the free DOFs (parent port of body 0 removed).
    M : ndarray
        assembled mass on the same DOFs.
    """
    K, M, _, _ = _assemble(bodies, joints)
    free = np.arange(6, K.shape[0])
    return K[np.ix_(free, free)], M[np.ix_(free, free)]


def chain_hybrid(bodies, joints, name: str, zeta: float, n_modes: int,
                 source: str = "", assumptions: tuple[str, ...] = ()) -> CantileverHybridModel:
    """Cantilever hybrid model at the first parent port P of an assembled chain.

    In Craig-Bampton coordinates a rigid motion about P is the rigid motion of every port with
    zero modal coordinates (the constraint modes carry it exactly), so ``D_P = R^T M R`` is
    the chain's exact rigid mass; ``L_P = (Phi^T M R)^T`` with the chain's clamped modes.

    Parameters
    ----------
    bodies : sequence of TwoPortSuperElement
        as in :func:`assemble_chain`.
    joints : sequence of array_like or None
        as in :func:`assemble_chain`.
    name : str
        appendage name.
    zeta : float
        modal damping ratio of every mode.
    n_modes : int
        number of cantilever modes kept.
    source : str, optional
        carried into the model.
    assumptions : tuple of str, optional
        carried into the model.

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel (no mode shapes), coordinates relative to P.
    """
    K, M, maps, ports = _assemble(bodies, joints)
    P = np.asarray(bodies[0].parent_m, float)
    n = K.shape[0]
    R = np.zeros((n, 6))
    for dofs, x in ports:
        R[dofs[:3], :3] = np.eye(3)
        R[dofs[:3], 3:] = -skew(np.asarray(x, float) - P)
        R[dofs[3:], 3:] = np.eye(3)
    free = np.arange(6, n)
    k = min(int(n_modes), free.size)
    w2, V = la.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], subset_by_index=[0, k - 1])
    phi = np.zeros((n, k))
    phi[free] = normalise_modes(V, M[np.ix_(free, free)])
    D = R.T @ M @ R
    L = (phi.T @ M @ R).T
    return CantileverHybridModel(name, 0.5 * (D + D.T), L, np.sqrt(np.clip(w2, 0.0, None)),
                                 np.full(k, float(zeta)), source, tuple(assumptions))


def chain_modes(bodies, joints, n_modes: int) -> np.ndarray:
    """Lowest pulsations of an assembled chain clamped at its first parent port.

    Parameters
    ----------
    bodies : sequence of TwoPortSuperElement
        as in :func:`assemble_chain`.
    joints : sequence of array_like or None
        as in :func:`assemble_chain`.
    n_modes : int
        number of pulsations.

    Returns
    -------
    ndarray, shape (n_modes,)
        pulsations, rad/s (dense generalised eigen-solution).
    """
    K, M = assemble_chain(bodies, joints)
    w2 = la.eigh(K, M, eigvals_only=True, subset_by_index=[0, min(n_modes, K.shape[0]) - 1])
    return np.sqrt(np.clip(w2, 0.0, None))


def wing_chain(p, n_modes_per_body: int = 20, use_cache: bool = True):
    """The reference wing as a chain yoke -> panel -> ... of two-port super-elements.

    Parameters
    ----------
    p : WingStructure
        the wing, with ``hinge_stiffness_Nm_rad`` set and ``model = "solid"``.
    n_modes_per_body : int, optional
        fixed-interface modes kept per body.
    use_cache : bool, optional
        read and write the meshes in the disk cache.

    Returns
    -------
    bodies : list of TwoPortSuperElement
        the last panel is a one-port body: its tip is free, as in the one-piece model.
    joints : list of ndarray
        the hinge springs (6,) between consecutive bodies (hinge about x_a, latched otherwise).
    """
    from structures.reference import _HINGE_LATCH_ROTATION_NM_RAD, _HINGE_LATCH_TRANSLATION_N_M, wing_panel_meshes

    if p.hinge_stiffness_Nm_rad is None or p.model != "solid":
        raise SuperElementError("wing_chain: needs model = 'solid' and hinge_stiffness_Nm_rad set")
    k6 = [_HINGE_LATCH_TRANSLATION_N_M] * 3 + [p.hinge_stiffness_Nm_rad] + [_HINGE_LATCH_ROTATION_NM_RAD] * 2
    bodies = []
    # yoke
    b = FEModelBuilder()
    ny = p.yoke_elements
    from structures.beam import BeamSection

    yn = b.add_nodes(np.c_[np.zeros(ny + 1), np.linspace(0.0, p.yoke_length_m, ny + 1), np.zeros(ny + 1)], 6)
    sec = BeamSection.tube(p.yoke_outer_diameter_m, p.yoke_wall_m, p.yoke_e_pa, p.yoke_g_pa, p.yoke_rho_kg_m3)
    b.add_frame(yn, np.c_[np.arange(ny), np.arange(1, ny + 1)], sec, [1.0, 0.0, 0.0])
    yoke = b.build("yoke beams")
    bodies.append(craig_bampton(yoke, int(yn[0]), int(yn[-1]), min(n_modes_per_body, 6 * (ny - 1) - 2), "yoke"))
    ends = [p.yoke_length_m + k * p.panel_span_m for k in range(p.n_panels + 1)]
    tol = 1e-9 * max(1.0, ends[-1])
    for k, sm in enumerate(wing_panel_meshes(p, use_cache)):
        b = FEModelBuilder()
        nodes = b.add_nodes(sm.nodes_m, 3)
        b.add_block(nodes, sm.K, sm.M)
        root = int(b.add_nodes([[0.0, ends[k], 0.0]], 6)[0])
        b.add_rigid_link(root, nodes[sm.nodes_on_plane(1, ends[k], tol)])
        tip = None
        if k < p.n_panels - 1:
            tip = int(b.add_nodes([[0.0, ends[k + 1], 0.0]], 6)[0])
            b.add_rigid_link(tip, nodes[sm.nodes_on_plane(1, ends[k + 1], tol)])
        body = b.build(f"panel {k + 1} ({sm.description})")
        bodies.append(craig_bampton(body, root, tip, n_modes_per_body, f"panel{k + 1}"))
    return bodies, [k6] * p.n_panels
