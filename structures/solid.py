"""Solid finite elements through netgen/NGSolve: the one adapter of this engine.

Geometry is built with ``netgen.occ`` (boxes glued into one conforming solid,
one material region per box), meshed into tetrahedra by netgen, and
discretised by NGSolve with a quadratic (order 2) ``VectorH1`` space: the
quadratic tetrahedron (10 nodes), linear isotropic elasticity per region.
The stiffness and mass matrices are exported to scipy and converted from
NGSolve's hierarchical order-2 basis to the nodal (Lagrange) basis, so that
every DOF is a displacement of a node (vertices and edge midpoints): 3 DOF a
node, node-major, which is what rigid links, mode shapes and floating-frame
multibody bodies need.

Nothing outside this module imports netgen or NGSolve.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from structures.errors import StructuresInputError

__all__ = ["SolidError", "SolidMaterial", "BoxRegion", "SolidMesh", "mesh_boxes", "mesh_flat_plate", "cholesky_solver"]

#: value at the edge midpoint of NGSolve's order-2 H1 edge shape function (measured: -1/8
#: for every edge; the shape function is -lambda_a lambda_b / 2)
_EDGE_MIDPOINT_VALUE = -0.125


class SolidError(StructuresInputError):
    """Invalid solid-model data (names the field and value)."""


@dataclass(frozen=True)
class SolidMaterial:
    """Linear isotropic elastic material, SI units.

    Attributes
    ----------
    e_pa : float
        Young's modulus, Pa (> 0).
    nu : float
        Poisson's ratio, in [0, 0.5).
    rho_kg_m3 : float
        density, kg/m^3 (> 0).
    """

    e_pa: float
    nu: float
    rho_kg_m3: float

    def __post_init__(self) -> None:
        for name, lo, hi in (("e_pa", 0.0, np.inf), ("nu", -1.0, 0.5), ("rho_kg_m3", 0.0, np.inf)):
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not np.isfinite(v) or not (lo < v < hi or (name == "nu" and v == 0.0)):
                raise SolidError(f"solid material: field {name!r} = {v!r} outside ({lo}, {hi})")


@dataclass(frozen=True)
class BoxRegion:
    """An axis-aligned box with a material (one region of the solid).

    Attributes
    ----------
    name : str
        region name (letters, digits, underscores).
    min_m, max_m : tuple[float, float, float]
        (3,) opposite corners, m.
    material : SolidMaterial
        the region's material.
    """

    name: str
    min_m: tuple[float, float, float]
    max_m: tuple[float, float, float]
    material: SolidMaterial

    def __post_init__(self) -> None:
        lo = np.asarray(self.min_m, float).reshape(3)
        hi = np.asarray(self.max_m, float).reshape(3)
        if not np.all(hi > lo):
            raise SolidError(f"box region {self.name!r}: max_m {hi.tolist()} must exceed min_m {lo.tolist()}")
        if not self.name.replace("_", "").isalnum():
            raise SolidError(f"box region name {self.name!r} must be letters, digits and underscores")
        object.__setattr__(self, "min_m", tuple(float(v) for v in lo))
        object.__setattr__(self, "max_m", tuple(float(v) for v in hi))

    @property
    def volume_m3(self) -> float:
        return float(np.prod(np.subtract(self.max_m, self.min_m)))


@dataclass(frozen=True)
class SolidMesh:
    """Quadratic-tetrahedron solid on nodal DOFs (3 a node, node-major).

    Attributes
    ----------
    nodes_m : ndarray, shape (n, 3)
        node coordinates (vertices, then edge midpoints), m.
    K : scipy.sparse.csr_matrix
        (3n, 3n) csr stiffness, N/m.
    M : scipy.sparse.csr_matrix
        (3n, 3n) csr consistent mass, kg.
    triangles : ndarray, shape (t, 3)
        boundary triangles (vertex node indices).
    n_elements : int
        number of tetrahedra.
    n_vertices : int
        number of mesh vertices (the first nodes).
    maxh_m : float
        the mesh size requested from netgen, m.
    regions : tuple of str
        region names.
    description : str
        one line saying what mesh this is.
    """

    nodes_m: np.ndarray
    K: sp.csr_matrix
    M: sp.csr_matrix
    triangles: np.ndarray
    n_elements: int
    n_vertices: int
    maxh_m: float
    regions: tuple[str, ...]
    description: str = field(default="")

    @property
    def n_nodes(self) -> int:
        return int(self.nodes_m.shape[0])

    def nodes_on_plane(self, axis: int, value_m: float, tol_m: float = 1e-9) -> np.ndarray:
        """Indices of the nodes with coordinate ``axis`` equal to ``value_m`` (within ``tol_m``).

        Parameters
        ----------
        axis : int
            the coordinate, 0 (x), 1 (y) or 2 (z).
        value_m : float
            the plane's coordinate, m.
        tol_m : float, optional
            the tolerance, m.

        Returns
        -------
        ndarray
            the node indices, ascending.
        """
        return np.flatnonzero(np.abs(self.nodes_m[:, axis] - value_m) <= tol_m)


def _build_geometry(boxes):
    from netgen.occ import Box, Glue, OCCGeometry, Pnt

    solids = []
    for b in boxes:
        s = Box(Pnt(*b.min_m), Pnt(*b.max_m))
        s.mat(b.name)
        solids.append(s)
    shape = solids[0] if len(solids) == 1 else Glue(solids)
    return OCCGeometry(shape)


def mesh_boxes(boxes, maxh_m: float) -> SolidMesh:
    """Mesh glued boxes into quadratic tetrahedra and assemble K and M.

    Parameters
    ----------
    boxes : sequence of BoxRegion
        the boxes (touching boxes share a conforming interface).
    maxh_m : float
        largest element size passed to netgen, m.

    Returns
    -------
    SolidMesh
        the mesh with its stiffness and mass matrices.
    """
    boxes = list(boxes)
    if not boxes:
        raise SolidError("mesh_boxes: no box given")
    names = [b.name for b in boxes]
    if len(set(names)) != len(names):
        raise SolidError(f"mesh_boxes: region names must be unique, got {names}")
    maxh = float(maxh_m)
    if not np.isfinite(maxh) or maxh <= 0.0:
        raise SolidError(f"mesh_boxes: maxh_m = {maxh_m!r} must be > 0")
    geo = _build_geometry(boxes)
    mats = {b.name: b.material for b in boxes}
    return _assemble(geo.GenerateMesh(maxh=maxh), mats, maxh, "mesh_boxes")


def _assemble(ngmesh, mats: dict, maxh: float, who: str, extra: str = "") -> SolidMesh:
    """K and M of a netgen mesh on the order-2 space, converted to the nodal basis."""
    import ngsolve as ngs

    mesh = ngs.Mesh(ngmesh)
    regions = tuple(dict.fromkeys(mesh.GetMaterials()))
    unknown = set(regions) - set(mats)
    if unknown:
        raise SolidError(f"{who}: mesh regions {sorted(unknown)} have no material")
    E = mesh.MaterialCF({r: mats[r].e_pa for r in regions}, default=0.0)
    nu = mesh.MaterialCF({r: mats[r].nu for r in regions}, default=0.0)
    rho = mesh.MaterialCF({r: mats[r].rho_kg_m3 for r in regions}, default=0.0)
    mu = E / (2.0 * (1.0 + nu))
    lam = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))

    fes = ngs.VectorH1(mesh, order=2)
    u, v = fes.TnT()
    eu, ev = ngs.Sym(ngs.Grad(u)), ngs.Sym(ngs.Grad(v))
    a = ngs.BilinearForm(fes)
    a += (2.0 * mu * ngs.InnerProduct(eu, ev) + lam * ngs.Trace(eu) * ngs.Trace(ev)) * ngs.dx
    m = ngs.BilinearForm(fes)
    m += rho * ngs.InnerProduct(u, v) * ngs.dx
    a.Assemble()
    m.Assemble()
    Kh = _to_scipy(a.mat, fes.ndof)
    Mh = _to_scipy(m.mat, fes.ndof)

    # nodal numbering: vertices, then edge midpoints; transformation hierarchical <- nodal
    nv, ne = mesh.nv, mesh.nedge
    scalar = fes.components[0]
    ns = scalar.ndof
    verts = np.array([p.point for p in mesh.vertices], dtype=float)
    edge_v = np.array([[vv.nr for vv in e.vertices] for e in mesh.edges], dtype=int).reshape(-1, 2)
    edge_dof = np.array([scalar.GetDofNrs(e)[0] for e in mesh.edges], dtype=int)
    vert_dof = np.array([scalar.GetDofNrs(vv)[0] for vv in mesh.vertices], dtype=int)
    if ns != nv + ne:
        raise SolidError(f"{who}: unexpected order-2 space ({ns} DOFs for {nv} vertices and {ne} edges)")
    nodes = np.vstack([verts, 0.5 * (verts[edge_v[:, 0]] + verts[edge_v[:, 1]])])
    n = nodes.shape[0]
    # scalar map h = A n: h_vertex = n_vertex, h_edge = (n_mid - (n_a + n_b) / 2) / c
    c = _EDGE_MIDPOINT_VALUE
    rows = np.r_[vert_dof, edge_dof, edge_dof, edge_dof]
    cols = np.r_[np.arange(nv), nv + np.arange(ne), edge_v[:, 0], edge_v[:, 1]]
    vals = np.r_[np.ones(nv), np.full(ne, 1.0 / c), np.full(2 * ne, -0.5 / c)]
    A1 = sp.csr_matrix((vals, (rows, cols)), shape=(ns, n))
    # vector map: hierarchical index comp*ns + h, nodal index 3*node + comp
    blocks = []
    for comp in range(3):
        P = sp.csr_matrix((np.ones(n), (np.arange(n), 3 * np.arange(n) + comp)), shape=(n, 3 * n))
        blocks.append(A1 @ P)
    A = sp.vstack(blocks).tocsr()
    K = (A.T @ Kh @ A).tocsr()
    M = (A.T @ Mh @ A).tocsr()
    K = 0.5 * (K + K.T)
    M = 0.5 * (M + M.T)
    tri = np.array([[vv.nr for vv in el.vertices] for el in mesh.Elements(ngs.BND)], dtype=int).reshape(-1, 3)
    desc = (
        f"netgen/NGSolve quadratic tetrahedra (10-node, order-2 H1), maxh {maxh:g} m, "
        f"{mesh.ne} elements, {n} nodes, "
        + (f"regions {', '.join(regions)}" if len(regions) <= 6 else f"{len(regions)} regions") + extra
    )
    return SolidMesh(nodes, K.tocsr(), M.tocsr(), tri, int(mesh.ne), int(nv), maxh, regions, desc)


def _to_scipy(mat, ndof: int) -> sp.csr_matrix:
    rows, cols, vals = mat.COO()
    return sp.csr_matrix(
        (np.asarray(vals, float), (np.asarray(rows, int), np.asarray(cols, int))), shape=(ndof, ndof)
    )


def cholesky_solver(A: sp.spmatrix):
    """Sparse Cholesky factorisation of a symmetric positive definite matrix by NGSolve.

    NGSolve's ``sparsecholesky`` (nested-dissection ordering) factorises the
    stiffness-like matrices of these models several times faster than SuperLU. It runs on
    one NGSolve thread: on its default threads the factor and the solutions change in their
    last digits from one call to the next (the summation order varies), which ARPACK's
    iterations carried into the reduced models (two builds differed by about 2e-8 in their
    frequencies); on one thread they are the same bits in every call and process.

    Parameters
    ----------
    A : scipy.sparse.spmatrix
        (n, n) symmetric positive definite sparse matrix.

    Returns
    -------
    solve : callable
        maps a (n,) array b to the (n,) solution of A x = b.
    """
    import ngsolve as ngs

    C = sp.coo_matrix(A)
    n = C.shape[0]
    S = ngs.la.SparseMatrixd.CreateFromCOO(C.row, C.col, C.data, n, n)
    with _one_ngsolve_thread(ngs):
        inv = S.Inverse(inverse="sparsecholesky")
    xv = S.CreateColVector()
    bv = S.CreateColVector()

    def solve(b: np.ndarray) -> np.ndarray:
        bv.FV().NumPy()[:] = np.asarray(b, float).reshape(-1)
        with _one_ngsolve_thread(ngs):
            xv.data = inv * bv
        return xv.FV().NumPy().copy()

    return solve


@contextlib.contextmanager
def _one_ngsolve_thread(ngs):
    """NGSolve on one thread inside the block (a reproducible summation order), its setting
    restored after."""
    before = int(ngs.ngsglobals.numthreads)
    ngs.SetNumThreads(1)
    try:
        yield
    finally:
        ngs.SetNumThreads(before)


def _plate_frame(facets: list[np.ndarray], who: str) -> tuple[np.ndarray, np.ndarray]:
    """Centroid and unit normal of the plane holding every facet corner (SolidError if not flat)."""
    pts = np.vstack(facets)
    c = pts.mean(axis=0)
    size = float(np.ptp(pts, axis=0).max())
    if not size > 0.0:
        raise SolidError(f"{who}: the facets have no extent")
    _, sv, vt = np.linalg.svd(pts - c, full_matrices=False)
    n = vt[2]
    dev = float(np.abs((pts - c) @ n).max())
    if dev > 1e-6 * size:
        raise SolidError(f"{who}: the facets are not in one plane (a corner is {dev:.3g} m off the mean plane, "
                         f"plate size {size:.3g} m); only flat plates are meshed")
    return c, n


def mesh_flat_plate(facets_m, thickness_m, material, maxh_m: float, name: str = "plate") -> SolidMesh:
    """Mesh a flat plate given by its shell facets as a thin solid of quadratic tetrahedra.

    Each facet (a triangle or a quadrilateral, e.g. a Nastran CTRIA3 / CQUAD4) becomes a
    prism: the facet moved by ``-t / 2`` along the plate normal and extruded by its
    thickness ``t``, so the mid-surface is the facets' plane. The prisms are glued into one
    conforming solid (shared side faces, imprinted where neighbouring thicknesses differ).
    Every facet corner is a geometry vertex, so the mesh has nodes on the through-thickness
    edge ("fibre") of every corner.

    Parameters
    ----------
    facets_m : sequence of ndarray
        F (k, 3) arrays, k = 3 or 4, the corners of each facet in order, m.
        All corners must lie in one plane (relative tolerance 1e-6 of the plate size).
    thickness_m : float or array_like, shape (F,)
        plate thickness, m (> 0): a scalar, or (F,) one per facet.
    material : SolidMaterial or sequence of SolidMaterial
        one material, or a sequence of F (one per facet; facets with equal
        materials and thicknesses share a region).
    maxh_m : float
        largest element size passed to netgen, m.
    name : str, optional
        region name; with several (thickness, material) pairs, regions ``{name}_{k}``.

    Returns
    -------
    SolidMesh
        SolidMesh; its ``description`` states the thickness range and the normal.

    Raises
    ------
    SolidError
        On a facet with fewer than 3 or more than 4 corners, a degenerate facet, facets
        that are not coplanar, a count of thicknesses or materials that is not F, or a
        thickness or mesh size that is not > 0.
    """
    from netgen.occ import Face, Glue, MakePolygon, OCCGeometry, Pnt, Vec, Vertex

    who = "mesh_flat_plate"
    facets = [np.asarray(f, float) for f in facets_m]
    if not facets:
        raise SolidError(f"{who}: no facet given")
    for k, f in enumerate(facets):
        if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] not in (3, 4) or not np.all(np.isfinite(f)):
            raise SolidError(f"{who}: facet {k} has shape {f.shape}; expected (3, 3) or (4, 3) finite corners")
    nf = len(facets)
    t_all = np.asarray(thickness_m, float)
    t_all = np.broadcast_to(t_all, (nf,)) if t_all.ndim == 0 else t_all.reshape(-1)
    if t_all.shape != (nf,):
        raise SolidError(f"{who}: thickness_m has {t_all.size} values for {nf} facets")
    bad = np.flatnonzero(~(np.isfinite(t_all) & (t_all > 0.0)))
    if bad.size:
        raise SolidError(f"{who}: thickness_m of facet {int(bad[0])} = {t_all[bad[0]]!r} must be > 0")
    mats_in = [material] * nf if isinstance(material, SolidMaterial) else list(material)
    if len(mats_in) != nf or not all(isinstance(m, SolidMaterial) for m in mats_in):
        raise SolidError(f"{who}: material must be one SolidMaterial or {nf} of them (one per facet)")
    maxh = float(maxh_m)
    if not np.isfinite(maxh) or maxh <= 0.0:
        raise SolidError(f"{who}: maxh_m = {maxh_m!r} must be > 0")
    if not name.replace("_", "").isalnum():
        raise SolidError(f"{who}: region name {name!r} must be letters, digits and underscores")
    _, n = _plate_frame(facets, who)
    # a consistent orientation: normal along the first facet's corner order
    f0 = facets[0]
    if np.dot(np.cross(f0[1] - f0[0], f0[2] - f0[0]), n) < 0.0:
        n = -n
    keys = list(dict.fromkeys((float(t), m) for t, m in zip(t_all, mats_in)))
    region_of = {key: (name if len(keys) == 1 else f"{name}_{k}") for k, key in enumerate(keys)}
    solids, mats = [], {}
    for k, f in enumerate(facets):
        area = 0.5 * abs(float(sum(np.dot(np.cross(f[i] - f[0], f[i + 1] - f[0]), n)
                                   for i in range(1, f.shape[0] - 1))))
        if not area > 1e-12 * float(np.ptp(f, axis=0).max()) ** 2:
            raise SolidError(f"{who}: facet {k} is degenerate (area {area:.3g} m^2)")
        t = float(t_all[k])
        low = f - 0.5 * t * n
        wire = MakePolygon([Vertex(Pnt(*p)) for p in np.vstack([low, low[:1]])])
        prism = Face(wire).Extrude(Vec(*(t * n)))
        region = region_of[(t, mats_in[k])]
        prism.mat(region)
        mats[region] = mats_in[k]
        solids.append(prism)
    shape = solids[0] if nf == 1 else Glue(solids)
    geo = OCCGeometry(shape)
    extra = (f"; flat plate of {nf} facets, thickness {t_all.min():g} to {t_all.max():g} m, "
             f"normal {np.round(n, 9).tolist()}")
    return _assemble(geo.GenerateMesh(maxh=maxh), mats, maxh, who, extra)
