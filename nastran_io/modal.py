"""Mass matrices, rigid-body modes and participation factors from parsed Nastran data.

Everything here works in the run's own units and in the basic frame. The lumped mass
matrix reproduces Nastran's default (PARAM,COUPMASS off) mass model of the elements
read: bars and rods half their mass ``(rho A + nsm) L`` on the translations of each end,
beams also half their axial rotational inertia ``rho (I1 + I2) L`` on each end, shells
``(rho t + nsm) area`` (t the area mean of the corner thicknesses T1..T4 interpolated over
the element, PSHELL T where they are blank) and solids ``rho V`` shared equally by their
corner grids, CONM2 as a rigid 6x6 mass (offset and inertia). It is in deck mass units:
multiply by WTMASS.
"""

from __future__ import annotations

import numpy as np

from .bdf import BdfModel
from .errors import NastranDataError
from .results import Eigenvectors

__all__ = ["lumped_mass_matrix", "rigid_body_modes", "vectors_in_basic",
           "participation_factors", "skew3", "rigid_transform", "shell_corner_thickness",
           "shell_thickness_means"]

_GAUSS3 = (np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)]), np.array([5.0, 8.0, 5.0]) / 9.0)
#: degree-3 rule on the triangle (barycentric points, weights summing to 1; Strang and Fix)
_TRI3 = (np.array([[1 / 3, 1 / 3, 1 / 3], [0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]]),
         np.array([-27.0, 25.0, 25.0, 25.0]) / 48.0)


def shell_corner_thickness(model: BdfModel, e) -> np.ndarray:
    """Corner thicknesses (k,) of a CQUAD4 / CTRIA3: T1..Tk of the card (relative to the PSHELL
    T when TFLAG = 1), the PSHELL T where blank. Deck length units.

    Parameters
    ----------
    model : BdfModel
        the deck.
    e : Element
        the shell element.

    Returns
    -------
    ndarray, shape (k,)
        the corner thicknesses, deck length units.

    Raises
    ------
    NastranDataError
        The element's property is not a PSHELL.
    """
    prop = model.properties.get(e.pid)
    if prop is None or prop.type != "PSHELL":
        raise NastranDataError(f"{model.path}: shell {e.id}: property {e.pid} is not a PSHELL")
    tc = np.full(len(e.nodes), prop.t)
    if e.thickness is not None:
        tc = np.array([prop.t if t is None else (t * prop.t if e.tflag == 1 else t) for t in e.thickness])
    return tc


def shell_thickness_means(P, tc) -> tuple[float, float]:
    """Area means of the thickness t and of t^3 over a shell element whose corner thicknesses
    ``tc`` (k,) are interpolated like its displacements (bilinear CQUAD4, linear CTRIA3).

    Parameters
    ----------
    P : array_like, shape (k, 3)
        corner coordinates, k = 3 or 4.
    tc : array_like, shape (k,)
        corner thicknesses.

    Returns
    -------
    tuple[float, float]
        (mean t, mean t^3), exact for the interpolated field (3 x 3 Gauss points on the
        quadrilateral, the degree-3 rule on the triangle).
    """
    P = np.asarray(P, float)
    tc = np.asarray(tc, float)
    if P.shape[0] == 3:
        pts, wts = _TRI3
        t = pts @ tc
        return float(wts @ t), float(wts @ t ** 3)
    (g, wg), num1, num3, den = _GAUSS3, 0.0, 0.0, 0.0
    for a, wa in zip(g, wg):
        for b, wb in zip(g, wg):
            N = 0.25 * np.array([(1 - a) * (1 - b), (1 + a) * (1 - b), (1 + a) * (1 + b), (1 - a) * (1 + b)])
            dNa = 0.25 * np.array([-(1 - b), 1 - b, 1 + b, -(1 + b)])
            dNb = 0.25 * np.array([-(1 - a), -(1 + a), 1 + a, 1 - a])
            J = wa * wb * float(np.linalg.norm(np.cross(dNa @ P, dNb @ P)))
            t = float(N @ tc)
            num1, num3, den = num1 + J * t, num3 + J * t ** 3, den + J
    return num1 / den, num3 / den


