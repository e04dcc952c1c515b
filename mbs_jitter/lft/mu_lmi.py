"""The D-G scaling upper bound of mu for repeated real scalars, solved as the LMI it is.

For ``Delta = blockdiag(delta_k I_{n_k})`` with real ``delta_k`` (Fan, Tits and Doyle, IEEE TAC
36, 1991; Young, Newlin and Doyle, IEEE TAC 40, 1995): if there are ``D`` and ``G``, block
diagonal with one full Hermitian block per repeated scalar (so that they commute with
``Delta``), ``D`` positive definite, such that::

    M^H D M + j (G M - M^H G) - beta^2 D  <=  0,

then ``mu(M) <= beta``. For a fixed ``beta`` the inequality is linear in ``(D, G)``: one
semidefinite feasibility problem, solved here with cvxpy and a maintained conic solver (SCS by
default, Clarabel on request); the smallest ``beta`` is found by bisection.

Whatever the solver returns, the bound reported is recomputed from its ``(D, G)`` by
:func:`dg_certificate` (the largest generalized eigenvalue of the pencil
``(M^H D M + j (G M - M^H G), D)``): any ``D > 0`` and Hermitian ``G`` of the structure give a
valid bound, so an inaccurate solve can only give a weaker number, never a wrong one. The
scalings of one frequency are also tried at the next (:func:`dg_certificate` costs one
eigenvalue problem), so that the SDP is solved only where they no longer settle the question.

A real ``M`` (zero frequency) has real optimal ``D`` and imaginary ``G`` (the problem is
invariant under conjugation): the SDP is then posed in real numbers, half the size.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.linalg

__all__ = ["DGScalings", "block_indices", "dg_certificate", "dg_lmi_feasible", "mu_upper_lmi", "available_solver"]


@dataclass(frozen=True)
class DGScalings:
    """Scalings ``D`` (Hermitian positive definite) and ``G`` (Hermitian), both ``(n, n)`` and block diagonal.

    Attributes
    ----------
    D : ndarray, shape (n, n)
        the Hermitian positive definite scaling.
    G : ndarray, shape (n, n)
        the Hermitian scaling of the real parameters.
    """

    D: np.ndarray
    G: np.ndarray


def block_indices(labels: Sequence[str]) -> list[np.ndarray]:
    """The channel indices of each repeated scalar, in order of first appearance of its label.

    Parameters
    ----------
    labels : sequence[str]
        one label per channel; channels with the same label share one scalar.

    Returns
    -------
    list[ndarray]
        the indices of the channels of each label.
    """
    lab = np.asarray(list(labels))
    names = list(dict.fromkeys(lab.tolist()))
    return [np.flatnonzero(lab == nm) for nm in names]


def dg_certificate(M: np.ndarray, scalings: DGScalings) -> float:
    """The bound ``beta`` that given scalings prove: ``sqrt(max(0, lambda_max(M^H D M + j(GM - M^H G), D)))``.

    Returns ``inf`` when ``D`` is not positive definite (no proof).

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    scalings : DGScalings
        the scalings checked.

    Returns
    -------
    float
        the bound ``beta`` they prove, ``inf`` when none.
    """
    M = np.asarray(M, dtype=complex)
    D = 0.5 * (scalings.D + scalings.D.conj().T)
    G = 0.5 * (scalings.G + scalings.G.conj().T)
    H = M.conj().T @ D @ M + 1j * (G @ M - M.conj().T @ G)
    H = 0.5 * (H + H.conj().T)
    try:
        lam = scipy.linalg.eigh(H, D, eigvals_only=True, subset_by_index=[M.shape[0] - 1, M.shape[0] - 1])
    except (np.linalg.LinAlgError, ValueError):
        return float("inf")
    return float(np.sqrt(max(lam[-1], 0.0)))


def available_solver(preferred: str = "SCS") -> str:
    """The conic solver cvxpy will use: ``preferred`` if installed, else SCS or Clarabel.

    Parameters
    ----------
    preferred : str, optional
        the solver asked for.

    Returns
    -------
    str
        the name of the solver used.
    """
    import cvxpy as cp

    installed = set(cp.installed_solvers())
    for s in (preferred.upper(), "SCS", "CLARABEL"):
        if s in installed:
            return s
    raise RuntimeError("no SDP solver for the mu upper bound: pip install cvxpy clarabel")


def dg_lmi_feasible(M: np.ndarray, blocks: Sequence[np.ndarray], beta: float, *, solver: str = "SCS",
                    eps: float = 1e-6) -> DGScalings | None:
    """Scalings that satisfy the D-G LMI at ``beta`` (``D >= I`` normalises them), or None if the solver finds none.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    blocks : sequence[ndarray]
        channel indices of each repeated real scalar (:func:`block_indices`).
    beta : float
        the bound to prove.
    solver : str, optional
        ``"SCS"`` or ``"CLARABEL"``.
    eps : float, optional
        accuracy asked of the solver.

    Returns
    -------
    DGScalings or None
        the scalings found, None when the solver finds none.
    """
    import cvxpy as cp

    M = np.asarray(M, dtype=complex)
    n = M.shape[0]
    real = bool(np.max(np.abs(M.imag)) <= 1e-13 * max(np.max(np.abs(M)), 1e-300))
    Mr = M.real if real else M
    terms, cons, parts = [], [], []
    for ii in blocks:
        k = ii.size
        E = np.zeros((n, k))
        E[ii, np.arange(k)] = 1.0
        Mb = Mr[ii, :]
        if real:
            Db = cp.Variable((k, k), symmetric=True)
            U = cp.Variable((k, k))
            Kb = U - U.T  # G_b = j K_b, K_b real skew-symmetric
            # j (G M - M^T G) with G = j K:  -(K M - M^T K) restricted to the block rows/columns
            terms.append(Mb.T @ Db @ Mb - beta**2 * (E @ Db @ E.T) - (E @ Kb @ Mb - Mb.T @ Kb @ E.T))
            parts.append((ii, Db, Kb))
        else:
            Db = cp.Variable((k, k), hermitian=True)
            Gb = cp.Variable((k, k), hermitian=True)
            terms.append(Mb.conj().T @ Db @ Mb - beta**2 * (E @ Db @ E.T) + 1j * (E @ Gb @ Mb - Mb.conj().T @ Gb @ E.T))
            parts.append((ii, Db, Gb))
        cons.append(Db >> np.eye(k))
    X = terms[0]
    for t in terms[1:]:
        X = X + t
    X = 0.5 * (X + (X.T if real else X.H))
    cons.append(X << 0)
    prob = cp.Problem(cp.Minimize(0), cons)
    opts = {"eps_abs": eps, "eps_rel": eps, "max_iters": 20000} if solver == "SCS" else {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            prob.solve(solver=solver, **opts)
        except cp.error.SolverError:
            return None
    if prob.status not in ("optimal", "optimal_inaccurate"):
        return None
    D = np.zeros((n, n), dtype=complex)
    G = np.zeros((n, n), dtype=complex)
    for ii, Db, Xb in parts:
        if Db.value is None or Xb.value is None:
            return None
        D[np.ix_(ii, ii)] = Db.value
        G[np.ix_(ii, ii)] = 1j * Xb.value if real else Xb.value
    return DGScalings(D, G)


def mu_upper_lmi(M: np.ndarray, labels: Sequence[str], *, low: float = 0.0, high: float | None = None,
                 rtol: float = 0.01, solver: str = "SCS", max_solves: int = 12,
                 ) -> tuple[float, DGScalings | None]:
    """The D-G upper bound of mu by bisection on ``beta`` between ``low`` and ``high``.

    Parameters
    ----------
    M : ndarray, shape (n, n)
        complex matrix seen by Delta.
    labels : sequence[str]
        one label per channel (repeated real scalars share a label).
    low : float, optional
        a value the bound cannot go below (a lower bound of mu, or 0).
    high : float or None, optional
        a bound already proven (e.g. the descent's); default ``sigma_max(M)``.
    rtol : float, optional
        bisection stops when the bracket is below ``rtol`` relative.
    solver : str, optional
        conic solver (:func:`available_solver`).
    max_solves : int, optional
        at most this many SDP solves.

    Returns
    -------
    tuple[float, DGScalings or None]
        (bound, scalings)
        The smallest certified bound found (:func:`dg_certificate`) and its scalings (None if
        no solve improved on ``high``).
    """
    M = np.asarray(M, dtype=complex)
    blocks = block_indices(labels)
    hi = float(np.linalg.norm(M, 2)) if high is None else float(high)
    lo = max(float(low), 0.0)
    best, best_s = hi, None
    for _ in range(max_solves):
        if best <= lo * (1.0 + rtol) or best <= 0:
            break
        beta = 0.5 * (lo + best) if lo > 0 else 0.5 * best
        s = dg_lmi_feasible(M, blocks, beta, solver=solver)
        c = dg_certificate(M, s) if s is not None else np.inf
        if c < best:
            best, best_s = c, s
        if s is None or c > beta * (1.0 + 1e-3):
            lo = beta  # the LMI cannot prove beta: its optimum is above it
    return best, best_s

