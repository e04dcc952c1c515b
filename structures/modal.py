"""Modal analysis of finite-element models and the cantilever hybrid model at an interface.

Eigenproblems ``K phi = omega^2 M phi`` are solved with ARPACK shift-invert
(:func:`scipy.sparse.linalg.eigsh`, ``sigma`` below the lowest eigenvalue so
free-free models with rigid-body modes factorise). Modes are mass-normalised
(``phi^T M phi = 1``) and signed so that their largest-magnitude component is
positive (the first one in DOF order on ties).

The cantilever hybrid model at P (Sanfedino et al. 2017, Eq. 3; the project's
:class:`structures.hybrid.CantileverHybridModel`): with R_P the six rigid-body
motions about P and Phi the modes clamped at P (all physical DOFs, zero at P)::

    D_P = R_P^T M R_P,    L_P = (Phi^T M R_P)^T.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from structures.errors import StructuresInputError
from structures.fem import FEModel
from structures.hybrid import CantileverHybridModel, ModeShapes

__all__ = [
    "ModalError",
    "EffectiveMassWarning",
    "ModalResult",
    "normalise_modes",
    "solve_modes",
    "cantilever_modes",
    "cantilever_hybrid",
    "effective_mass_fraction",
    "mode_shapes",
]

#: fraction of the rigid mass per direction below which a warning is issued
EFFECTIVE_MASS_THRESHOLD = 0.90
#: modes computed beyond the requested ones when completing the effective mass
_EXTRA_MODES = 10


class ModalError(StructuresInputError):
    """Invalid modal-analysis request (names the model, field and value)."""


class EffectiveMassWarning(UserWarning):
    """The kept modes capture less than 90 % of the rigid mass in some direction."""


@dataclass(frozen=True)
class ModalResult:
    """Modes of a finite-element model.

    Attributes
    ----------
    omega_rad_s : ndarray, shape (N,)
        pulsations, rad/s (rigid-body modes clipped at 0).
    phi : ndarray, shape (ndof, N)
        mass-normalised mode shapes on all physical DOFs of the model.
    clamped_dofs : tuple of int
        physical DOFs held at zero.
    """

    omega_rad_s: np.ndarray
    phi: np.ndarray
    clamped_dofs: tuple[int, ...] = ()

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.omega_rad_s / (2.0 * np.pi)


def normalise_modes(phi: np.ndarray, M) -> np.ndarray:
    """Mass-normalise mode shapes and fix their sign.

    Parameters
    ----------
    phi : ndarray, shape (n, N)
        mode shapes (columns).
    M : array_like, shape (n, n)
        mass matrix (dense or sparse).

    Returns
    -------
    ndarray
        (n, N) copy with ``phi_i^T M phi_i = 1`` and each column's largest-magnitude entry
        positive (the first one in index order on ties).
    """
    phi = np.array(phi, dtype=float, copy=True)
    gm = np.einsum("ij,ij->j", phi, M @ phi)
    phi /= np.sqrt(gm)
    idx = np.argmax(np.abs(phi), axis=0)
    sign = np.sign(phi[idx, np.arange(phi.shape[1])])
    sign[sign == 0] = 1.0
    return phi * sign


def _reduced(model: FEModel, clamped_dofs: np.ndarray):
    T, independent = model.constraint_map()
    keep = np.flatnonzero(~np.isin(independent, clamped_dofs))
    T = T[:, keep].tocsc()
    Kr = (T.T @ model.K @ T).tocsc()
    Mr = (T.T @ model.M @ T).tocsc()
    return T, 0.5 * (Kr + Kr.T), 0.5 * (Mr + Mr.T)


def solve_modes(
    model: FEModel,
    n_modes: int | None = None,
    clamped_nodes=(),
    max_frequency_hz: float | None = None,
    shift_hz: float = 0.01,
    extra_modes: int = 0,
) -> ModalResult:
    """Lowest modes of a model, free or with some nodes clamped.

    Parameters
    ----------
    model : FEModel
        the finite-element model (rigid links are eliminated first).
    n_modes : int or None, optional
        number of modes at least (>= 1); with ``max_frequency_hz`` the minimum kept.
    clamped_nodes : sequence of int, optional
        node indices whose DOFs are held at zero.
    max_frequency_hz : float or None, optional
        if given, return every mode up to this frequency (and at least ``n_modes``).
    shift_hz : float, optional
        the shift is ``sigma = -(2 pi shift_hz)^2`` (below the rigid-body modes).
    extra_modes : int, optional
        this many modes more than asked (same factorisation).

    Returns
    -------
    ModalResult
        ModalResult with modes on all physical DOFs.
    """
    if n_modes is None and max_frequency_hz is None:
        raise ModalError("solve_modes: give n_modes or max_frequency_hz")
    n_min = 1 if n_modes is None else int(n_modes)
    if n_min < 1:
        raise ModalError(f"solve_modes: n_modes = {n_modes!r} must be >= 1")
    clamped = np.concatenate([model.node_dofs(int(n)) for n in clamped_nodes]) if len(clamped_nodes) else np.zeros(0, int)
    T, Kr, Mr = _reduced(model, clamped)
    nr = Kr.shape[0]
    if n_min >= nr - 1:
        raise ModalError(f"solve_modes: n_modes = {n_min} must be < {nr - 1} (DOFs after constraints)")
    rigid = None
    if not clamped.size:
        # free model: deflate the rigid-body motions if they are exact zero-energy modes
        _, independent = model.constraint_map()
        B = model.rigid_body_modes(model.nodes_m.mean(axis=0))[independent]
        scale = abs(Kr).max() * np.abs(B).max()
        if np.abs(Kr @ B).max() <= 1e-8 * scale:
            rigid = B
    sigma = -((2.0 * np.pi * shift_hz) ** 2)
    OPinv = spla.LinearOperator(Kr.shape, matvec=_factorise((Kr - sigma * Mr).tocsc()), dtype=float)
    extra = int(extra_modes)
    if max_frequency_hz is None:
        k = n_min + extra
    else:
        w2max = (2.0 * np.pi * float(max_frequency_hz)) ** 2
        k = 2 * max(n_min, 12) + extra
    while True:
        k = min(k, nr - 2)
        lam, vec = _eigsh(Kr, Mr, k, sigma, OPinv, rigid)
        order = np.argsort(lam)
        lam, vec = lam[order], vec[:, order]
        if max_frequency_hz is None:
            break
        below = int(np.count_nonzero(lam <= w2max))
        if (lam[-1] > w2max and below + extra <= k) or k >= nr - 2:
            keep = min(k, max(n_min, below) + extra)
            lam, vec = lam[:keep], vec[:, :keep]
            break
        k = max(2 * k, below + extra + 8)
    vec = normalise_modes(vec, Mr)
    phi = np.asarray(T @ vec)
    omega = np.sqrt(np.clip(lam, 0.0, None))
    return ModalResult(omega, phi, tuple(int(d) for d in clamped))


def _eigsh(Kr, Mr, k: int, sigma: float, OPinv, rigid=None):
    """ARPACK shift-invert with a fixed start vector (reproducible) and a Rayleigh-Ritz clean-up.

    ``rigid`` (n, r): known zero-frequency modes (the rigid-body motions of a free model).
    They are projected out of the Krylov space (their shift-inverted eigenvalue would dwarf
    the elastic ones by many orders of magnitude and drown them in round-off) and returned
    first, with eigenvalue 0. The Rayleigh-Ritz step in the returned subspace separates
    near-copies of clustered modes; a rank-deficient subspace is recomputed with a larger
    Krylov space.
    """
    import scipy.linalg as la

    n = Kr.shape[0]
    v0 = np.random.default_rng(12345).standard_normal(n)
    op = OPinv
    r = 0
    if rigid is not None and rigid.shape[1]:
        B = rigid
        MB = Mr @ B
        G = np.linalg.inv(B.T @ MB)
        r = B.shape[1]

        def project(x: np.ndarray) -> np.ndarray:
            return x - B @ (G @ (MB.T @ x))

        op = spla.LinearOperator(Kr.shape, matvec=lambda b: project(OPinv.matvec(b)), dtype=float)
        v0 = project(v0)
    k_el = k - r
    if k_el <= 0:
        lam_r, c = la.eigh(B.T @ (Kr @ B), B.T @ MB)
        return np.zeros(k), (B @ c)[:, :k]
    ncv = min(n - 1, max(2 * k_el + 1, k_el + 20))
    for _ in range(3):
        lam, vec = spla.eigsh(Kr, k=k_el, M=Mr, sigma=sigma, which="LM", OPinv=op, v0=v0, ncv=ncv)
        if r:
            vec = np.hstack([B, vec])
        Mp = vec.T @ (Mr @ vec)
        Kp = vec.T @ (Kr @ vec)
        mu = np.linalg.eigvalsh(0.5 * (Mp + Mp.T))
        if mu[0] > 1e-8 * mu[-1]:
            lam, c = la.eigh(0.5 * (Kp + Kp.T), 0.5 * (Mp + Mp.T))
            if r:
                lam[:r] = 0.0
            return lam, vec @ c
        ncv = min(n - 1, 2 * ncv)
    raise ModalError(f"eigen solution did not converge to {k} independent modes ({n} DOFs)")


#: above this many DOFs the shifted matrix is factorised by NGSolve's sparse Cholesky
_CHOLESKY_MIN_DOF = 3000


def _factorise(A: sp.csc_matrix):
    """Solver of A x = b for the symmetric positive definite shifted matrix."""
    if A.shape[0] >= _CHOLESKY_MIN_DOF:
        from structures.solid import cholesky_solver

        return cholesky_solver(A)
    return spla.splu(A).solve


def cantilever_modes(model: FEModel, interface_node: int, n_modes: int | None = None,
                     max_frequency_hz: float | None = None, extra_modes: int = 0) -> ModalResult:
    """Cantilever modes: :func:`solve_modes` with the 6-DOF interface node clamped.

    Parameters
    ----------
    model : FEModel
        the finite-element model.
    interface_node : int
        the 6-DOF node at the interface point P.
    n_modes : int or None, optional
        as in :func:`solve_modes`.
    max_frequency_hz : float or None, optional
        as in :func:`solve_modes`.
    extra_modes : int, optional
        as in :func:`solve_modes`.

    Returns
    -------
    ModalResult
        ModalResult (zero at the interface DOFs).
    """
    if model.node_ndof[interface_node] != 6:
        raise ModalError(f"cantilever_modes: interface node {interface_node} must have 6 DOFs")
    return solve_modes(model, n_modes, (interface_node,), max_frequency_hz, extra_modes=extra_modes)


def effective_mass_fraction(D_P: np.ndarray, L_P: np.ndarray) -> np.ndarray:
    """Fraction of the rigid mass captured by the kept modes, per rigid direction.

    Parameters
    ----------
    D_P : ndarray, shape (6, 6)
        rigid mass matrix at P.
    L_P : ndarray, shape (6, N)
        participation factors at P.

    Returns
    -------
    ndarray, shape (6,)
        ``diag(L_P L_P^T) / diag(D_P)`` for x, y, z, rx, ry, rz.
    """
    return np.einsum("ij,ij->i", L_P, L_P) / np.diag(D_P)


def cantilever_hybrid(
    model: FEModel,
    interface_node: int,
    name: str,
    zeta: float | np.ndarray,
    n_modes: int | None = 10,
    max_frequency_hz: float | None = None,
    source: str = "",
    assumptions: tuple[str, ...] = (),
    with_shapes: bool = True,
    min_effective_mass_fraction: float | None = None,
    max_modes: int = 120,
) -> CantileverHybridModel:
    """Cantilever hybrid model of ``model`` at its interface node P.

    Parameters
    ----------
    model : FEModel
        finite-element model, coordinates in the appendage frame Ra.
    interface_node : int
        6-DOF node at the interface point P (clamped for the modes).
    name : str
        appendage name.
    zeta : float or ndarray
        modal damping ratio, one for all modes or (N,).
    n_modes : int or None, optional
        number of modes (minimum if ``max_frequency_hz`` is given).
    max_frequency_hz : float or None, optional
        keep every cantilever mode up to this frequency.
    source : str, optional
        carried into the model.
    assumptions : tuple of str, optional
        carried into the model.
    with_shapes : bool, optional
        attach translational mode shapes on the nodes.
    min_effective_mass_fraction : float or None, optional
        if given, add modes above ``max_frequency_hz`` (up to
        ``max_modes`` in all) until every direction reaches this effective-mass fraction.
    max_modes : int, optional
        cap on the number of modes when completing the effective mass.

    Returns
    -------
    CantileverHybridModel
        CantileverHybridModel; warns with :class:`EffectiveMassWarning` when a direction has
        less than 90 % of its rigid mass in the kept modes.
    """
    target = min_effective_mass_fraction
    extra = 0 if target is None else _EXTRA_MODES
    P = model.nodes_m[interface_node]
    R = model.rigid_body_modes(P)
    MR = model.M @ R
    D = R.T @ MR
    D = 0.5 * (D + D.T)
    while True:
        modes = cantilever_modes(model, interface_node, n_modes, max_frequency_hz, extra_modes=extra)
        L = (modes.phi.T @ MR).T
        base = L.shape[1] - extra
        if target is None:
            break
        cum = np.cumsum(L**2, axis=1) / np.diag(D)[:, None]
        ok = np.flatnonzero(np.all(cum >= target, axis=0))
        if ok.size or L.shape[1] >= max_modes or L.shape[1] >= model.n_dof - 12:
            keep = L.shape[1] if ok.size == 0 else max(base, int(ok[0]) + 1)
            modes = ModalResult(modes.omega_rad_s[:keep], modes.phi[:, :keep], modes.clamped_dofs)
            L = L[:, :keep]
            break
        extra = min(max_modes - base, 3 * extra)
    n = L.shape[1]
    z = np.broadcast_to(np.asarray(zeta, float), (n,)).copy()
    frac = effective_mass_fraction(D, L)
    low = [f"{lab} {f:.1%}" for lab, f in zip(("x", "y", "z", "rx", "ry", "rz"), frac) if f < EFFECTIVE_MASS_THRESHOLD]
    if low:
        warnings.warn(
            f"appendage {name!r}: the {n} kept modes capture less than "
            f"{EFFECTIVE_MASS_THRESHOLD:.0%} of the rigid mass in: {', '.join(low)}",
            EffectiveMassWarning,
            stacklevel=2,
        )
    shapes = mode_shapes(model, modes.phi, P) if with_shapes else None
    return CantileverHybridModel(name, D, L, modes.omega_rad_s, z, source, tuple(assumptions), shapes)


def mode_shapes(model: FEModel, phi: np.ndarray, origin_m) -> ModeShapes:
    """Translational mode shapes on the nodes of a model.

    Parameters
    ----------
    model : FEModel
        the finite-element model (its triangles and edges are carried over).
    phi : ndarray, shape (ndof, N)
        modes on the model's physical DOFs.
    origin_m : array_like, shape (3,)
        origin of the returned coordinates (the interface point P), m.

    Returns
    -------
    ModeShapes
        ModeShapes with nodes relative to ``origin_m`` and phi of shape (N, n, 3).
    """
    off = model.offsets[:-1]
    trans = off[:, None] + np.arange(3)[None, :]
    shp = phi[trans.reshape(-1), :].reshape(model.n_nodes, 3, -1)
    return ModeShapes(
        model.nodes_m - np.asarray(origin_m, float).reshape(1, 3),
        np.transpose(shp, (2, 0, 1)),
        model.triangles,
        model.edges,
    )

