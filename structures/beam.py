"""3D Euler-Bernoulli frame beams (6 DOF a node), lumped masses, springs.

Element matrices follow Przemieniecki, *Theory of Matrix Structural Analysis*
(1968), ch. 5 and 11: two-node prismatic beam with axial, torsional and two
bending actions (no shear deformation, no offsets), consistent or lumped mass.

Degrees of freedom, node-major, in the global frame::

    [u_x, u_y, u_z, theta_x, theta_y, theta_z] of node 0, then node 1, ...

Local element axes (the Nastran CBAR/CBEAM convention): x_e from node A to
node B; the orientation vector ``v`` lies in the x_e-y_e plane ("plane 1");
``z_e = x_e x v / |x_e x v|``, ``y_e = z_e x x_e``. The section property
``iz_m4`` (Nastran I1) resists bending in the x_e-y_e plane, ``iy_m4``
(Nastran I2) bending in the x_e-z_e plane, ``j_m4`` is the torsion constant.

The public functions return plain numpy / scipy.sparse arrays in SI units;
:mod:`structures.fem` builds whole models (rigid links, supports) from them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from structures.errors import StructuresInputError

__all__ = [
    "BeamError",
    "BeamSection",
    "element_axes",
    "local_stiffness",
    "local_mass",
    "element_matrices",
    "assemble_frame",
    "FrameMatrices",
    "point_mass_matrix",
    "spring_matrix",
]


class BeamError(StructuresInputError):
    """Invalid beam data (names the field, element and value)."""


def _positive(name: str, value: float, allow_zero: bool = False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise BeamError(f"beam section: field {name!r} = {value!r} is not a number") from None
    if not np.isfinite(v) or v < 0.0 or (v == 0.0 and not allow_zero):
        rng = ">= 0" if allow_zero else "> 0"
        raise BeamError(f"beam section: field {name!r} = {value!r} must be finite and {rng}")
    return v


@dataclass(frozen=True)
class BeamSection:
    """Prismatic beam section and material, SI units.

    Attributes
    ----------
    area_m2 : float
        cross-section area A, m^2.
    iy_m4 : float
        second moment about the local y_e axis (bending in the x_e-z_e plane; Nastran I2), m^4.
    iz_m4 : float
        second moment about the local z_e axis (bending in the x_e-y_e plane; Nastran I1), m^4.
    j_m4 : float
        torsion constant J, m^4.
    e_pa : float
        Young's modulus E, Pa.
    g_pa : float
        shear modulus G, Pa.
    rho_kg_m3 : float
        density, kg/m^3 (may be 0 for a massless beam).
    nsm_kg_m : float
        non-structural mass per unit length, kg/m (translational only).
    ip_m4 : float or None
        polar second moment for the torsional mass inertia rho*Ip, m^4; ``None`` means
        ``iy_m4 + iz_m4`` (exact for any section).
    shear_area_y_m2, shear_area_z_m2 : float or None
        effective shear areas for shear along y_e (bending in the
        x_e-y_e plane, with ``iz_m4``) and along z_e (with ``iy_m4``), m^2 (Nastran K1 A, K2 A);
        ``None``: no shear deformation (Euler-Bernoulli). With a shear area the stiffness is
        Przemieniecki's shear-deformable (Timoshenko) beam, Eq. 5.116 with
        ``Phi = 12 E I / (G A_s L^2)``; the mass stays the Euler-Bernoulli one.
    """

    area_m2: float
    iy_m4: float
    iz_m4: float
    j_m4: float
    e_pa: float
    g_pa: float
    rho_kg_m3: float
    nsm_kg_m: float = 0.0
    ip_m4: float | None = None
    shear_area_y_m2: float | None = None
    shear_area_z_m2: float | None = None

    def __post_init__(self) -> None:
        for name in ("area_m2", "iy_m4", "iz_m4", "j_m4", "e_pa", "g_pa"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        for name in ("rho_kg_m3", "nsm_kg_m"):
            object.__setattr__(self, name, _positive(name, getattr(self, name), allow_zero=True))
        if self.ip_m4 is not None:
            object.__setattr__(self, "ip_m4", _positive("ip_m4", self.ip_m4, allow_zero=True))
        for name in ("shear_area_y_m2", "shear_area_z_m2"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _positive(name, getattr(self, name)))

    @property
    def polar_m4(self) -> float:
        """Polar second moment used for the torsional inertia, m^4."""
        return self.iy_m4 + self.iz_m4 if self.ip_m4 is None else self.ip_m4

    @property
    def mass_per_length_kg_m(self) -> float:
        """Mass per unit length, rho A + nsm, kg/m."""
        return self.rho_kg_m3 * self.area_m2 + self.nsm_kg_m

    @classmethod
    def tube(
        cls, outer_diameter_m: float, wall_m: float, e_pa: float, g_pa: float, rho_kg_m3: float
    ) -> "BeamSection":
        """Circular tube of outer diameter ``outer_diameter_m`` and wall ``wall_m`` (exact formulas).

        Parameters
        ----------
        outer_diameter_m : float
            the outer diameter, m (> 0).
        wall_m : float
            the wall thickness, m (> 0).
        e_pa : float
            Young's modulus, Pa (> 0).
        g_pa : float
            shear modulus, Pa (> 0).
        rho_kg_m3 : float
            density, kg/m^3 (>= 0).

        Returns
        -------
        BeamSection
            the section.

        Raises
        ------
        BeamError
            A dimension or material constant that is not > 0, or a wall of half the outer diameter or more.
        """
        do = _positive("outer_diameter_m", outer_diameter_m)
        t = _positive("wall_m", wall_m)
        if not t < do / 2.0:
            raise BeamError(
                f"beam section: field 'wall_m' = {t!r} must be < outer_diameter_m / 2 = {do / 2.0!r}"
            )
        di = do - 2.0 * t
        area = np.pi / 4.0 * (do**2 - di**2)
        inertia = np.pi / 64.0 * (do**4 - di**4)
        return cls(area, inertia, inertia, 2.0 * inertia, e_pa, g_pa, rho_kg_m3)

    @classmethod
    def rectangle(
        cls, width_y_m: float, height_z_m: float, e_pa: float, g_pa: float, rho_kg_m3: float
    ) -> "BeamSection":
        """Solid rectangle b (along y_e) x h (along z_e); J from Roark's series approximation.

        Parameters
        ----------
        width_y_m : float
            b, along y_e, m (> 0).
        height_z_m : float
            h, along z_e, m (> 0).
        e_pa : float
            Young's modulus, Pa (> 0).
        g_pa : float
            shear modulus, Pa (> 0).
        rho_kg_m3 : float
            density, kg/m^3 (>= 0).

        Returns
        -------
        BeamSection
            the section.

        Raises
        ------
        BeamError
            A dimension or material constant that is not > 0.
        """
        b = _positive("width_y_m", width_y_m)
        h = _positive("height_z_m", height_z_m)
        a, c = max(b, h), min(b, h)
        # Roark's Formulas for Stress and Strain, table 10.7, case 4 (rectangle, a >= c)
        j = a * c**3 * (1.0 / 3.0 - 0.21 * (c / a) * (1.0 - (c / a) ** 4 / 12.0))
        return cls(b * h, b * h**3 / 12.0, h * b**3 / 12.0, j, e_pa, g_pa, rho_kg_m3)


def element_axes(xa, xb, v) -> tuple[float, np.ndarray]:
    """Length and local axes of a beam element.

    Parameters
    ----------
    xa, xb : array_like, shape (3,)
        end node coordinates, m.
    v : array_like, shape (3,)
        orientation vector (in the x_e-y_e plane), any length.

    Returns
    -------
    length_m : float
        the element's length, m.
    axes : ndarray, shape (3, 3)
        rows are x_e, y_e, z_e in global components.
    """
    xa = np.asarray(xa, float).reshape(3)
    xb = np.asarray(xb, float).reshape(3)
    d = xb - xa
    length = float(np.linalg.norm(d))
    if not length > 0.0:
        raise BeamError(f"beam element of zero length between {xa.tolist()} and {xb.tolist()}")
    ex = d / length
    z = np.cross(ex, np.asarray(v, float).reshape(3))
    nz = float(np.linalg.norm(z))
    if nz < 1e-9 * max(1.0, float(np.linalg.norm(v))):
        raise BeamError(
            f"beam orientation vector {np.asarray(v).tolist()} is parallel to the element axis "
            f"{ex.tolist()} (from {xa.tolist()} to {xb.tolist()})"
        )
    ez = z / nz
    ey = np.cross(ez, ex)
    return length, np.vstack([ex, ey, ez])


def local_stiffness(length_m: float, s: BeamSection) -> np.ndarray:
    """12x12 stiffness matrix in local element axes (Przemieniecki 1968, Eq. 5.116).

    Shear deformation enters through ``Phi = 12 E I / (G A_s L^2)`` when the section has
    shear areas (``Phi = 0``: Euler-Bernoulli).

    Parameters
    ----------
    length_m : float
        element length, m.
    s : BeamSection
        section and material.

    Returns
    -------
    ndarray, shape (12, 12)
        array, local DOF order ``[u, v, w, theta_x, theta_y, theta_z]`` at A then B.
    """
    L = float(length_m)
    k = np.zeros((12, 12))
    ea = s.e_pa * s.area_m2 / L
    gj = s.g_pa * s.j_m4 / L
    k[0, 0] = k[6, 6] = ea
    k[0, 6] = k[6, 0] = -ea
    k[3, 3] = k[9, 9] = gj
    k[3, 9] = k[9, 3] = -gj
    # bending in x-y (v, theta_z): dofs 1, 5, 7, 11 with EI_z
    # bending in x-z (w, theta_y): dofs 2, 4, 8, 10 with EI_y (theta_y = -dw/dx)
    planes = (((1, 5, 7, 11), s.e_pa * s.iz_m4, s.shear_area_y_m2, 1.0),
              ((2, 4, 8, 10), s.e_pa * s.iy_m4, s.shear_area_z_m2, -1.0))
    for (i1, i2, i3, i4), ei, a_s, sg in planes:
        phi = 0.0 if a_s is None else 12.0 * ei / (s.g_pa * a_s * L**2)
        b = ei / (L**3 * (1.0 + phi)) * np.array(
            [
                [12.0, sg * 6 * L, -12.0, sg * 6 * L],
                [sg * 6 * L, (4.0 + phi) * L**2, -sg * 6 * L, (2.0 - phi) * L**2],
                [-12.0, -sg * 6 * L, 12.0, -sg * 6 * L],
                [sg * 6 * L, (2.0 - phi) * L**2, -sg * 6 * L, (4.0 + phi) * L**2],
            ]
        )
        idx = [i1, i2, i3, i4]
        k[np.ix_(idx, idx)] += b
    return k


def local_mass(length_m: float, s: BeamSection, lumped: bool = False) -> np.ndarray:
    """12x12 mass matrix in local element axes.

    Consistent: Przemieniecki (1968), Eq. 11.41 (translational inertia of rho A + nsm and
    torsional inertia rho Ip; the rotary inertia of bending is neglected, Euler-Bernoulli).
    Lumped: half the translational mass at each node, half the torsional inertia
    about the element axis at each node, no rotary inertia of bending.

    Parameters
    ----------
    length_m : float
        element length, m.
    s : BeamSection
        section and material.
    lumped : bool, optional
        lumped instead of consistent.

    Returns
    -------
    ndarray, shape (12, 12)
        array in local axes, kg, kg m, kg m^2 blocks.
    """
    L = float(length_m)
    m = s.mass_per_length_kg_m * L
    it = s.rho_kg_m3 * s.polar_m4 * L
    M = np.zeros((12, 12))
    if lumped:
        for i in (0, 1, 2, 6, 7, 8):
            M[i, i] = m / 2.0
        M[3, 3] = M[9, 9] = it / 2.0
        return M
    M[0, 0] = M[6, 6] = m / 3.0
    M[0, 6] = M[6, 0] = m / 6.0
    M[3, 3] = M[9, 9] = it / 3.0
    M[3, 9] = M[9, 3] = it / 6.0
    for idx, sg in (((1, 5, 7, 11), 1.0), ((2, 4, 8, 10), -1.0)):
        b = m / 420.0 * np.array(
            [
                [156.0, sg * 22 * L, 54.0, -sg * 13 * L],
                [sg * 22 * L, 4 * L**2, sg * 13 * L, -3 * L**2],
                [54.0, sg * 13 * L, 156.0, -sg * 22 * L],
                [-sg * 13 * L, -3 * L**2, -sg * 22 * L, 4 * L**2],
            ]
        )
        M[np.ix_(idx, idx)] += b
    return M


def _rotation12(axes: np.ndarray) -> np.ndarray:
    T = np.zeros((12, 12))
    for i in range(4):
        T[3 * i : 3 * i + 3, 3 * i : 3 * i + 3] = axes
    return T


def element_matrices(xa, xb, v, section: BeamSection, lumped: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Global 12x12 stiffness and mass matrices of one beam element.

    Parameters
    ----------
    xa, xb : array_like, shape (3,)
        end node coordinates, m.
    v : array_like, shape (3,)
        orientation vector in the element's x_e-y_e plane.
    section : BeamSection
        the element's section and material.
    lumped : bool, optional
        lumped instead of consistent mass.

    Returns
    -------
    K : ndarray, shape (12, 12)
        N/m, N, N m blocks.
    M : ndarray, shape (12, 12)
        kg, kg m, kg m^2 blocks.
    """
    length, axes = element_axes(xa, xb, v)
    T = _rotation12(axes)
    return T.T @ local_stiffness(length, section) @ T, T.T @ local_mass(length, section, lumped) @ T


