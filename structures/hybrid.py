"""The cantilever hybrid model of an appendage at its interface point P.

This is the meeting point of the packages: ``structures`` builds it from
finite elements, ``nastran_io`` data are turned into it, and ``mbs_jitter``
places it on a spacecraft. It is written in the appendage's own frame Ra,
SI units, at the interface point P (Sanfedino et al. 2017, Eq. 3)::

    [F ; T_P] = D_P [a_P ; w_dot] + L_P eta_ddot
    eta_ddot + 2 zeta omega eta_dot + omega^2 eta = -L_P^T [a_P ; w_dot]
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mbs_io import read_only
from structures.errors import StructuresInputError

__all__ = ["HybridModelError", "ModeShapes", "CantileverHybridModel"]


class HybridModelError(StructuresInputError):
    """Invalid cantilever hybrid model data (names the model, field and value)."""


def _as_array(name: str, field_name: str, value, shape: tuple) -> np.ndarray:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise HybridModelError(f"appendage {name!r}: field {field_name!r} is not numeric: {exc}") from None
    if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
        want = "x".join("N" if s is None else str(s) for s in shape)
        raise HybridModelError(
            f"appendage {name!r}: field {field_name!r} has shape {arr.shape}, expected ({want})"
        )
    if not np.all(np.isfinite(arr)):
        raise HybridModelError(f"appendage {name!r}: field {field_name!r} has non-finite entries")
    return read_only(arr, None)


@dataclass(frozen=True)
class ModeShapes:
    """Mode shapes on geometry, for the 3D viewer and for floating-frame bodies.

    Attributes
    ----------
    nodes_m : ndarray, shape (n, 3)
        node coordinates in the appendage frame Ra, origin at P, m.
    phi : ndarray, shape (N, n, 3)
        translational mode shapes of the N cantilever modes, mass-normalised
        (with the model's mass: phi_i^T M phi_i = 1, kg^-1/2).
    triangles : ndarray, shape (t, 3)
        int, surface triangles (node indices), may be empty.
    edges : ndarray, shape (e, 2)
        int, line elements (node indices), may be empty.
    """

    nodes_m: np.ndarray
    phi: np.ndarray
    triangles: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=int))
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))

    def __post_init__(self) -> None:
        nodes = _as_array("mode shapes", "nodes_m", self.nodes_m, (None, 3))
        phi = _as_array("mode shapes", "phi", self.phi, (None, nodes.shape[0], 3))
        tri = np.array(self.triangles, dtype=int).reshape(-1, 3)
        edg = np.array(self.edges, dtype=int).reshape(-1, 2)
        for fname, conn in (("triangles", tri), ("edges", edg)):
            if conn.size and (conn.min() < 0 or conn.max() >= nodes.shape[0]):
                raise HybridModelError(
                    f"mode shapes: field {fname!r} refers to node indices outside 0..{nodes.shape[0] - 1}"
                )
        tri, edg = read_only(tri, None), read_only(edg, None)
        object.__setattr__(self, "nodes_m", nodes)
        object.__setattr__(self, "phi", phi)
        object.__setattr__(self, "triangles", tri)
        object.__setattr__(self, "edges", edg)


@dataclass(frozen=True)
class CantileverHybridModel:
    """Cantilever hybrid (modal) model of one appendage at its interface point P.

    Attributes
    ----------
    name : str
        appendage name, used in every error message.
    D_P : ndarray, shape (6, 6)
        rigid-body mass matrix of the appendage at P in Ra, [kg, kg m, kg m^2]:
        ``[[m I, -m skew(PG)], [m skew(PG), J_P]]``.
    L_P : ndarray, shape (6, N)
        modal participation factors at P (``Phi^T M R_P`` transposed), [kg^1/2, kg^1/2 m].
    omega_rad_s : ndarray, shape (N,)
        cantilever pulsations, rad/s, > 0.
    zeta : ndarray, shape (N,)
        modal damping ratios in [0, 1).
    source : str
        where the data came from (file, mesh, typed in).
    assumptions : tuple of str
        statements the model rests on (reported with results).
    shapes : ModeShapes or None
        optional mode shapes on geometry.
    """

    name: str
    D_P: np.ndarray
    L_P: np.ndarray
    omega_rad_s: np.ndarray
    zeta: np.ndarray
    source: str = "direct entry"
    assumptions: tuple[str, ...] = ()
    shapes: ModeShapes | None = None

    #: relative tolerance on symmetry of D_P and on the indefiniteness of the residual mass
    SYMMETRY_RTOL = 1e-8
    RESIDUAL_RTOL = 1e-6

    def __post_init__(self) -> None:
        name = self.name
        if not isinstance(name, str) or not name:
            raise HybridModelError(f"appendage name must be a non-empty string, got {name!r}")
        D = _as_array(name, "D_P", self.D_P, (6, 6))
        L = np.array(self.L_P, dtype=float)
        if L.ndim == 1 and L.size == 0:
            L = L.reshape(6, 0)
        L = _as_array(name, "L_P", L, (6, None))
        n = L.shape[1]
        w = _as_array(name, "omega_rad_s", np.atleast_1d(np.asarray(self.omega_rad_s, float)).reshape(-1), (n,))
        z = _as_array(name, "zeta", np.atleast_1d(np.asarray(self.zeta, float)).reshape(-1), (n,))
        scale = float(np.max(np.abs(D))) or 1.0
        asym = float(np.max(np.abs(D - D.T)))
        if asym > self.SYMMETRY_RTOL * scale:
            raise HybridModelError(
                f"appendage {name!r}: field 'D_P' is not symmetric (max |D - D^T| = {asym:.3e})"
            )
        eig = np.linalg.eigvalsh(0.5 * (D + D.T))
        if eig[0] <= 0.0:
            raise HybridModelError(
                f"appendage {name!r}: field 'D_P' is not positive definite (smallest eigenvalue {eig[0]:.6g})"
            )
        bad = np.flatnonzero(w <= 0.0)
        if bad.size:
            raise HybridModelError(
                f"appendage {name!r}: field 'omega_rad_s'[{bad[0]}] = {w[bad[0]]:.6g} must be > 0"
            )
        bad = np.flatnonzero((z < 0.0) | (z >= 1.0))
        if bad.size:
            raise HybridModelError(
                f"appendage {name!r}: field 'zeta'[{bad[0]}] = {z[bad[0]]:.6g} is outside [0, 1)"
            )
        res = np.linalg.eigvalsh(D - L @ L.T)
        if res[0] < -self.RESIDUAL_RTOL * eig[-1]:
            raise HybridModelError(
                f"appendage {name!r}: residual mass D_P - L_P L_P^T is indefinite "
                f"(smallest eigenvalue {res[0]:.6g}, largest eigenvalue of D_P {eig[-1]:.6g}); "
                "L_P is inconsistent with D_P (wrong units or mode normalisation?)"
            )
        object.__setattr__(self, "D_P", D)
        object.__setattr__(self, "L_P", L)
        object.__setattr__(self, "omega_rad_s", w)
        object.__setattr__(self, "zeta", z)
        object.__setattr__(self, "assumptions", tuple(self.assumptions))

    @property
    def n_modes(self) -> int:
        return int(self.L_P.shape[1])

    @property
    def mass_kg(self) -> float:
        return float(self.D_P[0, 0])

    @property
    def residual_mass(self) -> np.ndarray:
        """D_P - L_P L_P^T, the mass not carried by the kept modes (6x6)."""
        return self.D_P - self.L_P @ self.L_P.T

    def effective_mass_fraction(self) -> np.ndarray:
        """Per rigid direction (6,), the fraction of diag(D_P) captured by the kept modes.

        Returns
        -------
        ndarray, shape (6,)
            the captured fraction of each diagonal term of D_P.
        """
        return np.einsum("ij,ij->i", self.L_P, self.L_P) / np.diag(self.D_P)

    def truncated(self, n_modes: int) -> "CantileverHybridModel":
        """A new model keeping the first ``n_modes`` modes.

        Parameters
        ----------
        n_modes : int
            the number of modes kept.

        Returns
        -------
        CantileverHybridModel
            the truncated model.
        """
        if not 0 <= n_modes <= self.n_modes:
            raise HybridModelError(
                f"appendage {self.name!r}: n_modes = {n_modes} outside 0..{self.n_modes}"
            )
        shapes = self.shapes
        if shapes is not None:
            shapes = ModeShapes(shapes.nodes_m, shapes.phi[:n_modes], shapes.triangles, shapes.edges)
        return CantileverHybridModel(
            self.name, self.D_P, self.L_P[:, :n_modes], self.omega_rad_s[:n_modes],
            self.zeta[:n_modes], self.source, self.assumptions, shapes,
        )


def rigid_mass_matrix(mass_kg: float, com_m, inertia_com_kg_m2) -> np.ndarray:
    """6x6 rigid-body mass matrix at the origin O of a body with the given mass properties.

    ``com_m`` is the centre of mass G relative to O; the inertia is about G.
    Returns ``[[m I, -m skew(OG)], [m skew(OG), J_G - m skew(OG)^2]]`` (force/torque at O
    for acceleration/angular acceleration at O).

    Parameters
    ----------
    mass_kg : float
        the body's mass, kg.
    com_m : array_like, shape (3,)
        the centre of mass G relative to O, m.
    inertia_com_kg_m2 : array_like, shape (3, 3)
        the inertia about G, kg m^2.

    Returns
    -------
    ndarray, shape (6, 6)
        the rigid-body mass matrix at O.
    """
    c = np.asarray(com_m, float).reshape(3)
    J = np.asarray(inertia_com_kg_m2, float).reshape(3, 3)
    S = skew(c)
    D = np.zeros((6, 6))
    D[:3, :3] = mass_kg * np.eye(3)
    D[:3, 3:] = -mass_kg * S
    D[3:, :3] = mass_kg * S
    D[3:, 3:] = J - mass_kg * S @ S
    return D


def skew(v) -> np.ndarray:
    """Skew-symmetric matrix with ``skew(v) @ w == cross(v, w)``.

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