def skew3(v) -> np.ndarray:
    """Skew matrix with ``skew3(a) @ b == cross(a, b)``.

    Parameters
    ----------
    v : array_like, shape (3,)
        the vector.

    Returns
    -------
    ndarray, shape (3, 3)
        its cross-product matrix.
    """
    x, y, z = np.asarray(v, float).reshape(3)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rigid_transform(r) -> np.ndarray:
    """6x6 T with [v_Q; w] = T [v_P; w] for a point Q at ``r = Q - P`` (rigid motion).

    Parameters
    ----------
    r : array_like, shape (3,)
        ``Q - P``.

    Returns
    -------
    ndarray, shape (6, 6)
        the transform T.
    """
    T = np.eye(6)
    T[:3, 3:] = -skew3(r)
    return T


def rigid_body_modes(xyz, reference) -> np.ndarray:
    """(6n, 6) rigid-body motions about ``reference`` of grids at ``xyz`` (n, 3), basic frame.

    Column k is the unit translation (k < 3) or unit rotation (k >= 3) about the reference;
    rows are T1 T2 T3 R1 R2 R3 of each grid in turn.

    Parameters
    ----------
    xyz : array_like, shape (n, 3)
        the grids' positions, basic frame.
    reference : array_like, shape (3,)
        the reference point, basic frame.

    Returns
    -------
    ndarray, shape (6n, 6)
        the rigid-body motions.
    """
    xyz = np.asarray(xyz, float).reshape(-1, 3)
    ref = np.asarray(reference, float).reshape(3)
    R = np.zeros((6 * xyz.shape[0], 6))
    for i, p in enumerate(xyz):
        R[6 * i:6 * i + 6] = rigid_transform(p - ref)
    return R


def _tri_area(a, b, c) -> float:
    return 0.5 * float(np.linalg.norm(np.cross(b - a, c - a)))


def _tet_volume(a, b, c, d) -> float:
    return abs(float(np.dot(b - a, np.cross(c - a, d - a)))) / 6.0


_TETS = {
    "CTETRA": [(0, 1, 2, 3)],
    "CPENTA": [(0, 1, 2, 3), (1, 2, 3, 4), (2, 3, 4, 5)],
    "CHEXA": [(0, 1, 3, 4), (1, 2, 3, 6), (1, 4, 5, 6), (3, 4, 6, 7), (1, 3, 4, 6)],
}