@dataclass(frozen=True)
class FrameMatrices:
    """Assembled frame: sparse K and M on 6 DOF a node (node-major order).

    Attributes
    ----------
    K : scipy.sparse.csr_matrix
        (6n, 6n) scipy.sparse.csr_matrix stiffness.
    M : scipy.sparse.csr_matrix
        (6n, 6n) scipy.sparse.csr_matrix mass.
    """

    K: sp.csr_matrix
    M: sp.csr_matrix


def assemble_frame(
    nodes_m,
    elements,
    sections: BeamSection | list[BeamSection] | tuple[BeamSection, ...],
    orientations,
    lumped: bool = False,
) -> FrameMatrices:
    """Assemble global sparse stiffness and mass matrices of a 3D frame.

    Parameters
    ----------
    nodes_m : array_like, shape (n, 3)
        node coordinates, m.
    elements : array_like, shape (e, 2)
        int, node indices (A, B) of each element.
    sections : BeamSection or sequence of BeamSection
        one section for all elements, or a sequence of e sections.
    orientations : array_like, shape (3,) or (e, 3)
        one orientation vector for all elements, or (e, 3), one per element.
    lumped : bool, optional
        lumped instead of consistent mass.

    Returns
    -------
    FrameMatrices
        FrameMatrices with K, M of shape (6n, 6n); node i owns DOFs 6i..6i+5.
    """
    nodes = np.asarray(nodes_m, float)
    if nodes.ndim != 2 or nodes.shape[1] != 3:
        raise BeamError(f"frame: field 'nodes_m' has shape {nodes.shape}, expected (n, 3)")
    elems = np.asarray(elements, dtype=int).reshape(-1, 2)
    n, ne = nodes.shape[0], elems.shape[0]
    if ne and (elems.min() < 0 or elems.max() >= n):
        raise BeamError(f"frame: field 'elements' refers to node indices outside 0..{n - 1}")
    if isinstance(sections, BeamSection):
        secs = [sections] * ne
    else:
        secs = list(sections)
        if len(secs) != ne:
            raise BeamError(f"frame: {len(secs)} sections given for {ne} elements")
    ori = np.asarray(orientations, float)
    ori = np.broadcast_to(ori, (ne, 3)) if ori.shape == (3,) else ori
    if ori.shape != (ne, 3):
        raise BeamError(f"frame: field 'orientations' has shape {ori.shape}, expected (3,) or ({ne}, 3)")
    rows, cols, kv, mv = [], [], [], []
    for e, (a, b) in enumerate(elems):
        try:
            Ke, Me = element_matrices(nodes[a], nodes[b], ori[e], secs[e], lumped)
        except BeamError as exc:
            raise BeamError(f"frame element {e} (nodes {a}, {b}): {exc}") from None
        dofs = np.r_[6 * a : 6 * a + 6, 6 * b : 6 * b + 6]
        r, c = np.meshgrid(dofs, dofs, indexing="ij")
        rows.append(r.ravel())
        cols.append(c.ravel())
        kv.append(Ke.ravel())
        mv.append(Me.ravel())
    nd = 6 * n
    if ne:
        rows_a, cols_a = np.concatenate(rows), np.concatenate(cols)
        K = sp.csr_matrix((np.concatenate(kv), (rows_a, cols_a)), shape=(nd, nd))
        M = sp.csr_matrix((np.concatenate(mv), (rows_a, cols_a)), shape=(nd, nd))
    else:
        K = sp.csr_matrix((nd, nd))
        M = sp.csr_matrix((nd, nd))
    return FrameMatrices(K, M)


