"""Geometry pipeline of the 3D viewer: surfaces, mode shapes on their nodes, colours.

Plain numpy, no viewer engine. An appendage's :class:`structures.hybrid.ModeShapes` (nodes in
its frame Ra, origin at the interface point P, SI units) becomes a :class:`SurfaceMesh`: only
the nodes that a triangle or a line element uses are kept (the interior nodes of a solid mesh
are not sent to the browser), faces shared by two solid elements are dropped (they are
inside), and a surface larger than ``max_triangles`` is decimated by vertex clustering. Every
such reduction is recorded in the mesh's ``notes``.

Nastran decks: :func:`nastran_mesh_report` counts what is drawn (CQUAD4, CTRIA3 as triangles;
CBAR, CBEAM, CROD as lines; CHEXA, CPENTA, CTETRA by their boundary faces) and what is not
(other cards, lumped masses, elements on grids without printed eigenvectors), so that an
unsupported element is reported instead of crashing the view.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np

from mbs_io import read_only

from mbs_jitter.errors import InputError
from structures.hybrid import ModeShapes

__all__ = [
    "ViewerError",
    "SurfaceMesh",
    "MeshReport",
    "DEFAULT_MAX_TRIANGLES",
    "surface_from_shapes",
    "displacement_colours",
    "nastran_mesh_report",
    "DRAWN_ELEMENTS",
]

#: default limit of triangles sent per appendage (decimated above it)
DEFAULT_MAX_TRIANGLES = 20000

#: Nastran element types drawn, and how
DRAWN_ELEMENTS = MappingProxyType({
    "CQUAD4": "two triangles", "CTRIA3": "triangle", "CBAR": "line", "CBEAM": "line", "CROD": "line",
    "CHEXA": "boundary faces", "CPENTA": "boundary faces", "CTETRA": "boundary faces",
})


class ViewerError(InputError):
    """Invalid input of the viewer (names the object, the field and the value)."""


@dataclass(frozen=True)
class SurfaceMesh:
    """What is drawn of one appendage, in its frame Ra (origin P), SI units.

    Attributes
    ----------
    name : str
        appendage name.
    vertices_m : ndarray, shape (n, 3)
        vertex positions, m.
    triangles : ndarray, shape (t, 3)
        int, vertex indices.
    edges : ndarray, shape (e, 2)
        int, line elements (vertex indices).
    shapes : ndarray, shape (N, n, 3)
        translational mode shapes at the vertices, kg^-1/2 (mass-normalised).
    node_index : ndarray, shape (n,)
        index of each vertex in the original ModeShapes nodes (-1 for a vertex
        merged by decimation).
    notes : tuple of str
        what was dropped or decimated.
    """

    name: str
    vertices_m: np.ndarray
    triangles: np.ndarray
    edges: np.ndarray
    shapes: np.ndarray
    node_index: np.ndarray
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        v = np.array(self.vertices_m, dtype=float).reshape(-1, 3)
        n = v.shape[0]
        tri = np.array(self.triangles, dtype=np.int64).reshape(-1, 3)
        edg = np.array(self.edges, dtype=np.int64).reshape(-1, 2)
        phi = np.array(self.shapes, dtype=float)
        if phi.ndim != 3 or phi.shape[1:] != (n, 3):
            raise ViewerError(f"mesh {self.name!r}: field 'shapes' has shape {phi.shape}, expected (N, {n}, 3)")
        for fname, conn in (("triangles", tri), ("edges", edg)):
            if conn.size and (conn.min() < 0 or conn.max() >= n):
                raise ViewerError(f"mesh {self.name!r}: field {fname!r} refers to vertices outside 0..{n - 1}")
        if not (np.all(np.isfinite(v)) and np.all(np.isfinite(phi))):
            raise ViewerError(f"mesh {self.name!r}: non-finite vertex positions or mode shapes")
        object.__setattr__(self, "vertices_m", read_only(v, None))
        object.__setattr__(self, "triangles", read_only(tri, None))
        object.__setattr__(self, "edges", read_only(edg, None))
        object.__setattr__(self, "shapes", read_only(phi, None))
        object.__setattr__(self, "node_index", read_only(np.array(self.node_index, dtype=np.int64).reshape(n), None))
        object.__setattr__(self, "notes", tuple(self.notes))

    @property
    def n_modes(self) -> int:
        return int(self.shapes.shape[0])

    def deformation(self, eta) -> np.ndarray:
        """(n, 3) displacement of the vertices for modal coordinates ``eta`` (N,), m.

        Parameters
        ----------
        eta : array_like, shape (N,)
            the modal coordinates.

        Returns
        -------
        ndarray, shape (n, 3)
            the displacement of the vertices, m.
        """
        eta = np.asarray(eta, float).reshape(-1)
        if eta.shape != (self.n_modes,):
            raise ViewerError(f"mesh {self.name!r}: {eta.size} modal coordinates given for {self.n_modes} modes")
        return np.tensordot(eta, self.shapes, axes=1)


def _outer_faces(tri: np.ndarray) -> tuple[np.ndarray, int]:
    """Drop the triangles that appear twice (faces between two solid elements)."""
    if tri.shape[0] == 0:
        return tri, 0
    key = np.sort(tri, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    keep = counts[inv.reshape(-1)] == 1
    return tri[keep], int(np.count_nonzero(~keep))


def _cluster(vertices: np.ndarray, tri: np.ndarray, edges: np.ndarray, phi: np.ndarray, cell: float):
    """Vertex clustering on a grid of size ``cell``: merged vertices take the mean position and shape."""
    lo = vertices.min(axis=0)
    ijk = np.floor((vertices - lo) / cell).astype(np.int64)
    _, label = np.unique(ijk, axis=0, return_inverse=True)
    label = label.reshape(-1)
    m = int(label.max()) + 1
    count = np.bincount(label, minlength=m).astype(float)
    v = np.stack([np.bincount(label, vertices[:, k], m) for k in range(3)], axis=1) / count[:, None]
    p = np.zeros((phi.shape[0], m, 3))
    for k in range(3):
        for i in range(phi.shape[0]):
            p[i, :, k] = np.bincount(label, phi[i, :, k], m) / count
    t = label[tri]
    t = t[(t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2])]
    if t.shape[0]:
        _, first = np.unique(np.sort(t, axis=1), axis=0, return_index=True)
        t = t[np.sort(first)]
    e = label[edges]
    e = e[e[:, 0] != e[:, 1]]
    return v, t, e, p


def surface_from_shapes(name: str, shapes: ModeShapes, max_triangles: int = DEFAULT_MAX_TRIANGLES) -> SurfaceMesh:
    """The drawable surface of an appendage's mode shapes.

    Parameters
    ----------
    name : str
        appendage name (for the notes and errors).
    shapes : ModeShapes
        nodes (n, 3) m in Ra, mode shapes (N, n, 3), triangles and edges.
    max_triangles : int, optional
        largest number of triangles kept (>= 1); above it the surface is
        decimated by vertex clustering (merged vertices take the mean position and shape).

    Returns
    -------
    SurfaceMesh
        SurfaceMesh with only the nodes used by a triangle or an edge.
    """
    if not isinstance(shapes, ModeShapes):
        raise ViewerError(f"appendage {name!r}: mode shapes must be a ModeShapes, got {type(shapes).__name__}")
    if not isinstance(max_triangles, (int, np.integer)) or max_triangles < 1:
        raise ViewerError(f"appendage {name!r}: max_triangles = {max_triangles!r} must be an integer >= 1")
    notes: list[str] = []
    tri, n_inner = _outer_faces(np.asarray(shapes.triangles, dtype=np.int64))
    if n_inner:
        notes.append(f"{name}: {n_inner} faces shared by two solid elements dropped (inside the body)")
    edges = np.asarray(shapes.edges, dtype=np.int64)
    used = np.unique(np.concatenate([tri.reshape(-1), edges.reshape(-1)]))
    if used.size == 0:
        raise ViewerError(f"appendage {name!r}: the mode shapes have no triangles and no line elements to draw")
    n_all = shapes.nodes_m.shape[0]
    if used.size < n_all:
        notes.append(f"{name}: {n_all - used.size} of {n_all} nodes not on a drawn surface or line (not sent)")
    remap = np.full(n_all, -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    vertices = shapes.nodes_m[used]
    phi = shapes.phi[:, used, :]
    tri = remap[tri]
    edges = remap[edges]
    node_index = used.copy()
    if tri.shape[0] > max_triangles:
        n_before = tri.shape[0]
        # start from the mesh's own edge length and coarsen by 15 % steps: the finest grid under the limit
        ends = vertices[tri[:, [1, 2, 0]]] - vertices[tri]
        cell = float(np.mean(np.linalg.norm(ends, axis=2))) or 1.0
        for _ in range(200):
            v2, t2, e2, p2 = _cluster(vertices, tri, edges, phi, cell)
            if t2.shape[0] <= max_triangles:
                break
            cell *= 1.15
        vertices, tri, edges, phi = v2, t2, e2, p2
        node_index = np.full(vertices.shape[0], -1, dtype=np.int64)
        notes.append(f"{name}: surface decimated from {n_before} to {tri.shape[0]} triangles "
                     f"(vertex clustering, cell {cell:.3g} m; limit {max_triangles})")
    return SurfaceMesh(name, vertices, tri, edges, phi, node_index, tuple(notes))


#: colour map stops (value in [0, 1] -> RGB): blue, cyan, green, yellow, red
_STOPS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
_RGB = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 1.0], [0.0, 1.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 0.0]])


def displacement_colours(magnitude) -> np.ndarray:
    """RGB colours of displacement magnitudes, scaled by their maximum.

    Parameters
    ----------
    magnitude : array_like, shape (n,)
        displacement magnitudes, >= 0 (any length unit).

    Returns
    -------
    ndarray
        (n, 3) RGB in [0, 1]: blue no displacement, red the largest; all blue when every
        magnitude is zero.
    """
    m = np.asarray(magnitude, float).reshape(-1)
    if not np.all(np.isfinite(m)) or np.any(m < 0.0):
        raise ViewerError("displacement magnitudes must be finite and >= 0")
    top = float(m.max()) if m.size else 0.0
    s = m / top if top > 0.0 else np.zeros_like(m)
    return np.stack([np.interp(s, _STOPS, _RGB[:, k]) for k in range(3)], axis=1)


@dataclass(frozen=True)
class MeshReport:
    """What of a Nastran deck is drawn and what is not.

    Attributes
    ----------
    drawn : mapping[str, int]
        element type -> count of elements drawn.
    skipped : mapping[str, int]
        element type -> count of elements on a grid without a printed eigenvector.
    not_drawn : mapping[str, int]
        card name -> count of cards read but not drawn (lumped masses, rigid elements,
        unsupported cards the deck reader skipped).
    """

    drawn: Mapping[str, int] = field(default_factory=dict)
    skipped: Mapping[str, int] = field(default_factory=dict)
    not_drawn: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for k in ("drawn", "skipped", "not_drawn"):
            object.__setattr__(self, k, MappingProxyType(dict(getattr(self, k))))

    def lines(self) -> tuple[str, ...]:
        """Human-readable statements (empty parts left out).

        Returns
        -------
        tuple of str
            one statement per line.
        """
        out = []
        if self.drawn:
            out.append("drawn: " + ", ".join(f"{n} {t}" for t, n in sorted(self.drawn.items())))
        if self.skipped:
            out.append("not drawn (grid without eigenvector): "
                       + ", ".join(f"{n} {t}" for t, n in sorted(self.skipped.items())))
        if self.not_drawn:
            out.append("not drawn (unsupported or not a surface): "
                       + ", ".join(f"{n} {t}" for t, n in sorted(self.not_drawn.items())))
        return tuple(out)


def nastran_mesh_report(deck, grid_ids) -> MeshReport:
    """Count the deck's elements drawn on the grids ``grid_ids`` (those with mode shapes).

    Parameters
    ----------
    deck : BdfModel
        the bulk-data deck.
    grid_ids : array_like of int
        ids of the grids that carry mode shapes.

    Returns
    -------
    MeshReport
        MeshReport of the elements drawn, skipped and not drawn.
    """
    have = {int(g) for g in np.asarray(grid_ids).reshape(-1)}
    drawn: dict[str, int] = {}
    skipped: dict[str, int] = {}
    not_drawn: dict[str, int] = {}
    for e in deck.elements.values():
        if e.type not in DRAWN_ELEMENTS:
            not_drawn[e.type] = not_drawn.get(e.type, 0) + 1
        elif all(int(g) in have for g in e.nodes):
            drawn[e.type] = drawn.get(e.type, 0) + 1
        else:
            skipped[e.type] = skipped.get(e.type, 0) + 1
    if deck.masses:
        not_drawn["CONM2"] = len(deck.masses)
    if deck.rbe2:
        not_drawn["RBE2"] = len(deck.rbe2)
    for card, n in deck.unsupported.items():
        not_drawn[card] = not_drawn.get(card, 0) + int(n)
    return MeshReport(drawn, skipped, not_drawn)