def lumped_mass_matrix(model: BdfModel, grid_ids=None) -> tuple[np.ndarray, np.ndarray]:
    """Lumped 6-DOF-per-grid mass matrix of the deck, basic frame, deck mass units.

    Parameters
    ----------
    model : BdfModel
        the deck.
    grid_ids : sequence of int or None, optional
        grids to include, in order (default: every grid, sorted).

    Returns
    -------
    grid_ids : ndarray, shape (n,)
        the grids, in the order of the matrix.
    M : ndarray, shape (6n, 6n)
        the mass matrix. Multiply M by WTMASS for the run's mass units.

    Raises
    ------
    NastranDataError
        An element refers to a grid, property or material that is not defined, or a
        shell/solid property whose mass cannot be formed.
    """
    ids = np.array(sorted(model.grids) if grid_ids is None else list(grid_ids), dtype=int)
    index = {int(g): k for k, g in enumerate(ids)}
    n = ids.size
    M = np.zeros((6 * n, 6 * n))
    xyz = {int(g): model.grid_basic(int(g)) for g in model.grids}

    def add_translational(g: int, m: float) -> None:
        k = index.get(g)
        if k is not None:
            M[6 * k:6 * k + 3, 6 * k:6 * k + 3] += m * np.eye(3)

    def material(pid: int, eid: int):
        prop = model.property_of(eid, pid)
        mat = model.materials.get(prop.mid)
        if mat is None and prop.mid:
            raise NastranDataError(f"{model.path}: property {pid} refers to undefined material {prop.mid}")
        return prop, (mat.rho if mat is not None else 0.0)

    for e in model.elements.values():
        for g in e.nodes:
            if g not in xyz:
                raise NastranDataError(f"{model.path}: element {e.id} refers to undefined grid {g}")
        pts = [xyz[g] for g in e.nodes]
        if e.type in ("CBAR", "CBEAM", "CROD"):
            prop, rho = material(e.pid, e.id)
            axis = pts[1] - pts[0]
            L = float(np.linalg.norm(axis))
            m = (rho * prop.A + prop.nsm) * L
            for g in e.nodes:
                add_translational(g, 0.5 * m)
            if e.type == "CBEAM" and L > 0.0:
                ex = axis / L
                Jr = 0.5 * rho * (prop.I1 + prop.I2) * L
                for g in e.nodes:
                    k = index.get(g)
                    if k is not None:
                        M[6 * k + 3:6 * k + 6, 6 * k + 3:6 * k + 6] += Jr * np.outer(ex, ex)
        elif e.type in ("CQUAD4", "CTRIA3"):
            prop, rho = material(e.pid, e.id)
            if e.type == "CTRIA3":
                area = _tri_area(*pts)
            else:
                area = _tri_area(pts[0], pts[1], pts[2]) + _tri_area(pts[0], pts[2], pts[3])
            t_mean = shell_thickness_means(np.array(pts), shell_corner_thickness(model, e))[0]
            m = (rho * t_mean + prop.nsm) * area
            for g in e.nodes:
                add_translational(g, m / len(e.nodes))
        elif e.type in _TETS:
            mat_rho = 0.0
            prop = model.properties.get(e.pid)
            if prop is not None and prop.mid in model.materials:
                mat_rho = model.materials[prop.mid].rho
            else:
                raise NastranDataError(
                    f"{model.path}: solid element {e.id}: property {e.pid} (PSOLID) is not read; "
                    "its mass cannot be formed")
            vol = sum(_tet_volume(*(pts[i] for i in t)) for t in _TETS[e.type])
            for g in e.nodes:
                add_translational(g, mat_rho * vol / len(e.nodes))
    for cm in model.masses.values():
        k = index.get(cm.grid)
        if cm.grid not in xyz:
            raise NastranDataError(f"{model.path}: CONM2 {cm.id} refers to undefined grid {cm.grid}")
        if k is None:
            continue
        if cm.cid == -1:
            offset = np.asarray(cm.offset, float) - xyz[cm.grid]
            A = np.eye(3)
        else:
            A = model.coord(cm.cid).axes
            offset = A @ np.asarray(cm.offset, float)
        J = A @ cm.inertia @ A.T
        S = skew3(offset)
        block = np.zeros((6, 6))
        block[:3, :3] = cm.mass * np.eye(3)
        block[:3, 3:] = -cm.mass * S
        block[3:, :3] = cm.mass * S
        block[3:, 3:] = J - cm.mass * S @ S
        M[6 * k:6 * k + 6, 6 * k:6 * k + 6] += block
    return ids, M


def vectors_in_basic(vectors: Eigenvectors, model: BdfModel | None) -> np.ndarray:
    """Eigenvector values (N, n, 6) rotated from each grid's displacement frame to basic.

    Without a deck the values are returned as printed (displacement frames taken as basic).

    Parameters
    ----------
    vectors : Eigenvectors
        the eigenvectors of an f06.
    model : BdfModel or None
        the deck that defines the grids' displacement frames.

    Returns
    -------
    ndarray, shape (N, n, 6)
        the values in the basic frame.
    """
    vals = np.array(vectors.values, dtype=float)
    if model is None:
        return vals
    for j, g in enumerate(vectors.grid_ids):
        grid = model.grids.get(int(g))
        if grid is None or grid.cd == 0:
            continue
        A = model.displacement_axes(int(g))
        vals[:, j, :3] = vals[:, j, :3] @ A.T
        vals[:, j, 3:] = vals[:, j, 3:] @ A.T
    return vals


def participation_factors(phi_flat, mass, rigid) -> np.ndarray:
    """Participation factors ``L = (Phi^T M R)^T`` (6, N).

    Parameters
    ----------
    phi_flat : array_like, shape (N, d)
        mode shapes on d DOFs (mass-normalised for the hybrid model).
    mass : array_like, shape (d, d)
        mass matrix on the same DOFs.
    rigid : array_like, shape (d, 6)
        rigid-body motions on the same DOFs.

    Returns
    -------
    ndarray, shape (6, N)
        the participation factors ``L``.
    """
    phi = np.asarray(phi_flat, float)
    return (phi @ np.asarray(mass, float) @ np.asarray(rigid, float)).T
