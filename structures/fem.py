"""Finite-element models mixing solids (3 DOF a node) and beams (6 DOF a node).

A :class:`FEModel` holds global sparse stiffness and mass matrices on physical
DOFs, node coordinates, and rigid links (like Nastran RBE2: the slave nodes
follow the rigid motion of one master node). :class:`FEModelBuilder` assembles
one from beams (:mod:`structures.beam`), point masses, springs and solid
blocks (:mod:`structures.solid`).

DOFs are node-major: node i owns ``ndof_i`` consecutive DOFs (3: translations;
6: translations then rotations), global axes, SI units.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from structures.beam import BeamSection, assemble_frame, point_mass_matrix, spring_matrix
from structures.errors import StructuresInputError
from structures.hybrid import skew

__all__ = ["FEModelError", "RigidLink", "FEModel", "FEModelBuilder"]


class FEModelError(StructuresInputError):
    """Invalid finite-element model data (names the item and value)."""


@dataclass(frozen=True)
class RigidLink:
    """Rigid link (RBE2-like): every DOF of the slave nodes follows the master node.

    Attributes
    ----------
    master : int
        index of a 6-DOF node.
    slaves : tuple of int
        (s,) node indices (3- or 6-DOF) whose translations are ``u_m + theta_m x (x_s - x_m)``
        and, for 6-DOF slaves, whose rotations equal ``theta_m``.
    """

    master: int
    slaves: tuple[int, ...]


@dataclass(frozen=True)
class FEModel:
    """Assembled finite-element model on physical DOFs.

    Attributes
    ----------
    nodes_m : ndarray, shape (n, 3)
        node coordinates, m.
    node_ndof : ndarray, shape (n,)
        3 or 6 DOFs per node.
    K : scipy.sparse.csr_matrix
        (ndof, ndof) csr stiffness, SI.
    M : scipy.sparse.csr_matrix
        (ndof, ndof) csr mass, SI.
    links : tuple of RigidLink
        rigid links.
    triangles : ndarray, shape (t, 3)
        surface triangles (node indices) for display.
    edges : ndarray, shape (e, 2)
        line elements (node indices) for display.
    description : str
        what the model is (mesh, elements), reported with results.
    """

    nodes_m: np.ndarray
    node_ndof: np.ndarray
    K: sp.csr_matrix
    M: sp.csr_matrix
    links: tuple[RigidLink, ...] = ()
    triangles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=int))
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))
    description: str = ""

    def __post_init__(self) -> None:
        nd = int(np.sum(self.node_ndof))
        for name in ("K", "M"):
            mat = getattr(self, name)
            if mat.shape != (nd, nd):
                raise FEModelError(f"FE model: matrix {name} has shape {mat.shape}, expected ({nd}, {nd})")

    @property
    def n_nodes(self) -> int:
        return int(self.nodes_m.shape[0])

    @property
    def n_dof(self) -> int:
        """Number of physical DOFs (before rigid links and supports)."""
        return int(np.sum(self.node_ndof))

    @property
    def offsets(self) -> np.ndarray:
        """(n + 1,) first DOF of each node (and the total)."""
        return np.r_[0, np.cumsum(self.node_ndof)]

    def node_dofs(self, node: int) -> np.ndarray:
        """Global DOF indices of one node.

        Parameters
        ----------
        node : int
            the node's index.

        Returns
        -------
        ndarray
            its global DOF indices.
        """
        off = self.offsets
        return np.arange(off[node], off[node + 1])

    def rigid_body_modes(self, point_m) -> np.ndarray:
        """(ndof, 6) rigid-body motions about ``point_m``: unit translations, then unit rotations.

        Translations of a node at x are ``t + theta x (x - point)``; rotations are ``theta``.

        Parameters
        ----------
        point_m : array_like, shape (3,)
            the point of the rotations, m.

        Returns
        -------
        ndarray, shape (ndof, 6)
            the rigid-body motions.
        """
        p = np.asarray(point_m, float).reshape(3)
        R = np.zeros((self.n_dof, 6))
        off = self.offsets
        for i in range(self.n_nodes):
            o = off[i]
            R[o : o + 3, :3] = np.eye(3)
            R[o : o + 3, 3:] = -skew(self.nodes_m[i] - p)
            if self.node_ndof[i] == 6:
                R[o + 3 : o + 6, 3:] = np.eye(3)
        return R

    def constraint_map(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """Elimination of the rigid links.

        Returns
        -------
        T : scipy.sparse.csr_matrix
            (ndof, n_ind) csr with ``u = T q``.
        independent : ndarray, shape (n_ind,)
            physical DOF index of each column of T.
        """
        nd = self.n_dof
        off = self.offsets
        is_slave = np.zeros(self.n_nodes, dtype=bool)
        for link in self.links:
            is_slave[list(link.slaves)] = True
        masters = {link.master for link in self.links}
        if any(is_slave[m] for m in masters):
            raise FEModelError("FE model: a rigid-link master is also a slave (chained links are not supported)")
        independent = np.concatenate(
            [np.arange(off[i], off[i + 1]) for i in range(self.n_nodes) if not is_slave[i]] or [np.zeros(0, int)]
        )
        col = -np.ones(nd, dtype=int)
        col[independent] = np.arange(independent.size)
        rows, cols, vals = list(independent), list(col[independent]), [1.0] * independent.size
        for link in self.links:
            m = link.master
            cm = col[off[m] : off[m] + 6]
            for s in link.slaves:
                r = self.nodes_m[s] - self.nodes_m[m]
                G = np.hstack([np.eye(3), -skew(r)])
                for a in range(3):
                    for b in range(6):
                        if G[a, b] != 0.0:
                            rows.append(off[s] + a)
                            cols.append(cm[b])
                            vals.append(G[a, b])
                if self.node_ndof[s] == 6:
                    for a in range(3):
                        rows.append(off[s] + 3 + a)
                        cols.append(cm[3 + a])
                        vals.append(1.0)
        T = sp.csr_matrix((vals, (rows, cols)), shape=(nd, independent.size))
        return T, independent


class FEModelBuilder:
    """Step-by-step assembly of an :class:`FEModel` (a local, single-use builder).

    Examples
    --------
    >>> b = FEModelBuilder()
    >>> n = b.add_nodes([[0, 0, 0], [1, 0, 0]], ndof=6)
    >>> b.add_frame(n, [[0, 1]], BeamSection.tube(0.05, 0.002, 70e9, 26e9, 2700.0), [0, 0, 1])
    >>> model = b.build("one tube")
    """

    def __init__(self) -> None:
        self._nodes: list[np.ndarray] = []
        self._ndof: list[np.ndarray] = []
        self._blocks: list[tuple[np.ndarray, sp.spmatrix | np.ndarray, sp.spmatrix | np.ndarray | None]] = []
        self._links: list[RigidLink] = []
        self._tri: list[np.ndarray] = []
        self._edges: list[np.ndarray] = []
        self._n = 0

    def _offsets(self) -> np.ndarray:
        ndof = np.concatenate(self._ndof) if self._ndof else np.zeros(0, int)
        return np.r_[0, np.cumsum(ndof)], ndof

    def add_nodes(self, coords_m, ndof: int) -> np.ndarray:
        """Add nodes with 3 or 6 DOFs; returns their indices.

        Parameters
        ----------
        coords_m : array_like, shape (n, 3)
            the nodes' coordinates, m.
        ndof : int
            3 or 6.

        Returns
        -------
        ndarray
            the indices of the new nodes.
        """
        c = np.asarray(coords_m, float).reshape(-1, 3)
        if ndof not in (3, 6):
            raise FEModelError(f"FE model: ndof = {ndof!r} must be 3 or 6")
        if not np.all(np.isfinite(c)):
            raise FEModelError("FE model: node coordinates must be finite")
        idx = np.arange(self._n, self._n + c.shape[0])
        self._nodes.append(c)
        self._ndof.append(np.full(c.shape[0], ndof, dtype=int))
        self._n += c.shape[0]
        return idx

    def _dofs(self, nodes: np.ndarray) -> np.ndarray:
        off, ndof = self._offsets()
        nodes = np.asarray(nodes, dtype=int).reshape(-1)
        if nodes.size and (nodes.min() < 0 or nodes.max() >= self._n):
            raise FEModelError(f"FE model: node index outside 0..{self._n - 1}")
        return np.concatenate([np.arange(off[i], off[i + 1]) for i in nodes]) if nodes.size else nodes

    def add_block(self, nodes, K=None, M=None) -> None:
        """Add stiffness and/or mass on the DOFs of ``nodes`` (in their node-major order).

        Parameters
        ----------
        nodes : sequence of int
            the nodes.
        K, M : ndarray or None, optional
            stiffness and mass on their DOFs, square.

        Raises
        ------
        FEModelError
            A block whose shape is not the number of the nodes' DOFs, square.
        """
        dofs = self._dofs(nodes)
        for name, mat in (("K", K), ("M", M)):
            if mat is not None and mat.shape != (dofs.size, dofs.size):
                raise FEModelError(f"FE model: block {name} has shape {mat.shape}, expected {dofs.size} square")
        self._blocks.append((dofs, K, M))

    def add_frame(self, nodes, elements, sections, orientations, lumped: bool = False) -> None:
        """Add beam elements between 6-DOF ``nodes`` (element connectivity local to ``nodes``).

        Parameters
        ----------
        nodes : sequence of int
            the 6-DOF nodes of the frame.
        elements : array_like, shape (e, 2)
            node positions in ``nodes`` (A, B) of each element.
        sections : BeamSection or sequence of BeamSection
            as in :func:`structures.beam.assemble_frame`.
        orientations : array_like, shape (3,) or (e, 3)
            as in :func:`structures.beam.assemble_frame`.
        lumped : bool, optional
            lumped instead of consistent mass.

        Raises
        ------
        FEModelError
            A node of the frame without 6 DOFs.
        """
        nodes = np.asarray(nodes, dtype=int).reshape(-1)
        _, ndof = self._offsets()
        if np.any(ndof[nodes] != 6):
            raise FEModelError("FE model: beam elements need 6-DOF nodes")
        coords = np.concatenate(self._nodes)[nodes]
        fm = assemble_frame(coords, elements, sections, orientations, lumped)
        self.add_block(nodes, fm.K, fm.M)
        self._edges.append(nodes[np.asarray(elements, dtype=int).reshape(-1, 2)])

    def add_point_mass(self, node: int, mass_kg: float, offset_m=(0.0, 0.0, 0.0), inertia_kg_m2=None) -> None:
        """Add a rigid mass (CONM2-like) at a 6-DOF node; inertia about its centre of mass.

        Parameters
        ----------
        node : int
            the 6-DOF node.
        mass_kg : float
            the mass, kg.
        offset_m : array_like, shape (3,), optional
            the centre of mass relative to the node, m.
        inertia_kg_m2 : array_like, shape (3, 3), optional
            inertia about the centre of mass, kg m^2 (None: a point mass).

        Raises
        ------
        FEModelError
            The node has not 6 DOFs.
        """
        _, ndof = self._offsets()
        if ndof[node] != 6:
            raise FEModelError(f"FE model: point mass needs a 6-DOF node, node {node} has {ndof[node]}")
        self.add_block([node], None, point_mass_matrix(mass_kg, offset_m, inertia_kg_m2))

    def add_spring(self, node_a: int, node_b: int, stiffness6, axes=None) -> None:
        """Add a six-component spring between two coincident 6-DOF nodes.

        Parameters
        ----------
        node_a, node_b : int
            the two 6-DOF nodes.
        stiffness6 : array_like, shape (6,)
            as in :func:`structures.beam.spring_matrix`.
        axes : array_like, shape (3, 3), optional
            the spring axes (None: global).

        Raises
        ------
        FEModelError
            A node without 6 DOFs.
        """
        _, ndof = self._offsets()
        if ndof[node_a] != 6 or ndof[node_b] != 6:
            raise FEModelError("FE model: springs need 6-DOF nodes")
        self.add_block([node_a, node_b], spring_matrix(stiffness6, axes), None)

    def add_rigid_link(self, master: int, slaves) -> None:
        """Add an RBE2-like rigid link from a 6-DOF master node to slave nodes.

        Parameters
        ----------
        master : int
            the 6-DOF master node.
        slaves : sequence of int
            the slave nodes, not the master.

        Raises
        ------
        FEModelError
            A master without 6 DOFs, or no slave other than the master.
        """
        _, ndof = self._offsets()
        slaves = tuple(int(s) for s in np.asarray(slaves, dtype=int).reshape(-1))
        if ndof[master] != 6:
            raise FEModelError(f"FE model: rigid-link master {master} must be a 6-DOF node")
        if master in slaves or not slaves:
            raise FEModelError(f"FE model: rigid link of master {master} needs slaves other than itself")
        self._links.append(RigidLink(int(master), slaves))

    def add_triangles(self, triangles) -> None:
        """Add surface triangles (global node indices) for display.

        Parameters
        ----------
        triangles : array_like, shape (t, 3)
            global node indices of each triangle.
        """
        self._tri.append(np.asarray(triangles, dtype=int).reshape(-1, 3))

    def build(self, description: str) -> FEModel:
        """Assemble the global sparse matrices.

        Parameters
        ----------
        description : str
            what the model is, kept in it.

        Returns
        -------
        FEModel
            the model with its global sparse matrices.
        """
        off, ndof = self._offsets()
        nd = int(off[-1])
        parts: dict[str, list] = {"K": [], "M": []}
        for dofs, K, M in self._blocks:
            for name, mat in (("K", K), ("M", M)):
                if mat is None:
                    continue
                c = sp.coo_matrix(mat)
                parts[name].append((dofs[c.row], dofs[c.col], c.data))
        mats = {}
        for name, lst in parts.items():
            if lst:
                r = np.concatenate([p[0] for p in lst])
                c = np.concatenate([p[1] for p in lst])
                v = np.concatenate([p[2] for p in lst])
                mats[name] = sp.csr_matrix((v, (r, c)), shape=(nd, nd))
            else:
                mats[name] = sp.csr_matrix((nd, nd))
        nodes = np.concatenate(self._nodes) if self._nodes else np.zeros((0, 3))
        tri = np.concatenate(self._tri) if self._tri else np.zeros((0, 3), dtype=int)
        edges = np.concatenate(self._edges) if self._edges else np.zeros((0, 2), dtype=int)
        return FEModel(nodes, ndof, mats["K"], mats["M"], tuple(self._links), tri, edges, description)