def point_mass_matrix(mass_kg: float, offset_m=(0.0, 0.0, 0.0), inertia_kg_m2=None) -> np.ndarray:
    """6x6 mass matrix at a node of a rigid mass (like Nastran CONM2).

    Parameters
    ----------
    mass_kg : float
        mass, kg (>= 0).
    offset_m : array_like, shape (3,), optional
        centre of mass relative to the node, global axes, m.
    inertia_kg_m2 : array_like, shape (3, 3), optional
        inertia tensor about the centre of mass, global axes, kg m^2
        (``None``: zero, a point mass). Must be symmetric positive semi-definite.

    Returns
    -------
    ndarray
        (6, 6) ``[[m I, -m skew(c)], [m skew(c), J_G - m skew(c)^2]]`` (the
        :func:`structures.hybrid.rigid_mass_matrix` convention).
    """
    from structures.hybrid import rigid_mass_matrix

    m = _positive("mass_kg", mass_kg, allow_zero=True)
    J = np.zeros((3, 3)) if inertia_kg_m2 is None else np.asarray(inertia_kg_m2, float).reshape(3, 3)
    if not np.allclose(J, J.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(J).max())):
        raise BeamError(f"point mass: field 'inertia_kg_m2' is not symmetric: {J.tolist()}")
    if np.linalg.eigvalsh(J)[0] < -1e-12 * max(1.0, np.abs(J).max()):
        raise BeamError(f"point mass: field 'inertia_kg_m2' is not positive semi-definite: {J.tolist()}")
    return rigid_mass_matrix(m, offset_m, J)


def spring_matrix(stiffness6, axes=None) -> np.ndarray:
    """12x12 stiffness of a six-component spring between two nodes (like CBUSH).

    Parameters
    ----------
    stiffness6 : array_like, shape (6,)
        stiffnesses along and about the spring axes: three translational, N/m,
        then three rotational, N m/rad (>= 0).
    axes : array_like, shape (3, 3), optional
        rows are the spring axes in global components (orthonormal); ``None``: global.

    Returns
    -------
    ndarray
        (12, 12) ``[[k, -k], [-k, k]]`` with ``k = blockdiag(A^T diag(kt) A, A^T diag(kr) A)``.
        The two nodes are assumed coincident (no moment arm).
    """
    k6 = np.asarray(stiffness6, float).reshape(6)
    if np.any(~np.isfinite(k6)) or np.any(k6 < 0):
        raise BeamError(f"spring: field 'stiffness6' = {k6.tolist()} must be finite and >= 0")
    A = np.eye(3) if axes is None else np.asarray(axes, float).reshape(3, 3)
    if not np.allclose(A @ A.T, np.eye(3), atol=1e-9):
        raise BeamError(f"spring: field 'axes' is not orthonormal: {A.tolist()}")
    k = np.zeros((6, 6))
    k[:3, :3] = A.T @ np.diag(k6[:3]) @ A
    k[3:, 3:] = A.T @ np.diag(k6[3:]) @ A
    return np.block([[k, -k], [-k, k]])
